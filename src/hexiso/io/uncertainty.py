"""Reading the ``[uncertainty]`` section of a design file.

::

    [uncertainty]
    samples = 20000
    seed = 1
    method = "sobol"                      # or "random"
    outputs = ["modes"]                   # and "los": the RMS line of sight (the
                                          # budget's with [disturbance]), "budget"
    [uncertainty.vary]
    "struts.stiffness" = { relative_sigma = 0.05, per_strut = true }
    "payload.mass" = { relative_sigma = 0.02 }
    "hexapod.payload_joints" = { sigma = 2e-4 }   # m, 3-D normal per joint
    [uncertainty.requirements]
    kappa = { max = 3.2 }

Each entry of ``vary`` names a key of the design file (its dotted name, one of
:data:`hexiso.uncertainty.spec.VARIABLE_KEYS`) and its deviation: ``distribution``
(``"normal"``, ``"uniform"``, ``"truncated-normal"``) with ``sigma`` or
``relative_sigma`` (normal, truncated normal: add ``truncate_sigmas``), or
``half_width`` or ``relative_half_width`` (uniform). Every error names the key.

Every key has bounds, with their reasons (docs/user-guide.md, "Errors and limits"): the
counts (:data:`MAX_SAMPLES`, :data:`MAX_CHUNK_SIZE`, :data:`MAX_LOS_POINTS`), the seed
(:data:`MAX_SEED`), the scheduler address
(:func:`hexiso.uncertainty.executor.check_scheduler_address`), the tolerances
(:data:`MAX_RELATIVE`, :data:`MAX_ABSOLUTE`; the draws of a mass, an inertia or a strut
stiffness are checked against the design before the run,
:mod:`hexiso.uncertainty.physical`) and the requirements (:data:`REQUIREMENT_BOUNDS`, on
the quantities of the outputs asked).
"""

from __future__ import annotations

import json
import re
from typing import Any

from hexiso.errors import ConfigError, InputError
from hexiso.io.reader import SectionReader, check_number
from hexiso.isolator.model import Design
from hexiso.uncertainty.executor import check_scheduler_address
from hexiso.uncertainty.spec import (
    DISTRIBUTIONS,
    METHODS,
    OUTPUTS,
    VARIABLE_KEYS,
    Distribution,
    Requirement,
    UncertaintySpec,
    Variation,
    requirement_quantities,
)

__all__ = [
    "MAX_ABSOLUTE",
    "MAX_CHUNK_SIZE",
    "MAX_LOS_POINTS",
    "MAX_RELATIVE",
    "MAX_SAMPLES",
    "MAX_SEED",
    "REQUIREMENT_BOUNDS",
    "UNCERTAINTY_KEYS",
    "VARY_KEYS",
    "read_uncertainty",
]

