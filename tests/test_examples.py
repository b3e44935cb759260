"""The examples and the documentation's API examples run and print the right numbers."""

from __future__ import annotations

import ast
import json
import math
import re
import runpy
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

from hexiso.cli import main
from hexiso.core import closed_form as cf
from hexiso.core.frames import rigid_mass_matrix
from hexiso.core.geometry import Hexapod

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

#: Note Table 5: the cubic hexapod of Table 4 with the reference payload, Hz (two decimals).
NOTE_TABLE5_HZ = (1.00, 1.00, 1.59, 2.34, 2.34, 2.90)
TABLE5_ABS = 0.005  # half the last printed digit of Table 5


def _floats(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"-?\d+(?:\.\d*)?(?:e[-+]?\d+)?", text)]


def _python_blocks(path: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", path.read_text(), flags=re.S)


def test_cubic_example_file_gives_note_table5(capsys):
    assert main(["modes", str(EXAMPLES / "cubic_hexapod.toml"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(out["frequencies_hz"], NOTE_TABLE5_HZ, atol=TABLE5_ABS)


def test_custom_payload_example(capsys):
    runpy.run_path(str(EXAMPLES / "custom_payload.py"), run_name="__main__")
    lines = capsys.readouterr().out.splitlines()
    cubic = [float(line.split()[0]) for line in lines[1:7]]
    kappa = float(lines[7].split("=")[1])
    # The cubic case solved here on its own: K = J^T k J (docs/theory.md, section 3) and
    # the rigid-body mass matrix of the example's instrument, a dense generalised
    # eigenproblem (not hexiso's modal analysis).
    J = Hexapod.cubic(0.25).jacobian()
    K = 2000.0 * J.T @ J
    inertia = [[1.10, 0.02, 0.0], [0.02, 1.25, 0.0], [0.0, 0.0, 0.90]]
    M = rigid_mass_matrix(40.0, [0.0, 0.0, 0.12], inertia)
    f = np.sqrt(sla.eigh(K, M, eigvals_only=True)) / (2 * math.pi)
    assert cubic == pytest.approx(f, abs=5e-4)  # printed to 3 decimals
    assert kappa == pytest.approx(f.max() / f.min(), abs=5e-4)
    assert cubic == pytest.approx([0.812, 0.827, 1.592, 2.699, 2.833, 3.249], abs=5e-4)
    H, hstar, h = _floats(lines[8])
    assert hstar == pytest.approx(h, abs=5e-5)  # the design's aim: h* at the CoM height
    # At h = h* the lateral pair decouples: omega_x^2 = 3 k D^2 / (m L^2)
    # (docs/theory.md, section 4).
    g = cf.geometry_terms(0.25, 0.45, 0.0, math.radians(60.0), 0.0)
    f_x = math.sqrt(3 * 2000.0 * g.D2 / (40.0 * (g.D2 + H**2))) / (2 * math.pi)
    modes = _floats(lines[9].split("coupling")[0])
    assert modes[0] == pytest.approx(f_x, abs=2e-3)  # H printed to 4 decimals


def test_custom_problem_reaches_rotational_isotropy(capsys):
    runpy.run_path(str(EXAMPLES / "custom_problem.py"), run_name="__main__")
    out = capsys.readouterr().out
    # h = h* with the rotational subset as objective: the three rotational modes can be
    # made equal (kappa of the subset = 1, docs/theory.md, section 4).
    kappa = float(re.search(r"kappa \(rotational modes\): ([0-9.]+)", out).group(1))
    assert kappa == pytest.approx(1.0, abs=1e-6)
    f = ast.literal_eval(re.search(r"frequencies \(Hz\): (\[.*\])", out).group(1))
    assert f[0] == pytest.approx(1.5, abs=1e-4)  # the band's lower edge (Band(1.5, 4.0))
    assert all(1.5 - 1e-4 <= x <= 4.0 for x in f)
    assert f[3:] == pytest.approx([f[3]] * 3, abs=1e-4)  # three equal rotational modes


def test_readme_python_example(capsys):
    blocks = _python_blocks(ROOT / "README.md")
    assert len(blocks) == 1, "README.md has one Python example"
    exec(compile(blocks[0], "README.md", "exec"), {})
    first, second = capsys.readouterr().out.split("\n", 1)
    np.testing.assert_allclose(_floats(first), NOTE_TABLE5_HZ, atol=TABLE5_ABS)
    z = ast.literal_eval(second.strip())
    # D-strut with N = K_B / K_A = 2 at its fixed point: peak 1 + 2/N = 2 at
    # f_z sqrt(2 (1 + N) / (2 + N)) (docs/response.md; DStrut.fixed_point).
    assert z["peak_magnitude"] == pytest.approx(2.0, rel=1e-6)
    assert z["peak_frequency_hz"] == pytest.approx(1.59 * math.sqrt(1.5), rel=5e-3)


def test_user_guide_python_examples(tmp_path, monkeypatch, capsys):
    # The user guide's API examples (the study example is run by tests/study/test_report.py).
    monkeypatch.chdir(tmp_path)
    blocks = [b for b in _python_blocks(ROOT / "docs" / "user-guide.md") if "run_study" not in b]
    assert len(blocks) == 2
    exec(compile(blocks[0], "docs/user-guide.md", "exec"), {})
    first = capsys.readouterr().out.splitlines()[0]
    np.testing.assert_allclose(_floats(first), NOTE_TABLE5_HZ, atol=TABLE5_ABS)
    exec(compile(blocks[1], "docs/user-guide.md", "exec"), {})
    lines = capsys.readouterr().out.splitlines()
    kappa = float(lines[0].split()[0])
    # note-di preset: H = H* and h = h* give kappa = sqrt(4 I_yy / I_zz) for the payload
    # (0.6, 0.6, 0.5) kg m^2 (docs/theory.md, section 4).
    assert kappa == pytest.approx(math.sqrt(4 * 0.6 / 0.5), rel=1e-6)
    rebuilt = _floats(lines[-1])
    assert rebuilt[0] == pytest.approx(1.0, abs=1e-6)  # the preset's 1 Hz lowest mode
    assert max(rebuilt) / min(rebuilt) == pytest.approx(kappa, rel=1e-6)


def test_budget_example_runs_with_its_three_sources(tmp_path, capsys):
    from hexiso.io.superelement import write_superelement_file
    from superelement_models import bench_reduced_model

    se = write_superelement_file(tmp_path / "bench.h5", bench_reduced_model())
    design = EXAMPLES / "budget" / "budget.toml"
    assert (
        main(["budget", str(design), "--superelement", str(se), "--points", "150", "--json"]) == 0
    )
    out = json.loads(capsys.readouterr().out)
    for conf in out["configurations"].values():
        assert set(conf["rms_arcsec"]) == {"total", "wheels", "cooler", "base"}
        rss = math.sqrt(sum(v**2 for k, v in conf["rms_arcsec"].items() if k != "total"))
        assert conf["rms_arcsec"]["total"] == pytest.approx(rss, rel=1e-12)


def test_hybrid_example_puts_the_hybrid_beside_the_adopted_design(capsys):
    # the built-in telescope at the CI mesh; the study of the same file: tests/study
    design = EXAMPLES / "hybrid" / "hybrid.toml"
    assert main(["budget", str(design), "--mesh-size", "60", "--points", "150", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)["configurations"]
    assert list(out) == ["none", "optimal", "hybrid", "cubic", "fsm"]
    hybrid = out["hybrid"]
    assert hybrid["isolator"]["strut_model"] == "active"
    assert set(hybrid["actuator_demand"]) == {"actuator_stroke", "actuator_force", "sensor_force"}
    assert hybrid["worst_los_arcsec"] < out["optimal"]["worst_los_arcsec"]


def test_attitude_example_runs_with_its_fine_guidance_sensor(capsys):
    # the built-in telescope at the CI mesh, the trade left out (its own test: tests/attitude)
    design = EXAMPLES / "attitude" / "attitude.toml"
    args = ["attitude", str(design), "--mesh-size", "60", "--no-trade", "--json"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["control"]["sensor"] == "telescope" and out["control"]["torque_bandwidth_hz"] == 5.0
    assert out["closed_loop_stable"] is True
    noise = [c["sensor_noise_los_arcsec"] for c in out["configurations"].values()]
    assert all(x > 0 for x in noise)  # the example's sensor noise reaches the line of sight


def test_montecarlo_example_spreads_around_its_nominal_design(capsys):
    design = EXAMPLES / "montecarlo" / "tolerances.toml"
    argv = ["montecarlo", str(design), "--samples", "4096", "--workers", "1", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    # the nominal design is note Table 4's: 1.00 Hz to 2.90 Hz (Table 5)
    nominal = Hexapod.symmetric(0.178, 0.178, 0.0, 120.0, 0.1259)
    M = rigid_mass_matrix(14.233, [0.0, 0.0, 0.03592], np.diag([0.19728, 0.19728, 0.20323]))
    J = nominal.jacobian()
    f = np.sqrt(sla.eigh(710.0 * J.T @ J, M, eigvals_only=True)) / (2 * math.pi)
    p = out["percentiles"]
    # tolerances of a few percent: the medians within 2 % of the nominal values, inside
    # the 1-99 % range
    for key, value in (("f1_hz", f[0]), ("f6_hz", f[-1]), ("kappa", f[-1] / f[0])):
        assert p[key]["p1"] < value < p[key]["p99"], key
        assert p[key]["p50"] == pytest.approx(value, rel=0.02), key
    req = out["requirement"]
    assert req["requirements"] == ["kappa <= 2.95", "f1_hz >= 0.9"]
    lo, hi = req["confidence_interval_95"]
    assert 0.0 < lo <= req["probability"] <= hi < 1.0


def test_own_design_example_runs_end_to_end(tmp_path, monkeypatch, capsys):
    """docs/user-guide.md, "Your own design": the OP4 file, its import, the budget and the
    study of examples/own_design, in a copy of the folder, run from elsewhere."""
    import shutil
    import sys

    folder = tmp_path / "own_design"
    shutil.copytree(EXAMPLES / "own_design", folder)
    monkeypatch.setattr(sys, "argv", ["make_op4.py", str(folder)])
    runpy.run_path(str(folder / "make_op4.py"), run_name="__main__")
    assert (folder / "telescope.op4").is_file()
    assert "wrote" in capsys.readouterr().out
    h5 = folder / "telescope.h5"
    layout = folder / "telescope_layout.toml"
    assert main(["superelement", "convert", str(layout), "--out", str(h5), "--json"]) == 0
    checks = json.loads(capsys.readouterr().out)
    assert checks["passed"] is True
    design = folder / "design.toml"
    argv = ["budget", str(design), "--superelement", str(h5), "--points", "300", "--json"]
    assert main(argv) == 0
    budget = json.loads(capsys.readouterr().out)
    assert list(budget["configurations"])[:2] == ["none", "design"]
    out = tmp_path / "report"
    assert main(["study", str(design), "--quick", "--out", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    first = lines.index("  isolators evaluated (the first is the one the verdict is about):")
    assert lines[first + 1].startswith("    your design: R_P = 250 mm")
    assert "c = 9.5 N s/m (as the design file gives them)" in lines[first + 1]
    assert "(reference)" in lines[first + 2] and "(reference)" in lines[first + 3]
    res = json.loads((out / "results.json").read_text())
    assert list(res["configurations"])[:2] == ["none", "design"]
    mine = res["configurations"]["design"]["isolator"]
    # the values of examples/own_design/design.toml
    assert (mine["payload_radius_m"], mine["height_m"]) == (0.25, 0.18)
    assert (mine["stiffness_n_per_m"], mine["damping_n_s_per_m"]) == (1200.0, 9.5)
    assert res["verdict"]["verdict_about"] == "design"
    # the guide quotes the verdict of this run for your design (a --quick run)
    guide = (ROOT / "docs" / "user-guide.md").read_text()
    section = guide[guide.index("## Your own design") :]
    quoted = re.search(
        r"\*\*meets with\s+>?\s*margin ([\d.]+)x\*\* \(([\d.e+-]+) arcsec\)", section
    )
    assert quoted is not None
    rms = res["verdict"]["rms_arcsec"]["design"]
    assert f"{rms:.2e}" == quoted.group(2)
    # the study and hexiso budget evaluate the same isolator, hard mount and reference
    for key in ("design", "none", "cubic"):
        worst = budget["configurations"][key]["worst_los_arcsec"]
        assert res["verdict"]["rms_arcsec"][key] == pytest.approx(worst, rel=0.02), key
    assert res["verdict"]["verdict"]["design"] == f"meets with margin {quoted.group(1)}x"


def test_robust_requirement_example_reads_its_tolerances() -> None:
    """examples/requirement/robust.toml: the default problem and its tolerances (the run
    itself, about a minute, is docs/requirement.md's measurement)."""
    from hexiso.io.document import DesignDocument
    from hexiso.requirement.robust import Tolerances

    doc = DesignDocument.load(EXAMPLES / "requirement" / "robust.toml")
    assert doc.requirement().defaulted
    spec = doc.uncertainty(None)
    assert spec is not None
    tol = Tolerances(spec)
    D, check = tol.deviations()
    assert D.shape[0] == 16 and check.shape[0] == 64
    assert {v.key for v in spec.variations} == {
        "struts.stiffness", "payload.mass", "hexapod.payload_joints", "hexapod.height",
        "payload.inertia",
    }  # fmt: skip
