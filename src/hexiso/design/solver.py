"""The global design solver: a Sobol sample, Nelder-Mead refinement and a certificate.

:func:`optimize` minimises kappa over a problem's reduced variables (the equalities
eliminated exactly by :func:`hexiso.design.objective.expand`): a scrambled Sobol sample
of the reduced box, evaluated in one vectorised call, then a derivative-free Nelder-Mead
refinement from the best distinct candidates (kappa is a max/min of eigenvalues,
non-smooth where they cross, so no gradient method is used), with infeasible points
ranked above every feasible one so the iterates that count stay exactly feasible. The
strut stiffness is then chosen by the band rule. The result carries a certificate: the
gap between its kappa and the best kappa of an independent, denser Sobol sample.

References
----------
.. [1] The seed note, section IV, Eqs. 3-14 and Tables 1-2.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hexiso.core.geometry import Hexapod, symmetric_joints
from hexiso.core.modal import DOF_NAMES
from hexiso.core.payload import RigidPayload
from hexiso.design.objective import evaluate, expand, numerical_kappa
from hexiso.design.optset import OptimalSet, optimal_set
from hexiso.design.presets import band_stiffness
from hexiso.design.problem import (
    _FLAT_ANGLES,
    _PHI,
    _THETA,
    PARAMETERS,
    UNITS,
    DesignProblem,
    symmetric_kappa_bound,
)
from hexiso.design.result import DesignResult, constraint_report
from hexiso.errors import OptimizationError
from hexiso.infra.arrays import Arrays, pack, unpack
from hexiso.isolator.system import IsolationSystem

__all__ = ["SearchOutcome", "finish", "optimize", "search"]

Array = NDArray[np.float64]

#: Strut stiffness at which the spectrum is computed before the band rule, N/m (kappa
#: does not depend on it).
_K_REF = 1000.0


def _sobol(d: int, n: int, seed: int) -> Array:
    """A scrambled Sobol sample of the unit cube: (2^m, d), 2^m >= max(n, 16)."""
    from scipy.stats import qmc

    m = max(4, math.ceil(math.log2(n)))
    return np.asarray(qmc.Sobol(d, scramble=True, seed=seed).random_base2(m))


def _penalised(problem: DesignProblem, U: Array, lo: Array, hi: Array) -> tuple[Array, Array]:
    """kappa where feasible; where not, 1e6 + violation (ranked above any feasible point)."""
    X = lo + U * (hi - lo)
    vals, viol = expand(problem, X)
    k = evaluate(problem, vals)
    feas = viol <= 0.0
    out = np.where(feas & np.isfinite(k), k, 1e6 + np.minimum(viol, 1e6))
    return out, viol


@dataclass(frozen=True)
class SearchOutcome:
    """What the global search found, before the result is re-evaluated (:func:`finish`).

    Attributes
    ----------
    x : (d,) ndarray
        The optimum in the problem's reduced variables (units of :data:`UNITS`).
    kappa : float
        Its kappa (search model).
    evaluations : (int, int, int)
        Objective evaluations of the search, the certificate and the optimal-set analysis.
    seconds : float
        Wall time of the search, s.
    certificate : float
        Best feasible kappa of the independent dense sample.
    optimal_set : OptimalSet
    """

    x: Array
    kappa: float
    evaluations: tuple[int, int, int]
    seconds: float
    certificate: float
    optimal_set: OptimalSet

    def to_arrays(self) -> Arrays:
        """Its fields as named arrays (:func:`hexiso.infra.arrays.pack`; the model cache)."""
        return {**pack(self, skip=("optimal_set",)), **self.optimal_set.to_arrays()}

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, NDArray[np.generic]]) -> SearchOutcome:
        """The outcome of :meth:`to_arrays`."""
        return unpack(cls, arrays, optimal_set=OptimalSet.from_arrays(arrays))


def optimize(
    problem: DesignProblem, *, refine_starts: int = 6, set_starts: int = 12
) -> DesignResult:
    """Minimise kappa globally (Sobol sample + Nelder-Mead refinement), then fit k.

    Parameters
    ----------
    problem : DesignProblem
    refine_starts : int
        How many distinct best sample points start a local refinement.
    set_starts : int
        How many spread-out sample points are polished onto the optimal set
        (:func:`~hexiso.design.optset.optimal_set`).

    Returns
    -------
    DesignResult

    Raises
    ------
    OptimizationError
        When no sampled point satisfies the constraints; the message gives the closest
        point found (least total violation) and what it violates.

    Notes
    -----
    ``optimize(p) == finish(p, search(p))``: :func:`search` is the costly part (its
    outcome is what a cache keeps), :func:`finish` the re-evaluation at the optimum.

    Examples
    --------
    The note's local-dynamic-isotropy problem (section IV.C) for the reference payload,
    with fewer refinements than by default (the same kappa here):

    >>> import numpy as np
    >>> from hexiso import RigidPayload
    >>> from hexiso.design import optimize, preset
    >>> payload = RigidPayload(14.233, [0.0, 0.0, 0.03592], [0.19728, 0.19728, 0.20323])
    >>> note_table1 = {"payload_radius": 0.178, "base_radius": 0.2,
    ...     "payload_pair_angle_deg": 0.0, "base_pair_angle_deg": 120.0, "height": 0.0951,
    ...     "stiffness": 546.4, "payload_offset": 0.0}
    >>> problem = preset("note-ldi", payload, note_table1)
    >>> result = optimize(problem, refine_starts=2, set_starts=2)
    >>> round(result.kappa, 4), result.feasible, result.band_fits
    (2.0149, True, True)
    >>> np.round(result.frequencies_hz[[0, -1]], 3)  # Hz: the lowest at the band's 1 Hz
    array([1.   , 2.015])
    """
    return finish(problem, search(problem, refine_starts=refine_starts, set_starts=set_starts))


def search(
    problem: DesignProblem, *, refine_starts: int = 6, set_starts: int = 12
) -> SearchOutcome:
    """The global search of :func:`optimize`: sample, refinements, certificate, optimal set.

    Parameters and errors as :func:`optimize`.
    """
    t0 = time.perf_counter()
    names = problem.plan().reduced
    lo = np.array([problem.bound(n).lower for n in names])  # type: ignore[union-attr]
    hi = np.array([problem.bound(n).upper for n in names])  # type: ignore[union-attr]
    if not names:
        f_best, viol = _penalised(problem, np.zeros((1, 0)), lo, hi)
        if not viol[0] <= 0:
            raise OptimizationError(_infeasible_message(problem, np.zeros((1, 0)), lo, hi))
        U_best, f_best_val, evals = np.zeros(0), float(f_best[0]), 1
        cert, cert_evals = f_best_val, 0
    else:
        U_best, f_best_val, evals = _search(problem, lo, hi, refine_starts)
        cert, cert_evals = _certificate(problem, lo, hi)
    oset, set_evals = optimal_set(problem, lo, hi, U_best, f_best_val, starts=set_starts)
    seconds = time.perf_counter() - t0
    x_best = lo + U_best * (hi - lo)
    return SearchOutcome(x_best, f_best_val, (evals, cert_evals, set_evals), seconds, cert, oset)


def finish(problem: DesignProblem, outcome: SearchOutcome) -> DesignResult:
    """The :class:`DesignResult` of a search outcome: k by the band rule, the modes."""
    return _finish(
        problem,
        outcome.x,
        outcome.kappa,
        outcome.evaluations,
        outcome.seconds,
        outcome.certificate,
        outcome.optimal_set,
    )


def _search(
    problem: DesignProblem, lo: Array, hi: Array, refine_starts: int
) -> tuple[Array, float, int]:
    """The sample and the refinements: best point of the unit cube, its value, evaluations."""
    from scipy.optimize import minimize

    d = lo.size
    U = _sobol(d, problem.samples, problem.seed)
    f, viol = _penalised(problem, U, lo, hi)
    evals = U.shape[0]
    feas = viol <= 0
    if not np.any(feas):
        raise OptimizationError(_infeasible_message(problem, U, lo, hi, viol))
    order = np.argsort(f)
    U_best, f_best = U[order[0]].copy(), float(f[order[0]])

    def fun(u: Array) -> float:
        if np.any(u < 0.0) or np.any(u > 1.0):
            return 2e6 + float(np.sum(np.maximum(-u, 0) + np.maximum(u - 1, 0)))
        return float(_penalised(problem, u[None, :], lo, hi)[0][0])

    for s in _starts(U, order, feas, refine_starts):
        step = 0.05
        simplex = np.vstack(
            [s] + [s + step * np.eye(d)[i] * (1 if s[i] < 0.5 else -1) for i in range(d)]
        )
        options = {
            "initial_simplex": simplex,
            "xatol": 1e-10,
            "fatol": 1e-13,
            "maxfev": 600 * d,
            "adaptive": d > 2,
        }
        res = minimize(fun, s, method="Nelder-Mead", options=options)
        evals += int(res.nfev)
        if res.fun < f_best:
            U_best, f_best = np.asarray(res.x, float), float(res.fun)
    return U_best, f_best, evals


def _starts(U: Array, order: NDArray[np.intp], feas: NDArray[np.bool_], count: int) -> list[Array]:
    """Up to ``count`` best feasible sample points, pairwise more than 0.05 apart (max norm)."""
    starts: list[Array] = []
    for i in order[: 50 * count]:
        if not feas[i]:
            break
        if all(np.max(np.abs(U[i] - s)) > 0.05 for s in starts):
            starts.append(U[i])
        if len(starts) >= count:
            break
    return starts


def _certificate(problem: DesignProblem, lo: Array, hi: Array) -> tuple[float, int]:
    """Best feasible kappa of an independent dense Sobol sample, and its size."""
    Uc = _sobol(lo.size, problem.certificate_samples, problem.seed + 7919)
    cert = math.inf
    for chunk in np.array_split(Uc, max(1, Uc.shape[0] // 65536)):
        fc, vc = _penalised(problem, chunk, lo, hi)
        fc = np.where(vc <= 0, fc, np.inf)
        cert = min(cert, float(np.min(fc)))
    return cert, Uc.shape[0]


def _infeasible_message(
    problem: DesignProblem, U: Array, lo: Array, hi: Array, viol: Array | None = None
) -> str:
    names = problem.plan().reduced
    X = lo + U * (hi - lo)
    vals, v = expand(problem, X)
    if viol is None:
        viol = v
    finite = np.isfinite(viol)
    i = int(np.argmin(np.where(finite, viol, np.inf))) if np.any(finite) else 0
    point = {k: float(vals[k][i]) for k in PARAMETERS if k != "stiffness"}
    broken = []
    for b in problem.bounds:
        x = float(vals[b.name][i])
        if b.name != "stiffness" and not (b.lower <= x <= b.upper):
            broken.append(f"{b.name} = {x:.6g} outside [{b.lower:g}, {b.upper:g}] {UNITS[b.name]}")
    if not np.any(finite):
        broken.append(
            "an eliminated equation ("
            + "; ".join(problem.plan().derived.values())
            + ") has no solution"
        )
    pt = ", ".join(f"{k} = {x:.6g}" for k, x in point.items())
    given = [
        f"{k} = {problem.fixed[k]:g} {UNITS[k]}"
        for k in PARAMETERS
        if k not in problem.free and problem.fixed_from.get(k) == "file"
    ]
    return (
        f"problem {problem.name}: infeasible constraints: no point of the {len(U)}-point sample "
        f"over {', '.join(names) or 'no free variable'} satisfies them. Closest point found: {pt}"
        + (" (violates: " + "; ".join(broken) + ")" if broken else "")
        + (". Fixed by the design file: " + ", ".join(given) if given else "")
    )


def _finish(
    problem: DesignProblem,
    x: Array,
    kappa_search: float,
    evaluations: tuple[int, int, int],
    seconds: float,
    cert: float,
    oset: OptimalSet,
) -> DesignResult:
    """The result at the optimum ``x`` (reduced variables): k by the band rule, modes.

    ``evaluations``: of the search, the certificate and the optimal-set analysis.
    """
    evals, cert_evals, set_evals = evaluations
    vals, viol = expand(problem, x[None, :])
    design = {k: float(vals[k][0]) for k in PARAMETERS}
    payload = problem.payload.shifted(design["payload_offset"])
    hexapod = Hexapod.symmetric(*(design[k] for k in PARAMETERS[:5]))
    k_ref = design["stiffness"] if "stiffness" not in problem.free else _K_REF
    m_ref = IsolationSystem(hexapod, payload, np.full(6, k_ref)).modes()
    k, notes = _fit_stiffness(problem, m_ref.frequencies_hz, k_ref)
    design["stiffness"] = k
    system = IsolationSystem(hexapod, payload, np.full(6, k))
    m = system.modes()
    f = m.frequencies_hz
    hstar = system.compliance_center_height
    if hstar is None:  # a symmetric hexapod always has one
        raise OptimizationError(f"{problem.name}: the optimum's geometry has no compliance centre")
    h = payload.com_height
    band_fits = _band_fits(problem, f, notes)
    flat = [*problem.plan().flat, *_numeric_flat(problem, x, kappa_search)]
    if flat:
        notes.append(
            "kappa is constant along " + "; ".join(flat) + ": the optimum is not unique there"
        )
    if not viol[0] <= 0:
        notes.append("the returned point violates a constraint")
    return DesignResult(
        problem=problem,
        design=design,
        hexapod=hexapod,
        payload=payload,
        stiffness=k,
        kappa=_objective_kappa(problem, design, payload, f),
        kappa_search=kappa_search,
        kappa_all=m.kappa,
        frequencies_hz=f,
        dominant_dof=m.dominant_dof,
        shapes_eq15=m.shapes_eq15,
        compliance_center_height=float(hstar),
        center_of_mass_height=h,
        kappa_bound=symmetric_kappa_bound(problem.payload),
        constraints=constraint_report(problem, design, f, hstar, h),
        band_fits=band_fits,
        flat_directions=tuple(flat),
        optimal_set=oset,
        evaluations=evals,
        certificate_evaluations=cert_evals,
        seconds=seconds,
        certificate_kappa=cert,
        certificate_gap=cert - kappa_search,
        optimal_set_evaluations=set_evals,
        notes=tuple(notes),
    )


def _band_fits(problem: DesignProblem, f: Array, notes: list[str]) -> bool | None:
    """Whether the band holds the spectrum f (Hz); notes when it cannot (None: no band)."""
    band = problem.band
    if band is None:
        return None
    kappa_all = float(f[-1] / f[0])
    if kappa_all > band.ratio:
        notes.append(
            f"the band [{band.f_lo:g}, {band.f_hi:g}] Hz cannot hold the "
            f"spectrum: kappa = {kappa_all:.4f} > f_hi/f_lo = {band.ratio:.4f}"
        )
    return bool(f[0] >= band.f_lo * (1 - 1e-9) and f[-1] <= band.f_hi * (1 + 1e-9))


def _fit_stiffness(problem: DesignProblem, f_ref: Array, k_ref: float) -> tuple[float, list[str]]:
    """The strut stiffness by the band rule (clipped to its bounds), N/m, and notes."""
    notes: list[str] = []
    kb = problem.bound("stiffness")
    k = k_ref
    if problem.band is not None and kb is not None:
        k_raw = band_stiffness(f_ref, k_ref, problem.band, None)
        k = band_stiffness(f_ref, k_ref, problem.band, (kb.lower, kb.upper))
        if k != k_raw:
            notes.append(
                f"the band rule wants k = {k_raw:.6g} N/m, outside the stiffness bounds "
                f"[{kb.lower:g}, {kb.upper:g}]: clipped to {k:.6g} N/m"
            )
    elif kb is not None:
        k = kb.lower
        notes.append("no band: stiffness set to its lower bound (kappa does not depend on it)")
    return k, notes


def _objective_kappa(
    problem: DesignProblem, design: dict[str, float], payload: RigidPayload, f: Array
) -> float:
    """kappa over the objective's modes by the general model (f: all six, Hz)."""
    if tuple(problem.objective) == DOF_NAMES:
        return float(f[-1] / f[0])
    p, b = symmetric_joints(
        [design["payload_radius"]],
        [design["base_radius"]],
        np.radians([design[_PHI]]),
        np.radians([design[_THETA]]),
    )
    return float(
        numerical_kappa(
            p,
            b,
            [design["height"]],
            payload.mass,
            payload.center_of_mass,
            payload.inertia,
            problem.objective,
        )[0]
    )


def _numeric_flat(problem: DesignProblem, x: Array, f0: float) -> list[str]:
    """Reduced variables along which kappa is constant (to 1e-12) near the optimum."""
    plan = problem.plan()
    out = []
    for j, name in enumerate(plan.reduced):
        if _FLAT_ANGLES in plan.flat and name in (_PHI, _THETA):
            continue
        b = problem.bound_of(name)
        step = 1e-3 * (b.upper - b.lower)
        X = np.repeat(x[None, :], 2, axis=0)
        X[0, j] = min(x[j] + step, b.upper)
        X[1, j] = max(x[j] - step, b.lower)
        vals, viol = expand(problem, X)
        k = evaluate(problem, vals)
        ok = (viol <= 0) & (X[:, j] != x[j])
        if np.any(ok) and np.all(np.abs(k[ok] - f0) <= 1e-12 * f0):
            out.append(f"{name} (kappa unchanged over +/-0.1% of its range)")
    return out
