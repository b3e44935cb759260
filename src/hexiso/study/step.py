"""The steps of a study: what a step is (:class:`Step`), what it sees while it runs
(:class:`StepContext`), what it leaves (:class:`StepRecord`), the finished study
(:class:`StudyResult`) and the order that runs every dependency first
(:func:`resolve_steps`); :func:`hexiso.study.run.run_study` runs them.

A :class:`Step` names the steps it ``needs`` (required: they are added when they are
not in the list) and the steps it ``uses`` (optional: passed when they run, ``None``
otherwise; the step documents its fallback). :func:`~hexiso.study.run.run_study` calls
``step.run(ctx, **inputs)`` with one keyword argument per dependency, named after the
step, holding that step's typed result. Nothing is shared through strings or dicts.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field

from hexiso.errors import InputError
from hexiso.study.inputs import StudyInputs, StudySettings

__all__ = [
    "Progress",
    "Skipped",
    "Step",
    "StepContext",
    "StepRecord",
    "StudyResult",
    "resolve_steps",
]

#: ``progress(step_name, message)``: called with status messages while a study runs.
Progress = Callable[[str, str], None]


@dataclass(frozen=True)
class Skipped:
    """The result of a step that does not apply.

    Attributes
    ----------
    reason : str
        Why (a sentence of the report, inline ``code`` allowed).
    """

    reason: str


@dataclass(frozen=True)
class Step:
    """One step of a study.

    Attributes
    ----------
    name : str
        Its key in ``results.json``, in :meth:`StudyResult.record` and the keyword under
        which its result is passed to the steps that depend on it (an identifier).
    title : str
        The report section's heading.
    run : callable
        ``run(ctx, **inputs) -> result``: ``ctx`` a :class:`StepContext`, one keyword per
        name of ``needs`` and ``uses``; returns a frozen result (or :class:`Skipped`).
    needs : tuple of str
        Steps whose results it requires; added to the study when absent.
    uses : tuple of str
        Steps whose results it takes when they run (``None`` otherwise).
    warm : callable, optional
        ``warm(inputs) -> None``: fills the model cache with what ``run`` will read from
        it (its costly part), in a forked process while the steps before it run
        (:func:`hexiso.study.warmup.warm_up`).
    """

    name: str
    title: str
    run: Callable[..., object]
    needs: tuple[str, ...] = ()
    uses: tuple[str, ...] = ()
    warm: Callable[[StudyInputs], None] | None = None


@dataclass(frozen=True, eq=False)
class StepContext:
    """What a running step sees besides its inputs.

    Attributes
    ----------
    inputs : StudyInputs
    step : str
        The name of the running step.
    progress : callable or None
        ``progress(step, message)``.
    timings : dict of str to float
        Sub-stage wall times of this step, s (filled by :meth:`timer`).
    """

    inputs: StudyInputs
    step: str
    progress: Progress | None = None
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def settings(self) -> StudySettings:
        """The study settings."""
        return self.inputs.settings

    def say(self, message: str) -> None:
        """Report progress of the running step (nothing when no callback)."""
        if self.progress is not None:
            self.progress(self.step, message)

    @contextlib.contextmanager
    def timer(self, stage: str) -> Iterator[None]:
        """Time a sub-stage of the running step (added to the timing table)."""
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.timings[stage] = self.timings.get(stage, 0.0) + time.perf_counter() - t0


@dataclass(frozen=True, eq=False)
class StepRecord:
    """A finished step.

    Attributes
    ----------
    step : Step
    result : object
        The step's typed result (or :class:`Skipped`).
    seconds : float
        Wall time of the step, s.
    timings : mapping of str to float
        Its sub-stage wall times, s.
    """

    step: Step
    result: object
    seconds: float
    timings: Mapping[str, float] = field(default_factory=dict)

    @property
    def skipped(self) -> bool:
        """Whether the step did not apply."""
        return isinstance(self.result, Skipped)


@dataclass(frozen=True, eq=False)
class StudyResult:
    """A finished study.

    Attributes
    ----------
    inputs : StudyInputs
    records : tuple of StepRecord
        In the order they ran.
    seconds : float
        Wall time of the study (without the report), s.
    started : str
        ISO 8601 local time of the start.
    """

    inputs: StudyInputs
    records: tuple[StepRecord, ...]
    seconds: float
    started: str

    def record(self, name: str) -> StepRecord:
        """The record of a step by name (KeyError if it did not run)."""
        for r in self.records:
            if r.step.name == name:
                return r
        raise KeyError(name)

    def result(self, name: str) -> object:
        """The result of a step by name (KeyError if it did not run)."""
        return self.record(name).result

    def timing_rows(self) -> list[tuple[str, str, float]]:
        """(step, stage, seconds): each step, then its sub-stages."""
        rows: list[tuple[str, str, float]] = []
        for r in self.records:
            rows.append((r.step.name, "(step total)", r.seconds))
            rows.extend((r.step.name, k, v) for k, v in r.timings.items())
        return rows


def resolve_steps(steps: Sequence[Step], catalog: Sequence[Step] = ()) -> tuple[Step, ...]:
    """The steps in an order that runs every dependency first.

    Parameters
    ----------
    steps : sequence of Step
        The steps asked for, in their preferred order.
    catalog : sequence of Step
        Where a required step that is not in ``steps`` is taken from (the default steps).

    Returns
    -------
    tuple of Step
        ``steps`` plus the required steps they pulled in; a step runs after every step
        it ``needs`` and after every step it ``uses`` that is in the study.

    Raises
    ------
    InputError
        For two steps of one name, a required step found nowhere (the message names the
        step that needs it), or a cycle.
    """
    names = [s.name for s in steps]
    if len(set(names)) != len(names):
        raise InputError("steps", names, "unique step names")
    known = {s.name: s for s in catalog}
    chosen = {s.name: s for s in steps}
    pending = list(steps)
    while pending:
        step = pending.pop()
        for need in step.needs:
            if need in chosen:
                continue
            if need not in known:
                raise InputError(
                    "steps", names, f"a step named {need!r} (step {step.name!r} needs it)"
                )
            chosen[need] = known[need]
            pending.append(known[need])
    order: list[Step] = []
    state: dict[str, str] = {}

    def visit(step: Step) -> None:
        if state.get(step.name) == "done":
            return
        if state.get(step.name) == "open":
            raise InputError("steps", names, f"steps without a dependency cycle (at {step.name!r})")
        state[step.name] = "open"
        for dep in (*step.needs, *step.uses):
            if dep in chosen:
                visit(chosen[dep])
        state[step.name] = "done"
        order.append(step)

    for step in steps:
        visit(step)
    return tuple(order)
