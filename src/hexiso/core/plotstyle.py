"""The look of the figures' axes, cheap to draw: decade labels, tick policy, fixed layouts.

One place for what every figure builder does to its axes:

* :class:`DecadeFormatter` labels the decades of a log axis as plain text with Unicode
  superscripts (``10⁻³``, ``10⁰``, ``10⁵``): no mathtext parse per label;
* :class:`DecadeMinorLocator` puts the minor ticks 2-9 of every decade on a log axis
  that spans at most :data:`MINOR_DECADES` decades and none on a wider one (a minor
  tick with its grid line is an artist of its own: hundreds of them on a wide axis);
* :func:`log_axis` sets both on an axis, :func:`engineering_grid` draws the major grid
  and the minor grid where there are minor ticks;
* :func:`fixed_layout` places the subplots from margins in inches, so that a figure
  of a fixed structure needs no layout engine (which lays out every tick label again
  at each save); :func:`text_width` measures a label for a margin that holds it;
  :func:`fixed_title` puts an axes' title at a fixed height above it.

Matplotlib is imported here at module level: the plotting modules import this module
inside their functions, as they import matplotlib. Nothing here changes rcParams.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Literal, TypedDict, Unpack

from matplotlib.ticker import Formatter, LogLocator, NullFormatter

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.axis import Axis
    from matplotlib.figure import Figure
    from matplotlib.text import Text

__all__ = [
    "MINOR_DECADES",
    "DecadeFormatter",
    "DecadeMinorLocator",
    "TitleStyle",
    "decade_label",
    "engineering_grid",
    "fixed_layout",
    "fixed_title",
    "log_axis",
    "text_width",
]

#: The widest log axis (decades) that gets minor ticks 2-9 and their grid lines.
MINOR_DECADES = 3.0

_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")

#: Relative distance from a power of ten under which a value counts as that decade.
_DECADE_RTOL = 1e-9


def decade_label(value: float) -> str:
    """``10ⁿ`` for a power of ten (Unicode superscripts), ``""`` for any other value.

    Parameters
    ----------
    value : float
        A tick position.

    Returns
    -------
    str
        E.g. ``"10⁻³"`` for 1e-3, ``"10⁰"`` for 1, ``"10⁵"`` for 1e5; ``""`` for 2e-3,
        0, negative or non-finite values.
    """
    if not math.isfinite(value) or value <= 0.0:
        return ""
    exponent = round(math.log10(value))
    if abs(value / 10.0**exponent - 1.0) > _DECADE_RTOL:
        return ""
    return "10" + str(exponent).translate(_SUPERSCRIPT)


class DecadeFormatter(Formatter):
    """Log-axis tick labels: the decades as ``10ⁿ`` in plain text, other ticks blank.

    The labels are ordinary text (Unicode superscripts, drawn by the font), so that
    no label goes through mathtext; the cursor readout gives the value in ``%g``.
    """

    def __call__(self, x: float, pos: int | None = None) -> str:
        """The label of the tick at ``x`` (see :func:`decade_label`)."""
        return decade_label(float(x))

    def format_data_short(self, value: float) -> str:
        """The value at the cursor, ``%g``."""
        return f"{value:g}"


class DecadeMinorLocator(LogLocator):
    """Minor ticks 2-9 of each decade on a log axis of at most ``max_decades`` decades.

    Parameters
    ----------
    max_decades : float
        A wider view gets no minor ticks (an empty list).
    """

    def __init__(self, max_decades: float = MINOR_DECADES) -> None:
        super().__init__(base=10.0, subs=tuple(range(2, 10)), numticks=100)
        self.max_decades = float(max_decades)

    def tick_values(self, vmin: float, vmax: float) -> Sequence[float]:
        """The minor ticks between ``vmin`` and ``vmax``, none on a wide view."""
        lo, hi = sorted((float(vmin), float(vmax)))
        if lo <= 0.0 or not math.isfinite(hi) or math.log10(hi / lo) > self.max_decades:
            return []
        return super().tick_values(lo, hi)


def log_axis(
    axis: Axis, *, numticks: int = 8, minor: bool = True, max_decades: float = MINOR_DECADES
) -> None:
    """Decade ticks labelled ``10ⁿ`` on a log ``axis``, minor ticks only on narrow views.

    Parameters
    ----------
    axis : matplotlib.axis.Axis
        ``ax.xaxis`` or ``ax.yaxis`` of an axes already on a log scale.
    numticks : int
        The most major ticks (labelled decades); a wider view labels every other
        decade, or every third, and so on.
    minor : bool
        Whether minor ticks 2-9 are drawn where the view spans at most ``max_decades``
        decades (:class:`DecadeMinorLocator`); never when False.
    max_decades : float
        See ``minor``.
    """
    from matplotlib.ticker import NullLocator

    axis.set_major_locator(LogLocator(base=10.0, numticks=numticks))
    axis.set_major_formatter(DecadeFormatter())
    axis.set_minor_locator(DecadeMinorLocator(max_decades) if minor else NullLocator())
    axis.set_minor_formatter(NullFormatter())


def engineering_grid(ax: Axes, *, axis: Literal["both", "x", "y"] = "both") -> None:
    """The decade grid and, where minor ticks are drawn, a lighter minor grid.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    axis : {"both", "x", "y"}
        The axes' axis whose grid lines are drawn.
    """
    ax.grid(True, which="major", axis=axis, lw=0.4, alpha=0.5)
    ax.grid(True, which="minor", axis=axis, lw=0.3, alpha=0.25)


def fixed_layout(
    fig: Figure,
    *,
    left: float,
    right: float,
    bottom: float,
    top: float,
    wspace: float | None = None,
    hspace: float | None = None,
    shape: tuple[int, int] | None = None,
) -> None:
    """Place the figure's subplots by margins in inches (no layout engine needed).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A figure of fixed structure, no layout engine.
    left, right, bottom, top : float
        Margins from each edge of the figure, inches (``right`` and ``top`` counted
        from the right and top edges).
    wspace, hspace : float, optional
        Space between subplots, inches (width and height).
    shape : (int, int), optional
        (rows, columns) of the subplot grid, for the spaces; by default that of the
        figure's first subplot (1, 1 without one).
    """
    w, h = fig.get_size_inches()
    n_rows, n_cols = shape if shape is not None else _grid_shape(fig)
    inner_w = w - left - right
    inner_h = h - bottom - top
    kw: dict[str, float] = {
        "left": left / w,
        "right": 1.0 - right / w,
        "bottom": bottom / h,
        "top": 1.0 - top / h,
    }
    # subplots_adjust takes the spaces as fractions of the mean subplot width/height.
    if wspace is not None:
        kw["wspace"] = n_cols * wspace / max(inner_w - (n_cols - 1) * wspace, 1e-9)
    if hspace is not None:
        kw["hspace"] = n_rows * hspace / max(inner_h - (n_rows - 1) * hspace, 1e-9)
    fig.subplots_adjust(**kw)


class TitleStyle(TypedDict, total=False):
    """The text properties :func:`fixed_title` passes on to ``set_title``."""

    fontsize: float | str
    fontweight: float | str
    color: str


def fixed_title(
    ax: Axes, label: str, *, pad: float | None = None, **kwargs: Unpack[TitleStyle]
) -> Text:
    """The axes' title at a fixed place: ``pad`` points above the top of the axes.

    With no place given, matplotlib measures the tick labels of the axes (and of its
    twins and children) at every draw to lift the title over any on the top edge; an
    axes whose top edge holds tick labels gives a ``pad`` that clears them.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        2-D or 3-D (a 3-D axes puts it a little lower, as its own titles).
    label : str
    pad : float, optional
        Points between the top of the axes and the title (:rc:`axes.titlepad`).
    **kwargs
        Passed to ``ax.set_title``: ``fontsize``, ``fontweight``, ``color``
        (:class:`TitleStyle`).

    Returns
    -------
    matplotlib.text.Text
    """
    return ax.set_title(label, pad=pad, y=1.0, **kwargs)


def _grid_shape(fig: Figure) -> tuple[int, int]:
    """(rows, columns) of the grid of the figure's first subplot (1, 1 without one)."""
    for ax in fig.axes:
        spec = ax.get_subplotspec()
        if spec is not None:
            rows, cols = spec.get_gridspec().get_geometry()
            return int(rows), int(cols)
    return 1, 1


def text_width(texts: Iterable[str], fontsize: float | str = "medium") -> float:
    """The width of the widest of ``texts`` (plain text, no mathtext), inches.

    Parameters
    ----------
    texts : iterable of str
        The labels (e.g. the tick labels of an axis).
    fontsize : float or str
        Their font size, points or a relative size (``"medium"``, the tick labels'
        default), in the default font family.

    Returns
    -------
    float
        0 for no text.
    """
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import text_to_path

    prop = FontProperties(size=fontsize)
    widths = [text_to_path.get_text_width_height_descent(t, prop, ismath=False)[0] for t in texts]
    return max(widths, default=0.0) / 72.0
