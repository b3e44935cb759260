"""The note's base-motion load cases (Table 3) and frequency grids.

See docs/jitter.md, section "Load cases".
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError
from hexiso.response import frequency_grid as base_grid
from hexiso.units import MILLI_G

__all__ = [
    "DEFAULT_ANGULAR_ACCELERATION",
    "LOAD_CASE_NAMES",
    "MERGE_RTOL",
    "LoadCase",
    "frequency_grid",
    "note_load_cases",
]

Array = NDArray[np.float64]

#: Load case names, one per base DOF (translations tx, ty, tz; rotations rx, ry, rz).
LOAD_CASE_NAMES = ("tx", "ty", "tz", "rx", "ry", "rz")

#: The default angular base acceleration, rad/s^2. The note prints "10^-6
#: arcseconds^2" (garbled); docs/jitter.md, section "Load cases", takes 1e-6 rad/s^2.
DEFAULT_ANGULAR_ACCELERATION = 1.0e-6


@dataclass(frozen=True)
class LoadCase:
    """A harmonic base acceleration along or about one axis.

    Attributes
    ----------
    name : str
        One of :data:`LOAD_CASE_NAMES`.
    dof : int
        The base DOF index (0..5, order x y z rx ry rz).
    amplitude : float
        Acceleration amplitude: m/s^2 for translations, rad/s^2 for rotations.
    """

    name: str
    dof: int
    amplitude: float

    @property
    def unit(self) -> str:
        """The amplitude's unit."""
        return "m/s^2" if self.dof < 3 else "rad/s^2"

    @property
    def description(self) -> str:
        """A human description in the words of note Table 3."""
        axis = "xyz"[self.dof % 3]
        kind = "Translational vibration along" if self.dof < 3 else "Rotational vibration around"
        return f"{kind} the {axis} axis ({self.amplitude:g} {self.unit})"


def note_load_cases(
    translational: float = MILLI_G,
    angular: float = DEFAULT_ANGULAR_ACCELERATION,
    names: Sequence[str] = LOAD_CASE_NAMES,
) -> tuple[LoadCase, ...]:
    """The six load cases of note Table 3.

    Parameters
    ----------
    translational : float
        Translational base acceleration, m/s^2 (1 mg by default).
    angular : float
        Angular base acceleration, rad/s^2 (1e-6 by default).
    names : sequence of str
        The cases to return, from :data:`LOAD_CASE_NAMES`.
    """
    for label, value in (("translational", translational), ("angular", angular)):
        if not np.isfinite(value) or value <= 0:
            raise InputError(f"{label}_acceleration", value, "a finite number > 0")
    out = []
    for n in names:
        if n not in LOAD_CASE_NAMES:
            raise InputError("load_case", n, "one of " + ", ".join(LOAD_CASE_NAMES))
        dof = LOAD_CASE_NAMES.index(n)
        out.append(LoadCase(n, dof, translational if dof < 3 else angular))
    return tuple(out)


#: Grid points closer than this relative distance are one point (:func:`frequency_grid`):
#: 300 times below the finest spacing it places (3e-5 f) and far above the round-off
#: that splits a degenerate pair of modes (1e-9 relative), so that the grid does not
#: change when round-off splits or joins such a pair.
MERGE_RTOL = 1e-7


def frequency_grid(
    fmin: float = 0.1,
    fmax: float = 1000.0,
    points: int = 2000,
    resonances_hz: ArrayLike = (),
    damping_ratios: ArrayLike | float = 0.005,
    *,
    per_resonance: int = 21,
) -> Array:
    """A log-spaced frequency grid refined around resonances, Hz.

    Parameters
    ----------
    fmin, fmax : float
        The range, Hz (0 < fmin < fmax).
    points : int
        Number of log-spaced points (>= 2); the refinement adds up to
        ``per_resonance`` points per resonance inside the range.
    resonances_hz : array_like
        Resonance frequencies to resolve, Hz.
    damping_ratios : float or array_like
        Their damping ratios; points are placed within +/- 3 half-power bandwidths
        (``2 zeta f``) so that the peak is resolved to better than 1 %.
    per_resonance : int
        Points added around each resonance (odd, so that one lands on it).

    Returns
    -------
    (N,) ndarray
        Sorted frequencies, Hz: the log grid of :func:`hexiso.response.frequency_grid`
        plus the refinement, each point farther than :data:`MERGE_RTOL` (relative) from
        the one below it (of a run of closer points, the lowest is kept).
    """
    f = base_grid(fmin, fmax, points)
    res = np.atleast_1d(np.asarray(resonances_hz, float))
    if res.size:
        z = np.broadcast_to(np.asarray(damping_ratios, float), res.shape)
        extra = []
        for fr, zr in zip(res, z, strict=True):
            if not (fmin <= fr <= fmax) or not np.isfinite(fr):
                continue
            half = 3.0 * max(2.0 * zr, 1e-4) * fr
            extra.append(np.linspace(max(fr - half, fmin), min(fr + half, fmax), per_resonance))
            extra.append(np.array([fr]))
        if extra:
            f = np.unique(np.concatenate([f, *extra]))
            f = f[np.r_[True, np.diff(f) > MERGE_RTOL * f[1:]]]
    return f
