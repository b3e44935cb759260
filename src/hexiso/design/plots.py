"""Plots of design maps (matplotlib; no window is ever opened), and the design variables'
axis labels.

:data:`VARIABLE_AXES` is the one mapping from a design variable to its symbol, unit and
plotting scale: every figure that labels a design variable uses :func:`axis_label`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, overload

import numpy as np
from numpy.typing import NDArray

from hexiso.design.maps import DesignMap, MapConstraint

if TYPE_CHECKING:
    from matplotlib.artist import Artist
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure, SubFigure

Array = NDArray[np.float64]

__all__ = [
    "FLAT_TOLERANCE",
    "ISO_KAPPA_RISES",
    "VARIABLE_AXES",
    "VariableAxis",
    "axis_label",
    "constraint_label",
    "contour_notes",
    "is_flat",
    "parameter_line",
    "plain_axis_label",
    "plot_design_map",
]


@dataclass(frozen=True)
class VariableAxis:
    """How a design variable is labelled and scaled on a figure axis.

    Attributes
    ----------
    words : str
        What it is (``base radius``).
    symbol : str
        Its symbol in matplotlib mathtext (``$R_B$``).
    unit : str
        The unit drawn (``mm``).
    scale : float
        Drawn value per SI value (1000 for m drawn in mm; 1 for deg and N/m).
    """

    words: str
    symbol: str
    unit: str
    scale: float

    @property
    def label(self) -> str:
        """``base radius $R_B$ (mm)``."""
        return f"{self.words} {self.symbol} ({self.unit})"


#: Symbol, unit and scale of each design variable of :data:`hexiso.design.problem.PARAMETERS`
#: (lengths drawn in mm, angles in deg; docs/theory.md, section 1).
VARIABLE_AXES: Mapping[str, VariableAxis] = MappingProxyType(
    {
        "payload_radius": VariableAxis("payload radius", "$R_P$", "mm", 1e3),
        "base_radius": VariableAxis("base radius", "$R_B$", "mm", 1e3),
        "payload_pair_angle_deg": VariableAxis("payload pair angle", r"$\varphi$", "deg", 1.0),
        "base_pair_angle_deg": VariableAxis("base pair angle", r"$\theta$", "deg", 1.0),
        "height": VariableAxis("height", "$H$", "mm", 1e3),
        "stiffness": VariableAxis("strut stiffness", "$k$", "N/m", 1.0),
        "payload_offset": VariableAxis("payload offset", r"$\Delta h$", "mm", 1e3),
    }
)

#: Relative spread of kappa over the feasible region below which a map is "flat": it then
#: shows the feasible region and its constraints instead of colours of one value.
FLAT_TOLERANCE = 1e-4

_KAPPA = r"$\kappa$"

#: The iso-kappa lines of a map: kappa this fraction above the plane's lowest.
ISO_KAPPA_RISES = (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)


def axis_label(name: str) -> str:
    """The axis label of a design variable, e.g. ``base radius $R_B$ (mm)``."""
    return VARIABLE_AXES[name].label


def _value_text(name: str, value: float) -> str:
    a = VARIABLE_AXES[name]
    return f"{a.symbol} = {value * a.scale:.4g} {a.unit}"


def parameter_line(values: Mapping[str, float]) -> str:
    """Design variables as one line of symbols and drawn units, in the order of
    :data:`VARIABLE_AXES` (e.g. ``$R_P$ = 178 mm, $H$ = 122.2 mm``)."""
    return ", ".join(_value_text(n, float(values[n])) for n in VARIABLE_AXES if n in values)


def plain_axis_label(name: str) -> str:
    """:func:`axis_label` without mathtext (for captions and the terminal)."""
    return _plain(axis_label(name))


def constraint_label(c: MapConstraint) -> str:
    """What a violated constraint says, in symbols and drawn units."""
    if c.kind == "angle difference":
        return rf"$|\theta - \varphi|$ < {c.limit:g} deg ($\theta \neq \varphi$)"
    if c.kind == "equation":
        return f"no solution of {c.equation}"
    if c.kind == "singular":
        return f"no finite {_KAPPA} (a zero frequency)"
    a = VARIABLE_AXES[c.name]
    limit = f"{c.limit * a.scale:g} {a.unit}"
    if c.kind == "positive":
        return f"{a.symbol} <= 0"
    if c.kind == "range":
        return f"{a.symbol} {'<' if c.limit == 0 else '>'} {limit}"
    which = "lower" if c.kind == "lower" else "upper"
    return f"{a.symbol} {'<' if c.kind == 'lower' else '>'} {limit} ({which} bound)"


def is_flat(dmap: DesignMap, tolerance: float = FLAT_TOLERANCE) -> bool:
    """Whether kappa is constant within ``tolerance`` (relative) over the feasible points."""
    K = dmap.kappa[dmap.feasible]
    return bool(K.size) and float(K.max() - K.min()) <= tolerance * float(K.min())


def _decoupling_drawn(dmap: DesignMap) -> bool:
    """Whether the plane holds a line h = h* (h - h* changes sign, not zero everywhere)."""
    d = dmap.decoupling
    if d is None or not np.any(np.isfinite(d)):
        return False
    scale = max(float(np.nanmax(np.abs(d))), 1e-300)
    return bool(np.nanmin(d) < 0 < np.nanmax(d)) and scale > 1e-9


def contour_notes(dmap: DesignMap, tolerance: float = FLAT_TOLERANCE) -> list[str]:
    """What the lines and areas of :func:`plot_design_map` mean, one sentence each.

    The same sentences label the figure's legend and are printed by ``hexiso map``.
    """
    notes = []
    if is_flat(dmap, tolerance):
        K = dmap.kappa[dmap.feasible]
        notes.append(
            f"shaded green: the feasible region; kappa = {float(K.min()):.6g} at every "
            f"feasible point (relative spread below {tolerance:.0e}), so no colour map"
        )
        for name in _active_derived(dmap):
            a = VARIABLE_AXES[name]
            notes.append(
                f"grey labelled lines: {a.words} {_plain(a.symbol)} ({a.unit}), set by its "
                "eliminated equation; its bound closes the region"
            )
    elif np.any(dmap.feasible):
        notes.append(
            "colours: kappa = f_max/f_min over the problem's modes (dimensionless); thin "
            "labelled lines: kappa "
            + ", ".join(f"{100 * r:g}" for r in ISO_KAPPA_RISES)
            + " % above the plane's lowest"
        )
        br = dmap.band_ratio
        K = dmap.kappa[dmap.feasible]
        if br is not None and float(K.min()) < br < float(K.max()):
            notes.append(
                f"red dashed: kappa = f_hi/f_lo = {br:g}; beyond it the spectrum cannot "
                "fit the frequency band"
            )
    if _decoupling_drawn(dmap):
        notes.append("black dotted: h = h*, the centre of mass at the compliance centre (Eq. 3)")
    for c in dmap.violated:
        notes.append(f"hatched: infeasible, {_plain(constraint_label(c))}")
    return notes


def _plain(text: str) -> str:
    """A mathtext label as plain text (for the terminal)."""
    for a, b in (
        ("$", ""),
        (r"\varphi", "phi"),
        (r"\theta", "theta"),
        (r"\neq", "!="),
        (r"\kappa", "kappa"),
        (r"\Delta ", "delta_"),
    ):
        text = text.replace(a, b)
    return text


def _active_derived(dmap: DesignMap) -> list[str]:
    """The eliminated variable whose bound closes the most of the plane (none or one)."""
    count: dict[str, int] = {}
    for c, mask in dmap.violated.items():
        if c.kind in ("lower", "upper") and c.name in dmap.derived:
            count[c.name] = count.get(c.name, 0) + int(np.sum(mask))
    return [max(count, key=lambda n: count[n])] if count else []


@overload
def plot_design_map(
    dmap: DesignMap,
    ax: None = None,
    *,
    optimum: Mapping[str, float] | None = None,
    marks: Mapping[str, Mapping[str, float]] | None = None,
    title: str = "",
    flat_tolerance: float = FLAT_TOLERANCE,
) -> tuple[Figure, Axes]: ...


@overload
def plot_design_map(
    dmap: DesignMap,
    ax: Axes,
    *,
    optimum: Mapping[str, float] | None = None,
    marks: Mapping[str, Mapping[str, float]] | None = None,
    title: str = "",
    flat_tolerance: float = FLAT_TOLERANCE,
) -> tuple[Figure | SubFigure, Axes]: ...


def plot_design_map(
    dmap: DesignMap,
    ax: Axes | None = None,
    *,
    optimum: Mapping[str, float] | None = None,
    marks: Mapping[str, Mapping[str, float]] | None = None,
    title: str = "",
    flat_tolerance: float = FLAT_TOLERANCE,
) -> tuple[Figure | SubFigure, Axes]:
    """kappa over two design variables, with the optimum and other designs marked.

    Parameters
    ----------
    dmap : DesignMap
    ax : matplotlib Axes, optional
        Drawn into when given; otherwise a new figure (Agg canvas) is made.
    optimum : mapping, optional
        The optimum's design (needs the map's two variable names; SI units, deg).
    marks : mapping of label to design, optional
        Other designs to mark (e.g. the note's Table 1 designs); those lacking one of the
        two variables are skipped; those outside the plane's range are drawn at its edge.
    title : str
    flat_tolerance : float
        Relative spread of kappa below which the map is flat (:func:`is_flat`): the
        feasible region and the constraints that bound it are drawn instead of colours.

    Returns
    -------
    fig, ax
        The figure (a new ``matplotlib.figure.Figure`` without ``ax``, else the figure or
        subfigure of ``ax``) and axes; the caller saves or shows them. The legend (below the
        axes) names every line, area and mark (:func:`contour_notes`).

    Notes
    -----
    Axes in the units of :data:`VARIABLE_AXES` (lengths in mm). Infeasible points are
    hatched, one hatch per constraint (the one each point violates most), a dotted line
    marks h = h* where the plane crosses it.
    """
    from hexiso.core.plotstyle import fixed_title

    own: Figure | None = None
    if ax is None:
        from matplotlib.figure import Figure

        own = Figure(figsize=(7.4, 6.6))
        ax = own.add_subplot()
    fig = own if own is not None else ax.figure
    sx, sy = VARIABLE_AXES[dmap.x_name].scale, VARIABLE_AXES[dmap.y_name].scale
    X, Y = dmap.x * sx, dmap.y * sy
    handles: list[Artist] = []
    if not np.any(dmap.feasible):
        ax.text(0.5, 0.5, "no feasible design in this plane", ha="center", transform=ax.transAxes)
    elif is_flat(dmap, flat_tolerance):
        handles += _feasible_region(ax, dmap, X, Y, flat_tolerance)
    else:
        handles += _contours(fig, ax, dmap, X, Y)
    handles += _decoupling_line(ax, dmap, X, Y)
    handles += _infeasible(ax, dmap, X, Y)
    handles += _marks(ax, dmap, optimum, marks)
    _frame(ax, X, Y)
    ax.set_xlabel(axis_label(dmap.x_name))
    ax.set_ylabel(axis_label(dmap.y_name))
    fixed_title(
        ax,
        title
        or f"{_KAPPA} over {VARIABLE_AXES[dmap.x_name].symbol} and "
        f"{VARIABLE_AXES[dmap.y_name].symbol}; others at the plane's centre",
    )
    _legend_below(ax, handles, own)
    return fig, ax


#: Height of one legend entry (font size 8, one line), inches.
_LEGEND_ROW = 0.175


def _legend_below(ax: Axes, handles: list[Artist], own: Figure | None) -> None:
    """The legend under the axes; in a figure of the map's own (``own``, else None), a
    fixed layout with the legend at the bottom of the figure, the axes and colour bar
    above it."""
    from matplotlib.transforms import blended_transform_factory

    from hexiso.core.plotstyle import fixed_layout

    kw: dict[str, Any] = {"loc": "upper center", "bbox_to_anchor": (0.5, -0.11)}
    if own is not None:
        colorbar = len(own.axes) > 1
        legend = _LEGEND_ROW * len(handles) + 0.15 if handles else 0.0
        fixed_layout(own, left=0.75, right=0.25 if colorbar else 0.3, bottom=0.55 + legend, top=0.4)
        kw = {
            "loc": "lower center",
            "bbox_to_anchor": (0.5, 0.0),
            "bbox_transform": blended_transform_factory(ax.transAxes, own.transFigure),
        }
    if handles:
        ax.legend(handles=handles, fontsize=8, ncols=1, frameon=False, **kw)


def _frame(ax: Axes, X: Array, Y: Array) -> None:
    """Limits with a margin of 3 % so that marks on the bounds are drawn whole."""
    for setter, v in ((ax.set_xlim, X), (ax.set_ylim, Y)):
        w = float(v[-1] - v[0]) or 1.0
        setter(float(v[0]) - 0.03 * w, float(v[-1]) + 0.03 * w)


def _contours(
    fig: Figure | SubFigure, ax: Axes, dmap: DesignMap, X: Array, Y: Array
) -> list[Artist]:
    """Filled kappa (colours saturate at 3 kappa_min), labelled iso-lines, the band line."""
    from matplotlib.lines import Line2D
    from matplotlib.ticker import MaxNLocator

    K = np.ma.masked_invalid(dmap.kappa)
    kmin = float(K.min())
    kmax = float(min(K.max(), 3.0 * kmin))
    # Levels closer together near the minimum (quadratic spacing): the valley shows.
    fill = kmin + (kmax - kmin) * np.linspace(0.0, 1.0, 25) ** 2
    cs = ax.contourf(X, Y, np.ma.clip(K, kmin, kmax), levels=fill, cmap="viridis_r")
    sat = " (colours saturate)" if float(K.max()) > kmax else ""
    fig.colorbar(cs, ax=ax, label=rf"{_KAPPA} = $f_{{max}} / f_{{min}}${sat}", ticks=MaxNLocator(8))
    rises = [r for r in ISO_KAPPA_RISES if kmin * (1 + r) < float(K.max())]
    handles: list[Artist] = []
    if rises:
        lines = ax.contour(
            X,
            Y,
            K,
            levels=[kmin * (1 + r) for r in rises],
            colors="k",
            linewidths=0.5,
            alpha=0.7,
        )
        ax.clabel(lines, fmt="%.4g", fontsize=7)
        pct = ", ".join(f"{100 * r:g}" for r in rises)
        handles.append(
            Line2D(
                [],
                [],
                color="k",
                lw=0.5,
                label=f"iso-{_KAPPA} lines {pct} % above the plane's lowest {_KAPPA} "
                f"({kmin:.4g}), labelled",
            )
        )
    br = dmap.band_ratio
    if br is not None and kmin < br < float(K.max()):
        ax.contour(X, Y, K, levels=[br], colors="tab:red", linestyles="--", linewidths=1.6)
        handles.append(
            Line2D(
                [],
                [],
                color="tab:red",
                ls="--",
                lw=1.6,
                label=f"{_KAPPA} = $f_{{hi}}/f_{{lo}}$ = {br:g}: above it the spectrum "
                "cannot fit the band",
            )
        )
    ax.set_facecolor("0.97")
    return handles


def _feasible_region(ax: Axes, dmap: DesignMap, X: Array, Y: Array, tol: float) -> list[Artist]:
    """The feasible region of a flat map, its boundary, iso-lines of the active derived
    variable."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    F = dmap.feasible.astype(float)
    ax.contourf(X, Y, F, levels=[0.5, 1.5], colors=["#cfe8cf"])
    ax.contour(X, Y, F, levels=[0.5], colors="k", linewidths=1.2)
    K = dmap.kappa[dmap.feasible]
    handles: list[Artist] = [
        Patch(
            facecolor="#cfe8cf",
            edgecolor="k",
            label=f"feasible: {_KAPPA} = {float(K.min()):.5g} at every point "
            f"(relative spread < {tol:.0e}): the constraints decide",
        )
    ]
    for name in _active_derived(dmap):
        a = VARIABLE_AXES[name]
        Z = np.where(dmap.feasible, dmap.derived[name] * a.scale, np.nan)
        lines = ax.contour(X, Y, np.ma.masked_invalid(Z), levels=7, colors="0.35", linewidths=0.6)
        ax.clabel(lines, fmt="%.4g", fontsize=7)
        handles.append(
            Line2D(
                [],
                [],
                color="0.35",
                lw=0.6,
                label=f"{a.words} {a.symbol} ({a.unit}) set by its equation, labelled",
            )
        )
    return handles


_HATCHES = ("////", "\\\\\\\\", "xx", "..", "++", "oo")
_HATCH_COLORS = ("0.3", "C1", "C4", "C5", "C6", "C7")


def _infeasible(ax: Axes, dmap: DesignMap, X: Array, Y: Array) -> list[Artist]:
    """Hatch each constraint's infeasible points, one style per constraint."""
    from matplotlib.patches import Patch

    handles: list[Artist] = []
    for i, (c, mask) in enumerate(dmap.violated.items()):
        h, col = _HATCHES[i % len(_HATCHES)], _HATCH_COLORS[i % len(_HATCH_COLORS)]
        cs = ax.contourf(X, Y, mask.astype(float), levels=[0.5, 1.5], colors="none", hatches=[h])
        cs.set_edgecolor(col)
        cs.set_linewidth(0.0)
        handles.append(
            Patch(
                facecolor="white",
                edgecolor=col,
                hatch=h,
                label=f"infeasible: {constraint_label(c)}",
            )
        )
    return handles


def _decoupling_line(ax: Axes, dmap: DesignMap, X: Array, Y: Array) -> list[Artist]:
    """The dotted line h = h* where the plane crosses it."""
    from matplotlib.lines import Line2D

    decoupling = dmap.decoupling
    if decoupling is None or not _decoupling_drawn(dmap):
        return []
    ax.contour(
        X,
        Y,
        np.ma.masked_invalid(decoupling),
        levels=[0.0],
        colors="k",
        linestyles=":",
        linewidths=1.3,
    )
    return [
        Line2D(
            [],
            [],
            color="k",
            ls=":",
            lw=1.3,
            label="h = h*: centre of mass at the compliance centre (decoupled)",
        )
    ]


_MARK_STYLES: tuple[dict[str, Any], ...] = (
    {"marker": "s", "mfc": "none", "mec": "k", "mew": 1.8, "ms": 9},
    {"marker": "o", "mfc": "none", "mec": "tab:blue", "mew": 1.8, "ms": 10},
    {"marker": "^", "mfc": "none", "mec": "tab:purple", "mew": 1.6, "ms": 9},
    {"marker": "D", "mfc": "none", "mec": "tab:brown", "mew": 1.6, "ms": 8},
)


def _marks(
    ax: Axes,
    dmap: DesignMap,
    optimum: Mapping[str, float] | None,
    marks: Mapping[str, Mapping[str, float]] | None,
) -> list[Artist]:
    """The optimum (star) and the marked designs, whole (clip_on=False), in the legend."""
    ax_x, ax_y = VARIABLE_AXES[dmap.x_name], VARIABLE_AXES[dmap.y_name]
    out: list[Artist] = []
    items = [
        (label, d, _MARK_STYLES[i % len(_MARK_STYLES)])
        for i, (label, d) in enumerate((marks or {}).items())
    ]
    if optimum is not None:
        star: dict[str, Any] = {"marker": "*", "color": "tab:orange", "mec": "k", "ms": 15}
        items.append(("optimum", optimum, star))
    for label, d, style in items:
        if dmap.x_name not in d or dmap.y_name not in d:
            continue
        x, y = float(d[dmap.x_name]), float(d[dmap.y_name])
        xc = min(max(x, float(dmap.x[0])), float(dmap.x[-1]))
        yc = min(max(y, float(dmap.y[0])), float(dmap.y[-1]))
        text = f"{label} ({_value_text(dmap.x_name, x)}, {_value_text(dmap.y_name, y)})"
        if (xc, yc) != (x, y):
            text += ", outside the plane: drawn at its edge"
        (line,) = ax.plot(
            xc * ax_x.scale,
            yc * ax_y.scale,
            ls="none",
            clip_on=False,
            zorder=5,
            label=text,
            gid=f"mark:{label}",
            **style,
        )
        out.append(line)
    return out
