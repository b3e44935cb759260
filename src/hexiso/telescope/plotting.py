"""Pictures of the telescope mesh and its mode shapes (matplotlib; no plt.show()).

Only the boundary triangles of the tetrahedral mesh are drawn (a few thousand at the
report's meshes), shaded by their orientation to a fixed light so that the 3-D form reads
without ParaView. Every function returns a pyplot-free ``matplotlib.figure.Figure`` (or
the axes it drew into).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    from mpl_toolkits.mplot3d.axes3d import Axes3D

    from hexiso.telescope.model import Modes, TelescopeModel

__all__ = [
    "DEFORMATION_FRACTION",
    "boundary_faces",
    "deformed_shape",
    "mode_displacements",
    "plot_mesh",
    "plot_mesh_views",
    "plot_mode_shapes",
]

Array = NDArray[np.float64]

#: Drawing scale: the pictures are in mm.
_MM = 1e3
#: Direction of the light that shades the faces (unit vector, {P} axes).
_LIGHT = np.array([-0.45, -0.6, 0.66]) / np.linalg.norm([-0.45, -0.6, 0.66])
#: Largest displacement drawn, as a fraction of the model's largest dimension.
DEFORMATION_FRACTION = 0.08


def boundary_faces(tets: NDArray[np.int64], tet_part: NDArray[np.int64]) -> tuple[NDArray, NDArray]:
    """Triangles on the outside of a tetrahedral mesh and the part of each.

    A face shared by two tetrahedra (inside a part, or between two conforming parts) is
    interior and left out.

    Parameters
    ----------
    tets : (M, 4) ndarray of int
        Vertex indices of each tetrahedron.
    tet_part : (M,) ndarray of int
        Part index of each tetrahedron.

    Returns
    -------
    faces : (k, 3) ndarray of int
        Vertex indices of each boundary triangle.
    part : (k,) ndarray of int
        The part of the tetrahedron each triangle belongs to.
    """
    f = np.concatenate(
        [tets[:, [0, 1, 2]], tets[:, [0, 1, 3]], tets[:, [0, 2, 3]], tets[:, [1, 2, 3]]]
    )
    part = np.tile(tet_part, 4)
    key = np.sort(f, axis=1)
    _, idx, counts = np.unique(key, axis=0, return_index=True, return_counts=True)
    once = idx[counts == 1]
    return f[once], part[once]


def mode_displacements(model: TelescopeModel, shape: Array) -> Array:
    """The vertex displacements of a mode shape, (nverts, 3), in the shape's unit.

    Parameters
    ----------
    model : TelescopeModel
    shape : (ndof,) ndarray
        A displacement field over the model's DOFs (e.g. a column of ``Modes.shapes``).
    """
    return np.asarray(np.asarray(shape, float)[model.assembly.vertex_dofs], float)


def deformed_shape(model: TelescopeModel, shape: Array) -> tuple[Array, Array]:
    """The mesh displaced by a mode shape as drawn, and the displacement magnitude.

    Parameters
    ----------
    model : TelescopeModel
    shape : (ndof,) ndarray
        A mode shape (any unit: it is scaled).

    Returns
    -------
    points : (nverts, 3) ndarray, m
        The vertices displaced so that the largest displacement is
        :data:`DEFORMATION_FRACTION` of the model's largest dimension.
    magnitude : (nverts,) ndarray
        |u| at each vertex divided by its largest (0 to 1).
    """
    p = np.asarray(model.mesh.nodes, float)
    u = mode_displacements(model, shape)
    mag = np.linalg.norm(u, axis=1)
    top = float(np.max(mag)) or 1.0
    size = float(np.max(p.max(axis=0) - p.min(axis=0)))
    return p + (DEFORMATION_FRACTION * size / top) * u, mag / top


def _shade(points: Array, faces: NDArray[np.int64]) -> Array:
    """Brightness of each face, 0.45 (edge on to the light) to 1 (facing it), (k,)."""
    tri = points[faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.linalg.norm(n, axis=1)
    norm[norm == 0] = 1.0
    return np.asarray(0.45 + 0.55 * np.abs(n @ _LIGHT) / norm)


def _set_box(ax: Axes3D, points_mm: Array) -> None:
    """Equal scales on the three axes around the points (mm), axis labels; at most five
    round ticks per axis (the tick labels of a 3-D axes are its dearest part to draw,
    and seven a side overlap)."""
    from matplotlib.ticker import MaxNLocator

    lo, hi = points_mm.min(axis=0), points_mm.max(axis=0)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(np.maximum(hi - lo, 1e-9)))
    ax.set_xlabel("x (mm)", fontsize=8)
    ax.set_ylabel("y (mm)", fontsize=8)
    ax.set_zlabel("z (mm)", fontsize=8)
    ax.tick_params(labelsize=7)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5, steps=[1, 2, 5, 10]))


def _surface(
    ax: Axes3D,
    points: Array,
    faces: NDArray[np.int64],
    rgba: Array,
    *,
    edgecolors: str | tuple[float, float, float, float],
    linewidths: float | None = None,
) -> Poly3DCollection:
    """Add the shaded triangles (points in m, drawn in mm) to a 3-D axes.

    ``edgecolors`` and ``linewidths`` (points; matplotlib's default when None) are the
    triangles' edges.
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    col = np.array(rgba, float)
    col[:, :3] *= _shade(points, faces)[:, None]
    # Rasterised in vector output: an SVG of thousands of triangles is megabytes.
    poly = Poly3DCollection(
        points[faces] * _MM,
        facecolors=col,
        rasterized=True,
        edgecolors=edgecolors,
        linewidths=linewidths,
    )
    ax.add_collection3d(poly)
    return poly


def plot_mesh(
    model: TelescopeModel,
    ax: Axes3D | None = None,
    *,
    mode: NDArray[np.float64] | None = None,
    scale: float = 0.0,
) -> Axes3D:
    """Draw the outer surface of the mesh coloured by part, optionally deformed by a mode.

    Parameters
    ----------
    model : TelescopeModel
    ax : matplotlib 3D Axes, optional
        Drawn into when given; else a new figure with one 3-D axes.
    mode : (ndof,) ndarray, optional
        A displacement field to add, multiplied by ``scale`` (m per unit).
    scale : float
        m per unit of ``mode``.

    Returns
    -------
    ax
        The 3-D axes (its collection holds one triangle per boundary face).
    """
    from matplotlib import colormaps
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    if ax is None:
        fig = Figure(figsize=(7, 7))
        ax = fig.add_subplot(projection="3d")
    p = np.array(model.mesh.nodes, dtype=float)
    if mode is not None:
        p = p + scale * mode_displacements(model, mode)
    faces, part = boundary_faces(model.mesh.tets, model.mesh.tet_part)
    cmap = colormaps["tab10"]
    _surface(ax, p, faces, cmap(part % 10), edgecolors="k", linewidths=0.05)
    _set_box(ax, p * _MM)
    handles = [
        Rectangle((0, 0), 1, 1, color=cmap(i % 10)) for i in range(len(model.mesh.part_names))
    ]
    ax.legend(handles, model.mesh.part_names, loc="upper left", fontsize=7)
    return ax


def plot_mesh_views(model: TelescopeModel, *, title: str = "") -> Figure:
    """The mesh in two views: the whole telescope, and cut open at y = 0 (the far half).

    The boundary triangles of the tetrahedral mesh, coloured by part (one legend for
    both views). The cut view keeps the triangles whose centroid has y >= 0 and looks
    at them from -y, so the mirrors, the plates and the detector inside show.

    Parameters
    ----------
    model : TelescopeModel
    title : str
        The figure title.

    Returns
    -------
    matplotlib.figure.Figure
        Two 3-D axes; each holds one Poly3DCollection of its triangles.
    """
    from matplotlib import colormaps
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    from hexiso.core.plotstyle import fixed_layout, fixed_title

    p = np.asarray(model.mesh.nodes, float)
    faces, part = boundary_faces(model.mesh.tets, model.mesh.tet_part)
    cmap = colormaps["tab10"]
    rgba = cmap(part % 10)
    fig = Figure(figsize=(11.0, 6.0))
    # A fixed layout (no layout engine); the legend in the bottom margin.
    fixed_layout(fig, left=0.1, right=0.1, bottom=0.65, top=0.55, wspace=0.3, shape=(1, 2))
    keep = p[faces][:, :, 1].mean(axis=1) >= 0.0
    views = (
        ("whole model", np.ones(faces.shape[0], bool), (22.0, -58.0)),
        ("cut at y = 0, seen from -y", keep, (12.0, -90.0)),
    )
    for k, (name, sel, (elev, azim)) in enumerate(views):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        _surface(ax, p, faces[sel], rgba[sel], edgecolors=(0, 0, 0, 0.25), linewidths=0.1)
        _set_box(ax, p * _MM)
        ax.view_init(elev=elev, azim=azim)
        if k == 1:  # seen along y: the y axis is edge-on
            ax.set_yticks([])
            ax.set_ylabel("")
        fixed_title(ax, f"{name} ({int(np.sum(sel))} boundary triangles)", fontsize=9)
    used = sorted(set(part.tolist()))
    handles = [Patch(color=cmap(i % 10), label=model.mesh.part_names[i]) for i in used]
    fig.legend(handles=handles, loc="lower center", ncols=5, fontsize=8)
    fig.suptitle(title or "Telescope finite-element mesh, frame {P} (z = 0: the interface)")
    return fig


def plot_mode_shapes(
    model: TelescopeModel,
    modes: Modes,
    *,
    indices: Sequence[int] = (0, 1, 2, 3),
    title: str = "",
) -> Figure:
    """Mode shapes as deformed boundary surfaces coloured by displacement magnitude.

    Each panel draws the undeformed surface as a light ghost and the surface displaced
    by the mode, scaled so that the largest displacement is
    :data:`DEFORMATION_FRACTION` of the model's largest dimension, coloured by the displacement
    magnitude normalised to 1 at its largest. Titled with the mode's number, frequency
    (Hz) and the part holding most of its strain energy.

    Parameters
    ----------
    model : TelescopeModel
    modes : Modes
        E.g. ``model.clamped_modes(...)``: ``frequencies_hz``, ``shapes`` (ndof, n) and
        ``dominant_parts``.
    indices : sequence of int
        The modes to draw (0-based), those beyond the computed modes skipped.
    title : str
        The figure title.

    Returns
    -------
    matplotlib.figure.Figure
        One 3-D axes per mode drawn (two collections each: ghost, deformed) and a
        colour bar.
    """
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

    from hexiso.core.plotstyle import fixed_layout, fixed_title

    idx = [int(j) for j in indices if 0 <= int(j) < modes.frequencies_hz.size]
    p = np.asarray(model.mesh.nodes, float)
    faces, _ = boundary_faces(model.mesh.tets, model.mesh.tet_part)
    cmap = colormaps["viridis"]
    ncol = min(len(idx), 2) or 1
    nrow = max(1, -(-len(idx) // ncol))
    w, h = 5.2 * ncol + 0.8, 4.6 * nrow
    fig = Figure(figsize=(w, h))
    grid = fig.add_gridspec(nrow, ncol)
    # A fixed layout (no layout engine): 3-D axes' labels reach past their box, so the
    # margins are wide; the colour bar in the right margin.
    fixed_layout(
        fig, left=0.1, right=1.3, bottom=0.3, top=0.55, wspace=0.35, hspace=0.55, shape=(nrow, ncol)
    )
    parts = modes.dominant_parts
    axes = []
    for k, j in enumerate(idx):
        ax = fig.add_subplot(grid[k // ncol, k % ncol], projection="3d")
        q, mag = deformed_shape(model, modes.shapes[:, j])
        ghost = np.tile([0.7, 0.7, 0.7, 0.07], (faces.shape[0], 1))
        _surface(ax, p, faces, ghost, edgecolors="none")
        _surface(ax, q, faces, cmap(mag[faces].mean(axis=1)), edgecolors="none")
        _set_box(ax, np.vstack([p, q]) * _MM)
        ax.view_init(elev=20.0, azim=-58.0)
        f = float(modes.frequencies_hz[j])
        fixed_title(ax, f"mode {j + 1}: {f:.1f} Hz, {parts[j]}", fontsize=10)
        axes.append(ax)
    sm = ScalarMappable(Normalize(0.0, 1.0), cmap)
    cax = fig.add_axes((1.0 - 1.15 / w, 0.2, 0.22 / w, 0.6))
    fig.colorbar(sm, cax=cax, label="|u| / max |u| (displacement magnitude)")
    fig.suptitle(
        title
        or f"Mode shapes, interface {modes.boundary}; grey: undeformed; largest displacement "
        f"drawn at {DEFORMATION_FRACTION:.0%} of the model size",
        fontsize=10,
    )
    return fig
