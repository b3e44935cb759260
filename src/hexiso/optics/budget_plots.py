"""Plots of the jitter budget: LOS PSD with the cumulative RMS from high to low, the
waterfall of a wheel sweep, the RMS against wheel speed.

Functions take a :class:`~hexiso.optics.budget.JitterBudget` and return the figure; none
calls ``plt.show()``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexiso.optics.budget import JitterBudget, ToneSweepResult
from hexiso.optics.plots import MARK_STYLE, REQUIREMENT_STYLE, configuration_style
from hexiso.response.plots import new_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.collections import PathCollection
    from matplotlib.figure import Figure

__all__ = ["plot_budget_psd", "plot_rms_against_speed", "plot_waterfall"]


def _style(name: str, labels: Mapping[str, str] | None = None) -> dict[str, Any]:
    return configuration_style(name, labels)


def plot_budget_psd(
    budget: JitterBudget,
    configurations: Sequence[str] | None = None,
    *,
    labels: Mapping[str, str] | None = None,
) -> Figure:
    """Two panels: the LOS PSD (arcsec^2/Hz, log-log) and the cumulative RMS from the top
    of the band down (arcsec), with the requirement.

    Parameters
    ----------
    budget : JitterBudget
    configurations : sequence of str, optional
        Default: all.
    labels : mapping, optional
        ``{configuration: legend label}``.

    Returns
    -------
    Figure
    """
    from hexiso.core.plotstyle import engineering_grid, fixed_layout, fixed_title, log_axis

    confs = tuple(configurations or budget.configurations)
    fig = new_figure(figsize=(7.5, 7.0))
    ax_psd, ax_cum = fig.subplots(2, 1, sharex=True)
    fixed_layout(fig, left=0.85, right=0.15, bottom=0.5, top=0.12, hspace=0.32)
    floor = np.inf
    for c in confs:
        S = budget.psd(c)
        f = budget.frequencies(c)
        pos = S[S > 0]
        if pos.size:
            floor = min(floor, float(pos.max()) * 1e-14)
        ax_psd.loglog(f, np.where(S > 0, S, np.nan), **_style(c, labels))
        cum = budget.cumulative_arcsec(c)
        ax_cum.loglog(f, np.where(cum > 0, cum, np.nan), **_style(c, labels))
    if np.isfinite(floor):
        ax_psd.set_ylim(bottom=floor)
    req = budget.settings.requirement_arcsec
    ax_cum.axhline(req, label=f"requirement {req:g} arcsec", **REQUIREMENT_STYLE)
    ax_psd.set_ylabel("LOS PSD (arcsec²/Hz)")
    ax_cum.set_ylabel("cumulative RMS from the top (arcsec)")
    ax_cum.set_xlabel("frequency (Hz)")
    for ax in (ax_psd, ax_cum):
        log_axis(ax.xaxis)
        log_axis(ax.yaxis)
        engineering_grid(ax)
    ax_psd.legend(fontsize=8, loc="best")
    ax_cum.legend(fontsize=8, loc="best")
    fixed_title(ax_cum, "read from right to left: each step is a band that costs", fontsize=8)
    return fig


def plot_waterfall(
    budget: JitterBudget,
    source: str,
    configuration: str = "optimal",
    *,
    labels: Mapping[str, str] | None = None,
) -> Figure:
    """The waterfall of a tonal sweep: each line's RMS LOS at (frequency, wheel speed),
    the harmonic lines h Omega/60 drawn, the coupled modes as vertical lines, the
    crossings of a line with a mode (crosses) and the worst speed (a red circle: where the
    search of :mod:`hexiso.optics.worst_speed` found it).

    Parameters
    ----------
    budget : JitterBudget
    source : str
        A source with a speed sweep.
    configuration : str
    labels : mapping, optional
        ``{configuration: label}`` for the title.

    Returns
    -------
    Figure
    """
    sw = budget.sources[configuration][source].sweep
    if sw is None:
        raise ValueError(f"{source!r} has no tonal sweep")
    from hexiso.core.plotstyle import fixed_layout, fixed_title, log_axis

    fig = new_figure(figsize=(7.5, 5.2))
    ax = fig.add_subplot()
    fixed_layout(fig, left=0.75, right=0.2, bottom=0.5, top=0.3)
    speeds = np.broadcast_to(sw.speeds_rpm[:, None], sw.frequencies_hz.shape)
    v = sw.line_rms_arcsec
    pos = v > 0
    if not pos.any():
        ax.text(0.5, 0.5, "no line inside the band", ha="center", transform=ax.transAxes)
        return fig
    sc = _sweep_points(ax, sw.frequencies_hz, speeds, v)
    f = budget.frequencies_hz
    for m in budget.modes_hz[configuration]:
        if f[0] <= m <= f[-1]:
            ax.axvline(m, zorder=1, **MARK_STYLE)
    _mark_worst(ax, sw)
    ax.set_xscale("log")
    log_axis(ax.xaxis)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("wheel speed (rpm)")
    fixed_title(
        ax,
        f"{source}, {_style(configuration, labels)['label']}: RMS LOS per line "
        "(dotted: coupled modes)",
        fontsize=9,
    )
    cbar = fig.colorbar(sc, ax=ax, label="line RMS LOS (arcsec)", fraction=0.1, pad=0.03)
    log_axis(cbar.ax.yaxis)
    return fig


def _mark_worst(ax: Axes, sw: ToneSweepResult) -> None:
    """The crossings of a harmonic line with a coupled mode (crosses: the candidates of
    the worst speed) and the worst point (a red circle with its speed and line)."""
    if sw.exact is not None and sw.exact.crossings.size:
        # where a harmonic line meets a coupled mode: the candidates of the worst speed
        cx = sw.exact.crossings
        ax.plot(
            cx[:, 1],
            cx[:, 0],
            ls="none",
            marker="x",
            color="tab:orange",
            ms=5,
            mew=1.0,
            zorder=3,
            label="a line meets a coupled mode",
        )
    label, fl = sw.worst_line
    ax.plot(
        fl,
        sw.worst_speed_rpm,
        marker="o",
        mfc="none",
        mec="tab:red",
        ms=12,
        mew=1.5,
        label="worst speed (exact)",
    )
    # the label on the side of the point with the room (the frequency axis is log)
    drawn = sw.frequencies_hz[sw.line_rms_arcsec > 0]
    right = fl > float(np.sqrt(drawn.min() * drawn.max()))
    ax.annotate(
        f"worst: {sw.worst_speed_rpm:.0f} rpm, {label} at {fl:.1f} Hz",
        (fl, sw.worst_speed_rpm),
        xytext=(-8 if right else 8, 8),
        textcoords="offset points",
        ha="right" if right else "left",
        fontsize=8,
        color="tab:red",
    )


def _sweep_points(
    ax: Axes,
    freqs: NDArray[np.float64],
    speeds: NDArray[np.float64],
    v: NDArray[np.float64],
) -> PathCollection:
    """The harmonic lines (grey) and each line's RMS LOS ``v`` > 0 as coloured dots at
    (frequency, speed), the largest on top; the dots' collection (for the colour bar)."""
    from matplotlib.colors import LogNorm

    pos = v > 0
    vmax = float(v[pos].max())
    norm = LogNorm(vmin=max(float(v[pos].min()), vmax * 1e-6), vmax=vmax)
    # The harmonic lines, each line's frequency against speed: one polyline, a NaN
    # between two lines (one artist instead of one per line).
    gap = np.full((1, freqs.shape[1]), np.nan)
    ax.plot(
        np.vstack([freqs, gap]).T.ravel(),
        np.vstack([speeds, gap]).T.ravel(),
        color="0.85",
        lw=0.5,
        zorder=0,
        rasterized=True,
    )
    order = np.argsort(v[pos])
    return ax.scatter(
        freqs[pos][order],
        speeds[pos][order],
        c=v[pos][order],
        norm=norm,
        cmap="viridis",
        # Dots of 4.5 pt filled, no outline: as a 3 pt dot outlined 1.5 pt in its own
        # colour (the default), drawn once instead of twice.
        s=4.5**2,
        linewidths=0.0,
        zorder=2,
        rasterized=True,  # thousands of points: a bitmap layer keeps the SVG small
    )


