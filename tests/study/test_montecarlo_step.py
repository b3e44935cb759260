"""The study's Monte Carlo section: ``[uncertainty]`` in the design file (docs/montecarlo.md)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from design_texts import CUBIC
from hexiso.cli import main
from hexiso.errors import ConfigError
from hexiso.study.inputs import load_inputs
from json_nulls import unexplained_nulls

STUDY = """
[study]
quick = true
telescope = false
jitter = false

[uncertainty]
samples = 4096
seed = 3
method = "sobol"

[uncertainty.vary]
"struts.stiffness" = { relative_sigma = 0.02, per_strut = true }

[uncertainty.requirements]
kappa = { max = 2.5 }
"""


@pytest.fixture(scope="module")
def mc_study(tmp_path_factory) -> tuple[Path, dict]:
    folder = tmp_path_factory.mktemp("mc")
    design = folder / "design.toml"
    design.write_text(CUBIC + STUDY)
    out = folder / "report"
    assert main(["study", str(design), "--out", str(out)]) == 0
    return out, json.loads((out / "results.json").read_text())


def test_the_study_adds_the_monte_carlo_of_the_adopted_design(mc_study) -> None:
    out, res = mc_study
    step = res["steps"]["montecarlo"]
    assert step["status"] == "ok"
    assert unexplained_nulls(res) == []  # no telescope: no verdict, left out
    n = step["numbers"]
    assert n["samples"] == 4096
    kappa = n["percentiles"]["kappa"]
    assert kappa["p1"] <= kappa["p50"] <= kappa["p99"]
    # the adopted design is the note-di optimum for the file's payload (note Table 5's):
    # with 2 % strut tolerances its kappa stays within a few percent of the nominal
    nominal = res["adopted_design"]["frequencies_hz"]
    assert kappa["p50"] == pytest.approx(nominal[-1] / nominal[0], rel=0.02)
    f1 = n["percentiles"]["f1_hz"]
    # f ~ sqrt(k): 2 % stiffness spread gives about 1 % frequency spread (first order)
    assert 0.002 < n["std"]["f1_hz"] / f1["p50"] < 0.02
    req = n["requirement"]
    assert 0.0 <= req["confidence_interval_95"][0] <= req["probability"] <= 1.0
    for name in ("montecarlo-percentiles.csv",):
        assert (out / "tables" / name).is_file()
    assert (out / "figures" / "montecarlo-histograms.png").stat().st_size > 1000
    assert "Monte Carlo of the adopted design" in (out / "report.md").read_text()


def test_without_an_uncertainty_section_or_a_budget_the_step_is_skipped(tmp_path) -> None:
    design = tmp_path / "design.toml"
    design.write_text(CUBIC + STUDY.split("[uncertainty]")[0])
    assert load_inputs(design).uncertainty is None
    out = tmp_path / "report"
    assert main(["study", str(design), "--out", str(out)]) == 0
    step = json.loads((out / "results.json").read_text())["steps"]["montecarlo"]
    assert step["status"] == "skipped"


def test_the_default_study_varies_the_adopted_design_under_default_tolerances(
    cli_report,
) -> None:
    # no [uncertainty]: the study's default tolerances (5 % per strut on stiffness and
    # on damping, 0.5 mm per joint coordinate) on the adopted design, through the budget
    from hexiso.study.steps.montecarlo import DEFAULT_QUICK_SAMPLES, DEFAULT_TOLERANCES

    res = json.loads((cli_report / "results.json").read_text())
    step = res["steps"]["montecarlo"]
    assert step["status"] == "ok"
    n = step["numbers"]
    assert n["samples"] == DEFAULT_QUICK_SAMPLES
    keys = {v[0] for v in DEFAULT_TOLERANCES}
    assert keys == {
        "struts.stiffness",
        "struts.damping",
        "hexapod.payload_joints",
        "hexapod.base_joints",
    }
    worst = n["percentiles"]["worst_los_arcsec"]
    assert worst["p1"] <= worst["p50"] <= worst["p99"]
    # the nominal sample is the budget step's worst case of the adopted design
    budget = res["steps"]["budget"]["numbers"]["configurations"]["optimal"]
    assert n["nominal"]["worst_los_arcsec"] == pytest.approx(budget["worst_los_arcsec"], rel=1e-9)
    # the verdict carries that p99, and says which tolerances
    tol = res["steps"]["verdict"]["numbers"]["tolerances"]
    assert tol["p99_worst_los_arcsec"] == worst["p99"]
    assert tol["samples"] == DEFAULT_QUICK_SAMPLES and tol["default"] is True
    report = (cli_report / "report.md").read_text()
    assert "p99 under tolerances" in report
    assert "The study's default tolerances (struts.stiffness 5 % per strut" in report
    assert "give one to state yours" in report


def test_a_bad_uncertainty_key_stops_the_study_before_any_work(tmp_path, capsys) -> None:
    design = tmp_path / "design.toml"
    design.write_text(CUBIC + STUDY.replace('"struts.stiffness"', '"struts.colour"'))
    with pytest.raises(ConfigError):
        load_inputs(design)
    assert main(["study", str(design), "--out", str(tmp_path / "r")]) == 2
    assert "Traceback" not in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_the_percentiles_are_those_of_the_samples(mc_study) -> None:
    _, res = mc_study
    n = res["steps"]["montecarlo"]["numbers"]
    p = n["percentiles"]["f6_hz"]
    assert list(p) == ["p1", "p5", "p50", "p95", "p99"]
    assert np.all(np.diff([p[k] for k in p]) >= 0)
