"""Contour plots of design maps (matplotlib; no window is ever opened)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from hexiso.design.maps import DesignMap
from hexiso.design.problem import UNITS

__all__ = ["plot_design_map"]


def plot_design_map(
    dmap: DesignMap,
    ax: Any = None,
    *,
    optimum: Mapping[str, float] | None = None,
    marks: Mapping[str, Mapping[str, float]] | None = None,
    title: str = "",
) -> tuple[Any, Any]:
    """kappa contours over two design variables, with the optimum and other designs marked.

    Parameters
    ----------
    dmap : DesignMap
    ax : matplotlib Axes, optional
        Drawn into when given; otherwise a new figure (Agg canvas) is made.
    optimum : mapping, optional
        The optimum's design (needs the map's two variable names).
    marks : mapping of label to design, optional
        Other designs to mark (e.g. the note's Table 1 designs); those lacking one of the
        two variables are skipped.
    title : str

    Returns
    -------
    fig, ax
        The figure and axes; the caller saves or shows them.

    Notes
    -----
    A dashed contour marks kappa = f_hi/f_lo, the largest kappa the band can hold.
    """
    if ax is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(7.0, 5.6), layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    _contours(fig, ax, dmap)
    for label, d in (marks or {}).items():
        if dmap.x_name in d and dmap.y_name in d:
            ax.plot(d[dmap.x_name], d[dmap.y_name], "s", mfc="none", mec="tab:red", ms=8)
            ax.annotate(
                label,
                (d[dmap.x_name], d[dmap.y_name]),
                xytext=(5, 5),
                textcoords="offset points",
                color="tab:red",
                fontsize=8,
            )
    if optimum is not None:
        ax.plot(
            optimum[dmap.x_name],
            optimum[dmap.y_name],
            "*",
            color="tab:orange",
            ms=14,
            mec="k",
            label="optimum",
        )
        ax.legend(loc="best", fontsize=8)
    ax.set_xlabel(f"{dmap.x_name} ({UNITS[dmap.x_name]})")
    ax.set_ylabel(f"{dmap.y_name} ({UNITS[dmap.y_name]})")
    ax.set_title(title or "kappa; others at the optimum; dashed: kappa = f_hi/f_lo")
    return fig, ax


def _contours(fig: Any, ax: Any, dmap: DesignMap) -> None:
    """Filled kappa contours (clipped at 3 kappa_min) and the dashed band-ratio contour."""
    K = np.ma.masked_invalid(dmap.kappa)
    if K.count() == 0:
        ax.text(0.5, 0.5, "no feasible design in this plane", ha="center", transform=ax.transAxes)
    else:
        kmin = float(K.min())
        kmax = float(min(K.max(), 3.0 * kmin))
        flat = kmax - kmin <= 1e-9 * kmin
        if flat:  # kappa constant over the plane (e.g. note-di): one colour band
            kmin, kmax = kmin * (1 - 1e-3), kmin * (1 + 1e-3)
        levels = np.linspace(kmin, kmax, 25)
        cs = ax.contourf(dmap.x, dmap.y, np.ma.clip(K, kmin, kmax), levels=levels, cmap="viridis_r")
        fig.colorbar(cs, ax=ax, label="kappa = f_max / f_min")
        if not flat:
            ax.contour(dmap.x, dmap.y, K, levels=10, colors="k", linewidths=0.4, alpha=0.5)
        if dmap.band_ratio is not None and kmin < dmap.band_ratio < float(K.max()):
            ax.contour(
                dmap.x,
                dmap.y,
                K,
                levels=[dmap.band_ratio],
                colors="w",
                linestyles="--",
                linewidths=1.2,
            )
