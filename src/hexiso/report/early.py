"""Report figures rendered while the study runs, into the model cache.

A study's steps are mostly one busy core (the design searches, the frequency responses);
its report's figures are drawn at the end. :class:`EarlyFigures` moves that work into
the idle time: after each step it presents the step (as :func:`~hexiso.report.present_study`
will, with the presentations of the steps before it) and a forked process draws and
renders the step's figures into the model cache (:mod:`hexiso.report.figcache`), while
the study goes on with the next step. When the report is written its figures are then
found in the cache. Nothing else changes: the files are those of a rendering at the end
(the same key, the same code), and a figure that is not ready (its process still busy,
or failed) is rendered by the report writer as before.

One process at a time: the figures of steps that finish while it is busy wait for the
next one. When the study ends, the study's process renders the waiting figures itself,
one at a time, and hands the last one waiting to a new process whenever none is busy;
with none waiting, it takes the busy process's figures from the last, so that both cores
draw until none is left. The warm-up process draws the figures of the
first steps ahead of the study (:meth:`EarlyFigures.ahead`, :func:`figures_ahead`), so
the same figure may be wanted by two processes: each figure is drawn by the first that
claims it (:class:`hexiso.infra.fork.Claims`) and skipped by the others, and the study waits
for the warm-up to finish the one it draws (:meth:`hexiso.study.warmup.Warmup.finish`).
Without :func:`os.fork`, without a writable model cache, or with ``enabled=False``
nothing is rendered early. The processes never write anywhere but the cache, close the
output folder's lock, and are killed on any exception of the study (and by the kernel
when the study's process is killed, on Linux).
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
from collections.abc import Callable, Mapping, Sequence
from types import TracebackType
from typing import Any

from hexiso.infra.cache import key_digest
from hexiso.infra.fork import Claims, kill_child, start_child
from hexiso.report.document import FigureItem
from hexiso.report.figcache import FIGURE_KIND, FigureCache
from hexiso.report.presenters import (
    PresentContext,
    Presenter,
    SharedFigures,
    default_presenters,
    default_shared_figures,
    present_result,
)
from hexiso.report.render import figure_files, study_figure_cache
from hexiso.study.runner import StepRecord

__all__ = ["EarlyFigures", "figures_ahead"]


class EarlyFigures:
    """Render each finished step's figures into the model cache in a forked process.

    Parameters
    ----------
    inputs : StudyInputs
        The study's inputs (their model cache receives the figures).
    close_in_children : sequence of int
        File descriptors a forked process closes first (the output folder's lock).
    presenters : mapping of type to presenter, optional
        As for :func:`~hexiso.report.present_study`.
    enabled : bool
        False renders nothing early.

    Notes
    -----
    Use as a context manager around the study, and pass :meth:`step_done` to
    :func:`hexiso.study.run_study` as ``on_record``; leaving the block waits for the
    process that is rendering (or kills it on an exception).
    """

    def __init__(
        self,
        inputs: Any,
        *,
        close_in_children: Sequence[int] = (),
        presenters: Mapping[type, Presenter] | None = None,
        enabled: bool = True,
    ) -> None:
        cache = inputs.model_cache
        self._inputs = inputs
        on = enabled and cache.enabled and hasattr(os, "fork")
        #: The figure cache the figures go to (None: nothing is rendered early). Pass it
        #: to :func:`~hexiso.report.write_report` (``cache=``): it knows the digests of
        #: the arguments already.
        self.store = study_figure_cache(inputs) if on else None
        self._close = tuple(close_in_children)
        #: Who draws which figure, among this process and those it forks.
        self._claims = Claims() if on else None
        self._known = {**default_presenters(), **(presenters or {})}
        self._done: list[tuple[str, Any]] = []
        self._from_shared: dict[str, SharedFigures] = default_shared_figures()
        self._shared: dict[str, dict[str, Any]] = {}
        #: The figures already queued, by their keys' digests.
        self._queued: set[str] = set()
        self._waiting: list[tuple[FigureItem, dict[str, Any]]] = []
        self._pid: int | None = None
        #: The figures handed to the last process forked, in its order.
        self._inflight: list[tuple[FigureItem, dict[str, Any]]] = []
        #: The figures handed to a forked process, by key.
        self.sent: list[str] = []

    @property
    def active(self) -> bool:
        """Whether figures are rendered early."""
        return self.store is not None

    @property
    def busy(self) -> bool:
        """Whether a forked process is rendering now."""
        self._reap(block=False)
        return self._pid is not None

    def step_done(self, records: Sequence[StepRecord]) -> None:
        """Present the last of ``records`` (the steps so far) and send its figures that
        are not in the cache yet."""
        store = self.store
        if store is None:
            return
        rec = records[-1]
        ctx = PresentContext(self._inputs, tuple(self._done))
        presentation = present_result(rec.step.name, rec.result, ctx, self._known)
        self._done.append((rec.step.name, presentation))
        self._queue(presentation.figures)

    def shared(self, step: str, name: str, value: Any) -> None:
        """A part of ``step``'s result shared before it ends (``on_share`` of
        :func:`hexiso.study.run_study`): send the step's figures that it makes drawable
        (:func:`~hexiso.report.presenters.default_shared_figures`)."""
        figures = self._from_shared.get(step)
        if self.store is None or figures is None:
            return
        known = self._shared.setdefault(step, {})
        known[name] = value
        self._queue(figures(known))

    def _queue(self, figures: Sequence[FigureItem]) -> None:
        """Queue the figures not in the cache nor queued already; start a process for
        the queue when none is busy."""
        store = self.store
        assert store is not None
        for fig in figures:
            key = store.key(fig)
            if key is None or store.cache.has(FIGURE_KIND, key):
                continue
            digest = key_digest(key)
            if digest not in self._queued:
                self._queued.add(digest)
                self._waiting.append((fig, key))
        self._reap(block=False)
        if self._pid is None and self._waiting:
            self._start(self._waiting)
            self._waiting = []

    @property
    def pending(self) -> bool:
        """Whether figures are being rendered or wait for a process."""
        return bool(self._waiting) or self.busy

    def wait(self) -> None:
        """Render the waiting figures, here one at a time from the first and in a new
        process for the last whenever none is busy; then, while the process is busy,
        those handed to it from its last (each is drawn by the first process that claims
        it); then wait for the process."""
        store = self.store
        while store is not None and (self._waiting or (self._inflight and self.busy)):
            if not self._waiting:
                fig, key = self._inflight.pop()
                _render_one(fig, key, store, self._claims)
                continue
            if len(self._waiting) > 1 and not self.busy:
                self._start([self._waiting.pop()])
            fig, key = self._waiting.pop(0)
            _render_one(fig, key, store, self._claims)
            self.sent.append(fig.key)
        self._waiting = []
        self._reap(block=True)

    def ahead(self, inputs: Any, announced: Callable[[str, str], Any]) -> None:
        """:func:`figures_ahead` with this object's claims: the ``then`` of
        :class:`hexiso.study.warmup.Warmup` (in its forked process)."""
        figures_ahead(inputs, announced, claims=self._claims)

    def __enter__(self) -> EarlyFigures:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        try:
            if kind is None:
                self.wait()
            elif self._pid is not None:
                kill_child(self._pid)
                self._pid = None
        finally:
            if self._claims is not None:
                self._claims.close()

    def _reap(self, *, block: bool) -> None:
        if self._pid is None:
            return
        with contextlib.suppress(ChildProcessError):
            pid, _ = os.waitpid(self._pid, 0 if block else os.WNOHANG)
            if pid == 0:
                return
        self._pid = None

    def _start(self, figures: list[tuple[FigureItem, dict[str, Any]]]) -> None:
        assert self.store is not None
        # imported here once, before the first fork, rather than by every forked process
        # (about 0.5 s each); the study's process draws figures at the end in any case
        import matplotlib.figure  # noqa: F401

        parent = os.getpid()
        try:
            pid = os.fork()
        except OSError:
            return
        if pid == 0:
            _render_into_cache(figures, self.store, self._claims, parent, self._close)
        self._pid = pid
        self._inflight = list(figures)
        self.sent += [f.key for f, _ in figures]


def figures_ahead(inputs: Any, announced: Any, *, claims: Claims | None = None) -> None:
    """Render the figures of the steps that need no telescope modes into the model cache,
    ahead of the study: the ``then`` of :class:`hexiso.study.warmup.Warmup`.

    Their results are computed as the study computes them
    (:func:`hexiso.study.steps.results_ahead`) and presented as the report presents them;
    each figure missing from the cache is rendered into it under its key, so the study
    finds the files there when it reaches those steps (with other steps, or another
    result, the keys differ and nothing is used: the work is only lost).

    Parameters
    ----------
    inputs : StudyInputs
        The study's inputs (their model cache receives the figures).
    announced : callable
        ``announced(step, name)``, as given by the warm-up.
    claims : Claims, optional
        Shared with the processes that may draw the same figures (a figure another has
        claimed is skipped).
    """
    from hexiso.study.steps import results_ahead

    store = study_figure_cache(inputs)
    if store is None:  # no cache: nowhere to put them
        return
    known = default_presenters()
    done: list[tuple[str, Any]] = []
    for name, result in results_ahead(inputs, announced):
        presentation = present_result(name, result, PresentContext(inputs, tuple(done)), known)
        done.append((name, presentation))
        for fig in presentation.figures:
            key = store.key(fig)
            if key is not None:
                _render_one(fig, key, store, claims)


def _render_into_cache(
    figures: list[tuple[FigureItem, dict[str, Any]]],
    store: FigureCache,
    claims: Claims | None,
    parent: int,
    close: tuple[int, ...],
) -> None:
    """A forked process: render the figures into the cache under their keys, then leave
    (a figure that fails is skipped)."""
    code = 1
    try:
        start_child(parent, close)
        # the caller reports what goes wrong with the cache; this process stays silent
        store = dataclasses.replace(store, cache=dataclasses.replace(store.cache, notify=None))
        for fig, key in figures:
            _render_one(fig, key, store, claims)
        code = 0
    finally:
        os._exit(code)


def _render_one(
    fig: FigureItem, key: dict[str, Any], store: FigureCache, claims: Claims | None = None
) -> None:
    """Render ``fig`` into the cache under ``key`` unless it is there or another process
    has claimed it (a failure is left to the report writer, which draws the figure again
    and says why)."""
    if store.cache.has(FIGURE_KIND, key):
        return
    if claims is not None and not claims.take(key_digest(key)):
        return
    try:
        store.put(key, *figure_files(fig, svg=store.svg))
    except Exception:
        return
