"""Design maps: kappa and the band-fitted frequencies over two design variables.

A map is a plane through a point of the design space (by default the optimum): two of the
problem's search variables vary over their bounds on a grid, the others stay at the
point's values and the eliminated variables follow their equations, so every grid point
satisfies the problem's equalities exactly. The grid is evaluated in one vectorised call.
Besides kappa a map holds, on the same grid, the eliminated variables, h - h* (the
distance of the centre of mass above the compliance centre) and, for each point that
violates an inequality, the constraint it violates most: what bounds the feasible region.

:func:`plane_problem` makes the problem of a plane through a given design (no
optimisation): the two variables over a range around the design's values, nothing else
constrained.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from hexiso.core.closed_form import SymmetricDesign, compliance_center_height
from hexiso.core.geometry import symmetric_joints
from hexiso.design.objective import constraint_terms, evaluate, expand, numerical_omega2
from hexiso.design.presets import band_stiffnesses, fixed_values
from hexiso.design.problem import _PHI, _THETA, PARAMETERS, UNITS, Bound, DesignProblem
from hexiso.errors import InputError
from hexiso.isolator.model import Design

__all__ = [
    "DesignMap",
    "MapConstraint",
    "check_map_variables",
    "default_map_variables",
    "design_map",
    "plane_problem",
    "point_kappa",
]

Array = NDArray[np.float64]

#: The two variables mapped when none are named: the note's design maps' plane.
DEFAULT_MAP_VARIABLES = ("base_radius", _PHI)


@dataclass(frozen=True)
class MapConstraint:
    """An inequality that some points of a map's plane violate.

    Attributes
    ----------
    kind : {"lower", "upper", "positive", "range", "angle difference", "equation", "singular"}
        A variable below its lower or above its upper bound, a length not > 0, a pair
        angle outside 0-180 deg, |theta - phi| below the margin, an eliminated equation
        with no solution, or a design without a finite kappa (a zero frequency).
    name : str
        The parameter (one of :data:`~hexiso.design.problem.PARAMETERS`), "" for
        ``angle difference``, ``equation`` and ``singular``.
    limit : float
        The bound (unit of the parameter), the margin (deg), 0 or 180 (``range``) or
        nan (``equation``, ``singular``).
    equation : str
        The equation without solution (``equation``), else "".
    """

    kind: Literal["lower", "upper", "positive", "range", "angle difference", "equation", "singular"]
    name: str = ""
    limit: float = math.nan
    equation: str = ""


@dataclass(frozen=True, eq=False)
class DesignMap:
    """kappa over a grid of two design variables.

    Attributes
    ----------
    x_name, y_name : str
        The two variables (units of :data:`hexiso.design.problem.UNITS`).
    x, y : (nx,) and (ny,) ndarray
        Grid values.
    kappa : (ny, nx) ndarray
        kappa over the problem's objective modes; nan where a constraint is violated.
    f_min, f_max : (ny, nx) ndarray
        Lowest and highest frequency with k fitted by the band rule (clipped to the
        stiffness bounds), or at the problem's fixed stiffness (the plane through a
        design), Hz; nan where infeasible, or everywhere when the problem has neither.
    stiffness : (ny, nx) ndarray
        That k, N/m (nan as the frequencies).
    center : dict of str to float
        The point the plane passes through.
    band_ratio : float or None
        f_hi / f_lo: kappa above it cannot fit the band.
    derived : dict of str to (ny, nx) ndarray
        The eliminated variables on the grid (units of UNITS; nan where their equation
        has no solution).
    decoupling : (ny, nx) ndarray or None
        h - h*, m: the centre of mass above the compliance centre (Eq. 3, corrected);
        0 where the pairs x/ry and y/rx decouple.
    violated : dict of MapConstraint to (ny, nx) bool ndarray
        For each constraint violated in the plane, the points assigned to it: each
        infeasible point goes to the constraint it violates most (relative to its
        range), an eliminated equation without solution first. Disjoint masks whose
        union is the infeasible region.
    """

    x_name: str
    y_name: str
    x: Array
    y: Array
    kappa: Array
    f_min: Array
    f_max: Array
    stiffness: Array
    center: dict[str, float]
    band_ratio: float | None
    derived: dict[str, Array] = field(default_factory=dict)
    decoupling: Array | None = None
    violated: dict[MapConstraint, NDArray[np.bool_]] = field(default_factory=dict)

    @property
    def feasible(self) -> NDArray[np.bool_]:
        """(ny, nx) bool: where every constraint holds (kappa is finite)."""
        return np.asarray(np.isfinite(self.kappa))

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form: null where a point is infeasible (``null_means`` says so);
        the frequencies and the stiffness left out when the problem gives no stiffness
        (neither a band nor a fixed value), ``band_ratio`` without a band."""
        out: dict[str, Any] = {
            "x": {"name": self.x_name, "unit": UNITS[self.x_name], "values": self.x.tolist()},
            "y": {"name": self.y_name, "unit": UNITS[self.y_name], "values": self.y.tolist()},
            "kappa": self.kappa.tolist(),
        }
        if np.isfinite(self.stiffness).any():
            out["f_min_hz"] = self.f_min.tolist()
            out["f_max_hz"] = self.f_max.tolist()
            out["stiffness"] = self.stiffness.tolist()
        out["center"] = self.center
        if self.band_ratio is not None:
            out["band_ratio"] = self.band_ratio
        if not self.feasible.all():
            out["null_means"] = "an infeasible point: a constraint is violated there"
        return out


