"""Plots of the line-of-sight analysis: the six panels of note Fig. 5 and the RMS curve.

Functions return the figure (and axes); none calls ``plt.show()``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from hexiso.response.plots import axes_or_new, new_figure

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

    from hexiso.optics.coupled import LineOfSight

__all__ = [
    "CONFIGURATION_STYLES",
    "MARK_STYLE",
    "REQUIREMENT_STYLE",
    "add_caption",
    "configuration_style",
    "plot_cumulative_jitter",
    "plot_los_panels",
]

#: Line styles as in note Fig. 5: dashed without isolator, solid with the optimal
#: isolator, dotted with the cubic one; dash-dot for the first isolator with an FSM; a
#: design file's own isolator ("design") solid and heavier; the hybrid dash-dot-dot; the
#: design to the requirement ("budget_optimal") solid, pink and heaviest.
CONFIGURATION_STYLES: Mapping[str, dict[str, Any]] = {
    "none": {"ls": "--", "color": "0.25", "label": "no isolator"},
    "design": {"ls": "-", "color": "C1", "label": "your design", "lw": 2.0},
    "optimal": {"ls": "-", "color": "C0", "label": "optimal isolator"},
    "hybrid": {"ls": (0, (3, 1, 1, 1, 1, 1)), "color": "C5", "label": "hybrid", "lw": 1.6},
    "cubic": {"ls": ":", "color": "C3", "label": "cubic isolator", "lw": 1.8},
    "budget_optimal": {"ls": "-", "color": "C6", "label": "budget-optimal", "lw": 2.2},
    "fsm": {"ls": "-.", "color": "C2", "label": "optimal isolator + FSM"},
}


def configuration_style(name: str, labels: Mapping[str, str] | None = None) -> dict[str, Any]:
    """The line style of a configuration (:data:`CONFIGURATION_STYLES`), its legend label
    from ``labels`` when given there."""
    style = dict(CONFIGURATION_STYLES.get(name, {"label": name}))
    if labels is not None and name in labels:
        style["label"] = labels[name]
    return style


def add_caption(fig: Figure, lines: Sequence[str], *, fontsize: float = 7.0) -> Figure:
    """Write a caption under the figure's title (at its top without one): each of
    ``lines`` re-wrapped to the figure's width; the figure grows by the caption's height,
    every axes keeping its size and its place from the bottom edge.

    Parameters
    ----------
    fig : Figure
    lines : sequence of str
        The caption's paragraphs.
    fontsize : float
        Points.

    Returns
    -------
    Figure
        ``fig``.
    """
    import textwrap

    w, h = fig.get_size_inches()
    chars = max(40, int(w * 72.0 / (0.62 * fontsize)) - 4)
    wrapped: list[str] = []
    for line in lines:
        wrapped.extend(textwrap.wrap(" ".join(line.split()), width=chars) or [""])
    line_in = 1.3 * fontsize / 72.0
    extra = line_in * len(wrapped) + 0.1  # inches: the lines and a gap below them
    title = 0.45 if fig.get_suptitle() else 0.0  # the suptitle moves up into the band
    boxes = [(ax, ax.get_position()) for ax in fig.axes]
    fig.set_size_inches(w, h + extra)
    r = h / (h + extra)
    for ax, b in boxes:
        ax.set_position((b.x0, b.y0 * r, b.width, b.height * r))
    top = 1.0 - (0.05 + title) / (h + extra)
    fig.text(
        0.5,
        top,
        "\n".join(wrapped),
        ha="center",
        va="top",
        fontsize=fontsize,
        color="0.2",
        gid="caption",
    )
    return fig


#: The style of the vertical lines that mark resonances on the panels.
MARK_STYLE: Mapping[str, Any] = {"color": "0.45", "lw": 0.8, "ls": (0, (2, 2))}

_PANEL_TITLES = {
    "tx": "a) translation along x",
    "ty": "b) translation along y",
    "rx": "c) rotation about x",
    "ry": "d) rotation about y",
    "tz": "e) translation along z",
    "rz": "f) rotation about z",
}


def plot_los_panels(
    los: LineOfSight,
    *,
    cases: Sequence[str] = ("tx", "ty", "rx", "ry", "tz", "rz"),
    configurations: Sequence[str] | None = None,
    annotate: Mapping[str, float] | None = None,
    unit: str = "arcsec",
    floor: float | None = None,
    labels: Mapping[str, str] | None = None,
) -> Figure:
    """Six log-log panels of the line-of-sight magnitude, one per load case (note Fig. 5).

    Parameters
    ----------
    los : LineOfSight
    cases : sequence of str
        Panel order (the note's a-f order by default).
    configurations : sequence of str, optional
        Curves to draw (all by default).
    annotate : mapping, optional
        ``{label: frequency_hz}`` of resonances to mark: a thin vertical line on every
        panel, the frequency written above the panel's top edge (clear of the curves)
        and the label in the legend.
    unit : {"arcsec", "um"}
        Line of sight in object space, or image motion on the detector.
    floor : float, optional
        The lowest value shown; the z and rz cases have (numerically) zero line of
        sight and are drawn at the floor with a note. Defaults to 1e-9 of the largest
        value.
    labels : mapping, optional
        ``{configuration: legend label}`` instead of :data:`CONFIGURATION_STYLES`'.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from hexiso.core.plotstyle import fixed_layout

    confs = list(configurations or los.configurations)
    fig = new_figure(figsize=(11.0, 11.5))
    axes = fig.subplots(3, 2, sharex=True)
    fixed_layout(fig, left=0.8, right=0.15, bottom=1.0, top=0.88, wspace=0.85, hspace=0.6)
    get = los.los_arcsec if unit == "arcsec" else los.image_motion_um
    ylabel = "LOS (arcsec)" if unit == "arcsec" else "image motion (um)"
    top = max(float(np.max(get(c, k))) for c in cases for k in confs)
    lo = floor if floor is not None else top * 1e-9
    for ax, case in zip(axes.ravel(), cases, strict=False):
        curves = [(k, get(case, k)) for k in confs]
        _los_panel(ax, los, case, curves, lo, annotate or {}, labels)
        ax.set_ylabel(ylabel)
    for ax in axes[-1]:
        ax.set_xlabel("frequency (Hz)")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncols=3, fontsize=8)
    fig.suptitle("Line of sight under harmonic base acceleration (cf. note Fig. 5)")
    return fig


