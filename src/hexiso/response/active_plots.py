"""Plots of active struts: the root locus over the gain and the isolation trade (peak
against high-frequency transmissibility, passive and active). Each returns the figure;
none calls ``plt.show()``."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from hexiso.response.active import IsolationTrade
from hexiso.response.plots import new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_isolation_trade", "plot_root_locus"]


def plot_root_locus(
    loci: Sequence[NDArray[np.complex128]],
    gains: Sequence[float] | NDArray[np.float64],
    *,
    radius: float,
    optimal: float | None = None,
    title: str = "",
) -> Figure:
    """The closed-loop poles (rad/s) in the upper left s-plane over the gains (colour: log
    gain), within ``radius`` rad/s of the origin, lines of damping ratio 0.1 to 0.9, the
    optimal gain's poles marked."""
    from matplotlib.colors import LogNorm

    from hexiso.core.plotstyle import engineering_grid, fixed_layout, fixed_title

    fig = new_figure(figsize=(7.0, 6.0))
    ax = fig.subplots()
    fixed_layout(fig, left=0.85, right=1.2, bottom=0.6, top=0.45)
    g = np.asarray(gains, float)
    pts = [(p[(np.abs(p) <= radius) & (p.imag >= 0)], x) for p, x in zip(loci, g, strict=True)]
    re = np.concatenate([p.real for p, _ in pts])
    im = np.concatenate([p.imag for p, _ in pts])
    col = np.concatenate([np.full(p.size, x) for p, x in pts])
    sc = ax.scatter(re, im, c=col, s=5, norm=LogNorm(g.min(), g.max()), cmap="viridis")
    for z in (0.1, 0.3, 0.5, 0.7, 0.9):
        phi = np.arccos(z)
        ax.plot([0, -radius * z], [0, radius * np.sin(phi)], color="0.75", lw=0.6, zorder=0)
        ax.text(-radius * z, radius * np.sin(phi), f"{z:g}", fontsize="x-small", color="0.4")
    if optimal is not None:
        i = int(np.argmin(np.abs(np.log(g / optimal))))
        p = pts[i][0]
        ax.plot(p.real, p.imag, "o", mfc="none", mec="red", ms=7, label=f"gain {g[i]:.3g}")
        ax.legend(fontsize="small", loc="lower left")
    ax.set_xlim(-radius, 0.05 * radius)
    ax.set_ylim(0, radius)
    ax.set_xlabel("Re s (rad/s)")
    ax.set_ylabel("Im s (rad/s)")
    engineering_grid(ax)
    cax = fig.add_axes((0.86, 0.12, 0.02, 0.78))
    fig.colorbar(sc, cax=cax, label="gain")
    fixed_title(ax, title or "Root locus over the gain (damping ratio lines grey)")
    return fig


def plot_isolation_trade(
    passive: IsolationTrade,
    active: IsolationTrade,
    marks: Mapping[str, tuple[float, float]] | None = None,
) -> Figure:
    """Peak transmissibility about the isolator modes (x) against the transmissibility
    at ``factor`` times the first mode (y), log-log: the viscous strut's damping swept
    and the active loop's gain swept; ``marks``: named designs (peak, high) marked."""
    from hexiso.core.plotstyle import engineering_grid, fixed_layout, fixed_title, log_axis

    fig = new_figure(figsize=(7.0, 5.0))
    ax = fig.subplots()
    fixed_layout(fig, left=0.85, right=0.25, bottom=0.6, top=0.45)
    ax.loglog(passive.peak, passive.high, "o-", ms=3, label="passive: viscous damping swept")
    ax.loglog(active.peak, active.high, "s-", ms=3, label="active: loop gain swept")
    for (name, (x, y)), m in zip((marks or {}).items(), "*DPX", strict=False):
        ax.loglog([x], [y], m, ms=11, mec="k", label=name)
    ax.set_xlabel("peak transmissibility about the isolator modes (largest singular value)")
    ax.set_ylabel(f"transmissibility at {active.factor:g} x the first mode")
    log_axis(ax.xaxis)
    log_axis(ax.yaxis)
    engineering_grid(ax)
    ax.legend(fontsize="small")
    fixed_title(ax, "The trade a passive strut cannot escape")
    return fig
