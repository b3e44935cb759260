"""The rigid payload: mass, centre of mass and inertia; its mass matrix about any point."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.checks import finite_array, has_non_number, positive
from hexiso.core.frames import rigid_mass_matrix
from hexiso.errors import InputError

__all__ = ["RigidPayload", "rigid_mass_matrix"]

Array = NDArray[np.float64]


def _inertia_matrix(value: object) -> Array:
    if has_non_number(value):
        raise InputError("inertia", value, "3 principal values or a 3x3 matrix of numbers, kg m^2")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InputError("inertia", value, "3 principal values or a 3x3 matrix, kg m^2") from None
    if arr.shape == (3,):
        arr = np.diag(arr)
    if arr.shape != (3, 3):
        raise InputError(
            "inertia", value, f"3 principal values or a 3x3 matrix, kg m^2 (got shape {arr.shape})"
        )
    if not np.all(np.isfinite(arr)):
        raise InputError("inertia", value, "finite numbers only")
    scale = max(float(np.max(np.abs(arr))), 1e-300)
    if not np.allclose(arr, arr.T, rtol=0, atol=1e-12 * scale):
        raise InputError("inertia", arr.tolist(), "a symmetric 3x3 matrix")
    arr = 0.5 * (arr + arr.T)
    ev = np.linalg.eigvalsh(arr)
    if ev[0] <= 0:
        raise InputError(
            "inertia",
            arr.tolist(),
            f"a positive definite matrix (principal moments {ev.tolist()} kg m^2)",
        )
    # Triangle inequality of principal moments: each <= sum of the other two.
    tol = 1e-9 * float(np.sum(ev))
    if ev[2] > ev[0] + ev[1] + tol:
        raise InputError(
            "inertia",
            arr.tolist(),
            "principal moments that satisfy the triangle inequality I3 <= I1 + I2 "
            f"(got {ev[0]:.6g}, {ev[1]:.6g}, {ev[2]:.6g} kg m^2): no real body has them",
        )
    return arr


@dataclass(frozen=True, eq=False)
class RigidPayload:
    """A rigid payload carried by the hexapod.

    Attributes
    ----------
    mass : float
        m, kg (> 0).
    center_of_mass : (3,) ndarray
        The centre of mass in {P}, m.
    inertia : (3, 3) ndarray
        The inertia about the centre of mass, in {P} axes, kg m^2; symmetric positive
        definite, principal moments obeying the triangle inequality. Three principal
        values are accepted and made diagonal.

    Examples
    --------
    The note's reference payload (docs/theory.md, section 6), its centre of mass
    35.92 mm above the payload joint plane:

    >>> import numpy as np
    >>> from hexiso import RigidPayload
    >>> payload = RigidPayload(14.233, [0.0, 0.0, 0.03592], [0.19728, 0.19728, 0.20323])
    >>> payload.com_height
    0.03592
    >>> np.round(np.diag(payload.inertia_about()), 5)  # about O_P, kg m^2
    array([0.21564, 0.21564, 0.20323])
    >>> payload.mass_matrix().shape
    (6, 6)

    Inertias no body has are refused:

    >>> RigidPayload(1.0, [0.0, 0.0, 0.0], [1.0, 1.0, 3.0])
    Traceback (most recent call last):
        ...
    hexiso.errors.InputError: inertia = ...: principal moments that satisfy the triangle ...
    """

    mass: float
    center_of_mass: Array
    inertia: Array

    def __post_init__(self) -> None:
        m = positive("mass", self.mass, unit="kg")
        c = finite_array(
            "center_of_mass", self.center_of_mass, (3,), accepted="3 finite numbers, m"
        )
        inertia = _inertia_matrix(self.inertia)
        c.setflags(write=False)
        inertia.setflags(write=False)
        object.__setattr__(self, "mass", m)
        object.__setattr__(self, "center_of_mass", c)
        object.__setattr__(self, "inertia", inertia)

    @property
    def com_height(self) -> float:
        """h, the height of the centre of mass above the payload joint plane, m."""
        return float(self.center_of_mass[2])

    def inertia_about(self, point: ArrayLike | None = None) -> Array:
        """The inertia about a point of {P} (parallel-axis theorem), (3, 3), kg m^2."""
        r = np.zeros(3) if point is None else np.asarray(point, float)
        d = self.center_of_mass - r
        return rigid_mass_matrix(self.mass, d, self.inertia)[3:, 3:]

    def mass_matrix(
        self, reference_point: ArrayLike | None = None, rotation: ArrayLike | None = None
    ) -> Array:
        """The 6x6 mass matrix about a point, in {B} axes.

        See docs/theory.md, sections 2-3.

        Parameters
        ----------
        reference_point : (3,) array_like, optional
            The reference point, given in {P}, m; O_P by default.
        rotation : (3, 3) array_like, optional
            The rotation from {P} to {B} (pose); identity by default.

        Returns
        -------
        (6, 6) ndarray
            DOF order [x, y, z, rx, ry, rz] (kg, kg m, kg m^2).
        """
        R = np.eye(3) if rotation is None else np.asarray(rotation, float)
        r = np.zeros(3) if reference_point is None else np.asarray(reference_point, float)
        return rigid_mass_matrix(self.mass, R @ (self.center_of_mass - r), R @ self.inertia @ R.T)

    def shifted(self, dz: float) -> RigidPayload:
        """The same body moved by ``dz`` along z of {P} (an adapter of height dz), m."""
        return RigidPayload(self.mass, self.center_of_mass + np.array([0.0, 0.0, dz]), self.inertia)

    def quantized(self, digits: int = 10) -> RigidPayload:
        """The same body with mass, CoM and inertia rounded to ``digits`` significant
        digits of each quantity's largest entry (a power-of-ten grid, so that inputs that
        differ by round-off give the same numbers; entries below the grid become 0)."""

        def grid(q: Array) -> Array:
            scale = float(np.max(np.abs(q)))
            if scale == 0.0:
                return np.array(q, float)
            step = 10.0 ** (np.floor(np.log10(scale)) - digits + 1)
            return np.asarray(np.round(q / step) * step)

        return RigidPayload(
            float(grid(np.array([self.mass]))[0]),
            grid(self.center_of_mass),
            grid(self.inertia),
        )

    def is_axisymmetric(self, *, atol_m: float = 1e-15, rtol: float = 1e-12) -> bool:
        """Whether the CoM is on the z axis (to ``atol_m``) and the inertia diagonal with
        I_xx = I_yy (to ``rtol``): what the symmetric hexapod's closed forms need
        (docs/theory.md, section 4)."""
        I = self.inertia
        scale = float(np.max(np.abs(np.diag(I))))
        return bool(
            np.all(np.abs(self.center_of_mass[:2]) <= atol_m)
            and np.all(np.abs(I - np.diag(np.diag(I))) <= rtol * scale)
            and abs(I[0, 0] - I[1, 1]) <= rtol * scale
        )

    def axisymmetric_part(self) -> RigidPayload:
        """The nearest axisymmetric body: the same mass, the CoM moved onto the z axis
        (its height kept), inertia ``diag((I_xx + I_yy)/2, (I_xx + I_yy)/2, I_zz)`` about
        it (products of inertia dropped)."""
        I = self.inertia
        lateral = 0.5 * (I[0, 0] + I[1, 1])
        com = np.array([0.0, 0.0, self.center_of_mass[2]])
        return RigidPayload(self.mass, com, np.diag([lateral, lateral, I[2, 2]]))

    def asymmetry(self) -> dict[str, float]:
        """How far from axisymmetric: the CoM's distance from the z axis (m), ``|I_xx -
        I_yy|`` and the largest product of inertia, both relative to the largest moment."""
        I = self.inertia
        scale = float(np.max(np.abs(np.diag(I))))
        return {
            "com_offset_m": float(np.hypot(*self.center_of_mass[:2])),
            "ixx_iyy_relative": float(abs(I[0, 0] - I[1, 1]) / scale),
            "products_relative": float(np.max(np.abs(I - np.diag(np.diag(I)))) / scale),
        }

    def to_dict(self) -> dict[str, Any]:
        """The ``[payload]`` design-file section."""
        inertia: list[float] | list[list[float]]
        if np.allclose(self.inertia, np.diag(np.diag(self.inertia)), rtol=0, atol=0):
            inertia = np.diag(self.inertia).tolist()
        else:
            inertia = self.inertia.tolist()
        return {
            "mass": self.mass,
            "center_of_mass": self.center_of_mass.tolist(),
            "inertia": inertia,
        }
