"""The figures of the report (pyplot-free matplotlib), from the typed step results."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexiso.study.steps.transmissibility import DOF

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from hexiso.design.maps import DesignMap
    from hexiso.isolator.model import Design
    from hexiso.optics.coupled import LineOfSight
    from hexiso.optics.jitter import RandomJitter
    from hexiso.response.frf import FrequencyResponse

__all__ = [
    "design_map_figure",
    "hexapod_figure",
    "los_figures",
    "plot_spectra",
    "plot_transmissibility_pair",
]

Array = NDArray[np.float64]


def plot_spectra(spectra: Mapping[str, Array]) -> Figure:
    """Natural frequencies of several designs as a strip chart (one row per design).

    Parameters
    ----------
    spectra : mapping of str to (n,) ndarray, Hz
        Frequencies per design label.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    from hexiso.core.plotstyle import fixed_layout, fixed_title, text_width

    fig = Figure(figsize=(7.5, 0.5 * len(spectra) + 1.4))
    ax = fig.add_subplot()
    # A fixed layout: the left margin holds the longest design name.
    left = 0.25 + text_width(spectra)
    fixed_layout(fig, left=left, right=0.15, bottom=0.5, top=0.35)
    ax.axvspan(1.0, 3.0, color="0.93", zorder=0, label="band 1-3 Hz")
    names = list(spectra)
    for i, name in enumerate(names):
        f = np.asarray(spectra[name], float)
        y = len(names) - 1 - i
        ax.plot([f.min(), f.max()], [y, y], color="0.6", lw=1.0, zorder=1)
        ax.plot(f, np.full_like(f, y), "|", ms=14, mew=2.0, color=f"C{i}", zorder=2)
        ax.text(f.max() + 0.04, y, f"kappa {f.max() / f.min():.3f}", va="center", fontsize=8)
    ax.set_yticks(range(len(names)), list(reversed(names)))
    ax.set_xlabel("natural frequency (Hz)")
    ax.set_xlim(0.5, 3.6)
    ax.set_ylim(-0.7, len(names) - 0.3)
    ax.grid(True, axis="x", alpha=0.3)
    fixed_title(ax, "Natural frequencies of the designs (rigid payload)")
    return fig


def plot_transmissibility_pair(
    responses: Mapping[str, FrequencyResponse], names: Mapping[str, str], f: Array
) -> Figure:
    """The diagonal transmissibility of the designs, one panel per DOF.

    Parameters
    ----------
    responses : mapping of str to FrequencyResponse
        By label (``design`` heavy dashed, ``adopted`` solid, ``cubic`` dotted).
    names : mapping of str to str
        The legend name of each label.
    f : (n,) ndarray, Hz

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    from hexiso.core.plotstyle import fixed_title, log_axis

    fig = Figure(figsize=(10.0, 6.0))
    axes = fig.subplots(2, 3, sharex=True)
    fig.subplots_adjust(left=0.07, right=0.985, bottom=0.09, top=0.9, wspace=0.25, hspace=0.25)
    styles: dict[str, dict[str, Any]] = {
        "design": {"ls": "--", "color": "C1", "lw": 1.8},
        "adopted": {"ls": "-", "color": "C0"},
        "hybrid": {"ls": (0, (3, 1, 1, 1, 1, 1)), "color": "C5", "lw": 1.6},
        "cubic": {"ls": ":", "color": "C3", "lw": 1.8},
    }
    for j, dof in enumerate(DOF):
        ax = axes.flat[j]
        for lab, T in responses.items():
            ax.loglog(f, np.abs(T.diagonal()[:, j]), label=names[lab], **styles.get(lab, {}))
        ax.axhline(1.0, color="0.6", lw=0.7)
        log_axis(ax.yaxis, numticks=6, minor=False)
        log_axis(ax.xaxis, numticks=6, minor=False)
        unit = "m/m" if j < 3 else "rad/rad"
        fixed_title(ax, f"{dof} ({unit})", fontsize=10)
        ax.grid(True, which="both", alpha=0.25)
        if j >= 3:
            ax.set_xlabel("frequency (Hz)")
        if j % 3 == 0:
            ax.set_ylabel("|T_ii|")
    axes.flat[0].legend(fontsize=8)
    fig.suptitle("Transmissibility, base motion at O_B to payload motion at O_P")
    return fig


def design_map_figure(
    name: str,
    dmap: DesignMap,
    optimum: Mapping[str, float],
    mark: Mapping[str, Mapping[str, float]],
) -> Figure:
    """A design map with its optimum (star) and one marked design (square).

    Parameters
    ----------
    name : str
        The problem's name (in the title).
    dmap : DesignMap
    optimum : mapping of str to float
        The optimum's design variables (SI units, deg).
    mark : mapping of str to mapping
        ``{label: design variables}`` of the marked design.
    """
    from hexiso.design.plots import VARIABLE_AXES, is_flat, plot_design_map

    sx, sy = VARIABLE_AXES[dmap.x_name].symbol, VARIABLE_AXES[dmap.y_name].symbol
    title = f"{name}: $\\kappa$ over {sx} and {sy}"
    if is_flat(dmap):
        title += ": constant, so the feasible region and what bounds it"
    fig, _ = plot_design_map(dmap, optimum=optimum, marks=mark, title=title)
    return fig


def hexapod_figure(design: Design, title: str) -> Figure:
    """The picture of a hexapod design (3-D and top views), its parameters as a subtitle.

    Parameters
    ----------
    design : Design
    title : str
    """
    from hexiso.design.plots import parameter_line
    from hexiso.isolator.plots import plot_hexapod

    params = design.hexapod.parameters
    values = {} if params is None else dict(params.as_dict())
    k = np.asarray(design.stiffness, float)
    if np.all(k == k[0]):
        values["stiffness"] = float(k[0])
    return plot_hexapod(design, title=title, subtitle=parameter_line(values))


def los_figures(
    los: LineOfSight, random: RandomJitter, annotate: Mapping[str, float], requirement_arcsec: float
) -> tuple[Figure, Figure]:
    """The line-of-sight panels (note Fig. 5) and the cumulative RMS jitter.

    Parameters
    ----------
    los : LineOfSight
    random : RandomJitter
    annotate : mapping of str to float
        Labelled frequencies marked on the panels, Hz.
    requirement_arcsec : float
        The RMS requirement drawn on the cumulative curve, arcsec.
    """
    from matplotlib.figure import Figure

    from hexiso.optics.plots import plot_cumulative_jitter, plot_los_panels

    fig = plot_los_panels(los, annotate=annotate)
    fig_rms, _ = plot_cumulative_jitter(
        random.frequencies_hz, random.cumulative_rms_arcsec, requirement=requirement_arcsec
    )
    if not isinstance(fig_rms, Figure):  # drawn without an axes: a figure of its own
        raise TypeError("the cumulative RMS was drawn into another figure")
    return fig, fig_rms
