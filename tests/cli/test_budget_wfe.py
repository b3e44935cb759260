"""``hexiso budget FILE --wfe``: the mirrors' dynamic wavefront error and the image
quality beside the line of sight (the example budget, the built-in telescope at the CI
mesh), and ``[optics]`` read and refused as every section."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from hexiso.cli import main
from json_nulls import unexplained_nulls

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "budget"
OPTICS = """
[optics]
wavelength_nm = 633.0
pixel_pitch_um = 5.0
wfe_requirement_nm = 1.0
"""


def _case(folder: Path, extra: str = OPTICS) -> Path:
    shutil.copy(EXAMPLE / "base_acceleration.csv", folder)
    text = (EXAMPLE / "budget.toml").read_text(encoding="utf-8")
    text = text.replace("speed_points = 121", "speed_points = 21")
    path = folder / "budget.toml"
    path.write_text(text + extra, encoding="utf-8")
    return path


def test_the_wavefront_error_beside_the_budget(tmp_path, capsys) -> None:
    from hexiso.units import ARCSEC

    path = _case(tmp_path)
    assert main(["budget", str(path), "--wfe", "--mesh-size", "60", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    w = r["wavefront"]
    assert w["wavelength_m"] == pytest.approx(633e-9) and w["pixel_pitch_m"] == pytest.approx(5e-6)
    assert set(w["configurations"]) == set(r["configurations"]) - {"fsm"}
    for c, v in w["configurations"].items():
        assert v["meets_wfe_requirement"] == (v["rms_wfe_m"] <= 1e-9)
        # the jitter per axis is the budget's worst case over sqrt 2 (both axes combined)
        worst = r["configurations"][c]["worst_los_arcsec"]
        assert v["jitter_rad"] == pytest.approx(worst * ARCSEC / 2**0.5, rel=1e-12)
        assert 0 < v["strehl_jitter"] <= 1 and 0 < v["mtf_nyquist"] <= 1
    # an isolator cuts the deformation: the hard-mounted telescope's is the largest
    rms = {c: v["rms_wfe_m"] for c, v in w["configurations"].items()}
    assert max(rms, key=rms.get) == "none"
    assert len(w["modes"]) == 6 and w["terms_fitted"]["primary"] == 36
    assert unexplained_nulls(r) == []
    plain = tmp_path / "plain"
    plain.mkdir()
    assert main(["budget", str(_case(plain, "")), "--wfe", "--mesh-size", "60", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert "wfe_requirement_m" not in r["wavefront"] and unexplained_nulls(r) == []
    assert main(["budget", str(path), "--wfe", "--mesh-size", "60"]) == 0
    text = capsys.readouterr().out
    assert "Wavefront error in the pupil" in text and "first modes" in text


@pytest.mark.parametrize(
    ("extra", "argv", "field"),
    [
        ("\n[optics]\nwavelength_nm = -1.0\n", [], "optics.wavelength_nm"),
        ("\n[optics]\nzernike_terms = 2\n", [], "optics.zernike_terms"),
        ("\n[optics]\ncolour = 1\n", [], "optics.colour"),
    ],
)
def test_bad_optics_exit_2_naming_the_key(tmp_path, capsys, extra, argv, field) -> None:
    path = _case(tmp_path, extra)
    assert main(["budget", str(path), "--wfe", *argv]) == 2
    err = capsys.readouterr().err
    assert field in err and "Traceback" not in err


def test_a_superelement_file_without_surfaces_has_no_wavefront(tmp_path, capsys) -> None:
    from user_case import write_telescope

    path = _case(tmp_path, "")
    se = write_telescope(tmp_path)  # the user's bench: optics' rows, no surface points
    out = tmp_path / "out"
    argv = ["budget", str(path), "--wfe", "--superelement", str(se), "--out", str(out)]
    assert main(argv) == 2
    assert not out.exists()  # nothing half-written
    err = capsys.readouterr().err
    assert "superelement" in err and "/surfaces" in err and "Traceback" not in err


def test_the_jitter_command_gives_the_load_cases_wavefront(capsys) -> None:
    assert main(["jitter", "--wfe", "--mesh-size", "60", "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    cases = r["wavefront"]["load_cases"]
    assert set(cases) == set(r["configurations"]) - {"fsm"}
    for v in cases.values():
        assert set(v) == {"tx", "ty", "tz", "rx", "ry", "rz"}
        assert all(c["peak_rms_wfe_m"] > 0 for c in v.values())
    # an isolator cuts the deformation of the translational cases
    assert cases["optimal"]["tx"]["peak_rms_wfe_m"] < cases["none"]["tx"]["peak_rms_wfe_m"]