def _check_var(problem: DesignProblem, name: str, which: str) -> None:
    plan = problem.plan()
    if name not in PARAMETERS:
        raise InputError(which, name, "a design parameter: " + ", ".join(PARAMETERS))
    if name in plan.derived:
        raise InputError(
            which,
            name,
            f"a search variable of problem {problem.name} ({', '.join(plan.reduced)}); "
            f"{name} is eliminated by {plan.derived[name]}",
        )
    if name == "stiffness":
        raise InputError(which, name, "a geometric variable (kappa does not depend on stiffness)")
    if name not in plan.reduced:
        raise InputError(
            which,
            name,
            f"a variable of problem {problem.name} ({', '.join(plan.reduced)}); give it bounds "
            "in [design.variables] to map it",
        )


def check_map_variables(problem: DesignProblem, x_name: str, y_name: str) -> None:
    """Raise :class:`InputError` unless x and y are two distinct search variables."""
    _check_var(problem, x_name, "--x")
    _check_var(problem, y_name, "--y")
    if x_name == y_name:
        raise InputError("--y", y_name, "a variable different from --x")


def design_map(
    problem: DesignProblem,
    x_name: str,
    y_name: str,
    center: Mapping[str, float],
    resolution: int = 121,
) -> DesignMap:
    """kappa (and band-fitted frequencies) on a grid of two variables, vectorised.

    Parameters
    ----------
    problem : DesignProblem
    x_name, y_name : str
        Two distinct search variables of the problem.
    center : mapping
        Values of the other search variables (e.g. the optimum's design).
    resolution : int
        Grid points per axis (>= 3).

    Returns
    -------
    DesignMap

    Raises
    ------
    InputError
        For a name that is not a search variable, the same name twice, or a bad resolution.
    """
    check_map_variables(problem, x_name, y_name)
    if isinstance(resolution, bool) or not isinstance(resolution, int) or resolution < 3:
        raise InputError("--resolution", resolution, "an integer >= 3")
    plan = problem.plan()
    bx, by = problem.bound_of(x_name), problem.bound_of(y_name)
    xs = np.linspace(bx.lower, bx.upper, resolution)
    ys = np.linspace(by.lower, by.upper, resolution)
    GX, GY = np.meshgrid(xs, ys)
    X = np.empty((GX.size, len(plan.reduced)))
    for j, name in enumerate(plan.reduced):
        if name == x_name:
            X[:, j] = GX.ravel()
        elif name == y_name:
            X[:, j] = GY.ravel()
        else:
            X[:, j] = float(center[name])
    vals, viol = expand(problem, X)
    kap = evaluate(problem, vals)
    feas = (viol <= 0) & np.isfinite(kap)
    kap = np.where(feas, kap, np.nan).reshape(GX.shape)
    nan = np.full(GX.shape, np.nan)
    f_min, f_max, kk = nan, nan.copy(), nan.copy()
    if feas.any() and (problem.band is not None or "stiffness" in problem.fixed):
        f_min, f_max, kk = _frequency_grid(problem, vals, feas, GX.shape)
    unsolved = np.isinf(viol)
    derived = {k: np.where(unsolved, np.nan, vals[k]).reshape(GX.shape) for k in plan.derived}
    return DesignMap(
        x_name,
        y_name,
        xs,
        ys,
        kap,
        f_min,
        f_max,
        kk,
        {k: float(v) for k, v in center.items()},
        None if problem.band is None else problem.band.ratio,
        derived,
        np.where(unsolved, np.nan, _h_minus_h_star(problem, vals)).reshape(GX.shape),
        _violated(problem, vals, feas, unsolved, GX.shape),
    )


