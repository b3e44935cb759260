"""The report's figures saved as PNG and SVG, by one process or shared with forked ones.

Each figure is saved as ``figures/<key>.png`` (at :data:`PNG_DPI`), then (unless the
report's figures are PNG only, ``svg=False``) as ``figures/<key>.svg`` with the layout of
the PNG save kept: the figure's layout engine is
set to ``"none"`` for the SVG and restored after it (the engine would lay out every tick
label again). The SVG's element ids are derived from the figure's key
(``svg.hashsalt``, set for that save only), so that the same figure gives the same file
on every run.

With a model cache (:func:`render_figures`' ``cache``), a figure given as a
:class:`~hexiso.report.document.FigureSpec` whose files are in the cache is copied from
there without being drawn, and every figure drawn here with a key is stored after its
rendering (:mod:`hexiso.report.figcache`); only the others are rendered as below.

Parallel rendering (POSIX, :func:`os.fork`): the figures are rendered by the calling
process and ``jobs - 1`` forked children, which inherit the figure objects (nothing is
pickled). Every process takes the figures one at a time in the same order, the estimated
heaviest first (:func:`figure_cost`, from the numbers of axes, artists and data points),
and claims one by creating its PNG file exclusively (``O_CREAT | O_EXCL``), so that the
work is shared dynamically. A child first closes the output folder's lock (a child never
holds it), writes its figures straight into the folder and leaves with :func:`os._exit`
(status 0, or 1 on any failure), never running the caller's clean-up. The caller renders
its share, waits for the children and reads their PNG bytes back. When a child failed or
was killed, the caller renders every figure that it did not render itself again, so the
folder is always complete; a figure that cannot be rendered raises its own error in the
caller, with a note that names the figure.

On any exception or interruption of the caller its children are killed and reaped
before the exception leaves. When the caller is killed (SIGKILL), the kernel kills its
children on Linux (``PR_SET_PDEATHSIG``); elsewhere a child whose parent is gone stops
before its next figure. A child never makes a folder (the next run removes a killed
run's temporary folder).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from hexiso.errors import InputError
from hexiso.infra.fork import create_exclusively, kill_child, start_child
from hexiso.report.document import FigureItem
from hexiso.report.figcache import FigureCache

__all__ = [
    "AUTO_MAX_JOBS",
    "PNG_DPI",
    "figure_bytes",
    "figure_cost",
    "figure_files",
    "render_figure",
    "render_figures",
    "render_processes",
    "study_figure_cache",
]

#: Resolution of the PNG figures, dots per inch.
PNG_DPI = 110

#: The most processes that render the figures when ``jobs`` is automatic (None).
AUTO_MAX_JOBS = 2


def study_figure_cache(inputs: Any) -> FigureCache | None:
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


def _paths(folder: Path, key: str) -> tuple[Path, Path]:
    """The PNG and SVG files of the figure ``key`` in ``folder``."""
    return folder / f"{key}.png", folder / f"{key}.svg"


def figure_files(fig: FigureItem, *, svg: bool = True) -> tuple[bytes, bytes | None]:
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


def _write(folder: Path, key: str, png: bytes, svg: bytes | None) -> None:
    """Write a figure's files into ``folder``: the SVG first (when there is one), so that
    a PNG with content means the figure is complete."""
    png_path, svg_path = _paths(folder, key)
    if svg is not None:
        svg_path.write_bytes(svg)
    png_path.write_bytes(png)


def render_figure(fig: FigureItem, folder: Path, *, svg: bool = True) -> bytes:
    """Save one figure as ``folder/<key>.png`` and ``.svg`` (:func:`figure_files`).

    Parameters
    ----------
    fig : FigureItem
        The figure.
    folder : Path
        An existing folder (the report's ``figures/``).
    svg : bool
        Write the SVG too (False: the PNG only).

    Returns
    -------
    bytes
        The PNG file's content.
    """
    png, vector = figure_files(fig, svg=svg)
    _write(folder, fig.key, png, vector)
    return png


def figure_cost(fig: FigureItem) -> float:
    """A cheap estimate of a figure's rendering cost, to render the heaviest first.

    Counts what the figure holds without rendering it (the axes' ticks are not made; a
    figure given as a :class:`~hexiso.report.document.FigureSpec` is built here): 100 per
    axes (ticks, labels, layout), 1 per artist in an axes (lines, collections,
    patches, texts, images) and 1 per 100 data points (of the lines, and the paths or
    offsets of the collections).

    Parameters
    ----------
    fig : FigureItem
        The figure (one without axes counts 0).

    Returns
    -------
    float
        The estimate, in the units above; only the order of the figures matters.
    """
    try:
        drawn = fig.drawn
    except Exception as exc:
        exc.add_note(f"while drawing the report figure {fig.key!r}")
        raise
    cost = 0.0
    for ax in getattr(drawn, "axes", ()):
        lines, collections = ax.lines, ax.collections
        cost += 100 + len(lines) + len(collections)
        cost += len(ax.patches) + len(ax.texts) + len(ax.images)
        points = sum(len(line.get_xdata()) for line in lines)
        points += sum(max(len(c.get_paths()), len(c.get_offsets())) for c in collections)
        cost += points / 100
    return cost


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


def render_figures(
    figures: Sequence[FigureItem],
    root: Path,
    *,
    jobs: int | None = None,
    close_in_children: Sequence[int] = (),
    cache: Any = None,
    svg: bool = True,
) -> dict[str, bytes]:
    """Save every figure as PNG and SVG into ``root/figures``, by one or more processes.

    With a model cache, a figure whose files are in it (:mod:`hexiso.report.figcache`)
    is copied from there without being drawn, and every figure rendered here that has a
    key is stored in it.

    Parameters
    ----------
    figures : sequence of FigureItem
        The figures, keys distinct.
    root : Path
        The report folder (``figures/`` in it is made if there are figures; it holds no
        file of their names).
    jobs : int or None
        Processes (see :func:`render_processes`); 1 renders serially in this process.
    close_in_children : sequence of int
        File descriptors that a forked child closes first: the output folder's lock, so
        that no child holds it.
    cache : ModelCache or FigureCache, optional
        Where rendered figures are looked up and stored (None or disabled: nowhere); a
        :class:`~hexiso.report.figcache.FigureCache` brings the digests it has made.
    svg : bool
        Write each figure's SVG too (False: PNG files only).

    Returns
    -------
    dict of str to bytes
        The PNG content of each figure by key, in the order of ``figures``; the files are
        the same whatever the number of processes.
    """
    folder = root / "figures"
    if figures:
        folder.mkdir(parents=True, exist_ok=True)
    if isinstance(cache, FigureCache):
        store: FigureCache | None = dataclasses.replace(cache, svg=svg)
    else:
        store = FigureCache.of(cache, PNG_DPI, svg=svg)
    keys = {f.key: store.key(f) for f in figures} if store is not None else {}
    pngs: dict[str, bytes] = {}
    for f in figures:
        key = keys.get(f.key)
        found = store.get(key) if store is not None and key is not None else None
        if found is not None:
            _write(folder, f.key, *found)
            pngs[f.key] = found[0]
    todo = [f for f in figures if f.key not in pngs]
    pngs.update(_render_all(todo, folder, jobs, tuple(close_in_children), svg))
    for f in todo:
        key = keys.get(f.key)
        if store is not None and key is not None:
            vector = _paths(folder, f.key)[1].read_bytes() if svg else None
            store.put(key, pngs[f.key], vector)
    return {f.key: pngs[f.key] for f in figures}


def _render_all(
    figures: Sequence[FigureItem],
    folder: Path,
    jobs: int | None,
    close: tuple[int, ...],
    svg: bool,
) -> dict[str, bytes]:
    """Render ``figures`` into ``folder`` (see :func:`render_figures`): PNGs by key."""
    n = render_processes(jobs, len(figures))
    if n == 1:
        return {f.key: render_figure(f, folder, svg=svg) for f in figures}
    costs = [figure_cost(f) for f in figures]
    order = [figures[i] for i in sorted(range(len(figures)), key=lambda i: -costs[i])]
    mine: dict[str, bytes] = {}
    children_ok = _render_shared(order, folder, n, mine, close, svg)
    pngs: dict[str, bytes] = {}
    for f in figures:
        if f.key in mine:
            pngs[f.key] = mine[f.key]
        else:
            done = _read_back(folder, f.key, svg) if children_ok else None
            pngs[f.key] = done if done is not None else render_figure(f, folder, svg=svg)
    return pngs


def _read_back(folder: Path, key: str, svg: bool) -> bytes | None:
    """The PNG that a child wrote for ``key`` (None if its PNG, or its SVG with ``svg``,
    is missing)."""
    png_path, svg_path = _paths(folder, key)
    if svg and not svg_path.is_file():
        return None
    with contextlib.suppress(FileNotFoundError):
        data = png_path.read_bytes()
        return data or None
    return None


def _take(
    order: Sequence[FigureItem],
    folder: Path,
    pngs: dict[str, bytes],
    parent: int | None,
    svg: bool,
) -> None:
    """Render every figure of ``order`` that no other process has claimed yet (with its
    SVG when ``svg``).

    ``parent`` is the pid of the process that forked this one (None in the caller): a
    child stops when it is no longer its parent's.
    """
    for fig in order:
        if parent is not None and os.getppid() != parent:
            return
        if create_exclusively(_paths(folder, fig.key)[0]):
            pngs[fig.key] = render_figure(fig, folder, svg=svg)


def _child(
    order: Sequence[FigureItem], folder: Path, parent: int, close: tuple[int, ...], svg: bool
) -> NoReturn:
    """A forked child: close ``close``, render its share of ``order``, :func:`os._exit`."""
    code = 1
    try:
        start_child(parent, close)
        _take(order, folder, {}, parent, svg)
        code = 0
    finally:
        os._exit(code)


def _render_shared(
    order: Sequence[FigureItem],
    folder: Path,
    n: int,
    pngs: dict[str, bytes],
    close: tuple[int, ...],
    svg: bool,
) -> bool:
    """Render ``order`` with ``n - 1`` forked children; this process's PNGs into ``pngs``.

    The children close the descriptors ``close`` first.

    Returns
    -------
    bool
        Whether every child exited with status 0 (a fork that failed counts as a child
        that rendered nothing).
    """
    parent = os.getpid()
    pids: list[int] = []
    try:
        for _ in range(n - 1):
            try:
                pid = os.fork()
            except OSError:
                break
            if pid == 0:
                _child(order, folder, parent, close, svg)  # never returns
            pids.append(pid)
        _take(order, folder, pngs, None, svg)
        ok = True
        while pids:
            status = os.waitpid(pids[0], 0)[1]
            pids.pop(0)
            ok = ok and os.waitstatus_to_exitcode(status) == 0
        return ok
    finally:
        for pid in (p for p in pids if p > 0):  # never 0: the whole process group
            kill_child(pid)
