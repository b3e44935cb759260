"""The parametric telescope design: prescription, dimensions, materials, lumped masses.

Every length is in metres, every mass in kg, in the payload frame {P}: origin O_P at the
centre of the interface plane (the bottom face of the support ring, bolted to the
hexapod's payload platform), z up along the optical axis towards the sky, x towards the
first joint pair of the hexapod (angle 0). Parts that come in threes (flexures, struts,
spider vanes, detector legs) sit at 0, 120 and 240 deg about z, aligned with the joint
pairs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from hexiso.errors import GeometryError, InputError
from hexiso.telescope.materials import MATERIALS, Material, get_material
from hexiso.telescope.prescription import (
    DEFAULT_PRESCRIPTION,
    CassegrainPrescription,
    Validated,
    conic_sag,
    to_mm,
)

__all__ = [
    "DEFAULT_VARIANT",
    "MOUNTING_FACES",
    "PARTS",
    "VARIANTS",
    "NonStructuralMass",
    "TelescopeDesign",
    "default_design",
    "file_key",
    "numeric_fields",
    "telescope_variant",
]

#: Part names, in the priority order used where two solids overlap.
PARTS: tuple[str, ...] = (
    "primary_mirror",
    "secondary_mirror",
    "support_ring",
    "main_plate",
    "minor_ring",
    "main_flexure",
    "minor_flexure",
    "support_frame",
    "detector_assembly",
)

#: Faces a non-structural mass can be spread over (an averaging, RBE3-like connection).
MOUNTING_FACES: tuple[str, ...] = (
    "detector_back",
    "main_plate_back",
    "top_ring_front",
    "support_ring_outer",
)

DEFAULT_MATERIALS: dict[str, str] = {
    "primary_mirror": "zerodur",
    "secondary_mirror": "zerodur",
    "main_flexure": "invar36",
    "minor_flexure": "invar36",
    "main_plate": "al6061",
    "support_ring": "al6061",
    "support_frame": "cfrp_qi",
    "minor_ring": "al6061",
    "detector_assembly": "al6061",
}


@dataclass(frozen=True)
class NonStructuralMass:
    """A lumped mass spread over a mounting face by an averaging (RBE3-like) connection.

    Parameters
    ----------
    name : str
        Label for reports, e.g. ``"detector_electronics"``.
    mass : float
        Mass, kg (>= 0).
    face : str
        One of :data:`MOUNTING_FACES`.
    center : (3,) tuple of float
        Its centre of mass in {P}, m.
    inertia : (3,) tuple of float
        Principal moments of inertia about its own centre of mass along x, y, z, kg m^2.
    """

    name: str
    mass: float
    face: str
    center: tuple[float, float, float]
    inertia: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if not self.mass >= 0:
            raise InputError(f"masses.{self.name}.mass_kg", self.mass, "a mass >= 0 kg")
        if self.face not in MOUNTING_FACES:
            raise InputError(f"masses.{self.name}.face", self.face, f"one of {MOUNTING_FACES}")
        if any(not i >= 0 for i in self.inertia):
            raise InputError(
                f"masses.{self.name}.inertia_kgm2", self.inertia, "moments of inertia >= 0"
            )


#: Default lumped masses, kg (the mass budget of docs/telescope.md).
DETECTOR_MASS = 0.20
BOX_MASS = 2.15
THERMAL_MASS = 0.45


@dataclass(frozen=True)
class TelescopeDesign(Validated):
    """All parameters of the telescope model (SI: m, kg).

    The vertical stack, from the interface plane z = 0 up: support ring (bottom face =
    interface) carrying the main plate, three main flexures, the primary mirror (M1), and
    from the ring's top face the support frame (three bipods of struts, a top ring and a
    three-vane spider) carrying the minor ring, three minor flexures and the secondary
    mirror (M2) facing down. Below the main plate, three legs carry the detector plate
    whose top face is the focal plane.

    The numeric fields (:func:`numeric_fields`) are the ``[telescope]`` keys of a design
    file with a unit suffix (:func:`file_key`): lengths ``_mm``, angles ``_deg``, the
    default budget's lumped masses ``_kg``.

    Examples
    --------
    The parametric telescope, a changed copy, and a change that cannot be built (no mesh
    is made: :func:`~hexiso.telescope.model.build_telescope` makes it):

    >>> d = TelescopeDesign()
    >>> d.prescription.efl, d.m2_vertex_z, round(d.focal_plane_z, 6)  # m, in {P}
    (1.44, 0.3, -0.14)
    >>> d.with_(m1_thickness=0.025).m1_thickness
    0.025
    >>> d.with_(m1_thickness=-0.01)
    Traceback (most recent call last):
        ...
    hexiso.errors.GeometryError: m1_thickness_mm = -10.0: a positive value
    """

    prescription: CassegrainPrescription[float] = DEFAULT_PRESCRIPTION
    # primary mirror (M1)
    m1_vertex_z: float = 0.050
    m1_thickness: float = 0.022
    m1_outer_margin: float = 0.005
    # main flexures: three tangential blades between M1's back and the main plate
    main_flexure_radius: float = 0.105
    main_flexure_width: float = 0.030
    main_flexure_thickness: float = 0.008
    main_flexure_height: float = 0.010
    # main plate
    main_plate_thickness: float = 0.010
    main_plate_hole_diameter: float = 0.060
    # support ring (its bottom face is the interface)
    ring_inner_radius: float = 0.165
    ring_outer_radius: float = 0.190
    ring_height: float = 0.022
    # support frame: struts, top ring, spider vanes
    strut_width: float = 0.015
    strut_base_radius: float = 0.178
    strut_base_half_angle: float = math.radians(50.0)
    strut_top_radius: float = 0.162
    strut_top_half_angle: float = math.radians(10.0)
    top_ring_inner_radius: float = 0.155
    top_ring_outer_radius: float = 0.170
    top_ring_height: float = 0.012
    vane_thickness: float = 0.004
    # secondary mirror (M2) assembly
    m2_thickness: float = 0.012
    m2_outer_margin: float = 0.003
    minor_flexure_radius: float = 0.032
    minor_flexure_width: float = 0.016
    minor_flexure_thickness: float = 0.005
    minor_flexure_height: float = 0.010
    minor_ring_inner_radius: float = 0.015
    minor_ring_outer_radius: float = 0.042
    minor_ring_thickness: float = 0.008
    # detector (focal-plane) assembly
    detector_leg_radius: float = 0.048
    detector_leg_width: float = 0.026
    detector_leg_thickness: float = 0.010
    detector_plate_radius: float = 0.060
    detector_plate_thickness: float = 0.008
    # the default budget's lumped masses, kg (used when ``masses`` is None)
    detector_electronics_mass: float = DETECTOR_MASS
    electronics_box_mass: float = BOX_MASS
    thermal_hardware_mass: float = THERMAL_MASS
    # materials per part (part -> material name) and extra user materials
    materials: dict[str, str] = field(default_factory=lambda: dict(DEFAULT_MATERIALS))
    custom_materials: dict[str, Material] = field(default_factory=dict)
    # lumped, non-structural masses (None: the default budget)
    masses: tuple[NonStructuralMass, ...] | None = None
    # mesh
    mesh_size: float = 0.045
    # the built-in variant this design starts from (a label, see :data:`VARIANTS`)
    variant: str = field(default="parametric", compare=False)

    # derived positions -----------------------------------------------------------
    @property
    def m1_back_z(self) -> float:
        """z of M1's flat back face, m."""
        return self.m1_vertex_z - self.m1_thickness

    @property
    def main_plate_top_z(self) -> float:
        """z of the main plate's top face, m."""
        return self.m1_back_z - self.main_flexure_height

    @property
    def main_plate_bottom_z(self) -> float:
        """z of the main plate's bottom face, m."""
        return self.main_plate_top_z - self.main_plate_thickness

    @property
    def m1_outer_radius(self) -> float:
        """Outer radius of M1, m."""
        return 0.5 * self.prescription.primary_diameter + self.m1_outer_margin

    @property
    def m2_vertex_z(self) -> float:
        """z of the secondary's vertex, m."""
        return self.m1_vertex_z + self.prescription.separation

    @property
    def m2_outer_radius(self) -> float:
        """Outer radius of M2, m."""
        return 0.5 * self.prescription.secondary_diameter + self.m2_outer_margin

    @property
    def m2_back_z(self) -> float:
        """z of M2's flat back face, m."""
        return self.m2_vertex_z + self.m2_thickness

    @property
    def minor_ring_bottom_z(self) -> float:
        """z of the minor ring's (and top ring's, vanes') bottom face, m."""
        return self.m2_back_z + self.minor_flexure_height

    @property
    def top_ring_top_z(self) -> float:
        """z of the top ring's front face, m."""
        return self.minor_ring_bottom_z + self.top_ring_height

    @property
    def focal_plane_z(self) -> float:
        """z of the final focus (the detector plate's top face), m."""
        return self.m1_vertex_z - self.prescription.back_focal_distance

    def material_of(self, part: str) -> Material:
        """The material of a part (custom materials first, then the built-in table)."""
        name = self.materials[part]
        if name in self.custom_materials:
            return self.custom_materials[name]
        return get_material(name, field=f"materials.{part}")

    def nonstructural_masses(self) -> tuple[NonStructuralMass, ...]:
        """The lumped masses: the given ones, or the default budget."""
        if self.masses is not None:
            return self.masses
        return default_masses(self)

    def with_(self, **changes: Any) -> TelescopeDesign:
        """A copy with some fields changed (validated)."""
        d = replace(self, **changes)
        d.validate()
        return d

    def validate(self) -> None:
        """Check that the geometry can be built.

        Raises
        ------
        GeometryError
            Naming the offending field (as in the design file, in mm).
        InputError
            For an unknown part or material.
        """
        self._check_values()
        self._check_support()
        self._check_optics_fit()
        self._check_frame()
        for nsm in self.nonstructural_masses():
            if nsm.face not in MOUNTING_FACES:
                raise InputError(f"masses.{nsm.name}.face", nsm.face, f"one of {MOUNTING_FACES}")

    def _check_values(self) -> None:
        """Positive dimensions; a known material for every part."""
        for f in fields(self):
            v = getattr(self, f.name)
            if not isinstance(v, float) or f.name == "m1_vertex_z":
                continue
            if f.name.endswith("_mass"):
                if not v >= 0:
                    raise InputError(file_key(f.name), v, "a mass >= 0 kg")
            elif not v > 0:
                raise GeometryError(file_key(f.name), _in_file_unit(f.name, v), "a positive value")
        for part in self.materials:
            if part not in PARTS:
                raise InputError(f"materials.{part}", part, f"a part name, one of {PARTS}")
        for part in PARTS:
            if part not in self.materials:
                raise InputError(f"materials.{part}", None, "a material for every part")
            name = self.materials[part]
            if name not in self.custom_materials and name not in MATERIALS:
                get_material(name, field=f"materials.{part}")

    def _check_support(self) -> None:
        """The primary, its plate and the support ring fit together."""
        if (
            self.m1_vertex_z
            - self.m1_thickness
            - self.main_flexure_height
            - (self.main_plate_thickness)
            < 0.0
        ):
            raise GeometryError(
                "m1_vertex_z_mm",
                to_mm(self.m1_vertex_z),
                "high enough that the main plate stays above the interface plane (z = 0)",
            )
        if self.main_plate_top_z > self.ring_height or self.main_plate_bottom_z < 0:
            raise GeometryError(
                "ring_height_mm",
                to_mm(self.ring_height),
                f"at least {to_mm(self.main_plate_top_z)} mm: the main plate must lie within the "
                "support ring's height",
            )
        if self.ring_inner_radius >= self.ring_outer_radius:
            raise GeometryError(
                "ring_inner_radius_mm", to_mm(self.ring_inner_radius), "less than the outer radius"
            )
        if self.m1_outer_radius >= self.ring_inner_radius:
            raise GeometryError(
                "ring_inner_radius_mm",
                to_mm(self.ring_inner_radius),
                f"more than the primary's outer radius {to_mm(self.m1_outer_radius)} mm",
            )
        if self.ring_outer_radius < 0.178:
            raise GeometryError(
                "ring_outer_radius_mm",
                to_mm(self.ring_outer_radius),
                "at least 178 mm to reach the hexapod's payload joints (R_P = 178 mm)",
            )

    def _check_optics_fit(self) -> None:
        """The primary, its flexures, the main plate and the focus leave the beam free."""
        p = self.prescription
        r_hole = 0.5 * p.primary_hole_diameter
        edge_t = self.m1_thickness + float(conic_sag(r_hole, p.primary_radius, p.primary_conic))
        if edge_t <= 0:
            raise GeometryError("m1_thickness_mm", to_mm(self.m1_thickness), "a positive thickness")
        if not (r_hole < self.main_flexure_radius - 0.5 * self.main_flexure_thickness) or (
            self.main_flexure_radius + 0.5 * self.main_flexure_thickness >= self.m1_outer_radius
        ):
            raise GeometryError(
                "main_flexure_radius_mm",
                to_mm(self.main_flexure_radius),
                "between the primary's hole and its outer edge",
            )
        need = 2 * p.beam_radius_at(self.main_plate_bottom_z - self.m1_vertex_z)
        if self.main_plate_hole_diameter < need:
            raise GeometryError(
                "main_plate_hole_diameter_mm",
                to_mm(self.main_plate_hole_diameter),
                f"at least {to_mm(need)} mm to pass the beam",
            )
        if p.back_focal_distance <= self.m1_vertex_z - self.main_plate_bottom_z + (
            self.detector_plate_thickness
        ):
            raise GeometryError(
                "separation_mm",
                to_mm(p.separation),
                "small enough that the focus lies behind the main plate (back focal distance "
                f"{to_mm(p.back_focal_distance)} mm; the primary and its plate take "
                f"{to_mm(self.m1_vertex_z - self.main_plate_bottom_z)} mm)",
            )

    def _check_frame(self) -> None:
        """The secondary, the minor and top rings, the struts and the detector fit."""
        p = self.prescription
        sag2 = float(conic_sag(self.m2_outer_radius, p.secondary_radius, p.secondary_conic))
        if self.m2_thickness <= sag2:
            raise GeometryError(
                "m2_thickness_mm",
                to_mm(self.m2_thickness),
                f"more than the secondary's edge sag {to_mm(sag2)} mm",
            )
        if not (
            self.minor_ring_inner_radius
            < self.minor_flexure_radius - 0.5 * self.minor_flexure_thickness
            and self.minor_flexure_radius + 0.5 * self.minor_flexure_thickness
            < min(self.minor_ring_outer_radius, self.m2_outer_radius)
        ):
            raise GeometryError(
                "minor_flexure_radius_mm",
                to_mm(self.minor_flexure_radius),
                "within the minor ring and the secondary",
            )
        if self.minor_ring_outer_radius >= self.top_ring_inner_radius:
            raise GeometryError(
                "minor_ring_outer_radius_mm",
                to_mm(self.minor_ring_outer_radius),
                f"less than the top ring's inner radius {to_mm(self.top_ring_inner_radius)} mm",
            )
        if self.top_ring_inner_radius >= self.top_ring_outer_radius:
            raise GeometryError(
                "top_ring_inner_radius_mm",
                to_mm(self.top_ring_inner_radius),
                "less than the top ring's outer radius",
            )
        if not (self.top_ring_inner_radius < self.strut_top_radius < self.top_ring_outer_radius):
            raise GeometryError(
                "strut_top_radius_mm", to_mm(self.strut_top_radius), "within the top ring"
            )
        if not (self.ring_inner_radius < self.strut_base_radius < self.ring_outer_radius):
            raise GeometryError(
                "strut_base_radius_mm", to_mm(self.strut_base_radius), "within the support ring"
            )
        if self.strut_base_half_angle >= math.radians(60) or (
            abs(self.strut_base_half_angle - self.strut_top_half_angle) < math.radians(1)
        ):
            raise GeometryError(
                "strut_base_half_angle_deg",
                math.degrees(self.strut_base_half_angle),
                "below 60 deg and different from strut_top_half_angle_deg by at least 1 deg",
            )
        if (
            self.detector_plate_radius
            <= self.detector_leg_radius + 0.5 * self.detector_leg_thickness
        ):
            raise GeometryError(
                "detector_plate_radius_mm",
                to_mm(self.detector_plate_radius),
                "larger than the detector legs' radius",
            )


