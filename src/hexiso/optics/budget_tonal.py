"""The tonal sweep of a budget: a source's lines at every sampled speed through each
configuration's transfers, and the worst speed over the whole range
(:mod:`hexiso.optics.worst_speed`; :func:`hexiso.optics.budget.jitter_budget`)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import NDArray

from hexiso.disturbance.base import SweptSource, TonalSource
from hexiso.optics.budget_bus import Transfers, input_map
from hexiso.optics.budget_grid import swept
from hexiso.optics.worst_speed import (
    LineLOS,
    ToneSweepResult,
    WorstSpeed,
    exact_worst,
    independent_worst,
    nearest_mode,
)

__all__ = ["tonal_sweep"]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


def _line_los(
    transfers: Transfers,
    name: str,
    source: SweptSource,
    band: tuple[float, float],
    key: str,
    scale: float,
) -> LineLOS:
    """The lines' RMS LOS ``sqrt(|H(f_k) U_k|^2 / 2) scale`` (arcsec, 0 outside ``band``;
    ``scale``: arcsec per m of image motion) of a swept source at given speeds in
    configuration ``name`` (:data:`hexiso.optics.worst_speed.LineLOS`)."""
    G = None if key == source.name else input_map(source)

    def evaluate(speeds: Array, columns: NDArray[np.intp] | None) -> tuple[Array, Array]:
        sw = source.sweep(speeds)
        freq, U = sw.frequencies_hz, sw.phasors
        if columns is not None:
            freq, U = freq[:, columns], U[:, columns]
        U = U if G is None else U @ G.T
        return freq, _lines(transfers, name, key, freq, U, band) * scale

    return evaluate


def _lines(
    transfers: Transfers, name: str, key: str, freq: Array, U: CArray, band: tuple[float, float]
) -> Array:
    """``sqrt(|H(f) U|^2 / 2)`` of lines (m, n) with phasors U (m, n, 6) at O_B (image
    motion, m; 0 outside ``band``)."""
    line = np.zeros(freq.shape)
    inside = (freq >= band[0]) & (freq <= band[1]) & (freq > 0)
    fu, inverse = np.unique(freq[inside], return_inverse=True)
    if fu.size:
        Hs = transfers(fu)[name][key][inverse]  # (n_inside, 2, 6)
        d = np.einsum("kij,kj->ki", Hs, U[inside])
        line[inside] = np.sqrt(0.5 * np.sum(np.abs(d) ** 2, axis=1))
    return line


def tonal_sweep(
    transfers: Mapping[str, Transfers],
    source: TonalSource,
    band: tuple[float, float],
    speed_points: int,
    modes_hz: Mapping[str, Array],
    scale: float,
    key: str,
) -> dict[str, ToneSweepResult]:
    """The tonal sweep of one source in every configuration (``transfers``: each one's):
    ``speed_points`` speeds evenly over its range and the worst speed over the whole range
    (:func:`hexiso.optics.worst_speed.exact_worst`), or its one drive when it has none
    (``key`` as for :func:`_broadband`)."""
    if swept(source):
        rng = source.rpm_range
        sw = source.sweep(np.linspace(rng[0], rng[1], speed_points))
        sp, freq, U, labels = sw.speeds_rpm, sw.frequencies_hz, sw.phasors, sw.labels
        harmonics = source.sweep([60.0]).frequencies_hz[0]  # h of each line
    else:
        lines = source.lines(None)
        sp = np.array([np.nan])
        freq, U, labels = lines.frequencies_hz[None], lines.phasors[None], lines.labels
    if key != source.name:
        U = U @ input_map(source).T
    out = {}
    for name in modes_hz:
        line = _lines(transfers[name], name, key, freq, U, band) * scale
        rms = np.sqrt(np.sum(line**2, axis=1))
        worst = int(np.argmax(rms))
        exact: WorstSpeed | None = None
        fl = float(freq[worst, int(np.argmax(line[worst]))])
        if swept(source):
            los = _line_los(transfers[name], name, source, band, key, scale)
            if getattr(source, "independent_speeds", False):
                columns = source.wheel_columns  # type: ignore[attr-defined]
                exact = independent_worst(
                    los, harmonics, columns, rng, modes_hz[name], band, sp, line
                )
            else:
                exact = exact_worst(los, harmonics, rng, modes_hz[name], band, sp, rms)
            fl = float(exact.frequencies_hz[int(np.argmax(exact.line_rms_arcsec))])
        mode = nearest_mode(modes_hz[name], fl)
        out[name] = ToneSweepResult(sp, freq, line, rms, tuple(labels), worst, mode, exact)
    return out
