"""Plots of frequency responses: transmissibility (diagonal or 6x6 grid), cumulative RMS.

Every function takes ``ax=None`` (a new figure is made) and returns the figure and the
axes; none calls ``plt.show()``. Write them with
:func:`hexiso.infra.output.write_figure_atomic`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure
    from matplotlib.lines import Line2D

    from hexiso.response.frf import FrequencyResponse, ResponseSummary
    from hexiso.response.random import RandomResponse

__all__ = [
    "COINCIDENCE_RTOL",
    "axes_or_new",
    "coincident_curves",
    "new_figure",
    "plot_cumulative_rms",
    "plot_transmissibility",
    "plot_transmissibility_grid",
]


#: Relative tolerance under which two curves count as one (round-off of a symmetric design
#: is about 1e-13; a visible difference on a log plot is about 1e-2).
COINCIDENCE_RTOL = 1e-6


def coincident_curves(curves: ArrayLike, rtol: float = COINCIDENCE_RTOL) -> list[tuple[int, ...]]:
    """Group the columns of ``curves`` that are equal over the whole grid.

    Columns j and k coincide when ``|c_j - c_k| <= rtol * max(|c_j|, |c_k|)`` at every
    row (both zero counts as equal). The grouping takes each column in order into the
    first earlier group whose first column it coincides with.

    Parameters
    ----------
    curves : (N, m) array_like
        One curve per column over a common grid of N points (a magnitude, any unit).
    rtol : float
        Relative tolerance, >= 0.

    Returns
    -------
    list of tuple of int
        The groups in order of their first column, each ascending; a column that
        coincides with no other is a group of one. For the transmissibility of a
        design with three-fold symmetry: ``[(0, 1), (2,), (3, 4), (5,)]`` (x = y, rx = ry).
    """
    c = np.abs(np.asarray(curves)).astype(float)  # magnitudes, also of complex curves
    if c.ndim != 2:
        raise InputError("curves", c.shape, "an (N, m) array")
    groups: list[list[int]] = []
    for j in range(c.shape[1]):
        for g in groups:
            a, b = c[:, g[0]], c[:, j]
            if np.all(np.abs(a - b) <= rtol * np.maximum(a, b)):
                g.append(j)
                break
        else:
            groups.append([j])
    return [tuple(g) for g in groups]


def new_figure(
    *,
    figsize: tuple[float, float] | None = None,
    layout: Literal["constrained", "compressed", "tight"] | None = None,
) -> Figure:
    """A pyplot-free matplotlib Figure: no global state, any backend (PNG through Agg).

    Parameters
    ----------
    figsize : (2,) tuple of float, optional
        Width and height, inches (matplotlib's default when not given).
    layout : {"constrained", "compressed", "tight"}, optional
        The layout engine (none when not given).
    """
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout=layout)


@overload
def axes_or_new(ax: None, figsize: tuple[float, float]) -> tuple[Figure, Axes]: ...
@overload
def axes_or_new(ax: Axes, figsize: tuple[float, float]) -> tuple[Figure | SubFigure, Axes]: ...
def axes_or_new(ax: Axes | None, figsize: tuple[float, float]) -> tuple[Figure | SubFigure, Axes]:
    """``(ax.figure, ax)``, or a new constrained-layout figure of ``figsize`` (inches)
    with one axes when ``ax`` is None."""
    if ax is not None:
        return ax.figure, ax
    fig = new_figure(figsize=figsize, layout="constrained")
    return fig, fig.add_subplot()


@overload
def plot_transmissibility(
    response: FrequencyResponse,
    ax: None = None,
    *,
    summary: ResponseSummary | None = None,
    frobenius: bool = True,
    title: str | None = None,
) -> tuple[Figure, Axes]: ...
@overload
def plot_transmissibility(
    response: FrequencyResponse,
    ax: Axes,
    *,
    summary: ResponseSummary | None = None,
    frobenius: bool = True,
    title: str | None = None,
) -> tuple[Figure | SubFigure, Axes]: ...
def plot_transmissibility(
    response: FrequencyResponse,
    ax: Axes | None = None,
    *,
    summary: ResponseSummary | None = None,
    frobenius: bool = True,
    title: str | None = None,
) -> tuple[Figure | SubFigure, Axes]:
    """The diagonal transmissibility |T_ii(f)| on log-log axes, resonances marked.

    Curves that coincide over the grid (:func:`coincident_curves`: x and y, rx and ry of
    a symmetric design) are drawn the later dashed over the first, each in its colour,
    under one legend entry ``"x = y"``.

    Parameters
    ----------
    response : FrequencyResponse
    ax : matplotlib Axes, optional
    summary : ResponseSummary, optional
        Its peaks are marked (computed when not given).
    frobenius : bool
        Also draw ||T||_F / sqrt(6) (dashed).
    title : str, optional

    Returns
    -------
    (Figure, Axes)
        A new Figure when ``ax`` is None, else ``ax.figure`` (a Figure or SubFigure).
    """
    from matplotlib.legend_handler import HandlerTuple

    from hexiso.core.plotstyle import engineering_grid, log_axis

    fig, ax = axes_or_new(ax, (7.5, 5.0))
    f = response.frequencies_hz
    diag = np.abs(response.diagonal())
    s = summary if summary is not None else response.summary()
    names = response.input_labels[: diag.shape[1]]
    handles: list[Line2D | tuple[Line2D, ...]] = []
    labels: list[str] = []
    for group in coincident_curves(diag):
        # Coincident curves (x = y of a symmetric design): the later ones dashed over the
        # first, in their own colours, one legend entry "x = y" showing both line styles.
        lines = []
        for k, j in enumerate(group):
            (line,) = ax.loglog(f, diag[:, j], lw=1.3, ls="-" if k == 0 else (0, (4, 4)))
            a = s.axes[j]
            ax.plot(a.peak_frequency_hz, a.peak_magnitude, "o", color=line.get_color(), ms=4)
            lines.append(line)
        handles.append(tuple(lines) if len(lines) > 1 else lines[0])
        labels.append(" = ".join(names[j] for j in group))
    if frobenius:
        (line,) = ax.loglog(f, response.frobenius(), "k--", lw=1.0)
        handles.append(line)
        labels.append("||T||_F/sqrt(6)")
    for fn in response.natural_frequencies_hz:
        if f[0] <= fn <= f[-1]:
            ax.axvline(fn, color="0.8", lw=0.7, zorder=0)
    ax.axhline(1.0, color="0.5", lw=0.7, ls=":")
    ax.set_xlabel("frequency (Hz)")
    what = "force transmissibility" if response.kind == "payload-force" else "transmissibility"
    ax.set_ylabel(f"|{what}|")
    ax.set_title(title or f"{what} (diagonal; dots: peaks, grey: natural frequencies)")
    log_axis(ax.xaxis)
    log_axis(ax.yaxis)
    engineering_grid(ax)
    ax.legend(handles, labels, fontsize=8, ncol=2, handler_map={tuple: HandlerTuple(ndivide=1)})
    return fig, ax


def plot_transmissibility_grid(
    response: FrequencyResponse, *, title: str | None = None
) -> tuple[Figure, NDArray[np.object_]]:
    """The full p x m grid of |T_ij(f)|, one log-log panel per term.

    Returns
    -------
    (Figure, (p, m) ndarray of Axes)
    """
    from hexiso.core.plotstyle import log_axis

    p, m = response.values.shape[1:]
    fig = new_figure(figsize=(2.0 * m, 1.6 * p))
    axes = fig.subplots(p, m, sharex=True, squeeze=False)
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.05, top=0.92, wspace=0.35, hspace=0.3)
    f = response.frequencies_hz
    mag = response.magnitude
    floor = 1e-12 * float(np.max(mag)) if mag.size else 0.0
    fn = [x for x in response.natural_frequencies_hz if f[0] <= x <= f[-1]]
    for i in range(p):
        for j in range(m):
            ax = axes[i, j]
            y = mag[:, i, j]
            ax.set_xscale("log")
            if np.max(y) > floor:
                # Terms at round-off level are left blank (they are zero by symmetry).
                ax.set_yscale("log")
                ax.plot(f, np.where(y > floor, y, np.nan), lw=1.0)
                ax.set_ylim(
                    max(float(np.min(y[y > floor])), float(np.max(y)) * 1e-8) / 2,
                    float(np.max(y)) * 2,
                )
                log_axis(ax.yaxis, numticks=4, minor=False)
            else:
                ax.text(0.5, 0.5, "0", transform=ax.transAxes, ha="center", va="center")
                ax.set_yticks([])
            for x in fn:
                ax.axvline(x, color="0.85", lw=0.6, zorder=0)
            log_axis(ax.xaxis, numticks=4, minor=False)
            ax.tick_params(labelsize=6)
            if i == 0:
                ax.set_title(f"in {response.input_labels[j]}", fontsize=8)
            if j == 0:
                ax.set_ylabel(f"out {response.output_labels[i]}", fontsize=8)
    fig.suptitle(title or "transmissibility |T_ij| (rows: outputs, columns: inputs)")
    return fig, axes


@overload
def plot_cumulative_rms(
    random: RandomResponse, ax: None = None, *, title: str | None = None
) -> tuple[Figure, Axes]: ...
@overload
def plot_cumulative_rms(
    random: RandomResponse, ax: Axes, *, title: str | None = None
) -> tuple[Figure | SubFigure, Axes]: ...
def plot_cumulative_rms(
    random: RandomResponse, ax: Axes | None = None, *, title: str | None = None
) -> tuple[Figure | SubFigure, Axes]:
    """The cumulative RMS of each output against frequency (log x).

    Returns
    -------
    (Figure, Axes)
        A new Figure when ``ax`` is None, else ``ax.figure`` (a Figure or SubFigure).
    """
    from hexiso.core.plotstyle import engineering_grid, log_axis

    fig, ax = axes_or_new(ax, (7.5, 4.5))
    f = random.frequencies_hz
    for j, name in enumerate(random.output_labels):
        if np.any(random.cumulative_rms[:, j] > 0):
            ax.semilogx(f, random.cumulative_rms[:, j], label=f"{name} ({random.rms[j]:.3g})")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("cumulative RMS acceleration (m/s^2, rad/s^2)")
    ax.set_title(title or "cumulative RMS of the payload acceleration")
    log_axis(ax.xaxis)
    engineering_grid(ax)
    ax.legend(fontsize=8)
    return fig, ax
