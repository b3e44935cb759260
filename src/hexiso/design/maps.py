"""Design maps: kappa and the band-fitted frequencies over two design variables.

A map is a plane through a point of the design space (by default the optimum): two of the
problem's search variables vary over their bounds on a grid, the others stay at the
point's values and the eliminated variables follow their equations, so every grid point
satisfies the problem's equalities exactly. The grid is evaluated in one vectorised call.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexiso.core.geometry import symmetric_joints
from hexiso.design.objective import evaluate, expand, numerical_omega2
from hexiso.design.presets import band_stiffnesses
from hexiso.design.problem import _PHI, _THETA, PARAMETERS, UNITS, DesignProblem
from hexiso.errors import InputError

__all__ = ["DesignMap", "check_map_variables", "design_map"]

Array = NDArray[np.float64]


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
        stiffness bounds), Hz; nan where infeasible or without a band.
    stiffness : (ny, nx) ndarray
        The fitted k, N/m (nan without a band).
    center : dict of str to float
        The point the plane passes through.
    band_ratio : float or None
        f_hi / f_lo: kappa above it cannot fit the band.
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

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form (nan as null)."""
        return {
            "x": {"name": self.x_name, "unit": UNITS[self.x_name], "values": self.x.tolist()},
            "y": {"name": self.y_name, "unit": UNITS[self.y_name], "values": self.y.tolist()},
            "kappa": self.kappa.tolist(),
            "f_min_hz": self.f_min.tolist(),
            "f_max_hz": self.f_max.tolist(),
            "stiffness": self.stiffness.tolist(),
            "center": self.center,
            "band_ratio": self.band_ratio,
        }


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
    bx, by = problem.bound(x_name), problem.bound(y_name)
    assert bx is not None and by is not None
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
    if problem.band is not None and feas.any():
        f_min, f_max, kk = _band_grid(problem, vals, feas, GX.shape)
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
    )


def _band_grid(
    problem: DesignProblem, vals: Mapping[str, Array], feas: NDArray[np.bool_], shape: Any
) -> tuple[Array, Array, Array]:
    """Band-fitted f_min, f_max and k on the grid (general model, batched)."""
    band = problem.band
    assert band is not None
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
    if kb is None and "stiffness" in problem.fixed:
        k = np.full_like(lo, problem.fixed["stiffness"])
    else:
        k = band_stiffnesses(lo, hi, 1.0, band, None if kb is None else (kb.lower, kb.upper))
    out = [np.full(int(np.prod(shape)), np.nan) for _ in range(3)]
    out[0][idx] = lo * np.sqrt(k)
    out[1][idx] = hi * np.sqrt(k)
    out[2][idx] = k
    return out[0].reshape(shape), out[1].reshape(shape), out[2].reshape(shape)