def plot_rms_against_speed(
    budget: JitterBudget,
    source: str,
    configurations: Sequence[str] | None = None,
    *,
    labels: Mapping[str, str] | None = None,
) -> Figure:
    """The RMS LOS of a tonal source against wheel speed, the worst speed marked, with the
    requirement (``labels``: ``{configuration: legend label}``).

    Returns
    -------
    Figure
    """
    from hexiso.core.plotstyle import engineering_grid, fixed_layout, fixed_title, log_axis

    confs = tuple(configurations or budget.configurations)
    fig = new_figure(figsize=(7.5, 4.5))
    ax = fig.add_subplot()
    fixed_layout(fig, left=0.75, right=0.4, bottom=0.5, top=0.3)
    for c in confs:
        sw = budget.sources[c][source].sweep
        if sw is None:
            continue
        y = np.where(sw.rms_arcsec > 0, sw.rms_arcsec, np.nan)
        ax.semilogy(sw.speeds_rpm, y, **_style(c, labels))
        ax.plot(sw.worst_speed_rpm, sw.worst_los_arcsec, marker="v", color="tab:red", ms=6)
        ax.annotate(
            f"{sw.worst_speed_rpm:.0f} rpm",
            (sw.worst_speed_rpm, sw.worst_los_arcsec),
            xytext=(4, 4),
            textcoords="offset points",
            fontsize=7,
        )
    req = budget.settings.requirement_arcsec
    ax.axhline(req, label=f"requirement {req:g} arcsec", **REQUIREMENT_STYLE)
    ax.set_xlabel("wheel speed (rpm)")
    ax.set_ylabel("RMS LOS (arcsec)")
    log_axis(ax.yaxis)
    engineering_grid(ax)
    ax.legend(fontsize=8, loc="best")
    fixed_title(ax, f"{source}: every wheel at the same speed (worst speed marked)", fontsize=9)
    return fig
