"""The search of a design to the requirement: a global sample, then COBYLA.

:func:`optimize_budget` evaluates a scrambled Sobol sample of the variables' box and the
design the problem starts from (the file's, when inside the bounds; the evaluations spread
over an executor: this process, local processes or a Dask cluster;
the results are put back in the sample's order, so the outcome does not depend on the
executor), then refines the best design by COBYLA (scipy; constrained, derivative-free:
the worst case over wheel speeds is a maximum, not smooth where the worst line changes)
in the box scaled to the unit cube, on ``log10`` of the worst case, the constraints'
margins as its inequality constraints. There is no certificate: the worst case has no
closed form or bound to compare with; the result states the gap between the optimum and
the best design of the sample instead. With no design meeting every constraint the
result is ``infeasible``: the least-violating design, its violated constraints named.

:func:`pareto_front` gives the worst case against the lowest isolator mode (the note's
isolation / attitude trade) by the epsilon-constraint method: the optimum for each of
several lower bounds of the lowest isolator mode, from the same sample.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import InputError
from hexiso.requirement.evaluate import Evaluation, Evaluator

if TYPE_CHECKING:
    from hexiso.uncertainty.executor import ChunkExecutor

__all__ = [
    "FrontPoint",
    "RequirementResult",
    "front_from_arrays",
    "local_search",
    "optimize_budget",
    "pareto_front",
    "result_from_arrays",
    "result_to_arrays",
    "sampled_front",
    "stiffened",
]

Array = NDArray[np.float64]
Progress = Callable[[str], None]

#: COBYLA's first step in the unit cube and its final trust radius.
_RHO_BEGIN, _RHO_END = 0.15, 1e-7


@dataclass(frozen=True, eq=False)
class RequirementResult:
    """The design to the requirement.

    Attributes
    ----------
    best : Evaluation
        The optimum (``status == "optimal"``), or the least-violating design.
    status : {"optimal", "infeasible"}
    sample : list of Evaluation
        The global stage, in the sample's order.
    local : list of Evaluation
        The local stage's evaluations, in order.
    seconds : float
        Wall time of the search, s.
    executor : str
        Where the global stage ran.
    statement : str
        What the result can and cannot claim (no certificate), in words.
    """

    best: Evaluation
    status: str
    sample: list[Evaluation] = field(default_factory=list)
    local: list[Evaluation] = field(default_factory=list)
    seconds: float = 0.0
    executor: str = "serial"
    statement: str = ""

    @property
    def evaluations(self) -> int:
        """Designs evaluated."""
        return len(self.sample) + len(self.local)

    @property
    def evaluated(self) -> list[Evaluation]:
        """Every design evaluated: the sample, then the local stage."""
        return [*self.sample, *self.local]

    @property
    def rate_per_s(self) -> float:
        """Evaluations per second of wall time."""
        return self.evaluations / self.seconds if self.seconds > 0 else math.inf

    @property
    def violated(self) -> tuple[str, ...]:
        """The constraints the best design misses (empty when optimal)."""
        return self.best.missed

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: ``status``, ``best`` (:meth:`Evaluation.as_dict`), ``violated``,
        ``binding``, ``evaluations``, ``seconds``, ``evaluations_per_s``, ``executor``,
        ``best_of_sample_arcsec``, ``statement``."""
        return {
            "status": self.status,
            "best": self.best.as_dict(),
            "violated": list(self.violated),
            "binding": list(self.best.binding),
            "evaluations": self.evaluations,
            "seconds": self.seconds,
            "evaluations_per_s": self.rate_per_s,
            "executor": self.executor,
            "best_of_sample_arcsec": _best(self.sample).worst_los_arcsec,
            "statement": self.statement,
        }


def _rank(e: Evaluation) -> tuple[int, float]:
    """Feasible designs first, by worst case; the others by violation."""
    return (0, e.worst_los_arcsec) if e.feasible else (1, e.violation)


def _best(evaluations: Sequence[Evaluation]) -> Evaluation:
    return min(evaluations, key=_rank)


