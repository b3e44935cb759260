"""The ``[bus]`` and ``[budget]`` sections, and the default disturbance of the study.

``[bus]``: the rigid spacecraft bus the isolator stands on, in {B} (origin O_B):

    [bus]
    mass = 300.0                       # kg
    center_of_mass = [0.0, 0.0, -0.5]  # m, from O_B
    inertia = [60.0, 60.0, 45.0]       # kg m^2 about the CoM (3 values or 3x3)
    mounting_point = 0.15              # m, optional: the hard mount's height (below)

``mounting_point`` (m, in {B}, :data:`MOUNTING_POINT_BOUNDS_M`) is the height of the
telescope's interface point O_P above O_B when the telescope is fixed to the bus
without isolator (the hard-mounted baseline); without it the baseline takes the base
plane of the design file's own isolator, else that of note Table 4 (docs/jitter.md).

``[budget]``: ``integration_time_s`` (0.1 s), ``speed_points`` (121); the requirement
is ``[jitter] requirement_arcsec``. ``[disturbance]``: the sources (docs/disturbances.md); without
it, :data:`DEFAULT_DISTURBANCE` on :data:`DEFAULT_BUS`. Every number is checked against its
physical bounds at reading (:data:`BUS_MASS_RANGE_KG`, :data:`BUS_INERTIA_RANGE_KGM2`,
:data:`BUDGET_BOUNDS`; the sources': :mod:`hexiso.io.sources`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hexiso.errors import ConfigError, InputError
from hexiso.io.config import MAX_INERTIA_KGM2, MAX_LENGTH_M
from hexiso.io.disturbance import parse_disturbances
from hexiso.io.reader import SectionReader, check_array, superelement_path
from hexiso.optics.budget import PSD_SOURCE_NAME, BudgetInputs, BudgetSettings
from hexiso.optics.budget_bus import FlexibleBus
from hexiso.response.bus import RigidBus

if TYPE_CHECKING:
    from hexiso.disturbance.base import Source
    from hexiso.optics.jitter import JitterSettings
    from hexiso.response.random import BasePSD

__all__ = [
    "BUDGET_BOUNDS",
    "BUS_INERTIA_RANGE_KGM2",
    "BUS_MASS_RANGE_KG",
    "DEFAULT_BUS",
    "DEFAULT_DISTURBANCE",
    "DEFAULT_SCENARIO_TEXT",
    "MOUNTING_POINT_BOUNDS_M",
    "read_budget_inputs",
    "read_budget_settings",
    "read_bus",
    "read_mounting_point",
    "read_sources",
]

#: The study's default bus: a rigid small-observatory bus of 300 kg whose CoM is 0.5 m
#: below the isolator's base point, radii of gyration about 0.45 m (lateral) and 0.39 m
#: (axial). An assumption stated in the report, not a published bus: replace it with
#: yours in ``[bus]``.
DEFAULT_BUS = {"mass": 300.0, "center_of_mass": [0.0, 0.0, -0.5], "inertia": [60.0, 60.0, 45.0]}

#: The study's default disturbance: four Ithaco E-wheels (the empirical tables of
#: Masterson, Miller & Grogan 2002, docs/disturbances.md) in the classic pyramid (spin
#: axes 35.26 deg above the bus x-y plane, i.e. arccos(1/sqrt 3) = 54.74 deg from z:
#: equal torque capability about the three axes), 0.3 m from the bus axis and 0.3 m
#: below O_B, every speed from 300 to 3000 rpm (the speed range is an assumption).
DEFAULT_DISTURBANCE: dict[str, Any] = {
    "pyramid": {"model": "ithaco-e", "cant_deg": 35.26, "radius": 0.3, "height": -0.3},
    "wheel_speed": {"rpm": [300.0, 3000.0]},
}

#: The default scenario in one sentence, for the report.
DEFAULT_SCENARIO_TEXT = (
    "four Ithaco E-wheels (Masterson, Miller & Grogan, J. Sound Vib. 249(3), 2002: radial "
    "and axial force and radial torque harmonics) in a pyramid (spin axes 54.74 deg from "
    "the bus z axis, 0.3 m from it, 0.3 m below the isolator's base), each at every speed "
    "from 300 to 3000 rpm, on a rigid 300 kg bus (CoM 0.5 m below the base, inertia 60, "
    "60, 45 kg m^2); the bus, the layout and the speed range are assumptions, not a "
    "published spacecraft"
)

_BUS_KEYS = ("mass", "center_of_mass", "inertia", "mounting_point")
#: ``[bus] mounting_point``, m: the hard-mounted telescope's interface from O_B (0) up to
#: MAX_LENGTH_M, with the reason.
MOUNTING_POINT_BOUNDS_M = (
    0.0,
    MAX_LENGTH_M,
    "from 0 (the interface at O_B) to 100 m, 20 times the largest launcher fairing radius",
)
_BUDGET_KEYS = ("integration_time_s", "speed_points")

#: The mass of a rigid bus, kg: from 1 kg (a CubeSat unit) to a thousand tonnes (more
#: than twice the International Space Station).
BUS_MASS_RANGE_KG = (1.0, 1e6)
#: The principal moments of a rigid bus about its CoM, kg m^2: from 1 kg at 1 cm radius
#: of gyration to 1000 t at 30 m (every entry within +-the upper bound, as a payload's).
BUS_INERTIA_RANGE_KGM2 = (1e-4, MAX_INERTIA_KGM2)
_WHY_BUS_INERTIA = "1 kg at 1 cm to 1000 t at 30 m radius of gyration"
#: The bounded numbers of ``[budget]``: (lowest, highest, unit, why). The integration
#: time spans the periods of :data:`hexiso.io.reader.FREQUENCY_RANGE_HZ` (10 us to about
#: 12 days); the tonal sweep solves every line at every speed.
BUDGET_BOUNDS: dict[str, tuple[float, float, str, str]] = {
    "integration_time_s": (1e-5, 1e6, "s", "the periods of 100 kHz to 1 uHz: 10 us to 12 days"),
    "speed_points": (2, 10_000, "", "every line is solved at every speed"),
}


def _scenario(
    sources: tuple[Source, ...], default: bool, bus: RigidBus | FlexibleBus, default_bus: bool
) -> str:
    """The disturbance in words (the default one with its assumptions), naming only the
    sections that gave sources."""
    psd = any(s.name == PSD_SOURCE_NAME for s in sources)
    if default and default_bus and not psd:
        return DEFAULT_SCENARIO_TEXT
    if default_bus:
        where = "the default rigid 300 kg bus (an assumption)"
    elif isinstance(bus, RigidBus):
        where = f"the [bus] of the design file ({bus.mass:g} kg, rigid)"
    else:
        where = "the [bus] of the design file (flexible)"
    own = ", ".join(s.name for s in sources if s.name != PSD_SOURCE_NAME)
    parts = [
        "the default four Ithaco E-wheels in a pyramid, 300 to 3000 rpm (an assumption)"
        if default
        else f"the sources {own} of the design file's [disturbance]"
    ]
    if psd:
        parts.append(f"the base-acceleration spectrum of its [psd] ({PSD_SOURCE_NAME!r})")
    if any(getattr(s, "independent_speeds", False) for s in sources):
        parts.append(
            "the wheels at independent speeds (the worst case: each wheel at its own worst "
            "speed, their line variances added)"
        )
    return f"{' and '.join(parts)}, on {where}"


def read_budget_inputs(
    sections: Mapping[str, Any],
    folder: Path,
    jitter_settings: JitterSettings,
    psd: BasePSD | None = None,
) -> BudgetInputs:
    """The ``[disturbance]``, ``[psd]``, ``[bus]`` and ``[budget]`` sections of a design
    file (the defaults where absent), checked before any work: a measured spectrum must
    cover the analysis band of ``jitter_settings`` (``fmin_hz`` to ``fmax_hz``). ``psd``:
    the ``[psd]`` section already read (a BasePSD), not read again."""
    sources, default = read_sources(sections, folder, psd)
    for s in sources:
        if hasattr(s, "require_covers"):
            s.require_covers(jitter_settings.fmin_hz, jitter_settings.fmax_hz)
    requirement_arcsec = jitter_settings.requirement_arcsec
    bus = read_bus(sections.get("bus"), folder)
    if isinstance(bus, FlexibleBus):
        _check_bus_points(bus, sources)
    settings = read_budget_settings(sections.get("budget"), requirement_arcsec)
    default_bus = "bus" not in sections
    scenario = _scenario(sources, default, bus, default_bus)
    return BudgetInputs(sources, default, bus, default_bus, settings, scenario)


def _check_bus_points(bus: FlexibleBus, sources: tuple[Source, ...]) -> None:
    """``[bus.points]``: a key per wrench source (and no other), each a point of the bus.

    Raises
    ------
    ConfigError
        Naming ``bus.points.<name>``.
    """
    wrench = [s.name for s in sources if s.kind == "wrench"]
    for name, at in bus.source_points.items():
        if name not in wrench:
            raise ConfigError(
                f"bus.points.{name}",
                at,
                "a key that names a wrench source: " + (", ".join(wrench) or "(none)"),
            )
    for name in wrench:
        given = bus.source_points.get(name)
        if given not in bus.bus.points:
            raise ConfigError(
                f"bus.points.{name}",
                "missing" if given is None else given,
                "the bus point the wrench source acts at: one of " + ", ".join(bus.bus.points),
            )


def _flexible_bus(r: SectionReader, folder: Path) -> FlexibleBus:
    """``[bus] superelement = "bus.h5"`` with ``[bus.points]``: a flexible bus."""
    from hexiso.io.superelement import read_reduced_model
    from hexiso.optics.budget_bus import FlexibleBus
    from hexiso.structure.bus import BusSuperelement

    raw = r.raw("superelement")
    path = superelement_path("bus.superelement", raw, folder)
    points = r.raw("points", {})
    if not isinstance(points, dict) or not all(isinstance(v, str) for v in points.values()):
        raise ConfigError("bus.points", points, "a table {source name = bus point name}")
    r.finish()
    model = read_reduced_model(path)
    if model.reference_points is None:
        raise ConfigError(
            "bus.superelement", raw, "a file with the coordinates of its points (reference_points)"
        )
    try:
        bus = BusSuperelement.from_reduced(model)
    except InputError as exc:
        raise ConfigError(f"bus.superelement ({exc.field})", exc.value, exc.accepted) from None
    coords = np.asarray(model.reference_points, float) - np.asarray(model.interface_point)
    return FlexibleBus(bus, coords, dict(points))


def read_bus(section: object, folder: Path | None = None) -> RigidBus | FlexibleBus:
    """The ``[bus]`` section (None: :data:`DEFAULT_BUS`): a rigid bus, or with
    ``superelement = "bus.h5"`` and ``[bus.points]`` (each wrench source's bus point) a
    flexible one (:class:`hexiso.optics.budget_bus.FlexibleBus`; docs/bus.md). The rigid
    bus's mass within :data:`BUS_MASS_RANGE_KG`, its CoM within +-MAX_LENGTH_M of O_B,
    its moments within :data:`BUS_INERTIA_RANGE_KGM2`.

    Raises
    ------
    ConfigError
        Naming the key, the value and what is accepted.
    """
    if isinstance(section, dict) and "superelement" in section:
        r = SectionReader("bus", section, ("superelement", "points", "mounting_point"))
        read_mounting_point(section)
        return _flexible_bus(r, Path.cwd() if folder is None else folder)
    r = SectionReader("bus", DEFAULT_BUS if section is None else section, _BUS_KEYS)
    lo, hi = BUS_MASS_RANGE_KG
    why = "a CubeSat unit to twice the International Space Station"
    mass = r.number("mass", minimum=lo, maximum=hi, unit="kg", why=why)
    com = check_array("bus.center_of_mass", r.raw("center_of_mass"), (3,), unit="m")
    if np.any(np.abs(com) > MAX_LENGTH_M):
        raise ConfigError(
            "bus.center_of_mass",
            r.raw("center_of_mass"),
            f"coordinates within +-{MAX_LENGTH_M:g} m of O_B (20 times the largest launcher "
            "fairing radius)",
        )
    inertia = _bus_inertia(r.raw("inertia"))
    read_mounting_point(section)
    r.finish()
    try:
        return RigidBus(mass, com, inertia)
    except InputError as exc:
        raise ConfigError(exc.field, exc.value, exc.accepted) from None


def read_mounting_point(section: object) -> float | None:
    """``[bus] mounting_point``: the height of the hard-mounted telescope's interface
    point O_P above O_B, m, within :data:`MOUNTING_POINT_BOUNDS_M` (None when the key or
    the section is absent).

    Raises
    ------
    ConfigError
        Naming ``bus.mounting_point``, the value and what is accepted.
    """
    if not isinstance(section, Mapping) or "mounting_point" not in section:
        return None
    r = SectionReader("bus", section)
    lo, hi, why = MOUNTING_POINT_BOUNDS_M
    return float(r.number("mounting_point", minimum=lo, maximum=hi, unit="m", why=why))


def _bus_inertia(raw: Any) -> np.ndarray:
    """``bus.inertia``: 3 principal moments or a 3x3 list within BUS_INERTIA_RANGE_KGM2."""
    shape = (3, 3) if isinstance(raw, list) and raw and isinstance(raw[0], list) else (3,)
    inertia = check_array("bus.inertia", raw, shape, unit="kg m^2")
    lo, hi = BUS_INERTIA_RANGE_KGM2
    diag = inertia if inertia.shape == (3,) else np.diag(inertia)
    if np.any(np.abs(inertia) > hi) or np.any(diag < lo):
        raise ConfigError(
            "bus.inertia",
            raw,
            f"moments from {lo:g} to {hi:g} kg m^2, entries within +-{hi:g} ({_WHY_BUS_INERTIA})",
        )
    return inertia


def read_budget_settings(section: object, requirement_arcsec: float) -> BudgetSettings:
    """The ``[budget]`` section (None: defaults); the requirement is ``[jitter]``'s."""
    r = SectionReader("budget", {} if section is None else section, _BUDGET_KEYS)
    d = BudgetSettings()
    req = requirement_arcsec
    lo, hi, unit, why = BUDGET_BOUNDS["integration_time_s"]
    tau = r.number(
        "integration_time_s", d.integration_time_s, minimum=lo, maximum=hi, unit=unit, why=why
    )
    nlo, nhi, _, why = BUDGET_BOUNDS["speed_points"]
    n = r.integer("speed_points", d.speed_points, minimum=int(nlo), maximum=int(nhi), why=why)
    r.finish()
    return BudgetSettings(req, tau, n)


def read_sources(
    sections: Mapping[str, Any], folder: Path, psd: BasePSD | None = None
) -> tuple[tuple[Source, ...], bool]:
    """The sources of a design file: its ``[disturbance]`` (else the default wheels) and
    its ``[psd]`` as a base-acceleration source (``psd``: that section already read).

    Returns
    -------
    sources : tuple
    default : bool
        Whether the default disturbance was used.
    """
    section = sections.get("disturbance")
    default = section is None
    taken = {PSD_SOURCE_NAME: "the [psd] section's source"} if "psd" in sections else {}
    mapping = DEFAULT_DISTURBANCE if default else section
    sources = list(parse_disturbances(mapping, folder, taken=taken))
    if "psd" in sections:
        from hexiso.disturbance import MeasuredSpectrum
        from hexiso.io.response import read_psd

        if psd is None:
            psd = read_psd(SectionReader("psd", sections["psd"]), folder)
        sources.append(
            MeasuredSpectrum.from_auto_spectra(
                PSD_SOURCE_NAME, psd.frequencies_hz, psd.values, (0.0, 0.0, 0.0)
            )
        )
    return tuple(sources), default
