"""Reading the ``[response]`` section and payload/base points given as text."""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexiso.core.modal import DOF_NAMES
from hexiso.errors import ConfigError, InputError
from hexiso.io.config import MAX_LENGTH_M
from hexiso.io.reader import (
    FREQUENCY_RANGE_HZ,
    MAX_POINTS,
    SectionReader,
    check_frequency_range,
)
from hexiso.response.model import ResponseSettings
from hexiso.response.random import BasePSD

__all__ = [
    "PSD_KEYS",
    "RESPONSE_KEYS",
    "parse_point",
    "read_psd",
    "read_psd_csv",
    "read_response_settings",
]

#: The keys of ``[response]``.
RESPONSE_KEYS = ("fmin_hz", "fmax_hz", "points", "output_point", "base_point", "attenuation_hz")
#: The keys of ``[psd]``: a CSV ``file`` or ``frequencies_hz`` and one list per axis.
PSD_KEYS = ("file", "frequencies_hz", *DOF_NAMES)

Array = NDArray[np.float64]


def parse_point(text: Any, *, name: str, keywords: Mapping[str, Array | None]) -> Array | None:
    """A point from a keyword (``"op"``, ``"com"``, ...) or three coordinates.

    Parameters
    ----------
    text : str or (3,) sequence
        A keyword of ``keywords`` or ``"x,y,z"`` (m) or a list of three numbers.
    name : str
        The field name for errors.
    keywords : mapping
        Keyword to point (None for the frame origin).

    Returns
    -------
    (3,) ndarray or None
    """
    accepted = (
        "one of " + ", ".join(keywords) + " or three coordinates x,y,z in m, each within "
        f"+-{MAX_LENGTH_M:g} m (20 times the largest launcher fairing radius)"
    )
    if isinstance(text, str):
        key = text.strip().lower()
        if key in keywords:
            return keywords[key]
        parts = key.split(",")
    elif isinstance(text, Sequence):
        parts = list(text)
    else:
        raise InputError(name, text, accepted)
    if len(parts) != 3:
        raise InputError(name, text, accepted)
    try:
        xyz = np.array([float(p) for p in parts])
    except (TypeError, ValueError):
        raise InputError(name, text, accepted) from None
    if not np.all(np.isfinite(xyz)) or np.any(np.abs(xyz) > MAX_LENGTH_M):
        raise InputError(name, text, accepted)
    return xyz


def read_response_settings(r: SectionReader | None) -> ResponseSettings:
    """Read ``[response]`` (None: the defaults); unknown keys raise.

    Parameters
    ----------
    r : SectionReader or None
        The ``[response]`` reader.

    Returns
    -------
    ResponseSettings
    """
    d = ResponseSettings()
    if r is None:
        return d
    r = SectionReader(r.name, r.table, RESPONSE_KEYS)
    fmin, fmax = check_frequency_range(r, d.fmin_hz, d.fmax_hz, blame="fmax_hz")

    def point(key: str, default: Any) -> str | tuple[float, ...]:
        v = r.raw(key, default)
        if isinstance(v, str):
            return v
        return tuple(float(x) for x in r.array(key, (3,), unit="m"))

    out = ResponseSettings(
        fmin_hz=fmin,
        fmax_hz=fmax,
        points=r.integer(
            "points",
            d.points,
            minimum=2,
            maximum=MAX_POINTS,
            why="at most 100,000: the response holds points x 6 x 6 complex values",
        ),
        output_point=point("output_point", d.output_point),
        base_point=point("base_point", d.base_point),
        attenuation_hz=tuple(
            _positive_list(
                r.field("attenuation_hz"), r.raw("attenuation_hz", list(d.attenuation_hz))
            )
        ),
    )
    r.finish()
    return out


def _positive_list(name: str, value: Any) -> list[float]:
    lo, hi = FREQUENCY_RANGE_HZ
    if not isinstance(value, list) or not all(
        isinstance(x, int | float)
        and not isinstance(x, bool)
        and math.isfinite(x)
        and lo <= x <= hi
        for x in value
    ):
        raise ConfigError(name, value, f"a list of frequencies from {lo:g} to {hi:g} Hz")
    return [float(x) for x in value]