def default_masses(design: TelescopeDesign) -> tuple[NonStructuralMass, ...]:
    """The default non-structural mass budget.

    The detector with its front-end electronics (a box 25 mm below the detector plate),
    the main electronics box under the main plate, and the thermal hardware and harness
    (heaters, multi-layer insulation, cables) along the support ring, modelled by its mass
    and the inertia of a thin ring at the ring's outer radius. The three masses are the
    design's ``detector_electronics_mass``, ``electronics_box_mass`` and
    ``thermal_hardware_mass``, kg.
    """
    z_det = design.focal_plane_z - design.detector_plate_thickness - 0.025
    z_box = design.main_plate_bottom_z - 0.015
    m_th = design.thermal_hardware_mass
    r_th = design.ring_outer_radius
    return (
        NonStructuralMass(
            "detector_electronics",
            design.detector_electronics_mass,
            "detector_back",
            (0.0, 0.0, z_det),
        ),
        NonStructuralMass(
            "electronics_box", design.electronics_box_mass, "main_plate_back", (0.0, 0.0, z_box)
        ),
        NonStructuralMass(
            "thermal_hardware",
            m_th,
            "support_ring_outer",
            (0.0, 0.0, 0.5 * design.ring_height),
            (0.5 * m_th * r_th**2, 0.5 * m_th * r_th**2, m_th * r_th**2),
        ),
    )


