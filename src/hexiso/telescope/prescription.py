"""First-order prescription of a classical Cassegrain telescope.

A parabolic concave primary (M1) and a hyperbolic convex secondary (M2). Inputs are the
primary's clear aperture and focal length, the secondary magnification and the mirror
separation; everything else follows from paraxial optics (the mirror equation) and the
aplanatic-free classical Cassegrain condition that the secondary images the primary's
focus stigmatically (its conic constant makes the two foci of the hyperboloid coincide
with the primary focus and the final focus).

Sign conventions: distances are positive magnitudes; the optical axis is +z towards the
sky; the primary's vertex is the origin of the optical axis positions used here; the
final focus lies ``back_focal_distance`` behind (below) the primary's vertex.

References
----------
D. J. Schroeder, *Astronomical Optics*, 2nd ed., Academic Press, 2000, section 6.2
(two-mirror telescopes: R2 = 2 m p / (m - 1), K2 = -((m + 1)/(m - 1))^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import GeometryError

__all__ = ["CassegrainPrescription", "Validated", "conic_sag", "to_mm"]


def to_mm(value: float) -> float:
    """A length in m as the design file writes it: mm, rounded to 1e-6 mm."""
    return round(float(value) * 1e3, 6)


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


@dataclass(frozen=True)
class CassegrainPrescription(Validated):
    """A classical Cassegrain: parabolic primary, hyperbolic secondary.

    Parameters
    ----------
    primary_diameter : float
        Clear aperture of the primary, m.
    primary_hole_diameter : float
        Diameter of the primary's central hole, m.
    primary_focal_length : float
        f1 > 0, m (the primary's vertex radius of curvature is 2 f1).
    magnification : float
        Secondary magnification m > 1 (EFL = m f1).
    separation : float
        Distance d from the primary's vertex to the secondary's vertex, 0 < d < f1, m.
    field_half_angle : float
        Half field of view used to size the secondary and check the hole, rad.

    Raises
    ------
    GeometryError
        If the system cannot be built (see :meth:`validate`).
    """

    primary_diameter: float = 0.300
    primary_hole_diameter: float = 0.060
    primary_focal_length: float = 0.360
    magnification: float = 4.0
    separation: float = 0.250
    field_half_angle: float = math.radians(0.1)

    def validate(self) -> None:
        """Check that the prescription makes a Cassegrain that can be built.

        Raises
        ------
        GeometryError
            Naming the offending field (in the design file's mm / deg units).
        """
        checks = [
            ("primary_diameter_mm", self.primary_diameter, "> 0"),
            ("primary_focal_length_mm", self.primary_focal_length, "> 0"),
            ("separation_mm", self.separation, "> 0"),
        ]
        for name, value, _ in checks:
            if not value > 0:
                raise GeometryError(name, to_mm(value), "a positive length in mm")
        if not self.magnification > 1.0:
            raise GeometryError(
                "magnification", self.magnification, "a secondary magnification > 1"
            )
        if not 0 <= self.field_half_angle < math.radians(5):
            raise GeometryError(
                "field_half_angle_deg", math.degrees(self.field_half_angle), "0 to 5 deg"
            )
        if self.separation >= self.primary_focal_length:
            raise GeometryError(
                "separation_mm",
                to_mm(self.separation),
                f"less than the primary focal length {to_mm(self.primary_focal_length)} mm "
                "(the secondary must sit inside the primary focus)",
            )
        if not 0 < self.primary_hole_diameter < self.primary_diameter:
            raise GeometryError(
                "primary_hole_diameter_mm",
                to_mm(self.primary_hole_diameter),
                f"between 0 and the primary diameter {to_mm(self.primary_diameter)} mm",
            )
        need = 2.0 * self.beam_radius_at(0.0)
        if self.primary_hole_diameter < need:
            raise GeometryError(
                "primary_hole_diameter_mm",
                to_mm(self.primary_hole_diameter),
                f"at least {to_mm(need)} mm: the beam from the secondary (clear diameter "
                f"{to_mm(self.secondary_diameter)} mm) must pass the primary's hole",
            )
        if self.back_focal_distance <= 0:
            raise GeometryError(
                "separation_mm",
                to_mm(self.separation),
                f"at most {to_mm(self.max_separation)} mm so that the focus lies behind the "
                "primary's vertex",
            )

    # derived quantities -------------------------------------------------------------
    @property
    def primary_radius(self) -> float:
        """Vertex radius of curvature of M1 (concave), m."""
        return 2.0 * self.primary_focal_length

    @property
    def primary_conic(self) -> float:
        """Conic constant of M1 (paraboloid): -1."""
        return -1.0

    @property
    def efl(self) -> float:
        """Effective focal length m f1, m."""
        return self.magnification * self.primary_focal_length

    @property
    def secondary_object_distance(self) -> float:
        """p = f1 - d: distance from M2 to the primary focus (virtual object), m."""
        return self.primary_focal_length - self.separation

    @property
    def secondary_image_distance(self) -> float:
        """q = m p: distance from M2 to the final focus, m."""
        return self.magnification * self.secondary_object_distance

    @property
    def secondary_radius(self) -> float:
        """Vertex radius of curvature of M2 (convex), m: 2 p q / (q - p)."""
        p, q = self.secondary_object_distance, self.secondary_image_distance
        return 2.0 * p * q / (q - p)

    @property
    def secondary_conic(self) -> float:
        """Conic constant of M2 (hyperboloid): -((m + 1)/(m - 1))^2."""
        m = self.magnification
        return -(((m + 1.0) / (m - 1.0)) ** 2)

    @property
    def back_focal_distance(self) -> float:
        """Distance of the final focus behind the primary's vertex, q - d, m."""
        return self.secondary_image_distance - self.separation

    @property
    def max_separation(self) -> float:
        """Largest separation that keeps the focus behind M1: m f1 / (m + 1), m."""
        m = self.magnification
        return m * self.primary_focal_length / (m + 1.0)

    @property
    def secondary_diameter(self) -> float:
        """Clear diameter of M2 for the axial beam plus the field, m."""
        axial = self.primary_diameter * self.secondary_object_distance / self.primary_focal_length
        return axial + 2.0 * self.separation * math.tan(self.field_half_angle)

    def beam_radius_at(self, z: float) -> float:
        """Radius of the beam converging from M2 to the focus at height z above M1's vertex, m.

        Valid for -back_focal_distance <= z <= separation (linear cone, including the
        field allowance).
        """
        q = self.secondary_image_distance
        dist_to_focus = z + self.back_focal_distance
        return 0.5 * self.secondary_diameter * dist_to_focus / q

    def summary(self) -> dict[str, float]:
        """The prescription as a flat dict in mm (lengths) for reports."""
        return {
            "primary_diameter_mm": to_mm(self.primary_diameter),
            "primary_hole_diameter_mm": to_mm(self.primary_hole_diameter),
            "primary_focal_length_mm": to_mm(self.primary_focal_length),
            "primary_radius_mm": to_mm(self.primary_radius),
            "primary_conic": self.primary_conic,
            "magnification": self.magnification,
            "efl_mm": to_mm(self.efl),
            "separation_mm": to_mm(self.separation),
            "secondary_radius_mm": to_mm(self.secondary_radius),
            "secondary_conic": self.secondary_conic,
            "secondary_diameter_mm": to_mm(self.secondary_diameter),
            "secondary_to_focus_mm": to_mm(self.secondary_image_distance),
            "back_focal_distance_mm": to_mm(self.back_focal_distance),
            "focal_ratio": self.efl / self.primary_diameter,
        }
