"""Pictures of the telescope mesh and its mode shapes (matplotlib; no plt.show())."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["boundary_faces", "plot_mesh"]


def boundary_faces(tets: NDArray[np.int64], tet_part: NDArray[np.int64]) -> tuple[NDArray, NDArray]:
    """Triangles on the outside of a tetrahedral mesh (and between parts) and their parts.

    Returns
    -------
    faces : (k, 3) ndarray of int
    part : (k,) ndarray of int
    """
    f = np.concatenate(
        [tets[:, [0, 1, 2]], tets[:, [0, 1, 3]], tets[:, [0, 2, 3]], tets[:, [1, 2, 3]]]
    )
    part = np.tile(tet_part, 4)
    key = np.sort(f, axis=1)
    _, idx, counts = np.unique(key, axis=0, return_index=True, return_counts=True)
    once = idx[counts == 1]
    return f[once], part[once]


def plot_mesh(
    model: Any, ax: Any = None, *, mode: NDArray | None = None, scale: float = 0.0
) -> Any:
    """Draw the outer surface of the mesh coloured by part, optionally deformed by a mode.

    Parameters
    ----------
    model : TelescopeModel
    ax : matplotlib 3D Axes, optional
    mode : (ndof,) ndarray, optional
        A displacement field to add, multiplied by ``scale`` (m per unit).

    Returns
    -------
    ax
    """
    from matplotlib import colormaps
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if ax is None:
        fig = Figure(figsize=(7, 7))
        ax = fig.add_subplot(projection="3d")
    p = np.array(model.mesh.nodes, dtype=float)
    if mode is not None:
        p = p + scale * mode[model.assembly.vertex_dofs]
    faces, part = boundary_faces(model.mesh.tets, model.mesh.tet_part)
    cmap = colormaps["tab10"]
    col = Poly3DCollection(
        p[faces], facecolors=cmap(part % 10), edgecolors="k", linewidths=0.1, alpha=1.0
    )
    ax.add_collection3d(col)
    lo, hi = p.min(axis=0), p.max(axis=0)
    c, r = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo))
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_xlabel("x, m")
    ax.set_ylabel("y, m")
    ax.set_zlabel("z, m")
    handles = [
        Rectangle((0, 0), 1, 1, color=cmap(i % 10)) for i in range(len(model.mesh.part_names))
    ]
    ax.legend(handles, model.mesh.part_names, loc="upper left", fontsize=7)
    return ax
