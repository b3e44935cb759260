"""The ``[psd]`` and ``[jitter]`` readers of the io stage and the study's PSD check."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hexiso.errors import ConfigError, InputError
from hexiso.io.jitter import read_jitter_settings
from hexiso.io.reader import SectionReader
from hexiso.io.response import read_psd
from hexiso.optics.jitter import JitterSettings
from hexiso.study.inputs import load_inputs

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_read_psd_columns():
    psd = read_psd(SectionReader("psd", {"frequencies_hz": [1.0, 100.0], "z": [1e-6, 2e-6]}))
    np.testing.assert_array_equal(psd.frequencies_hz, [1.0, 100.0])
    np.testing.assert_array_equal(psd.values[:, 2], [1e-6, 2e-6])
    assert not np.any(psd.values[:, [0, 1, 3, 4, 5]])


def test_read_psd_file_relative_to_the_design_folder(tmp_path):
    (tmp_path / "base.csv").write_text("frequency_hz,x\n1,1e-6\n10,1e-6\n100,2e-6\n")
    psd = read_psd(SectionReader("psd", {"file": "base.csv"}), tmp_path)
    np.testing.assert_array_equal(psd.frequencies_hz, [1.0, 10.0, 100.0])
    np.testing.assert_array_equal(psd.values[:, 0], [1e-6, 1e-6, 2e-6])


@pytest.mark.parametrize(
    ("table", "key"),
    [
        ({"frequencies_hz": [1.0, 100.0], "z": [1e-6, 2e-6], "zz": 1}, "psd.zz"),
        ({"frequencies_hz": [1.0, 100.0], "z": [1e-6]}, "psd.z"),
        ({"frequencies_hz": [1.0, 100.0]}, "psd"),
    ],
)
def test_read_psd_errors_name_the_key(table, key):
    with pytest.raises(ConfigError) as exc:
        read_psd(SectionReader("psd", table))
    assert exc.value.field == key


def test_read_jitter_settings_defaults_and_values():
    assert read_jitter_settings(None) == JitterSettings()
    js = read_jitter_settings(
        SectionReader(
            "jitter",
            {
                "fmin_hz": 1.0,
                "fmax_hz": 200.0,
                "points": 50,
                "modal_damping": 0.01,
                "fsm_bandwidth_hz": False,
                "requirement_arcsec": 0.01,
                "cases": ["tx", "rz"],
            },
        )
    )
    assert (js.fmin_hz, js.fmax_hz, js.points, js.modal_damping) == (1.0, 200.0, 50, 0.01)
    assert js.fsm_bandwidth_hz is None
    assert js.requirement_arcsec == 0.01 and js.cases == ("tx", "rz")
    assert js.strut_damping_ratio == JitterSettings().strut_damping_ratio
    with_fsm = read_jitter_settings(SectionReader("jitter", {"fsm_bandwidth_hz": 12}))
    assert with_fsm.fsm_bandwidth_hz == 12.0


@pytest.mark.parametrize(
    ("table", "key"),
    [
        ({"fmin": 1.0}, "jitter.fmin"),
        ({"points": 1}, "jitter.points"),
        ({"fsm_bandwidth_hz": -1.0}, "jitter.fsm_bandwidth_hz"),
        ({"cases": ["tx", "qq"]}, "jitter.cases"),  # checked by JitterSettings
    ],
)
def test_read_jitter_settings_errors_name_the_key(table, key):
    with pytest.raises(InputError) as exc:
        read_jitter_settings(SectionReader("jitter", table))
    assert exc.value.field == key


def test_study_psd_must_cover_the_jitter_band(tmp_path):
    design = tmp_path / "d.toml"
    body = (
        (EXAMPLES / "cubic_hexapod.toml")
        .read_text(encoding="utf-8")
        .replace("{", "{{")
        .replace("}", "}}")
        + "\n[study]\ntelescope = false\n\n[jitter]\nfmin_hz = 0.5\nfmax_hz = 100.0\n\n"
        "[psd]\nfrequencies_hz = [{lo}, 100.0]\nz = [1e-6, 1e-6]\n"
    )
    design.write_text(body.format(lo=0.5))
    assert load_inputs(design).psd is not None
    design.write_text(body.format(lo=1.0))
    with pytest.raises(ConfigError, match=r"covers the analysis range 0\.5 to 100 Hz") as exc:
        load_inputs(design)
    assert exc.value.field == "psd.frequencies_hz"
