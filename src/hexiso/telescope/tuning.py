"""Model updating: fit telescope design parameters to target mass properties and modes.

Given a base :class:`~hexiso.telescope.design.TelescopeDesign`, a set of tunable numeric
fields with bounds (:class:`TuningParameter`, named by their ``[telescope]`` keys in the
design file's units) and targets (:class:`TuningTarget`: mass, centre of mass, inertia
about it, clamped-interface natural frequencies), :func:`tune` solves the bounded
nonlinear least-squares problem of docs/theory.md, section 12, with
:func:`scipy.optimize.least_squares`: the residuals are (model - target) / tolerance,
the unknowns each parameter scaled to its bounds (0 at the lower, 1 at the upper bound).

Every evaluation meshes, assembles and solves the FE model
(:func:`~hexiso.telescope.model.build_telescope`, then
:meth:`~hexiso.telescope.model.TelescopeModel.mass_properties` and
:meth:`~hexiso.telescope.model.TelescopeModel.clamped_modes` with only as many modes as
the frequency targets need). The parameters and targets, and how a frequency target
finds its mode by shape (mode tracking), are in :mod:`hexiso.telescope.targets`.
The Jacobian is a forward difference in the scaled unknowns with a step of a fixed share
of each parameter's range (2 % by default): each evaluation re-meshes, so a smaller step
would differentiate the mesh's noise rather than the model. An evaluation that changes
only lumped masses reuses the previous mesh.

>>> from hexiso.telescope.tuning import TuningParameter, TuningTarget, tune  # doctest: +SKIP
>>> r = tune(design, [TuningParameter("strut_width_mm", 12, 30)],          # doctest: +SKIP
...          [TuningTarget("frequency", 285.0, 0.01, relative=True, part="support_frame")])
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import InputError, MeshError
from hexiso.telescope.design import TelescopeDesign
from hexiso.telescope.design import file_unit_factor as _factor
from hexiso.telescope.targets import (
    DIRECTIONS,
    FIRST_MODES,
    MAX_TUNING_MODES,
    QUANTITIES,
    TuningParameter,
    TuningTarget,
    evaluate_targets,
    mode_directions,
    tunable_keys,
)

if TYPE_CHECKING:
    from scipy.optimize import OptimizeResult

    from hexiso.telescope.geometry import TelescopeMesh
    from hexiso.telescope.model import TelescopeModel

__all__ = [
    "DIFF_STEP",
    "DIRECTIONS",
    "MAX_TUNING_MODES",
    "QUANTITIES",
    "TUNING_MESH_SIZE",
    "ParameterResult",
    "TargetResult",
    "TuningParameter",
    "TuningResult",
    "TuningTarget",
    "evaluate_targets",
    "mode_directions",
    "tunable_keys",
    "tune",
]

Progress = Callable[[str], None]

#: Mesh size of a fit when none is given, m (the ``--quick`` telescope mesh).
TUNING_MESH_SIZE = 0.100
#: Forward-difference step of the Jacobian, as a share of each parameter's range.
DIFF_STEP = 0.02


@dataclass(frozen=True)
class ParameterResult:
    """A parameter of a fit: its start and fitted values, in the key's unit."""

    parameter: TuningParameter
    start: float
    fitted: float

    @property
    def at_bound(self) -> bool:
        """The fitted value lies on a bound (within 0.1 % of the range: the solver stays
        strictly inside)."""
        p = self.parameter
        tol = 1e-3 * (p.upper - p.lower)
        return bool(self.fitted <= p.lower + tol or self.fitted >= p.upper - tol)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        p = self.parameter
        return {
            "key": p.key,
            "unit": p.unit,
            "start": self.start,
            "fitted": self.fitted,
            "lower": p.lower,
            "upper": p.upper,
            "at_bound": self.at_bound,
        }


