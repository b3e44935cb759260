"""The ``[study]`` section of a design file: the settings it gives, checked.

:func:`read_study_section` reads the section into a :class:`StudySection` (each setting
the file gives, None for the others); the study's own settings, with their defaults and
the command line's overrides, are :class:`hexiso.study.inputs.StudySettings`.
"""

from __future__ import annotations

from dataclasses import dataclass

from hexiso.errors import ConfigError
from hexiso.io.reader import FREQUENCY_RANGE_HZ, MAX_POINTS, SectionReader
from hexiso.io.telescope import MAX_MESH_SIZE_MM

__all__ = ["MAX_MAP_RESOLUTION", "STUDY_KEYS", "StudySection", "read_study_section"]

#: Largest design-map grid per axis: 1001^2 = 1e6 evaluations of kappa (one 6x6
#: eigenproblem each, 288 B per matrix), minutes of work and a few hundred MB.
MAX_MAP_RESOLUTION = 1001
_WHY_MAP = "at most 1001 per axis: 1e6 evaluations of kappa"
_WHY_POINTS = "at most 100,000: the response holds points x 6 x 6 complex values"


@dataclass(frozen=True)
class StudySection:
    """What a ``[study]`` section gives: each setting (see
    :class:`hexiso.study.inputs.StudySettings`, whose fields these are), or None when the
    file does not give it."""

    quick: bool | None = None
    mesh_size_mm: float | None = None
    frequency_points: int | None = None
    fmin_hz: float | None = None
    fmax_hz: float | None = None
    map_resolution: int | None = None
    strut_damping_ratio: float | None = None
    attenuation_hz: tuple[float, ...] | None = None
    telescope: bool | None = None
    telescope_modes: int | None = None
    jitter: bool | None = None
    vector_figures: bool | None = None


#: The keys of ``[study]``.
STUDY_KEYS = tuple(StudySection.__dataclass_fields__)


def read_study_section(r: SectionReader | None) -> StudySection:
    """Read ``[study]`` (None: nothing given); unknown keys raise.

    Raises
    ------
    ConfigError
        Naming the key (``study.map_resolution`` ...), its value and what is accepted.
    """
    if r is None:
        return StudySection()
    r = SectionReader(r.name, r.table, STUDY_KEYS)
    lo, hi = FREQUENCY_RANGE_HZ
    given = r.has
    section = StudySection(
        quick=r.boolean("quick") if given("quick") else None,
        mesh_size_mm=r.number(
            "mesh_size_mm", minimum=0.0, maximum=MAX_MESH_SIZE_MM, strict=True, unit="mm"
        )
        if given("mesh_size_mm")
        else None,
        frequency_points=r.integer(
            "frequency_points", minimum=10, maximum=MAX_POINTS, why=_WHY_POINTS
        )
        if given("frequency_points")
        else None,
        fmin_hz=r.number("fmin_hz", minimum=lo, maximum=hi, strict=True, unit="Hz")
        if given("fmin_hz")
        else None,
        fmax_hz=r.number("fmax_hz", minimum=lo, maximum=hi, strict=True, unit="Hz")
        if given("fmax_hz")
        else None,
        map_resolution=r.integer(
            "map_resolution", minimum=3, maximum=MAX_MAP_RESOLUTION, why=_WHY_MAP
        )
        if given("map_resolution")
        else None,
        strut_damping_ratio=r.number("strut_damping_ratio", minimum=0.0, maximum=2.0, strict=True)
        if given("strut_damping_ratio")
        else None,
        attenuation_hz=_attenuation_hz(r) if given("attenuation_hz") else None,
        telescope=r.boolean("telescope") if given("telescope") else None,
        telescope_modes=_telescope_modes(r) if given("telescope_modes") else None,
        jitter=r.boolean("jitter") if given("jitter") else None,
        vector_figures=r.boolean("vector_figures") if given("vector_figures") else None,
    )
    r.finish()
    return section


def _attenuation_hz(r: SectionReader) -> tuple[float, ...]:
    """``study.attenuation_hz``: a non-empty list of frequencies > 0, Hz."""
    raw = r.raw("attenuation_hz")
    ok = (
        isinstance(raw, list)
        and raw
        and all(isinstance(v, int | float) and not isinstance(v, bool) and v > 0 for v in raw)
    )
    if not ok:
        raise ConfigError(r.field("attenuation_hz"), raw, "a list of frequencies > 0, Hz")
    return tuple(float(v) for v in raw)


def _telescope_modes(r: SectionReader) -> int:
    """``study.telescope_modes``: an integer from 1 to 100."""
    n = r.integer("telescope_modes", minimum=1)
    if n > 100:
        raise ConfigError(r.field("telescope_modes"), n, "an integer <= 100")
    return int(n)
