"""Step ``requirement``: design to the requirement (docs/requirement.md).

The isolator that minimises the budget's worst case (the budget step's sources, bus and
telescope), over the design file's ``[design]`` (``objective = "budget"``) or the default
problem, beside the designs the study evaluates: the optimum's full budget (the general
path), the references evaluated by the same constraints, and the non-dominated designs of
the global sample (worst case against the lowest isolator mode).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from hexiso.study.step import Skipped, StepContext
from hexiso.study.steps.budget import BudgetResult

if TYPE_CHECKING:
    from hexiso.requirement import Evaluation, RequirementProblem, RequirementResult
    from hexiso.services.requirement import RequirementRun

__all__ = ["OPTIMUM_KEY", "RequirementStepResult", "requirement_step", "search_key"]

#: The configuration key of the budget-optimal design in the study's tables.
OPTIMUM_KEY = "budget_optimal"


@dataclass(frozen=True, eq=False)
class RequirementStepResult:
    """The design to the requirement.

    Attributes
    ----------
    run : RequirementRun
        The search, the references, the optimum's full budget
        (:class:`hexiso.services.requirement.RequirementRun`).
    budget : BudgetResult
        The budget step's (its sources and configurations).
    labels : dict of str to str
        Each design's label, the optimum's under :data:`OPTIMUM_KEY`.
    sampled_front : list of Evaluation
        The non-dominated designs of all the search evaluated (lowest mode up, worst case
        down), those meeting the constraints other than the lowest mode's.
    defaulted : bool
        Whether the problem is the default one (no ``[design]`` in the file).
    """

    run: RequirementRun
    budget: BudgetResult
    labels: dict[str, str]
    sampled_front: list[Evaluation] = field(default_factory=list)
    defaulted: bool = True


def search_key(budget: BudgetResult, problem: RequirementProblem) -> dict[str, Any]:
    """The model-cache key of a search: the coupled models and optics, the sources, the
    bus, the budget's settings, the problem, the library versions."""
    from hexiso.infra.cache import jsonable, library_versions

    return {
        "analysis": jsonable(budget.jitter.analysis),
        "inputs": jsonable(budget.inputs),
        "problem": jsonable(problem),
        "versions": library_versions("numpy", "scipy"),
    }


def requirement_step(
    ctx: StepContext, budget: BudgetResult | Skipped
) -> RequirementStepResult | Skipped:
    """The budget-optimal passive isolator beside the study's designs."""
    spec = ctx.inputs.requirement
    if isinstance(budget, Skipped):
        return Skipped("Designing to the requirement needs the budget step.")
    if spec is None:
        return Skipped(
            "The design file's [design] is an isotropy problem (the optimisation step's); "
            'objective = "budget" designs to the requirement.'
        )
    from hexiso.requirement.search import (
        optimize_budget,
        result_from_arrays,
        result_to_arrays,
        sampled_front,
    )
    from hexiso.services.requirement import run_requirement, setup_of
    from hexiso.study.steps.montecarlo import budget_los_of
    from hexiso.uncertainty.executor import make_executor

    jitter = budget.jitter
    refs = dict(jitter.configurations)
    first = jitter.first
    name = "design" if ctx.inputs.path is None else ctx.inputs.path.name
    setup = setup_of(spec, refs, budget_los_of(budget, first), ctx.inputs.attitude, name)
    p = setup.evaluator.problem
    ctx.say(f"design to the requirement: {p.samples} sampled designs, then COBYLA")
    ev = setup.evaluator

    def build() -> RequirementResult:
        executor = make_executor(1 if ctx.settings.quick else None)
        try:
            return optimize_budget(ev, executor, progress=ctx.say)
        finally:
            executor.shutdown()

    with ctx.timer("design to the requirement"):
        result = ctx.inputs.model_cache.get_or_build(
            "requirement", search_key(budget, p), build, result_to_arrays,
            lambda arrays: result_from_arrays(arrays, ev),
        ).value  # fmt: skip
        run = run_requirement(setup, result=result, progress=ctx.say)
    labels = {OPTIMUM_KEY: "budget-optimal design (designed to the requirement)"}
    labels.update({k: c.label for k, c in refs.items()})
    front = sampled_front([*run.result.sample, *run.result.local])
    return RequirementStepResult(run, budget, labels, front, spec.defaulted)
