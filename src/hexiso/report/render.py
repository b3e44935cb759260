"""The report's figures saved as PNG and SVG, by one process or shared with a forked one.

Each figure is saved as ``figures/<key>.png`` (at :data:`PNG_DPI`), then (unless the
report's figures are PNG only, ``svg=False``) as ``figures/<key>.svg`` with the layout of
the PNG save kept: the figure's layout engine is set to ``"none"`` for the SVG and
restored after it (the engine would lay out every tick label again). The SVG's element
ids are derived from the figure's key (``svg.hashsalt``, set for that save only), so
that the same figure gives the same file on every run.

Every figure goes through a figure store (:class:`~hexiso.report.figcache.FigureCache`):
the model cache's for a figure given as a
:class:`~hexiso.report.document.FigureSpec` (a figure drawn earlier, by this run or
another, is copied from it without being drawn), a temporary one for the others and
when there is no model cache. :func:`render_figures` first draws the figures missing
from their stores, the calling process from the first and ``jobs - 1`` forked ones
(:class:`hexiso.infra.fork.Forked`: they inherit the figures, nothing is pickled) from the
last, one at a time, each figure by the first process that takes its lock
(:meth:`~hexiso.report.figcache.FigureCache.render_if_free`); then it reads every
figure from its store, waiting for one a forked process is still drawing and drawing
again one whose process failed or was killed, and writes the files. So the folder is
always complete, the files are the same whatever the number of processes, and a figure
that cannot be rendered raises its own error in the caller, with a note that names it.
On any exception of the caller the forked processes are killed.
"""

from __future__ import annotations

import dataclasses
import functools
import io
import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexiso.errors import InputError
from hexiso.infra.cache import ModelCache
from hexiso.infra.fork import Forked
from hexiso.report.document import FigureItem
from hexiso.report.figcache import FigureCache, Files

if TYPE_CHECKING:
    from hexiso.study.inputs import StudyInputs

__all__ = [
    "AUTO_MAX_JOBS",
    "PNG_DPI",
    "Placed",
    "draw_free",
    "figure_bytes",
    "figure_files",
    "render_figures",
    "render_processes",
    "study_figure_cache",
]

#: Resolution of the PNG figures, dots per inch.
PNG_DPI = 110

#: The most processes that render the figures when ``jobs`` is automatic (None).
AUTO_MAX_JOBS = 2


def study_figure_cache(inputs: StudyInputs) -> FigureCache | None:
    """The figure cache of a study's inputs: their model cache, at :data:`PNG_DPI`, with
    the SVG files when their settings ask for them (``vector_figures``); None without a
    cache.

    Parameters
    ----------
    inputs : StudyInputs

    Returns
    -------
    FigureCache or None
    """
    svg = inputs.settings.vector_figures
    return FigureCache.of(inputs.model_cache, PNG_DPI, svg=svg)


def figure_bytes(fig: FigureItem, fmt: str) -> bytes:
    """One figure as image bytes.

    Parameters
    ----------
    fig : FigureItem
        The figure.
    fmt : str
        ``"png"`` (at :data:`PNG_DPI`) or ``"svg"`` (no date; element ids from the key).

    Returns
    -------
    bytes
        The file's content.
    """
    from matplotlib import rc_context

    buf = io.BytesIO()
    if fmt == "svg":
        with rc_context({"svg.hashsalt": f"hexiso-{fig.key}"}):
            fig.drawn.savefig(buf, format=fmt, metadata={"Date": None})
    else:
        kwargs: dict[str, Any] = {"dpi": PNG_DPI} if fmt == "png" else {}
        fig.drawn.savefig(buf, format=fmt, **kwargs)
    return buf.getvalue()


def figure_files(fig: FigureItem, *, svg: bool = True) -> Files:
    """One figure's PNG and SVG contents, the SVG with the PNG's layout kept.

    Parameters
    ----------
    fig : FigureItem
        The figure.
    svg : bool
        Make the SVG too (False: the PNG only).

    Returns
    -------
    (bytes, bytes or None)
        The PNG file's content (at :data:`PNG_DPI`), then the SVG file's (None without
        ``svg``).
    """
    try:
        png = figure_bytes(fig, "png")
        vector = None
        if svg:
            # The layout is settled by the first save: keep it for the SVG.
            engine = fig.drawn.get_layout_engine()
            fig.drawn.set_layout_engine("none")
            try:
                vector = figure_bytes(fig, "svg")
            finally:
                fig.drawn.set_layout_engine(engine)
    except Exception as exc:
        exc.add_note(f"while rendering the report figure {fig.key!r}")
        raise
    return png, vector


