"""Robust design to the requirement: a percentile of the worst case under the tolerances.

A sample-average approximation with common random numbers, as the isotropy objective's
robust design (docs/montecarlo.md): the first ``samples`` deviations of the file's
``[uncertainty]`` are drawn once and every candidate design is evaluated on the same ones,
so that the difference between two candidates is not sampling noise. The objective is the
``percentile`` of their worst cases (each sample's budget: the tonal sources at their
exact worst speed for that sample); the constraints are the problem's, at the nominal
values. The search starts at the nominal optimum and refines it by COBYLA (the local
stage of :func:`hexiso.requirement.optimize_budget`, on this objective).

An optimum of a sample-average approximation is optimistic on its own samples. The next
``check_samples`` deviations of the run, which the search never saw, re-evaluate the
nominal and the robust optimum: both percentiles with their bootstrap standard errors,
and the paired difference (same samples for both) with its own (:class:`RobustCheck`).

The deviations apply to each candidate as the Monte Carlo applies them to a design
(:func:`hexiso.uncertainty.kernel.perturbed`): a relative tolerance in proportion to the
candidate's value (its struts' stiffness, its joint radii), an absolute one added; those
of ``payload.*`` to the telescope's rigid mass properties
(:func:`hexiso.uncertainty.los.mass_increments`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import InputError
from hexiso.requirement.evaluate import Evaluation, Evaluator

if TYPE_CHECKING:
    from hexiso.core.geometry import Hexapod
    from hexiso.uncertainty.executor import ChunkExecutor
    from hexiso.uncertainty.kernel import NominalDesign
    from hexiso.uncertainty.spec import UncertaintySpec

__all__ = [
    "CHECK_SAMPLES",
    "RobustBudgetResult",
    "RobustCheck",
    "Tolerances",
    "nominal_design",
    "robust_budget",
    "sample_worst",
]

Array = NDArray[np.float64]
Progress = Callable[[str], None]
#: Bootstrap resamples of the check's standard errors (seeded: the same errors each run).
_RESAMPLES = 2000
#: The check's samples (the run's next ones after the approximation's).
CHECK_SAMPLES = 64
_SYMMETRIC = ("payload_radius", "base_radius", "payload_pair_angle_deg", "base_pair_angle_deg")


@dataclass(frozen=True, eq=False)
class Tolerances:
    """The tolerances a robust design holds under, and how it is approximated.

    Parameters
    ----------
    spec : UncertaintySpec
        ``[uncertainty]``: what varies and how (its seed and method fix the samples).
    percentile : float
        The percentile of the worst case minimised, %, in (0, 100].
    samples : int
        The approximation's samples (the run's first ones), at least 2.
    check_samples : int
        The samples of the check (the run's next ones), at least 2.
    evaluations : int
        The robust search's designs (COBYLA), at least 1.
    """

    spec: UncertaintySpec
    percentile: float = 99.0
    samples: int = 16
    check_samples: int = CHECK_SAMPLES
    evaluations: int = 30

    def __post_init__(self) -> None:
        if not 0.0 < self.percentile <= 100.0:
            raise InputError("--percentile", self.percentile, "a percentage in (0, 100]")
        for key, v in (("--robust-samples", self.samples), ("check_samples", self.check_samples)):
            if v < 2:
                raise InputError(key, v, "at least 2")
        total = self.samples + self.check_samples
        if total > self.spec.samples:
            raise InputError(
                "uncertainty.samples", self.spec.samples,
                f"at least the robust samples and the check's ({total})",
            )  # fmt: skip
        if self.evaluations < 1:
            raise InputError("robust evaluations", self.evaluations, "at least 1")

    def deviations(self) -> tuple[Array, Array]:
        """(samples, d) of the approximation and (check_samples, d) of the check."""
        from hexiso.uncertainty.robust import common_deviations

        D = common_deviations(self.spec, self.samples + self.check_samples)
        return D[: self.samples], D[self.samples :]


def sample_worst(evaluator: Evaluator, spec: UncertaintySpec, values: dict[str, float],
                 D: Array) -> Array:  # fmt: skip
    """The worst case of the design of ``values`` under each deviation of ``D``.

    Parameters
    ----------
    evaluator : Evaluator
    spec : UncertaintySpec
        What the columns of ``D`` are.
    values : dict of str to float
        A full set of the problem's variables.
    D : (m, d) ndarray
        Deviations (:meth:`Tolerances.deviations`).

    Returns
    -------
    (m,) ndarray
        arcsec.
    """
    from hexiso.uncertainty.budget_los import BUDGET_QUANTITIES
    from hexiso.uncertainty.kernel import perturbed
    from hexiso.uncertainty.los import mass_increments

    b = evaluator.budget
    iso = evaluator.isolator(values)
    nominal = nominal_design(evaluator, values, iso.hexapod)
    batch = perturbed(nominal, spec, D)
    dM = mass_increments(b.rigid_mass, nominal, spec, D)
    out = replace(b, struts=iso.struts).evaluate(batch, nominal.stiffness, dM)
    return np.asarray(out[BUDGET_QUANTITIES[0]], float)


def _spread_worst(
    evaluator: Evaluator,
    spec: UncertaintySpec,
    values: dict[str, float],
    D: Array,
    executor: ChunkExecutor | None,
) -> Array:
    """:func:`sample_worst` with the samples split over ``executor`` (in their order)."""
    if executor is None:
        return sample_worst(evaluator, spec, values, D)
    workers = int(getattr(executor, "workers", 2))
    chunks = [c for c in np.array_split(D, max(1, min(len(D), workers))) if len(c)]
    futures = [executor.submit(sample_worst, evaluator, spec, values, c) for c in chunks]
    return np.concatenate([f.result() for f in futures])


@dataclass(frozen=True)
class RobustCheck:
    """Both optima on the check's samples (module docstring).

    Attributes
    ----------
    samples : int
    nominal, robust : (float, float)
        The percentile of each optimum's worst case and its bootstrap standard error,
        arcsec.
    difference : (float, float)
        nominal - robust and its paired bootstrap standard error, arcsec (> 0: the robust
        optimum is better).
    """

    samples: int
    nominal: tuple[float, float]
    robust: tuple[float, float]
    difference: tuple[float, float]

    @property
    def significant(self) -> bool:
        """Whether the robust optimum is lower by more than the difference's standard
        error."""
        return self.difference[0] > self.difference[1]

    @classmethod
    def of(cls, nominal: Array, robust: Array, q: float) -> RobustCheck:
        """From the worst cases of both optima on the same samples (m,) and the
        percentile ``q`` (%)."""
        from scipy.stats import bootstrap

        def se(*data: Array) -> float:
            def stat(*d: Array, axis: int = -1) -> Array:
                p = [np.percentile(x, q, axis=axis) for x in d]
                return np.asarray(p[0] - p[1] if len(p) == 2 else p[0])

            r = bootstrap(
                data, stat, paired=True, vectorized=True, n_resamples=_RESAMPLES,
                method="percentile", rng=np.random.default_rng(0),
            )  # fmt: skip
            return float(r.standard_error)

        pn, pr = float(np.percentile(nominal, q)), float(np.percentile(robust, q))
        return cls(
            int(nominal.size), (pn, se(nominal)), (pr, se(robust)),
            (pn - pr, se(nominal, robust)),
        )  # fmt: skip


@dataclass(frozen=True, eq=False)
class RobustBudgetResult:
    """The nominal and the robust optimum side by side.

    Attributes
    ----------
    nominal, robust : Evaluation
        Each optimum at its nominal values (its worst case and constraints).
    percentile : float
        %.
    samples : int
        The approximation's samples.
    nominal_percentile, robust_percentile : float
        Each optimum's percentile on the approximation's samples, arcsec.
    check : RobustCheck
        Both on the check's samples.
    evaluations : int
        Designs the robust search evaluated.
    seconds : float
        Wall time, s.
    """

    nominal: Evaluation
    robust: Evaluation
    percentile: float
    samples: int
    nominal_percentile: float
    robust_percentile: float
    check: RobustCheck
    evaluations: int
    seconds: float

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready, arcsec: both optima, their percentiles, the check."""
        c = self.check
        return {
            "percentile": self.percentile,
            "samples": self.samples,
            "evaluations": self.evaluations,
            "seconds": self.seconds,
            "nominal": {**self.nominal.as_dict(), "percentile_arcsec": self.nominal_percentile},
            "robust": {**self.robust.as_dict(), "percentile_arcsec": self.robust_percentile},
            "check": {
                "samples": c.samples,
                "nominal_arcsec": c.nominal[0], "nominal_standard_error": c.nominal[1],
                "robust_arcsec": c.robust[0], "robust_standard_error": c.robust[1],
                "difference_arcsec": c.difference[0],
                "difference_standard_error": c.difference[1],
                "significant": c.significant,
            },
        }  # fmt: skip


def robust_budget(
    evaluator: Evaluator,
    tolerances: Tolerances,
    nominal: Evaluation,
    executor: ChunkExecutor | None = None,
    *,
    progress: Progress | None = None,
) -> RobustBudgetResult:
    """The design of ``evaluator.problem`` that minimises the percentile of the worst
    case under ``tolerances``, from the nominal optimum ``nominal`` (module docstring).

    Parameters
    ----------
    evaluator : Evaluator
    tolerances : Tolerances
    nominal : Evaluation
        The nominal optimum (:attr:`hexiso.requirement.RequirementResult.best`).
    executor : ChunkExecutor, optional
        Where each design's samples are evaluated (None: this process).
    progress : callable, optional

    Returns
    -------
    RobustBudgetResult
    """
    from hexiso.requirement.search import local_search
    from hexiso.uncertainty.physical import check_draws

    t0 = time.perf_counter()
    spec, q = tolerances.spec, tolerances.percentile
    D, check = tolerances.deviations()
    check_draws(nominal_design(evaluator, nominal.values), spec, [D, check])
    memo: dict[bytes, float] = {}

    def score(e: Evaluation) -> float:
        key = e.x.tobytes()
        if key not in memo:
            w = _spread_worst(evaluator, spec, e.values, D, executor) if not e.error else None
            memo[key] = 1e3 if w is None else float(np.percentile(w, q))
        return memo[key]

    if progress is not None:
        progress(f"robust design: p{q:g} over {len(D)} samples, from the nominal optimum")
    p_nominal = score(nominal)
    seen = local_search(evaluator, nominal, tolerances.evaluations, score=score)
    ok = [e for e in seen if e.feasible and not e.error]
    best = min([nominal, *ok], key=score)
    if progress is not None:
        progress(f"robust design: both optima on {len(check)} samples the search did not use")
    wn = _spread_worst(evaluator, spec, nominal.values, check, executor)
    wr = wn if best is nominal else _spread_worst(evaluator, spec, best.values, check, executor)
    return RobustBudgetResult(
        nominal, best, q, len(D), p_nominal, score(best), RobustCheck.of(wn, wr, q),
        len(seen), time.perf_counter() - t0,
    )  # fmt: skip


def nominal_design(
    evaluator: Evaluator, values: dict[str, float], hexapod: Hexapod | None = None
) -> NominalDesign:
    """The design of ``values`` (its ``hexapod`` when already built) as the arrays the
    deviations apply to, with the telescope's rigid mass properties as its payload."""
    from hexiso.core.frames import mass_properties_from_matrix
    from hexiso.uncertainty.kernel import NominalDesign

    h = evaluator.isolator(values).hexapod if hexapod is None else hexapod
    mass, com, inertia = mass_properties_from_matrix(evaluator.budget.rigid_mass)
    sym = np.array([values[k] for k in _SYMMETRIC])
    return NominalDesign(
        np.array(h.payload_joints, float), np.array(h.base_joints, float), float(h.height),
        sym, np.full(6, values["stiffness"]), float(mass), np.asarray(com, float),
        np.asarray(inertia, float),
    )  # fmt: skip
