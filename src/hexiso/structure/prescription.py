"""The prescription of a classical Cassegrain telescope: the one type every layer uses.

A parabolic concave primary (M1) and a hyperbolic convex secondary (M2). The first-order
prescription is the primary's focal length f1, the mirror separation d and the secondary
magnification m; everything else on the axis follows from paraxial optics (the mirror
equation) and the classical Cassegrain condition that the secondary images the primary's
focus stigmatically (its conic constant makes the two foci of the hyperboloid coincide
with the primary focus and the final focus). A telescope's prescription also has an
aperture: the primary's clear and hole diameters and the half field of view, which size
the secondary and the beam.

:class:`CassegrainPrescription` is both:

- ``CassegrainPrescription[float]``, with its aperture: a telescope design's
  (:attr:`hexiso.telescope.design.TelescopeDesign.prescription`,
  :data:`hexiso.telescope.prescription.DEFAULT_PRESCRIPTION`), checked on construction
  to be buildable (:class:`~hexiso.errors.GeometryError` naming the design-file key);
- ``CassegrainPrescription[None]``, first order only (:meth:`~CassegrainPrescription.first_order`):
  what a reduced model and a superelement file hold
  (:attr:`hexiso.structure.reduced.ReducedModel.prescription`), checked by
  :meth:`~CassegrainPrescription.validate` (:class:`~hexiso.errors.InputError` naming the
  file's field).

Both give the optical sensitivity
(:func:`hexiso.optics.sensitivity.prescription_sensitivity`); the ray tracer's layout
(:meth:`hexiso.optics.sensitivity.CassegrainOptics.from_prescription`) needs the aperture.

The type lives in :mod:`hexiso.structure`, the lowest package that holds a prescription:
a reduced model keeps the one its sensitivity was computed from. :mod:`hexiso.core` (the
hexapod's geometry, struts and payload) has no optics, and the packages that make or use
a prescription (telescope, optics, io) all sit above structure.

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
from typing import Generic, Self, TypeVar

from hexiso.errors import GeometryError, InputError

__all__ = ["FIRST_ORDER_FIELDS", "Aperture", "CassegrainPrescription", "to_mm"]

#: The first-order prescription's fields, in the order a file lists them (f1, d, m).
FIRST_ORDER_FIELDS = ("primary_focal_length", "separation", "magnification")

#: The type of the aperture's fields: float for a telescope's prescription, None for a
#: first-order one.
Aperture = TypeVar("Aperture", float, None)


def to_mm(value: float) -> float:
    """A length in m as the design file writes it: mm, rounded to 1e-6 mm."""
    return round(float(value) * 1e3, 6)


@dataclass(frozen=True, kw_only=True)
class CassegrainPrescription(Generic[Aperture]):
    """A classical Cassegrain: parabolic primary, hyperbolic secondary (module docstring).

    Parameters
    ----------
    primary_diameter : float or None
        Clear aperture of the primary, m (None: first order only).
    primary_hole_diameter : float or None
        Diameter of the primary's central hole, m (None: first order only).
    primary_focal_length : float
        f1 > 0, m (the primary's vertex radius of curvature is 2 f1).
    magnification : float
        Secondary magnification m > 1 (EFL = m f1).
    separation : float
        Distance d from the primary's vertex to the secondary's vertex, 0 < d < f1, m.
    field_half_angle : float or None
        Half field of view used to size the secondary and check the hole, rad (None:
        first order only).

    Raises
    ------
    GeometryError
        With an aperture, if the system cannot be built (the checks of
        :class:`~hexiso.telescope.design.TelescopeDesign`'s prescription, named as in the
        design file); for an aperture given in part.
    """

    primary_diameter: Aperture
    primary_hole_diameter: Aperture
    primary_focal_length: float
    magnification: float
    separation: float
    field_half_angle: Aperture

    @staticmethod
    def first_order(
        primary_focal_length: float, separation: float, magnification: float
    ) -> CassegrainPrescription[None]:
        """The first-order prescription (f1, d, m; m, m, 1), without an aperture.

        It is not checked here: :meth:`validate` does, naming the fields as its caller
        reads them.
        """
        return CassegrainPrescription(
            primary_diameter=None,
            primary_hole_diameter=None,
            primary_focal_length=primary_focal_length,
            magnification=magnification,
            separation=separation,
            field_half_angle=None,
        )

    def without_aperture(self) -> CassegrainPrescription[None]:
        """This prescription's first order (the aperture left out)."""
        return CassegrainPrescription.first_order(
            self.primary_focal_length, self.separation, self.magnification
        )

    def __post_init__(self) -> None:
        aperture = {
            "primary_diameter_mm": self.primary_diameter,
            "primary_hole_diameter_mm": self.primary_hole_diameter,
            "field_half_angle_deg": self.field_half_angle,
        }
        missing = [key for key, value in aperture.items() if value is None]
        if not missing:
            self._check_buildable()
        elif len(missing) < len(aperture):
            raise GeometryError(
                missing[0],
                None,
                "a value: primary_diameter, primary_hole_diameter and field_half_angle go "
                "together (none for a first-order prescription)",
            )

    def validate(self, field_prefix: str = "sensitivity") -> Self:
        """This prescription, or :class:`InputError` for a first order no Cassegrain has.

        The fields are named ``<field_prefix>.<name>`` (``sensitivity.separation``).
        """
        f1, d, m = self.primary_focal_length, self.separation, self.magnification
        for name in FIRST_ORDER_FIELDS:
            v = getattr(self, name)
            if not (isinstance(v, float | int) and math.isfinite(v) and v > 0):
                raise InputError(f"{field_prefix}.{name}", v, "a finite number > 0")
        if not m > 1:
            raise InputError(f"{field_prefix}.magnification", m, "a secondary magnification > 1")
        if not d < f1:
            raise InputError(
                f"{field_prefix}.separation", d, f"less than primary_focal_length = {f1:g}"
            )
        if not m * (f1 - d) > d:
            raise InputError(
                f"{field_prefix}.separation",
                d,
                f"at most m f1 / (m + 1) = {m * f1 / (m + 1):g} so that the focus lies "
                "behind the primary's vertex",
            )
        return self

    def _check_buildable(self) -> None:
        """Check that a prescription with an aperture makes a Cassegrain that can be built.

        Raises
        ------
        GeometryError
            Naming the offending field (in the design file's mm / deg units).
        """
        diameter, hole, field = (
            self.primary_diameter,
            self.primary_hole_diameter,
            self.field_half_angle,
        )
        if diameter is None or hole is None or field is None:
            return
        checks = [
            ("primary_diameter_mm", diameter, "> 0"),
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
        if not 0 <= field < math.radians(5):
            raise GeometryError("field_half_angle_deg", math.degrees(field), "0 to 5 deg")
        if self.separation >= self.primary_focal_length:
            raise GeometryError(
                "separation_mm",
                to_mm(self.separation),
                f"less than the primary focal length {to_mm(self.primary_focal_length)} mm "
                "(the secondary must sit inside the primary focus)",
            )
        if not 0 < hole < diameter:
            raise GeometryError(
                "primary_hole_diameter_mm",
                to_mm(hole),
                f"between 0 and the primary diameter {to_mm(diameter)} mm",
            )
        need = 2.0 * self.beam_radius_at(0.0)
        if hole < need:
            raise GeometryError(
                "primary_hole_diameter_mm",
                to_mm(hole),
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

    # derived quantities (first order) -----------------------------------------------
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

    # derived quantities (with the aperture) -----------------------------------------
    @property
    def secondary_diameter(self: CassegrainPrescription[float]) -> float:
        """Clear diameter of M2 for the axial beam plus the field, m."""
        axial = self.primary_diameter * self.secondary_object_distance / self.primary_focal_length
        return axial + 2.0 * self.separation * math.tan(self.field_half_angle)

    def beam_radius_at(self: CassegrainPrescription[float], z: float) -> float:
        """Radius of the beam converging from M2 to the focus at height z above M1's vertex, m.

        Valid for -back_focal_distance <= z <= separation (linear cone, including the
        field allowance).
        """
        q = self.secondary_image_distance
        dist_to_focus = z + self.back_focal_distance
        return 0.5 * self.secondary_diameter * dist_to_focus / q

    def summary(self: CassegrainPrescription[float]) -> dict[str, float]:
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
