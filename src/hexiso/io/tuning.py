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
from hexiso.io.reader import FREQUENCY_RANGE_HZ, SectionReader, check_number, load_toml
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
    MAX_TUNING_MODES,
    TuningParameter,
    TuningTarget,
    tunable_keys,
)

__all__ = [
    "RELATIVE_TOLERANCE_RANGE",
    "TARGET_BOUNDS",
    "TARGET_KEYS",
    "TuneSpec",
    "load_tune_spec",
    "parse_tune_spec",
    "tuned_design_toml",
]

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
#: Bounds of a target's value and of its absolute tolerance, per kind of target, in the
#: file's unit: (lowest value, highest value, smallest tolerance, unit, why). The largest
#: tolerance is the largest value's magnitude (a wider one accepts every model). The
#: smallest is the finest value a design file states in that unit (1 mg, 1 nm, 1 g at
#: 1 mm, 1 uHz), far below what the FE model resolves.
TARGET_BOUNDS: dict[str, tuple[float, float, float, str, str]] = {
    "mass": (1e-3, 1e3, 1e-6, "kg", "from 1 g to 1000 kg, the [telescope] mass keys' bound"),
    "length": (
        -1e4,
        1e4,
        1e-6,
        "mm",
        "within +-10000 mm: the CoM lies within the telescope, whose [telescope] lengths "
        "are at most 10 m",
    ),
    "inertia": (
        1e-9,
        1e5,
        1e-9,
        "kg m^2",
        "from 1e-9 to 1e5 kg m^2: 1 g at 1 mm to 1000 kg at 10 m radius of gyration",
    ),
    "frequency": (*FREQUENCY_RANGE_HZ, 1e-6, "Hz", "from 1 uHz to 100 kHz, as every band"),
}
#: A relative tolerance: from 1e-6 of the value (finer than the FE model resolves: a mesh
#: change moves its mass properties by about 1e-4) to 1, the whole value.
RELATIVE_TOLERANCE_RANGE = (1e-6, 1.0)
_WHY_RELATIVE = "a fraction of the value, from 1e-6 (finer than the FE model resolves) to 1"
#: The quantities two target keys may both fix (the CoM height is its z).
_SAME_QUANTITY = {"com_height": "com_z"}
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


def _kind(key: str) -> str:
    """The kind of a target key (:data:`TARGET_BOUNDS`)."""
    if key.endswith("_kgm2"):
        return "inertia"
    return "length" if key.endswith("_mm") else "mass"


def _tolerance(r: SectionReader, kind: str, relative: bool) -> float:
    """A target's tolerance within its bounds (relative: a fraction of the value)."""
    if relative:
        lo, hi = RELATIVE_TOLERANCE_RANGE
        return r.number("tolerance", minimum=lo, maximum=hi, why=_WHY_RELATIVE)
    vlo, vhi, floor, unit, _ = TARGET_BOUNDS[kind]
    return r.number(
        "tolerance",
        minimum=floor,
        maximum=max(abs(vlo), abs(vhi)),
        unit=unit,
        why="from the finest value a design file states to the largest value accepted",
    )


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
    kind = _kind(key)
    tol = _tolerance(r, kind, relative)
    lo, hi, _, unit, why = TARGET_BOUNDS[kind]
    raw = r.raw("value")
    values = raw if len(quantities) > 1 else [raw]
    if not isinstance(values, list) or len(values) != len(quantities):
        raise ConfigError(r.field("value"), raw, f"{len(quantities)} numbers")
    out = []
    for q, v in zip(quantities, values, strict=True):
        x = check_number(r.field("value"), v, minimum=lo, maximum=hi, unit=unit, why=why)
        if relative and x == 0:
            raise ConfigError(r.field("relative"), True, "false for a target with a value of 0")
        out.append(TuningTarget(q, x * factor, tol if relative else tol * factor, relative))
    return out


def _check_targets(targets: list[tuple[str, TuningTarget]]) -> None:
    """Each quantity and each mode fixed once; three inertia targets of a body.

    ``targets`` holds each target with the key that gave it.
    """
    fixed: dict[object, str] = {}
    for key, t in targets:
        q: object = _SAME_QUANTITY.get(t.quantity, t.quantity)
        shown: object = t.quantity
        if q == "frequency":
            q = (t.part, t.direction, t.mode)
            given = {"part": t.part, "direction": t.direction, "mode": t.mode}
            shown = {n: v for n, v in given.items() if v is not None}
        if q in fixed:
            raise ConfigError(
                key, shown, f"a target no other one fixes ({fixed[q]} fixes the same)"
            )
        fixed[q] = key
    inertia = {t.quantity: (t.value, key) for key, t in targets if t.quantity.startswith("inertia")}
    if len(inertia) == 3:
        for axis, (value, key) in inertia.items():
            others = sum(v for a, (v, _) in inertia.items() if a != axis)
            if value > others * (1 + 1e-12):
                raise ConfigError(
                    key,
                    value,
                    f"at most the sum of the other two ({others:g} kg m^2): the moments of "
                    "inertia of a body about three orthogonal axes",
                )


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
    mode = None
    if r.has("mode"):
        why = "the clamped modes a fit searches"
        mode = r.integer("mode", minimum=1, maximum=MAX_TUNING_MODES, why=why)
    lo, hi, _, unit, why = TARGET_BOUNDS["frequency"]
    f = r.number("frequency_hz", minimum=lo, maximum=hi, unit=unit, why=why)
    relative = _bool(r.field("relative"), r.raw("relative", False))
    tol = _tolerance(r, "frequency", relative)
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
        mm = r.number(
            "mesh_size_mm",
            minimum=0.0,
            maximum=MAX_MESH_SIZE_MM,
            strict=True,
            unit="mm",
            why="at most 1000 mm: the telescope is 0.4 m across",
        )
        kw["mesh_size"] = mm * 1e-3
    if r.has("diff_step"):
        why = "a share of each parameter's range: a step of at most half of it stays inside"
        kw["diff_step"] = r.number("diff_step", minimum=0.0, maximum=0.5, strict=True, why=why)
    if r.has("max_iterations"):
        why = "each evaluation builds an FE model: 1000 is hours of work"
        kw["max_iterations"] = r.integer("max_iterations", minimum=1, maximum=1000, why=why)
    targets: list[tuple[str, TuningTarget]] = []
    table = r.raw("targets", {})
    if not isinstance(table, dict):
        raise ConfigError(r.field("targets"), table, "a table of targets")
    for key, spec in table.items():
        targets += [(f"tune.targets.{key}", t) for t in _target(key, spec)]
    modes = r.raw("modes", [])
    if not isinstance(modes, list) or not all(isinstance(m, dict) for m in modes):
        raise ConfigError(r.field("modes"), modes, "an array of tables ([[tune.modes]])")
    targets += [(f"tune.modes[{i + 1}]", _mode(i + 1, m)) for i, m in enumerate(modes)]
    if not targets:
        raise ConfigError("tune.targets", table, "at least one target or [[tune.modes]]")
    _check_targets(targets)
    design = design_from_mapping(doc["telescope"]) if "telescope" in doc else None
    return TuneSpec(_parameters(r), tuple(t for _, t in targets), design=design, **kw)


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
