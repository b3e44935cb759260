"""A picture of a hexapod design: struts, joints, platforms, centre of mass, compliance centre.

Matplotlib is imported inside the functions; they return a pyplot-free
``matplotlib.figure.Figure`` and never open a window.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexiso.isolator.model import Design

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.axes3d import Axes3D

__all__ = ["HexapodPicture", "compliance_centre_height", "hexapod_picture", "plot_hexapod"]

Array = NDArray[np.float64]

#: Plotting scale: the picture is drawn in mm.
_MM = 1e3


def compliance_centre_height(design: Design) -> float:
    """h*, the height of the compliance centre above the payload joint plane, m.

    The point (0, 0, h*) of {P} about which the lateral translation-tilt coupling of the
    stiffness matrix vanishes (docs/theory.md, section 4). For a symmetric hexapod with
    equal struts this is the closed form of Eq. 3 (corrected), ``h* = -R_P H e / D^2``;
    for any other design it is read from K about O_P: moving the reference point to
    (0, 0, h) gives ``K_x,ry(h) = K_x,ry - h K_xx`` and ``K_y,rx(h) = K_y,rx + h K_yy``,
    and h* is the least-squares zero of both (the two agree for an axisymmetric design).

    Parameters
    ----------
    design : Design

    Returns
    -------
    float
        h*, m, in {P} (positive above the payload joint plane).
    """
    system = design.system()
    k = np.asarray(design.stiffness, float)
    closed = system.compliance_center_height
    if closed is not None and np.all(k == k[0]):
        return float(closed)
    K = system.stiffness_matrix()
    num = K[0, 4] * K[0, 0] - K[1, 3] * K[1, 1]
    return float(num / (K[0, 0] ** 2 + K[1, 1] ** 2))


@dataclass(frozen=True)
class HexapodPicture:
    """The points of a hexapod picture, in {B}, m.

    Attributes
    ----------
    base_joints, payload_joints : (6, 3) ndarray, m
        At the nominal pose, in {B} (payload joints at z = H).
    base_radius, payload_radius : float, m
        Radius of the platform outline (largest joint radius of each platform).
    height : float, m
        H, the height of O_P above O_B.
    center_of_mass : (3,) ndarray, m
        The payload's centre of mass in {B}.
    compliance_centre : (3,) ndarray, m
        (0, 0, H + h*) in {B}.
    """

    base_joints: Array
    payload_joints: Array
    base_radius: float
    payload_radius: float
    height: float
    center_of_mass: Array
    compliance_centre: Array


def hexapod_picture(design: Design) -> HexapodPicture:
    """The points :func:`plot_hexapod` draws, computed apart from the drawing."""
    hx = design.hexapod
    H = float(hx.height)
    p = np.asarray(hx.payload_joints, float) + np.array([0.0, 0.0, H])
    b = np.asarray(hx.base_joints, float)
    com = np.asarray(design.payload.center_of_mass, float) + np.array([0.0, 0.0, H])
    cc = np.array([0.0, 0.0, H + compliance_centre_height(design)])
    rb = float(np.max(np.hypot(b[:, 0], b[:, 1])))
    rp = float(np.max(np.hypot(hx.payload_joints[:, 0], hx.payload_joints[:, 1])))
    return HexapodPicture(b, p, rb, rp, H, com, cc)


def plot_hexapod(design: Design, *, title: str = "", subtitle: str = "") -> Figure:
    """A 3-D view and a top view of a hexapod design, side by side, in mm.

    Struts are lines (gid ``strut-1`` ... ``strut-6``), base joints squares, payload
    joints circles, the platforms circles of their joint radius; the payload's centre of
    mass (gid ``com``) and the compliance centre (gid ``compliance-centre``, on the z
    axis at H + h*, :func:`compliance_centre_height`) are marked and labelled.

    Parameters
    ----------
    design : Design
        The hexapod, its payload and struts.
    title : str
        The figure title.
    subtitle : str
        A second title line (e.g. the design's parameters, see
        :func:`hexiso.design.plots.parameter_line`).

    Returns
    -------
    matplotlib.figure.Figure
        Two axes: the 3-D view (``projection="3d"``) and the top view (x-y plane).
    """
    from matplotlib.figure import Figure

    from hexiso.core.plotstyle import fixed_layout

    pic = hexapod_picture(design)
    fig = Figure(figsize=(11.0, 5.6))
    grid = fig.add_gridspec(1, 2, width_ratios=(1.3, 1.0))
    # A fixed layout (no layout engine): the legend in the bottom margin, the title
    # (two lines with a subtitle) in the top one.
    top = 0.7 if subtitle else 0.5
    fixed_layout(fig, left=0.2, right=0.2, bottom=1.2, top=top, wspace=0.6, shape=(1, 2))
    ax3 = fig.add_subplot(grid[0], projection="3d")
    ax2 = fig.add_subplot(grid[1])
    h = float(design.payload.center_of_mass[2])
    hs = float(pic.compliance_centre[2] - pic.height)
    labels = {
        "com": f"payload centre of mass, h = {h * _MM:.1f} mm above O_P",
        "cc": f"compliance centre, h* = {hs * _MM:.1f} mm above O_P",
    }
    _draw_3d(ax3, pic, labels)
    _draw_top(ax2, pic)
    handles, names = ax3.get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncols=3, fontsize=8)
    heading = title or "Hexapod"
    fig.suptitle(heading + (f"\n{subtitle}" if subtitle else ""), fontsize=10)
    return fig


_STYLE: dict[str, dict[str, Any]] = {
    "strut": {"color": "0.2", "lw": 1.6},
    "base": {"marker": "s", "color": "C0", "ms": 6, "ls": "none"},
    "payload": {"marker": "o", "color": "C1", "ms": 6, "ls": "none"},
    "com": {"marker": "o", "mfc": "none", "mec": "k", "mew": 1.6, "ms": 13, "ls": "none"},
    "cc": {"marker": "D", "color": "C3", "ms": 6, "ls": "none"},
}


def _circle(radius: float, z: float, n: int = 121) -> Array:
    t = np.linspace(0.0, 2.0 * np.pi, n)
    return np.stack([radius * np.cos(t), radius * np.sin(t), np.full(n, z)], axis=1)


def _draw_3d(ax: Axes3D, pic: HexapodPicture, labels: dict[str, str]) -> None:
    """The 3-D view: struts, joints, platform discs, the z axis, CoM and compliance centre."""
    from matplotlib.ticker import MaxNLocator
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from hexiso.core.plotstyle import fixed_title

    b, p = pic.base_joints * _MM, pic.payload_joints * _MM
    for radius, z, color, name in (
        (pic.base_radius, 0.0, "C0", "base platform"),
        (pic.payload_radius, pic.height, "C1", "payload platform"),
    ):
        c = _circle(radius, z) * _MM
        ax.add_collection3d(Poly3DCollection([c], facecolors=color, alpha=0.12, edgecolors="none"))
        ax.plot(
            c[:, 0],
            c[:, 1],
            c[:, 2],
            color=color,
            lw=1.0,
            label=f"{name} (r = {radius * _MM:.1f} mm)",
        )
    for i in range(6):
        ax.plot(
            *np.stack([b[i], p[i]]).T,
            gid=f"strut-{i + 1}",
            label="strut" if i == 0 else None,
            **_STYLE["strut"],
        )
    ax.plot(*b.T, gid="base-joints", label="base joints", **_STYLE["base"])
    ax.plot(*p.T, gid="payload-joints", label="payload joints", **_STYLE["payload"])
    com, cc = pic.center_of_mass * _MM, pic.compliance_centre * _MM
    top = max(float(np.max(p[:, 2])), com[2], cc[2]) * 1.15
    ax.plot([0, 0], [0, 0], [0, top], color="0.5", lw=0.8, ls=":")
    ax.plot(*com[:, None], gid="com", label=labels["com"], **_STYLE["com"])
    ax.plot(*cc[:, None], gid="compliance-centre", label=labels["cc"], **_STYLE["cc"])
    r = max(pic.base_radius, pic.payload_radius) * _MM
    ax.text(com[0] + 0.25 * r, com[1], com[2], "CoM", fontsize=8, ha="left", va="bottom")
    ax.text(cc[0] - 0.25 * r, cc[1], cc[2], "C (h*)", color="C3", fontsize=8, ha="right", va="top")
    ax.set_xlim(-r, r)
    ax.set_ylim(-r, r)
    ax.set_zlim(0.0, top)
    ax.set_box_aspect((2 * r, 2 * r, top))
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(4))
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_zlabel("z (mm)")
    ax.view_init(elev=18, azim=-60)
    fixed_title(ax, "3-D view, frame {B} (O_B at the base joint plane)", fontsize=9)


def _draw_top(ax: Axes, pic: HexapodPicture) -> None:
    """The top view (x-y): platform circles, projected struts, joints, strut numbers."""
    from hexiso.core.plotstyle import fixed_title

    b, p = pic.base_joints * _MM, pic.payload_joints * _MM
    for radius, color, ls in ((pic.base_radius, "C0", "-"), (pic.payload_radius, "C1", "--")):
        c = _circle(radius, 0.0) * _MM
        ax.plot(c[:, 0], c[:, 1], color=color, lw=1.0, ls=ls)
    for i in range(6):
        ax.plot([b[i, 0], p[i, 0]], [b[i, 1], p[i, 1]], gid=f"strut-{i + 1}", **_STYLE["strut"])
        mx, my = 0.5 * (b[i, :2] + p[i, :2])
        ax.annotate(str(i + 1), (mx, my), xytext=(3, 3), textcoords="offset points", fontsize=7)
    ax.plot(b[:, 0], b[:, 1], gid="base-joints", **_STYLE["base"])
    ax.plot(p[:, 0], p[:, 1], gid="payload-joints", **_STYLE["payload"])
    com, cc = pic.center_of_mass * _MM, pic.compliance_centre * _MM
    ax.plot(com[0], com[1], gid="com", **_STYLE["com"])
    ax.plot(cc[0], cc[1], gid="compliance-centre", **_STYLE["cc"])
    ax.set_aspect("equal")
    r = max(pic.base_radius, pic.payload_radius) * _MM * 1.12
    ax.set_xlim(-r, r)
    ax.set_ylim(-r, r)
    ax.axhline(0.0, color="0.85", lw=0.6, zorder=0)
    ax.axvline(0.0, color="0.85", lw=0.6, zorder=0)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    fixed_title(ax, "top view (struts numbered; base solid, payload dashed)", fontsize=9)