def render_processes(jobs: int | None, n_figures: int) -> int:
    """How many processes render ``n_figures`` figures.

    Parameters
    ----------
    jobs : int or None
        Processes asked for: 1 renders in the calling process; None is automatic (the
        usable CPUs, at most :data:`AUTO_MAX_JOBS`).
    n_figures : int
        The number of figures.

    Returns
    -------
    int
        At least 1 and at most ``n_figures``; 1 without :func:`os.fork`.

    Raises
    ------
    InputError
        For ``jobs`` neither None nor a positive integer.
    """
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise InputError("jobs", jobs, "a positive number of processes, or None (automatic)")
    if not hasattr(os, "fork") or n_figures < 2:
        return 1
    if jobs is None:
        if hasattr(os, "sched_getaffinity"):
            cpus = len(os.sched_getaffinity(0))
        else:
            cpus = os.cpu_count() or 1
        jobs = min(cpus, AUTO_MAX_JOBS)
    return max(1, min(jobs, n_figures))


#: A figure with the store and the key its files go under.
Placed = tuple[FigureItem, FigureCache, dict[str, Any]]


def draw_free(figures: Sequence[Placed]) -> int:
    """Draw each figure into its store unless it is stored or another process is drawing
    it (:meth:`~hexiso.report.figcache.FigureCache.render_if_free`); how many were drawn
    here."""
    drawn = 0
    for fig, store, key in figures:
        drawn += store.render_if_free(key, functools.partial(figure_files, fig, svg=store.svg))
    return drawn


def render_figures(
    figures: Sequence[FigureItem],
    root: Path,
    *,
    jobs: int | None = None,
    close_in_children: Sequence[int] = (),
    cache: ModelCache | FigureCache | None = None,
    svg: bool = True,
) -> dict[str, bytes]:
    """Save every figure as PNG (and SVG) into ``root/figures``, by one or more processes.

    Parameters
    ----------
    figures : sequence of FigureItem
        The figures, keys distinct.
    root : Path
        The report folder (``figures/`` in it is made if there are figures; it holds no
        file of their names).
    jobs : int or None
        Processes (see :func:`render_processes`); 1 renders in this process only.
    close_in_children : sequence of int
        File descriptors that a forked process closes first: the output folder's lock.
    cache : ModelCache or FigureCache, optional
        Where figures given as specs are looked up and stored (None or disabled: a
        temporary store); a :class:`~hexiso.report.figcache.FigureCache` brings the
        digests it has made.
    svg : bool
        Write each figure's SVG too (False: PNG files only).

    Returns
    -------
    dict of str to bytes
        The PNG content of each figure by key, in the order of ``figures``.
    """
    folder = root / "figures"
    if figures:
        folder.mkdir(parents=True, exist_ok=True)
    if isinstance(cache, FigureCache):
        store: FigureCache | None = dataclasses.replace(cache, svg=svg)
    else:
        store = FigureCache.of(cache, PNG_DPI, svg=svg)
    with tempfile.TemporaryDirectory(prefix="hexiso-figures-") as scratch:
        local = FigureCache(ModelCache(Path(scratch)), "", "", PNG_DPI, svg)
        placed: list[Placed] = []
        for f in figures:
            key = None if store is None else store.key(f)
            placed.append((f, store, key) if store and key else (f, local, {"figure": f.key}))
        todo = [p for p in placed if not p[1].has(p[2])]
        n = render_processes(jobs, len(todo))
        with Forked(close=close_in_children, enabled=n > 1) as forked:
            if n > 1:
                # the forked processes from the last figure, this one from the first
                for _ in range(n - 1):
                    forked.start(lambda: draw_free(todo[::-1]))
                draw_free(todo)
            files = {
                f.key: s.get_or_render(k, functools.partial(figure_files, f, svg=svg))
                for f, s, k in placed
            }
    for f in figures:
        png, vector = files[f.key]
        if vector is not None:
            (folder / f"{f.key}.svg").write_bytes(vector)
        (folder / f"{f.key}.png").write_bytes(png)
    return {f.key: files[f.key][0] for f in figures}