def default_design() -> TelescopeDesign:
    """The parametric telescope, :class:`TelescopeDesign`'s own values (about 14.3 kg).

    It is the design of :func:`~hexiso.telescope.model.build_telescope` called without
    one. Design files, ``hexiso telescope`` and the study start from
    ``telescope_variant(DEFAULT_VARIANT)`` instead (the ``note`` variant).
    """
    return TelescopeDesign()


#: The built-in telescopes, by name: the fields (SI) that differ from
#: :class:`TelescopeDesign`'s values. ``parametric``: those values (the first support-frame
#: mode, interface clamped, at 191 Hz at the 45 mm mesh). ``note``: the same telescope
#: updated to the note's support-frame mode, 285 Hz, keeping the reference payload's mass
#: properties: stiffer, wider-spread frame struts and a lighter top ring, the lumped
#: masses and the primary and main plate re-balanced. It is the fit of
#: ``examples/tuning/note.toml`` (``hexiso telescope --tune``; docs/telescope.md, "Model
#: updating"), rounded to 0.1 mm, 0.1 deg and 0.01 kg.
VARIANTS: dict[str, dict[str, float]] = {
    "parametric": {},
    "note": {
        "strut_base_half_angle": math.radians(51.5),
        "strut_top_half_angle": math.radians(6.4),
        "vane_thickness": 0.0095,
        "top_ring_height": 0.0128,
        "m2_thickness": 0.0084,
        "detector_leg_thickness": 0.0147,
        "m1_thickness": 0.0225,
        "electronics_box_mass": 1.99,
        "detector_electronics_mass": 0.16,
        "thermal_hardware_mass": 0.37,
    },
}

