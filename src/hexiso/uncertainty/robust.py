"""Robust design: minimise a percentile of kappa under the stated tolerances.

Sample-average approximation with common random numbers (docs/montecarlo.md): the
deviations of the ``[uncertainty]`` section are drawn once (the first chunks of the run,
so the same seed gives the same samples) and every candidate design is evaluated on the
same deviations, so that differences between candidates are not sampling noise. The
candidate designs are those of the design problem (its free variables, its equalities
eliminated exactly: :func:`hexiso.design.objective.expand`); the search starts at the
nominal optimum and refines it by Nelder-Mead in the problem's box.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexiso.core.geometry import Hexapod
from hexiso.core.struts import SpringDamper
from hexiso.design import PARAMETERS, DesignResult, optimize
from hexiso.design.objective import expand
from hexiso.design.problem import Bound, DesignProblem
from hexiso.errors import InputError, OptimizationError
from hexiso.isolator.model import Design
from hexiso.uncertainty.kernel import NominalDesign, batch_modes, perturbed
from hexiso.uncertainty.physical import check_draws
from hexiso.uncertainty.sampling import chunk_deviations
from hexiso.uncertainty.spec import UncertaintySpec

__all__ = ["RobustResult", "common_deviations", "percentile_kappa", "robust_optimize"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class RobustResult:
    """The nominal and the robust design side by side.

    Attributes
    ----------
    nominal : DesignResult
        The problem's nominal optimum (least kappa at the nominal values).
    design : Design
        The robust design (the nominal's strut stiffness).
    values : dict of str to float
        Its design parameters (units of :data:`hexiso.design.UNITS`).
    percentile : float
        The percentile minimised, %.
    nominal_kappa : tuple of float
        (kappa at nominal values, kappa percentile) of the nominal optimum.
    robust_kappa : tuple of float
        The same for the robust design.
    samples : int
        Samples of the approximation.
    evaluations : int
        Candidate designs evaluated.
    """

    nominal: DesignResult
    design: Design
    values: dict[str, float]
    percentile: float
    nominal_kappa: tuple[float, float]
    robust_kappa: tuple[float, float]
    samples: int
    evaluations: int

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: both designs, their kappa and kappa percentile."""
        return {
            "percentile": self.percentile,
            "samples": self.samples,
            "evaluations": self.evaluations,
            "nominal": {
                "design": {k: self.nominal.design[k] for k in PARAMETERS},
                "kappa": self.nominal_kappa[0],
                "kappa_percentile": self.nominal_kappa[1],
            },
            "robust": {
                "design": dict(self.values),
                "kappa": self.robust_kappa[0],
                "kappa_percentile": self.robust_kappa[1],
            },
        }


def common_deviations(spec: UncertaintySpec, samples: int) -> Array:
    """The first ``samples`` deviations of the run (its first chunks), (samples, d)."""
    if not 2 <= samples <= spec.samples:
        raise InputError("samples", samples, f"an integer from 2 to {spec.samples}")
    parts, n, i = [], 0, 0
    while n < samples:
        parts.append(chunk_deviations(spec, i))
        n += parts[-1].shape[0]
        i += 1
    return np.concatenate(parts)[:samples]


def _checked_deviations(spec: UncertaintySpec, samples: int, design: Design) -> Array:
    """:func:`common_deviations`, refused if one gives ``design`` a non-physical mass,
    inertia or strut stiffness: every candidate has ``design``'s (the geometry varies)."""
    D = common_deviations(spec, samples)
    check_draws(NominalDesign.from_design(design), spec, [D])
    return D


def percentile_kappa(design: Design, spec: UncertaintySpec, D: Array, q: float) -> float:
    """The ``q``-th percentile of kappa over the deviations ``D`` of ``design``."""
    kappa = batch_modes(perturbed(NominalDesign.from_design(design), spec, D))["kappa"]
    return float(np.percentile(kappa, q))


def _bound(problem: DesignProblem, name: str) -> Bound:
    """The bound of a reduced variable (every one is free, hence bounded)."""
    b = problem.bound(name)
    if b is None:
        raise OptimizationError(f"the reduced variable {name!r} has no bound")
    return b


def _design(
    problem: DesignProblem, x: Array, stiffness: float
) -> tuple[Design, dict[str, float]] | None:
    """The design of reduced variables ``x`` (None where a constraint is violated)."""
    vals, viol = expand(problem, x[None, :])
    if not viol[0] <= 0:
        return None
    v = {k: float(vals[k][0]) for k in PARAMETERS}
    v["stiffness"] = stiffness
    hexapod = Hexapod.symmetric(*(v[k] for k in PARAMETERS[:5]))
    payload = problem.payload.shifted(v["payload_offset"])
    return Design(hexapod, payload, SpringDamper(np.full(6, stiffness))), v


def robust_optimize(
    problem: DesignProblem,
    spec: UncertaintySpec,
    *,
    percentile: float = 99.0,
    samples: int = 2048,
    nominal: DesignResult | None = None,
) -> RobustResult:
    """Minimise the ``percentile`` of kappa over the problem's designs (module docstring).

    Parameters
    ----------
    problem : DesignProblem
    spec : UncertaintySpec
        The tolerances (their keys apply to every candidate design).
    percentile : float
        %, in (0, 100].
    samples : int
        Samples of the approximation (at most ``spec.samples``).
    nominal : DesignResult, optional
        The nominal optimum, when already computed.

    Returns
    -------
    RobustResult

    Raises
    ------
    ConfigError
        For non-physical draws (:func:`hexiso.uncertainty.physical.check_draws`).
    """
    from scipy.optimize import minimize

    if not 0.0 < percentile <= 100.0:
        raise InputError("percentile", percentile, "a percentage in (0, 100]")
    nominal = nominal or optimize(problem)
    D = _checked_deviations(spec, min(samples, spec.samples), nominal.to_design_file())
    k = nominal.stiffness
    names = problem.plan().reduced
    lo = np.array([_bound(problem, n).lower for n in names])
    hi = np.array([_bound(problem, n).upper for n in names])
    x0 = np.array([nominal.design[n] for n in names])
    nominal_p = percentile_kappa(nominal.to_design_file(), spec, D, percentile)
    count = [0]

    def fun(u: Array) -> float:
        count[0] += 1
        if np.any(u < 0.0) or np.any(u > 1.0):
            return 1e6 + float(np.sum(np.abs(np.clip(u, 0.0, 1.0) - u)))
        built = _design(problem, lo + u * (hi - lo), k)
        return 1e6 if built is None else percentile_kappa(built[0], spec, D, percentile)

    best_u, best = (x0 - lo) / np.where(hi > lo, hi - lo, 1.0), nominal_p
    if names:
        res = minimize(
            fun,
            best_u,
            method="Nelder-Mead",
            options={"xatol": 1e-6, "fatol": 1e-7, "maxfev": 400 * len(names)},
        )
        if res.fun < best:
            best_u, best = np.asarray(res.x, float), float(res.fun)
    built = _design(problem, lo + best_u * (hi - lo), k)
    if built is None:  # the nominal optimum, or a point where fun found no violation
        raise OptimizationError("the robust optimum violates the problem's constraints")
    design, values = built
    at_nominal = np.zeros((1, D.shape[1]))  # the design itself: no deviation
    robust_nominal = float(
        batch_modes(perturbed(NominalDesign.from_design(design), spec, at_nominal))["kappa"][0]
    )
    return RobustResult(
        nominal,
        design,
        values,
        percentile,
        (float(nominal.kappa_all), nominal_p),
        (robust_nominal, best),
        D.shape[0],
        count[0],
    )
