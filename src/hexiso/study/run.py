"""Running a study: the default steps with the dependencies of the chosen ones."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

from hexiso.study.inputs import StudyInputs
from hexiso.study.step import (
    Progress,
    Step,
    StepContext,
    StepRecord,
    StudyResult,
    resolve_steps,
)
from hexiso.study.steps import default_steps

__all__ = ["run_study"]


def run_study(
    inputs: StudyInputs,
    steps: Sequence[Step] | None = None,
    *,
    progress: Progress | None = None,
    on_record: Callable[[tuple[StepRecord, ...]], object] | None = None,
    on_share: Callable[[str, str, object], object] | None = None,
) -> StudyResult:
    """Run the steps of a study, every dependency first.

    Parameters
    ----------
    inputs : StudyInputs
        From :func:`hexiso.io.study.load_inputs`.
    steps : sequence of Step, optional
        Default: :func:`hexiso.study.steps.default_steps`. A step they need that is not
        in the list is taken from the default steps (see :func:`resolve_steps`).
    progress : callable, optional
        ``progress(step_name, message)``; called when each step starts and with the
        step's own messages. Nothing is printed without it.
    on_record : callable, optional
        ``on_record(records)`` after each step, with the records of the steps so far
        (the last one just finished), e.g.
        :meth:`hexiso.report.early.EarlyFigures.step_done`.
    on_share : callable, optional
        ``on_share(step_name, name, value)`` when a step shares a part of its result
        before it ends (:meth:`~hexiso.study.step.StepContext.share`), e.g.
        :meth:`hexiso.report.early.EarlyFigures.shared`.

    Returns
    -------
    StudyResult

    Notes
    -----
    An exception in a step (or Ctrl-C) propagates: a study either finishes or leaves
    nothing behind.
    """
    catalog = default_steps()
    order = resolve_steps(catalog if steps is None else tuple(steps), catalog)
    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    results: dict[str, Any] = {}
    records: list[StepRecord] = []
    t_study = time.perf_counter()
    for step in order:
        ctx = StepContext(inputs, step.name, progress, sharer=on_share)
        ctx.say(step.title)
        kwargs = {n: results[n] for n in step.needs}
        kwargs.update({n: results.get(n) for n in step.uses})
        t0 = time.perf_counter()
        result = step.run(ctx, **kwargs)
        seconds = time.perf_counter() - t0
        results[step.name] = result
        records.append(StepRecord(step, result, seconds, dict(ctx.timings)))
        if on_record is not None:
            on_record(tuple(records))
    return StudyResult(inputs, tuple(records), time.perf_counter() - t_study, started)
