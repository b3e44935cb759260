"""Zernike polynomials (Noll's ordering, unit RMS) and their area-weighted fit.

The polynomials are Noll's (J. Opt. Soc. Am. 66, 207 (1976)): ``Z_j(rho, theta)`` on the
unit disk with ``j = 1, 2, ...`` ordered by radial degree ``n``, then by ``|m|``, the even
``j`` carrying ``cos(|m| theta)`` and the odd ``j`` ``sin(|m| theta)`` (``m = 0`` terms
``j`` of either parity), normalised to unit RMS over the disk:

    Z_j = sqrt(n + 1) R_n^0(rho)                      (m = 0)
    Z_j = sqrt(2 (n + 1)) R_n^|m|(rho) cos(|m| theta) (m != 0, j even)
    Z_j = sqrt(2 (n + 1)) R_n^|m|(rho) sin(|m| theta) (m != 0, j odd)
    R_n^m(rho) = sum_k (-1)^k (n - k)! / (k! ((n + m)/2 - k)! ((n - m)/2 - k)!) rho^(n - 2k)

so that ``Z_1`` is piston, ``Z_2``, ``Z_3`` the tilts (x, y), ``Z_4`` focus, ``Z_5``,
``Z_6`` astigmatism, ``Z_7``, ``Z_8`` coma, ``Z_11`` spherical aberration.

The same circle polynomials, on the outer radius, are used on an annulus (a primary
mirror with its central hole): there, and on the discrete nodes of a mesh, they are no
longer orthogonal, so the coefficients are fitted jointly (all terms at once, by
weighted least squares) rather than projected one by one; the fit's residual is
reported beside them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from math import factorial

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError

__all__ = [
    "MAX_CONDITION",
    "ZernikeFit",
    "noll_to_nm",
    "radial",
    "supported_terms",
    "zernike",
    "zernike_basis",
    "zernike_name",
]

Array = NDArray[np.float64]

#: The names of the low-order terms (Noll's index).
_NAMES = {
    1: "piston",
    2: "tilt x",
    3: "tilt y",
    4: "focus",
    5: "astigmatism 45",
    6: "astigmatism 0",
    7: "coma y",
    8: "coma x",
    9: "trefoil y",
    10: "trefoil x",
    11: "spherical",
}


def noll_to_nm(j: int) -> tuple[int, int]:
    """The radial degree ``n`` and the signed azimuthal order ``m`` of Noll's ``j``
    (``m > 0``: cos, ``m < 0``: sin).

    Examples
    --------
    >>> [noll_to_nm(j) for j in (1, 2, 3, 4, 5, 6, 11)]
    [(0, 0), (1, 1), (1, -1), (2, 0), (2, -2), (2, 2), (4, 0)]
    """
    if isinstance(j, bool) or not isinstance(j, int | np.integer) or j < 1:
        raise InputError("zernike index", j, "an integer >= 1 (Noll's j)")
    n = 0
    while (n + 1) * (n + 2) // 2 < j:
        n += 1
    k = j - n * (n + 1) // 2 - 1  # the position within degree n: 0 .. n
    # |m| takes the values of n's parity in increasing order, each twice but m = 0
    orders = [m for m in range(n % 2, n + 1, 2) for _ in ((0,) if m == 0 else (0, 1))]
    m = orders[k]
    if m == 0:
        return n, 0
    return n, (m if j % 2 == 0 else -m)


def radial(n: int, m: int, rho: ArrayLike) -> Array:
    """``R_n^|m|(rho)``, the radial polynomial (module docstring)."""
    m = abs(m)
    if (n - m) % 2 or m > n:
        raise InputError("zernike order", (n, m), "n - |m| even and >= 0")
    r = np.asarray(rho, float)
    out = np.zeros_like(r)
    for k in range((n - m) // 2 + 1):
        c = (-1) ** k * factorial(n - k)
        c /= factorial(k) * factorial((n + m) // 2 - k) * factorial((n - m) // 2 - k)
        out = out + c * r ** (n - 2 * k)
    return out


def zernike(j: int, rho: ArrayLike, theta: ArrayLike) -> Array:
    """Noll's unit-RMS ``Z_j`` at polar coordinates on the unit disk.

    Parameters
    ----------
    j : int
        Noll's index, >= 1.
    rho, theta : array_like
        Normalised radius (0 to 1) and angle (rad), broadcast together.

    Returns
    -------
    ndarray
        ``Z_j``, dimensionless (unit RMS over the disk).

    Examples
    --------
    Focus is ``sqrt(3) (2 rho^2 - 1)``:

    >>> import numpy as np
    >>> float(zernike(4, 1.0, 0.0)), round(float(zernike(4, 0.0, 0.0)), 6)
    (1.7320508075688772, -1.732051)
    """
    n, m = noll_to_nm(j)
    r, t = np.broadcast_arrays(np.asarray(rho, float), np.asarray(theta, float))
    R = radial(n, m, r)
    if m == 0:
        return np.asarray(np.sqrt(n + 1.0) * R)
    ang = np.cos(m * t) if m > 0 else np.sin(-m * t)
    return np.asarray(np.sqrt(2.0 * (n + 1)) * R * ang)


def zernike_name(j: int) -> str:
    """A term's name (``Z11 spherical``; the higher ones by their orders)."""
    n, m = noll_to_nm(j)
    return f"Z{j} " + _NAMES.get(j, f"n={n} m={m}")


