"""The mirrors' deformation in the telescope's first modes; returns the figure, never
shows it."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["plot_mode_deformation"]


def plot_mode_deformation(
    shapes: Mapping[str, tuple[NDArray[np.float64], NDArray[np.float64]]],
    frequencies_hz: Sequence[float],
) -> Figure:
    """Each mirror (a row) in each of the first modes (a column): its surface nodes at
    their (x, y) (mm), coloured by the sag error with the rigid-body fit removed, each mode
    scaled to its largest magnitude over the mirrors (-1 to 1: the shape, not the size;
    a mode's scale is arbitrary).

    Parameters
    ----------
    shapes : mapping of str to ((n, 2) ndarray, (n, k) ndarray)
        Per mirror, its nodes' (x, y) (m) and each mode's sag error (any unit).
    frequencies_hz : sequence of float
        The modes' frequencies, Hz (k of them).
    """
    from matplotlib.figure import Figure

    names = list(shapes)
    k = next(iter(shapes.values()))[1].shape[1]
    fig = Figure(figsize=(2.4 * k + 1.0, 2.4 * len(names) + 0.6))
    axes = np.atleast_2d(fig.subplots(len(names), k, squeeze=False))
    scale = [max(float(np.abs(shapes[n][1][:, i]).max()) for n in names) or 1.0 for i in range(k)]
    image = None
    for r, name in enumerate(names):
        xy, e = shapes[name]
        for i in range(k):
            ax = axes[r, i]
            image = ax.scatter(1e3 * xy[:, 0], 1e3 * xy[:, 1], c=e[:, i] / scale[i], s=14,
                               cmap="RdBu_r", vmin=-1.0, vmax=1.0)  # fmt: skip
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            if r == 0:
                ax.set_title(f"mode {i + 1}, {frequencies_hz[i]:.4g} Hz", fontsize=9)
            if i == 0:
                ax.set_ylabel(name, fontsize=9)
    if image is not None:
        bar = fig.colorbar(image, ax=axes.ravel().tolist(), shrink=0.8)
        bar.set_label("sag error, rigid fit removed (per mode, -1 to 1)")
    return fig