def _h_minus_h_star(problem: DesignProblem, v: Mapping[str, Array]) -> Array:
    """h - h*, m, of full designs (Eq. 3, corrected; equal struts)."""
    h = problem.payload.com_height + v["payload_offset"]
    with np.errstate(divide="ignore", invalid="ignore"):
        hstar = compliance_center_height(
            SymmetricDesign(
                v["payload_radius"],
                v["base_radius"],
                np.radians(v[_PHI]),
                np.radians(v[_THETA]),
                height=v["height"],
            )
        )
    return np.asarray(h - hstar, float)


def _violated(
    problem: DesignProblem,
    v: Mapping[str, Array],
    feas: NDArray[np.bool_],
    unsolved: NDArray[np.bool_],
    shape: tuple[int, ...],
) -> dict[MapConstraint, NDArray[np.bool_]]:
    """Each infeasible point's most violated constraint (see :attr:`DesignMap.violated`)."""
    terms = constraint_terms(problem, v)
    keys = list(terms)
    T = np.stack([terms[k] for k in keys])  # (nterms, N)
    worst = np.argmax(T, axis=0)
    out: dict[MapConstraint, NDArray[np.bool_]] = {}
    infeasible = ~feas & ~unsolved
    for i, key in enumerate(keys):
        sel = infeasible & (worst == i) & (T[i] > 0)
        for c, mask in _split(problem, key, v, sel):
            if mask.any():
                out[c] = mask.reshape(shape)
    if unsolved.any():
        eq = next((e for e in problem.plan().derived.values() if e.startswith("h =")), "")
        out[MapConstraint("equation", equation=eq or "an eliminated equation")] = unsolved.reshape(
            shape
        )
    singular = ~feas & ~unsolved & ~np.any(T > 0, axis=0)  # no finite kappa
    if singular.any():
        out[MapConstraint("singular")] = singular.reshape(shape)
    return out


def _split(
    problem: DesignProblem, key: str, v: Mapping[str, Array], sel: NDArray[np.bool_]
) -> list[tuple[MapConstraint, NDArray[np.bool_]]]:
    """The constraint(s) of a term of :func:`constraint_terms` on the points ``sel``."""
    kind, _, name = key.partition(" ")
    if key == "angle difference":
        return [(MapConstraint("angle difference", "", problem.min_angle_difference_deg), sel)]
    if kind == "bound":
        b = problem.bound_of(name)
        below = np.asarray(v[name] < b.lower)
        return [
            (MapConstraint("lower", name, b.lower), sel & below),
            (MapConstraint("upper", name, b.upper), sel & ~below),
        ]
    if kind == "positive":
        return [(MapConstraint("positive", name, 0.0), sel)]
    below = np.asarray(v[name] < 0.0)
    return [
        (MapConstraint("range", name, 0.0), sel & below),
        (MapConstraint("range", name, 180.0), sel & ~below),
    ]


def point_kappa(problem: DesignProblem, values: Mapping[str, float]) -> tuple[float, bool]:
    """kappa of one design of a problem and whether it meets the problem's constraints.

    Parameters
    ----------
    problem : DesignProblem
    values : mapping of str to float
        The problem's search variables (others are ignored), units of UNITS.

    Returns
    -------
    kappa : float
        Over the problem's objective modes (dimensionless).
    feasible : bool
    """
    X = np.array([[float(values[n]) for n in problem.plan().reduced]])
    vals, viol = expand(problem, X)
    k = float(evaluate(problem, vals)[0])
    return k, bool(viol[0] <= 0 and math.isfinite(k))


