"""The targets file of model updating (``hexiso telescope --tune FILE``), and its output.

A TOML file with a ``[tune]`` section and, optionally, the ``[telescope]`` section of the
base design (as in a design file; :mod:`hexiso.io.telescope`). Units as in design files:
lengths in mm, angles in degrees, masses in kg, inertia in kg m^2, frequencies in Hz::

    [telescope]                  # optional: the design the fit starts from
    variant = "parametric"

    [tune]
    mesh_size_mm = 45            # optional (default 100)
    diff_step = 0.02             # optional: Jacobian step, share of each range
    max_iterations = 40          # optional: residual evaluations of the solver

    [tune.parameters]            # [telescope] key = [lower, upper], in its unit
    strut_width_mm = [12, 24]
    electronics_box_mass_kg = [0.5, 4.0]

    [tune.targets]               # {value, tolerance, relative = false}
    mass_kg = {value = 14.233, tolerance = 0.005, relative = true}
    com_height_mm = {value = 35.92, tolerance = 0.5}
    inertia_kgm2 = {value = [0.19728, 0.19728, 0.20323], tolerance = 0.01, relative = true}

    [[tune.modes]]               # a clamped-interface mode: the first one with
    part = "support_frame"       # its largest strain-energy share in this part
    direction = "lateral"        # and its largest effective mass in this direction group
    frequency_hz = 285.0         # (lateral, axial or torsion); or mode = N, the N-th mode
    tolerance = 0.01
    relative = true

``tolerance`` is in the value's unit, or a fraction of it with ``relative = true``; the
residual of each target is (model - value) / tolerance. Every error names the key
(``tune.targets.mass_kg.tolerance``), the value and what is accepted.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hexiso.errors import ConfigError, InputError
from hexiso.io.reader import SectionReader, check_number, load_toml
from hexiso.io.telescope import (
    MAX_MESH_SIZE_MM,
    design_from_mapping,
    design_to_mapping,
    parameter_value,
)
from hexiso.io.writers import dump_toml
from hexiso.telescope.design import TelescopeDesign
from hexiso.telescope.tuning import (
    DIFF_STEP,
    DIRECTIONS,
    TuningParameter,
    TuningTarget,
    tunable_keys,
)

__all__ = ["TARGET_KEYS", "TuneSpec", "load_tune_spec", "parse_tune_spec", "tuned_design_toml"]

#: The keys of ``[tune.targets]``: key -> (quantities, SI per file unit).
TARGET_KEYS: dict[str, tuple[tuple[str, ...], float]] = {
    "mass_kg": (("mass",), 1.0),
    "com_height_mm": (("com_height",), 1e-3),
    "center_of_mass_mm": (("com_x", "com_y", "com_z"), 1e-3),
    "inertia_kgm2": (("inertia_xx", "inertia_yy", "inertia_zz"), 1.0),
    "inertia_xx_kgm2": (("inertia_xx",), 1.0),
    "inertia_yy_kgm2": (("inertia_yy",), 1.0),
    "inertia_zz_kgm2": (("inertia_zz",), 1.0),
}
_TUNE_KEYS = ("mesh_size_mm", "diff_step", "max_iterations", "parameters", "targets", "modes")
_TARGET_SPEC = ("value", "tolerance", "relative")
_MODE_SPEC = ("part", "direction", "mode", "frequency_hz", "tolerance", "relative")
_SECTIONS = ("tune", "telescope")


@dataclass(frozen=True)
class TuneSpec:
    """A parsed targets file.

    Attributes
    ----------
    parameters : tuple of TuningParameter
    targets : tuple of TuningTarget
        SI values.
    mesh_size : float or None
        Element size of the fit, m (None: the tuner's default, 100 mm).
    diff_step : float
        Jacobian step, share of each parameter's range.
    max_iterations : int
        Residual evaluations of the solver.
    design : TelescopeDesign or None
        The file's ``[telescope]`` section (the base design), or None without one.
    """

    parameters: tuple[TuningParameter, ...]
    targets: tuple[TuningTarget, ...]
    mesh_size: float | None = None
    diff_step: float = DIFF_STEP
    max_iterations: int = 40
    design: TelescopeDesign | None = None


def _bool(name: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise ConfigError(name, value, "true or false")
    return value


def _parameters(r: SectionReader) -> tuple[TuningParameter, ...]:
    """``[tune.parameters]``: key = [lower, upper] in the key's unit."""
    table = r.raw("parameters")
    keys = tunable_keys()
    if not isinstance(table, dict) or not table:
        raise ConfigError(r.field("parameters"), table, "a table of key = [lower, upper]")
    out = []
    for key, bounds in table.items():
        name = f"tune.parameters.{key}"
        if key not in keys:
            raise ConfigError(name, bounds, "a numeric [telescope] key: " + ", ".join(keys))
        if not isinstance(bounds, list) or len(bounds) != 2:
            raise ConfigError(name, bounds, "[lower, upper], two numbers in the key's unit")
        for b in bounds:
            try:
                parameter_value(key, b)
            except InputError as exc:
                raise ConfigError(name, bounds, exc.accepted) from None
        lo, hi = float(bounds[0]), float(bounds[1])
        if not lo < hi:
            raise ConfigError(name, bounds, "[lower, upper] with lower < upper")
        out.append(TuningParameter(key, lo, hi))
    return tuple(out)


def _target(key: str, spec: Any) -> list[TuningTarget]:
    """One ``[tune.targets]`` entry: one target per component."""
    name = f"tune.targets.{key}"
    if key not in TARGET_KEYS:
        raise ConfigError(name, spec, "a known target: " + ", ".join(TARGET_KEYS))
    quantities, factor = TARGET_KEYS[key]
    if not isinstance(spec, dict):
        raise ConfigError(name, spec, "a table {value, tolerance, relative}")
    r = SectionReader(name, spec, _TARGET_SPEC)
    relative = _bool(r.field("relative"), r.raw("relative", False))
    tol = r.number("tolerance", minimum=0.0, strict=True)
    raw = r.raw("value")
    values = raw if len(quantities) > 1 else [raw]
    if not isinstance(values, list) or len(values) != len(quantities):
        raise ConfigError(r.field("value"), raw, f"{len(quantities)} numbers")
    out = []
    for q, v in zip(quantities, values, strict=True):
        x = check_number(r.field("value"), v)
        if relative and x == 0:
            raise ConfigError(r.field("relative"), True, "false for a target with a value of 0")
        out.append(TuningTarget(q, x * factor, tol if relative else tol * factor, relative))
    return out


def _mode(i: int, spec: Any) -> TuningTarget:
    """One ``[[tune.modes]]`` entry."""
    name = f"tune.modes[{i}]"
    r = SectionReader(name, spec, _MODE_SPEC)
    if (r.has("part") or r.has("direction")) == r.has("mode"):
        raise ConfigError(
            name, spec, "either part and/or direction (the mode's shape) or mode (its number)"
        )
    part = r.string("part") if r.has("part") else None
    direction = r.string("direction", choices=tuple(DIRECTIONS)) if r.has("direction") else None
    mode = r.integer("mode", minimum=1) if r.has("mode") else None
    f = r.number("frequency_hz", minimum=0.0, maximum=1e5, strict=True, unit="Hz")
    tol = r.number("tolerance", minimum=0.0, strict=True)
    relative = _bool(r.field("relative"), r.raw("relative", False))
    try:
        return TuningTarget(
            "frequency", f, tol, relative, part=part, mode=mode, direction=direction
        )
    except InputError as exc:
        field = "part" if part is not None else "mode"
        raise ConfigError(r.field(field), part or mode, exc.accepted) from None


def parse_tune_spec(doc: dict[str, Any]) -> TuneSpec:
    """A :class:`TuneSpec` from a parsed targets file (``[tune]``, ``[telescope]``).

    Raises
    ------
    ConfigError
        Naming the key, its value and what is accepted.
    """
    for key, value in doc.items():
        if key not in _SECTIONS:
            raise ConfigError(key, value, "a section of a targets file: [tune] or [telescope]")
    if "tune" not in doc:
        raise ConfigError("tune", "missing", "a [tune] section")
    r = SectionReader("tune", doc["tune"], _TUNE_KEYS)
    kw: dict[str, Any] = {}
    if r.has("mesh_size_mm"):
        mm = r.number("mesh_size_mm", minimum=0.0, maximum=MAX_MESH_SIZE_MM, strict=True)
        kw["mesh_size"] = mm * 1e-3
    if r.has("diff_step"):
        kw["diff_step"] = r.number("diff_step", minimum=0.0, maximum=0.5, strict=True)
    if r.has("max_iterations"):
        kw["max_iterations"] = r.integer("max_iterations", minimum=1, maximum=1000)
    targets: list[TuningTarget] = []
    table = r.raw("targets", {})
    if not isinstance(table, dict):
        raise ConfigError(r.field("targets"), table, "a table of targets")
    for key, spec in table.items():
        targets += _target(key, spec)
    modes = r.raw("modes", [])
    if not isinstance(modes, list) or not all(isinstance(m, dict) for m in modes):
        raise ConfigError(r.field("modes"), modes, "an array of tables ([[tune.modes]])")
    targets += [_mode(i + 1, m) for i, m in enumerate(modes)]
    if not targets:
        raise ConfigError("tune.targets", table, "at least one target or [[tune.modes]]")
    design = design_from_mapping(doc["telescope"]) if "telescope" in doc else None
    return TuneSpec(_parameters(r), tuple(targets), design=design, **kw)


def load_tune_spec(path: str | os.PathLike[str]) -> TuneSpec:
    """Read and validate a targets file (see the module's docstring).

    Raises
    ------
    ConfigError
        If the file cannot be read or parsed, or a key is wrong (named as ``tune.KEY``).
    """
    return parse_tune_spec(load_toml(Path(path)))


def tuned_design_toml(design: TelescopeDesign, header: str = "") -> str:
    """The ``[telescope]`` section of a design as TOML text (its variant and changes)."""
    return dump_toml({"telescope": design_to_mapping(design)}, header)
