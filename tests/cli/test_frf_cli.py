"""``hexiso frf``: JSON layout, plots, random response, bad input (exit 2)."""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from hexiso.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

BASE = """
[hexapod]
payload_radius = 0.178
base_radius = 0.178
payload_pair_angle_deg = 0.0
base_pair_angle_deg = 120.0
height = 0.1259

[payload]
mass = 14.233
center_of_mass = [0.0, 0.0, 0.03592]
inertia = [0.19728, 0.19728, 0.20323]
"""


@pytest.fixture(autouse=True)
def _agg(monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")


def design(tmp_path, text: str) -> str:
    p = tmp_path / "design.toml"
    p.write_text(BASE + text)
    return str(p)


def run_json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_json_layout(capsys, tmp_path):
    f = design(tmp_path, "[struts]\nstiffness = 710.0\ndamping = 20.0\n")
    out = run_json(capsys, ["frf", f, "--points", "40", "--json"])
    assert len(out["frequencies_hz"]) == 40
    assert out["frequencies_hz"][0] == pytest.approx(0.1)
    assert out["frequencies_hz"][-1] == pytest.approx(1000.0)
    mag = np.array(out["transmissibility"]["magnitude"])
    ph = np.array(out["transmissibility"]["phase_deg"])
    assert mag.shape == (6, 6, 40) and ph.shape == (6, 6, 40)  # [output][input][frequency]
    assert out["dof_order"] == ["x", "y", "z", "rx", "ry", "rz"]
    assert mag[2, 2, 0] == pytest.approx(1.0, abs=1e-2)  # quasi-static z follows the base
    # rx of the base at O_B moves O_P sideways by -H rx (v = w x r, r = (0, 0, H)).
    assert mag[1, 3, 0] == pytest.approx(0.1259, rel=2e-2)  # 0.1 Hz: nearly static
    s = out["summary"]
    assert set(s["axes"]) == {"x", "y", "z", "rx", "ry", "rz"}
    z = s["axes"]["z"]
    assert z["isolation_frequency_hz"] == pytest.approx(math.sqrt(2) * 1.59, rel=2e-3)
    assert [a["frequency_hz"] for a in z["attenuation"]] == [10.0, 100.0]
    assert "frobenius" in s and out["input"] == "base-motion"


def test_options_and_force_input(capsys, tmp_path):
    f = design(tmp_path, "[struts]\nstiffness = 710.0\ndamping = 20.0\n")
    out = run_json(
        capsys,
        [
            "frf",
            f,
            "--points",
            "20",
            "--fmin",
            "1",
            "--fmax",
            "100",
            "--json",
            "--input",
            "payload-force",
            "--output-point",
            "com",
            "--attenuation",
            "5,50",
        ],
    )
    assert out["input"] == "payload-force"
    assert out["output_point_in_P_m"] == pytest.approx([0.0, 0.0, 0.03592])
    assert [a["frequency_hz"] for a in out["summary"]["axes"]["x"]["attenuation"]] == [5.0, 50.0]
    out = run_json(capsys, ["frf", f, "--points", "20", "--json", "--base-point", "0,0,0.16"])
    assert out["base_point_in_B_m"] == pytest.approx([0.0, 0.0, 0.16])


def test_text_output(capsys, tmp_path):
    f = design(tmp_path, "[struts]\nstiffness = 710.0\n")
    assert main(["frf", f, "--points", "30"]) == 0
    text = capsys.readouterr().out
    assert "isolation f" in text and "undamped" in text


def test_plots_and_dstrut_example(capsys, tmp_path):
    png = tmp_path / "t.png"
    grid = tmp_path / "g.png"
    rms = tmp_path / "r.png"
    ex = str(EXAMPLES / "dstrut_hexapod.toml")
    assert main(["frf", ex, "--points", "60", "--plot", str(png), "--rms-plot", str(rms)]) == 0
    assert main(["frf", ex, "--points", "30", "--plot", str(grid), "--grid"]) == 0
    for p in (png, grid, rms):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    capsys.readouterr()
    out = run_json(capsys, ["frf", ex, "--points", "200", "--json"])
    # Example header: vertical peak 1 + 2/N = 2 (fixed-point tuning, N = 2).
    assert out["summary"]["axes"]["z"]["peak_magnitude"] == pytest.approx(2.0, rel=1e-3)
    assert out["random"]["rms"]["z"] > 0 and len(out["random"]["cumulative_rms"]) == 6


def test_psd_csv_option(capsys, tmp_path):
    f = design(tmp_path, "[struts]\nstiffness = 710.0\ndamping = 20.0\n")
    csvp = tmp_path / "psd.csv"
    csvp.write_text("frequency_hz,z\n0.1,1e-6\n1000,1e-6\n")
    out = run_json(capsys, ["frf", f, "--points", "100", "--json", "--psd", str(csvp)])
    assert out["random"]["rms"]["x"] < 1e-12 * out["random"]["rms"]["z"]  # z input only
    assert out["random"]["psd_covers_grid"] is True


def test_examples_run(capsys):
    for name in ("cubic_hexapod.toml", "note_ldi.toml", "note_di.toml", "dstrut_hexapod.toml"):
        assert main(["frf", str(EXAMPLES / name), "--points", "25", "--json"]) == 0
        capsys.readouterr()


@pytest.mark.parametrize(
    ("argv", "struts", "field"),
    [
        (["--fmin", "0"], "stiffness = 710.0\n", "fmin"),
        (["--fmin", "-1"], "stiffness = 710.0\n", "fmin"),
        (["--fmin", "10", "--fmax", "1"], "stiffness = 710.0\n", "fmax"),
        (["--fmin", "10", "--fmax", "10"], "stiffness = 710.0\n", "fmax"),
        (["--points", "1"], "stiffness = 710.0\n", "points"),
        ([], "stiffness = -710.0\n", "struts.stiffness"),
        ([], "stiffness = 710.0\ndamping = -3.0\n", "struts.damping"),
        ([], 'model = "d-strut"\nk_a = 710.0\nk_b = 0.0\nc_a = 60.0\n', "struts.k_b"),
        ([], 'model = "d-strut"\nk_a = 710.0\nk_b = 1420.0\nc_a = 0.0\n', "struts.c_a"),
        ([], 'model = "d-strut"\nk_a = 710.0\nk_b = 1420.0\nc_a = -5.0\n', "struts.c_a"),
        (
            [],
            "stiffness = 710.0\n[psd]\nfrequencies_hz = [1.0, 10.0, 5.0]\nz = [1e-6, 1e-6, 1e-6]\n",
            "psd.frequencies_hz",
        ),
        (
            [],
            "stiffness = 710.0\n[psd]\nfrequencies_hz = [1.0, 10.0, 50.0]\n"
            "z = [1e-6, -1e-6, 1e-6]\n",
            "psd.z",
        ),
        (["--output-point", "nowhere"], "stiffness = 710.0\n", "--output-point = 'nowhere'"),
        # beyond 100 m (20 launcher fairings): refused by its name, no overflow warning
        (["--output-point", "1e300,0,0"], "stiffness = 710.0\n", "--output-point = '1e300"),
        (["--base-point", "0,0,-1e3"], "stiffness = 710.0\n", "--base-point = '0,0,-1e3'"),
        (
            [],
            "stiffness = 710.0\n[response]\noutput_point = [0.0, 0.0, 1e300]\n",
            "response.output_point",
        ),
        (["--attenuation", "1e300"], "stiffness = 710.0\n", "--attenuation = '1e300'"),
        (["--rms-plot", "x.png"], "stiffness = 710.0\n", "--rms-plot"),
        ([], "stiffness = 710.0\n[response]\nfmin_hz = 10.0\nfmax_hz = 1.0\n", "response.fmax_hz"),
    ],
)
def test_bad_input_exit_2(capsys, tmp_path, argv, struts, field):
    f = design(tmp_path, "[struts]\n" + struts)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning on the way to the refusal
        assert main(["frf", f, "--points", "10", *argv]) == 2
    err = capsys.readouterr().err
    assert field in err and "Traceback" not in err and len(err.splitlines()) == 1


def test_undamped_at_natural_frequency_exit_2(capsys, tmp_path):
    # The cubic design has its vertical mode at 1.59 Hz (note Table 5): a two-point grid
    # that lands on it exactly is refused with a message, not inf/nan.
    from hexiso.io.config import load_design
    from hexiso.response import model_from_design

    f = design(tmp_path, "[struts]\nstiffness = 710.0\n")
    fz = model_from_design(load_design(f)).natural_frequencies_hz()[2]
    assert main(["frf", f, "--fmin", repr(float(fz)), "--fmax", "10", "--points", "2"]) == 2
    assert "natural frequenc" in capsys.readouterr().err


@pytest.mark.parametrize(("option", "value"), [("--fmax", "1e300"), ("--fmin", "1e-9")])
def test_frequency_options_are_bounded(capsys, tmp_path, option, value):
    # 1e-6 to 1e5 Hz, as every frequency of a design file (docs/user-guide.md).
    f = design(tmp_path, "[struts]\nstiffness = 710.0\ndamping = 5.0\n")
    assert main(["frf", f, option, value, "--json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"hexiso frf: error: {option} = ")


def test_plot_names_the_file_written(capsys, tmp_path):
    f = design(tmp_path, "[struts]\nstiffness = 710.0\ndamping = 5.0\n")
    png = tmp_path / "t.png"
    assert main(["frf", f, "--points", "20", "--plot", str(png)]) == 0
    assert png.stat().st_size > 0
    assert f"wrote {png}" in capsys.readouterr().err


def test_plot_names_the_coincident_curves(capsys, tmp_path):
    # BASE is note Table 4 (three-fold symmetric): x = y and rx = ry; --grid has one
    # panel per term, nothing drawn over anything.
    f = design(tmp_path, "[struts]\nstiffness = 710.0\ndamping = 5.0\n")
    png, grid = tmp_path / "t.png", tmp_path / "g.png"
    assert main(["frf", f, "--points", "20", "--plot", str(png)]) == 0
    err = capsys.readouterr().err
    assert f"wrote {png} (x = y, rx = ry: coincident, drawn dashed over each other)" in err
    assert main(["frf", f, "--points", "20", "--plot", str(grid), "--grid"]) == 0
    assert capsys.readouterr().err.strip() == f"wrote {grid}"
    # the centre of mass off the z axis: no two axes alike, the plain line
    g = tmp_path / "off.toml"
    g.write_text(
        BASE.replace("[0.0, 0.0, 0.03592]", "[0.03, 0.0, 0.03592]")
        + "[struts]\nstiffness = 710.0\ndamping = 5.0\n"
    )
    assert main(["frf", str(g), "--points", "20", "--plot", str(png), "--force"]) == 0
    assert capsys.readouterr().err.strip() == f"wrote {png}"
