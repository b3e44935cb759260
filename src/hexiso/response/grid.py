"""Frequency grids and the validation of frequency arguments."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError

__all__ = ["as_frequencies", "frequency_grid", "intervals"]

Array = NDArray[np.float64]


def frequency_grid(fmin: float = 0.1, fmax: float = 1000.0, points: int = 1000) -> Array:
    """A logarithmic frequency grid.

    Parameters
    ----------
    fmin, fmax : float
        First and last frequency, Hz (0 < fmin < fmax).
    points : int
        Number of frequencies (>= 2).

    Returns
    -------
    (points,) ndarray, Hz
    """
    lo = finite_number("fmin", fmin, "a finite frequency > 0, Hz")
    hi = finite_number("fmax", fmax, "a finite frequency > 0, Hz")
    if not lo > 0:
        raise InputError("fmin", fmin, "a frequency > 0, Hz (the grid is logarithmic)")
    if not hi > lo:
        raise InputError("fmax", fmax, f"a frequency > fmin = {lo:g} Hz")
    if isinstance(points, bool) or not isinstance(points, int | np.integer) or points < 2:
        raise InputError("points", points, "an integer >= 2")
    return np.geomspace(lo, hi, int(points))


def finite_number(name: str, value: object, accepted: str) -> float:
    """``value`` as a finite float (not a bool), else an :class:`InputError` naming ``name``."""
    if isinstance(value, bool):
        raise InputError(name, value, accepted)
    try:
        x = float(value)  # type: ignore[arg-type]  # any object: float() decides
    except (TypeError, ValueError):
        raise InputError(name, value, accepted) from None
    if not math.isfinite(x):
        raise InputError(name, value, accepted)
    return x


def as_frequencies(frequencies_hz: ArrayLike) -> Array:
    """A non-empty 1-D array of finite frequencies >= 0, Hz: (N,) ndarray."""
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    if f.ndim != 1 or f.size == 0:
        raise InputError("frequencies_hz", f.shape, "a non-empty 1-D array of frequencies, Hz")
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise InputError("frequencies_hz", "negative or non-finite", "finite frequencies >= 0, Hz")
    return f


def intervals(f: ArrayLike, mask: ArrayLike) -> list[list[float]]:
    """The contiguous runs of ``mask`` on a frequency grid, as [f_start, f_end] pairs.

    Parameters
    ----------
    f : (n,) array_like, Hz
        The frequency grid.
    mask : (n,) array_like of bool
        Where a condition holds on the grid.

    Returns
    -------
    list of [float, float], Hz
        First and last grid frequency of each run, in increasing order; a run of one
        point gives ``[f_i, f_i]``.
    """
    freq = np.asarray(f, dtype=float)
    out: list[list[float]] = []
    start = None
    for i, v in enumerate(np.asarray(mask, dtype=bool)):
        if v and start is None:
            start = i
        if not v and start is not None:
            out.append([float(freq[start]), float(freq[i - 1])])
            start = None
    if start is not None:
        out.append([float(freq[start]), float(freq[-1])])
    return out
