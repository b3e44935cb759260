"""Rigid-body fit of an optical surface (note Eqs. 16-18).

See docs/jitter.md, section "From structure to line of sight".

With ``T = [Tx, Ty, Tz, Rx, Ry, Rz]`` about a reference point (the surface vertex) and
node coordinates ``(x_i, y_i, z_i)`` relative to it, the fitted displacement of node i
is ``A_i T`` with

    A_i = [[1, 0, 0,    0,  z_i, -y_i],
           [0, 1, 0, -z_i,    0,  x_i],
           [0, 0, 1,  y_i, -x_i,    0]]

Minimising ``sum_i w_i |d_i - A_i T|^2`` gives the normal equations
``(sum w_i A_i^T A_i) T = sum w_i A_i^T d_i``. The fit is linear, so it is built once as
a (6, 3n) matrix and applied to mode shapes or recovery matrices.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError
from hexiso.telescope.fem import rigid_body_matrix, surface_weights

__all__ = ["fit_matrix", "rigid_body_basis", "tributary_areas"]

Array = NDArray[np.float64]


def rigid_body_basis(coordinates: ArrayLike, reference: ArrayLike | None = None) -> Array:
    """The stacked A_i of the rigid-body fit.

    See docs/jitter.md, section "From structure to line of sight".

    Parameters
    ----------
    coordinates : (n, 3) array_like
        Node positions, m.
    reference : (3,) array_like, optional
        The reference point (the vertex); the origin by default.

    Returns
    -------
    (3n, 6) ndarray
        Rows ordered node by node (x, y, z of node 1, then node 2, ...).
    """
    X = np.asarray(coordinates, float)
    if X.ndim != 2 or X.shape[1] != 3 or X.shape[0] == 0:
        raise InputError("coordinates", X.shape, "an (n, 3) array with n >= 1")
    return rigid_body_matrix(X, (0.0, 0.0, 0.0) if reference is None else reference)


def fit_matrix(
    coordinates: ArrayLike, weights: ArrayLike, reference: ArrayLike | None = None
) -> Array:
    """The weighted least-squares rigid-body fit as a matrix (note Eq. 18, corrected).

    Parameters
    ----------
    coordinates : (n, 3) array_like
        Node positions of the surface, m.
    weights : (n,) array_like
        Non-negative weights w_i (the nodal tributary areas, m^2).
    reference : (3,) array_like, optional
        The point about which T is expressed (the surface vertex).

    Returns
    -------
    (6, 3n) ndarray
        F with ``T = F @ d`` for stacked nodal displacements d (3n,), node by node.

    Raises
    ------
    InputError
        When the weights are negative or the nodes cannot fix six rigid-body motions
        (fewer than three non-collinear weighted nodes).
    """
    A = rigid_body_basis(coordinates, reference)
    w = np.asarray(weights, float)
    n = A.shape[0] // 3
    if w.shape != (n,) or not np.all(np.isfinite(w)) or np.any(w < 0):
        raise InputError("weights", w.shape, f"{n} finite non-negative weights")
    W = np.repeat(w, 3)
    N = A.T @ (W[:, None] * A)
    if np.linalg.matrix_rank(N, tol=1e-12 * max(np.trace(N), 1e-300)) < 6:
        raise InputError(
            "coordinates", n, "at least three non-collinear nodes with positive weight"
        )
    return np.asarray(np.linalg.solve(N, A.T * W[None, :]))


def tributary_areas(points: ArrayLike, triangles: ArrayLike) -> Array:
    """Nodal tributary areas of a triangulated surface: a third of each triangle's area.

    Parameters
    ----------
    points : (n, 3) array_like
        Node coordinates, m.
    triangles : (t, 3) array_like of int
        Triangles as indices into ``points`` (corner nodes; for six-node triangles pass
        the corners).

    Returns
    -------
    (n,) ndarray
        Area per node, m^2; the sum is the surface area.
    """
    P = np.asarray(points, float)
    vertices, weights = surface_weights(P, triangles)
    out = np.zeros(P.shape[0])
    out[vertices] = weights
    return out