def plot_cumulative_jitter(
    frequencies_hz: np.ndarray,
    cumulative: Mapping[str, np.ndarray],
    *,
    requirement: float | None = None,
    ax: Axes | None = None,
) -> tuple[Figure | SubFigure, Axes]:
    """Cumulative RMS line of sight against frequency, with the requirement.

    Parameters
    ----------
    frequencies_hz : (N,) ndarray
    cumulative : mapping
        ``{configuration: (N,) cumulative RMS, arcsec}``.
    requirement : float, optional
        The jitter requirement, arcsec (a horizontal line).
    ax : Axes, optional

    Returns
    -------
    (Figure, Axes)
        A new Figure when ``ax`` is None, else ``ax.figure`` (a Figure or SubFigure).
    """
    from hexiso.core.plotstyle import engineering_grid, log_axis

    fig, ax = axes_or_new(ax, (7.5, 4.8))
    f = np.asarray(frequencies_hz, float)
    for k, y in cumulative.items():
        ax.semilogx(f, y, **CONFIGURATION_STYLES.get(k, {"label": k}))
    ax.set_yscale("log")
    started = [np.flatnonzero(np.asarray(y) > 0) for y in cumulative.values()]
    first = min((int(i[0]) for i in started if i.size), default=0)
    if 0 < first < f.size - 1:  # below the PSD's first frequency every curve is 0
        ax.set_xlim(f[first - 1], f[-1])
    if requirement is not None:
        _requirement_line(ax, requirement, f, cumulative)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("cumulative RMS LOS (arcsec)")
    log_axis(ax.xaxis)
    log_axis(ax.yaxis)
    engineering_grid(ax)
    ax.legend(fontsize=8, loc="best")
    return fig, ax


#: The style of the requirement: a colour no configuration has, solid and heavy, with
#: the region above it shaded (configurations are dashed, solid, dotted, dash-dot).
REQUIREMENT_STYLE: Mapping[str, Any] = {"color": "tab:purple", "lw": 2.2, "ls": "-"}


