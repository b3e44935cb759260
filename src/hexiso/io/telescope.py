"""The ``[telescope]`` section of a design file (TOML).

Lengths in mm (keys ending in ``_mm``), angles in degrees (``_deg``), masses in kg
(``_kg``). Every key is optional; unknown keys are errors. ``variant`` names the built-in
telescope the other keys change (:data:`~hexiso.telescope.design.VARIANTS`; default
:data:`~hexiso.telescope.design.DEFAULT_VARIANT`, ``"note"``). Example::

    [telescope]
    variant = "parametric"
    mesh_size_mm = 40
    separation_mm = 250
    strut_width_mm = 14

    [telescope.materials]
    support_frame = "ti6al4v"

    [telescope.masses.electronics_box]
    mass_kg = 2.0
    face = "main_plate_back"
    center_mm = [0, 0, -10]
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

from hexiso.errors import ConfigError
from hexiso.io.reader import check_number
from hexiso.telescope.design import (
    DEFAULT_VARIANT,
    VARIANTS,
    NonStructuralMass,
    TelescopeDesign,
    file_key,
    file_unit_factor,
    numeric_fields,
    telescope_variant,
)
from hexiso.telescope.materials import Material

__all__ = [
    "MAX_MESH_SIZE_MM",
    "PRESCRIPTION_KEYS",
    "design_from_mapping",
    "design_keys",
    "design_to_mapping",
    "parameter_value",
]

#: Largest element size, mm: the telescope is about 0.4 m across, so a coarser size
#: gives the same (coarsest) mesh; the bound also keeps the mesher's arithmetic finite.
MAX_MESH_SIZE_MM = 1000.0
#: Largest telescope dimension or coordinate, mm: 10 m, beyond any telescope a hexapod
#: carries (the default one is 0.4 m across).
_MAX_LENGTH_MM = 10_000.0
#: Lumped masses are mounted on the telescope: centres within 2 m of its origin, mm.
_MAX_CENTER_MM = 2000.0
#: Bounds of the keys without a unit suffix and of the custom materials.
_BOUNDS: dict[str, tuple[float, float, bool, str]] = {
    "magnification": (0.0, 1e3, True, "at most 1000"),
    "mass_kg": (0.0, 1e3, False, "at most 1000 kg, beyond any telescope payload"),
    "inertia_kgm2": (0.0, 1e3, False, "at most 1000 kg m^2"),
    "E_gpa": (0.0, 2000.0, True, "at most 2000 GPa, twice diamond's"),
    "nu": (-1.0, 0.5, False, "the isotropic range -1 to 0.5"),
    "rho_kgm3": (0.0, 25_000.0, True, "at most 25,000 kg/m^3, above osmium"),
}

#: The prescription's keys and their :class:`CassegrainPrescription` fields.
PRESCRIPTION_KEYS = {
    "primary_diameter_mm": "primary_diameter",
    "primary_hole_diameter_mm": "primary_hole_diameter",
    "primary_focal_length_mm": "primary_focal_length",
    "magnification": "magnification",
    "separation_mm": "separation",
    "field_half_angle_deg": "field_half_angle",
}


def design_keys() -> dict[str, str]:
    """The numeric ``[telescope]`` keys of :class:`TelescopeDesign`: key -> field name."""
    return {file_key(name): name for name in numeric_fields()}


def parameter_value(key: str, value: Any) -> float:
    """A ``[telescope]`` number checked against its key's bounds, in SI (m, rad, kg).

    ``key`` is a key of :func:`design_keys` or :data:`PRESCRIPTION_KEYS`; the error names
    ``telescope.<key>``.
    """
    return _convert(key, value)


def _number(key: str, value: Any) -> float:
    """A finite number within the bounds of its key (the last dotted part of ``key``)."""
    leaf = key.rsplit(".", 1)[-1]
    name = f"telescope.{key}"
    if leaf == "mesh_size_mm":
        return check_number(
            name,
            value,
            minimum=0.0,
            maximum=MAX_MESH_SIZE_MM,
            strict=True,
            unit="mm",
            why="at most 1000 mm: the telescope is 0.4 m across",
        )
    if leaf.endswith("_mm"):
        lim = _MAX_CENTER_MM if leaf == "center_mm" else _MAX_LENGTH_MM
        return check_number(
            name, value, minimum=-lim, maximum=lim, unit="mm", why=f"within +-{lim:g} mm"
        )
    if leaf.endswith("_deg"):
        return check_number(name, value, minimum=-90.0, maximum=90.0, unit="deg")
    if leaf.endswith("_mass_kg"):
        leaf = "mass_kg"
    if leaf in _BOUNDS:
        lo, hi, strict, why = _BOUNDS[leaf]
        return check_number(name, value, minimum=lo, maximum=hi, strict=strict, why=why)
    return check_number(name, value)


def _convert(key: str, value: Any) -> float:
    v = _number(key, value)
    if key.endswith("_mm"):
        return v * 1e-3
    if key.endswith("_deg"):
        return math.radians(v)
    return v


_TABLES = ("materials", "custom_materials", "masses")


def design_from_mapping(section: dict[str, Any]) -> TelescopeDesign:
    """Build a :class:`TelescopeDesign` from the contents of a ``[telescope]`` table.

    ``variant`` (a name of :data:`~hexiso.telescope.design.VARIANTS`, default
    :data:`~hexiso.telescope.design.DEFAULT_VARIANT`) is the design the other keys change.

    Raises
    ------
    ConfigError
        For an unknown key or a value of the wrong type, or lumped masses given both as
        ``*_mass_kg`` keys and a ``[telescope.masses]`` table.
    GeometryError, InputError
        For a geometry that cannot be built or an unknown material.
    """
    if not isinstance(section, dict):
        raise ConfigError("telescope", section, "a table")
    dkeys = design_keys()
    pres: dict[str, float] = {}
    kwargs: dict[str, Any] = {}
    for key, value in section.items():
        if key == "variant":
            if not isinstance(value, str) or value not in VARIANTS:
                raise ConfigError("telescope.variant", value, "one of " + ", ".join(VARIANTS))
        elif key in PRESCRIPTION_KEYS:
            pres[PRESCRIPTION_KEYS[key]] = _convert(key, value)
        elif key in dkeys:
            kwargs[dkeys[key]] = _convert(key, value)
        elif key == "materials":
            kwargs["materials"] = _materials(value)
        elif key == "custom_materials":
            kwargs["custom_materials"] = _custom_materials(value)
        elif key == "masses":
            kwargs["masses"] = _masses(value)
        else:
            accepted = sorted([*PRESCRIPTION_KEYS, *dkeys, "variant", *_TABLES])
            raise ConfigError(f"telescope.{key}", value, "a known key: " + ", ".join(accepted))
    lumped = sorted(k for k in section if k.endswith("_mass_kg"))
    if "masses" in kwargs and lumped:
        raise ConfigError(
            f"telescope.{lumped[0]}",
            section[lumped[0]],
            "no *_mass_kg key with a [telescope.masses] table (those keys set the default "
            "budget's masses, which the table replaces)",
        )
    base = telescope_variant(section.get("variant", DEFAULT_VARIANT))
    if "materials" in kwargs:
        kwargs["materials"] = {**base.materials, **kwargs["materials"]}
    return replace(base, prescription=replace(base.prescription, **pres), **kwargs)


def design_to_mapping(design: TelescopeDesign) -> dict[str, Any]:
    """The ``[telescope]`` table of a design: its variant and what differs from it.

    The inverse of :func:`design_from_mapping`: numbers in the file's units (mm, deg,
    kg), rounded to 1e-9 of them; the materials, custom materials and lumped masses that
    differ from the variant's.
    """
    base = telescope_variant(design.variant)
    out: dict[str, Any] = {"variant": design.variant}
    for key, name in PRESCRIPTION_KEYS.items():
        v, b = getattr(design.prescription, name), getattr(base.prescription, name)
        if v != b:
            out[key] = _in_file_unit(key, v)
    for key, name in design_keys().items():
        if getattr(design, name) != getattr(base, name):
            out[key] = round(getattr(design, name) / file_unit_factor(name), 9)
    mats = {p: m for p, m in design.materials.items() if base.materials.get(p) != m}
    if mats:
        out["materials"] = mats
    if design.custom_materials:
        out["custom_materials"] = {
            n: {"E_gpa": m.E * 1e-9, "nu": m.nu, "rho_kgm3": m.rho, "source": m.source}
            for n, m in design.custom_materials.items()
        }
    if design.masses is not None:
        out["masses"] = {
            m.name: {
                "mass_kg": m.mass,
                "face": m.face,
                "center_mm": [round(1e3 * c, 9) for c in m.center],
                "inertia_kgm2": list(m.inertia),
            }
            for m in design.masses
        }
    return out


def _in_file_unit(key: str, v: float) -> float:
    if key.endswith("_mm"):
        return round(v * 1e3, 9)
    if key.endswith("_deg"):
        return round(math.degrees(v), 9)
    return v


def _materials(value: Any) -> dict[str, str]:
    if not isinstance(value, dict):
        raise ConfigError("telescope.materials", value, "a table: part = material name")
    out = {}
    for part, name in value.items():
        if not isinstance(name, str):
            raise ConfigError(f"telescope.materials.{part}", name, "a material name")
        out[part] = name.lower()
    return out


def _custom_materials(value: Any) -> dict[str, Material]:
    if not isinstance(value, dict):
        raise ConfigError("telescope.custom_materials", value, "a table of materials")
    out = {}
    for name, spec in value.items():
        if (
            not isinstance(spec, dict)
            or set(spec) - {"E_gpa", "nu", "rho_kgm3", "source"}
            or (not {"E_gpa", "nu", "rho_kgm3"} <= set(spec))
        ):
            raise ConfigError(
                f"telescope.custom_materials.{name}",
                spec,
                "a table with E_gpa, nu, rho_kgm3 (and optionally source)",
            )
        out[name.lower()] = Material(
            name.lower(),
            E=_number(f"custom_materials.{name}.E_gpa", spec["E_gpa"]) * 1e9,
            nu=_number(f"custom_materials.{name}.nu", spec["nu"]),
            rho=_number(f"custom_materials.{name}.rho_kgm3", spec["rho_kgm3"]),
            source=str(spec.get("source", "user")),
        )
    return out


def _masses(value: Any) -> tuple[NonStructuralMass, ...]:
    if not isinstance(value, dict):
        raise ConfigError("telescope.masses", value, "a table of lumped masses")
    out = []
    for name, spec in value.items():
        allowed = {"mass_kg", "face", "center_mm", "inertia_kgm2"}
        if (
            not isinstance(spec, dict)
            or set(spec) - allowed
            or not {"mass_kg", "face", "center_mm"} <= set(spec)
        ):
            raise ConfigError(
                f"telescope.masses.{name}",
                spec,
                "a table with mass_kg, face, center_mm (and inertia_kgm2)",
            )
        c = spec["center_mm"]
        if not isinstance(c, list) or len(c) != 3:
            raise ConfigError(f"telescope.masses.{name}.center_mm", c, "three numbers [x, y, z]")
        inertia = spec.get("inertia_kgm2", [0.0, 0.0, 0.0])
        if not isinstance(inertia, list) or len(inertia) != 3:
            raise ConfigError(
                f"telescope.masses.{name}.inertia_kgm2", inertia, "three numbers [Ixx, Iyy, Izz]"
            )
        out.append(
            NonStructuralMass(
                name,
                _number(f"masses.{name}.mass_kg", spec["mass_kg"]),
                str(spec["face"]),
                tuple(_convert(f"masses.{name}.center_mm", x) for x in c),  # type: ignore[arg-type]
                tuple(_number(f"masses.{name}.inertia_kgm2", x) for x in inertia),  # type: ignore[arg-type]
            )
        )
    return tuple(out)
