"""Design problems read from design files: the ``[design]`` section and the presets.

:func:`problem_from_file` gives the problem of a design file (its ``[design]`` section or
one of the note's presets), :func:`parse_problem` reads a ``[design]`` section (see
``examples/custom_problem.toml`` and docs/optimization.md).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from hexiso.core.modal import DOF_NAMES
from hexiso.core.payload import RigidPayload
from hexiso.design.presets import design_preset, fixed_values
from hexiso.design.problem import (
    BAND_RULES,
    OBJECTIVE_GROUPS,
    PARAMETERS,
    UNITS,
    Band,
    Bound,
    DesignProblem,
)
from hexiso.errors import ConfigError, InputError
from hexiso.io.config import DesignFile
from hexiso.io.reader import FREQUENCY_RANGE_HZ, SectionReader

__all__ = ["DESIGN_KEYS", "MAX_SAMPLES", "parse_problem", "problem_from_file"]

#: The keys of ``[design]``.
DESIGN_KEYS = ("variables", "constraints", "objective", "band", "samples", "seed")
_CONSTRAINT_KEYS = (
    "decouple",
    "rotational_isotropy",
    "angle_sum_deg",
    "min_angle_difference_deg",
)
#: Largest magnitude of a variable's bounds, with its reason (as the design-file keys of
#: :mod:`hexiso.io.config` and :mod:`hexiso.io.struts`); the angles have their own range.
_VARIABLE_LIMITS: dict[str, tuple[float, str]] = {
    "payload_radius": (100.0, "100 m, 20 times the largest launcher fairing radius"),
    "base_radius": (100.0, "100 m, 20 times the largest launcher fairing radius"),
    "height": (100.0, "100 m, 20 times the largest launcher fairing radius"),
    "payload_offset": (100.0, "100 m, as the lengths of the geometry"),
    "stiffness": (1e10, "1e10 N/m, a rigid steel mount"),
}
#: Largest global sample size: the Sobol stage holds samples x 6 x 6 matrices (288 B
#: each, several at once) and solves one eigenproblem per sample; 2^20 stays below a
#: gigabyte and a few minutes.
MAX_SAMPLES = 2**20


def problem_from_file(
    design_file: DesignFile,
    section: SectionReader | None,
    problem: str | None = None,
    *,
    decouple: bool = False,
    override: bool = False,
) -> DesignProblem:
    """The design problem of a design file: a preset or its ``[design]`` section (the
    commands ask :meth:`hexiso.io.document.DesignDocument.problem`).

    Parameters
    ----------
    design_file : DesignFile
    section : SectionReader or None
        The file's ``[design]`` section.
    problem : {"note-ldi", "note-di", "file"} or None
        None: the ``[design]`` section when the file has one, else ``note-ldi``.
    decouple : bool
        Add h = h* (``note-ldi`` and file problems).
    override : bool
        A preset's own fixed values in place of the file's (``--override``; see
        :func:`hexiso.design.presets.preset`); refused for a ``[design]`` problem, which
        fixes only the file's values.

    Returns
    -------
    DesignProblem
    """
    if problem is None:
        problem = "file" if section is not None else "note-ldi"
    if problem != "file":
        return design_preset(design_file, problem, decouple=decouple, override=override)
    if override:
        raise InputError(
            "--override",
            True,
            "only with --problem note-ldi or note-di (a [design] section fixes the file's "
            "own values)",
        )
    fixed = fixed_values(design_file)
    if section is None:
        raise InputError("--problem", "file", "a design file with a [design] section")
    name = "design" if design_file.path is None else design_file.path.name
    p = parse_problem(section, design_file.payload, fixed, name=name)
    if decouple and not p.decouple:
        p = replace(p, decouple=True)
    return p


def parse_problem(
    section: SectionReader,
    payload: RigidPayload,
    fixed: Mapping[str, float],
    name: str = "design",
) -> DesignProblem:
    """A problem from a ``[design]`` section (see ``examples/custom_problem.toml``).

    Parameters
    ----------
    section : SectionReader
        The ``[design]`` section reader.
    payload : RigidPayload
    fixed : mapping
        The design file's parameter values (for the parameters not varied; units of
        :data:`~hexiso.design.problem.UNITS`).
    name : str
        A label.

    Returns
    -------
    DesignProblem
    """
    r = SectionReader(section.name, section.table, DESIGN_KEYS)
    bounds = _variables(r.table_of("variables"))
    decouple, rot, angle_sum, sep = False, False, None, 0.1
    if r.has("constraints"):
        c = r.table_of("constraints", known=_CONSTRAINT_KEYS)
        decouple = c.boolean("decouple", False)
        rot = c.boolean("rotational_isotropy", False)
        if c.has("angle_sum_deg"):
            angle_sum = c.number("angle_sum_deg", minimum=0.0, maximum=360.0, unit="deg")
        sep = c.number("min_angle_difference_deg", 0.1, minimum=0.0, maximum=180.0, unit="deg")
        c.finish()
    objective = _objective(r.raw("objective", "all"))
    band = _band(r.table_of("band")) if r.has("band") else None
    samples = r.integer(
        "samples",
        8192,
        minimum=16,
        maximum=MAX_SAMPLES,
        why="at most 2^20: one 6x6 eigenproblem and 288 B per sample",
    )
    seed = r.integer("seed", 0, minimum=0, maximum=2**63 - 1)
    r.finish()
    fx = {k: float(v) for k, v in fixed.items() if k in PARAMETERS}
    fx.setdefault("payload_offset", 0.0)
    # the files have no adapter key: payload_offset = 0 is hexiso's, the others the file's
    source = {k: "file" for k in fx}
    source["payload_offset"] = "default"
    return DesignProblem(
        name=name,
        payload=payload,
        bounds=bounds,
        fixed=fx,
        decouple=decouple or rot,
        rotational_isotropy=rot,
        angle_sum_deg=angle_sum,
        min_angle_difference_deg=sep,
        objective=tuple(dict.fromkeys(objective)),
        band=band,
        samples=samples,
        seed=seed,
        fixed_from=source,
    )


def _variables(var_r: SectionReader) -> tuple[Bound, ...]:
    """``[design.variables]``: each key a parameter, each value [lower, upper]."""
    bounds = []
    for key in list(var_r.table):
        raw = var_r.raw(key)
        if key not in PARAMETERS:
            raise ConfigError(var_r.field(key), raw, "a design parameter: " + ", ".join(PARAMETERS))
        if not isinstance(raw, list) or len(raw) != 2:
            raise ConfigError(
                var_r.field(key),
                raw,
                f"bounds [lower, upper], two numbers in {UNITS[key]}"
                + (" (empty)" if raw == [] else ""),
            )
        for x in raw:
            if isinstance(x, bool) or not isinstance(x, int | float):
                raise ConfigError(var_r.field(key), raw, f"two numbers in {UNITS[key]}")
            limit = _VARIABLE_LIMITS.get(key)
            if limit is not None and not abs(x) <= limit[0]:
                raise ConfigError(var_r.field(key), raw, f"bounds within +-{limit[1]}")
        bounds.append(Bound(key, float(raw[0]), float(raw[1])))
    var_r.finish()
    if not bounds:
        raise ConfigError("design.variables", {}, "at least one variable with its bounds")
    return tuple(bounds)


def _objective(obj_raw: object) -> tuple[str, ...]:
    """``design.objective``: a group name of OBJECTIVE_GROUPS or a list of DOF names."""
    if isinstance(obj_raw, str):
        if obj_raw not in OBJECTIVE_GROUPS:
            raise ConfigError(
                "design.objective",
                obj_raw,
                "one of "
                + ", ".join(OBJECTIVE_GROUPS)
                + " or a list of DOF names among "
                + ", ".join(DOF_NAMES),
            )
        return OBJECTIVE_GROUPS[obj_raw]
    if isinstance(obj_raw, list) and all(isinstance(x, str) for x in obj_raw):
        return tuple(obj_raw)
    raise ConfigError("design.objective", obj_raw, "a string or a list of DOF names")


def _band(br: SectionReader) -> Band:
    """``[design.band]``: f_lo, f_hi (Hz) and the stiffness rule."""
    br = SectionReader(br.name, br.table, ("f_lo", "f_hi", "rule"))
    lo, hi = FREQUENCY_RANGE_HZ
    kw: dict[str, Any] = {"minimum": lo, "maximum": hi, "strict": True, "unit": "Hz"}
    f_lo = br.number("f_lo", 1.0, **kw)
    f_hi = br.number("f_hi", 3.0, **kw)
    rule = br.string("rule", "lowest", choices=BAND_RULES)
    br.finish()
    return Band(f_lo, f_hi, rule)  # type: ignore[arg-type]
