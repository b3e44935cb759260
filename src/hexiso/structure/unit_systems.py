"""Consistent unit systems of reduced models, and their conversion to SI.

A reduced model (docs/superelement.md) is written in one consistent unit system: a
length unit, a mass unit, seconds and radians (forces and moments follow: N for m-kg-s,
N and N mm for mm-t-s). The conversion to SI is a change of the coordinates'
scale, ``x_SI = D x_file`` with ``D`` the diagonal of :func:`coordinate_scales`, and of
the energy unit, ``E`` J per file unit (docs/theory.md, section 11):

    K_SI = E D^-1 K D^-1,   M_SI = E D^-1 M D^-1,   rows_SI = D_y rows D^-1.

Boundary translations scale by the length unit, rotations not at all; the modal
coordinates by ``sqrt(E)``, so that a mass-normalised mode stays mass-normalised (unit
modal mass) and its stiffness ``omega^2`` (rad^2/s^2) is unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError

__all__ = [
    "UNIT_SYSTEMS",
    "UnitSystem",
    "coordinate_scales",
    "matrix_to_si",
    "motion_scales",
    "rows_to_si",
    "unit_system",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class UnitSystem:
    """A consistent unit system: a length and a mass unit, seconds and radians.

    Attributes
    ----------
    name : str
        ``"SI"``, ``"m-kg-s"`` or ``"mm-t-s"``.
    length : float
        Metres per length unit, m.
    mass : float
        Kilograms per mass unit, kg.
    description : str
        The units of force, stiffness and inertia in words.
    """

    name: str
    length: float
    mass: float
    description: str

    @property
    def energy(self) -> float:
        """Joules per energy unit (mass unit x length unit^2 / s^2), J."""
        return self.mass * self.length**2


#: The unit systems a layout or a file may name.
UNIT_SYSTEMS: dict[str, UnitSystem] = {
    "SI": UnitSystem("SI", 1.0, 1.0, "m, kg, s, rad; N/m, N m/rad, kg m^2"),
    "m-kg-s": UnitSystem("m-kg-s", 1.0, 1.0, "m, kg, s, rad; N/m, N m/rad, kg m^2"),
    "mm-t-s": UnitSystem(
        "mm-t-s", 1e-3, 1e3, "mm, t, s, rad; N/mm, N mm/rad, t mm^2 = 1e-3 kg m^2"
    ),
}


def unit_system(name: object, field: str = "units") -> UnitSystem:
    """The unit system of a name, or :class:`InputError` naming ``field``.

    Parameters
    ----------
    name : str
        One of :data:`UNIT_SYSTEMS`.
    field : str
        The field that gave it, for the message.
    """
    if not isinstance(name, str) or name not in UNIT_SYSTEMS:
        raise InputError(field, name, "one of " + ", ".join(f'"{u}"' for u in UNIT_SYSTEMS))
    return UNIT_SYSTEMS[name]


def coordinate_scales(units: UnitSystem, n: int) -> Array:
    """SI per file unit of each coordinate ``[x, y, z, rx, ry, rz, q_1 ... q_{n-6}]``.

    Parameters
    ----------
    units : UnitSystem
    n : int
        Number of coordinates (>= 6).

    Returns
    -------
    (n,) ndarray
        The length unit (m) for the translations, 1 for the rotations (rad), ``sqrt(E)``
        for the other coordinates (docs/theory.md, section 11).
    """
    d = np.full(n, math.sqrt(units.energy))
    d[:3] = units.length
    d[3:6] = 1.0
    return d


def motion_scales(units: UnitSystem, count: int) -> Array:
    """SI per file unit of ``count`` stacked rigid-body motions (x y z rx ry rz), (6 count,)."""
    one = np.array([units.length] * 3 + [1.0] * 3)
    return np.tile(one, count)


def matrix_to_si(units: UnitSystem, A: ArrayLike) -> Array:
    """A stiffness or mass matrix of the coordinates (n, n) in SI: ``E D^-1 A D^-1``."""
    a = np.asarray(A, dtype=float)
    inv = 1.0 / coordinate_scales(units, a.shape[0])
    return np.asarray(units.energy * inv[:, None] * a * inv[None, :])


def rows_to_si(units: UnitSystem, rows: ArrayLike, row_scales: ArrayLike) -> Array:
    """Output rows (p, n) in SI: ``D_y rows D^-1``, ``row_scales`` (p,) being ``D_y``."""
    r = np.asarray(rows, dtype=float)
    inv = 1.0 / coordinate_scales(units, r.shape[1])
    return np.asarray(np.asarray(row_scales, float)[:, None] * r * inv[None, :])
