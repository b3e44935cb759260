"""The study's step "Design to the requirement" (the quick study of the session,
tests/study/conftest.py): the default problem, the budget-optimal design beside the
adopted and the cubic ones, the verdict's rows and pictures, the design file."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hexiso.io.config import load_design
from hexiso.report.presenters.verdict import _los_rows
from hexiso.study.steps.requirement import OPTIMUM_KEY
from hexiso.study.steps.verdict import Verdict


def _results(cli_report: Path) -> dict:
    return json.loads((cli_report / "results.json").read_text())


def test_the_budget_optimal_design_meets_its_constraints_below_the_adopted(cli_report) -> None:
    r = _results(cli_report)
    n = r["steps"]["requirement"]["numbers"]
    assert n["status"] == "optimal"
    best = n["best"]
    assert set(best["constraints"]) == {"min_isolator_hz", "min_damping_ratio"}
    assert all(c["met"] for c in best["constraints"].values())
    # the default bound: 10 x the default attitude bandwidth (0.1 Hz)
    assert best["constraints"]["min_isolator_hz"]["limit"] == pytest.approx(1.0)
    adopted = n["references"]["optimal"]
    # the search starts beside the adopted design: it can only do better
    assert best["worst_los_arcsec"] <= adopted["worst_los_arcsec"]
    # the adopted design here is the budget step's own configuration, evaluated again
    budget = r["steps"]["budget"]["numbers"]["configurations"]["optimal"]
    assert adopted["worst_los_arcsec"] == pytest.approx(budget["worst_los_arcsec"], rel=1e-9)
    assert n["full_budget_check"]["relative_difference"] <= 1e-9
    assert best["values"]["payload_radius"] == 0.178  # R_P is the telescope's


def test_the_verdict_ranks_the_designs(cli_report) -> None:
    v = _results(cli_report)["steps"]["verdict"]["numbers"]
    assert OPTIMUM_KEY in v["rms_arcsec"]
    designs = {k: x for k, x in v["rms_arcsec"].items() if k not in ("none", "fsm")}
    assert v["largest_margin"]["configuration"] == min(designs, key=designs.get)
    for name in ("requirement-speed", "requirement-front"):
        assert (cli_report / "figures" / f"{name}.png").is_file()
    written = load_design(cli_report / "designs" / "budget-optimal.toml")
    best = _results(cli_report)["steps"]["requirement"]["numbers"]["best"]["values"]
    assert float(written.struts.k[0]) == pytest.approx(best["stiffness"], rel=1e-12)


def _verdict(rms: dict[str, float], **kwargs: object) -> Verdict:
    return Verdict(rms, 0.007, "", (0.1, 1000.0), {}, {}, labels={k: k for k in rms}, **kwargs)  # type: ignore[arg-type]


def test_the_largest_margin_leaves_out_the_hard_mount_and_the_fsm() -> None:
    v = _verdict({"none": 1e-4, "optimal": 5e-3, "cubic": 2e-3, "fsm": 1e-3})
    assert v.largest_margin == "cubic"
    assert _verdict({"optimal": 8e-3, "cubic": 9e-3}).largest_margin is None
    rows = _los_rows(_verdict({"optimal": 8e-3}))
    assert not any("largest margin" in r[0] for r in rows)  # none meets it
    rows = _los_rows(_verdict({"optimal": 5e-3, "cubic": 2e-3}))
    assert [r[0] for r in rows] == ["RMS LOS, optimal", "RMS LOS, cubic (largest margin)"]


def test_an_infeasible_design_to_the_requirement_is_said_not_ranked() -> None:
    v = _verdict({"optimal": 5e-3}, requirement_missed=("min_isolator_hz",))
    rows = _los_rows(v)
    (row,) = [r for r in rows if r[0] == "design to the requirement"]
    assert row[1] == "infeasible" and "min_isolator_hz" in row[3]
    assert not np.isnan(v.rms_arcsec["optimal"])