#: The keys of ``[uncertainty]``.
UNCERTAINTY_KEYS = (
    "samples",
    "seed",
    "method",
    "chunk_size",
    "outputs",
    "scheduler",
    "los_points",
    "correlations",
    "vary",
    "requirements",
)
#: The keys of one ``[uncertainty.vary]`` entry.
VARY_KEYS = (
    "distribution",
    "sigma",
    "relative_sigma",
    "half_width",
    "relative_half_width",
    "truncate_sigmas",
    "per_strut",
)
#: Largest sample count: 1e9 samples of ~20 columns fill ~160 GB of chunk files.
MAX_SAMPLES = 1_000_000_000
#: Largest seed: a TOML integer is a signed 64-bit integer (TOML 1.0), the range of --seed.
MAX_SEED = 2**63 - 1
#: Largest chunk: 2^20 samples of ~20 columns and the kernels' 6x6 matrices, about 1 GB.
MAX_CHUNK_SIZE = 1_048_576
#: Most line-of-sight frequencies: a block of 32 samples holds four (32, F, 6, 6) complex
#: arrays, 74 kB per frequency, 0.75 GB per worker at 10,000 (the grid is refined at the
#: nominal resonances: more points do not change the RMS).
MAX_LOS_POINTS = 10_000
#: Largest relative tolerance (relative_sigma, relative_half_width), and why.
MAX_RELATIVE = (1.0, "at most the nominal value itself")
#: Largest absolute tolerance (sigma, half_width) per unit of a key, and why.
MAX_ABSOLUTE: dict[str, tuple[float, str]] = {
    "m": (1.0, "a metre, far beyond any machining or assembly error of a hexapod"),
    "deg": (90.0, "half the 0-180 deg range of a pair angle"),
    "kg": (1e6, "the largest payload mass a design file accepts"),
    "kg m^2": (1e9, "the largest inertia entry a design file accepts"),
    "N/m": (1e10, "the largest strut stiffness a design file accepts"),
}
#: The bounds a requirement may set per quantity: (unit, lowest, highest, why).
REQUIREMENT_BOUNDS: dict[str, tuple[str, float, float, str]] = {
    **{
        f"f{i}_hz": ("Hz", 0.0, 1e5, "a frequency from 0 to 100 kHz, as every frequency")
        for i in range(1, 7)
    },
    "kappa": ("", 1.0, 1e6, "f6 / f1 is at least 1; the note's designs are below 10"),
    "h_minus_hstar_m": ("m", -100.0, 100.0, "a height within +-100 m, as the geometry"),
    "t_10hz_db": ("dB", -400.0, 400.0, "a transmissibility from 1e-20 to 1e20"),
    "t_100hz_db": ("dB", -400.0, 400.0, "a transmissibility from 1e-20 to 1e20"),
    "rms_los_arcsec": ("arcsec", 0.0, 3600.0, "at most a degree, as jitter.requirement_arcsec"),
    "worst_los_arcsec": ("arcsec", 0.0, 3600.0, "at most a degree, as jitter.requirement_arcsec"),
    "spread_los_arcsec": ("arcsec", 0.0, 3600.0, "at most a degree, as jitter.requirement_arcsec"),
}
#: A TOML bare key (others are shown quoted, as written in the file).
_BARE_KEY = re.compile(r"[A-Za-z0-9_-]+")
_SCALES = {
    "normal": ("sigma", "relative_sigma"),
    "truncated-normal": ("sigma", "relative_sigma"),
    "uniform": ("half_width", "relative_half_width"),
}


def _variation(key: str, value: Any, design: Design | None) -> Variation:
    name = f'uncertainty.vary."{key}"'
    if key not in VARIABLE_KEYS:
        raise ConfigError(name, value, "a key that can vary: " + ", ".join(sorted(VARIABLE_KEYS)))
    r = SectionReader(name, value, VARY_KEYS)
    kind = r.string("distribution", "normal", choices=DISTRIBUTIONS)
    absolute, relative = _SCALES[kind]
    present = [k for k in (absolute, relative) if r.has(k)]
    wrong = [
        k
        for k in ("sigma", "relative_sigma", "half_width", "relative_half_width")
        if r.has(k) and k not in (absolute, relative)
    ]
    if wrong:
        raise ConfigError(
            r.field(wrong[0]),
            r.table[wrong[0]],
            f"{absolute} or {relative} for a {kind} distribution",
        )
    if len(present) != 1:
        raise ConfigError(name, value, f"exactly one of {absolute} and {relative} (> 0)")
    info = VARIABLE_KEYS[key]
    top, why = MAX_RELATIVE if present[0] == relative else MAX_ABSOLUTE[info.unit]
    scale = r.number(
        present[0],
        minimum=0.0,
        maximum=top,
        strict=True,
        unit="" if present[0] == relative else info.unit,
        why=why,
    )
    truncate = float("inf")
    if kind == "truncated-normal":
        truncate = r.number(
            "truncate_sigmas",
            minimum=0.0,
            maximum=10.0,
            strict=True,
            why="the sampler's draws stop at 8.2 sigmas: a wider bound changes nothing",
        )
    elif r.has("truncate_sigmas"):
        raise ConfigError(
            r.field("truncate_sigmas"),
            r.table["truncate_sigmas"],
            'truncate_sigmas only with distribution = "truncated-normal"',
        )
    per_strut = r.boolean("per_strut", False)
    try:
        dist = Distribution(kind, scale, present[0] == relative, truncate)  # type: ignore[arg-type]
        v = Variation(key, dist, per_strut)
    except InputError as exc:
        raise ConfigError(name, value, exc.accepted) from None
    if design is not None:
        _check_form(name, value, v, design)
    return v


def _check_form(name: str, value: Any, v: Variation, design: Design) -> None:
    """Keys of the symmetric form need a symmetric [hexapod]."""
    info = VARIABLE_KEYS[v.key]
    if info.symmetric_only and design.hexapod.parameters is None:
        raise ConfigError(
            name,
            value,
            "a [hexapod] of the symmetric form (vary hexapod.payload_joints or "
            "hexapod.base_joints of a general one)",
        )