def zernike_basis(terms: int, x: ArrayLike, y: ArrayLike, radius: float) -> Array:
    """``Z_1 .. Z_terms`` at the points ``(x, y)`` of a disk of ``radius``.

    Parameters
    ----------
    terms : int
        Number of terms, >= 1.
    x, y : (n,) array_like
        m, about the aperture's centre.
    radius : float
        The normalising (outer) radius, m.

    Returns
    -------
    (n, terms) ndarray
    """
    if not (isinstance(terms, int | np.integer) and terms >= 1):
        raise InputError("zernike terms", terms, "an integer >= 1")
    if not (np.isfinite(radius) and radius > 0):
        raise InputError("zernike radius", radius, "a radius > 0, m")
    X, Y = np.asarray(x, float), np.asarray(y, float)
    rho = np.hypot(X, Y) / radius
    theta = np.arctan2(Y, X)
    return np.stack([zernike(j, rho, theta) for j in range(1, int(terms) + 1)], axis=-1)


#: The largest condition number of the weighted basis a fit is allowed (its coefficients
#: then amplify the values' errors at most this much).
MAX_CONDITION = 100.0


def supported_terms(terms: int, x: ArrayLike, y: ArrayLike, weights: ArrayLike,
                    radius: float) -> int:  # fmt: skip
    """The most terms, up to ``terms``, that the weighted nodes determine well: the largest
    ``k`` whose weighted basis Z_1 .. Z_k has a condition number at most
    :data:`MAX_CONDITION` (a coarse mesh's few nodes cannot tell the high orders apart)."""
    w = np.asarray(weights, float)
    B = zernike_basis(terms, x, y, radius) * np.sqrt(w / w.sum())[:, None]
    best = 0
    for k in range(1, min(int(terms), B.shape[0]) + 1):
        sv = np.linalg.svd(B[:, :k], compute_uv=False)
        if sv[-1] <= 0 or sv[0] / sv[-1] > MAX_CONDITION:
            break
        best = k
    return best


@dataclass(frozen=True, eq=False)
class ZernikeFit:
    """The joint, area-weighted least-squares fit of ``terms`` Zernike terms to values at
    a surface's nodes, as a matrix (built once, applied to many mode shapes).

    Parameters
    ----------
    x, y : (n,) ndarray
        The nodes about the aperture's centre, m.
    weights : (n,) ndarray
        Their tributary areas, m^2.
    radius : float
        The aperture's outer radius, m.
    terms : int
        Noll's ``Z_1 .. Z_terms``.

    Attributes
    ----------
    basis : (n, terms) ndarray
        The polynomials at the nodes.
    matrix : (terms, n) ndarray
        ``a = matrix @ s``: the coefficients (the unit of ``s``) of node values ``s``.

    Examples
    --------
    Values made of focus and coma on a ring of nodes are given back:

    >>> import numpy as np
    >>> t = np.linspace(0.0, 2 * np.pi, 40, endpoint=False)
    >>> x, y = np.r_[0.5 * np.cos(t), np.cos(t)], np.r_[0.5 * np.sin(t), np.sin(t)]
    >>> fit = ZernikeFit(x, y, np.ones(80), 1.0, 8)
    >>> s = 2.0 * fit.basis[:, 3] - 0.5 * fit.basis[:, 7]
    >>> (np.round(fit.coefficients(s), 12) + 0.0).tolist()
    [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, -0.5]
    """

    x: Array
    y: Array
    weights: Array
    radius: float
    terms: int = 36
    basis: Array = field(init=False)
    matrix: Array = field(init=False)

    def __post_init__(self) -> None:
        w = np.asarray(self.weights, float)
        if w.ndim != 1 or w.shape != np.shape(self.x) or np.any(w < 0):
            raise InputError("weights", w.shape, "(n,) non-negative areas, one per node")
        B = zernike_basis(self.terms, self.x, self.y, self.radius)
        sw = np.sqrt(w)[:, None]
        rank = np.linalg.matrix_rank(sw * B)
        if rank < self.terms:
            raise InputError(
                "zernike terms", self.terms,
                f"at most {rank} terms on these {w.size} weighted nodes (the fit is singular)",
            )  # fmt: skip
        object.__setattr__(self, "basis", B)
        object.__setattr__(self, "matrix", np.linalg.pinv(sw * B) * sw.T)

    def coefficients(self, values: ArrayLike) -> Array:
        """The coefficients of node values (n,) or (n, k): (terms,) or (terms, k)."""
        return np.asarray(self.matrix @ np.asarray(values, float))

    def residual_rms(self, values: ArrayLike) -> Array:
        """The area-weighted RMS of what the fit leaves, per column (the unit of the
        values)."""
        v = np.asarray(values, float)
        r = v - self.basis @ self.coefficients(v)
        w = np.asarray(self.weights, float)
        w = w / w.sum()
        return np.sqrt(np.einsum("n,n...->...", w, r**2))
