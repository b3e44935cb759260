"""The numerical-range check of an assembled (K, M) system (docs/theory.md, section 10).

Double precision carries about 16 significant digits (eps = 2.2e-16). The symmetric
generalised eigensolver (Cholesky of M, then a symmetric eigensolver) gives each
eigenvalue lambda with an absolute error of about ``eps (lambda_max + |lambda| cond(M))``
(backward stability). Two limits follow:

- ``lambda_min / lambda_max >= MIN_EIGENVALUE_RATIO = 1e-10``: below it the lowest
  eigenvalue carries fewer than about 5 correct digits (its relative error is about
  eps / ratio, 2e-6 at the bound), and at 1e-12 to 1e-16 it cannot be told from zero:
  such a system used to report a frequency of exactly 0 Hz and kappa = inf.
- ``cond(M) <= MAX_MASS_CONDITION = 1e10``: past it the Cholesky factor of M loses
  more than 10 of the 16 digits, and every eigenvalue with them.

A system outside either limit is refused with an :class:`~hexiso.errors.InputError`
rather than solved: for a hexapod design, :func:`check_design_range` names the design
key most responsible (strut stiffness ratio, a near-singular geometry, a far centre of
mass, a mass out of scale with the inertia).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from hexiso.errors import InputError

if TYPE_CHECKING:
    from hexiso.core.geometry import Hexapod
    from hexiso.core.payload import RigidPayload

__all__ = [
    "EIGENVALUE_CEILING",
    "EIGENVALUE_FLOOR",
    "MAX_MASS_CONDITION",
    "MIN_EIGENVALUE_RATIO",
    "RangeDefect",
    "check_design_range",
    "range_defect",
]

Array = NDArray[np.float64]

#: Smallest accepted ratio of the lowest to the highest generalised eigenvalue of (K, M).
MIN_EIGENVALUE_RATIO = 1.0e-10

#: Accepted range of the generalised eigenvalues of a design, rad^2/s^2 (natural
#: frequencies of 1.6e-51 to 1.6e49 Hz): the transmissibility of a mode at lambda on a
#: grid up to 1e6 Hz is about lambda / omega^2 and the random response squares it; both
#: stay far above the double-precision underflow (1e-308) and below its overflow inside.
EIGENVALUE_FLOOR = 1.0e-100
EIGENVALUE_CEILING = 1.0e100

#: Largest accepted 2-norm condition number of the mass matrix M.
MAX_MASS_CONDITION = 1.0e10


class RangeDefect(str):
    """Why a (K, M) system is outside the numerical range (a readable sentence)."""


def range_defect(K: Array, M: Array) -> RangeDefect | None:
    """Why double precision cannot resolve the modes of (K, M), or None if it can.

    Parameters
    ----------
    K : (n, n) ndarray
        Symmetric stiffness matrix (SI).
    M : (n, n) ndarray
        Symmetric positive definite mass matrix (SI).

    Returns
    -------
    RangeDefect or None
        None when ``cond(M) <= MAX_MASS_CONDITION`` and the lowest generalised eigenvalue
        is at least ``MIN_EIGENVALUE_RATIO`` times the highest (module docstring). A
        negative lowest eigenvalue beyond round-off is left to the caller (K not
        positive semi-definite).
    """
    with np.errstate(all="ignore"):
        cond_m = float(np.linalg.cond(M))
        if not cond_m <= MAX_MASS_CONDITION:
            return RangeDefect(
                f"the mass matrix has condition number {cond_m:.3g} > {MAX_MASS_CONDITION:.0e}"
            )
        try:
            lam = scipy.linalg.eigh(K, M, eigvals_only=True)
        except (np.linalg.LinAlgError, ValueError):
            return RangeDefect("the eigensolver does not converge on (K, M)")
    top = float(np.max(np.abs(lam)))
    if not (math.isfinite(top) and top > 0):
        return RangeDefect(f"the eigenvalues of (K, M) are {top:.3g}")
    ratio = float(lam[0]) / top
    if ratio < -MIN_EIGENVALUE_RATIO:
        return None  # an indefinite K: the caller's message
    if ratio < MIN_EIGENVALUE_RATIO:
        return RangeDefect(
            f"the lowest eigenvalue of (K, M) is {ratio:.3g} times the highest "
            f"(< {MIN_EIGENVALUE_RATIO:.0e}: it cannot be told from zero in double precision)"
        )
    return None


def _check_scale(K: Array, M: Array, k_mean: float, mass: float, k: Array) -> None:
    """Refuse eigenvalues of (K, M) outside [EIGENVALUE_FLOOR, EIGENVALUE_CEILING].

    The key is the strut stiffness or the mass, whichever is further from 1 in SI units.
    """
    with np.errstate(all="ignore"):
        lam = scipy.linalg.eigh(K, M, eigvals_only=True)
    low, high = float(np.min(lam)), float(np.max(lam))
    if low >= EIGENVALUE_FLOOR and high <= EIGENVALUE_CEILING:
        return
    key = "struts.stiffness" if _log_factor(k_mean) >= _log_factor(mass) else "payload.mass"
    raise InputError(
        key,
        k.tolist() if key == "struts.stiffness" else mass,
        f"a value that puts the natural frequencies between {_hz(EIGENVALUE_FLOOR):.1e} "
        f"and {_hz(EIGENVALUE_CEILING):.1e} Hz (got {_hz(max(low, 0.0)):.3g} to "
        f"{_hz(high):.3g} Hz): the responses would underflow or overflow double precision "
        "(docs/theory.md, section 10)",
    )


def _hz(lam: float) -> float:
    """The frequency of an eigenvalue, Hz (rad^2/s^2 in)."""
    return math.sqrt(lam) / (2.0 * math.pi) if lam >= 0 else math.nan


def _log_factor(x: float) -> float:
    """|log10 x| for a positive factor (inf for 0, inf or nan)."""
    return abs(math.log10(x)) if math.isfinite(x) and x > 0 else math.inf


def check_design_range(hexapod: Hexapod, payload: RigidPayload, stiffness: Array) -> None:
    """Refuse a rigid-payload design whose modes double precision cannot resolve.

    Parameters
    ----------
    hexapod : hexiso.core.geometry.Hexapod
        The geometry.
    payload : hexiso.core.payload.RigidPayload
        The payload.
    stiffness : (6,) ndarray
        The static axial strut stiffnesses, N/m (> 0).

    Raises
    ------
    InputError
        When :func:`range_defect` finds a defect in K = J^T diag(k) J and M (both about
        O_P): the error names the design key whose value contributes most to it (the
        largest of the dimensionless factors of :func:`_contributors`) and what is
        accepted; also when M or K overflows, or an eigenvalue lies outside
        [EIGENVALUE_FLOOR, EIGENVALUE_CEILING] rad^2/s^2 (:func:`_check_scale`).
    """
    k = np.asarray(stiffness, dtype=float)
    J = hexapod.jacobian()
    with np.errstate(all="ignore"):
        K = J.T @ (k[:, None] * J)
        M = payload.mass_matrix()
    overflow = "a value whose matrix is finite in double precision (its entries overflow)"
    if not np.all(np.isfinite(K)):
        raise InputError("struts.stiffness", k.tolist(), "a stiffness of " + overflow)
    if not np.all(np.isfinite(M)):
        inertia_ok = np.all(np.isfinite(payload.inertia_about()))
        key = "payload.inertia" if not inertia_ok else "payload.center_of_mass"
        raise InputError(
            key, getattr(payload, key.split(".")[1]).tolist(), "a payload of " + overflow
        )
    defect = range_defect(K, M)
    if defect is None:
        _check_scale(K, M, float(np.mean(k)), float(payload.mass), k)
        return
    key, factor, value, what = max(
        _contributors(hexapod, payload, k, J), key=lambda row: _log_factor(row[1])
    )
    raise InputError(
        key,
        value,
        f"{what} (got {factor:.3g}): {defect}, outside what double precision resolves "
        f"(lowest/highest eigenvalue >= {MIN_EIGENVALUE_RATIO:.0e}, "
        f"cond(M) <= {MAX_MASS_CONDITION:.0e}; docs/theory.md, section 10)",
    )


def _contributors(
    hexapod: Hexapod, payload: RigidPayload, k: Array, J: Array
) -> list[tuple[str, float, object, str]]:
    """Dimensionless factors by which each design key spreads the eigenvalues of (K, M).

    Lengths are made dimensionless with L, the RMS moment arm of the struts about O_P
    (the rotational Jacobian rows, m): the geometry factor is cond(J)^2 with the
    rotational columns divided by L, the centre-of-mass factor (|c| / L)^2, the
    gyration factor the mean principal inertia over m L^2 (or its inverse), the
    anisotropy factor I_max / I_min. Rows ``(key, factor, value, accepted)``.
    """
    with np.errstate(all="ignore"):
        arm = float(np.sqrt(np.mean(np.sum(J[:, 3:] ** 2, axis=1))))
        L = arm if math.isfinite(arm) and arm > 0 else 1.0
        Jd = J.copy()
        Jd[:, 3:] /= L
        geometry = float(np.linalg.cond(Jd)) ** 2
        m = float(payload.mass)
        c = np.asarray(payload.center_of_mass, dtype=float)
        ev = np.linalg.eigvalsh(np.asarray(payload.inertia, dtype=float))
        gyration = float(np.float64(np.mean(ev)) / np.float64(m * L**2))
        gyration = max(gyration, 1.0 / gyration) if gyration > 0 else math.inf
        anisotropy = float(ev[-1] / ev[0])
        lever = float(c @ c) / L**2
    params = hexapod.parameters
    if params is not None:
        geo_key, geo_value = "hexapod.base_pair_angle_deg", params.base_pair_angle_deg
    else:
        geo_key, geo_value = "hexapod.payload_joints", hexapod.payload_joints.tolist()
    # the mass or the inertia: whichever is further from the SI scale takes the blame
    ratio_key = (
        "payload.mass" if _log_factor(m) >= _log_factor(float(np.mean(ev))) else ("payload.inertia")
    )
    ratio_value = m if ratio_key == "payload.mass" else payload.inertia.tolist()
    return [
        (
            "struts.stiffness",
            float(np.max(k) / np.min(k)),
            k.tolist(),
            "strut stiffnesses of one scale (the max/min ratio is the factor)",
        ),
        (
            geo_key,
            max(geometry, 1.0),
            geo_value,
            "a geometry farther from singular (the squared condition number of the "
            "dimensionless Jacobian is the factor)",
        ),
        (
            "payload.center_of_mass",
            max(lever, 1.0),
            c.tolist(),
            f"a centre of mass nearer the hexapod (the factor is (|c| / L)^2, L = {L:.3g} m)",
        ),
        (
            ratio_key,
            gyration,
            ratio_value,
            "a mass and an inertia of one scale (the factor is the mean principal inertia "
            f"over m L^2, L = {L:.3g} m)",
        ),
        (
            "payload.inertia",
            anisotropy,
            payload.inertia.tolist(),
            "principal moments of inertia of one scale (the factor is I_max / I_min)",
        ),
    ]
