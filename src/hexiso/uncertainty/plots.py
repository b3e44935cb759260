"""Pictures of a Monte Carlo run: histograms, and each output against its driving input.

Plotting only: the numbers come from :mod:`hexiso.uncertainty.stats`. Every function
returns a matplotlib Figure made by :func:`hexiso.response.plots.new_figure` (no pyplot
state).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from hexiso.response.plots import new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_histograms", "plot_scatter"]

Array = NDArray[np.float64]

#: Points drawn per scatter plot (a random subset of the samples beyond).
MAX_SCATTER = 5000


def _grid(n: int) -> tuple[int, int]:
    cols = min(n, 3)
    return math.ceil(n / cols), cols


def plot_histograms(
    outputs: Mapping[str, Array], percentiles: Mapping[str, Mapping[str, float]] | None = None
) -> Figure:
    """One histogram per quantity, with p5, p50 and p95 marked when given."""
    names = list(outputs)
    rows, cols = _grid(len(names))
    fig = new_figure(figsize=(4.0 * cols, 2.8 * rows), layout="constrained")
    for i, q in enumerate(names):
        ax = fig.add_subplot(rows, cols, i + 1)
        x = np.asarray(outputs[q], float)
        x = x[np.isfinite(x)]
        ax.hist(x, bins=60, color="tab:blue", alpha=0.8)
        if percentiles is not None and q in percentiles:
            for key, style in (("p5", ":"), ("p50", "-"), ("p95", ":")):
                ax.axvline(percentiles[q][key], color="k", ls=style, lw=1)
        ax.set_xlabel(q)
        ax.set_ylabel("samples")
    fig.suptitle("Monte Carlo: distribution of each quantity (p5, p50, p95 marked)")
    return fig


def plot_scatter(
    inputs: Mapping[str, Array],
    outputs: Mapping[str, Array],
    correlations: Mapping[str, Mapping[str, float]],
) -> Figure:
    """Each output against the input column with the largest |rank correlation|."""
    names = list(outputs)
    rows, cols = _grid(len(names))
    fig = new_figure(figsize=(4.0 * cols, 2.8 * rows), layout="constrained")
    rng = np.random.default_rng(0)
    n = next(iter(outputs.values())).shape[0]
    pick = np.sort(rng.choice(n, MAX_SCATTER, replace=False)) if n > MAX_SCATTER else slice(None)
    for i, q in enumerate(names):
        ax = fig.add_subplot(rows, cols, i + 1)
        rho = correlations.get(q, {})
        if not rho or not inputs:
            continue
        key = max(rho, key=lambda k: abs(rho[k]) if np.isfinite(rho[k]) else -1.0)
        ax.plot(np.asarray(inputs[key])[pick], np.asarray(outputs[q])[pick], ".", ms=2)
        ax.set_xlabel(f"{key} (deviation)")
        ax.set_ylabel(q)
        ax.set_title(f"rank correlation {rho[key]:+.2f}", fontsize=9)
    fig.suptitle("Monte Carlo: each quantity against the input that drives it most")
    return fig
