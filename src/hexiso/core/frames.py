"""Frames and rigid-body kernels: the one place for skew, transport, rigid basis, mass.

Every formula here is written once and vectorised over leading axes; the rest of the
package calls these (docs/theory.md, sections 2-3, for the mass matrix and the
transport of a twist, of which the rigid-body basis of a surface is the translation rows).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "mass_properties_from_matrix",
    "point_transport",
    "rigid_body_basis",
    "rigid_mass_matrix",
    "skew",
]

Array = NDArray[np.float64]


def skew(v: ArrayLike) -> Array:
    """Skew-symmetric matrix of a vector: ``skew(a) @ b == cross(a, b)``.

    Parameters
    ----------
    v : (..., 3) array_like
        Vector(s).

    Returns
    -------
    (..., 3, 3) ndarray
    """
    a = np.asarray(v, dtype=float)
    out = np.zeros((*a.shape[:-1], 3, 3))
    out[..., 0, 1] = -a[..., 2]
    out[..., 0, 2] = a[..., 1]
    out[..., 1, 0] = a[..., 2]
    out[..., 1, 2] = -a[..., 0]
    out[..., 2, 0] = -a[..., 1]
    out[..., 2, 1] = a[..., 0]
    return out


def point_transport(r: ArrayLike) -> Array:
    """The 6x6 map from the twist at a point O to the motion of the point O + r.

    Parameters
    ----------
    r : (..., 3) array_like
        The point relative to O, m.

    Returns
    -------
    (..., 6, 6) ndarray
        ``[[E3, -skew(r)], [0, E3]]``: ``v_r = v_O + omega x r`` (translations in m,
        rotations in rad).

    Examples
    --------
    A rotation of 0.01 rad about x at O moves the point 0.1 m above O by -1 mm along y:

    >>> import numpy as np
    >>> from hexiso.core.frames import point_transport
    >>> T = point_transport([0.0, 0.0, 0.1])
    >>> np.round(T @ [0.0, 0.0, 0.0, 0.01, 0.0, 0.0], 6)
    array([ 0.   , -0.001,  0.   ,  0.01 ,  0.   ,  0.   ])
    >>> point_transport(np.zeros((4, 3))).shape  # batched over points
    (4, 6, 6)
    """
    a = np.asarray(r, dtype=float)
    T = np.zeros((*a.shape[:-1], 6, 6))
    T[..., :, :] = np.eye(6)
    T[..., :3, 3:] = -skew(a)
    return T


def rigid_body_basis(r: ArrayLike) -> Array:
    """Translations of points under the six unit rigid-body motions of the origin.

    Parameters
    ----------
    r : (n, 3) array_like
        Point positions relative to the reference point, m.

    Returns
    -------
    (3n, 6) ndarray
        The stacked ``[E3, -skew(r_i)]``, rows ordered point by point (x, y, z of the
        first point, then the second, ...): m per m and m per rad.
    """
    a = np.asarray(r, dtype=float)
    return point_transport(a)[:, :3, :].reshape(3 * a.shape[0], 6)


def rigid_mass_matrix(mass: ArrayLike, offset: ArrayLike, inertia: ArrayLike) -> Array:
    """The 6x6 mass matrix of a rigid body about a point.

    See docs/theory.md, sections 2-3.

    Parameters
    ----------
    mass : float or (...,) array_like
        m, kg.
    offset : (..., 3) array_like
        c, the vector from the reference point to the centre of mass, m.
    inertia : (..., 3, 3) array_like
        I_c, the inertia about the centre of mass, in the same axes as ``offset``,
        kg m^2.

    Returns
    -------
    (..., 6, 6) ndarray
        ``[[m E3, -m skew(c)], [m skew(c), I_c + m skew(c)^T skew(c)]]``, DOF order
        [x, y, z, rx, ry, rz] (kg, kg m, kg m^2).

    Examples
    --------
    The note's reference payload about O_P, its centre of mass h = 0.03592 m above it:
    the coupling m h and the parallel-axis tilt inertia I_yy + m h^2.

    >>> import numpy as np
    >>> from hexiso.core.frames import rigid_mass_matrix
    >>> M = rigid_mass_matrix(14.233, [0.0, 0.0, 0.03592], np.diag([0.19728, 0.19728, 0.20323]))
    >>> round(M[0, 4], 5), round(M[4, 4], 5)  # kg m, kg m^2
    (0.51125, 0.21564)
    >>> bool(np.allclose(M, M.T))
    True
    >>> rigid_mass_matrix([1.0, 2.0], np.zeros((2, 3)), np.eye(3)).shape  # two bodies
    (2, 6, 6)
    """
    m = np.asarray(mass, dtype=float)[..., None, None]
    S = skew(offset)
    St = np.swapaxes(S, -1, -2)
    shape = np.broadcast_shapes(m.shape[:-2], S.shape[:-2], np.shape(inertia)[:-2])
    out = np.zeros((*shape, 6, 6))
    out[..., :3, :3] = m * np.eye(3)
    out[..., :3, 3:] = -m * S
    out[..., 3:, :3] = m * S
    out[..., 3:, 3:] = np.asarray(inertia, float) + m * (St @ S)
    return out


def mass_properties_from_matrix(
    M6: ArrayLike,
) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Mass, centre of mass and inertia about the CoM from a 6x6 rigid-body mass matrix.

    Parameters
    ----------
    M6 : (6, 6) array_like
        M = [[m E3, -m skew(c)], [m skew(c), I_c + m skew(c)^T skew(c)]] about a point O
        (docs/theory.md, sections 2-3).

    Returns
    -------
    mass : float, kg
    center : (3,) ndarray, m, relative to O
    inertia : (3, 3) ndarray, kg m^2, about the CoM
    """
    M6 = np.asarray(M6, dtype=float)
    m = float(np.trace(M6[:3, :3]) / 3.0)
    S = 0.5 * (M6[3:, :3] - M6[:3, 3:]) / m
    c = np.array([S[2, 1], S[0, 2], S[1, 0]])
    Sc = skew(c)
    Ic = M6[3:, 3:] - m * Sc.T @ Sc
    return m, c, 0.5 * (Ic + Ic.T)
