"""Design problems: variables, bounds, eliminated equalities, objective and band.

A problem (:class:`DesignProblem`) has bounded variables among :data:`PARAMETERS`,
equality constraints that are *eliminated exactly* (theta + phi = const, rotational
isotropy H = H*, decoupling h = h*: each one makes a variable a function of the others,
see :meth:`DesignProblem.plan`), inequality constraints (the bounds of every variable,
derived ones included; |theta - phi| >= a margin, i.e. theta != phi) and a band.
Construction validates it (physical ranges, the band against the kappa bound of
docs/theory.md, section 4).

References
----------
.. [1] The seed note, section IV.C (the note's constraints).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from hexiso.core import closed_form as cf
from hexiso.core.modal import DOF_NAMES
from hexiso.core.payload import RigidPayload
from hexiso.errors import InputError, OptimizationError

__all__ = [
    "BAND_RULES",
    "FIXED_SOURCES",
    "OBJECTIVE_GROUPS",
    "PARAMETERS",
    "PHYSICAL",
    "UNITS",
    "Band",
    "Bound",
    "DesignProblem",
    "Plan",
    "symmetric_kappa_bound",
]

Array = NDArray[np.float64]

#: The design parameters a problem may vary, with their units. The first five are the
#: ``[hexapod]`` keys of a symmetric design, ``stiffness`` is the equal strut stiffness
#: and ``payload_offset`` a z shift of the payload relative to the payload joint plane
#: (an adapter height: it moves the centre of mass by the same amount).
PARAMETERS: tuple[str, ...] = (
    "payload_radius",
    "base_radius",
    "payload_pair_angle_deg",
    "base_pair_angle_deg",
    "height",
    "stiffness",
    "payload_offset",
)
#: Where the value of a parameter a problem does not vary comes from: ``file`` the design
#: file (the caller's values), ``preset`` the preset's own value (the note's), ``default``
#: hexiso's value for a parameter no one gives (``payload_offset`` = 0: no adapter).
FIXED_SOURCES: tuple[str, ...] = ("file", "preset", "default")
UNITS: dict[str, str] = {
    "payload_radius": "m",
    "base_radius": "m",
    "payload_pair_angle_deg": "deg",
    "base_pair_angle_deg": "deg",
    "height": "m",
    "stiffness": "N/m",
    "payload_offset": "m",
}
#: Physical range of each parameter: (lower, upper, lower bound excluded).
PHYSICAL: dict[str, tuple[float, float, bool]] = {
    "payload_radius": (0.0, math.inf, True),
    "base_radius": (0.0, math.inf, True),
    "payload_pair_angle_deg": (0.0, 180.0, False),
    "base_pair_angle_deg": (0.0, 180.0, False),
    "height": (0.0, math.inf, True),
    "stiffness": (0.0, math.inf, True),
    "payload_offset": (-math.inf, math.inf, False),
}
#: Named mode subsets of the objective.
OBJECTIVE_GROUPS: dict[str, tuple[str, ...]] = {
    "all": DOF_NAMES,
    "rotational": ("rx", "ry", "rz"),
    "translational": ("x", "y", "z"),
}
#: Stiffness rules: ``lowest`` puts the lowest frequency at f_lo; ``centre`` puts the
#: band's geometric centre sqrt(f_lo f_hi) at the spectrum's sqrt(f_min f_max).
BAND_RULES: tuple[str, ...] = ("lowest", "centre")

#: The pair angles phi (payload) and theta (base), deg.
_PHI, _THETA = "payload_pair_angle_deg", "base_pair_angle_deg"
_FLAT_ANGLES = f"{_PHI} + {_THETA}"


@dataclass(frozen=True)
class Bound:
    """A bounded design variable.

    Attributes
    ----------
    name : str
        One of :data:`PARAMETERS`.
    lower, upper : float
        Bounds in the unit of :data:`UNITS` (deg for ``_deg`` names).
    """

    name: str
    lower: float
    upper: float

    def contains(self, x: Array, tol: float = 0.0) -> NDArray[np.bool_]:
        """Whether values lie within the bounds (with an absolute tolerance)."""
        return np.asarray((x >= self.lower - tol) & (x <= self.upper + tol))

    def violation(self, x: Array) -> Array:
        """Distance outside the bounds, relative to the bound width (0 inside)."""
        w = max(self.upper - self.lower, 1e-300)
        return np.asarray(np.maximum(np.maximum(self.lower - x, x - self.upper), 0.0) / w)


@dataclass(frozen=True)
class Band:
    """The natural-frequency band the spectrum must fit (note section IV.C).

    Attributes
    ----------
    f_lo, f_hi : float
        Hz, 0 < f_lo < f_hi.
    rule : {"lowest", "centre"}
        How k is chosen: lowest frequency at f_lo, or geometric centres matched.
    """

    f_lo: float = 1.0
    f_hi: float = 3.0
    rule: Literal["lowest", "centre"] = "lowest"

    @property
    def ratio(self) -> float:
        """f_hi / f_lo: the largest kappa the band can hold."""
        return self.f_hi / self.f_lo


@dataclass(frozen=True)
class Plan:
    """How a problem's equalities are eliminated.

    Attributes
    ----------
    reduced : tuple of str
        The independent variables the solver searches (stiffness excluded).
    derived : dict of str to str
        Each eliminated variable and the equation that gives it.
    flat : tuple of str
        Directions along which kappa is constant by construction.
    """

    reduced: tuple[str, ...]
    derived: dict[str, str]
    flat: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class DesignProblem:
    """A hexapod design problem: variables, constraints, objective and band.

    Attributes
    ----------
    name : str
        A label (``note-ldi``, ``note-di`` or the file name).
    payload : RigidPayload
        The payload without adapter (``payload_offset`` = 0).
    bounds : tuple of Bound
        The free variables and their bounds.
    fixed : dict of str to float
        The values of the parameters that are not free (units of :data:`UNITS`).
    decouple : bool
        h = h*: the centre of mass at the compliance centre (note Eq. 3, corrected).
    rotational_isotropy : bool
        H = H* = sqrt(2 I_yy/I_zz) D: f_rx = f_ry = f_rz at h = h* (note Eq. 10, corrected);
        implies ``decouple``.
    angle_sum_deg : float or None
        theta + phi = this value, deg (the note's LDI problem: 120).
    min_angle_difference_deg : float
        |theta - phi| >= this margin, deg (theta != phi: theta = phi is singular in rz).
    objective : tuple of str
        The DOF names whose modes enter kappa (all six by default).
    band : Band or None
        The frequency band; None keeps the stiffness as given.
    samples : int
        Size of the global Sobol sample (a power of two).
    certificate_samples : int
        Size of the independent certificate sample (a power of two).
    seed : int
        Seed of the scrambled Sobol sequences.
    description : str
        One line on what the problem is.
    fixed_from : dict of str to str
        For a fixed parameter, where its value comes from (one of :data:`FIXED_SOURCES`);
        a parameter not listed is the file's.
    replaced : dict of str to float
        The design file's values that the preset's replaced (``--override``), units of
        :data:`UNITS`.
    """

    name: str
    payload: RigidPayload
    bounds: tuple[Bound, ...]
    fixed: dict[str, float]
    decouple: bool = False
    rotational_isotropy: bool = False
    angle_sum_deg: float | None = None
    min_angle_difference_deg: float = 0.1
    objective: tuple[str, ...] = DOF_NAMES
    band: Band | None = None
    samples: int = 8192
    certificate_samples: int = 131072
    seed: int = 0
    description: str = ""
    fixed_from: dict[str, str] = field(default_factory=dict)
    replaced: dict[str, float] = field(default_factory=dict)
    plan_: Plan = field(init=False, repr=False)

    def __post_init__(self) -> None:
        _validate(self)
        object.__setattr__(self, "plan_", self._make_plan())

    # ---------------------------------------------------------------- helpers
    @property
    def free(self) -> tuple[str, ...]:
        """Names of the free variables."""
        return tuple(b.name for b in self.bounds)

    def bound(self, name: str) -> Bound | None:
        """The bound of a variable, or None when it is fixed."""
        for b in self.bounds:
            if b.name == name:
                return b
        return None

    def bound_of(self, name: str) -> Bound:
        """The bound of a variable that has one, else an InputError naming it."""
        b = self.bound(name)
        if b is None:
            raise InputError("design.variables", name, "a variable with bounds")
        return b

    @functools.cached_property
    def inertia_diag(self) -> tuple[float, float, float]:
        """(I_xx, I_yy, I_zz) about the centre of mass, kg m^2 (computed once)."""
        d = np.diag(self.payload.inertia)
        return float(d[0]), float(d[1]), float(d[2])

    @functools.cached_property
    def closed_form_applies(self) -> bool:
        """Whether the closed forms hold (CoM on the z axis, diagonal inertia); computed
        once per problem (the objective asks it at every evaluation)."""
        pl = self.payload
        return bool(
            np.allclose(pl.center_of_mass[:2], 0.0, atol=1e-15)
            and np.allclose(pl.inertia, np.diag(np.diag(pl.inertia)), rtol=0, atol=1e-15)
        )

    def plan(self) -> Plan:
        """The elimination of the equalities (see the class notes)."""
        return self.plan_

    def _make_plan(self) -> Plan:
        free = set(self.free) - {"stiffness"}
        derived: dict[str, str] = {}
        if self.angle_sum_deg is not None:
            if _THETA in free:
                derived[_THETA] = f"theta = {self.angle_sum_deg:g} deg - phi"
            elif _PHI in free:
                derived[_PHI] = f"phi = {self.angle_sum_deg:g} deg - theta"
        if self.rotational_isotropy:
            if "height" not in free:
                raise OptimizationError(
                    "constraint rotational_isotropy (H = H*) needs height as a free variable "
                    "(give it bounds)"
                )
            derived["height"] = "H = H* = sqrt(2 I_yy/I_zz) D (Eq. 10, corrected)"
        if self.decouple:
            if "payload_offset" in free:
                derived["payload_offset"] = "h = h*: payload_offset = h* - h0 (Eq. 3, corrected)"
            elif "height" in free and "height" not in derived:
                derived["height"] = "h = h*: H = -h D^2 / (R_P e) (Eq. 3, corrected)"
            else:
                angles = [a for a in (_THETA, _PHI) if a in free and a not in derived]
                if not angles:
                    raise OptimizationError(
                        "constraint decouple (h = h*) needs a free variable that moves h or "
                        "h*: payload_offset, height, or a pair angle not fixed by another "
                        f"constraint (free: {', '.join(sorted(free)) or 'none'})"
                    )
                if self.angle_sum_deg is not None:
                    derived[_PHI] = "h = h*: beta from Eq. 3, phi = S/2 - beta"
                    derived[_THETA] = "h = h*: beta from Eq. 3, theta = S/2 + beta"
                else:
                    derived[angles[0]] = "h = h*: beta = (theta - phi)/2 from Eq. 3" + (
                        " with H = H*" if self.rotational_isotropy else ""
                    )
        reduced = tuple(n for n in PARAMETERS if n in free and n not in derived)
        flat: list[str] = []
        both_free = _PHI in free and _THETA in free and self.angle_sum_deg is None
        if both_free and (_PHI in reduced or _THETA in reduced):
            flat.append(_FLAT_ANGLES)
        return Plan(reduced, derived, tuple(flat))

    def value(self, name: str, x: Mapping[str, float]) -> float:
        """A parameter's value in a design dictionary, or its fixed value."""
        return float(x[name]) if name in x else float(self.fixed[name])

    def fixed_report(self) -> dict[str, dict[str, float | str]]:
        """Every parameter the problem does not vary: its ``value`` (units of
        :data:`UNITS`), where it is ``from`` (:data:`FIXED_SOURCES`) and, when the
        preset's value replaced the file's, the ``file_value``."""
        out: dict[str, dict[str, float | str]] = {}
        for name in PARAMETERS:
            if name in self.free:
                continue
            entry: dict[str, float | str] = {
                "value": float(self.fixed[name]),
                "from": self.fixed_from.get(name, "file"),
            }
            if name in self.replaced:
                entry["file_value"] = float(self.replaced[name])
            out[name] = entry
        return out


def _validate(p: DesignProblem) -> None:
    seen: set[str] = set()
    for b in p.bounds:
        if b.name not in PARAMETERS:
            raise InputError(
                f"design.variables.{b.name}",
                [b.lower, b.upper],
                "a design parameter: " + ", ".join(PARAMETERS),
            )
        if b.name in seen:
            raise InputError(f"design.variables.{b.name}", b.name, "each variable once")
        seen.add(b.name)
        _check_bound(b)
    for name in PARAMETERS:
        if name not in seen and name not in p.fixed:
            raise InputError(f"fixed.{name}", "missing", "a value for every parameter not varied")
    for name, v in p.fixed.items():
        if name in PARAMETERS and name not in seen:
            _check_physical(f"fixed.{name}", name, v)
    for name, source in p.fixed_from.items():
        if source not in FIXED_SOURCES:
            raise InputError(f"fixed_from.{name}", source, "one of " + ", ".join(FIXED_SOURCES))
    for d in p.objective:
        if d not in DOF_NAMES:
            raise InputError("design.objective", list(p.objective), "DOF names among " + _dofs())
    if len(set(p.objective)) < 2:
        raise InputError(
            "design.objective",
            list(p.objective),
            "a subset naming at least two of " + _dofs() + " (or all, rotational, "
            "translational): kappa of fewer than two modes is not defined",
        )
    if p.band is not None:
        _check_band(p, p.band)
    if p.rotational_isotropy or p.decouple:
        _check_axisymmetric_payload(p)
    if p.min_angle_difference_deg < 0 or not math.isfinite(p.min_angle_difference_deg):
        raise InputError(
            "design.constraints.min_angle_difference_deg",
            p.min_angle_difference_deg,
            "a finite number >= 0, deg",
        )
    if p.samples < 16 or p.certificate_samples < 16:
        raise InputError("design.samples", p.samples, "an integer >= 16")


def _dofs() -> str:
    return ", ".join(DOF_NAMES)


def _check_physical(field_name: str, name: str, v: float) -> None:
    lo, hi, strict = PHYSICAL[name]
    if not math.isfinite(v) or v < lo or (strict and v == lo) or v > hi:
        op = ">" if strict else ">="
        rng = f"{op} {lo:g}" + (f" and <= {hi:g}" if math.isfinite(hi) else "")
        raise InputError(field_name, v, f"a finite value {rng} {UNITS[name]}")


def _check_bound(b: Bound) -> None:
    f = f"design.variables.{b.name}"
    for v in (b.lower, b.upper):
        if not isinstance(v, int | float) or isinstance(v, bool) or not math.isfinite(v):
            raise InputError(
                f, [b.lower, b.upper], f"[lower, upper], two finite numbers in {UNITS[b.name]}"
            )
    if b.lower > b.upper:
        raise InputError(
            f, [b.lower, b.upper], f"bounds with lower <= upper (inverted), {UNITS[b.name]}"
        )
    if b.lower == b.upper:
        raise InputError(
            f,
            [b.lower, b.upper],
            f"a non-empty interval lower < upper, {UNITS[b.name]} (to fix a parameter, set it "
            "in [hexapod]/[struts] and leave it out of design.variables)",
        )
    _check_physical(f + "[0]", b.name, b.lower)
    _check_physical(f + "[1]", b.name, b.upper)


def _check_band(p: DesignProblem, band: Band) -> None:
    """Refuse a band (``p.band``) that is empty or no design of the problem can fit."""
    for key, v in (("f_lo", band.f_lo), ("f_hi", band.f_hi)):
        if not math.isfinite(v) or v <= 0:
            raise InputError(f"design.band.{key}", v, "a finite number > 0, Hz")
    if band.f_hi <= band.f_lo:
        raise InputError(
            "design.band", [band.f_lo, band.f_hi], "a band with f_lo < f_hi, Hz (inverted or empty)"
        )
    if band.rule not in BAND_RULES:
        raise InputError("design.band.rule", band.rule, "one of " + ", ".join(BAND_RULES))
    if p.closed_form_applies and tuple(p.objective) == DOF_NAMES:
        bound = _kappa_lower_bound(p)
        if band.ratio < bound:
            raise InputError(
                "design.band",
                [band.f_lo, band.f_hi],
                f"a band with f_hi/f_lo >= {bound:.6g} (got {band.ratio:.6g}): no symmetric "
                "hexapod carrying this payload has kappa below that bound "
                + (
                    "(kappa = sqrt(4 I_yy/I_zz) under rotational isotropy)"
                    if p.rotational_isotropy
                    else "(4 I/I_zz)^(1/4) (docs/theory.md, section 4)"
                ),
            )


def _kappa_lower_bound(p: DesignProblem) -> float:
    """Lower bound of kappa for the problem's designs: :func:`symmetric_kappa_bound`, or
    sqrt(4 I_yy/I_zz) with rotational isotropy."""
    if p.rotational_isotropy:
        _, iyy, izz = p.inertia_diag
        return float(cf.rotational_isotropy_kappa(iyy, izz))
    return symmetric_kappa_bound(p.payload)


def _check_axisymmetric_payload(p: DesignProblem) -> None:
    """The payload the constraints decouple and rotational_isotropy need, by its keys.

    Both rest on the closed forms (docs/theory.md, section 4): the CoM on the z axis and
    a diagonal inertia about it; rotational isotropy also needs I_xx = I_yy. A payload
    without them is refused naming the payload key, with the constraint that needs it.
    """
    pl = p.payload
    need = "rotational_isotropy" if p.rotational_isotropy else "decouple"
    if not np.allclose(pl.center_of_mass[:2], 0.0, atol=1e-15):
        raise InputError(
            "payload.center_of_mass",
            [float(x) for x in pl.center_of_mass],
            f"a CoM on the z axis, [0, 0, h] m, for the constraint {need}",
        )
    ixx, iyy, _ = p.inertia_diag
    if not p.closed_form_applies or (
        p.rotational_isotropy and not math.isclose(ixx, iyy, rel_tol=1e-12)
    ):
        raise InputError(
            "payload.inertia",
            [[float(x) for x in row] for row in pl.inertia],
            "a diagonal inertia"
            + (" with I_xx = I_yy" if p.rotational_isotropy else "")
            + f", kg m^2, for the constraint {need}",
        )


def symmetric_kappa_bound(payload: RigidPayload) -> float:
    """Lower bound of kappa for every symmetric design carrying the payload.

    (omega_z omega_rz) / (omega_lo omega_hi) = sqrt(4 I/I_zz) holds for every CoM height
    (the product of a coupled pair does not depend on h), so kappa >= (4 I/I_zz)^(1/4)
    for all symmetric designs, I being I_xx or I_yy (docs/theory.md, section 4). Dimensionless.
    """
    ixx, iyy, izz = (float(x) for x in np.diag(payload.inertia))
    return float(max(cf.kappa_bound(ixx, izz), cf.kappa_bound(iyy, izz)))
