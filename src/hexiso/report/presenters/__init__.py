"""One presenter per step result: result -> :class:`~hexiso.report.document.Presentation`.

A presenter is ``present(result, ctx) -> Presentation`` with ``ctx`` a
:class:`PresentContext`. :func:`default_presenters` maps each result type of the default
steps to its presenter; a user step's result is presented by a presenter passed to
:func:`hexiso.report.present_study` (keyed by the result's type), or is a
``Presentation`` itself.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from hexiso.errors import InputError
from hexiso.report.document import Presentation
from hexiso.report.presenters.attitude import present_attitude
from hexiso.report.presenters.budget import present_budget
from hexiso.report.presenters.common import PresentContext
from hexiso.report.presenters.cubic import present_cubic
from hexiso.report.presenters.imported_telescope import present_imported_telescope
from hexiso.report.presenters.jitter import present_jitter
from hexiso.report.presenters.montecarlo import present_montecarlo
from hexiso.report.presenters.optimisation import present_optimisation
from hexiso.report.presenters.requirement import present_requirement
from hexiso.report.presenters.summary import present_summary
from hexiso.report.presenters.telescope import present_telescope
from hexiso.report.presenters.transmissibility import present_transmissibility
from hexiso.report.presenters.verdict import present_verdict
from hexiso.report.presenters.wavefront import present_wavefront
from hexiso.study.step import Skipped
from hexiso.study.steps import (
    AttitudeStepResult,
    BudgetResult,
    CubicResult,
    ImportedTelescopeResult,
    JitterResult,
    MonteCarloStepResult,
    OptimisationResult,
    RequirementStepResult,
    SummaryResult,
    TelescopeResult,
    TransmissibilityResult,
    VerdictResult,
    WavefrontStepResult,
)

__all__ = [
    "PresentContext",
    "Presenter",
    "default_presenters",
    "present_result",
]

#: ``present(result, ctx) -> Presentation``.
Presenter = Callable[[Any, PresentContext], Presentation]


def default_presenters() -> dict[type, Presenter]:
    """A new mapping of each default step's result type to its presenter."""
    return {
        TelescopeResult: present_telescope,
        ImportedTelescopeResult: present_imported_telescope,
        CubicResult: present_cubic,
        OptimisationResult: present_optimisation,
        TransmissibilityResult: present_transmissibility,
        JitterResult: present_jitter,
        BudgetResult: present_budget,
        WavefrontStepResult: present_wavefront,
        MonteCarloStepResult: present_montecarlo,
        AttitudeStepResult: present_attitude,
        RequirementStepResult: present_requirement,
        SummaryResult: present_summary,
        VerdictResult: present_verdict,
    }


def present_result(
    name: str, result: object, ctx: PresentContext, presenters: Mapping[type, Presenter]
) -> Presentation:
    """The presentation of one step's result.

    A :class:`~hexiso.study.step.Skipped` result is shown as its reason, a
    ``Presentation`` as it is; any other result needs a presenter for its type.

    Raises
    ------
    InputError
        When no presenter is known for the result's type.
    """
    if isinstance(result, Presentation):
        return result
    if isinstance(result, Skipped):
        return Presentation("skipped", (result.reason,))
    for cls in type(result).__mro__:
        if cls in presenters:
            return presenters[cls](result, ctx)
    raise InputError(
        f"step {name!r}",
        type(result).__name__,
        "a Presentation, or a result type with a presenter (present_study(..., presenters=))",
    )
