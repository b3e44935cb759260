"""The optimal set of a design problem: its dimension, ranges and two far-apart members.

kappa often reaches its optimum f* on a family of designs, not one point (the note's LDI
problem: a surface in (R_B, phi, H); with h = h*: a curve). :func:`optimal_set` finds it
after the global search (:func:`hexiso.design.solver.optimize`):

* the **dimension** by successive fixing: starting from the optimum x*, each reduced
  variable in turn is displaced (5 % of its range, either side) and held, together with
  those already held, while Nelder-Mead polishes the others; when f* is still reached
  (within ``tol``) the variable is free over the set. The count of variables held is
  the dimension (0: a unique optimum);
* the **ranges** and **members** from a Sobol sample of the reduced box: the best
  spread-out candidates are polished onto the optimum with every variable free and kept
  when they reach f* within ``tol``; the ranges are the min/max of every variable over
  the kept points and the members the pair at the largest normalised distance.

Everything is deterministic (fixed seeds). See docs/optimization.md.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexiso.design.objective import evaluate, expand
from hexiso.design.problem import PARAMETERS, DesignProblem
from hexiso.infra.arrays import Arrays, CodecError

__all__ = ["OptimalSet", "optimal_set"]

Array = NDArray[np.float64]

#: Relative tolerance on kappa for a point to belong to the optimal set.
TOL = 1e-7


@dataclass(frozen=True)
class OptimalSet:
    """The set of designs that reach the optimum kappa.

    Attributes
    ----------
    dimension : int
        Its dimension (0: the optimum is unique).
    free : tuple of str
        The reduced variables found free over the set (the designer may choose them for
        other reasons: stroke, envelope, strut length); ``len(free) == dimension``.
    ranges : dict of str to (float, float)
        Min and max of each design variable over the points found in the set (units of
        :data:`~hexiso.design.problem.UNITS`).
    members : tuple of dict
        Two far-apart designs of the set (every parameter but stiffness).
    member_kappa : tuple of float
        kappa of each member (search model).
    points : int
        How many polished points were found in the set.
    tolerance : float
        Relative tolerance on kappa.
    """

    dimension: int
    free: tuple[str, ...]
    ranges: dict[str, tuple[float, float]]
    members: tuple[dict[str, float], ...]
    member_kappa: tuple[float, ...]
    points: int
    tolerance: float

    def to_arrays(self) -> Arrays:
        """The set as named arrays (its fields as JSON, exact: floats by their shortest
        repr; the model cache)."""
        return {"optimal_set": np.asarray(json.dumps(dataclasses.asdict(self)))}

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, NDArray[np.generic]]) -> OptimalSet:
        """The set of :meth:`to_arrays`.

        Raises
        ------
        CodecError
            When the arrays do not hold every field.
        """
        try:
            d = json.loads(str(arrays["optimal_set"]))
            value = cls(
                dimension=int(d.pop("dimension")),
                free=tuple(str(v) for v in d.pop("free")),
                ranges={k: (float(v[0]), float(v[1])) for k, v in d.pop("ranges").items()},
                members=tuple({str(k): float(x) for k, x in m.items()} for m in d.pop("members")),
                member_kappa=tuple(float(k) for k in d.pop("member_kappa")),
                points=int(d.pop("points")),
                tolerance=float(d.pop("tolerance")),
            )
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise CodecError(f"arrays of an OptimalSet: {exc!r}") from None
        if d:
            raise CodecError(f"arrays of an OptimalSet: unknown fields {sorted(d)}")
        return value

    def sentence(self) -> str:
        """One sentence: the dimension, the free variables and the ranges."""
        if self.dimension == 0:
            return "optimal set: a single design (dimension 0): the optimum is unique"
        rng = ", ".join(f"{k} {lo:.4g} to {hi:.4g}" for k, (lo, hi) in self.ranges.items())
        return (
            f"optimal set: dimension {self.dimension}; {', '.join(self.free)} free to choose "
            f"for other reasons (stroke, envelope, strut length); ranges found: {rng}"
        )

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form (``ranges`` as [lo, hi] lists)."""
        return {
            "dimension": self.dimension,
            "free": list(self.free),
            "ranges": {k: [lo, hi] for k, (lo, hi) in self.ranges.items()},
            "members": [dict(m) for m in self.members],
            "member_kappa": list(self.member_kappa),
            "points": self.points,
            "tolerance": self.tolerance,
        }


