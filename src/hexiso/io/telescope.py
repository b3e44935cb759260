"""The ``[telescope]`` section of a design file (TOML).

Lengths in mm (keys ending in ``_mm``), angles in degrees (``_deg``), masses in kg. Every
key is optional; unknown keys are errors. Example::

    [telescope]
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
import os
from dataclasses import fields
from typing import Any

from hexiso.errors import ConfigError
from hexiso.io.reader import check_number, load_toml
from hexiso.telescope.design import NonStructuralMass, TelescopeDesign
from hexiso.telescope.materials import Material
from hexiso.telescope.prescription import CassegrainPrescription

__all__ = ["MAX_MESH_SIZE_MM", "design_from_mapping", "load_design"]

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

_PRESCRIPTION_KEYS = {
    "primary_diameter_mm": "primary_diameter",
    "primary_hole_diameter_mm": "primary_hole_diameter",
    "primary_focal_length_mm": "primary_focal_length",
    "magnification": "magnification",
    "separation_mm": "separation",
    "field_half_angle_deg": "field_half_angle",
}


def _design_keys() -> dict[str, str]:
    keys: dict[str, str] = {}
    for f in fields(TelescopeDesign):
        if f.name in ("prescription", "materials", "custom_materials", "masses"):
            continue
        suffix = "_deg" if f.name.endswith("_angle") else "_mm"
        keys[f.name + suffix] = f.name
    return keys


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


def design_from_mapping(section: dict[str, Any]) -> TelescopeDesign:
    """Build a :class:`TelescopeDesign` from the contents of a ``[telescope]`` table.

    Raises
    ------
    ConfigError
        For an unknown key or a value of the wrong type.
    GeometryError, InputError
        For a geometry that cannot be built or an unknown material.
    """
    if not isinstance(section, dict):
        raise ConfigError("telescope", section, "a table")
    dkeys = _design_keys()
    pres: dict[str, float] = {}
    kwargs: dict[str, Any] = {}
    for key, value in section.items():
        if key in _PRESCRIPTION_KEYS:
            pres[_PRESCRIPTION_KEYS[key]] = _convert(key, value)
        elif key in dkeys:
            kwargs[dkeys[key]] = _convert(key, value)
        elif key == "materials":
            kwargs["materials"] = _materials(value)
        elif key == "custom_materials":
            kwargs["custom_materials"] = _custom_materials(value)
        elif key == "masses":
            kwargs["masses"] = _masses(value)
        else:
            accepted = sorted(
                [*_PRESCRIPTION_KEYS, *dkeys, "materials", "custom_materials", "masses"]
            )
            raise ConfigError(f"telescope.{key}", value, "a known key: " + ", ".join(accepted))
    base = TelescopeDesign()
    if "materials" in kwargs:
        mats = dict(base.materials)
        mats.update(kwargs["materials"])
        kwargs["materials"] = mats
    prescription = CassegrainPrescription(**pres)
    return TelescopeDesign(prescription=prescription, **kwargs)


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


def load_design(path: str | os.PathLike[str] | None) -> TelescopeDesign:
    """Read the ``[telescope]`` section of a TOML design file (default design if None).

    Parameters
    ----------
    path : path-like or None
        The design file; None gives :class:`~hexiso.telescope.design.TelescopeDesign`'s
        defaults.

    Returns
    -------
    TelescopeDesign

    Raises
    ------
    ConfigError
        If the file cannot be read or parsed, or a key is wrong.
    """
    if path is None:
        return TelescopeDesign()
    from hexiso.io.config import KNOWN_SECTIONS

    doc = load_toml(path)
    for key, value in doc.items():
        if key not in KNOWN_SECTIONS:
            raise ConfigError(key, value, "a known section: " + ", ".join(KNOWN_SECTIONS))
    return design_from_mapping(doc.get("telescope", {}))
