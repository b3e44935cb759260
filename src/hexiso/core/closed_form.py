"""The note's closed forms (Eqs. 3, 5-13), corrected, vectorised over designs.

Each function takes the design variables as one :class:`SymmetricDesign`
(:mod:`hexiso.core.design_variables`), whose arrays broadcast together over designs: one
call evaluates many designs. Assumptions (docs/theory.md, section 4): the symmetric
geometry of docs/theory.md, section 1, with mirror pairing, the nominal pose, the centre
of mass on the z axis at height ``h`` above the payload joint plane (positive away from
the base), and a diagonal inertia about the centre of mass (I_xx, I_yy, I_zz). Angles
are in rad.

Shorthands: beta = (theta - phi)/2, D^2 = R_P^2 + R_B^2 - 2 R_P R_B cos(beta),
L^2 = D^2 + H^2, e = R_P - R_B cos(beta), s = sin(beta). The note prints
cos(theta - phi/2) and sin(theta - phi/2) in several places: typos for cos(beta) and
sin(beta).

References
----------
.. [1] The seed note, "Design of a Vibration Isolation System for the Space Telescope",
   Eqs. 3, 5-13 and the Appendix.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.design_variables import SymmetricDesign

__all__ = [
    "FullIsotropy",
    "GeometryTerms",
    "SymmetricDesign",
    "compliance_center_height",
    "decoupled_frequencies",
    "full_isotropy_requirements",
    "geometry_terms",
    "kappa",
    "kappa_bound",
    "kappa_from_omega2",
    "natural_frequencies",
    "omega2_per_stiffness",
    "rotational_isotropy_frequencies",
    "rotational_isotropy_height",
    "rotational_isotropy_kappa",
    "sorted_frequencies",
    "stiffness_matrix",
]

Array = NDArray[np.float64]
TWO_PI = 2.0 * np.pi


@dataclass(frozen=True)
class GeometryTerms:
    """The shorthands of docs/theory.md, section 1, each broadcast over designs.

    Attributes
    ----------
    D2 : ndarray
        D^2 = R_P^2 + R_B^2 - 2 R_P R_B cos(beta), m^2 (horizontal strut span squared).
    L2 : ndarray
        L^2 = D^2 + H^2, strut length squared, m^2.
    e : ndarray
        R_P - R_B cos(beta), m.
    s : ndarray
        sin(beta), with beta = (theta - phi)/2.
    """

    D2: Array
    L2: Array
    e: Array
    s: Array


def geometry_terms(
    payload_radius: ArrayLike,
    base_radius: ArrayLike,
    phi: ArrayLike,
    theta: ArrayLike,
    height: ArrayLike,
) -> GeometryTerms:
    """The shorthands D^2, L^2, e, s of the symmetric hexapod (angles in rad)."""
    rp = np.asarray(payload_radius, float)
    rb = np.asarray(base_radius, float)
    H = np.asarray(height, float)
    beta = 0.5 * (np.asarray(theta, float) - np.asarray(phi, float))
    c = np.cos(beta)
    D2 = rp**2 + rb**2 - 2.0 * rp * rb * c
    return GeometryTerms(D2=D2, L2=D2 + H**2, e=rp - rb * c, s=np.sin(beta))


def _terms(d: SymmetricDesign, height: ArrayLike) -> GeometryTerms:
    """:func:`geometry_terms` of the design at the height ``height``."""
    return geometry_terms(d.payload_radius, d.base_radius, d.phi, d.theta, height)


def compliance_center_height(design: SymmetricDesign) -> Array:
    """h*, the height of the compliance centre above the payload joint plane (Eq. 3).

    ``h* = -R_P H e / D^2``, m. With the centre of mass at h = h* the x/ry and y/rx
    pairs decouple (K about the centre of mass is diagonal).

    Parameters
    ----------
    design : SymmetricDesign
        Its geometry and ``height``.

    Returns
    -------
    (...) ndarray
        h*, m.

    Notes
    -----
    Correction: the note's Eq. 3 omits the factor H (its version is not a length) and
    prints cos(theta - phi/2) for cos(beta). Checked against the numerical stiffness
    matrix: about the point (0, 0, h*) of {P} the coupling term K_x,ry vanishes.
    """
    H = design.require("height", "compliance_center_height")
    return _hstar(design, H, _terms(design, H))


def _hstar(d: SymmetricDesign, H: Array, g: GeometryTerms) -> Array:
    """h* = -R_P H e / D^2 at the height H (e and D^2 do not depend on H)."""
    return np.asarray(-d.payload_radius * H * g.e / g.D2)


def stiffness_matrix(design: SymmetricDesign) -> Array:
    """The stiffness matrix about O_P in closed form.

    docs/theory.md, section 4.

    Parameters
    ----------
    design : SymmetricDesign
        Its geometry, ``height`` and ``stiffness``.

    Returns
    -------
    (..., 6, 6) ndarray
        K_xx = K_yy = 3k D^2/L^2, K_zz = 6k H^2/L^2, K_rxrx = K_ryry = 3k H^2 R_P^2/L^2,
        K_rzrz = 6k R_P^2 R_B^2 s^2/L^2, K_x,ry = -K_y,rx = -3k H R_P e/L^2 (SI).
    """
    rp, rb = design.payload_radius, design.base_radius
    H = design.require("height", "stiffness_matrix")
    kk = design.require("stiffness", "stiffness_matrix")
    g = _terms(design, H)
    shape = np.broadcast(rp, rb, H, kk, g.D2).shape
    K = np.zeros((*shape, 6, 6))
    a = kk / g.L2
    K[..., 0, 0] = K[..., 1, 1] = 3 * a * g.D2
    K[..., 2, 2] = 6 * a * H**2
    K[..., 3, 3] = K[..., 4, 4] = 3 * a * H**2 * rp**2
    K[..., 5, 5] = 6 * a * rp**2 * rb**2 * g.s**2
    cxy = -3 * a * H * rp * g.e
    K[..., 0, 4] = K[..., 4, 0] = cxy
    K[..., 1, 3] = K[..., 3, 1] = -cxy
    return K


def natural_frequencies(design: SymmetricDesign) -> dict[str, Array]:
    """The six natural frequencies of note Eqs. 5-8, corrected, in Hz.

    Parameters
    ----------
    design : SymmetricDesign
        Every variable: geometry, ``height``, ``stiffness``, ``mass``, ``Ixx``, ``Iyy``,
        ``Izz`` and ``com_height``.

    Returns
    -------
    dict of ndarray
        ``z`` (Eq. 5), ``rz`` (Eq. 6), ``x_ry_low``, ``x_ry_high`` (Eq. 7, I = I_yy) and
        ``y_rx_low``, ``y_rx_high`` (Eq. 8, I = I_xx), Hz.

    Notes
    -----
    - Eq. 5: omega_z^2 = 6k H^2/(m L^2). The note's Eq. 5 is garbled.
    - Eq. 6: omega_rz^2 = 6k R_P^2 R_B^2 s^2/(I_zz L^2); the note's brackets misplace
      L^2 and print sin(theta - phi/2).
    - Eqs. 7-8: omega^2 = 3k [Lambda +/- sqrt(Lambda^2 - 4 (m/I) H^2 R_P^2 R_B^2 s^2)]
      / (2 m L^2), Lambda = (m/I)(D^2 h^2 + 2 R_P H e h + R_P^2 H^2) + D^2 (the
      Appendix form of Lambda is right).
    Each checked against the numerical eigenvalues of (K, M) (tests/core/test_closed_form.py).
    """
    kk = design.require("stiffness", "natural_frequencies")
    w2 = omega2_per_stiffness(design)
    f = np.sqrt(np.maximum(kk[..., None] * w2, 0.0)) / TWO_PI
    out = {"z": f[..., 2], "rz": f[..., 5]}
    for name, col_t, col_r in (("x_ry", 0, 4), ("y_rx", 1, 3)):
        out[f"{name}_low"] = np.minimum(f[..., col_t], f[..., col_r])
        out[f"{name}_high"] = np.maximum(f[..., col_t], f[..., col_r])
    return out


def _tilt_pair(
    mass_over_inertia: Array, tilt: Array, D2: Array, H2: Array, P: Array
) -> tuple[Array, Array]:
    """The two roots Lambda -/+ sqrt(Lambda^2 - 4 (m/I) H^2 P) of a coupled pair.

    ``Lambda = (m/I) tilt + D^2`` with ``tilt = D^2 h^2 + 2 R_P H e h + R_P^2 H^2`` (the
    tilt stiffness about the centre of mass, per 3k/L^2) and ``P = R_P^2 R_B^2 s^2``;
    omega^2 = 3k root / (2 m L^2) (docs/theory.md, section 4, Eqs. 7-8).
    """
    lam = mass_over_inertia * tilt + D2
    root = np.sqrt(np.maximum(lam * lam - 4.0 * mass_over_inertia * H2 * P, 0.0))
    return lam - root, lam + root


def _pair_inputs(d: SymmetricDesign, by: str) -> tuple[Array, Array, Array, Array, Array]:
    """D^2, L^2, H^2, P = R_P^2 R_B^2 s^2 and the tilt term of :func:`_tilt_pair`."""
    rp, rb = d.payload_radius, d.base_radius
    H = d.require("height", by)
    h = d.require("com_height", by)
    c = np.cos(0.5 * (d.theta - d.phi))
    D2 = rp * rp + rb * rb - 2.0 * rp * rb * c
    H2 = H * H
    P = rp * rp * rb * rb * (1.0 - c * c)
    tilt = D2 * h * h + 2.0 * rp * H * (rp - rb * c) * h + rp * rp * H2
    return D2, D2 + H2, H2, P, tilt


def kappa_from_omega2(omega2_max: ArrayLike, omega2_min: ArrayLike) -> Array:
    """kappa = f_max / f_min = sqrt(omega2_max / omega2_min) (note Eq. 14), batched.

    Parameters
    ----------
    omega2_max, omega2_min : array_like
        The largest and smallest squared frequency of each design, broadcast together, in
        any one unit ((rad/s)^2, or (rad/s)^2 per N/m: the unit cancels).

    Returns
    -------
    ndarray
        kappa, dimensionless, of the broadcast shape; inf where ``omega2_min <= 0``.
    """
    hi = np.asarray(omega2_max, float)
    lo = np.asarray(omega2_min, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.sqrt(hi / lo)
    return np.asarray(np.where(lo > 0, k, np.inf))


def omega2_per_stiffness(design: SymmetricDesign) -> Array:
    """The six squared circular frequencies per unit strut stiffness, batched.

    Parameters
    ----------
    design : SymmetricDesign
        Its geometry, ``height``, ``mass``, ``Ixx``, ``Iyy``, ``Izz`` and ``com_height``
        (m, rad, kg, kg m^2), broadcast together to the batch shape ``...``.

    Returns
    -------
    (..., 6) ndarray
        omega^2 / k, (rad/s)^2 per N/m, unsorted: columns are the modes dominated (in
        kinetic energy about the centre of mass) by x, y, z, rx, ry, rz.

    Notes
    -----
    docs/theory.md, section 4 (note Eqs.
    5-8 corrected). In each coupled pair the low mode is the translational one when
    K_xx/m < K_tilt,c/I, K_tilt,c being the tilt stiffness about the centre of mass (for
    a 2x2 symmetric eigenproblem the lower eigenvector leans on the smaller diagonal
    entry).
    """
    by = "omega2_per_stiffness"
    D2, L2, H2, P, tilt = _pair_inputs(design, by)
    m = design.require("mass", by)
    ixx, iyy, izz = design.require("Ixx", by), design.require("Iyy", by), design.require("Izz", by)
    inv_l2 = 1.0 / L2
    scale = 1.5 * inv_l2 / m
    shape = np.broadcast(D2, L2, tilt, izz, m, ixx, iyy).shape
    out = np.empty((*shape, 6))
    out[..., 2] = 6.0 * H2 * inv_l2 / m
    out[..., 5] = 6.0 * P * inv_l2 / izz
    for col_t, col_r, inertia in ((0, 4, iyy), (1, 3, ixx)):
        mi = m / inertia
        lo, hi = _tilt_pair(mi, tilt, D2, H2, P)
        trans_low = mi * tilt > D2
        out[..., col_t] = np.where(trans_low, scale * lo, scale * hi)
        out[..., col_r] = np.where(trans_low, scale * hi, scale * lo)
    return out


def sorted_frequencies(freqs: dict[str, Array]) -> Array:
    """The six frequencies of :func:`natural_frequencies` stacked and sorted, (..., 6), Hz."""
    return np.sort(np.stack(np.broadcast_arrays(*freqs.values()), axis=-1), axis=-1)


def kappa(design: SymmetricDesign) -> Array:
    """kappa = f_max / f_min of the six closed-form frequencies (note Eqs. 4, 14), batched.

    Parameters
    ----------
    design : SymmetricDesign
        As for :func:`omega2_per_stiffness` (m, rad, kg, kg m^2); broadcast together.

    Returns
    -------
    ndarray
        kappa, dimensionless, of the batch shape; inf where the lowest frequency is 0.

    Notes
    -----
    Independent of the (equal) strut stiffness. Written without sorting or a (..., 6)
    array (the fast path of the design solver): omega^2 L^2 m / k of each mode, the
    common factor cancelling in the ratio.
    """
    by = "kappa"
    D2, _, H2, P, tilt = _pair_inputs(design, by)
    m = design.require("mass", by)
    ixx, iyy, izz = design.require("Ixx", by), design.require("Iyy", by), design.require("Izz", by)
    wz = 6.0 * H2
    wrz = (6.0 * m / izz) * P
    hi = np.maximum(wz, wrz)
    lo = np.minimum(wz, wrz)
    same = ixx.ndim == 0 and iyy.ndim == 0 and float(ixx) == float(iyy)
    for inertia in (iyy,) if same else (iyy, ixx):
        low, high = _tilt_pair(m / inertia, tilt, D2, H2, P)
        hi = np.maximum(hi, 1.5 * high)
        lo = np.minimum(lo, 1.5 * low)
    return kappa_from_omega2(hi, lo)


def decoupled_frequencies(design: SymmetricDesign) -> dict[str, Array]:
    """The six frequencies at h = h* (decoupled pairs), Hz.

    docs/theory.md, section 4.

    Parameters
    ----------
    design : SymmetricDesign
        Its geometry, ``height``, ``stiffness``, ``mass``, ``Ixx``, ``Iyy`` and ``Izz``;
        its ``com_height`` is not read (h = h* here).

    Returns
    -------
    dict of (...) ndarray
        ``z``, ``rz``, ``x`` = ``y`` (omega_x^2 = 3k D^2/(m L^2)), ``rx`` (I = I_xx) and
        ``ry`` (I = I_yy) with omega_tilt^2 = 3k H^2 R_P^2 R_B^2 s^2/(I D^2 L^2), Hz.
    """
    by = "decoupled_frequencies"
    rp, rb = design.payload_radius, design.base_radius
    H = design.require("height", by)
    kk = design.require("stiffness", by)
    m = design.require("mass", by)
    ixx, iyy, izz = design.require("Ixx", by), design.require("Iyy", by), design.require("Izz", by)
    g = _terms(design, H)
    fx = np.sqrt(3 * kk * g.D2 / (m * g.L2)) / TWO_PI
    tilt = 3 * kk * H**2 * rp**2 * rb**2 * g.s**2 / (g.D2 * g.L2)
    return {
        "x": fx,
        "y": fx,
        "z": np.sqrt(6 * kk * H**2 / (m * g.L2)) / TWO_PI,
        "rx": np.sqrt(tilt / ixx) / TWO_PI,
        "ry": np.sqrt(tilt / iyy) / TWO_PI,
        "rz": np.sqrt(6 * kk * rp**2 * rb**2 * g.s**2 / (izz * g.L2)) / TWO_PI,
    }


@dataclass(frozen=True)
class FullIsotropy:
    """What full dynamic isotropy (all six frequencies equal, note Eq. 9) requires.

    Attributes
    ----------
    height : ndarray
        H with D^2 = 2 H^2, m.
    com_height : ndarray
        h = h* at that height, m.
    Ixx : ndarray
        Required I_xx = I_yy about the centre of mass, kg m^2.
    Izz : ndarray
        Required I_zz = 4 I_xx = 2 m R_P^2 R_B^2 s^2 / D^2, kg m^2.
    physically_possible : ndarray of bool
        False where I_zz > 2 I_xx, which no axisymmetric rigid body can have
        (its I_zz <= 2 I_xx); always False since I_zz = 4 I_xx.
    """

    height: Array
    com_height: Array
    Ixx: Array
    Izz: Array
    physically_possible: NDArray[np.bool_]


def full_isotropy_requirements(design: SymmetricDesign) -> FullIsotropy:
    """The conditions of note Eq. 9, corrected.

    docs/theory.md, section 4.

    Parameters
    ----------
    design : SymmetricDesign
        Its geometry and ``mass``; the height, the inertia and the centre-of-mass height
        are what the result gives (the design's are not read).

    Full isotropy needs D^2 = 2 H^2, h = h* and I_zz = 4 I_xx = 2 m R_P^2 R_B^2 s^2/D^2.
    At beta = 60 deg (s^2 = 3/4, cos beta = 1/2) this is the note's Eq. 9,
    I_zz = 4 I_yy = 3 m R_P^2 R_B^2 / (2 (R_P^2 - R_P R_B + R_B^2)).

    Notes
    -----
    Derived from :func:`decoupled_frequencies`: omega_z = omega_x needs 6H^2 = 3D^2;
    omega_rz = omega_x needs I_zz = 2 m R_P^2 R_B^2 s^2/D^2; omega_tilt = omega_x
    then needs I_xx = I_zz/4. An axisymmetric body has I_zz <= 2 I_xx, so these
    requirements cannot be met by such a payload.
    """
    g = _terms(design, 0.0)
    H = np.sqrt(g.D2 / 2.0)
    rp, rb = design.payload_radius, design.base_radius
    Izz = 2 * design.require("mass", "full_isotropy_requirements") * rp**2 * rb**2 * g.s**2 / g.D2
    hstar = _hstar(design, H, g)
    return FullIsotropy(
        height=np.asarray(H),
        com_height=hstar,
        Ixx=np.asarray(Izz / 4.0),
        Izz=np.asarray(Izz),
        physically_possible=np.asarray(Izz <= 2 * (Izz / 4.0)),
    )


def rotational_isotropy_height(design: SymmetricDesign) -> Array:
    """H*, the height giving f_rx = f_ry = f_rz at h = h* (note Eq. 10, corrected).

    ``H* = sqrt(2 I_yy / I_zz) D``, m.

    Parameters
    ----------
    design : SymmetricDesign
        Its geometry, ``Iyy`` and ``Izz``.

    Returns
    -------
    (...) ndarray
        H*, m.

    Notes
    -----
    The note prints the D^2 bracket without its square root (and cos(theta - phi/2) for
    cos(beta)). From omega_tilt = omega_rz in :func:`decoupled_frequencies`:
    H^2 / (I_yy D^2) = 2 / I_zz.
    """
    by = "rotational_isotropy_height"
    g = _terms(design, 0.0)
    return np.asarray(np.sqrt(2.0 * design.require("Iyy", by) / design.require("Izz", by) * g.D2))


def rotational_isotropy_frequencies(design: SymmetricDesign) -> dict[str, Array]:
    """The frequencies at h = h* and H = H* (note Eqs. 11-13), Hz.

    Parameters
    ----------
    design : SymmetricDesign
        Its geometry, ``stiffness``, ``mass``, ``Iyy`` and ``Izz`` (the height and the
        centre-of-mass height are H* and h*, the design's are not read).

    Returns
    -------
    dict of ndarray
        ``z``: f1* = sqrt(12 k I_yy / (m (I_zz + 2 I_yy))) / 2 pi (Eq. 11);
        ``rotation``: f2* = f3* = f5* = sqrt(6 k R_P^2 R_B^2 s^2 / (D^2 (I_zz + 2 I_yy)))
        / 2 pi (Eq. 12); ``lateral``: f4* = f6* = sqrt(3 k I_zz / (m (I_zz + 2 I_yy)))
        / 2 pi (Eq. 13).

    Notes
    -----
    Eqs. 11-13 hold as printed once cos(beta) and sin(beta) replace the note's
    cos(theta - phi/2) and sin(theta - phi/2). The rotational frequencies assume
    I_xx = I_yy.
    """
    by = "rotational_isotropy_frequencies"
    kk = design.require("stiffness", by)
    m = design.require("mass", by)
    iy = design.require("Iyy", by)
    iz = design.require("Izz", by)
    rp, rb = design.payload_radius, design.base_radius
    g = _terms(design, 0.0)
    return {
        "z": np.sqrt(12 * kk * iy / (m * (iz + 2 * iy))) / TWO_PI,
        "rotation": np.sqrt(6 * kk * rp**2 * rb**2 * g.s**2 / (g.D2 * (iz + 2 * iy))) / TWO_PI,
        "lateral": np.sqrt(3 * kk * iz / (m * (iz + 2 * iy))) / TWO_PI,
    }


def kappa_bound(Ixx: ArrayLike, Izz: ArrayLike) -> Array:
    """The lower bound of kappa for decoupled (h = h*) symmetric designs.

    At h = h*, (omega_z/omega_x)(omega_rz/omega_tilt) = sqrt(4 I/I_zz) whatever the
    geometry, hence ``kappa >= (4 I / I_zz)^(1/4)`` (or its inverse when 4 I < I_zz),
    with I the tilt inertia about the centre of mass (docs/theory.md, section 4).
    """
    c = 4.0 * np.asarray(Ixx, float) / np.asarray(Izz, float)
    return np.asarray(np.maximum(c, 1.0 / c) ** 0.25)


def rotational_isotropy_kappa(Iyy: ArrayLike, Izz: ArrayLike) -> Array:
    """kappa of a rotationally isotropic decoupled design: sqrt(4 I_yy / I_zz).

    Valid when the rotational frequency (Eq. 12) lies between the vertical (Eq. 11) and
    the lateral (Eq. 13) ones, as for any payload with I_zz < 4 I_yy.
    """
    c = 4.0 * np.asarray(Iyy, float) / np.asarray(Izz, float)
    return np.asarray(np.sqrt(np.maximum(c, 1.0 / c)))
