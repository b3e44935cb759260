"""The problem of designing to the requirement: variables, fixed values, constraints.

The variables are the symmetric hexapod's five parameters and the struts' stiffness and
damping (the six struts equal), each with bounds; the others keep the values the problem
fixes (the file's design). Each constraint is optional:

- ``min_isolator_hz``: the lowest isolator mode of the coupled model (telescope on the
  isolator, fixed base) at least this, Hz (the note's isolation / attitude rule: an
  order of magnitude above the attitude bandwidth);
- ``max_stroke_m``: the struts' stroke under the budget's sources (each tonal source at
  its worst speed, the lines' amplitudes added; the largest strut) at most this, m;
- ``max_load_case_stroke_m``: the largest of the note's load cases (note Table 3) at most
  this, m;
- ``strut_length_m``: (lower, upper) of the six strut lengths, m;
- ``attitude_margins``: the attitude loop (its controller and sensor,
  :class:`hexiso.response.attitude.AttitudeControl`) around the budget's rigid bus keeps
  its stated phase and gain margins on every axis (docs/attitude.md);
- ``min_damping_ratio``: the struts' damping ratio at the lowest isolator mode,
  ``zeta_1 = c omega_1 / (2 k)`` (the modal rule hexiso damps the references by), at
  least this: without it a budget whose sources never reach the isolator modes is best
  served by the least damping the bounds allow;
- ``max_decoupling_m``: ``|h - h*|``, the telescope's centre of mass from the hexapod's
  compliance centre (note Eq. 3 in its corrected form), at most this, m: the note's
  decoupling condition h = h* within a tolerance;
- ``max_actuator_force_n`` (a hybrid design): the actuators' force under the sources
  (each tonal source at its worst speed, the largest strut) at most this, N.

D-struts (``dstrut``: K_A in parallel with K_B in series with C_A) take ``stiffness`` as
K_A, ``damping`` as C_A and add K_B (``k_b``). A hybrid design (``active``) adds the loop's
gain and corner frequency to the variables:
its struts are the ``[control]`` loop on the passive stiffness and damping (the actuator
and the parallel spring in the loop's ratio).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from hexiso.design.problem import Bound
from hexiso.errors import InputError

__all__ = [
    "ACTIVE_UNITS",
    "ACTIVE_VARIABLES",
    "DSTRUT_UNITS",
    "DSTRUT_VARIABLES",
    "REQUIREMENT_UNITS",
    "REQUIREMENT_VARIABLES",
    "RequirementProblem",
]

Array = NDArray[np.float64]

#: The variables of a design to the requirement and their units.
REQUIREMENT_UNITS: dict[str, str] = {
    "payload_radius": "m",
    "base_radius": "m",
    "payload_pair_angle_deg": "deg",
    "base_pair_angle_deg": "deg",
    "height": "m",
    "stiffness": "N/m",
    "damping": "N s/m",
}
REQUIREMENT_VARIABLES: tuple[str, ...] = tuple(REQUIREMENT_UNITS)
#: The variables of a hybrid design's loop (the struts' active loop, ``[control]``):
#: the gain (rad/s for IFF, N s/m for DVF) and the IFF corner frequency.
ACTIVE_UNITS: dict[str, str] = {"gain": "rad/s or N s/m", "corner_hz": "Hz"}
ACTIVE_VARIABLES: tuple[str, ...] = tuple(ACTIVE_UNITS)
#: The variable a D-strut adds (its ``stiffness`` is K_A, its ``damping`` C_A): the series
#: stiffness K_B.
DSTRUT_UNITS: dict[str, str] = {"k_b": "N/m"}
DSTRUT_VARIABLES: tuple[str, ...] = tuple(DSTRUT_UNITS)
#: Physical range of each (lower excluded for lengths and the stiffness).
_PHYSICAL: dict[str, tuple[float, float]] = {
    "payload_radius": (0.0, 100.0),
    "base_radius": (0.0, 100.0),
    "payload_pair_angle_deg": (0.0, 180.0),
    "base_pair_angle_deg": (0.0, 180.0),
    "height": (0.0, 100.0),
    "stiffness": (0.0, 1e10),
    "damping": (0.0, 1e8),
    "gain": (0.0, 1e8),
    "corner_hz": (0.0, 1e4),
    "k_b": (0.0, 1e10),
}
_OPEN_BELOW = ("payload_radius", "base_radius", "height", "stiffness", "gain", "k_b")


@dataclass(frozen=True)
class RequirementProblem:
    """A design to the requirement (module docstring).

    Parameters
    ----------
    bounds : tuple of Bound
        The variables (names of :data:`REQUIREMENT_VARIABLES`) with their bounds, in
        :data:`REQUIREMENT_UNITS`.
    fixed : mapping of str to float
        The value of every variable not in ``bounds``; the values it gives the variables
        too are the design the search starts from (:attr:`start`).
    min_isolator_hz, max_stroke_m, max_load_case_stroke_m : float, optional
        The constraints (module docstring); None: not asked.
    min_damping_ratio, max_decoupling_m : float, optional
        The same.
    strut_length_m : (float, float), optional
        Bounds of every strut's length, m.
    attitude_margins : bool
        Whether the attitude loop must keep its stated margins.
    max_actuator_force_n : float, optional
        A hybrid design's actuator force under the sources (the tonal worst case, the
        largest strut) at most this, N.
    active : bool
        Whether the design is a hybrid (the struts' loop of ``[control]``): the variables
        then include :data:`ACTIVE_VARIABLES`.
    dstrut : bool
        Whether the struts are D-struts (three-parameter: ``stiffness`` is K_A,
        ``damping`` C_A, and :data:`DSTRUT_VARIABLES` adds K_B).
    samples : int
        The global stage's Sobol sample (a power of 2 is used, at least this).
    seed : int
        The sample's scrambling seed.
    max_evaluations : int
        The local stage's evaluations (COBYLA).
    name : str
        A label.

    Attributes
    ----------
    start : tuple of float or None
        The variables of the design ``fixed`` gives when it lies inside the bounds (the
        search evaluates it beside its sample), else None.

    Examples
    --------
    >>> from hexiso.design.problem import Bound
    >>> fixed = {"payload_radius": 0.178, "base_radius": 0.2, "payload_pair_angle_deg": 30.0,
    ...          "base_pair_angle_deg": 80.0, "height": 0.12, "damping": 5.0}
    >>> p = RequirementProblem((Bound("stiffness", 100.0, 2000.0),), fixed, min_isolator_hz=1.0)
    >>> p.names, p.constraint_names
    (('stiffness',), ('min_isolator_hz',))
    """

    bounds: tuple[Bound, ...]
    fixed: Mapping[str, float] = field(default_factory=dict)
    min_isolator_hz: float | None = None
    max_stroke_m: float | None = None
    max_load_case_stroke_m: float | None = None
    strut_length_m: tuple[float, float] | None = None
    min_damping_ratio: float | None = None
    max_decoupling_m: float | None = None
    attitude_margins: bool = False
    max_actuator_force_n: float | None = None
    active: bool = False
    dstrut: bool = False
    samples: int = 64
    seed: int = 0
    max_evaluations: int = 150
    name: str = "design"
    start: tuple[float, ...] | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        names = [b.name for b in self.bounds]
        given = [self.fixed.get(n) for n in names]
        inside = all(
            v is not None and b.lower <= float(v) <= b.upper
            for v, b in zip(given, self.bounds, strict=True)
        )
        object.__setattr__(self, "start", tuple(float(v) for v in given) if inside else None)  # type: ignore[arg-type]
        if not names:
            raise InputError("design.variables", {}, "at least one variable with its bounds")
        for b in self.bounds:
            _check_bound(b)
        if len(set(names)) != len(names):
            raise InputError("design.variables", names, "each variable once")
        if self.active and self.dstrut:
            raise InputError("design.isolator", "hybrid and d-strut", "one kind of strut")
        for n in names:
            if n in DSTRUT_UNITS and not self.dstrut:
                raise InputError(
                    f"design.variables.{n}", [b.lower for b in self.bounds if b.name == n],
                    'D-struts ([design] isolator = "d-strut")',
                )  # fmt: skip
            if n in ACTIVE_UNITS and not self.active:
                raise InputError(
                    f"design.variables.{n}", [b.lower for b in self.bounds if b.name == n],
                    'a hybrid design ([design] isolator = "hybrid" with a [control] loop)',
                )  # fmt: skip
        if self.max_actuator_force_n is not None and not self.active:
            raise InputError(
                "design.constraints.max_actuator_force_n", self.max_actuator_force_n,
                'a hybrid design ([design] isolator = "hybrid" with a [control] loop)',
            )  # fmt: skip
        fixed = {k: float(v) for k, v in self.fixed.items() if k not in names}
        missing = [k for k in self.variables if k not in names and k not in fixed]
        if missing:
            raise InputError(
                "design.variables", missing[0], "a value in the design file, or bounds"
            )
        for k, v in fixed.items():
            if k in _PHYSICAL:
                _check_value(f"design.fixed.{k}", k, v)
        object.__setattr__(self, "fixed", {k: fixed[k] for k in self.variables if k in fixed})
        for key in (
            "min_isolator_hz",
            "max_stroke_m",
            "max_load_case_stroke_m",
            "min_damping_ratio",
            "max_decoupling_m",
            "max_actuator_force_n",
        ):
            v = getattr(self, key)
            if v is not None and not (math.isfinite(v) and v > 0):
                raise InputError(f"design.constraints.{key}", v, "a number > 0")
        if self.strut_length_m is not None:
            lo, hi = self.strut_length_m
            if not (0 <= lo < hi and math.isfinite(hi)):
                raise InputError(
                    "design.constraints.strut_length_m", list(self.strut_length_m),
                    "[lower, upper] with 0 <= lower < upper, m",
                )  # fmt: skip
        if self.samples < 4:
            raise InputError("design.samples", self.samples, "at least 4")
        if self.max_evaluations < 1:
            raise InputError("design.max_evaluations", self.max_evaluations, "at least 1")

    @property
    def kind(self) -> str:
        """The struts designed: ``"passive"`` (spring-dampers), ``"hybrid"`` or
        ``"d-strut"``."""
        return "hybrid" if self.active else "d-strut" if self.dstrut else "passive"

    @property
    def variables(self) -> tuple[str, ...]:
        """Every variable of the design: :data:`REQUIREMENT_VARIABLES`, and
        :data:`ACTIVE_VARIABLES` for a hybrid."""
        extra = ACTIVE_VARIABLES if self.active else DSTRUT_VARIABLES if self.dstrut else ()
        return REQUIREMENT_VARIABLES + extra

    @property
    def names(self) -> tuple[str, ...]:
        """The variables, in the order of ``bounds``."""
        return tuple(b.name for b in self.bounds)

    @property
    def lower(self) -> Array:
        """(d,) the variables' lower bounds."""
        return np.array([b.lower for b in self.bounds])

    @property
    def upper(self) -> Array:
        """(d,) the variables' upper bounds."""
        return np.array([b.upper for b in self.bounds])

    @property
    def constraint_names(self) -> tuple[str, ...]:
        """The constraints asked, in a fixed order."""
        keys = (
            "min_isolator_hz", "max_stroke_m", "max_load_case_stroke_m", "strut_length_m",
            "min_damping_ratio", "max_decoupling_m", "attitude_margins", "max_actuator_force_n",
        )  # fmt: skip
        return tuple(k for k in keys if getattr(self, k) not in (None, False))

    def values(self, x: Array) -> dict[str, float]:
        """Every variable's value at the point ``x`` (d,) of the variables."""
        out = dict(self.fixed)
        out.update({n: float(v) for n, v in zip(self.names, np.asarray(x, float), strict=True)})
        return {k: out[k] for k in self.variables}

    def point(self, values: Mapping[str, float]) -> Array:
        """(d,) the variables of a full set of ``values`` (nan for a variable they do
        not have: a passive design beside a hybrid problem has no gain)."""
        return np.array([float(values.get(n, np.nan)) for n in self.names])


def _check_value(field_name: str, name: str, v: float) -> None:
    lo, hi = _PHYSICAL[name]
    low_ok = v > lo if name in _OPEN_BELOW else v >= lo
    if not (math.isfinite(v) and low_ok and v <= hi):
        op = ">" if name in _OPEN_BELOW else ">="
        unit = {**REQUIREMENT_UNITS, **ACTIVE_UNITS, **DSTRUT_UNITS}[name]
        raise InputError(field_name, v, f"{op} {lo:g} and <= {hi:g} {unit}")


def _check_bound(b: Bound) -> None:
    if b.name not in _PHYSICAL:
        raise InputError(
            f"design.variables.{b.name}", [b.lower, b.upper],
            "a variable of the budget objective: "
            + ", ".join(REQUIREMENT_VARIABLES + ACTIVE_VARIABLES + DSTRUT_VARIABLES),
        )  # fmt: skip
    field_name = f"design.variables.{b.name}"
    _check_value(field_name, b.name, b.lower)
    _check_value(field_name, b.name, b.upper)
    if not b.lower < b.upper:
        raise InputError(field_name, [b.lower, b.upper], "lower < upper")
