"""Report figures rendered while the study runs, into the model cache.

A study's steps are mostly one busy core (the telescope's eigen-solution, the design
searches, the frequency responses); its report's figures are drawn at the end.
:class:`EarlyFigures` moves that work into the idle time: after each step it presents the
step (as :func:`~hexiso.report.present_study` will, with the presentations of the steps
before it) and a forked process (:class:`hexiso.infra.fork.Forked`) draws the step's
figures into the model cache (:mod:`hexiso.report.figcache`) while the study goes on with
the next step; a step that shares a part of its result before it ends (the telescope
model, :meth:`~hexiso.study.step.StepContext.share`) has the figures drawn from it
sent at once. The warm-up process draws the figures of the first steps ahead of the
study (:func:`figures_ahead`). When the report is written its figures are found in the
cache; the report writer draws those still missing, waiting for a figure another process
is drawing (each figure is drawn under its cache entry's lock, by the first process that
takes it). Nothing else changes: the files are those of a rendering at the end (the same
key, the same code).

One process at a time: the figures of steps that finish while it is busy wait for the
next one (or for the report writer). Without :func:`os.fork` or a writable model cache
nothing is rendered early.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from hexiso.infra.cache import key_digest
from hexiso.infra.fork import Forked
from hexiso.report.document import FigureItem
from hexiso.report.presenters import (
    PresentContext,
    Presenter,
    SharedFigures,
    default_presenters,
    default_shared_figures,
    present_result,
)
from hexiso.report.render import Placed, draw_free, study_figure_cache
from hexiso.study.step import StepRecord

if TYPE_CHECKING:
    from hexiso.report.document import Presentation
    from hexiso.study.inputs import StudyInputs

__all__ = ["EarlyFigures", "figures_ahead"]


class EarlyFigures:
    """Render each finished step's figures into the model cache in a forked process.

    Parameters
    ----------
    inputs : StudyInputs
        The study's inputs (their model cache receives the figures).
    forked : Forked
        The processes that draw them (disabled: nothing is rendered early).
    presenters : mapping of type to presenter, optional
        As for :func:`~hexiso.report.present_study`.

    Notes
    -----
    Pass :meth:`step_done` to :func:`hexiso.study.run_study` as ``on_record`` and
    :meth:`shared` as ``on_share``.
    """

    def __init__(
        self,
        inputs: StudyInputs,
        forked: Forked,
        *,
        presenters: Mapping[type, Presenter] | None = None,
    ) -> None:
        self._inputs = inputs
        self._forked = forked
        #: The figure cache the figures go to (None: nothing is rendered early). Pass it
        #: to :func:`~hexiso.report.write_report` (``cache=``): it knows the digests of
        #: the arguments already.
        self.store = study_figure_cache(inputs) if forked.enabled else None
        self._known = {**default_presenters(), **(presenters or {})}
        self._done: list[tuple[str, Presentation]] = []
        self._from_shared: dict[str, SharedFigures] = default_shared_figures()
        self._shared: dict[str, dict[str, object]] = {}
        self._queued: set[str] = set()
        self._waiting: list[Placed] = []
        #: The keys of the figures handed to a forked process, in order.
        self.sent: list[str] = []

    @property
    def busy(self) -> bool:
        """Whether a forked process is drawing now."""
        return self._forked.busy

    def step_done(self, records: Sequence[StepRecord]) -> None:
        """Present the last of ``records`` (the steps so far) and send its figures that
        are not in the cache yet."""
        if self.store is None:
            return
        rec = records[-1]
        ctx = PresentContext(self._inputs, tuple(self._done))
        presentation = present_result(rec.step.name, rec.result, ctx, self._known)
        self._done.append((rec.step.name, presentation))
        self._queue(presentation.figures)

    def shared(self, step: str, name: str, value: object) -> None:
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
        """Queue the figures not in the cache nor queued already; hand the queue to a new
        process when none is busy."""
        store = self.store
        if store is None:
            return
        for fig in figures:
            key = store.key(fig)
            if key is None or store.has(key) or key_digest(key) in self._queued:
                continue
            self._queued.add(key_digest(key))
            self._waiting.append((fig, store, key))
        if self._waiting and not self._forked.busy:
            # imported once here, before the first fork, rather than by every forked
            # process (about 0.5 s each)
            import matplotlib.figure  # noqa: F401

            batch, self._waiting = self._waiting, []
            if self._forked.start(lambda: draw_free(batch)):
                self.sent += [fig.key for fig, _, _ in batch]


def figures_ahead(inputs: StudyInputs) -> None:
    """Render the figures of the steps that need no telescope modes into the model cache,
    ahead of the study: the last work of the warm-up (:func:`hexiso.study.warmup.warm_up`).

    Their results are computed as the study computes them
    (:func:`hexiso.study.steps.results_ahead`) and presented as the report presents them;
    each figure missing from the cache is rendered into it under its key, so the study
    finds the files there when it reaches those steps (with other steps, or another
    result, the keys differ and nothing is used: the work is only lost).

    Parameters
    ----------
    inputs : StudyInputs
        The study's inputs (their model cache receives the figures).
    """
    from hexiso.study.steps import results_ahead

    store = study_figure_cache(inputs)
    if store is None:  # no cache: nowhere to put them
        return
    known = default_presenters()
    done: list[tuple[str, Presentation]] = []
    for name, result in results_ahead(inputs):
        presentation = present_result(name, result, PresentContext(inputs, tuple(done)), known)
        done.append((name, presentation))
        placed = [(fig, store, key) for fig in presentation.figures if (key := store.key(fig))]
        draw_free(placed)
