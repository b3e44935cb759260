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
    from hexiso.requirement import Evaluation, FrontPoint, RequirementProblem, RequirementResult
    from hexiso.services.requirement import RequirementRun

__all__ = ["OPTIMUM_KEY", "RequirementStepResult", "requirement_step", "search_key"]

#: The configuration key of the budget-optimal design in the study's tables.
OPTIMUM_KEY = "budget_optimal"
#: The study's front: its points and each point's local evaluations (none in the quick
#: study).
FRONT = (4, 20)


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
        down), those meeting the constraints other than the lowest mode's; the front of
        the lowest-mode bound is ``run.front`` (:data:`FRONT`).
    defaulted : bool
        Whether the problem is the default one (no ``[design]`` in the file).
    """

    run: RequirementRun
    budget: BudgetResult
    labels: dict[str, str]
    sampled_front: list[Evaluation] = field(default_factory=list)
    defaulted: bool = True


def search_key(
    budget: BudgetResult, problem: RequirementProblem, front: tuple[int, int] | None
) -> dict[str, Any]:
    """The model-cache key of a search and its front (``front``: its points and each
    point's evaluations; None: none): the coupled models and optics, the sources, the
    bus, the budget's settings, the problem, the library versions."""
    from hexiso.infra.cache import jsonable, library_versions

    return {
        "analysis": jsonable(budget.jitter.analysis),
        "inputs": jsonable(budget.inputs),
        "problem": jsonable(problem),
        "front": None if front is None else list(front),
        "versions": library_versions("numpy", "scipy"),
    }


def requirement_step(
    ctx: StepContext, budget: BudgetResult | Skipped | None = None
) -> RequirementStepResult | Skipped:
    """The budget-optimal passive isolator beside the study's designs."""
    spec = ctx.inputs.requirement
    if budget is None or isinstance(budget, Skipped):
        return Skipped("Designing to the requirement needs the budget step.")
    if spec is None:
        return Skipped(
            "The design file's [design] is an isotropy problem (the optimisation step's); "
            'objective = "budget" designs to the requirement.'
        )
    from hexiso.requirement.search import (
        front_from_arrays,
        optimize_budget,
        pareto_front,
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
    from hexiso.services.requirement import design_values

    iso = refs[first].isolator
    if design_values(iso.hexapod, iso.struts) is None:
        return Skipped(
            f"Designing to the requirement varies a symmetric hexapod on six equal "
            f"spring-damper struts; {refs[first].label} is not one ({iso.struts.describe()})."
        )
    setup = setup_of(spec, refs, budget_los_of(budget, first), ctx.inputs.attitude, name)
    p = setup.evaluator.problem
    ctx.say(f"design to the requirement: {p.samples} sampled designs, then COBYLA")
    ev = setup.evaluator
    points, per_point = FRONT

    def build() -> tuple[RequirementResult, list[FrontPoint]]:
        executor = make_executor(1 if ctx.settings.quick else None)
        try:
            result = optimize_budget(ev, executor, progress=ctx.say)
        finally:
            executor.shutdown()
        if ctx.settings.quick:  # the quick study shows the evaluated designs only
            return result, []
        front = pareto_front(ev, points, sample=result.evaluated, evaluations=per_point,
                             progress=ctx.say)  # fmt: skip
        return result, front

    with ctx.timer("design to the requirement"):
        result, front = ctx.inputs.model_cache.get_or_build(
            "requirement", search_key(budget, p, None if ctx.settings.quick else FRONT), build,
            lambda v: result_to_arrays(*v),
            lambda a: (result_from_arrays(a, ev), front_from_arrays(a, ev)),
        ).value  # fmt: skip
        run = run_requirement(setup, result=result, front=front, progress=ctx.say)
    labels = {OPTIMUM_KEY: "budget-optimal design"}
    labels.update({k: c.label for k, c in refs.items()})
    evaluated = sampled_front(run.result.evaluated)
    return RequirementStepResult(run, budget, labels, evaluated, spec.defaulted)
