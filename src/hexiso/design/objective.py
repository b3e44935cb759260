"""The dynamic-isotropy objective: kappa of many designs at once, closed form or numerical.

The objective (note Eqs. 4 and 14) is the isotropy index ``kappa = f_max / f_min`` over
all six modes or over a subset of them. With equal struts it does not depend on the
strut stiffness k. :func:`expand` turns the solver's reduced variables into full designs
(the equalities of the problem eliminated exactly) and :func:`evaluate` gives their
kappa: the closed forms of :mod:`hexiso.core.closed_form` where they hold, else the
generalised eigenvalues of (J^T J, M) (docs/theory.md, sections 2-3), batched.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Literal, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core import closed_form as cf
from hexiso.core.frames import rigid_mass_matrix
from hexiso.core.geometry import nominal_jacobian, symmetric_joints
from hexiso.core.modal import DOF_NAMES
from hexiso.design.problem import _PHI, _THETA, PARAMETERS, DesignProblem

__all__ = [
    "closed_form_kappa",
    "constraint_terms",
    "evaluate",
    "expand",
    "numerical_kappa",
    "numerical_omega2",
]

Array = NDArray[np.float64]


def _subset_mask(subset: Sequence[str] | None) -> NDArray[np.bool_] | None:
    """(6,) mask of the DOF names in ``subset`` (None for all six)."""
    if subset is None or tuple(subset) == DOF_NAMES:
        return None
    return np.array([d in subset for d in DOF_NAMES])


def _subset_kappa(w2: Array, mask: NDArray[np.bool_]) -> Array:
    """sqrt(max/min) of the masked omega^2 (..., 6); inf for < 2 modes or a zero one."""
    hi = np.max(np.where(mask, w2, -np.inf), axis=-1)
    lo = np.min(np.where(mask, w2, np.inf), axis=-1)
    n = np.sum(mask, axis=-1)
    return np.asarray(np.where(n >= 2, cf.kappa_from_omega2(hi, lo), np.inf))


def closed_form_kappa(design: cf.SymmetricDesign, subset: Sequence[str] | None = None) -> Array:
    """kappa = f_max / f_min of symmetric designs from the closed forms, batched.

    Parameters
    ----------
    design : SymmetricDesign
        R_P, R_B (m), the pair angles (rad), H and h (m), the payload's mass and
        principal inertia (kg, kg m^2 about the centre of mass), broadcast together to
        the batch shape ``...``; the strut stiffness is not read.
    subset : sequence of str, optional
        DOF names; kappa over the modes dominated by them. All six by default.

    Returns
    -------
    (...) ndarray
        kappa, dimensionless (inf where the subset holds no mode or a frequency is 0).

    Notes
    -----
    :func:`hexiso.core.closed_form.kappa` for all six modes (the solver's fast path),
    else the modes of :func:`hexiso.core.closed_form.omega2_per_stiffness` dominated by
    the subset's DOFs. Independent of the equal strut stiffness (note Eq. 14).
    """
    mask = _subset_mask(subset)
    if mask is None:
        return cf.kappa(design)
    w2 = cf.omega2_per_stiffness(design)
    return _subset_kappa(w2, np.broadcast_to(mask, w2.shape))


@overload
def numerical_omega2(
    payload_joints: ArrayLike,
    base_joints: ArrayLike,
    height: ArrayLike,
    mass: float,
    center_of_mass: ArrayLike,
    inertia: ArrayLike,
    *,
    vectors: Literal[False] = False,
) -> tuple[Array, None]: ...


@overload
def numerical_omega2(
    payload_joints: ArrayLike,
    base_joints: ArrayLike,
    height: ArrayLike,
    mass: float,
    center_of_mass: ArrayLike,
    inertia: ArrayLike,
    *,
    vectors: Literal[True],
) -> tuple[Array, Array]: ...


@overload
def numerical_omega2(
    payload_joints: ArrayLike,
    base_joints: ArrayLike,
    height: ArrayLike,
    mass: float,
    center_of_mass: ArrayLike,
    inertia: ArrayLike,
    *,
    vectors: bool,
) -> tuple[Array, Array | None]: ...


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
    docs/theory.md, sections 2-3): ``A = L^-1 J^T J L^-T`` with
    ``M = L L^T`` (Cholesky), then ``numpy.linalg.eigvalsh`` (or ``eigh``) on the stacked
    6x6 matrices. J is :func:`hexiso.core.geometry.nominal_jacobian`.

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
    J = nominal_jacobian(payload_joints, base_joints, np.asarray(height, float).reshape(-1))
    com = np.asarray(center_of_mass, float)
    I_c = np.asarray(inertia, float)
    M = rigid_mass_matrix(mass, com, I_c)
    Lc = np.linalg.cholesky(M)
    eye = np.broadcast_to(np.eye(6), Lc.shape)
    Linv = np.linalg.solve(Lc, eye) if Lc.ndim == 3 else np.linalg.inv(Lc)
    B = J @ np.swapaxes(Linv, -1, -2)  # J L^-T
    A = np.swapaxes(B, -1, -2) @ B
    if not vectors:
        return np.asarray(np.linalg.eigvalsh(A), float), None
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
    args = (payload_joints, base_joints, height, mass, center_of_mass, inertia)
    if mask is None:
        w2, _ = numerical_omega2(*args)
        return cf.kappa_from_omega2(w2[:, -1], w2[:, 0])
    w2, shares = numerical_omega2(*args, vectors=True)
    dom = np.argmax(shares, axis=1)  # (N, 6) dominant DOF of each mode
    return _subset_kappa(w2, mask[dom])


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
    v: dict[str, Array] = {name: Xa[:, j] for j, name in enumerate(plan.reduced)}
    for name in PARAMETERS:
        if name not in v and name not in plan.derived:
            if name in problem.fixed:
                v[name] = np.full(n, problem.fixed[name])
            else:
                v[name] = np.full(n, problem.bound_of(name).lower)
    bad = _eliminate_angles(problem, v)
    bad |= _eliminate_height_or_offset(problem, v)
    return v, np.where(bad, np.inf, _violation(problem, v))


def _eliminate_angles(problem: DesignProblem, v: dict[str, Array]) -> NDArray[np.bool_]:
    """Set the pair angles given by theta + phi = S or by h = h* (in place).

    Returns where h = h* has no solution in the pair angles.
    """
    d = problem.plan().derived
    S = problem.angle_sum_deg
    if S is not None and _THETA in d and not d[_THETA].startswith("h ="):
        v[_THETA] = S - v[_PHI]
    elif S is not None and _PHI in d and not d[_PHI].startswith("h ="):
        v[_PHI] = S - v[_THETA]
    if not any(x.startswith("h =") for k, x in d.items() if k in (_PHI, _THETA)):
        return np.zeros(v[_PHI].shape, dtype=bool)
    c = _decoupling_cos_beta(problem, v)
    okc = np.isfinite(c) & (c >= 0.0) & (c <= 1.0)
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
    return np.asarray(~okc)


def _decoupling_cos_beta(problem: DesignProblem, v: Mapping[str, Array]) -> Array:
    """cos(beta) that puts h* at the centre of mass (Eq. 3), with H = H* if required.

    nan where no beta solves it. With rotational isotropy H = a D (a = sqrt(2 I_yy/I_zz))
    and h = h* reads (R_P - R_B cos(beta))/D = -h/(a R_P): a quadratic in cos(beta);
    otherwise h = h* is linear in cos(beta) (docs/theory.md, section 4).
    """
    rp, rb = v["payload_radius"], v["base_radius"]
    h = problem.payload.com_height + v["payload_offset"]
    if not problem.rotational_isotropy:
        H = v["height"]
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.asarray((h * (rp * rp + rb * rb) + rp * rp * H) / (rp * rb * (H + 2.0 * h)))
    _, iyy, izz = problem.inertia_diag
    t = -h / (rp * math.sqrt(2.0 * iyy / izz))
    one = 1.0 - t * t
    disc = rb * rb - rp * rp * one
    sq = np.sqrt(np.maximum(disc, 0.0))
    best = np.full(rp.shape, np.nan)
    for sign in (1.0, -1.0):
        u = rp * one + sign * np.abs(t) * sq
        c = u / rb
        D = np.sqrt(np.maximum(rp * rp + rb * rb - 2.0 * rp * u, 1e-300))
        ok = (disc >= 0) & (c >= 0) & (c <= 1) & (np.abs((rp - u) / D - t) < 1e-9)
        best = np.where(np.isnan(best) & ok, c, best)
    return best


def _eliminate_height_or_offset(problem: DesignProblem, v: dict[str, Array]) -> NDArray[np.bool_]:
    """Set H (H = H*, or h = h* through H) and the payload offset (h = h*), in place.

    Returns where h = h* has no positive solution in H.
    """
    d = problem.plan().derived
    rp = v["payload_radius"]
    h0 = problem.payload.com_height
    g = cf.geometry_terms(rp, v["base_radius"], np.radians(v[_PHI]), np.radians(v[_THETA]), 0.0)
    bad = np.zeros(rp.shape, dtype=bool)
    if "height" in d:
        if problem.rotational_isotropy:
            _, iyy, izz = problem.inertia_diag
            v["height"] = math.sqrt(2.0 * iyy / izz) * np.sqrt(g.D2)
        else:
            with np.errstate(divide="ignore", invalid="ignore"):
                H = -(h0 + v["payload_offset"]) * g.D2 / (rp * g.e)
            bad = ~(np.isfinite(H) & (H > 0))
            v["height"] = np.where(bad, 1.0, H)
    if "payload_offset" in d:
        hstar = -rp * v["height"] * g.e / g.D2
        v["payload_offset"] = hstar - h0
    return np.asarray(bad)


def constraint_terms(problem: DesignProblem, v: Mapping[str, Array]) -> dict[str, Array]:
    """The violation of each inequality of full designs, relative to its range (0: met).

    Parameters
    ----------
    problem : DesignProblem
    v : dict of str to (N,) ndarray
        Every parameter (see :func:`expand`), units of :data:`UNITS`.

    Returns
    -------
    dict of str to (N,) ndarray
        Keyed ``"bound NAME"`` (the bounds of the problem's variables, derived ones
        included), ``"positive NAME"`` (R_P, R_B, H > 0), ``"range NAME"`` (a pair
        angle within 0-180 deg) and ``"angle difference"`` (|theta - phi| >= the margin).
        Their sum is the total violation of :func:`expand`.
    """
    terms: dict[str, Array] = {}
    for b in problem.bounds:
        if b.name != "stiffness":
            terms[f"bound {b.name}"] = b.violation(v[b.name])
    for name in ("payload_radius", "base_radius", "height"):
        terms[f"positive {name}"] = np.maximum(-v[name], 0.0) * 1e3
    for name in (_PHI, _THETA):
        terms[f"range {name}"] = (
            np.maximum(-v[name], 0.0) + np.maximum(v[name] - 180.0, 0.0)
        ) / 180.0
    sep = problem.min_angle_difference_deg
    terms["angle difference"] = np.maximum(sep - np.abs(v[_THETA] - v[_PHI]), 0.0) / 180.0
    return terms


def _violation(problem: DesignProblem, v: Mapping[str, Array]) -> Array:
    """Total violation of the inequalities, each term relative to its range (0: feasible)."""
    viol = np.zeros(v[_PHI].shape)
    for term in constraint_terms(problem, v).values():
        viol += term
    return viol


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
        design = cf.SymmetricDesign(
            rp,
            rb,
            phi,
            theta,
            height=H,
            mass=pl.mass,
            Ixx=ixx,
            Iyy=iyy,
            Izz=izz,
            com_height=pl.com_height + dz,
        )
        return closed_form_kappa(design, subset)
    p, b = symmetric_joints(rp, rb, phi, theta)
    com = pl.center_of_mass + np.outer(np.broadcast_to(dz, rp.shape), [0.0, 0.0, 1.0])
    if np.all(dz == dz.flat[0]):
        com = com[0]
    return numerical_kappa(p, b, H, pl.mass, com, pl.inertia, subset)
