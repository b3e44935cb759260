"""``hexiso optimize FILE --objective budget``: the user's budget (tests/user_case.py: their
telescope file, wheels, cryocooler, bus and isolator), their geometry fixed but for the
base radius, the struts' stiffness and damping varied under a lowest-mode bound."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest

from hexiso.cli import main
from hexiso.io.config import load_design
from user_case import write_user_case

DESIGN = """
[design]
objective = "budget"
samples = 8
max_evaluations = 25

[design.variables]
base_radius = [0.25, 0.4]
stiffness = [300.0, 3000.0]
damping = [1.0, 30.0]

[design.constraints]
min_isolator_hz = 1.5
strut_length_m = [0.1, 0.5]
"""


@pytest.fixture(scope="module")
def optimised(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict, Path, Path]:
    folder = tmp_path_factory.mktemp("optimize-budget")
    case = write_user_case(folder, "opt.toml", extra=DESIGN)
    out = folder / "out"
    argv = ["optimize", str(case.budget), "--superelement", str(case.superelement), "--json",
            "--out", str(out), "--workers", "1", "--pareto", "2"]  # fmt: skip
    assert main(argv) == 0
    return (
        case.budget,
        json.loads((out / "budget-optimal.json").read_text()),
        out,
        case.superelement,
    )


def test_the_optimum_meets_its_constraints_and_beats_the_file_design(optimised) -> None:
    _, r, _, _ = optimised
    assert r["status"] == "optimal"
    best = r["best"]
    assert best["feasible"] and all(c["met"] for c in best["constraints"].values())
    assert set(best["constraints"]) == {"min_isolator_hz", "strut_length_m"}
    yours = r["references"]["design"]
    assert yours["label"] == "your design"
    assert best["worst_los_arcsec"] <= yours["worst_los_arcsec"]
    # the variables not varied are the file's own
    assert best["values"]["payload_radius"] == 0.25 and best["values"]["height"] == 0.18
    assert r["full_budget_check"]["relative_difference"] <= 1e-9
    # --pareto 2: the front, each point on or above its bound, drawn
    front = r["front"]
    assert 1 <= len(front) <= 2
    assert all(f["lowest_isolator_hz"] >= f["min_isolator_hz"] * (1 - 1e-6) for f in front)
    worst = [f["worst_los_arcsec"] for f in front]
    assert worst == sorted(worst) and front[0]["min_isolator_hz"] == pytest.approx(1.5)


def test_the_written_design_gives_the_same_budget(optimised, capsys) -> None:
    """The written [hexapod] and [struts] in place of the file's: ``hexiso budget`` of that
    file gives the optimum's worst case (the general path, every configuration)."""
    path, r, out, se = optimised
    written = tomllib.loads((out / "budget-optimal.toml").read_text())
    load_design(out / "budget-optimal.toml")  # a design file every command loads
    assert (out / "front.png").stat().st_size > 10_000
    text = path.read_text()
    text = text[: text.index("[design]")]  # the file's sources, bus and telescope
    for name in ("hexapod", "struts"):
        start = text.index(f"[{name}]")
        end = text.find("\n[", start + 1)
        body = "".join(f"{k} = {v!r}\n" for k, v in written[name].items() if k != "model")
        text = text[:start] + f"[{name}]\n" + body + (text[end:] if end >= 0 else "")
    again = path.parent / "again.toml"
    again.write_text(text.replace("'", '"'))
    capsys.readouterr()
    assert main(["budget", str(again), "--superelement", str(se), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)["configurations"]["design"]
    assert got["worst_los_arcsec"] == pytest.approx(r["best"]["worst_los_arcsec"], rel=1e-9)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (
            ("stiffness = [300.0, 3000.0]", "stiffness = [-1.0, 3000.0]"),
            "design.variables.stiffness",
        ),
        (("stiffness = [300.0, 3000.0]", "gain = [1.0, 3.0]"), "design.variables.gain"),
        (
            ("min_isolator_hz = 1.5", "min_isolator_hz = 1.5\nmin_isolator_factor = 10.0"),
            "design.constraints.min_isolator_factor",  # both: refused
        ),
        (("min_isolator_hz = 1.5", "decouple = true"), "design.constraints.decouple"),
        (
            ("min_isolator_hz = 1.5", "min_isolator_hz = 1.5\nmax_decoupling_m = -1.0"),
            "design.constraints.max_decoupling_m",
        ),
        (("samples = 8", "samples = 2"), "design.samples"),
    ],
)
def test_bad_designs_exit_2_naming_the_key(tmp_path, capsys, change, field) -> None:
    case = write_user_case(tmp_path, "bad.toml", extra=DESIGN.replace(*change))
    argv = ["optimize", str(case.budget), "--superelement", str(case.superelement)]
    assert main([*argv, "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert field in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()
