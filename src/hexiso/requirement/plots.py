"""The trade-off front of a design to the requirement; returns the figure, never shows it."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from hexiso.requirement.evaluate import Evaluation

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_front"]


def plot_front(
    front: Sequence[Evaluation],
    marks: Mapping[str, Evaluation],
    requirement_arcsec: float,
    label: str = "front: the optimum per lowest-mode bound",
    others: Sequence[Evaluation] = (),
    others_label: str = "",
) -> Figure:
    """The worst-case RMS line of sight (arcsec, log) against the lowest isolator mode
    (Hz, log): the designs of ``front`` joined (``label``: the optimum for each lower bound
    of the lowest mode, or the sampled designs none beats on both), ``others`` as grey
    dots (``others_label``), the designs of ``marks`` (name: evaluation) marked, the
    requirement drawn."""
    from matplotlib.figure import Figure

    from hexiso.core.plotstyle import engineering_grid, fixed_layout, fixed_title, log_axis

    fig = Figure(figsize=(7.0, 5.0))
    ax = fig.subplots()
    fixed_layout(fig, left=0.85, right=0.25, bottom=0.6, top=0.45)
    f = [e.lowest_isolator_hz for e in front]
    w = [e.worst_los_arcsec for e in front]
    if others:
        ax.loglog([e.lowest_isolator_hz for e in others], [e.worst_los_arcsec for e in others],
                  ".", color="0.6", ms=5, label=others_label)  # fmt: skip
    if front:
        ax.loglog(f, w, "o-", color="C0", ms=4, label=label)
    for (name, e), m in zip(marks.items(), "*DPXsv", strict=False):
        ax.loglog([e.lowest_isolator_hz], [e.worst_los_arcsec], m, ms=10, mec="k", label=name)
    ax.axhline(requirement_arcsec, color="tab:purple", lw=2.0,
               label=f"requirement {requirement_arcsec:g} arcsec")  # fmt: skip
    ax.set_xlabel("lowest isolator mode (Hz)")
    ax.set_ylabel("worst-case RMS line of sight (arcsec)")
    log_axis(ax.yaxis)
    lo, hi = ax.get_xlim()  # a view of a decade or less: plain numbers on the usual ticks
    ticks = [v for v in (0.1, 0.2, 0.3, 0.5, 1, 2, 3, 5, 10, 20, 30, 50, 100) if lo <= v <= hi]
    ax.set_xticks(ticks, labels=[f"{v:g}" for v in ticks])
    ax.set_xlim(lo, hi)
    engineering_grid(ax)
    ax.legend(fontsize="small")
    fixed_title(ax, "Worst case against the lowest isolator mode (the isolation / attitude trade)")
    return fig
