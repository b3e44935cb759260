"""The figures of a study's first steps, drawn ahead of the study into the model cache.

A study's first steps that need no telescope modes (``cubic``, ``optimisation``,
``transmissibility``) can be computed from the start, while the study's own process builds
the telescope: :func:`figures_ahead`, the last work of the warm-up
(:func:`hexiso.study.warmup.warm_up`), computes their results as the study computes them
(:func:`hexiso.study.steps.results_ahead`), presents them as the report presents them
and draws each figure missing from the model cache into it (:mod:`hexiso.report.figcache`)
under its key. When the report is written its figures are found in the cache; the report
writer draws those still missing, waiting for a figure another process is drawing (each
figure is drawn under its cache entry's lock, by the first process that takes it).
Nothing else changes: the files are those of a rendering at the end (the same key, the
same code).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from hexiso.report.presenters import PresentContext, default_presenters, present_result
from hexiso.report.render import draw_free, study_figure_cache

if TYPE_CHECKING:
    from hexiso.report.document import Presentation
    from hexiso.study.inputs import StudyInputs

__all__ = ["figures_ahead"]


def figures_ahead(inputs: StudyInputs) -> None:
    """Draw the figures of the steps that need no telescope modes into the model cache,
    ahead of the study.

    With other steps, or another result, the keys differ and nothing is used: the work
    is only lost.

    Parameters
    ----------
    inputs : StudyInputs
        The study's inputs (their model cache receives the figures; without one nothing
        is drawn).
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
        draw_free([(fig, store, key) for fig in presentation.figures if (key := store.key(fig))])
