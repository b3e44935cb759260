"""The frequencies of a jitter budget: the analysis grid with every source's band edges,
refined across fixed lines and at the ends of each swept line, and the wheel lines at
their sampled speeds (:func:`hexiso.optics.budget.jitter_budget`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TypeGuard

import numpy as np
from numpy.typing import NDArray

from hexiso.disturbance.base import Source, SweptSource, TonalSource
from hexiso.optics.jitter import JitterAnalysis
from hexiso.optics.loadcases import frequency_grid

__all__ = [
    "EDGE_OFFSETS",
    "LINE_POINTS",
    "budget_grid",
    "common_grid",
    "fixed_lines",
    "line_frequencies",
    "swept",
    "tonal",
]

Array = NDArray[np.float64]

#: Points of the grid across each fixed line (a cryocooler harmonic), over +-20 line widths.
LINE_POINTS = 81
#: Relative offsets of the grid points at each end of a swept line's band (its
#: speed-spread density jumps there from 0): the trapezoid across the jump then errs by
#: at most the jump times 1e-9 of the frequency.
EDGE_OFFSETS = np.array([-1e-3, -1e-6, -1e-9, 0.0, 1e-9, 1e-6, 1e-3])


def tonal(source: Source) -> TypeGuard[TonalSource]:
    """Whether a source has lines (:class:`~hexiso.disturbance.base.TonalSource`)."""
    return hasattr(source, "lines")


def swept(source: TonalSource) -> TypeGuard[SweptSource]:
    """Whether a tonal source's lines move over a speed range (reaction wheels)."""
    return getattr(source, "rpm_range", None) is not None


def fixed_lines(source: Source) -> TypeGuard[TonalSource]:
    """Whether a source is lines at fixed frequencies (a cryocooler: no speed range)."""
    return tonal(source) and not swept(source)


def budget_grid(
    analysis: JitterAnalysis, sources: Sequence[Source], base: Array | None = None
) -> Array:
    """The analysis grid (or ``base``) with every source's band edges inside it, refined
    across each fixed line (``LINE_POINTS`` over +-20 zeta f) and at both ends of each
    swept line (:data:`EDGE_OFFSETS`), Hz."""
    s = analysis.settings
    extra = [np.array([e for src in sources for e in src.band_hz if s.fmin_hz < e < s.fmax_hz])]
    for src in sources:
        if tonal(src) and swept(src):
            # the speed-spread density of a line h Omega jumps at h Omega_min and h
            # Omega_max: grid points on each side make the trapezoid exact across the jump
            ends = np.unique(src.sweep(list(src.rpm_range)).frequencies_hz)
            extra.append((ends[:, None] * (1.0 + EDGE_OFFSETS[None, :])).ravel())
        elif fixed_lines(src):
            zeta = float(getattr(src, "damping_ratio", 0.01))
            for fl in src.lines(None).frequencies_hz:
                extra.append(fl * (1.0 + 20.0 * zeta * np.linspace(-1.0, 1.0, LINE_POINTS)))
    grid = analysis.frequencies() if base is None else base
    f = np.unique(np.concatenate([grid, *extra]))
    return f[(f >= s.fmin_hz) & (f <= s.fmax_hz)]


def common_grid(analysis: JitterAnalysis, sources: Sequence[Source]) -> Array:
    """The part of every configuration's budget grid that no isolator changes: the log
    grid refined around the telescope's own modes, with the sources' edges and lines
    (:func:`budget_grid`), Hz. What a kernel keeps across designs
    (:meth:`hexiso.optics.budget_kernel.BudgetKernel.remember`)."""
    s = analysis.settings
    tm = np.asarray(analysis.telescope_modes_hz, float)
    res = np.unique(tm[(tm >= s.fmin_hz) & (tm <= s.fmax_hz)])
    base = frequency_grid(s.fmin_hz, s.fmax_hz, s.points, res, s.modal_damping)
    return budget_grid(analysis, sources, base)


def line_frequencies(
    sources: Sequence[Source], speed_points: int, band: tuple[float, float]
) -> list[Array]:
    """The frequencies of every tonal source's lines in the band at its ``speed_points``
    sampled speeds (or its drive), Hz: the same for every isolator."""
    out = []
    for src in sources:
        if not tonal(src):
            continue
        if swept(src):
            rng = src.rpm_range
            freq = src.sweep(np.linspace(rng[0], rng[1], speed_points)).frequencies_hz
        else:
            freq = src.lines(None).frequencies_hz
        freq = np.ravel(freq)
        out.append(freq[(freq >= band[0]) & (freq <= band[1]) & (freq > 0)])
    return out
