"""``hexiso telescope --tune``: the tables, the JSON, the tuned file, the refusals."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hexiso.cli import main
from hexiso.io.document import DesignDocument

#: One lumped mass fitted to a total mass at a coarse mesh: the mass is linear in it, so
#: the fit is exact and each evaluation reuses the first mesh.
TARGETS = """
[telescope]
variant = "parametric"

[tune]
mesh_size_mm = 200

[tune.parameters]
electronics_box_mass_kg = [1.0, 3.0]

[tune.targets]
mass_kg = {{value = {mass}, tolerance = 1e-4, relative = true}}
"""


def _targets(tmp_path: Path, mass: float) -> Path:
    p = tmp_path / f"targets-{mass:g}.toml"
    p.write_text(TARGETS.format(mass=mass))
    return p


def test_tune_json_and_tuned_file(tmp_path, capsys):
    out = tmp_path / "tuned.toml"
    argv = ["telescope", "--tune", str(_targets(tmp_path, 13.5)), "--json", "--out", str(out)]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert captured.err == ""  # --json: stdout carries only the JSON
    doc = json.loads(captured.out)
    (target,) = doc["targets"]
    (param,) = doc["parameters"]
    assert target["within"] and target["target"] == 13.5
    assert target["value"] == pytest.approx(13.5, rel=1e-4)
    assert param["key"] == "electronics_box_mass_kg" and param["start"] == pytest.approx(2.15)
    # a lumped mass adds to the FE mass one to one: d m / d m_box = 1, and the
    # normalised sensitivity is m_box / m
    assert doc["jacobian"] == [[pytest.approx(1.0, rel=1e-8)]]
    assert doc["sensitivity"][0][0] == pytest.approx(param["fitted"] / target["value"], rel=1e-8)
    assert doc["telescope"] == {
        "variant": "parametric",
        "electronics_box_mass_kg": pytest.approx(param["fitted"], abs=1e-9),
    }
    text = out.read_text()
    assert text.startswith("# The telescope tuned by hexiso telescope --tune")
    assert "every target met" in text
    tuned = DesignDocument.load(out).telescope_design()
    assert tuned.variant == "parametric"
    assert tuned.electronics_box_mass == pytest.approx(param["fitted"], abs=1e-9)


def test_tune_tables_and_an_unreachable_target(tmp_path, capsys):
    # 10 kg needs a negative box mass: the fit stops at the lower bound, 1 kg
    assert main(["telescope", "--tune", str(_targets(tmp_path, 10.0))]) == 1
    captured = capsys.readouterr()
    out = captured.out
    for title in ("targets at the solution", "parameters (", "sensitivity at the solution"):
        assert title in out
    row = next(line for line in out.splitlines() if line.strip().startswith("mass, kg"))
    assert row.split()[-1] == "NO"
    row = next(line for line in out.splitlines() if "electronics_box_mass_kg" in line)
    assert "at a bound" in row and float(row.split()[3]) == pytest.approx(1.0, abs=2e-3)
    assert "evaluation 1 (step)" in captured.err  # a progress line per evaluation


@pytest.mark.parametrize(
    ("extra", "names"),
    [
        (["--out", "{tmp}/x.toml"], "--out"),
        (["--tune", "{tmp}/missing.toml"], "FILE"),
        (["--tune", "{targets}", "--variant", "note"], "--tune"),
        (["--tune", "{targets}", "--vtu", "{tmp}/m.vtu"], "--vtu"),
        (["--tune", "{targets}", "--out", "{targets}"], "--out"),
        (["--tune", "{targets}", "--mesh-size", "0"], "--mesh-size"),
        (["--tune", "{bad}"], "tune.parameters.strut_width_mm"),
    ],
)
def test_tune_refusals_exit_2_with_one_line(tmp_path, capsys, extra, names):
    targets = _targets(tmp_path, 13.5)
    bad = tmp_path / "bad.toml"
    bad.write_text(
        "[tune.parameters]\nstrut_width_mm = [20, 12]\n[tune.targets]\n"
        "mass_kg = {value = 14, tolerance = 0.1}\n"
    )
    argv = [a.format(tmp=tmp_path, targets=targets, bad=bad) for a in extra]
    assert main(["telescope", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("hexiso telescope: error: " + names), err


def test_unknown_variant_is_a_usage_error(capsys):
    assert main(["telescope", "--variant", "hubble"]) == 2
    assert "invalid choice: 'hubble'" in capsys.readouterr().err


def test_variant_option_replaces_the_files_variant(tmp_path, capsys):
    f = tmp_path / "t.toml"
    f.write_text('[telescope]\nvariant = "parametric"\nmesh_size_mm = 300\n')
    assert main(["telescope", str(f), "--variant", "note", "--modes", "1"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith("telescope FE model (note variant):") and "300 mm" in first
