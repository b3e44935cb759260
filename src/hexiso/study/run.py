"""Running a study: the default steps with the dependencies of the chosen ones."""

from __future__ import annotations

import time
from collections.abc import Sequence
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
) -> StudyResult:
    """Run the steps of a study, every dependency first.

    Parameters
    ----------
    inputs : StudyInputs
        From :func:`hexiso.study.inputs.load_inputs`.
    steps : sequence of Step, optional
        Default: :func:`hexiso.study.steps.default_steps`. A step they need that is not
        in the list is taken from the default steps (see :func:`resolve_steps`).
    progress : callable, optional
        ``progress(step_name, message)``; called when each step starts and with the
        step's own messages. Nothing is printed without it.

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
        ctx = StepContext(inputs, step.name, progress)
        ctx.say(step.title)
        kwargs = {n: results[n] for n in step.needs}
        kwargs.update({n: results.get(n) for n in step.uses})
        t0 = time.perf_counter()
        result = step.run(ctx, **kwargs)
        seconds = time.perf_counter() - t0
        results[step.name] = result
        records.append(StepRecord(step, result, seconds, dict(ctx.timings)))
    return StudyResult(inputs, tuple(records), time.perf_counter() - t_study, started)