def default_map_variables(problem: DesignProblem) -> tuple[str, str]:
    """The plane mapped when none is named: R_B and phi if both are search variables,
    else the first two geometric search variables.

    Raises
    ------
    InputError
        When the problem has fewer than two geometric search variables.
    """
    geo = [n for n in problem.plan().reduced if n != "stiffness"]
    if all(n in geo for n in DEFAULT_MAP_VARIABLES):
        return DEFAULT_MAP_VARIABLES
    if len(geo) < 2:
        raise InputError(
            "--x/--y",
            None,
            f"a problem with two geometric search variables (problem {problem.name} has "
            f"{', '.join(geo) or 'none'})",
        )
    return geo[0], geo[1]


def _default_range(name: str, value: float, fixed: Mapping[str, float]) -> tuple[float, float]:
    """The range of a variable around a design's value (see :func:`plane_problem`)."""
    if name in (_PHI, _THETA):
        return max(0.0, value - 30.0), min(180.0, value + 30.0)
    if name == "payload_offset":
        half = 0.5 * fixed["height"]
        return value - half, value + half
    return 0.5 * value, 1.5 * value


def plane_problem(
    design: Design,
    x_name: str,
    y_name: str,
    *,
    ranges: Mapping[str, tuple[float, float]] | None = None,
    name: str = "design",
) -> DesignProblem:
    """The problem of a plane through a design: two variables, no other constraint.

    kappa over all six modes; no band (the design's stiffness is kept), no equality;
    only the physical ranges and theta != phi (the default margin) hold.

    Parameters
    ----------
    design : Design
        Symmetric, equal struts (the centre of the plane).
    x_name, y_name : str
        Two distinct geometric parameters of :data:`~hexiso.design.problem.PARAMETERS`.
    ranges : mapping, optional
        ``{name: (lower, upper)}`` (units of UNITS). By default: pair angles the
        design's value +-30 deg within 0-180 deg; lengths +-50 % of the design's value;
        ``payload_offset`` +-H/2 around it: the design at the centre of the plane.
    name : str
        The problem's label.

    Returns
    -------
    DesignProblem
    """
    fixed = fixed_values(design)
    for which, var in (("--x", x_name), ("--y", y_name)):
        if var not in PARAMETERS:
            raise InputError(which, var, "a design parameter: " + ", ".join(PARAMETERS))
        if var == "stiffness":
            raise InputError(
                which, var, "a geometric variable (kappa does not depend on stiffness)"
            )
    if x_name == y_name:
        raise InputError("--y", y_name, "a variable different from --x")
    given = dict(ranges or {})
    bounds = tuple(
        Bound(n, *given.get(n, _default_range(n, fixed[n], fixed))) for n in (x_name, y_name)
    )
    return DesignProblem(
        name=name,
        payload=design.payload,
        bounds=bounds,
        fixed={k: v for k, v in fixed.items() if k not in (x_name, y_name)},
        description=f"the plane through {name}",
    )


def _frequency_grid(
    problem: DesignProblem,
    vals: Mapping[str, Array],
    feas: NDArray[np.bool_],
    shape: tuple[int, ...],
) -> tuple[Array, Array, Array]:
    """f_min, f_max and k on the grid (general model, batched): k fitted to the
    problem's band, or the problem's fixed stiffness (the plane through a design)."""
    idx = np.flatnonzero(feas)
    pl = problem.payload
    p, b = symmetric_joints(
        vals["payload_radius"][idx],
        vals["base_radius"][idx],
        np.radians(vals[_PHI][idx]),
        np.radians(vals[_THETA][idx]),
    )
    com = np.tile(pl.center_of_mass, (idx.size, 1))
    com[:, 2] += vals["payload_offset"][idx]
    w2, _ = numerical_omega2(p, b, vals["height"][idx], pl.mass, com, pl.inertia)
    f1 = np.sqrt(np.maximum(w2, 0.0)) / (2 * np.pi)  # at k = 1 N/m
    lo, hi = f1[:, 0], f1[:, -1]
    kb = problem.bound("stiffness")
    if problem.band is None or (kb is None and "stiffness" in problem.fixed):
        k = np.full_like(lo, problem.fixed["stiffness"])
    else:
        limits = None if kb is None else (kb.lower, kb.upper)
        k = band_stiffnesses(lo, hi, 1.0, problem.band, limits)
    out = [np.full(int(np.prod(shape)), np.nan) for _ in range(3)]
    out[0][idx] = lo * np.sqrt(k)
    out[1][idx] = hi * np.sqrt(k)
    out[2][idx] = k
    return out[0].reshape(shape), out[1].reshape(shape), out[2].reshape(shape)
