"""Design optimisation: the dynamic-isotropy objective, design problems and a global solver.

The objective (note Eqs. 4 and 14, equations.md section 5) is the isotropy index
``kappa = f_max / f_min`` over all six modes or over a subset of them. With equal struts it
does not depend on the strut stiffness k, so a problem is solved in two steps: the
geometry minimises kappa, then k places the spectrum in the frequency band (note section
IV.C: 1 to 3 Hz).

A problem (:class:`DesignProblem`) has bounded variables among :data:`PARAMETERS`,
equality constraints that are *eliminated exactly* (theta + phi = const, rotational
isotropy H = H*, decoupling h = h*: each one makes a variable a function of the others,
see :meth:`DesignProblem.plan`), inequality constraints (the bounds of every variable,
derived ones included; |theta - phi| >= a margin, i.e. theta != phi) and a band.

The solver (:func:`optimize`) is global: a scrambled Sobol sample of the reduced box,
evaluated in one vectorised call, then a derivative-free Nelder-Mead refinement from the
best distinct candidates (kappa is a max/min of eigenvalues, non-smooth where they cross,
so no gradient method is used), with infeasible points ranked above every feasible one
so the iterates that count stay exactly feasible. The result carries a certificate: the
gap between its kappa and the best kappa of an independent, denser Sobol sample.

References
----------
.. [1] The seed note, section IV, Eqs. 3-14 and Tables 1-2.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core import closed_form as cf
from hexiso.core.frames import rigid_mass_matrix
from hexiso.core.geometry import Hexapod
from hexiso.core.modal import DOF_NAMES
from hexiso.core.payload import RigidPayload
from hexiso.errors import InputError, OptimizationError
from hexiso.reference import NOTE_TABLE1, NOTE_TABLE2_HZ

__all__ = [
    "BAND_RULES",
    "NOTE_TABLE1",
    "NOTE_TABLE2_HZ",
    "OBJECTIVE_GROUPS",
    "PARAMETERS",
    "PRESETS",
    "Band",
    "Bound",
    "DesignProblem",
    "DesignResult",
    "Plan",
    "band_stiffness",
    "closed_form_kappa",
    "closed_form_omega2",
    "evaluate",
    "expand",
    "numerical_kappa",
    "numerical_omega2",
    "optimize",
    "parse_problem",
    "preset",
    "symmetric_joints_batch",
]

Array = NDArray[np.float64]
TWO_PI = 2.0 * math.pi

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

_PHI, _THETA = "payload_pair_angle_deg", "base_pair_angle_deg"
_FLAT_ANGLES = f"{_PHI} + {_THETA}"


# ============================================================================ objectives
def _subset_mask(subset: Sequence[str] | None) -> NDArray[np.bool_] | None:
    if subset is None or tuple(subset) == DOF_NAMES:
        return None
    return np.array([d in subset for d in DOF_NAMES])


def closed_form_omega2(
    payload_radius: ArrayLike,
    base_radius: ArrayLike,
    phi: ArrayLike,
    theta: ArrayLike,
    height: ArrayLike,
    mass: float,
    Ixx: float,
    Iyy: float,
    Izz: float,
    com_height: ArrayLike,
) -> Array:
    """The six squared circular frequencies per unit strut stiffness, closed form.

    Parameters
    ----------
    payload_radius, base_radius : array_like
        R_P, R_B, m.
    phi, theta : array_like
        Pair angles, rad.
    height : array_like
        H, m.
    mass : float
        m, kg.
    Ixx, Iyy, Izz : float
        Principal inertia about the centre of mass, kg m^2.
    com_height : array_like
        h, m.

    Returns
    -------
    (..., 6) ndarray
        omega^2 / k, (rad/s)^2 per N/m, unsorted: columns are the modes dominated (in
        kinetic energy about the centre of mass) by x, y, z, rx, ry, rz.

    Notes
    -----
    Equations.md section 4 (note Eqs. 5-8 corrected). In each coupled pair the low mode is
    the translational one when K_xx/m < K_tilt,c/I, K_tilt,c being the tilt stiffness about
    the centre of mass (for a 2x2 symmetric eigenproblem the lower eigenvector leans on
    the smaller diagonal entry).
    """
    rp = np.asarray(payload_radius, float)
    rb = np.asarray(base_radius, float)
    H = np.asarray(height, float)
    h = np.asarray(com_height, float)
    beta = 0.5 * (np.asarray(theta, float) - np.asarray(phi, float))
    c = np.cos(beta)
    s2 = 1.0 - c * c
    D2 = rp * rp + rb * rb - 2.0 * rp * rb * c
    L2 = D2 + H * H
    e = rp - rb * c
    P = rp * rp * rb * rb * s2
    Q = D2 * h * h + 2.0 * rp * H * e * h + rp * rp * H * H  # tilt stiffness about CoM
    inv_l2 = 1.0 / L2
    wz = 6.0 * H * H * inv_l2 / mass
    wrz = 6.0 * P * inv_l2 / Izz
    shape = np.broadcast(rp, rb, H, h, beta).shape
    out = np.empty((*shape, 6))
    out[..., 2] = wz
    out[..., 5] = wrz
    for col_t, col_r, inertia in ((0, 4, Iyy), (1, 3, Ixx)):
        mi = mass / inertia
        lam = mi * Q + D2
        root = np.sqrt(np.maximum(lam * lam - 4.0 * mi * H * H * P, 0.0))
        scale = 1.5 * inv_l2 / mass
        lo = scale * (lam - root)
        hi = scale * (lam + root)
        trans_low = mi * Q > D2
        out[..., col_t] = np.where(trans_low, lo, hi)
        out[..., col_r] = np.where(trans_low, hi, lo)
    return out


def closed_form_kappa(
    payload_radius: ArrayLike,
    base_radius: ArrayLike,
    phi: ArrayLike,
    theta: ArrayLike,
    height: ArrayLike,
    mass: float,
    Ixx: float,
    Iyy: float,
    Izz: float,
    com_height: ArrayLike,
    subset: Sequence[str] | None = None,
) -> Array:
    """kappa = f_max / f_min of symmetric designs from the closed forms, vectorised.

    Parameters
    ----------
    payload_radius, base_radius, phi, theta, height, com_height : array_like
        As :func:`closed_form_omega2` (m, rad); broadcast together.
    mass, Ixx, Iyy, Izz : float
        The payload (kg, kg m^2 about the centre of mass).
    subset : sequence of str, optional
        DOF names; kappa over the modes dominated by them. All six by default.

    Returns
    -------
    ndarray
        kappa, dimensionless (inf where the subset holds no mode or a frequency is 0).

    Notes
    -----
    Independent of the equal strut stiffness (note Eq. 14). The all-modes path avoids
    sorting and allocations: it is the fast path of the solver.
    """
    mask = _subset_mask(subset)
    if mask is None:
        rp = np.asarray(payload_radius, float)
        rb = np.asarray(base_radius, float)
        H = np.asarray(height, float)
        h = np.asarray(com_height, float)
        c = np.cos(0.5 * (np.asarray(theta, float) - np.asarray(phi, float)))
        D2 = rp * rp + rb * rb - 2.0 * rp * rb * c
        e = rp - rb * c
        P = rp * rp * rb * rb * (1.0 - c * c)
        H2 = H * H
        Q = D2 * h * h + 2.0 * rp * H * e * h + rp * rp * H2
        # omega^2 L^2 m / k for each mode (the common factor cancels in the ratio)
        wz = 6.0 * H2
        wrz = (6.0 * mass / Izz) * P
        hi = np.maximum(wz, wrz)
        lo = np.minimum(wz, wrz)
        for inertia in (Iyy,) if Ixx == Iyy else (Iyy, Ixx):
            mi = mass / inertia
            lam = mi * Q + D2
            root = np.sqrt(np.maximum(lam * lam - (4.0 * mi) * H2 * P, 0.0))
            hi = np.maximum(hi, 1.5 * (lam + root))
            lo = np.minimum(lo, 1.5 * (lam - root))
        with np.errstate(divide="ignore", invalid="ignore"):
            k = np.sqrt(hi / lo)
        return np.asarray(np.where(lo > 0, k, np.inf))
    w2 = closed_form_omega2(
        payload_radius, base_radius, phi, theta, height, mass, Ixx, Iyy, Izz, com_height
    )
    return _subset_kappa(w2, np.broadcast_to(mask, w2.shape))


def _subset_kappa(w2: Array, mask: NDArray[np.bool_]) -> Array:
    hi = np.max(np.where(mask, w2, -np.inf), axis=-1)
    lo = np.min(np.where(mask, w2, np.inf), axis=-1)
    n = np.sum(mask, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.sqrt(hi / lo)
    return np.asarray(np.where((n >= 2) & (lo > 0), k, np.inf))


def symmetric_joints_batch(
    payload_radius: ArrayLike, base_radius: ArrayLike, phi: ArrayLike, theta: ArrayLike
) -> tuple[Array, Array]:
    """Joints of many symmetric hexapods (mirror pairing), vectorised.

    Parameters
    ----------
    payload_radius, base_radius : (N,) array_like
        R_P, R_B, m.
    phi, theta : (N,) array_like
        Pair angles, rad.

    Returns
    -------
    payload_joints, base_joints : (N, 6, 3) ndarray
        Same order as :func:`hexiso.core.geometry.symmetric_joints`, m.
    """
    rp, rb, ph, th = np.broadcast_arrays(
        *(np.atleast_1d(np.asarray(a, float)) for a in (payload_radius, base_radius, phi, theta))
    )
    centres = np.repeat(np.radians([0.0, 120.0, 240.0]), 2)
    sign = np.tile([-1.0, 1.0], 3)
    ap = centres + sign * (0.5 * ph[:, None])
    ab = centres + sign * (0.5 * th[:, None])
    p = np.zeros((rp.size, 6, 3))
    b = np.zeros((rp.size, 6, 3))
    p[..., 0] = rp[:, None] * np.cos(ap)
    p[..., 1] = rp[:, None] * np.sin(ap)
    b[..., 0] = rb[:, None] * np.cos(ab)
    b[..., 1] = rb[:, None] * np.sin(ab)
    return p, b


def numerical_omega2(
    payload_joints: ArrayLike,
    base_joints: ArrayLike,
    height: ArrayLike,
    mass: float,
    center_of_mass: ArrayLike,
    inertia: ArrayLike,
    *,
    vectors: bool = False,
) -> tuple[Array, Array | None]:
    """Squared frequencies per unit strut stiffness of any geometry, batched.

    The generalised eigenvalues of (J^T J, M) (note Eq. 4 without inverting J,
    equations.md section 5): ``A = L^-1 J^T J L^-T`` with ``M = L L^T`` (Cholesky), then
    ``numpy.linalg.eigvalsh`` (or ``eigh``) on the stacked 6x6 matrices.

    Parameters
    ----------
    payload_joints : (N, 6, 3) array_like
        In {P}, m.
    base_joints : (N, 6, 3) array_like
        In {B}, m.
    height : (N,) array_like
        H, m (O_P at (0, 0, H) in {B}, no rotation).
    mass : float
        kg.
    center_of_mass : (3,) or (N, 3) array_like
        In {P}, m.
    inertia : (3, 3) array_like
        About the centre of mass, kg m^2.
    vectors : bool
        Also return the per-DOF kinetic-energy shares of each mode about the centre of mass.

    Returns
    -------
    omega2 : (N, 6) ndarray
        Ascending, (rad/s)^2 per N/m.
    shares : (N, 6, 6) ndarray or None
        ``shares[n, j, i]``: share of the kinetic energy of mode i carried by DOF j
        (x, y, z translation of the centre of mass, rotations rx, ry, rz weighted by the
        diagonal of the inertia about the centre of mass).
    """
    p = np.asarray(payload_joints, float)
    b = np.asarray(base_joints, float)
    H = np.asarray(height, float).reshape(-1)
    s = p - b
    s[..., 2] += H[:, None]
    u = s / np.linalg.norm(s, axis=-1, keepdims=True)
    J = np.concatenate([u, np.cross(p, u)], axis=-1)  # (N, 6, 6)
    com = np.asarray(center_of_mass, float)
    I_c = np.asarray(inertia, float)
    M = rigid_mass_matrix(mass, com, I_c)
    Lc = np.linalg.cholesky(M)
    eye = np.broadcast_to(np.eye(6), Lc.shape)
    Linv = np.linalg.solve(Lc, eye) if Lc.ndim == 3 else np.linalg.inv(Lc)
    B = J @ np.swapaxes(Linv, -1, -2)  # J L^-T
    A = np.swapaxes(B, -1, -2) @ B
    if not vectors:
        return np.linalg.eigvalsh(A), None
    w2, Y = np.linalg.eigh(A)
    q = np.swapaxes(Linv, -1, -2) @ Y  # modes about O_P, columns
    # twist about the centre of mass: v_C = v_P + omega x c
    c = np.broadcast_to(com, (q.shape[0], 3))
    v = q[:, :3, :] + np.cross(q[:, 3:, :], c[:, :, None], axisa=1, axisb=1, axisc=1)
    energy = np.concatenate([mass * v**2, np.diag(I_c)[None, :, None] * q[:, 3:, :] ** 2], axis=1)
    shares = energy / np.sum(energy, axis=1, keepdims=True)
    return w2, shares


def numerical_kappa(
    payload_joints: ArrayLike,
    base_joints: ArrayLike,
    height: ArrayLike,
    mass: float,
    center_of_mass: ArrayLike,
    inertia: ArrayLike,
    subset: Sequence[str] | None = None,
) -> Array:
    """kappa of any geometry from the general model, batched (see :func:`numerical_omega2`).

    Returns
    -------
    (N,) ndarray
        kappa over all modes, or over the modes whose dominant kinetic-energy DOF is in
        ``subset``.
    """
    mask = _subset_mask(subset)
    w2, shares = numerical_omega2(
        payload_joints, base_joints, height, mass, center_of_mass, inertia, vectors=mask is not None
    )
    if mask is None:
        with np.errstate(divide="ignore", invalid="ignore"):
            k = np.sqrt(w2[:, -1] / w2[:, 0])
        return np.asarray(np.where(w2[:, 0] > 0, k, np.inf))
    assert shares is not None
    dom = np.argmax(shares, axis=1)  # (N, 6) dominant DOF of each mode
    return _subset_kappa(w2, mask[dom])


# ============================================================================ problems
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

    @property
    def inertia_diag(self) -> tuple[float, float, float]:
        """(I_xx, I_yy, I_zz) about the centre of mass, kg m^2."""
        d = np.diag(self.payload.inertia)
        return float(d[0]), float(d[1]), float(d[2])

    @property
    def closed_form_applies(self) -> bool:
        """Whether the closed forms hold (CoM on the z axis, diagonal inertia)."""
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
        _check_band(p)
    if p.rotational_isotropy:
        ixx, iyy, _ = p.inertia_diag
        if not math.isclose(ixx, iyy, rel_tol=1e-12) or not p.closed_form_applies:
            raise OptimizationError(
                "constraint rotational_isotropy (f_rx = f_ry = f_rz) needs a payload with "
                f"I_xx = I_yy, the CoM on the z axis and a diagonal inertia (got I_xx = {ixx:g}, "
                f"I_yy = {iyy:g} kg m^2)"
            )
    if (p.decouple or p.rotational_isotropy) and not p.closed_form_applies:
        raise OptimizationError(
            "constraint decouple (h = h*) needs the CoM on the z axis and a diagonal inertia "
            "about it (the compliance centre of equations.md section 4)"
        )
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


def _check_band(p: DesignProblem) -> None:
    band = p.band
    assert band is not None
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
                    else "(4 I/I_zz)^(1/4) (equations.md section 4)"
                ),
            )


def _kappa_lower_bound(p: DesignProblem) -> float:
    """Lower bound of kappa for symmetric designs carrying the payload.

    (omega_z omega_rz) / (omega_lo omega_hi) = sqrt(4 I/I_zz) holds for every CoM height
    (the product of a coupled pair does not depend on h), so kappa >= (4 I/I_zz)^(1/4)
    for all symmetric designs; with rotational isotropy kappa >= sqrt(4 I_yy/I_zz).
    """
    ixx, iyy, izz = p.inertia_diag
    if p.rotational_isotropy:
        return float(cf.rotational_isotropy_kappa(iyy, izz))
    return float(max(cf.kappa_bound(ixx, izz), cf.kappa_bound(iyy, izz)))


# ============================================================================ expansion
def expand(problem: DesignProblem, X: ArrayLike) -> tuple[dict[str, Array], Array]:
    """Full designs from reduced variables, with the exact elimination of equalities.

    Parameters
    ----------
    problem : DesignProblem
    X : (N, d) array_like
        Values of ``problem.plan().reduced`` (units of :data:`UNITS`).

    Returns
    -------
    values : dict of str to (N,) ndarray
        Every parameter of :data:`PARAMETERS` (stiffness at its fixed value or the lower
        bound; it does not affect kappa), units of :data:`UNITS`.
    violation : (N,) ndarray
        Total constraint violation, each term relative to its bound width; 0 when feasible,
        inf where an eliminated equation has no solution.
    """
    plan = problem.plan()
    Xa = np.atleast_2d(np.asarray(X, float))
    n = Xa.shape[0]
    v: dict[str, Array] = {}
    for j, name in enumerate(plan.reduced):
        v[name] = Xa[:, j]
    for name in PARAMETERS:
        if name not in v and name not in plan.derived:
            if name in problem.fixed:
                v[name] = np.full(n, problem.fixed[name])
            else:
                b = problem.bound(name)
                assert b is not None
                v[name] = np.full(n, b.lower)
    bad = np.zeros(n, dtype=bool)
    S = problem.angle_sum_deg
    rp = v["payload_radius"]
    rb = v["base_radius"]
    h0 = problem.payload.com_height
    _, iyy, izz = problem.inertia_diag
    a = math.sqrt(2.0 * iyy / izz)
    d = plan.derived
    if S is not None and _THETA in d and not d[_THETA].startswith("h ="):
        v[_THETA] = S - v[_PHI]
    elif S is not None and _PHI in d and not d[_PHI].startswith("h ="):
        v[_PHI] = S - v[_THETA]
    beta_pivot = any(x.startswith("h =") for k, x in d.items() if k in (_PHI, _THETA))
    if beta_pivot:
        h = h0 + v["payload_offset"]
        if problem.rotational_isotropy:
            t = -h / (rp * a)
            one = 1.0 - t * t
            disc = rb * rb - rp * rp * one
            sq = np.sqrt(np.maximum(disc, 0.0))
            best = np.full(n, np.nan)
            for sign in (1.0, -1.0):
                u = rp * one + sign * np.abs(t) * sq
                c = u / rb
                D = np.sqrt(np.maximum(rp * rp + rb * rb - 2.0 * rp * u, 1e-300))
                ok = (disc >= 0) & (c >= 0) & (c <= 1) & (np.abs((rp - u) / D - t) < 1e-9)
                best = np.where(np.isnan(best) & ok, c, best)
            c = best
        else:
            H = v["height"]
            with np.errstate(divide="ignore", invalid="ignore"):
                c = (h * (rp * rp + rb * rb) + rp * rp * H) / (rp * rb * (H + 2.0 * h))
        okc = np.isfinite(c) & (c >= 0.0) & (c <= 1.0)
        bad |= ~okc
        beta_deg = np.degrees(np.arccos(np.clip(np.where(okc, c, 0.5), 0.0, 1.0)))
        if S is not None:
            v[_PHI] = 0.5 * S - beta_deg
            v[_THETA] = 0.5 * S + beta_deg
        elif _THETA in d:
            plus = v[_PHI] + 2 * beta_deg
            minus = v[_PHI] - 2 * beta_deg
            v[_THETA] = np.where((plus <= 180.0) | (minus < 0.0), plus, minus)
        else:
            plus = v[_THETA] - 2 * beta_deg
            minus = v[_THETA] + 2 * beta_deg
            v[_PHI] = np.where((plus >= 0.0) | (minus > 180.0), plus, minus)
    phi = np.radians(v[_PHI])
    theta = np.radians(v[_THETA])
    c = np.cos(0.5 * (theta - phi))
    D2 = rp * rp + rb * rb - 2.0 * rp * rb * c
    e = rp - rb * c
    if "height" in d:
        if problem.rotational_isotropy:
            v["height"] = a * np.sqrt(D2)
        else:
            h = h0 + v["payload_offset"]
            with np.errstate(divide="ignore", invalid="ignore"):
                H = -h * D2 / (rp * e)
            bad |= ~(np.isfinite(H) & (H > 0))
            v["height"] = np.where(np.isfinite(H) & (H > 0), H, 1.0)
    if "payload_offset" in d:
        hstar = -rp * v["height"] * e / D2
        v["payload_offset"] = hstar - h0
    viol = np.zeros(n)
    for b in problem.bounds:
        if b.name != "stiffness":
            viol += b.violation(v[b.name])
    for name in ("payload_radius", "base_radius", "height"):
        viol += np.maximum(-v[name], 0.0) * 1e3
    for name in (_PHI, _THETA):
        viol += (np.maximum(-v[name], 0.0) + np.maximum(v[name] - 180.0, 0.0)) / 180.0
    sep = problem.min_angle_difference_deg
    viol += np.maximum(sep - np.abs(v[_THETA] - v[_PHI]), 0.0) / 180.0
    viol = np.where(bad, np.inf, viol)
    return v, viol


def evaluate(problem: DesignProblem, values: Mapping[str, Array], *, model: str = "auto") -> Array:
    """kappa of full designs (see :func:`expand`), vectorised.

    Parameters
    ----------
    problem : DesignProblem
    values : dict of str to (N,) ndarray
        Every parameter, units of :data:`UNITS`.
    model : {"auto", "closed_form", "numerical"}
        The closed forms (when they apply) or the general model.

    Returns
    -------
    (N,) ndarray
        kappa over the problem's objective subset.
    """
    pl = problem.payload
    ixx, iyy, izz = problem.inertia_diag
    rp = np.asarray(values["payload_radius"], float)
    rb = np.asarray(values["base_radius"], float)
    phi = np.radians(values[_PHI])
    theta = np.radians(values[_THETA])
    H = np.asarray(values["height"], float)
    dz = np.asarray(values["payload_offset"], float)
    use_cf = model == "closed_form" or (model == "auto" and problem.closed_form_applies)
    subset = None if tuple(problem.objective) == DOF_NAMES else problem.objective
    if use_cf:
        return closed_form_kappa(
            rp, rb, phi, theta, H, pl.mass, ixx, iyy, izz, pl.com_height + dz, subset
        )
    p, b = symmetric_joints_batch(rp, rb, phi, theta)
    com = pl.center_of_mass + np.outer(np.broadcast_to(dz, rp.shape), [0.0, 0.0, 1.0])
    if np.all(dz == dz.flat[0]):
        com = com[0]
    return numerical_kappa(p, b, H, pl.mass, com, pl.inertia, subset)


# ============================================================================ presets
def _note_base(payload: RigidPayload, fixed: Mapping[str, float]) -> dict[str, float]:
    out = {k: float(v) for k, v in fixed.items() if k in PARAMETERS}
    out["payload_radius"] = 0.178  # R_P = 0.178 m (note, LDI constraint list and Table 1)
    out.setdefault("payload_offset", 0.0)
    return out


def preset(
    name: str,
    payload: RigidPayload,
    fixed: Mapping[str, float],
    *,
    decouple: bool = False,
) -> DesignProblem:
    """The note's problems (seed note, section IV.C).

    Parameters
    ----------
    name : {"note-ldi", "note-di"}
        ``note-ldi``: local dynamic isotropy with the note's constraints 0 <= phi <= 60 deg,
        theta + phi = 120 deg, theta != phi, 500 <= k <= 5000 N/m, 0.2 <= R_B <= 0.5 m,
        0.095 <= H <= 0.6 m, R_P = 0.178 m; ``decouple`` adds h = h* (Eq. 3), met through
        the height (the note's variables include no adapter).
        ``note-di``: dynamic isotropy, h = h* and H = H* (Eqs. 3 and 10, corrected) with
        0 <= phi <= 60 deg, theta != phi, 500 <= k <= 5000 N/m; the note bounds neither
        R_B nor H for it, so the LDI ranges 0.2 <= R_B <= 0.5 m and 0.095 <= H <= 0.6 m
        are used; h = h* is met through the pair angles (beta from Eq. 3 with H = H*).
        Both use the band 1 to 3 Hz with the lowest frequency at 1 Hz.
    payload : RigidPayload
        From the design file (for the note: the reference payload).
    fixed : mapping
        Values of the parameters the problem does not vary (the design file's).
    decouple : bool
        ``note-ldi`` only: add h = h*.

    Returns
    -------
    DesignProblem
    """
    base = _note_base(payload, fixed)
    band = Band(1.0, 3.0, "lowest")
    common = [
        Bound(_PHI, 0.0, 60.0),
        Bound(_THETA, 0.0, 180.0),
        Bound("base_radius", 0.2, 0.5),
        Bound("height", 0.095, 0.6),
        Bound("stiffness", 500.0, 5000.0),
    ]
    if name == "note-ldi":
        return DesignProblem(
            name="note-ldi" + (" --decouple" if decouple else ""),
            payload=payload,
            bounds=tuple(common),
            fixed=base,
            decouple=decouple,
            angle_sum_deg=120.0,
            band=band,
            description="local dynamic isotropy (note section IV.A, constraints of IV.C)",
        )
    if name == "note-di":
        if decouple:
            raise InputError(
                "--decouple", True, "only with --problem note-ldi (note-di has h = h*)"
            )
        return DesignProblem(
            name="note-di",
            payload=payload,
            bounds=tuple(common),
            fixed=base,
            decouple=True,
            rotational_isotropy=True,
            band=band,
            description="dynamic isotropy: h = h*, f_rx = f_ry = f_rz (note section IV.B)",
        )
    raise InputError("--problem", name, "one of " + ", ".join(PRESETS) + " or a design file")


PRESETS: tuple[str, ...] = ("note-ldi", "note-di")


def parse_problem(
    section: Any,
    payload: RigidPayload,
    fixed: Mapping[str, float],
    name: str = "design",
) -> DesignProblem:
    """A problem from a ``[design]`` section (see ``examples/custom_problem.toml``).

    Parameters
    ----------
    section : SectionReader
        The ``[design]`` section reader.
    payload : RigidPayload
    fixed : mapping
        The design file's parameter values (for the parameters not varied).
    name : str
        A label.

    Returns
    -------
    DesignProblem
    """
    from hexiso.io.config import ConfigError, SectionReader

    r: SectionReader = section
    var_r = r.table_of("variables")
    bounds = []
    for key in list(var_r.table):
        raw = var_r.raw(key)
        if key not in PARAMETERS:
            raise ConfigError(var_r.field(key), raw, "a design parameter: " + ", ".join(PARAMETERS))
        if not isinstance(raw, list) or len(raw) != 2:
            raise ConfigError(
                var_r.field(key),
                raw,
                f"bounds [lower, upper], two numbers in {UNITS[key]}"
                + (" (empty)" if raw == [] else ""),
            )
        for x in raw:
            if isinstance(x, bool) or not isinstance(x, int | float):
                raise ConfigError(var_r.field(key), raw, f"two numbers in {UNITS[key]}")
        bounds.append(Bound(key, float(raw[0]), float(raw[1])))
    var_r.finish()
    if not bounds:
        raise ConfigError("design.variables", {}, "at least one variable with its bounds")
    decouple = False
    rot = False
    angle_sum = None
    sep = 0.1
    if r.has("constraints"):
        c = r.table_of("constraints")
        decouple = c.boolean("decouple", False)
        rot = c.boolean("rotational_isotropy", False)
        if c.has("angle_sum_deg"):
            angle_sum = c.number("angle_sum_deg", minimum=0.0, maximum=360.0, unit="deg")
        sep = c.number("min_angle_difference_deg", 0.1, minimum=0.0, maximum=180.0, unit="deg")
        c.finish()
    obj_raw = r.raw("objective", "all")
    if isinstance(obj_raw, str):
        if obj_raw not in OBJECTIVE_GROUPS:
            raise ConfigError(
                "design.objective",
                obj_raw,
                "one of "
                + ", ".join(OBJECTIVE_GROUPS)
                + " or a list of DOF names among "
                + _dofs(),
            )
        objective = OBJECTIVE_GROUPS[obj_raw]
    elif isinstance(obj_raw, list) and all(isinstance(x, str) for x in obj_raw):
        objective = tuple(obj_raw)
    else:
        raise ConfigError("design.objective", obj_raw, "a string or a list of DOF names")
    band = None
    if r.has("band"):
        br = r.table_of("band")
        f_lo = br.number("f_lo", 1.0, minimum=0.0, strict=True, unit="Hz")
        f_hi = br.number("f_hi", 3.0, minimum=0.0, strict=True, unit="Hz")
        rule = br.string("rule", "lowest", choices=BAND_RULES)
        br.finish()
        band = Band(f_lo, f_hi, rule)  # type: ignore[arg-type]
    samples = r.integer("samples", 8192, minimum=16)
    seed = r.integer("seed", 0, minimum=0)
    r.finish()
    fx = {k: float(v) for k, v in fixed.items() if k in PARAMETERS}
    fx.setdefault("payload_offset", 0.0)
    return DesignProblem(
        name=name,
        payload=payload,
        bounds=tuple(bounds),
        fixed=fx,
        decouple=decouple or rot,
        rotational_isotropy=rot,
        angle_sum_deg=angle_sum,
        min_angle_difference_deg=sep,
        objective=tuple(dict.fromkeys(objective)),
        band=band,
        samples=samples,
        seed=seed,
    )


# ============================================================================ band
def band_stiffness(
    frequencies_hz: ArrayLike, k_ref: float, band: Band, k_bounds: tuple[float, float] | None
) -> float:
    """The strut stiffness that places a spectrum in the band.

    Parameters
    ----------
    frequencies_hz : (6,) array_like
        The spectrum at stiffness ``k_ref``, Hz (frequencies scale with sqrt(k)).
    k_ref : float
        N/m.
    band : Band
    k_bounds : (float, float) or None
        The stiffness range, N/m; the result is clipped to it.

    Returns
    -------
    float
        k, N/m.
    """
    f = np.asarray(frequencies_hz, float)
    fmin, fmax = float(np.min(f)), float(np.max(f))
    if band.rule == "lowest":
        k = k_ref * (band.f_lo / fmin) ** 2
    else:
        k = k_ref * (band.f_lo * band.f_hi) / (fmin * fmax)
    if k_bounds is not None:
        k = min(max(k, k_bounds[0]), k_bounds[1])
    return float(k)


# ============================================================================ solver
@dataclass(frozen=True, eq=False)
class DesignResult:
    """The optimum of a design problem, re-evaluated by the general model.

    Attributes
    ----------
    problem : DesignProblem
    design : dict of str to float
        Every parameter at the optimum (units of :data:`UNITS`).
    hexapod : Hexapod
    payload : RigidPayload
        The payload with the adapter (``payload_offset``) applied.
    stiffness : float
        N/m.
    kappa : float
        kappa over the objective subset, from the general model.
    kappa_search : float
        kappa from the model the solver used (closed form when it applies).
    kappa_all : float
        f_max / f_min over all six modes (general model).
    frequencies_hz : (6,) ndarray
        Hz, ascending, general model.
    dominant_dof : tuple of str
    shapes_eq15 : (6, 6) ndarray
        Note Eq. 15 mode matrix (columns = modes; m and rad).
    compliance_center_height, center_of_mass_height : float
        h* and h, m.
    kappa_bound : float
        Lower bound of kappa for symmetric designs with this payload.
    constraints : list of dict
        Each constraint with its residual and whether it holds.
    band_fits : bool or None
        Whether the band holds the spectrum (None without a band).
    flat_directions : tuple of str
        Directions along which kappa does not change: the optimum is not unique there.
    evaluations : int
        Objective evaluations of the search (sample + refinement).
    certificate_evaluations : int
    seconds : float
        Wall time of the search and certificate.
    certificate_kappa : float
        Best kappa of the independent dense sample.
    certificate_gap : float
        certificate_kappa - kappa_search: >= 0 means no sampled point beats the optimum.
    notes : tuple of str
    """

    problem: DesignProblem
    design: dict[str, float]
    hexapod: Hexapod
    payload: RigidPayload
    stiffness: float
    kappa: float
    kappa_search: float
    kappa_all: float
    frequencies_hz: Array
    dominant_dof: tuple[str, ...]
    shapes_eq15: Array
    compliance_center_height: float
    center_of_mass_height: float
    kappa_bound: float
    constraints: list[dict[str, Any]]
    band_fits: bool | None
    flat_directions: tuple[str, ...]
    evaluations: int
    certificate_evaluations: int
    seconds: float
    certificate_kappa: float
    certificate_gap: float
    notes: tuple[str, ...] = ()

    @property
    def feasible(self) -> bool:
        """Whether every constraint holds (band excluded: see ``band_fits``)."""
        return all(c["satisfied"] for c in self.constraints if c["kind"] != "band")

    def design_section(self) -> dict[str, float]:
        """The ``[hexapod]`` keys plus ``stiffness`` (and ``payload_offset`` if varied)."""
        out = {k: self.design[k] for k in PARAMETERS[:5]}
        out["stiffness"] = self.stiffness
        if "payload_offset" in self.problem.free:
            out["payload_offset"] = self.design["payload_offset"]
        return out

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready results (SI, Hz, deg in ``_deg`` keys)."""
        plan = self.problem.plan()
        return {
            "problem": self.problem.name,
            "design": self.design_section(),
            "kappa": self.kappa,
            "kappa_all_modes": self.kappa_all,
            "objective_modes": list(self.problem.objective),
            "frequencies_hz": self.frequencies_hz.tolist(),
            "dominant_dof": list(self.dominant_dof),
            "mode_matrix_eq15": self.shapes_eq15.tolist(),
            "compliance_center_height": self.compliance_center_height,
            "center_of_mass_height": self.center_of_mass_height,
            "h_minus_h_star": self.center_of_mass_height - self.compliance_center_height,
            "kappa_bound": self.kappa_bound,
            "constraints": self.constraints,
            "band_fits": self.band_fits,
            "flat_directions": list(self.flat_directions),
            "eliminated": plan.derived,
            "search_variables": list(plan.reduced),
            "evaluations": self.evaluations,
            "certificate_evaluations": self.certificate_evaluations,
            "seconds": self.seconds,
            "certificate_kappa": self.certificate_kappa,
            "certificate_gap": self.certificate_gap,
            "notes": list(self.notes),
        }


def _sobol(d: int, n: int, seed: int) -> Array:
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


def optimize(problem: DesignProblem, *, refine_starts: int = 6) -> DesignResult:
    """Minimise kappa globally (Sobol sample + Nelder-Mead refinement), then fit k.

    Parameters
    ----------
    problem : DesignProblem
    refine_starts : int
        How many distinct best sample points start a local refinement.

    Returns
    -------
    DesignResult

    Raises
    ------
    OptimizationError
        When no sampled point satisfies the constraints; the message gives the closest
        point found (least total violation) and what it violates.
    """
    from scipy.optimize import minimize

    t0 = time.perf_counter()
    plan = problem.plan()
    names = plan.reduced
    d = len(names)
    lo = np.array([problem.bound(n).lower for n in names])  # type: ignore[union-attr]
    hi = np.array([problem.bound(n).upper for n in names])  # type: ignore[union-attr]
    evals = 0
    if d == 0:
        U_best = np.zeros(0)
        f_best, viol = _penalised(problem, np.zeros((1, 0)), lo, hi)
        evals += 1
        if not viol[0] <= 0:
            raise OptimizationError(_infeasible_message(problem, np.zeros((1, 0)), lo, hi))
        f_best_val = float(f_best[0])
    else:
        U = _sobol(d, problem.samples, problem.seed)
        f, viol = _penalised(problem, U, lo, hi)
        evals += U.shape[0]
        feas = viol <= 0
        if not np.any(feas):
            raise OptimizationError(_infeasible_message(problem, U, lo, hi, viol))
        order = np.argsort(f)
        starts: list[Array] = []
        for i in order[: 50 * refine_starts]:
            if not feas[i]:
                break
            if all(np.max(np.abs(U[i] - s)) > 0.05 for s in starts):
                starts.append(U[i])
            if len(starts) >= refine_starts:
                break
        U_best, f_best_val = U[order[0]].copy(), float(f[order[0]])

        def fun(u: Array) -> float:
            if np.any(u < 0.0) or np.any(u > 1.0):
                return 2e6 + float(np.sum(np.maximum(-u, 0) + np.maximum(u - 1, 0)))
            return float(_penalised(problem, u[None, :], lo, hi)[0][0])

        for s in starts:
            step = 0.05
            simplex = np.vstack(
                [s] + [s + step * np.eye(d)[i] * (1 if s[i] < 0.5 else -1) for i in range(d)]
            )
            res = minimize(
                fun,
                s,
                method="Nelder-Mead",
                options={
                    "initial_simplex": simplex,
                    "xatol": 1e-10,
                    "fatol": 1e-13,
                    "maxfev": 600 * d,
                    "adaptive": d > 2,
                },
            )
            evals += int(res.nfev)
            if res.fun < f_best_val:
                U_best, f_best_val = np.asarray(res.x, float), float(res.fun)
    # certificate: independent dense sample of the same reduced space
    cert_evals = 0
    if d == 0:
        cert = f_best_val
    else:
        Uc = _sobol(d, problem.certificate_samples, problem.seed + 7919)
        cert = math.inf
        for chunk in np.array_split(Uc, max(1, Uc.shape[0] // 65536)):
            fc, vc = _penalised(problem, chunk, lo, hi)
            fc = np.where(vc <= 0, fc, np.inf)
            cert = min(cert, float(np.min(fc)))
        cert_evals = Uc.shape[0]
    seconds = time.perf_counter() - t0
    return _finish(problem, lo + U_best * (hi - lo), f_best_val, evals, cert_evals, seconds, cert)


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
    return (
        f"problem {problem.name}: infeasible constraints: no point of the {len(U)}-point sample "
        f"over {', '.join(names) or 'no free variable'} satisfies them. Closest point found: {pt}"
        + (" (violates: " + "; ".join(broken) + ")" if broken else "")
    )


def _finish(
    problem: DesignProblem,
    x: Array,
    kappa_search: float,
    evals: int,
    cert_evals: int,
    seconds: float,
    cert: float,
) -> DesignResult:
    from hexiso.isolator.system import IsolationSystem

    plan = problem.plan()
    vals, viol = expand(problem, x[None, :])
    design = {k: float(vals[k][0]) for k in PARAMETERS}
    payload = problem.payload.shifted(design["payload_offset"])
    hexapod = Hexapod.symmetric(*(design[k] for k in PARAMETERS[:5]))
    k_ref = design["stiffness"] if "stiffness" not in problem.free else 1000.0
    system = IsolationSystem(hexapod, payload, np.full(6, k_ref))
    m = system.modes()
    notes: list[str] = []
    kb = problem.bound("stiffness")
    k = k_ref
    if problem.band is not None and kb is not None:
        k_raw = band_stiffness(m.frequencies_hz, k_ref, problem.band, None)
        k = band_stiffness(m.frequencies_hz, k_ref, problem.band, (kb.lower, kb.upper))
        if k != k_raw:
            notes.append(
                f"the band rule wants k = {k_raw:.6g} N/m, outside the stiffness bounds "
                f"[{kb.lower:g}, {kb.upper:g}]: clipped to {k:.6g} N/m"
            )
    elif kb is not None:
        k = kb.lower
        notes.append("no band: stiffness set to its lower bound (kappa does not depend on it)")
    design["stiffness"] = k
    system = IsolationSystem(hexapod, payload, np.full(6, k))
    m = system.modes()
    f = m.frequencies_hz
    subset = None if tuple(problem.objective) == DOF_NAMES else problem.objective
    ixx, iyy, izz = problem.inertia_diag
    if subset is None:
        kappa = float(f[-1] / f[0])
    else:
        p, b = symmetric_joints_batch(
            [design["payload_radius"]],
            [design["base_radius"]],
            np.radians([design[_PHI]]),
            np.radians([design[_THETA]]),
        )
        kappa = float(
            numerical_kappa(
                p,
                b,
                [design["height"]],
                payload.mass,
                payload.center_of_mass,
                payload.inertia,
                subset,
            )[0]
        )
    hstar = system.compliance_center_height
    assert hstar is not None
    h = payload.com_height
    constraints = _constraint_report(problem, design, f, hstar, h, k)
    band_fits = None
    if problem.band is not None:
        band_fits = bool(
            f[0] >= problem.band.f_lo * (1 - 1e-9) and f[-1] <= problem.band.f_hi * (1 + 1e-9)
        )
        if float(f[-1] / f[0]) > problem.band.ratio:
            notes.append(
                f"the band [{problem.band.f_lo:g}, {problem.band.f_hi:g}] Hz cannot hold the "
                f"spectrum: kappa = {f[-1] / f[0]:.4f} > f_hi/f_lo = {problem.band.ratio:.4f}"
            )
    flat = list(plan.flat)
    flat += _numeric_flat(problem, x, kappa_search)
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
        kappa=kappa,
        kappa_search=kappa_search,
        kappa_all=float(f[-1] / f[0]),
        frequencies_hz=f,
        dominant_dof=m.dominant_dof,
        shapes_eq15=m.shapes_eq15,
        compliance_center_height=float(hstar),
        center_of_mass_height=h,
        kappa_bound=float(max(cf.kappa_bound(ixx, izz), cf.kappa_bound(iyy, izz))),
        constraints=constraints,
        band_fits=band_fits,
        flat_directions=tuple(flat),
        evaluations=evals,
        certificate_evaluations=cert_evals,
        seconds=seconds,
        certificate_kappa=cert,
        certificate_gap=cert - kappa_search,
        notes=tuple(notes),
    )


def _numeric_flat(problem: DesignProblem, x: Array, f0: float) -> list[str]:
    """Reduced variables along which kappa is constant (to 1e-12) near the optimum."""
    plan = problem.plan()
    out = []
    for j, name in enumerate(plan.reduced):
        if _FLAT_ANGLES in plan.flat and name in (_PHI, _THETA):
            continue
        b = problem.bound(name)
        assert b is not None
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


def _constraint_report(
    p: DesignProblem, design: dict[str, float], f: Array, hstar: float, h: float, k: float
) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []

    def add(name: str, kind: str, residual: float, satisfied: bool, **extra: Any) -> None:
        out.append(
            {"name": name, "kind": kind, "residual": residual, "satisfied": satisfied, **extra}
        )

    for b in p.bounds:
        x = design[b.name]
        res = max(b.lower - x, x - b.upper, 0.0)
        add(
            f"{b.lower:g} <= {b.name} <= {b.upper:g} {UNITS[b.name]}",
            "bound",
            res,
            res <= 1e-12 * max(1.0, abs(b.upper)),
            value=x,
        )
    sep = abs(design[_THETA] - design[_PHI])
    add(
        f"|theta - phi| >= {p.min_angle_difference_deg:g} deg (theta != phi)",
        "inequality",
        max(p.min_angle_difference_deg - sep, 0.0),
        sep >= p.min_angle_difference_deg,
        value=sep,
    )
    if p.angle_sum_deg is not None:
        r = design[_THETA] + design[_PHI] - p.angle_sum_deg
        add(f"theta + phi = {p.angle_sum_deg:g} deg", "equality", r, abs(r) <= 1e-9)
    if p.decouple:
        r = h - hstar
        add("h = h* (Eq. 3)", "equality", r, abs(r) <= 1e-9)
    if p.rotational_isotropy:
        _, iyy, izz = p.inertia_diag
        Hs = float(
            cf.rotational_isotropy_height(
                design["payload_radius"],
                design["base_radius"],
                math.radians(design[_PHI]),
                math.radians(design[_THETA]),
                iyy,
                izz,
            )
        )
        r = design["height"] - Hs
        add("H = H* (Eq. 10, corrected)", "equality", r, abs(r) <= 1e-9)
    if p.band is not None:
        r = max(p.band.f_lo - f[0], f[-1] - p.band.f_hi, 0.0)
        add(
            f"{p.band.f_lo:g} <= f <= {p.band.f_hi:g} Hz (band, rule {p.band.rule})",
            "band",
            float(r),
            bool(r <= 1e-9),
        )
    return out


def fixed_values(design_file: Any) -> dict[str, float]:
    """The parameter values of a design file (symmetric geometry, equal struts).

    Parameters
    ----------
    design_file : DesignFile

    Returns
    -------
    dict of str to float
        The five ``[hexapod]`` keys, ``stiffness`` (N/m) and ``payload_offset`` = 0.
    """
    params = design_file.hexapod.parameters
    if params is None:
        raise InputError(
            "hexapod",
            "payload_joints/base_joints",
            "a symmetric [hexapod] (payload_radius, base_radius, payload_pair_angle_deg, "
            "base_pair_angle_deg, height) to optimise",
        )
    k = np.asarray(design_file.stiffness, float)
    if not np.all(k == k[0]):
        raise InputError("struts.stiffness", k.tolist(), "one stiffness for all six struts")
    out = {key: float(v) for key, v in params.as_dict().items()}
    out["stiffness"] = float(k[0])
    out["payload_offset"] = 0.0
    return out


def problem_from_file(
    design_file: Any, problem: str | None = None, *, decouple: bool = False
) -> DesignProblem:
    """The design problem of a design file: a preset or its ``[design]`` section.

    Parameters
    ----------
    design_file : DesignFile
    problem : {"note-ldi", "note-di", "file"} or None
        None: the ``[design]`` section when the file has one, else ``note-ldi``.
    decouple : bool
        Add h = h* (``note-ldi`` and file problems).

    Returns
    -------
    DesignProblem
    """
    fixed = fixed_values(design_file)
    section = design_file.section("design")
    if problem is None:
        problem = "file" if section is not None else "note-ldi"
    if problem == "file":
        if section is None:
            raise InputError("--problem", "file", "a design file with a [design] section")
        name = design_file.path.name if design_file.path is not None else "design"
        p = parse_problem(section, design_file.payload, fixed, name=name)
        if decouple and not p.decouple:
            p = replace(p, decouple=True)
        return p
    return preset(problem, design_file.payload, fixed, decouple=decouple)
