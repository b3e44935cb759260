"""The typed step API: a user step, its presenter, and the line of sight without its inputs."""

from __future__ import annotations

import math
from dataclasses import FrozenInstanceError, dataclass

import numpy as np
import pytest

from hexiso.errors import HexisoError, InputError
from hexiso.report import Check, Presentation, Table, present_study
from hexiso.study import (
    CubicResult,
    JitterResult,
    Step,
    StepContext,
    default_steps,
    load_inputs,
    run_study,
)


@dataclass(frozen=True)
class MyResult:
    """A user step's result."""

    f1: float


def _mine(ctx: StepContext, cubic: CubicResult) -> MyResult:
    ctx.say("working")
    with ctx.timer("inner"):
        f1 = float(cubic.design.system().modes().frequencies_hz[0])  # real work
    return MyResult(f1)


def _present_mine(result: MyResult, ctx: object) -> Presentation:
    return Presentation(
        numbers={"f1": result.f1},
        tables=(Table("mine", "My table", ("a",), ((1,),), "Hz"),),
        checks=(Check("f1 near 1 Hz", math.isclose(result.f1, 1.0, abs_tol=0.01)),),
        highlights=("mine done",),
    )


def _steps(*names: str) -> list[Step]:
    return [s for s in default_steps() if s.name in names]


def test_custom_step_api_and_progress(capsys: pytest.CaptureFixture[str]) -> None:
    seen: list[tuple[str, str]] = []
    mine = Step("mine", "My step", _mine, needs=("cubic",))
    inputs = load_inputs(None, quick=True)
    # The cubic step is not listed: the runner adds it before the step that needs it.
    study = run_study(inputs, [mine, *_steps("summary")], progress=lambda s, m: seen.append((s, m)))
    assert [r.step.name for r in study.records] == ["cubic", "mine", "summary"]
    assert ("mine", "working") in seen
    rec = study.record("mine")
    assert rec.result.f1 == pytest.approx(1.0, abs=0.01)  # note Table 5: 1.00 Hz
    with pytest.raises(FrozenInstanceError):
        rec.result.f1 = 2.0  # type: ignore[misc]
    # The stage did real work and lies inside the step's time.
    assert 0 < rec.timings["inner"] <= rec.seconds
    report = present_study(study, {MyResult: _present_mine})
    assert report.step("mine").presentation.numbers["f1"] == rec.result.f1
    assert "mine done" in report.step("summary").presentation.numbers["highlights"]
    # Without a presenter for its type, a user result is a clear error.
    with pytest.raises(HexisoError, match="presenter"):
        present_study(study)
    # Used as a library without a callback: nothing is printed.
    capsys.readouterr()
    run_study(inputs, _steps("cubic"))
    assert capsys.readouterr() == ("", "")
    with pytest.raises(InputError, match="unique"):
        run_study(inputs, [mine, mine])


def test_a_step_may_return_a_presentation() -> None:
    def direct(ctx: StepContext, cubic: CubicResult) -> Presentation:
        return Presentation(numbers={"f6": float(cubic.frequencies_hz[-1])})

    study = run_study(load_inputs(None, quick=True), [Step("d", "D", direct, needs=("cubic",))])
    n = present_study(study).step("d").presentation.numbers
    assert n["f6"] == pytest.approx(2.90, abs=0.005)  # note Table 5: 2.90 Hz


@pytest.fixture(scope="module")
def jitter_alone():
    """Only the jitter step: the runner adds the telescope, the adopted design is its own."""
    return run_study(load_inputs(None, quick=True), _steps("jitter"))


def test_jitter_step_alone(jitter_alone) -> None:
    assert [r.step.name for r in jitter_alone.records] == ["telescope", "jitter"]
    res = jitter_alone.result("jitter")
    assert isinstance(res, JitterResult) and res.adopted_source == "own"
    tel = jitter_alone.record("telescope")
    assert tel.seconds > 0 and tel.timings["mesh and assembly"] > 0
    assert 0 < sum(tel.timings.values()) <= tel.seconds
    p = present_study(jitter_alone).step("jitter").presentation
    assert p.numbers["adopted_design_source"] == "own"
    assert {c.name for c in p.checks if not c.passed} == set()


def test_jitter_fallback_is_the_optimisation_steps_design(jitter_alone) -> None:
    """The fallback isolator equals the optimisation step's adopted design (both for the
    telescope model's mass properties)."""
    study = run_study(jitter_alone.inputs, _steps("telescope", "optimisation"))
    adopted = study.result("optimisation").adopted_design
    own = jitter_alone.result("jitter").isolators["optimal"]
    assert np.allclose(own.hexapod.payload_joints, adopted.hexapod.payload_joints, atol=1e-12)
    assert np.allclose(own.hexapod.base_joints, adopted.hexapod.base_joints, atol=1e-12)
    assert np.allclose(own.stiffness, adopted.stiffness, rtol=1e-12)


def test_study_without_the_optimisation_step(jitter_alone) -> None:
    """Every other default step runs when the optimisation step is removed."""
    steps = [s for s in default_steps() if s.name not in ("optimisation", "telescope")]
    study = run_study(jitter_alone.inputs, steps)
    names = [r.step.name for r in study.records]
    assert names == [
        "cubic",
        "transmissibility",
        "telescope",
        "jitter",
        "budget",
        "wavefront",
        "montecarlo",
        "attitude",
        "requirement",
        "summary",
        "verdict",
    ]
    assert study.result("jitter").adopted_source == "own"
    report = present_study(study)
    los_alone = present_study(jitter_alone).step("jitter").presentation.numbers["line_of_sight"]
    assert report.step("jitter").presentation.numbers["line_of_sight"] == los_alone
    assert set(report.step("verdict").presentation.numbers["rms_arcsec"]) == {
        "none",
        "optimal",
        "cubic",
        "fsm",
        "budget_optimal",
    }
    assert report.step("summary").presentation.numbers["checks_failed"] == []
