"""An optical surface's deformation as Zernike terms (its rigid-body motion removed).

The line of sight keeps only a mirror's rigid-body motion (the fit of note Eqs. 16-18,
:mod:`hexiso.optics.surface_fit`); what the fit leaves is the surface's deformation. For
nodal displacements ``d`` (3n,) of a surface ``z = s(r)`` (a conic of vertex radius ``R``
and conic constant ``K`` about its vertex, axis z):

1. the area-weighted rigid-body fit is removed: ``d_e = (I - A F) d``;
2. the residual becomes the **sag error** along the axis, the deformed surface's height
   less the ideal one at the displaced lateral position,
   ``e_i = d_z,i - s'(r_i) (x_i d_x,i + y_i d_y,i) / r_i``, with the slope of the
   prescription ``s'(r) = r / (R sqrt(1 - (1 + K) r^2 / R^2))``; or the **normal
   displacement** ``e_i / sqrt(1 + s'(r_i)^2)``;
3. ``e`` is fitted jointly by area-weighted least squares to Noll's unit-RMS Zernike
   terms on the outer radius (:class:`hexiso.optics.zernike.ZernikeFit`).

Each step is linear: :class:`SurfaceZernike` holds the whole map as a (terms, 3n) matrix,
applied to mode shapes or recovery matrices. A reflecting surface at near-normal
incidence doubles the error in the wavefront: WFE = 2 e (:data:`REFLECTION_FACTOR`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError
from hexiso.optics.surface_fit import fit_matrix, rigid_body_basis
from hexiso.optics.zernike import ZernikeFit

__all__ = ["REFLECTION_FACTOR", "SurfaceZernike", "conic_slope"]

Array = NDArray[np.float64]

#: The wavefront error of a reflecting surface per unit of its error (near-normal
#: incidence).
REFLECTION_FACTOR = 2.0


def conic_slope(r: ArrayLike, radius: float, conic: float) -> Array:
    """``ds/dr`` of the conic sag ``s(r) = r^2 / (R (1 + sqrt(1 - (1 + K) r^2 / R^2)))``.

    Examples
    --------
    A sphere of radius 2 m at r = 1 m: ``r / sqrt(R^2 - r^2) = 1 / sqrt(3)``:

    >>> round(float(conic_slope(1.0, 2.0, 0.0)), 12)
    0.57735026919
    """
    r = np.asarray(r, float)
    q = 1.0 - (1.0 + conic) * r**2 / radius**2
    if np.any(q <= 0):
        raise InputError("surface", (radius, conic), "a conic defined over the aperture")
    return np.asarray(r / (radius * np.sqrt(q)))


@dataclass(frozen=True, eq=False)
class SurfaceZernike:
    """The Zernike terms of a surface's deformation, as a matrix (module docstring).

    Parameters
    ----------
    coordinates : (n, 3) array_like
        The surface's nodes about its vertex, the optical axis along z, m.
    weights : (n,) array_like
        Their tributary areas, m^2.
    radius_of_curvature : float
        The vertex radius R, m (signed as the prescription's sag).
    conic : float
        K.
    outer_radius : float
        The aperture's outer radius (the polynomials' normalising radius), m.
    terms : int
        Noll's Z_1 .. Z_terms (36 by default).
    error : {"sag", "normal"}
        The surface error fitted: along the axis, or normal to the surface.

    Attributes
    ----------
    zernike : ZernikeFit
    matrix : (terms, 3n) ndarray
        The coefficients (m of surface error) per stacked displacement.
    """

    coordinates: Array
    weights: Array
    radius_of_curvature: float
    conic: float
    outer_radius: float
    terms: int = 36
    error: Literal["sag", "normal"] = "sag"
    zernike: ZernikeFit = field(init=False)
    matrix: Array = field(init=False)
    _parts: tuple[object, Array, Array] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        import scipy.sparse as sp

        X = np.asarray(self.coordinates, float)
        w = np.asarray(self.weights, float)
        if self.error not in ("sag", "normal"):
            raise InputError("error", self.error, "sag or normal")
        A = rigid_body_basis(X)  # (3n, 6)
        F = fit_matrix(X, w)  # (6, 3n): the rigid-body fit, removed as d - A F d
        n = X.shape[0]
        r = np.hypot(X[:, 0], X[:, 1])
        slope = conic_slope(r, self.radius_of_curvature, self.conic)
        safe = np.where(r > 0, r, 1.0)
        ux, uy = np.where(r > 0, X[:, 0] / safe, 0.0), np.where(r > 0, X[:, 1] / safe, 0.0)
        scale = 1.0 / np.sqrt(1.0 + slope**2) if self.error == "normal" else np.ones(n)
        i = np.repeat(np.arange(n), 3)
        j = (3 * np.arange(n)[:, None] + np.arange(3)).ravel()
        v = (np.column_stack([-slope * ux, -slope * uy, np.ones(n)]) * scale[:, None]).ravel()
        S = sp.csr_matrix((v, (i, j)), shape=(n, 3 * n))  # the error per displacement
        SA = np.asarray(S @ A)  # (n, 6)
        fit = ZernikeFit(X[:, 0], X[:, 1], w, float(self.outer_radius), int(self.terms))
        P = fit.matrix  # (terms, n)
        matrix = np.asarray((S.T @ P.T).T) - (P @ SA) @ F
        object.__setattr__(self, "zernike", fit)
        object.__setattr__(self, "matrix", matrix)
        object.__setattr__(self, "_parts", (S, SA, F))

    def coefficients(self, displacements: ArrayLike) -> Array:
        """The terms of stacked displacements (3n,) or (3n, k): (terms,) or (terms, k), m."""
        return np.asarray(self.matrix @ np.asarray(displacements, float))

    def error_of(self, displacements: ArrayLike) -> Array:
        """The surface error at each node (n,) or (n, k), m (rigid part removed)."""
        S, SA, F = self._parts
        d = np.asarray(displacements, float)
        return np.asarray(S @ d - SA @ (F @ d))

    def rms(self, displacements: ArrayLike) -> Array:
        """The area-weighted RMS surface error (rigid part removed), per column, m."""
        e = self.error_of(displacements)
        w = np.asarray(self.weights, float)
        w = w / w.sum()
        mean = np.einsum("n,n...->...", w, e)
        return np.sqrt(np.einsum("n,n...->...", w, (e - mean) ** 2))
