"""The names and the physical bounds of the ``[disturbance]`` sources.

Every source of a budget has a name of its own (:class:`SourceNames`): the names are keys
of the budget's mappings and rows of its tables, beside the reserved words of
:data:`hexiso.optics.budget.RESERVED_SOURCE_NAMES`. Every number of a source is bounded
here, with the reason in the message, before any work (:mod:`hexiso.io.disturbance`
reads the section with these checks; docs/disturbances.md, docs/user-guide.md).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from hexiso.disturbance import HarmonicSeries
from hexiso.errors import ConfigError
from hexiso.io.config import MAX_LENGTH_M
from hexiso.io.reader import FREQUENCY_RANGE_HZ, SectionReader
from hexiso.optics.budget import RESERVED_SOURCE_NAMES

__all__ = [
    "DAMPING_RATIO_RANGE",
    "MAX_DIRECTION",
    "MAX_FORCE_N",
    "MAX_HARMONIC",
    "MAX_MEASURED_VALUE",
    "MAX_NAME_LENGTH",
    "MAX_TORQUE_NM",
    "MAX_WHEEL_COEFFICIENT",
    "MAX_WHEEL_RPM",
    "MIN_WHEEL_HARMONIC",
    "WHY_AMPLITUDE",
    "WHY_FREQUENCY",
    "WHY_HARMONIC",
    "WHY_LENGTH",
    "WHY_RPM",
    "WHY_ZETA",
    "SourceNames",
    "check_measured_values",
    "check_wheel_series",
    "read_bounded",
    "read_direction",
    "read_point",
    "within",
]

#: Longest source name, characters: a name is a key of the budget's tables and JSON.
MAX_NAME_LENGTH = 64
#: Highest harmonic number of a wheel table or a cryocooler: measured tables stop below
#: the 20th; the 500th of a 40 Hz drive is at 20 kHz.
MAX_HARMONIC = 500
WHY_HARMONIC = "measured tables stop below the 20th"
#: Lowest harmonic number of a wheel table: sub-harmonics are lines too (a bearing cage
#: turns at about 0.4 times the wheel), but not below 1 % of the rotation frequency.
MIN_WHEEL_HARMONIC = 0.01
#: Largest coefficient C of a wheel table, N/rpm^2 (N m/rpm^2 for the torque): a static
#: imbalance ``C / (2 pi / 60)^2`` of 912 g cm, over a thousand times the Ithaco
#: E-wheel's 0.716 g cm.
MAX_WHEEL_COEFFICIENT = 1e-4
_WHY_COEFFICIENT = "an imbalance of 912 g cm, over 1000 times the Ithaco E-wheel's 0.716 g cm"
#: Highest wheel speed, rpm: twice the top speed of the fastest reaction wheels (about
#: 10,000 rpm).
MAX_WHEEL_RPM = 20_000.0
WHY_RPM = "twice the top speed of the fastest reaction wheels"
#: Largest force amplitude of a cryocooler harmonic, N: a tonne-force, beyond any
#: vibration a mechanism exports to a bus.
MAX_FORCE_N = 1e4
#: Largest torque amplitude of a cryocooler harmonic, N m: 10 kN at a 1 m arm.
MAX_TORQUE_NM = 1e4
WHY_AMPLITUDE = "10 kN or 10 kN m: beyond any vibration a mechanism exports to a bus"
#: The damping ratio that sets a cryocooler line's width (2 zeta of its frequency): 0 is
#: a line of no width and an infinite peak, the floor (1 ppm) is narrower than any
#: drive's frequency stability; at most 0.99, below critical.
DAMPING_RATIO_RANGE = (1e-6, 0.99)
WHY_ZETA = "a line width from 1 ppm of its frequency to below critical"
#: Largest modulus of a measured spectrum's value, per kind, SI units squared per Hz: an
#: acceleration of 1000 m/s^2 (100 g) per root hertz, 1e5 times a launch qualification
#: level (0.1 g^2/Hz); a wrench of 10 kN (10 kN m) per root hertz, as :data:`MAX_FORCE_N`.
MAX_MEASURED_VALUE: dict[str, float] = {"acceleration": 1e6, "wrench": 1e8}
_WHY_MEASURED = {
    "acceleration": "100 g per root hertz, 1e5 times a launch qualification level",
    "wrench": "10 kN or 10 kN m per root hertz, beyond any mechanism's exported load",
}
_MEASURED_UNITS = {
    "acceleration": "(m/s^2)^2/Hz, (rad/s^2)^2/Hz",
    "wrench": "N^2/Hz, N^2 m^2/Hz",
}
#: Largest component of a direction (a spin axis, a compressor axis): only the ratios of
#: the components count; beyond 1e6 the squared length leaves the arithmetic's range.
MAX_DIRECTION = 1e6
#: Why a length is within +-:data:`hexiso.io.config.MAX_LENGTH_M`.
WHY_LENGTH = "20 times the largest launcher fairing radius"
#: Why a frequency is within :data:`hexiso.io.reader.FREQUENCY_RANGE_HZ`.
WHY_FREQUENCY = "from 1 uHz to 100 kHz"
#: A phase is an angle of at most one turn either way, rad.
_PHASE_LIMIT = 2.0 * np.pi

#: What a source name must be, in words.
_NAME_RULE = (
    f"a name other than {', '.join(RESERVED_SOURCE_NAMES)} (reserved), unique among the "
    f"sources, of 1 to {MAX_NAME_LENGTH} printable characters without a leading or "
    "trailing space"
)


class SourceNames:
    """The names of a file's sources, each claimed once with the key that gives it.

    Parameters
    ----------
    taken : mapping of str to str, optional
        Names given before the file's: ``{name: what has it}``.

    Examples
    --------
    >>> names = SourceNames({"base [psd]": "the [psd] source"})
    >>> names.claim("disturbance.cryocooler[0].name", "cooler")
    'cooler'
    """

    def __init__(self, taken: Mapping[str, str] | None = None) -> None:
        self.holders: dict[str, str] = dict(taken or {})

    def claim(self, key: str, name: Any) -> str:
        """``name``, checked and claimed for ``key``.

        Raises
        ------
        ConfigError
            Naming ``key``: a name that is not a string of 1 to :data:`MAX_NAME_LENGTH`
            printable characters without a leading or trailing space, a reserved word
            (:data:`hexiso.optics.budget.RESERVED_SOURCE_NAMES`) or a name claimed before
            (the message says by what).
        """
        if not isinstance(name, str):
            raise ConfigError(key, name, _NAME_RULE)
        bad = not name or len(name) > MAX_NAME_LENGTH or name != name.strip()
        if bad or not name.isprintable() or name in RESERVED_SOURCE_NAMES:
            raise ConfigError(key, name, _NAME_RULE)
        if name in self.holders:
            raise ConfigError(key, name, f"{_NAME_RULE} ({self.holders[name]} has it)")
        self.holders[name] = key
        return name


def within(key: str, raw: Any, arr: np.ndarray, lo: float, hi: float, what: str) -> np.ndarray:
    """``arr`` (read from ``raw``) if every entry is within [lo, hi]; else a
    :class:`ConfigError` naming ``key`` with ``what`` (the accepted values in words)."""
    if np.any(arr < lo) or np.any(arr > hi):
        raise ConfigError(key, raw, what)
    return arr


def read_point(r: SectionReader, key: str, default: Any = ...) -> np.ndarray:
    """A point ``[x, y, z]``, m, each coordinate within +-MAX_LENGTH_M."""
    arr = r.array(key, (3,), default, unit="m")
    lim = MAX_LENGTH_M
    what = f"coordinates within +-{lim:g} m ({WHY_LENGTH})"
    return within(r.field(key), r.raw(key, default), arr, -lim, lim, what)


def read_direction(r: SectionReader, key: str) -> np.ndarray:
    """A direction ``[x, y, z]``, each component within +-:data:`MAX_DIRECTION`."""
    lim = MAX_DIRECTION
    what = f"a direction: components within +-{lim:g} (only their ratios count)"
    return within(r.field(key), r.raw(key), r.array(key, (3,)), -lim, lim, what)


def read_bounded(
    r: SectionReader, key: str, n: int, lo: float, hi: float, unit: str, why: str
) -> np.ndarray:
    """``n`` numbers of ``key``, each within [lo, hi] (``why``: the reason)."""
    arr = r.array(key, (n,), unit=unit)
    what = f"{n} numbers from {lo:g} to {hi:g} {unit} ({why})"
    return within(r.field(key), r.raw(key), arr, lo, hi, what)


def check_wheel_series(series: HarmonicSeries, field: str) -> HarmonicSeries:
    """A wheel table's series within bounds: harmonic numbers from
    :data:`MIN_WHEEL_HARMONIC` to :data:`MAX_HARMONIC`, coefficients at most
    :data:`MAX_WHEEL_COEFFICIENT`, phases within one turn either way (``field``: the
    series' key, ``<table>.radial_force``)."""
    h, c, p = series.harmonics, series.coefficients, series.phases_rad
    lo, hi = MIN_WHEEL_HARMONIC, MAX_HARMONIC
    what = f"harmonic numbers from {lo:g} to {hi} ({WHY_HARMONIC}; sub-harmonics down to {lo:g})"
    within(f"{field}.harmonics", h.tolist(), h, lo, hi, what)
    top = MAX_WHEEL_COEFFICIENT
    what = f"coefficients from 0 to {top:g} N/rpm^2 or N m/rpm^2 ({_WHY_COEFFICIENT})"
    within(f"{field}.coefficients", c.tolist(), c, 0.0, top, what)
    what = "phases within +-2 pi rad (one turn either way)"
    within(f"{field}.phases_rad", p.tolist(), p, -_PHASE_LIMIT, _PHASE_LIMIT, what)
    return series


def check_measured_values(
    data: np.ndarray, header: list[str], path: Path, key: str, kind: str
) -> None:
    """The frequencies (column 0) of a measured spectrum's table within
    :data:`~hexiso.io.reader.FREQUENCY_RANGE_HZ`, its values within +-:data:`MAX_MEASURED_VALUE`
    of ``kind``; a :class:`ConfigError` naming ``key``, the first row and column outside."""
    lo, hi = FREQUENCY_RANGE_HZ
    f = data[:, 0]
    out = np.nonzero((f < lo) | (f > hi))[0]
    if out.size:
        i = int(out[0])
        raise ConfigError(
            key,
            str(path),
            f"frequencies from {lo:g} to {hi:g} Hz ({WHY_FREQUENCY}; row {i + 2}: "
            f"frequency_hz = {f[i]:g})",
        )
    top = MAX_MEASURED_VALUE[kind]
    rows, cols = np.nonzero(np.abs(data[:, 1:]) > top)
    if rows.size:
        i, j = int(rows[0]), int(cols[0]) + 1
        raise ConfigError(
            key,
            str(path),
            f"values of a {kind} spectrum within +-{top:g} {_MEASURED_UNITS[kind]} "
            f"({_WHY_MEASURED[kind]}; row {i + 2}: {header[j]} = {data[i, j]:g})",
        )