#: The variant of a design file without ``[telescope] variant`` (and of the study).
DEFAULT_VARIANT = "note"


def telescope_variant(name: str = DEFAULT_VARIANT) -> TelescopeDesign:
    """A built-in telescope by name (one of :data:`VARIANTS`).

    Raises
    ------
    InputError
        For an unknown name.
    """
    if name not in VARIANTS:
        raise InputError("telescope.variant", name, "one of " + ", ".join(VARIANTS))
    return TelescopeDesign(**VARIANTS[name], variant=name)  # type: ignore[arg-type]


def numeric_fields() -> tuple[str, ...]:
    """The names of the design's numeric (float) fields, in declaration order."""
    return tuple(f.name for f in fields(TelescopeDesign) if f.type in ("float", float))


def file_key(name: str) -> str:
    """The design-file key of a numeric field: ``_deg`` for angles, ``_kg`` for masses,
    ``_mm`` for lengths (``strut_width`` -> ``strut_width_mm``)."""
    if name.endswith("_angle"):
        return name + "_deg"
    if name.endswith("_mass"):
        return name + "_kg"
    return name + "_mm"


def file_unit_factor(name: str) -> float:
    """SI value per design-file unit of a numeric field (m per mm, rad per deg, 1 for kg)."""
    if name.endswith("_angle"):
        return math.pi / 180.0
    if name.endswith("_mass"):
        return 1.0
    return 1e-3


def _in_file_unit(name: str, v: float) -> float:
    return round(v / file_unit_factor(name), 6)


def rotation_z(angle: float) -> np.ndarray:
    """Rotation matrix about z by ``angle`` rad, (3, 3)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
