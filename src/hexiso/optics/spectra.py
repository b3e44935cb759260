"""Spectral arithmetic of the jitter budget: the drift weight of an exposure, the band of
each coupled mode, the integral and the cumulative RMS of a PSD on its grid, the share of a
source's variance above a frequency.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import trapezoid

if TYPE_CHECKING:
    from hexiso.disturbance.base import Source

__all__ = ["cumulative_from_top", "drift_weight", "integral", "mode_bands", "share_above"]

Array = NDArray[np.float64]


def drift_weight(frequencies_hz: ArrayLike, integration_time_s: float) -> Array:
    """``sinc^2(f tau)``: the share of a line's variance in the mean over one exposure.

    The mean of ``cos(2 pi f t + phi)`` over a window tau has the amplitude
    ``sin(pi f tau) / (pi f tau)``; the rest of the variance, ``1 - sinc^2``, is motion
    within the exposure (jitter).
    """
    f = np.asarray(frequencies_hz, float)
    return np.asarray(np.sinc(f * integration_time_s) ** 2)


def mode_bands(modes_hz: ArrayLike, fmin: float, fmax: float) -> tuple[Array, Array, Array]:
    """The band of each coupled mode: half an octave each side of it (``f / sqrt 2`` to
    ``f sqrt 2``), cut at the geometric mean with a neighbour closer than that.

    Returns
    -------
    modes : (k,) ndarray
        The modes inside [fmin, fmax], Hz, sorted, duplicates (to 1e-9) merged.
    lo, hi : (k,) ndarray
        Each mode's band, Hz, within [fmin, fmax]; the bands do not overlap. What lies
        below the first band is the rigid-body and quasi-static response, what lies
        between the bands the forced response between modes.
    """
    m = np.sort(np.asarray(modes_hz, float))
    m = m[(m >= fmin) & (m <= fmax)]
    if m.size:
        m = m[np.r_[True, np.diff(m) > 1e-9 * m[1:]]]
    mid = np.sqrt(m[:-1] * m[1:])
    lo = np.maximum(m / np.sqrt(2.0), np.r_[fmin, mid])
    hi = np.minimum(m * np.sqrt(2.0), np.r_[mid, fmax])
    return m, lo, hi


def integral(f: Array, y: Array) -> float:
    """Trapezoidal integral of y over f."""
    return float(trapezoid(y, f)) if f.size > 1 else 0.0


def cumulative_from_top(f: Array, S: Array) -> Array:
    """``sqrt(int_f^fmax S df)`` at each frequency: the cumulative RMS from high to low."""
    seg = 0.5 * (S[1:] + S[:-1]) * np.diff(f)
    tail = np.r_[np.cumsum(seg[::-1])[::-1], 0.0]
    return np.asarray(np.sqrt(np.clip(tail, 0.0, None)))


def share_above(source: Source, cutoff_hz: float, total: float) -> float:
    """The share of a source's variance above ``cutoff_hz`` (summed over its six
    components)."""
    top = float(source.band_hz[1])
    if total <= 0 or top <= cutoff_hz:
        return 0.0
    return min(1.0, float(np.sum(source.variance_in_band(cutoff_hz, top))) / total)