def _sample(
    evaluator: Evaluator,
    executor: ChunkExecutor | None,
    progress: Progress | None,
    seeds: Sequence[Array] = (),
) -> list[Evaluation]:
    """The global stage: the Sobol sample evaluated, in its order (then ``seeds``)."""
    from scipy.stats import qmc

    p = evaluator.problem
    m = max(2, math.ceil(math.log2(p.samples)))
    U = qmc.Sobol(len(p.names), scramble=True, seed=p.seed).random_base2(m)
    X = p.lower + U * (p.upper - p.lower)
    if p.start is not None:  # the design the problem starts from, beside the sample
        X = np.vstack([X, np.asarray(p.start)])
    if len(seeds):
        X = np.vstack([X, *(np.asarray(x, float)[None, :] for x in seeds)])
    if progress is not None:
        progress(f"global stage: {len(X)} designs")
    if executor is None:
        return evaluator.evaluate_many(list(X))
    chunks = np.array_split(X, max(1, min(len(X), 4 * _workers(executor))))
    handle = executor.scatter(evaluator)
    futures = [executor.submit(_evaluate_chunk, handle, list(c)) for c in chunks if len(c)]
    out: list[Evaluation] = []
    for f in futures:  # in the sample's order, whatever finishes first
        out.extend(f.result())
    return out


def _evaluate_chunk(evaluator: Evaluator, X: list[Array]) -> list[Evaluation]:
    return evaluator.evaluate_many(X)


def _workers(executor: ChunkExecutor) -> int:
    return int(getattr(executor, "workers", 2))


def local_search(
    evaluator: Evaluator,
    start: Evaluation,
    budget_evaluations: int,
    *,
    score: Callable[[Evaluation], float] | None = None,
) -> list[Evaluation]:
    """COBYLA from ``start`` in the unit cube on ``log10`` of ``score`` (default: the
    worst case; the robust design's: a percentile of it), the constraints' margins as
    its inequality constraints (module docstring); every design evaluated, in order."""
    from scipy.optimize import Bounds, minimize

    p = evaluator.problem
    lo, span = p.lower, p.upper - p.lower
    seen: list[Evaluation] = []
    memo: dict[bytes, Evaluation] = {}

    def at(u: Array) -> Evaluation:
        u = np.clip(np.asarray(u, float), 0.0, 1.0)
        key = u.tobytes()
        if key not in memo:
            memo[key] = evaluator.evaluate(lo + u * span)
            seen.append(memo[key])
        return memo[key]

    def objective(u: Array) -> float:
        e = at(u)
        return math.log10(max(e.worst_los_arcsec if score is None else score(e), 1e-300))

    names = p.constraint_names
    constraints = [
        {
            "type": "ineq",
            "fun": (lambda u, k=k: at(u).constraints[k][2] if k in at(u).constraints else -1.0),
        }
        for k in names
    ]
    minimize(
        objective,
        (start.x - lo) / span,
        method="COBYLA",
        bounds=Bounds(np.zeros(lo.size), np.ones(lo.size)),
        constraints=constraints,
        options={
            "rhobeg": _RHO_BEGIN,
            "tol": _RHO_END,
            "maxiter": max(budget_evaluations, lo.size + 2),
        },
    )
    return seen


def optimize_budget(
    evaluator: Evaluator,
    executor: ChunkExecutor | None = None,
    *,
    progress: Progress | None = None,
    seeds: Sequence[Array] = (),
) -> RequirementResult:
    """The design of ``evaluator.problem`` that minimises the budget's worst case.

    Parameters
    ----------
    evaluator : Evaluator
        The problem and the budget its designs are evaluated on.
    executor : ChunkExecutor, optional
        Where the global stage runs (:func:`hexiso.uncertainty.executor.make_executor`;
        None: this process). The local stage runs here.
    progress : callable, optional
        Status lines.
    seeds : sequence of (d,) ndarray
        More designs evaluated beside the sample (e.g. :func:`stiffened_start`).

    Returns
    -------
    RequirementResult
    """
    t0 = time.perf_counter()
    sample = _sample(evaluator, executor, progress, seeds)
    return _finish(evaluator, sample, t0, executor, progress)


def _finish(
    evaluator: Evaluator,
    sample: list[Evaluation],
    t0: float,
    executor: ChunkExecutor | None,
    progress: Progress | None,
) -> RequirementResult:
    start = _best(sample)
    if progress is not None:
        progress(f"local stage: COBYLA from {start.worst_los_arcsec:.4g} arcsec")
    local = local_search(evaluator, start, evaluator.problem.max_evaluations)
    best = _best([start, *local])
    status = "optimal" if best.feasible else "infeasible"
    gap = 1 - best.worst_los_arcsec / start.worst_los_arcsec if start.feasible else float("nan")
    statement = (
        f"no certificate (the worst case has no closed form or bound): the optimum is "
        f"{100 * gap:.3g} % below the best of {len(sample)} sampled designs"
        if status == "optimal" and start.feasible
        else f"no design of {len(sample) + len(local)} meets every constraint: the "
        f"least-violating one is given, missing {', '.join(_missed(best))}"
        if status == "infeasible"
        else "no sampled design met every constraint; the local stage found one"
    )
    label = "this process" if executor is None else str(getattr(executor, "label", "executor"))
    return RequirementResult(
        best, status, sample, local, time.perf_counter() - t0, label, statement
    )