def _requirements(r: SectionReader, outputs: tuple[str, ...]) -> tuple[Requirement, ...]:
    """The bounds of ``[uncertainty.requirements]``, each on a quantity of ``outputs``
    (:func:`hexiso.uncertainty.spec.requirement_quantities`)."""
    known = requirement_quantities(outputs)
    out = []
    for q, value in r.table.items():
        if q not in known:
            raise ConfigError(
                r.field(q if _BARE_KEY.fullmatch(q) else json.dumps(q)),
                value,
                f"a quantity of outputs = {list(outputs)}: " + ", ".join(known),
            )
        unit, least, most, why = REQUIREMENT_BOUNDS[q]
        sub = SectionReader(r.field(q), value, ("max", "min"))
        kw: dict[str, Any] = {"minimum": least, "maximum": most, "unit": unit, "why": why}
        hi = sub.number("max", **kw) if sub.has("max") else None
        lo = sub.number("min", **kw) if sub.has("min") else None
        if hi is None and lo is None:
            raise ConfigError(r.field(q), value, "a table with max, min or both")
        if hi is not None and lo is not None and lo > hi:
            raise ConfigError(r.field(q), value, "min <= max")
        out.append(Requirement(q, hi, lo))
    return tuple(out)


def _correlations(r: SectionReader) -> tuple[tuple[str, str, float], ...]:
    raw = r.raw("correlations", [])
    accepted = 'a list of ["key", "key", coefficient] triples'
    if not isinstance(raw, list):
        raise ConfigError(r.field("correlations"), raw, accepted)
    out = []
    for item in raw:
        if not (
            isinstance(item, list) and len(item) == 3 and all(isinstance(x, str) for x in item[:2])
        ):
            raise ConfigError(r.field("correlations"), item, accepted)
        rho = check_number(r.field("correlations"), item[2], minimum=-1.0, maximum=1.0)
        out.append((item[0], item[1], rho))
    return tuple(out)


def read_uncertainty(r: SectionReader, design: Design | None = None) -> UncertaintySpec:
    """Read ``[uncertainty]`` (module docstring); unknown keys raise.

    Parameters
    ----------
    r : SectionReader
        The ``[uncertainty]`` reader.
    design : Design, optional
        The file's design, to check the keys against its form.

    Raises
    ------
    ConfigError
        Naming the key (``uncertainty.vary."payload.mass".relative_sigma`` ...).
    """
    r = SectionReader(r.name, r.table, UNCERTAINTY_KEYS)
    samples = r.integer(
        "samples",
        1000,
        minimum=2,
        maximum=MAX_SAMPLES,
        why="1e9 samples fill about 160 GB of chunk files",
    )
    seed = r.integer(
        "seed", 0, minimum=0, maximum=MAX_SEED, why="a signed 64-bit integer, as --seed"
    )
    method = r.string("method", "random", choices=METHODS)
    chunk = r.integer(
        "chunk_size", 4096, minimum=2, maximum=MAX_CHUNK_SIZE, why="a task of about 1 GB"
    )
    raw_out = r.raw("outputs", ["modes"])
    if not (isinstance(raw_out, list) and raw_out and all(o in OUTPUTS for o in raw_out)):
        raise ConfigError(r.field("outputs"), raw_out, "a list from " + ", ".join(OUTPUTS))
    outputs = tuple(dict.fromkeys(raw_out))
    scheduler = r.raw("scheduler", None, required=False)
    if scheduler is not None:
        try:
            check_scheduler_address(r.field("scheduler"), scheduler)
        except InputError as exc:
            raise ConfigError(exc.field, exc.value, exc.accepted) from None
    points = r.integer(
        "los_points",
        300,
        minimum=10,
        maximum=MAX_LOS_POINTS,
        why="0.75 GB per worker for a block of 32 samples at 10,000",
    )
    vary = r.table_of("vary")
    variations = tuple(_variation(k, v, design) for k, v in vary.table.items())
    reqs = _requirements(r.table_of("requirements"), outputs) if r.has("requirements") else ()
    try:
        spec = UncertaintySpec(
            variations,
            samples,
            seed,
            method,
            _correlations(r),
            chunk,
            outputs,
            reqs,
            scheduler,
            points,
        )
        from hexiso.uncertainty.sampling import correlation_matrix

        correlation_matrix(spec)
    except ConfigError:
        raise
    except InputError as exc:
        raise ConfigError(exc.field, exc.value, exc.accepted) from None
    return spec
