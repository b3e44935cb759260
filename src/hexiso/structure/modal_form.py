"""The second-order modal form of a structure, as integrated telescope models ship it.

Such a model is a set of free-free modes: natural frequencies ``f_j``, damping ratios
``zeta_j``, mass-normalised mode shapes at the interface point (``Phi_b``, 6 x N: its six
DOF x y z rx ry rz) and at the optics (``Phi_o``, 6 k x N: each optic's rigid-body
motion), and the rigid-body mass matrix of the whole structure about the interface
point. In modal coordinates ``z`` its matrices are ``M = I``, ``K = diag(omega_j^2)``,
``C = diag(2 zeta_j omega_j)``.

:func:`modal_to_matrices` changes the coordinates to ``[q_b, eta]`` with
``q_b = Phi_b z`` the interface motion and ``eta`` the modal motion that leaves the
interface still (docs/theory.md, section 11): ``z = T [q_b, eta]``,
``T = [Phi_b^T (Phi_b Phi_b^T)^-1, N_b]``, ``N_b`` an orthonormal basis of the null space
of ``Phi_b``. ``T`` is square and invertible, so this is an exact change of coordinates:
the reduced model that results couples to the isolator at its interface and gives the
same responses as the modal model with the interface loads applied through
``Phi_b^T``. The six rigid-body modes must be among the modes, or are made from the
rigid-body mass and the optics' reference points.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike, NDArray

from hexiso.core.frames import point_transport
from hexiso.errors import InputError

__all__ = ["RIGID_TOLERANCE", "ModalData", "modal_to_matrices", "rigid_mode_count"]

Array = NDArray[np.float64]

#: A mode whose eigenvalue omega^2 is below this fraction of the largest is a rigid-body
#: mode (a frequency below 1e-3 of the highest): seven digits, as single-precision
#: files carry, resolve it.
RIGID_TOLERANCE = 1e-6


def finite_matrix(label: str, value: ArrayLike, shape: tuple[int | None, ...], what: str) -> Array:
    """A finite float array of ``shape`` (None: any size), or :class:`InputError`.

    Parameters
    ----------
    label : str
        The matrix's name in the file or layout, for the message.
    value : array_like
    shape : tuple of int or None
        The required shape (``None`` entries accept any size).
    what : str
        The accepted shape in words (``"a 73 x 73 matrix, the size of KAA"``).
    """
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(label, type(value).__name__, f"{what} of numbers") from None
    if a.ndim != len(shape) or any(s is not None and s != a.shape[i] for i, s in enumerate(shape)):
        raise InputError(label, a.shape, what)
    bad = ~np.isfinite(a)
    if np.any(bad):
        first = tuple(int(i) for i in np.argwhere(bad)[0])
        where = ", ".join(str(i + 1) for i in first)
        raise InputError(
            label,
            f"{int(bad.sum())} non-finite entries (the first, at ({where}), is {a[first]})",
            "finite numbers only (no nan or inf)",
        )
    a.setflags(write=False)
    return a


def rigid_mode_count(eigenvalues: ArrayLike) -> int:
    """The number of eigenvalues omega^2 at most :data:`RIGID_TOLERANCE` of the largest."""
    lam = np.asarray(eigenvalues, float)
    if lam.size == 0:
        return 0
    scale = float(np.max(np.abs(lam)))
    return int(np.sum(np.abs(lam) <= RIGID_TOLERANCE * scale)) if scale > 0 else int(lam.size)


@dataclass(frozen=True, eq=False)
class ModalData:
    """A structure's free-free modes, as the modal form of a superelement file holds them.

    Attributes
    ----------
    frequencies_hz : (N,) ndarray, Hz
        Natural frequencies; the six rigid-body modes (0 Hz) may be among them.
    damping : (N,) ndarray
        Damping ratio of each mode, fraction of critical, in [0, 1).
    interface_shapes : (6, N) ndarray
        Mass-normalised mode shapes at the interface point (x y z in m, rx ry rz in rad,
        per unit modal coordinate, SI: m/sqrt(kg m^2) = 1/sqrt(kg)).
    optic_shapes : (6 k, N) ndarray
        Each optic's rigid-body motion per unit modal coordinate, optic by optic.
    rigid_body_mass : (6, 6) ndarray
        The structure's rigid-body mass matrix about the interface point, SI.
    """

    frequencies_hz: Array
    damping: Array
    interface_shapes: Array
    optic_shapes: Array
    rigid_body_mass: Array

    def __post_init__(self) -> None:
        f = finite_matrix("modal.frequencies_hz", self.frequencies_hz, (None,), "a list of numbers")
        N = f.size
        if N < 6 or np.any(f < 0):
            raise InputError("modal.frequencies_hz", N, "at least 6 frequencies >= 0 Hz")
        z = finite_matrix("modal.damping", self.damping, (N,), f"{N} damping ratios, one per mode")
        if np.any(z < 0) or np.any(z >= 1):
            worst = float(z[np.argmax(np.maximum(-z, z - 1))])
            raise InputError("modal.damping", worst, "damping ratios in [0, 1)")
        for name, value, shape in (
            ("frequencies_hz", f, None),
            ("damping", z, None),
            ("interface_shapes", self.interface_shapes, (6, N)),
            ("optic_shapes", self.optic_shapes, (None, N)),
            ("rigid_body_mass", self.rigid_body_mass, (6, 6)),
        ):
            if shape is not None:
                what = "a " + " x ".join("6 k" if s is None else str(s) for s in shape) + " matrix"
                value = finite_matrix(f"modal.{name}", value, shape, what)
            object.__setattr__(self, name, value)
        if self.optic_shapes.shape[0] % 6 or self.optic_shapes.shape[0] == 0:
            raise InputError(
                "modal.optic_shapes", self.optic_shapes.shape, "6 rows per optic (6 k x N)"
            )

    @property
    def n_modes(self) -> int:
        """N, the number of modes."""
        return int(self.frequencies_hz.size)

    @property
    def omega(self) -> Array:
        """Circular frequencies, (N,) rad/s."""
        return np.asarray(2 * math.pi * self.frequencies_hz)

    def rigid_mode_count(self) -> int:
        """How many of the modes are rigid-body modes (:data:`RIGID_TOLERANCE`)."""
        return rigid_mode_count(self.omega**2)


def _with_rigid_modes(
    modal: ModalData, reference_points: Array | None, interface_point: Array
) -> tuple[Array, Array, Array, Array]:
    """omega, zeta, Phi_b, Phi_o with the six rigid-body modes (added when absent)."""
    w, z = modal.omega, modal.damping
    Pb, Po = modal.interface_shapes, modal.optic_shapes
    count = modal.rigid_mode_count()
    if count == 6:
        return w, z, Pb, Po
    if count != 0:
        raise InputError(
            "modal.frequencies_hz",
            f"{count} rigid-body modes",
            "all six rigid-body modes of the free structure, or none (then they are made "
            "from modal.rigid_body_mass)",
        )
    k = Po.shape[0] // 6
    if reference_points is None:
        raise InputError(
            "optics.reference_points",
            "missing",
            f"the {k} optics' reference points (to add the six rigid-body modes, which "
            "modal.frequencies_hz does not hold)",
        )
    try:
        L = np.linalg.cholesky(modal.rigid_body_mass)
    except np.linalg.LinAlgError:
        raise InputError(
            "modal.rigid_body_mass", "not positive definite", "a rigid-body mass matrix"
        ) from None
    # Mass-normalised rigid modes at the interface: Phi Phi^T = M_rb^-1.
    Pr = sla.solve_triangular(L, np.eye(6), lower=True).T
    arms = np.asarray(reference_points, float) - interface_point
    Por = np.vstack([point_transport(r) @ Pr for r in arms])
    return (
        np.concatenate([np.zeros(6), w]),
        np.concatenate([np.zeros(6), z]),
        np.hstack([Pr, Pb]),
        np.hstack([Por, Po]),
    )


def modal_to_matrices(
    modal: ModalData,
    reference_points: ArrayLike | None = None,
    interface_point: ArrayLike = (0.0, 0.0, 0.0),
) -> tuple[Array, Array, Array, Array]:
    """The modal form as a reduced model on ``[q_b, eta]`` (module docstring).

    Parameters
    ----------
    modal : ModalData
    reference_points : (k, 3) array_like, optional
        The optics' reference points in {P}, m: needed only when the modes do not
        include the six rigid-body modes.
    interface_point : (3,) array_like
        The interface point in {P}, m.

    Returns
    -------
    stiffness, mass, damping : (n, n) ndarray
        SI, n = N (+ 6 when the rigid-body modes were added); the first six coordinates
        are the interface motion.
    outputs : (6 k, n) ndarray
        The optics' rigid-body motions per coordinate.

    Raises
    ------
    InputError
        When the interface shapes do not have rank 6, or the rigid-body modes are
        neither all present nor can be made.
    """
    ref = None if reference_points is None else np.asarray(reference_points, float)
    w, z, Pb, Po = _with_rigid_modes(modal, ref, np.asarray(interface_point, float))
    s = np.linalg.svd(Pb, compute_uv=False)
    if s[-1] <= 1e-12 * s[0]:
        raise InputError(
            "modal.interface_shapes",
            f"rank {int(np.sum(s > 1e-12 * s[0]))}",
            "rank 6: the modes must move the interface point in all six directions",
        )
    A = Pb.T @ np.linalg.solve(Pb @ Pb.T, np.eye(6))
    T = np.hstack([A, sla.null_space(Pb, rcond=1e-12)])
    K = T.T @ (w[:, None] ** 2 * T)
    M = T.T @ T
    C = T.T @ ((2 * z * w)[:, None] * T)
    sym = [0.5 * (X + X.T) for X in (K, M, C)]
    return sym[0], sym[1], sym[2], np.asarray(Po @ T)
