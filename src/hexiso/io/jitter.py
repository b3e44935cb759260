"""Reading the ``[jitter]`` section of a design file.

The entry point of the io stage for :class:`hexiso.optics.jitter.JitterSettings`: the
keys are read here, their values are checked by the dataclass.
"""

from __future__ import annotations

from typing import Any

from hexiso.errors import ConfigError
from hexiso.io.reader import MAX_POINTS, SectionReader, check_frequency_range
from hexiso.optics.jitter import JitterSettings
from hexiso.optics.loadcases import LOAD_CASE_NAMES

__all__ = ["JITTER_BOUNDS", "JITTER_KEYS", "read_jitter_settings"]

#: The bounded numbers of ``[jitter]``: (lowest, highest, lowest excluded, unit, why).
JITTER_BOUNDS: dict[str, tuple[float, float, bool, str, str]] = {
    "modal_damping": (0.0, 0.99, False, "", "a damping ratio below critical"),
    "translational_acceleration": (0.0, 1e3, True, "m/s^2", "at most 100 g"),
    "angular_acceleration": (0.0, 1e3, True, "rad/s^2", "at most 1000 rad/s^2"),
    "strut_damping_ratio": (0.0, 0.99, False, "", "a damping ratio below critical"),
    "requirement_arcsec": (0.0, 3600.0, True, "arcsec", "at most a degree"),
}

#: The keys of ``[jitter]``.
JITTER_KEYS = (
    "fmin_hz",
    "fmax_hz",
    "points",
    "modal_damping",
    "translational_acceleration",
    "angular_acceleration",
    "strut_damping_ratio",
    "fsm_bandwidth_hz",
    "requirement_arcsec",
    "cases",
)


def read_jitter_settings(r: SectionReader | None) -> JitterSettings:
    """Read ``[jitter]`` (None: the defaults); unknown keys raise.

    Parameters
    ----------
    r : SectionReader or None
        The ``[jitter]`` reader.

    Returns
    -------
    JitterSettings
        Frequencies in Hz, accelerations in m/s^2 and rad/s^2, requirement in arcsec.

    Raises
    ------
    ConfigError
        Naming the key (``jitter.fmin_hz`` ...).
    """
    d = JitterSettings()
    if r is None:
        return d
    r = SectionReader(r.name, r.table, JITTER_KEYS)
    fmin, fmax = check_frequency_range(r, d.fmin_hz, d.fmax_hz)
    # fsm_bandwidth_hz: a frequency > 0, or false for no FSM curve.
    fsm: Any = d.fsm_bandwidth_hz
    if r.has("fsm_bandwidth_hz"):
        fsm = r.raw("fsm_bandwidth_hz")
        if fsm is not False:
            fsm = r.number("fsm_bandwidth_hz", minimum=0.0, maximum=1e5, strict=True, unit="Hz")
    values = {
        key: r.number(key, getattr(d, key), minimum=lo, maximum=hi, strict=st, unit=u, why=w)
        for key, (lo, hi, st, u, w) in JITTER_BOUNDS.items()
    }
    out = JitterSettings(
        fmin_hz=fmin,
        fmax_hz=fmax,
        points=r.integer("points", d.points, minimum=2, maximum=MAX_POINTS, why=_WHY_POINTS),
        fsm_bandwidth_hz=None if fsm is False else fsm,
        cases=_cases(r, d.cases),
        **values,
    )
    r.finish()
    return out


_WHY_POINTS = "at most 100,000: the line of sight holds points x modes x cases values"


def _cases(r: SectionReader, default: tuple[str, ...]) -> tuple[str, ...]:
    """``jitter.cases``: a non-empty list of load-case names (tx ty tz rx ry rz)."""
    value = r.raw("cases", list(default))
    accepted = "a non-empty list of load cases from " + ", ".join(LOAD_CASE_NAMES)
    if not isinstance(value, list) or not value:
        raise ConfigError(r.field("cases"), value, accepted)
    for c in value:
        if c not in LOAD_CASE_NAMES:
            raise ConfigError(r.field("cases"), value, accepted)
    return tuple(value)
