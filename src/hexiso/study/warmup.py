"""The model cache filled ahead of the steps that read it, in one forked process.

A step whose costly part is cached (the design searches of ``optimisation``,
:func:`hexiso.design.cached.cached_search`) can give a ``warm`` function
(:class:`~hexiso.study.step.Step`). :func:`warm_up` runs those functions in one forked
process (:class:`hexiso.infra.fork.Forked`, niced) from the start of the study, on the
other core, while the study's process runs the steps before them (the telescope's
eigen-solution). Each entry is built under its cache lock: when the study reaches such a
step, the step finds its results in the cache, or waits for the entry being built and
reads it. The same code computes them under the same keys, so a study gives the numbers
it gives without the warm-up (a warm run's).

A warm function that needs what a step before it computes on the way reads it through
the cache too: the telescope model's mass properties come from the model the telescope
step stores as soon as it is assembled (:func:`hexiso.study.steps.telescope.mass_properties_of`
waits for it), seconds before its modes.

Nothing is warmed without a writable model cache, or when the processes are disabled;
a failure only means that the study computes the step itself.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence

from hexiso.infra.fork import Forked
from hexiso.study.inputs import StudyInputs
from hexiso.study.step import Step

__all__ = ["warm_up"]


def warm_up(
    forked: Forked,
    inputs: StudyInputs,
    steps: Sequence[Step],
    then: Callable[[StudyInputs], object] | None = None,
) -> bool:
    """Start the process that runs the ``warm`` functions of ``steps``, in order, then
    ``then(inputs)`` (more work ahead of the study, e.g.
    :func:`hexiso.report.ahead.figures_ahead`).

    Parameters
    ----------
    forked : Forked
        Where the process is started (niced: the study's own process keeps its cores).
    inputs : StudyInputs
        The study's inputs; their model cache is filled (silently: the study's own
        process reports on the cache).
    steps : sequence of Step
        The study's steps.
    then : callable, optional
        Run after the warm functions.

    Returns
    -------
    bool
        Whether a process was started (not without a warm function or ``then``, a
        writable cache, or :func:`os.fork`).
    """
    warm = [s.warm for s in steps if s.warm is not None]
    cache = inputs.model_cache
    if not (warm or then) or not cache.enabled:
        return False
    quiet = dataclasses.replace(inputs, cache=dataclasses.replace(cache, notify=None))

    def work() -> None:
        for fn in warm:
            fn(quiet)
        if then is not None:
            then(quiet)

    return forked.start(work)