@dataclass(frozen=True)
class TargetResult:
    """A target of a fit against the model's value at the solution.

    Attributes
    ----------
    target : TuningTarget
    value : float
        The model's value, SI.
    mode_number : int or None
        For frequencies, the clamped mode (1-based) that met the target's definition.
    """

    target: TuningTarget
    value: float
    mode_number: int | None = None

    @property
    def error(self) -> float:
        """model - target, SI."""
        return self.value - self.target.value

    @property
    def relative_error(self) -> float:
        """(model - target) / |target| (NaN for a target of 0)."""
        t = self.target.value
        return self.error / abs(t) if t != 0 else math.nan

    @property
    def within(self) -> bool:
        """|model - target| <= the tolerance."""
        return abs(self.error) <= self.target.absolute_tolerance * (1 + 1e-12)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form: ``part``, ``direction``, ``mode`` and ``mode_number`` only
        where the target has them (a frequency), ``relative_error`` only for a target
        other than 0."""
        t = self.target
        out: dict[str, Any] = {"label": t.label, "quantity": t.quantity, "unit": t.unit}
        given = {"part": t.part, "direction": t.direction, "mode": t.mode}
        out |= {k: v for k, v in given.items() if v is not None}
        if self.mode_number is not None:
            out["mode_number"] = self.mode_number
        out |= {
            "value": self.value,
            "target": t.value,
            "tolerance": t.absolute_tolerance,
            "error": self.error,
        }
        if t.value != 0:
            out["relative_error"] = self.relative_error
        out["within"] = self.within
        return out


@dataclass(frozen=True, eq=False)
class TuningResult:
    """The outcome of :func:`tune`.

    Attributes
    ----------
    design : TelescopeDesign
        The base design with the fitted parameters.
    parameters : tuple of ParameterResult
    targets : tuple of TargetResult
        At the solution.
    jacobian : (n_targets, n_parameters) ndarray
        d target / d parameter at the solution, SI per key unit (e.g. Hz per mm).
    sensitivity : (n_targets, n_parameters) ndarray
        Normalised: percent change of the target per percent change of the parameter,
        (d y / d p) (p / y); NaN where the target's value is 0.
    mesh_size : float
        The element size of every evaluation, m.
    evaluations : int
        FE models built and solved.
    iterations : int
        Residual evaluations of the least-squares solver (Jacobians excluded).
    cost : float
        Half the sum of the squared scaled residuals at the solution.
    success : bool
        The solver met a convergence test.
    message : str
        The solver's reason to stop.
    seconds : float
        Wall time, s.
    """

    design: TelescopeDesign
    parameters: tuple[ParameterResult, ...]
    targets: tuple[TargetResult, ...]
    jacobian: NDArray[np.float64]
    sensitivity: NDArray[np.float64]
    mesh_size: float
    evaluations: int
    iterations: int
    cost: float
    success: bool
    message: str
    seconds: float

    @property
    def all_within(self) -> bool:
        """Every target within its tolerance."""
        return all(t.within for t in self.targets)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form (SI targets, parameters in their keys' units)."""
        return {
            "mesh_size_mm": self.mesh_size * 1e3,
            "parameters": [p.as_dict() for p in self.parameters],
            "targets": [t.as_dict() for t in self.targets],
            "all_within": self.all_within,
            "jacobian": self.jacobian.tolist(),
            "sensitivity": self.sensitivity.tolist(),
            "evaluations": self.evaluations,
            "iterations": self.iterations,
            "cost": self.cost,
            "success": self.success,
            "message": self.message,
            "seconds": self.seconds,
        }


def _is_mass(p: TuningParameter) -> bool:
    """A lumped mass of the default budget (it changes no dimension)."""
    return p.field.endswith("_mass")