def _missed(e: Evaluation) -> list[str]:
    if e.error:
        return [f"a buildable design ({e.error})"]
    return list(e.missed)


@dataclass(frozen=True)
class FrontPoint:
    """One point of the trade-off front.

    Attributes
    ----------
    level_hz : float
        The lower bound of the lowest isolator mode, Hz.
    best : Evaluation
        The optimum under it.
    evaluations : int
        The designs its local stage evaluated.
    """

    level_hz: float
    best: Evaluation
    evaluations: int


def pareto_front(
    evaluator: Evaluator,
    points: int,
    executor: ChunkExecutor | None = None,
    *,
    sample: list[Evaluation] | None = None,
    evaluations: int | None = None,
    progress: Progress | None = None,
) -> list[FrontPoint]:
    """The worst case against the lowest isolator mode by the epsilon-constraint method.

    The lower bounds of the lowest isolator mode are ``points`` log-spaced values from the
    problem's ``min_isolator_hz`` (or the sample's lowest mode) to the sample's highest.
    They are taken from the highest down: each optimum starts from the best of the
    designs already evaluated (``sample``: the global stage, or every design of a search,
    :attr:`RequirementResult.evaluated`), the optimum of the bound above (which meets the
    lower bound too) and the best design of those evaluated with its struts stiffened onto
    the bound (k by ``(f / f_1)^2``, c by its square root: the damping ratio kept),
    COBYLA with ``evaluations`` (half the problem's ``max_evaluations`` by default); so
    along the front the worst case
    never rises as the bound falls. Dominated points (an equal worst case at a lower
    mode) are left out.

    Parameters
    ----------
    evaluator : Evaluator
    points : int
        At least 2.
    executor : ChunkExecutor, optional
        Where the global stage runs when ``sample`` is not given.
    sample : list of Evaluation, optional
        Designs already evaluated (:attr:`RequirementResult.evaluated`): with the single
        search's optimum among them, the front's end at the problem's bound is at least as
        good.
    evaluations : int, optional
        The local stage's evaluations per point.
    progress : callable, optional

    Returns
    -------
    list of FrontPoint
        By increasing bound; the worst case increases along it.
    """
    if points < 2:
        raise InputError("--pareto", points, "at least 2 points")
    if sample is None:
        sample = _sample(evaluator, executor, progress)
    built = [e.lowest_isolator_hz for e in sample if not e.error]
    p = evaluator.problem
    lo = p.min_isolator_hz if p.min_isolator_hz is not None else min(built)
    hi = max(built)
    if not hi > lo:
        raise InputError("--pareto", points, "sampled designs whose lowest mode exceeds the bound")
    front: list[FrontPoint] = []
    above: Evaluation | None = None
    for level in np.geomspace(lo, hi, points)[::-1]:
        sub = Evaluator(replace(p, min_isolator_hz=float(level)), evaluator.budget)
        if progress is not None:
            progress(f"front: lowest isolator mode >= {level:.4g} Hz")
        starts = [sub.rescore(e) for e in sample] + ([sub.rescore(above)] if above else [])
        scaled = stiffened(sub, _best([sub.rescore(e) for e in sample if not e.error]), level)
        start = _best(starts + ([scaled] if scaled is not None else []))
        local = local_search(sub, start, max(1, evaluations or p.max_evaluations // 2))
        above = _best([start, *local])
        if above.feasible:
            front.append(FrontPoint(float(level), above, len(local)))
    front.reverse()
    kept: list[FrontPoint] = []
    for fp in front:  # a higher mode for no more worst case: the lower point is dominated
        while kept and fp.best.worst_los_arcsec <= kept[-1].best.worst_los_arcsec:
            kept.pop()
        kept.append(fp)
    return kept


def stiffened(evaluator: Evaluator, e: Evaluation, level: float) -> Evaluation | None:
    """``e`` with its struts stiffened to put its lowest mode on ``level`` (k by
    ``s = (level / f_1)^2``, c and a hybrid's gain by ``sqrt s``: the modes scale by
    ``sqrt s``, the damping ratio stays), evaluated; None when the stiffness is not a
    variable, ``e`` already meets the level, or the bounds do not allow it."""
    p = evaluator.problem
    f1 = e.lowest_isolator_hz
    if "stiffness" not in p.names or not f1 < level:
        return None
    s = (level / f1) ** 2 * (1 + 1e-6)
    values = dict(e.values)
    values["stiffness"] *= s
    for key in ("damping", "gain"):
        if key in p.names:
            values[key] *= math.sqrt(s)
    x = p.point(values)
    if not (np.all(x >= p.lower) and np.all(x <= p.upper)):
        return None
    return evaluator.evaluate(x)


def sampled_front(evaluations: Sequence[Evaluation]) -> list[Evaluation]:
    """The non-dominated designs of ``evaluations``: those meeting every constraint but the
    lowest mode's, none of which another beats on both the lowest isolator mode (higher)
    and the worst case (lower); by increasing lowest mode."""
    ok = [
        e for e in evaluations
        if not e.error and all(k == "min_isolator_hz" or k not in e.missed for k in e.constraints)
    ]  # fmt: skip
    ok.sort(key=lambda e: (-e.lowest_isolator_hz, e.worst_los_arcsec))
    out: list[Evaluation] = []
    for e in ok:  # from the highest mode down: keep each that beats all above it
        if not out or e.worst_los_arcsec < out[-1].worst_los_arcsec:
            out.append(e)
    return out[::-1]


def result_to_arrays(
    result: RequirementResult, front: Sequence[FrontPoint] = ()
) -> dict[str, NDArray[np.generic]]:
    """``result`` (and a ``front``) as named arrays (the model cache's codec;
    :func:`result_from_arrays`)."""
    every = [*result.sample, *result.local, *(fp.best for fp in front)]
    names = sorted({k for e in every for k in e.constraints})
    table = np.full((len(every), len(names), 3), np.nan)
    for i, e in enumerate(every):
        for j, k in enumerate(names):
            if k in e.constraints:
                table[i, j] = e.constraints[k]
    return {
        "x": np.array([e.x for e in every], float),
        "worst": np.array([e.worst_los_arcsec for e in every]),
        "lowest": np.array([e.lowest_isolator_hz for e in every]),
        "constraints": table,
        "names": np.array(names, dtype=str),
        "errors": np.array([e.error for e in every], dtype=str),
        "sample_size": np.array(len(result.sample)),
        "best": np.array(_index(every, result.best)),
        "text": np.array([result.status, result.executor, result.statement], dtype=str),
        "seconds": np.array(result.seconds),
        "front_levels": np.array([fp.level_hz for fp in front], float),
        "front_evaluations": np.array([fp.evaluations for fp in front], int),
    }


def _index(every: list[Evaluation], e: Evaluation) -> int:
    """Where ``e`` is in ``every`` (-1: not there)."""
    return next((i for i, x in enumerate(every) if x is e), -1)


def result_from_arrays(
    arrays: Mapping[str, NDArray[np.generic]], evaluator: Evaluator
) -> RequirementResult:
    """The result :func:`result_to_arrays` stored, its designs' values from
    ``evaluator``'s problem."""
    p = evaluator.problem
    stored = [str(n) for n in arrays["names"]]
    order = {k: i for i, k in enumerate(p.constraint_names)}
    names = sorted(stored, key=lambda k: order.get(k, len(order)))  # the problem's order
    column = {k: stored.index(k) for k in names}
    every = []
    for i, x in enumerate(np.asarray(arrays["x"], float)):
        c = {
            k: tuple(float(v) for v in arrays["constraints"][i, column[k]])
            for k in names
            if not np.isnan(arrays["constraints"][i, column[k], 0])
        }
        every.append(
            Evaluation(
                x,
                p.values(x),
                float(arrays["worst"][i]),
                c,  # type: ignore[arg-type]
                float(arrays["lowest"][i]),
                str(arrays["errors"][i]),
            )
        )
    n, m = int(arrays["sample_size"]), len(arrays["front_levels"])
    status, executor, statement = (str(t) for t in arrays["text"])
    best_i = int(arrays["best"])
    best = every[best_i] if best_i >= 0 else _best(every)
    searched = every[: len(every) - m]
    return RequirementResult(
        best, status, searched[:n], searched[n:], float(arrays["seconds"]), executor, statement
    )


def front_from_arrays(
    arrays: Mapping[str, NDArray[np.generic]], evaluator: Evaluator
) -> list[FrontPoint]:
    """The front :func:`result_to_arrays` stored with the result."""
    m = len(arrays["front_levels"])
    if not m:
        return []
    r = result_from_arrays(
        {**arrays, "front_levels": np.zeros(0), "sample_size": np.array(0)}, evaluator
    )
    points = r.local[-m:]
    return [
        FrontPoint(float(level), e, int(k))
        for level, e, k in zip(
            arrays["front_levels"], points, arrays["front_evaluations"], strict=True
        )
    ]