class _Objective:
    """kappa (penalised) on the unit cube of the reduced box, with some variables held."""

    def __init__(self, problem: DesignProblem, lo: Array, hi: Array) -> None:
        self.problem, self.lo, self.hi = problem, lo, hi
        self.evaluations = 0

    def batch(self, U: Array) -> Array:
        """kappa of (n, d) unit-cube points; inf where infeasible or outside the cube."""
        vals, viol = expand(self.problem, self.lo + U * (self.hi - self.lo))
        k = evaluate(self.problem, vals)
        self.evaluations += U.shape[0]
        inside = np.all((U >= 0.0) & (U <= 1.0), axis=1)
        return np.where((viol <= 0) & inside & np.isfinite(k), k, np.inf)

    def polish(self, u0: Array, held: NDArray[np.bool_]) -> tuple[Array, float]:
        """Nelder-Mead over the variables not ``held``, from ``u0``: point and kappa."""
        from scipy.optimize import minimize

        free = np.flatnonzero(~held)
        f0 = float(self.batch(u0[None, :])[0])
        if free.size == 0 or not np.isfinite(f0):
            return u0, f0

        def fun(z: Array) -> float:
            u = u0.copy()
            u[free] = z
            f = float(self.batch(u[None, :])[0])
            return f if np.isfinite(f) else 1e6

        s = u0[free]
        step = np.where(s < 0.5, 0.02, -0.02)
        simplex = np.vstack([s] + [s + step[i] * np.eye(free.size)[i] for i in range(free.size)])
        opts = {"initial_simplex": simplex, "xatol": 1e-11, "fatol": 1e-14, "maxfev": 400}
        res = minimize(fun, s, method="Nelder-Mead", options=opts)
        u = u0.copy()
        u[free] = res.x
        return u, float(res.fun)


def optimal_set(
    problem: DesignProblem,
    lo: Array,
    hi: Array,
    u_best: Array,
    f_best: float,
    *,
    tol: float = TOL,
    starts: int = 12,
) -> tuple[OptimalSet, int]:
    """The optimal set around the optimum ``u_best`` (unit cube of the reduced box).

    Parameters
    ----------
    problem : DesignProblem
    lo, hi : (d,) ndarray
        Bounds of the reduced variables (units of UNITS).
    u_best : (d,) ndarray
        The optimum in the unit cube.
    f_best : float
        Its kappa.
    tol : float
        Relative tolerance on kappa.
    starts : int
        Spread-out sample points polished onto the set (its members beyond the probes).

    Returns
    -------
    OptimalSet
    int
        Objective evaluations spent.
    """
    obj = _Objective(problem, lo, hi)
    names = problem.plan().reduced
    reach = _reacher(f_best, tol)
    free, probes = _dimension(obj, u_best, reach)
    kept = [u_best, *probes, *_cloud(obj, u_best, reach, starts=starts)]
    P = np.array(kept).reshape(len(kept), lo.size)
    vals, _ = expand(problem, lo + P * (hi - lo))
    keys = [k for k in PARAMETERS if k in problem.free and k != "stiffness"]
    ranges = {k: (float(np.min(vals[k])), float(np.max(vals[k]))) for k in keys}
    i, j = _far_pair(P)
    members = tuple({k: float(vals[k][n]) for k in keys} for n in (i, j))
    kappa = obj.batch(P[[i, j]])
    out = OptimalSet(
        dimension=len(free),
        free=tuple(names[n] for n in free),
        ranges=ranges,
        members=members,
        member_kappa=(float(kappa[0]), float(kappa[1])),
        points=P.shape[0],
        tolerance=tol,
    )
    return out, obj.evaluations


def _reacher(f_best: float, tol: float) -> Callable[[float], bool]:
    """Whether a kappa reaches the optimum f_best within the relative tolerance."""
    return lambda f: bool(np.isfinite(f) and f <= f_best * (1.0 + tol))


def _dimension(
    obj: _Objective, u_best: Array, reach: Callable[[float], bool]
) -> tuple[list[int], list[Array]]:
    """Reduced variables free over the set (successive fixing) and the points found."""
    d = u_best.size
    held = np.zeros(d, dtype=bool)
    target = u_best.copy()
    free: list[int] = []
    probes: list[Array] = []
    for j in range(d):
        for delta in (0.05, -0.05):
            u0 = target.copy()
            u0[j] = u_best[j] + delta
            if not 0.0 <= u0[j] <= 1.0:
                continue
            h = held.copy()
            h[j] = True
            u, f = obj.polish(u0, h)
            if reach(f):
                held, target = h, u
                free.append(j)
                probes.append(u)
                break
    return free, probes


def _cloud(
    obj: _Objective,
    u_best: Array,
    reach: Callable[[float], bool],
    *,
    n: int = 1024,
    starts: int = 12,
) -> list[Array]:
    """Polished points of the set from the best spread-out points of a Sobol sample."""
    from scipy.stats import qmc

    d = u_best.size
    if d == 0:
        return []
    U = np.asarray(qmc.Sobol(d, scramble=True, seed=20261).random(n))
    f = obj.batch(U)
    good = np.flatnonzero(np.isfinite(f))
    if good.size == 0:
        return []
    cand = U[good[np.argsort(f[good])[: max(starts, good.size // 16)]]]
    chosen = [u_best]
    picks: list[Array] = []
    for _ in range(min(starts, cand.shape[0])):
        dist = np.min([np.max(np.abs(cand - c), axis=1) for c in chosen], axis=0)
        k = int(np.argmax(dist))
        chosen.append(cand[k])
        picks.append(cand[k])
    out = []
    for s in picks:
        u, fu = obj.polish(s, np.zeros(d, dtype=bool))
        if reach(fu):
            out.append(u)
    return out


def _far_pair(P: Array) -> tuple[int, int]:
    """Indices of the two rows of P (unit-cube points) the farthest apart."""
    D = np.linalg.norm(P[:, None, :] - P[None, :, :], axis=2)
    i, j = np.unravel_index(int(np.argmax(D)), D.shape)
    return int(i), int(j)