class _Problem:
    """The scaled least-squares problem: unknowns in [0, 1], cached evaluations."""

    def __init__(
        self,
        design: TelescopeDesign,
        parameters: Sequence[TuningParameter],
        targets: Sequence[TuningTarget],
        mesh_size: float,
        diff_step: float,
        progress: Progress,
    ) -> None:
        self.design, self.parameters, self.targets = design, tuple(parameters), tuple(targets)
        self.mesh_size, self.step, self.say = mesh_size, diff_step, progress
        self.lower = np.array([p.lower for p in parameters])
        self.span = np.array([p.upper for p in parameters]) - self.lower
        self.goal = np.array([t.value for t in targets])
        self.tol = np.array([t.absolute_tolerance for t in targets])
        self.n_modes = FIRST_MODES
        self.evaluations = 0
        self._mesh: tuple[tuple[float, ...], TelescopeMesh] | None = None
        self._cache: dict[tuple[float, ...], tuple[NDArray[np.float64], dict[int, int]]] = {}

    def values_in_units(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Parameter values at the scaled unknowns, in their keys' units."""
        return np.asarray(self.lower + np.clip(x, 0.0, 1.0) * self.span)

    def design_at(self, x: NDArray[np.float64]) -> TelescopeDesign:
        """The design at the scaled unknowns."""
        v = self.values_in_units(x)
        changes = {
            p.field: float(u) * _factor(p.field) for p, u in zip(self.parameters, v, strict=True)
        }
        try:
            return self.design.with_(**changes)
        except InputError as exc:
            shown = {p.key: round(float(u), 6) for p, u in zip(self.parameters, v, strict=True)}
            raise InputError(
                "tune.parameters", shown, f"bounds within which the telescope can be built ({exc})"
            ) from None

    def evaluate(self, x: NDArray[np.float64], what: str) -> NDArray[np.float64]:
        """The model's target values at x (SI), built and solved once per x."""
        key = tuple(float(u) for u in np.round(x, 12))
        if key not in self._cache:
            from hexiso.telescope.model import build_telescope

            # the lumped masses leave the geometry, hence the mesh, as it is
            geometry = tuple(
                u for p, u in zip(self.parameters, key, strict=True) if not _is_mass(p)
            )
            mesh = self._mesh[1] if self._mesh and self._mesh[0] == geometry else None
            model = self._build(build_telescope, x, mesh)
            self._mesh = (geometry, model.mesh)
            values, chosen, n = evaluate_targets(model, self.targets, n_modes=self.n_modes)
            self.n_modes = max(self.n_modes, n if chosen else 0, FIRST_MODES)
            self._cache[key] = (values, chosen)
            self.evaluations += 1
            r = (values - self.goal) / self.tol
            worst = int(np.argmax(np.abs(r)))
            self.say(
                f"evaluation {self.evaluations} ({what}): cost {0.5 * float(r @ r):.4g}, "
                f"largest residual {self.targets[worst].label} {r[worst]:+.3g} tolerances"
            )
        return self._cache[key][0]

    def _build(
        self,
        build: Callable[..., TelescopeModel],
        x: NDArray[np.float64],
        mesh: TelescopeMesh | None,
    ) -> TelescopeModel:
        """The model at x; a failed mesh is tried once more at a 1 % finer size."""
        design = self.design_at(x)
        try:
            return build(design, self.mesh_size, mesh=mesh)
        except MeshError:
            self.say("the mesher failed; meshing again at a 1 % finer size")
        try:
            return build(design, 0.99 * self.mesh_size)
        except MeshError as exc:
            shown = {
                p.key: round(float(u), 6)
                for p, u in zip(self.parameters, self.values_in_units(x), strict=True)
            }
            raise MeshError(f"{exc} at {shown}: narrow the parameters' bounds") from None

    def chosen(self, x: NDArray[np.float64]) -> dict[int, int]:
        """The mode index of each frequency target at an evaluated x."""
        self.evaluate(x, "solution")
        return self._cache[tuple(float(u) for u in np.round(x, 12))][1]

    def residuals(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """(model - target) / tolerance, (n_targets,)."""
        return np.asarray((self.evaluate(x, "step") - self.goal) / self.tol)

    def value_jacobian(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """d values / d x, (n_targets, n_parameters), forward differences (backward
        at the upper bound)."""
        y0 = self.evaluate(x, "step")
        J = np.empty((y0.size, x.size))
        for j in range(x.size):
            h = self.step if x[j] + self.step <= 1.0 else -self.step
            xj = np.array(x, dtype=float)
            xj[j] += h
            J[:, j] = (self.evaluate(xj, f"jacobian {j + 1}/{x.size}") - y0) / h
        return J

    def jacobian(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """d residuals / d x."""
        return np.asarray(self.value_jacobian(x) / self.tol[:, None])


def tune(
    design: TelescopeDesign,
    parameters: Sequence[TuningParameter],
    targets: Sequence[TuningTarget],
    *,
    mesh_size: float | None = None,
    diff_step: float = DIFF_STEP,
    max_iterations: int = 40,
    progress: Progress | None = None,
) -> TuningResult:
    """Fit the parameters so that the FE model meets the targets (least squares).

    Parameters
    ----------
    design : TelescopeDesign
        The base design; its values of the parameters are the start (within bounds).
    parameters : sequence of TuningParameter
        The unknowns, at least one, each key once.
    targets : sequence of TuningTarget
        At least one.
    mesh_size : float, optional
        Element size of every evaluation, m (default :data:`TUNING_MESH_SIZE`).
    diff_step : float
        Forward-difference step as a share of each parameter's range (0 < step <= 0.5).
    max_iterations : int
        Most residual evaluations of the solver (each Jacobian adds one model per
        parameter).
    progress : callable, optional
        Receives a line per model evaluation.

    Returns
    -------
    TuningResult

    Raises
    ------
    InputError
        For a start outside its bounds, a repeated parameter, no targets, or a design
        that cannot be built inside the bounds.
    """
    from scipy.optimize import least_squares

    t0 = time.perf_counter()
    _check_problem(design, parameters, targets, diff_step, max_iterations)
    h = TUNING_MESH_SIZE if mesh_size is None else float(mesh_size)
    prob = _Problem(design, parameters, targets, h, diff_step, progress or (lambda s: None))
    x0 = np.array([(p.value_of(design) - p.lower) / (p.upper - p.lower) for p in parameters])
    sol = least_squares(
        prob.residuals,
        x0,
        jac=prob.jacobian,
        bounds=(0.0, 1.0),
        method="trf",
        x_scale=1.0,
        ftol=1e-3,
        xtol=1e-3,
        gtol=1e-8,
        max_nfev=max_iterations,
    )
    x = np.clip(sol.x, 0.0, 1.0)
    return _result(prob, x0, x, sol, time.perf_counter() - t0)


def _check_problem(
    design: TelescopeDesign,
    parameters: Sequence[TuningParameter],
    targets: Sequence[TuningTarget],
    diff_step: float,
    max_iterations: int,
) -> None:
    if not parameters:
        raise InputError("tune.parameters", [], "at least one parameter")
    if not targets:
        raise InputError("tune.targets", [], "at least one target (or [[tune.modes]])")
    keys = [p.key for p in parameters]
    if len(set(keys)) != len(keys):
        raise InputError("tune.parameters", keys, "each key once")
    if not (math.isfinite(diff_step) and 0 < diff_step <= 0.5):
        raise InputError("tune.diff_step", diff_step, "a share of the range in (0, 0.5]")
    if not 1 <= max_iterations <= 1000:
        raise InputError("tune.max_iterations", max_iterations, "an integer from 1 to 1000")
    lumped = [p.key for p in parameters if _is_mass(p)]
    if lumped and design.masses is not None:
        raise InputError(
            f"tune.parameters.{lumped[0]}",
            next(p.lower for p in parameters if p.key == lumped[0]),
            "a key of the default mass budget, which [telescope.masses] replaces",
        )
    for p in parameters:
        v = p.value_of(design)
        if not p.lower <= v <= p.upper:
            raise InputError(
                f"tune.parameters.{p.key}",
                [p.lower, p.upper],
                f"bounds around the start value {v:.6g} {p.unit}",
            )


def _result(
    prob: _Problem,
    x0: NDArray[np.float64],
    x: NDArray[np.float64],
    sol: OptimizeResult,
    seconds: float,
) -> TuningResult:
    """The result at the solution: values, Jacobian and sensitivities."""
    values = prob.evaluate(x, "solution")
    chosen = prob.chosen(x)
    dydx = prob.value_jacobian(x)
    jac = dydx / prob.span[None, :]  # SI per key unit
    p_fit = prob.values_in_units(x)
    with np.errstate(divide="ignore", invalid="ignore"):
        sens = jac * p_fit[None, :] / values[:, None]
    sens[~np.isfinite(sens)] = math.nan
    r = (values - prob.goal) / prob.tol
    return TuningResult(
        design=prob.design_at(x),
        parameters=tuple(
            ParameterResult(p, float(s), float(f))
            for p, s, f in zip(prob.parameters, prob.values_in_units(x0), p_fit, strict=True)
        ),
        targets=tuple(
            TargetResult(t, float(v), chosen[i] + 1 if i in chosen else None)
            for i, (t, v) in enumerate(zip(prob.targets, values, strict=True))
        ),
        jacobian=np.asarray(jac),
        sensitivity=np.asarray(sens),
        mesh_size=prob.mesh_size,
        evaluations=prob.evaluations,
        iterations=int(sol.nfev),
        cost=0.5 * float(r @ r),
        success=bool(sol.success),
        message=str(sol.message),
        seconds=seconds,
    )
