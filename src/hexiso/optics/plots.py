"""Plots of the line-of-sight analysis: the six panels of note Fig. 5 and the RMS curve.

Functions return the figure (and axes); none calls ``plt.show()``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from hexiso.response.plots import axes_or_new, new_figure

if TYPE_CHECKING:
    from hexiso.optics.coupled import LineOfSight

__all__ = ["CONFIGURATION_STYLES", "plot_cumulative_jitter", "plot_los_panels"]

#: Line styles as in note Fig. 5: dashed without isolator, solid with the optimal
#: isolator, dotted with the cubic one; dash-dot for the optimal isolator with an FSM.
CONFIGURATION_STYLES: Mapping[str, dict[str, Any]] = {
    "none": {"ls": "--", "color": "0.25", "label": "no isolator"},
    "optimal": {"ls": "-", "color": "C0", "label": "optimal isolator"},
    "cubic": {"ls": ":", "color": "C3", "label": "cubic isolator", "lw": 1.8},
    "fsm": {"ls": "-.", "color": "C2", "label": "optimal isolator + FSM"},
}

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
) -> Any:
    """Six log-log panels of the line-of-sight magnitude, one per load case (note Fig. 5).

    Parameters
    ----------
    los : LineOfSight
    cases : sequence of str
        Panel order (the note's a-f order by default).
    configurations : sequence of str, optional
        Curves to draw (all by default).
    annotate : mapping, optional
        ``{label: frequency_hz}`` of resonances to mark with a vertical line.
    unit : {"arcsec", "um"}
        Line of sight in object space, or image motion on the detector.
    floor : float, optional
        The lowest value shown; the z and rz cases have (numerically) zero line of
        sight and are drawn at the floor with a note. Defaults to 1e-9 of the largest
        value.

    Returns
    -------
    matplotlib.figure.Figure
    """
    confs = list(configurations or los.configurations)
    fig = new_figure(figsize=(11.0, 11.5), layout="constrained")
    axes = fig.subplots(3, 2, sharex=True)
    get = los.los_arcsec if unit == "arcsec" else los.image_motion_um
    ylabel = "LOS (arcsec)" if unit == "arcsec" else "image motion (um)"
    top = max(float(np.max(get(c, k))) for c in cases for k in confs)
    lo = floor if floor is not None else top * 1e-9
    for ax, case in zip(axes.ravel(), cases, strict=False):
        _los_panel(ax, los, case, [(k, get(case, k)) for k in confs], lo, annotate or {})
        ax.set_ylabel(ylabel)
    for ax in axes[-1]:
        ax.set_xlabel("frequency (Hz)")
    axes[0, 0].legend(fontsize=8, loc="lower left")
    fig.suptitle("Line of sight under harmonic base acceleration (cf. note Fig. 5)")
    return fig


def plot_cumulative_jitter(
    frequencies_hz: np.ndarray,
    cumulative: Mapping[str, np.ndarray],
    *,
    requirement: float | None = None,
    ax: Any = None,
) -> tuple[Any, Any]:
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
    """
    fig, ax = axes_or_new(ax, (7.5, 4.8))
    for k, y in cumulative.items():
        ax.semilogx(frequencies_hz, y, **CONFIGURATION_STYLES.get(k, {"label": k}))
    if requirement is not None:
        ax.axhline(
            requirement,
            color="k",
            lw=1.0,
            ls=(0, (5, 2)),
            label=f"requirement {requirement:g} arcsec",
        )
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("cumulative RMS LOS (arcsec)")
    ax.set_yscale("log")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=8)
    return fig, ax


def _los_panel(
    ax: Any,
    los: LineOfSight,
    case: str,
    curves: Sequence[tuple[str, np.ndarray]],
    lo: float,
    annotate: Mapping[str, float],
) -> None:
    """One panel of :func:`plot_los_panels`: the curves of one load case above ``lo``."""
    from matplotlib.ticker import LogLocator, NullLocator

    f = los.frequencies_hz
    small = True
    for k, y in curves:
        if np.max(y) > 10 * lo:
            small = False
        ax.loglog(f, np.maximum(y, lo), **CONFIGURATION_STYLES.get(k, {"label": k}))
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
    for label, fr in annotate.items():
        ax.axvline(fr, color="0.6", lw=0.7, ls=(0, (2, 3)))
        ax.text(
            fr,
            0.02,
            f" {label}",
            rotation=90,
            transform=ax.get_xaxis_transform(),
            fontsize=7,
            color="0.35",
            va="bottom",
        )
    amp = next((c for c in los.cases if c.name == case), None)
    title = _PANEL_TITLES.get(case, case)
    if amp is not None:
        title += f" ({amp.amplitude:g} {amp.unit})"
    ax.set_title(title, fontsize=10)
    ax.set_ylim(bottom=lo, top=None if not small else lo * 100)
    # A few decades per tick: laying out hundreds of minor log ticks would cost
    # seconds per figure and add nothing to a curve spanning ten decades.
    ax.yaxis.set_major_locator(LogLocator(base=10.0, numticks=7))
    ax.yaxis.set_minor_locator(NullLocator())
    ax.xaxis.set_major_locator(LogLocator(base=10.0, numticks=6))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.grid(True, which="major", lw=0.3, alpha=0.5)