def _requirement_line(
    ax: Axes, requirement: float, f: np.ndarray, curves: Mapping[str, np.ndarray]
) -> None:
    """The requirement as a heavy purple line labelled on the line, the region above
    it shaded; the label goes where the curves are farthest from the line."""
    label = f"requirement {requirement:g} arcsec"
    ylim = ax.get_ylim()
    ax.axhline(requirement, label=label, zorder=1.5, gid="requirement", **REQUIREMENT_STYLE)
    ax.axhspan(
        requirement, max(ylim[1], requirement) * 1e3, color="tab:purple", alpha=0.06, lw=0, zorder=0
    )
    ax.set_ylim(min(ylim[0], requirement / 3), max(ylim[1], requirement * 3))
    ax.text(
        _label_position(ax, requirement, f, curves),
        requirement * 1.12,
        f"{label} (shaded above: not met)",
        transform=ax.get_yaxis_transform(),
        color="tab:purple",
        fontsize=8,
        va="bottom",
        ha="left",
        gid="requirement-label",
    )


def _label_position(
    ax: Axes, level: float, f: np.ndarray, curves: Mapping[str, np.ndarray]
) -> float:
    """Where (axes fraction, left end) a label of 40 % of the width just above ``level``
    is farthest, in decades, from every curve."""
    lo, hi = (np.log10(v) for v in ax.get_xlim())
    lf = np.log10(np.maximum(f, 1e-300))
    best, where = -np.inf, 0.02
    for a in np.linspace(0.02, 0.58, 15):
        inside = (lf >= lo + a * (hi - lo)) & (lf <= lo + (a + 0.4) * (hi - lo))
        if not inside.any():
            continue
        gap = min(
            (
                float(np.min(np.abs(np.log10(np.maximum(y[inside], 1e-300)) - np.log10(level))))
                for y in (np.asarray(c, float) for c in curves.values())
            ),
            default=np.inf,
        )
        if gap > best:
            best, where = gap, float(a)
    return where


def _mark_frequencies(ax: Axes, annotate: Mapping[str, float]) -> None:
    """Thin vertical lines at the marked frequencies, labelled above the axes' top edge
    (outside the curves) with the frequency; the full labels go to the legend."""
    if not annotate:
        return
    for label, fr in annotate.items():
        ax.axvline(fr, label=label, gid=f"mark:{label}", **MARK_STYLE)
    from matplotlib.ticker import NullLocator

    top = ax.secondary_xaxis("top")
    top.set_xticks(list(annotate.values()), [f"{fr:.0f} Hz" for fr in annotate.values()])
    top.xaxis.set_minor_locator(NullLocator())
    top.tick_params(labelsize=7, colors="0.35", length=3)
    top.spines["top"].set_visible(False)  # the panel's own top spine is drawn


def _los_panel(
    ax: Axes,
    los: LineOfSight,
    case: str,
    curves: Sequence[tuple[str, np.ndarray]],
    lo: float,
    annotate: Mapping[str, float],
    labels: Mapping[str, str] | None = None,
) -> None:
    """One panel of :func:`plot_los_panels`: the curves of one load case above ``lo``."""
    from hexiso.core.plotstyle import fixed_title, log_axis

    f = los.frequencies_hz
    small = True
    for k, y in curves:
        if np.max(y) > 10 * lo:
            small = False
        ax.loglog(f, np.maximum(y, lo), **configuration_style(k, labels))
    if small:
        ax.text(
            0.5,
            0.5,
            "no line of sight (below the floor:\nsymmetry about the axis)",
            transform=ax.transAxes,
            ha="center",
            va="center",
            fontsize=9,
        )
    _mark_frequencies(ax, annotate)
    amp = next((c for c in los.cases if c.name == case), None)
    title = _PANEL_TITLES.get(case, case)
    if amp is not None:
        title += f" ({amp.amplitude:g} {amp.unit})"
    # Above the tick labels of the marked frequencies on the top edge, if any.
    fixed_title(ax, title, fontsize=10, pad=16.0 if annotate else None)
    ax.set_ylim(bottom=lo, top=None if not small else lo * 100)
    # A few decades per tick: laying out hundreds of minor log ticks would cost
    # seconds per figure and add nothing to a curve spanning ten decades.
    log_axis(ax.yaxis, numticks=7, minor=False)
    log_axis(ax.xaxis, numticks=6, minor=False)
    ax.grid(True, which="major", lw=0.3, alpha=0.5)