def read_psd_csv(path: str | os.PathLike[str]) -> BasePSD:
    """A base-acceleration PSD from a CSV file: a header ``frequency_hz,x,...`` (any
    subset of the axes x y z rx ry rz), one row per frequency (Hz; (m/s^2)^2/Hz and
    (rad/s^2)^2/Hz); lines starting with ``#`` are comments.

    Raises
    ------
    ConfigError
        Naming the file (``psd.file``) and what is wrong with it.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError("psd.file", str(p), "an existing CSV file (not found)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError("psd.file", str(p), f"a readable UTF-8 CSV file ({exc})") from None
    lines = (
        line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#")
    )
    rows = list(csv.reader(lines))
    if len(rows) < 3:
        raise ConfigError("psd.file", str(p), "a header and at least 2 rows")
    header = [h.strip().lower() for h in rows[0]]
    if header[0] not in ("frequency_hz", "frequencies_hz", "f_hz"):
        raise ConfigError(
            "psd.file", str(p), "a header whose first column is frequency_hz, then axes"
        )
    try:
        data = np.array([[float(x) for x in r] for r in rows[1:]])
    except ValueError:
        raise ConfigError("psd.file", str(p), "numbers in every row after the header") from None
    if data.ndim != 2 or data.shape[1] != len(header):
        raise ConfigError("psd.file", str(p), f"{len(header)} columns in every row")
    try:
        return BasePSD.from_columns(
            data[:, 0], {h: data[:, i + 1] for i, h in enumerate(header[1:])}
        )
    except ConfigError:
        raise
    except InputError as exc:
        raise ConfigError(exc.field, exc.value, f"{exc.accepted} (in {p})") from None


def read_psd(r: SectionReader, base_dir: Path | None = None) -> BasePSD:
    """Read a ``[psd]`` table: ``frequencies_hz`` and per-axis lists, or ``file`` (a CSV).

    Parameters
    ----------
    r : SectionReader
        The ``[psd]`` reader.
    base_dir : Path, optional
        Folder against which a relative ``file`` is resolved.

    Returns
    -------
    BasePSD
        Frequencies (N,) Hz and one-sided PSDs (N, 6), (m/s^2)^2/Hz and (rad/s^2)^2/Hz.

    Raises
    ------
    ConfigError
        Naming the key (``psd.x`` ...) or the file.
    """
    r = SectionReader(r.name, r.table, PSD_KEYS)
    try:
        if r.has("file"):
            name = r.string("file")
            r.finish()
            path = Path(name)
            if not path.is_absolute() and base_dir is not None:
                path = base_dir / path
            return read_psd_csv(path)
        f = _number_list(r, "frequencies_hz")
        lo, hi = FREQUENCY_RANGE_HZ
        if not all(lo <= x <= hi for x in f):
            accepted = f"frequencies from {lo:g} to {hi:g} Hz"
            raise ConfigError(r.field("frequencies_hz"), f, accepted)
        cols = {a: _number_list(r, a) for a in DOF_NAMES if r.has(a)}
        r.finish()
        _check_lengths(r, f, cols)
        return BasePSD.from_columns(f, cols, source=r.name)
    except ConfigError:
        raise
    except InputError as exc:
        raise ConfigError(exc.field, exc.value, exc.accepted) from None


def _check_lengths(r: SectionReader, f: list[Any], cols: dict[str, list[Any]]) -> None:
    """One PSD value per frequency: the odd one out is named.

    When every column has the same length and ``frequencies_hz`` another, the frequencies
    are the odd one out; otherwise the first column whose length differs from them.
    """
    lengths = {len(v) for v in cols.values()}
    if len(lengths) == 1 and len(f) not in lengths and len(cols) > 1:
        n = lengths.pop()
        raise ConfigError(
            r.field("frequencies_hz"), f, f"{n} frequencies, as many as every PSD column has"
        )
    for axis, v in cols.items():
        if len(v) != len(f):
            raise ConfigError(r.field(axis), v, f"{len(f)} values, one per frequency")


def _number_list(r: SectionReader, key: str) -> list[Any]:
    """The raw value of a PSD column: a list of numbers (not a table, not true/false)."""
    value = r.raw(key)
    if not isinstance(value, list) or any(
        isinstance(x, bool) or not isinstance(x, int | float) for x in value
    ):
        raise ConfigError(r.field(key), value, "a list of numbers")
    return value
