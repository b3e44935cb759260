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

import numpy as np

from hexiso.study.step import Skipped, StepContext
from hexiso.study.steps.budget import BudgetResult

if TYPE_CHECKING:
    from hexiso.requirement import Evaluation, FrontPoint, RequirementProblem, RequirementResult
    from hexiso.services.requirement import RequirementRun

__all__ = [
    "HYBRID_OPTIMUM_KEY",
    "OPTIMUM_KEY",
    "RequirementStepResult",
    "hybrid_problem",
    "requirement_step",
    "search_key",
]

#: The configuration key of the budget-optimal design in the study's tables.
OPTIMUM_KEY = "budget_optimal"
#: The key of the budget-optimal hybrid (with ``[control]``).
HYBRID_OPTIMUM_KEY = "budget_optimal_hybrid"
#: The hybrid's search: its sample and its local evaluations (quick study: half), the
#: gain's bounds as factors of the study's hybrid gain.
HYBRID_SEARCH = (8, 40)
HYBRID_GAIN_SPAN = 100.0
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
    hybrid : RequirementRun or None
        With ``[control]``: the budget-optimal hybrid (:func:`hybrid_problem`: the
        budget-optimal design's geometry, its struts' stiffness and damping and the loop's
        gain varied), beside the study's designs and the study's own hybrid.
    """

    run: RequirementRun
    budget: BudgetResult
    labels: dict[str, str]
    sampled_front: list[Evaluation] = field(default_factory=list)
    defaulted: bool = True
    hybrid: RequirementRun | None = None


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
    kind = spec.kind
    if spec.hybrid and ctx.inputs.hybrid is None:
        return Skipped('[design] isolator = "hybrid" needs a [control] section.')
    if design_values(iso.hexapod, iso.struts, kind=kind) is None:
        struts = {"passive": "spring-damper struts", "d-strut": "D-struts"}.get(kind, "struts")
        return Skipped(
            f"Designing to the requirement varies a symmetric hexapod on six equal "
            f"{struts}; {refs[first].label} is not one ({iso.struts.describe()})."
        )
    loop = ctx.inputs.hybrid if spec.hybrid else None
    setup = setup_of(spec, refs, budget_los_of(budget, first), ctx.inputs.attitude, name, loop=loop)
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
    hybrid = _hybrid_run(ctx, run, budget) if run.result.status == "optimal" else None
    if hybrid is not None:
        labels[HYBRID_OPTIMUM_KEY] = "budget-optimal hybrid"
    return RequirementStepResult(run, budget, labels, evaluated, spec.defaulted, hybrid)


def hybrid_problem(
    problem: RequirementProblem, best: Evaluation, gain: float, corner_hz: float, quick: bool
) -> RequirementProblem:
    """The hybrid's problem: ``problem``'s constraints, the geometry of its optimum
    ``best``, the struts' stiffness and damping within ``problem``'s bounds (when they
    are variables there) and the loop's gain within :data:`HYBRID_GAIN_SPAN` of
    ``gain``, starting at the optimum with ``gain``."""
    from dataclasses import replace

    from hexiso.design.problem import Bound

    bounds = tuple(b for b in problem.bounds if b.name in ("stiffness", "damping"))
    span = HYBRID_GAIN_SPAN
    bounds += (Bound("gain", gain / span, gain * span),)
    samples, evaluations = HYBRID_SEARCH
    if quick:
        samples, evaluations = samples // 2, evaluations // 2
    return replace(
        problem, bounds=bounds, fixed={**best.values, "gain": gain, "corner_hz": corner_hz},
        active=True, samples=samples, max_evaluations=evaluations,
        name=f"{problem.name} (hybrid)",
    )  # fmt: skip


def _hybrid_run(
    ctx: StepContext, run: RequirementRun, budget: BudgetResult
) -> RequirementRun | None:
    """The budget-optimal hybrid, with the study's hybrid (``[control]``) as its loop;
    None without one (or with a loop whose gain is not a variable: a transfer law)."""
    from hexiso.core.active import ActiveStrut
    from hexiso.requirement import Evaluator, optimize_budget
    from hexiso.requirement.search import result_from_arrays, result_to_arrays, stiffened
    from hexiso.services.requirement import RequirementSetup, run_requirement

    refs = run.setup.references
    iso = refs["hybrid"].isolator if "hybrid" in refs else None
    loop = None if iso is None else iso.struts
    if not isinstance(loop, ActiveStrut) or loop.law == "transfer" or not loop.gain > 0:
        return None
    ev0 = run.setup.evaluator
    p = hybrid_problem(ev0.problem, run.result.best, loop.gain, loop.corner_hz, ctx.settings.quick)
    ev = Evaluator(p, ev0.budget, ev0.attitude, loop)
    ctx.say(f"design to the requirement, hybrid: {p.samples} sampled designs, then COBYLA")

    def build() -> Any:
        # two seeds beside the sample: the passive optimum with the least gain (the
        # hybrid nearest it), and with its gain but the struts stiffened back onto the
        # lowest-mode bound (IFF relaxes the actuator branch: the modes fall)
        start = np.asarray(p.start, float)
        low = start.copy()
        low[p.names.index("gain")] = p.lower[p.names.index("gain")]
        seeds = [low]
        if p.min_isolator_hz is not None:
            up = stiffened(ev, ev.evaluate(start), p.min_isolator_hz)
            seeds += [] if up is None else [up.x]
        return optimize_budget(ev, progress=ctx.say, seeds=seeds)

    seeded = "least gain, stiffened start"
    key = {**search_key(budget, p, None), "loop": loop.describe(), "seeds": seeded}
    with ctx.timer("design to the requirement (hybrid)"):
        result = ctx.inputs.model_cache.get_or_build(
            "requirement", key, build, result_to_arrays, lambda a: result_from_arrays(a, ev)
        ).value
        setup = RequirementSetup(ev, refs, "the budget-optimal design")
        return run_requirement(setup, result=result, front=[], progress=ctx.say)
