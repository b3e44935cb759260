"""``hexiso budget``: the jitter budget of a design file's sources (on the bench model)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hexiso.cli import main
from hexiso.io.superelement import write_superelement_file
from hexiso.optics.requirement import requirement_verdict
from json_nulls import unexplained_nulls
from superelement_models import bench_reduced_model

FILE = """[jitter]
points = 150

[bus]
mass = 300.0
center_of_mass = [0.0, 0.0, -0.5]
inertia = [60.0, 60.0, 45.0]

[disturbance.pyramid]
model = "ithaco-e"
cant_deg = 35.26
radius = 0.3
height = -0.3

[disturbance.wheel_speed]
rpm = {rpm}
"""


def _setup(tmp_path: Path, rpm: str = "[300.0, 3000.0]") -> tuple[Path, Path]:
    se = write_superelement_file(tmp_path / "bench.h5", bench_reduced_model())
    design = tmp_path / "budget.toml"
    design.write_text(FILE.format(rpm=rpm))
    return design, se


def test_budget_json_gives_the_verdict_per_configuration(tmp_path, capsys) -> None:
    design, se = _setup(tmp_path)
    assert main(["budget", str(design), "--superelement", str(se), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    confs = out["configurations"]
    assert set(confs) == {"none", "optimal", "cubic", "fsm"}
    assert unexplained_nulls(out) == []  # a mode or a speed that does not apply: left out
    req = out["requirement_arcsec"]
    assert req == 0.007  # the default requirement
    for c in confs.values():
        assert set(c["rms_arcsec"]) == {"total", "wheels"}
        assert 300.0 <= c["worst_speed_rpm"] <= 3000.0
        assert c["margin"] == pytest.approx(req / c["worst_los_arcsec"], rel=1e-12)
        assert c["meets"] == (c["worst_los_arcsec"] <= req)
        # the worst speed is a worst case: at least the speeds-spread RMS
        assert c["worst_los_arcsec"] >= c["rms_arcsec"]["total"]


def test_budget_text_and_out_files(tmp_path, capsys) -> None:
    design, se = _setup(tmp_path)
    out = tmp_path / "out"
    assert main(["budget", str(design), "--superelement", str(se), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    data = json.loads((out / "budget.json").read_text())
    worst = data["configurations"]["optimal"]["worst_los_arcsec"]
    assert requirement_verdict(worst, 0.007) in text
    for name in ("budget_psd.png", "budget_waterfall.png", "budget_speed.png"):
        assert (out / name).stat().st_size > 1000, name
    # each configuration's curves on its own grid
    assert len(data["frequencies_hz_of"]["optimal"]) == len(data["cumulative_arcsec"]["optimal"])


@pytest.mark.parametrize(
    ("rpm", "says"),
    [
        ("[3000.0, 300.0]", "rpm_min < rpm_max"),
        ("[-10.0, 300.0]", "0 <= rpm_min"),
    ],
)
def test_a_bad_speed_range_exits_2_and_writes_nothing(tmp_path, capsys, rpm, says) -> None:
    design, se = _setup(tmp_path, rpm)
    out = tmp_path / "out"
    assert main(["budget", str(design), "--superelement", str(se), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert says in err and "Traceback" not in err
    assert not out.exists() or not any(out.iterdir())


def test_the_variance_outside_the_band_is_stated(tmp_path, capsys) -> None:
    # wheels up to 3000 rpm: the highest line (h = 6.39) reaches 320 Hz; a band to 100 Hz
    # leaves part of the wheels' variance out
    design, se = _setup(tmp_path)
    design.write_text(design.read_text().replace("points = 150", "points = 150\nfmax_hz = 100.0"))
    assert main(["budget", str(design), "--superelement", str(se)]) == 0
    assert "leaves out" in capsys.readouterr().out


def test_a_measured_spectrum_short_of_the_band_exits_2(tmp_path, capsys) -> None:
    design, se = _setup(tmp_path)
    (tmp_path / "base.csv").write_text(
        "frequency_hz,x,y,z,rx,ry,rz\n1.0,1e-8,1e-8,1e-8,1e-12,1e-12,1e-12\n"
        "100.0,1e-8,1e-8,1e-8,1e-12,1e-12,1e-12\n"
    )
    measured = (
        '\n[[disturbance.measured]]\nname = "base"\nfile = "base.csv"\n'
        'kind = "acceleration"\npoint = [0.0, 0.0, 0.0]\n'
    )
    design.write_text(design.read_text() + measured)
    assert main(["budget", str(design), "--superelement", str(se)]) == 2
    err = capsys.readouterr().err
    assert "covers the analysis band" in err and "Traceback" not in err


def test_a_wrong_bus_key_exits_2(tmp_path, capsys) -> None:
    design, se = _setup(tmp_path)
    design.write_text(design.read_text().replace("mass = 300.0", "mass = -3.0"))
    assert main(["budget", str(design), "--superelement", str(se)]) == 2
    assert "bus.mass" in capsys.readouterr().err
