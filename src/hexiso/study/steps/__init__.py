"""The steps of the note's study, one module each; :func:`default_steps` lists them."""

from __future__ import annotations

from collections.abc import Iterator

from hexiso.study.inputs import StudyInputs
from hexiso.study.step import Step, StepContext
from hexiso.study.steps.attitude import AttitudeStepResult, attitude_step
from hexiso.study.steps.budget import BudgetResult, budget_step
from hexiso.study.steps.cubic import CubicResult, cubic_step
from hexiso.study.steps.jitter import JitterResult, jitter_step
from hexiso.study.steps.montecarlo import MonteCarloStepResult, montecarlo_step
from hexiso.study.steps.optimisation import (
    MountedMass,
    OptimisationResult,
    optimisation_step,
    optimisation_warm,
)
from hexiso.study.steps.requirement import RequirementStepResult, requirement_step
from hexiso.study.steps.summary import SummaryResult, summary_step
from hexiso.study.steps.telescope import (
    ImportedTelescopeResult,
    TelescopeResult,
    mass_properties_of,
    telescope_step,
)
from hexiso.study.steps.transmissibility import TransmissibilityResult, transmissibility_step
from hexiso.study.steps.verdict import VerdictResult, verdict_step
from hexiso.study.steps.wavefront import WavefrontStepResult, wavefront_step

__all__ = [
    "AttitudeStepResult",
    "BudgetResult",
    "CubicResult",
    "ImportedTelescopeResult",
    "JitterResult",
    "MonteCarloStepResult",
    "OptimisationResult",
    "RequirementStepResult",
    "SummaryResult",
    "TelescopeResult",
    "TransmissibilityResult",
    "VerdictResult",
    "WavefrontStepResult",
    "attitude_step",
    "budget_step",
    "cubic_step",
    "default_steps",
    "jitter_step",
    "montecarlo_step",
    "optimisation_step",
    "optimisation_warm",
    "requirement_step",
    "results_ahead",
    "summary_step",
    "telescope_step",
    "transmissibility_step",
    "verdict_step",
    "wavefront_step",
]


def default_steps() -> tuple[Step, ...]:
    """The steps of the note's study, in order (see :mod:`hexiso.study`)."""
    return (
        Step("telescope", "The telescope finite-element model", telescope_step),
        Step(
            "cubic",
            "The cubic hexapod of note Table 4 against note Table 5",
            cubic_step,
        ),
        Step(
            "optimisation",
            "The two optimisations against note Tables 1 and 2",
            optimisation_step,
            uses=("cubic", "telescope"),
            warm=optimisation_warm,
        ),
        Step(
            "transmissibility",
            "Isolator transmissibility: the adopted and the cubic design",
            transmissibility_step,
            uses=("optimisation",),
        ),
        Step(
            "jitter",
            "Line of sight with and without the isolator (note Fig. 5)",
            jitter_step,
            needs=("telescope",),
            uses=("optimisation",),
        ),
        Step(
            "budget",
            "Jitter budget: disturbance sources through the bus to the line of sight",
            budget_step,
            needs=("jitter",),
        ),
        Step(
            "wavefront",
            "Wavefront error and image quality",
            wavefront_step,
            uses=("budget", "telescope"),
        ),
        Step(
            "montecarlo",
            "Monte Carlo: the evaluated design under its tolerances",
            montecarlo_step,
            uses=("optimisation", "budget"),
        ),
        Step(
            "attitude",
            "The isolation / attitude-control trade",
            attitude_step,
            uses=("budget",),
        ),
        Step(
            "requirement",
            "Design to the requirement",
            requirement_step,
            uses=("budget",),
        ),
        Step(
            "summary",
            "Summary: what improved, by how much, over which band",
            summary_step,
            uses=("cubic", "optimisation", "transmissibility"),
        ),
        Step(
            "verdict",
            "Verdict",
            verdict_step,
            uses=("optimisation", "jitter", "budget", "montecarlo", "attitude", "requirement"),
        ),
    )


def results_ahead(inputs: StudyInputs) -> Iterator[tuple[str, object]]:
    """The results of the default steps that need no telescope modes (``cubic``,
    ``optimisation``, ``transmissibility``), computed as the study computes them, the
    telescope step's part from its mass properties (:class:`MountedMass`,
    :func:`~hexiso.study.steps.telescope.mass_properties_of`).

    For work ahead of the study in the warm-up's process (the report's figures of those
    steps, :func:`hexiso.report.ahead.figures_ahead`): the study's own results are equal
    to these when its steps are the default ones.

    Parameters
    ----------
    inputs : StudyInputs

    Yields
    ------
    (str, object)
        Each step's name and result, in the study's order.
    """
    cubic = cubic_step(StepContext(inputs, "cubic"))
    yield "cubic", cubic
    mass = mass_properties_of(inputs)
    telescope = None if mass is None else MountedMass(mass)
    optimisation = optimisation_step(StepContext(inputs, "optimisation"), cubic, telescope)
    yield "optimisation", optimisation
    yield (
        "transmissibility",
        transmissibility_step(StepContext(inputs, "transmissibility"), optimisation),
    )
