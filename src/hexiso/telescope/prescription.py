"""The telescope's prescription: its default, the mirrors' conic sag, checked records.

The prescription itself, a classical Cassegrain (parabolic primary, hyperbolic secondary)
with its aperture, is :class:`hexiso.structure.prescription.CassegrainPrescription`
(re-exported here), the type a reduced model's first-order prescription also has.
:data:`DEFAULT_PRESCRIPTION` is the parametric telescope's (docs/telescope.md,
"Prescription").
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import GeometryError
from hexiso.structure.prescription import CassegrainPrescription, to_mm

__all__ = [
    "DEFAULT_PRESCRIPTION",
    "CassegrainPrescription",
    "Validated",
    "conic_sag",
    "to_mm",
]

#: The parametric telescope's prescription: a 300 mm f/4.8 classical Cassegrain (f1 =
#: 360 mm, m = 4, d = 250 mm: EFL 1440 mm), a 60 mm hole, a 0.1 deg half field.
DEFAULT_PRESCRIPTION: CassegrainPrescription[float] = CassegrainPrescription(
    primary_diameter=0.300,
    primary_hole_diameter=0.060,
    primary_focal_length=0.360,
    magnification=4.0,
    separation=0.250,
    field_half_angle=math.radians(0.1),
)


class Validated:
    """A frozen design record checked on construction by its :meth:`validate`."""

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise :class:`~hexiso.errors.GeometryError` naming the field that is wrong."""
        raise NotImplementedError


def conic_sag(r: ArrayLike, radius: float, conic: float) -> NDArray[np.float64]:
    """Sag of a conic surface of revolution, m.

    Parameters
    ----------
    r : array_like
        Radial distances from the axis, m.
    radius : float
        Vertex radius of curvature (magnitude), m.
    conic : float
        Conic constant K (0 sphere, -1 paraboloid, < -1 hyperboloid).

    Returns
    -------
    ndarray
        z(r) = c r^2 / (1 + sqrt(1 - (1 + K) c^2 r^2)) with c = 1 / radius, same shape as r.
    """
    r = np.asarray(r, dtype=float)
    c = 1.0 / radius
    arg = 1.0 - (1.0 + conic) * c**2 * r**2
    if np.any(arg < 0):
        raise GeometryError("r", float(np.max(r)), "a radius inside the conic's domain")
    return np.asarray(c * r**2 / (1.0 + np.sqrt(arg)))
