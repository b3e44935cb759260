"""Reading the ``[jitter]`` section of a design file.

The entry point of the io stage for :class:`hexiso.optics.jitter.JitterSettings`: the
keys are read here, their values are checked by the dataclass.
"""

from __future__ import annotations

from typing import Any

from hexiso.io.config import SectionReader
from hexiso.optics.jitter import JitterSettings

__all__ = ["read_jitter_settings"]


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
    # fsm_bandwidth_hz: a frequency > 0, or false for no FSM curve.
    fsm: Any = d.fsm_bandwidth_hz
    if r.has("fsm_bandwidth_hz"):
        fsm = r.raw("fsm_bandwidth_hz")
        if fsm is not False:
            fsm = r.number("fsm_bandwidth_hz", minimum=0.0, strict=True, unit="Hz")
    out = JitterSettings(
        fmin_hz=r.number("fmin_hz", d.fmin_hz, minimum=0.0, strict=True, unit="Hz"),
        fmax_hz=r.number("fmax_hz", d.fmax_hz, minimum=0.0, strict=True, unit="Hz"),
        points=r.integer("points", d.points, minimum=2),
        modal_damping=r.number("modal_damping", d.modal_damping, minimum=0.0, maximum=0.99),
        translational_acceleration=r.number(
            "translational_acceleration",
            d.translational_acceleration,
            minimum=0.0,
            strict=True,
            unit="m/s^2",
        ),
        angular_acceleration=r.number(
            "angular_acceleration",
            d.angular_acceleration,
            minimum=0.0,
            strict=True,
            unit="rad/s^2",
        ),
        strut_damping_ratio=r.number(
            "strut_damping_ratio", d.strut_damping_ratio, minimum=0.0, maximum=0.99
        ),
        fsm_bandwidth_hz=None if fsm is False else fsm,
        requirement_arcsec=r.number(
            "requirement_arcsec", d.requirement_arcsec, minimum=0.0, strict=True, unit="arcsec"
        ),
        cases=tuple(r.raw("cases", list(d.cases))),
    )
    r.finish()
    return out
