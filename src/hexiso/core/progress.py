"""Progress messages that also say how far a stage has come.

Long computations report through a ``progress(message: str)`` callback. A message that
belongs to a counted stage (the iterations of an eigensolver) is a :class:`ProgressEvent`:
a ``str`` whose text is the plain message, so every callback that prints or stores
strings keeps working unchanged, and whose attributes tell a progress bar the stage, the
count done and the count expected. The callback chains that pass messages on
(``StepContext.say``, the telescope builders) hand the same object through, so the
command line recognises it with ``isinstance(message, ProgressEvent)``.
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = ["ProgressEvent"]


class ProgressEvent(str):
    """A progress message of a counted stage.

    Parameters
    ----------
    message : str
        The plain text (what a callback that prints strings prints).
    stage : str
        The name of the stage: consecutive events of one stage share it.
    done : int
        Units done so far, >= 0.
    total : int or None
        Units expected (None: not known in advance).
    unit : str
        What is counted (``"modes"``).
    detail : str
        A short state besides the count (``"84 vectors"``).

    Examples
    --------
    >>> e = ProgressEvent("block Lanczos: 24 vectors, 3 modes converged",
    ...                   stage="block Lanczos", done=3, total=12, unit="modes")
    >>> e.startswith("block Lanczos"), e.done, e.finished
    (True, 3, False)
    """

    stage: str
    done: int
    total: int | None
    unit: str
    detail: str

    def __new__(
        cls,
        message: str,
        *,
        stage: str,
        done: int,
        total: int | None = None,
        unit: str = "",
        detail: str = "",
    ) -> ProgressEvent:
        self = super().__new__(cls, message)
        self.stage = stage
        self.done = int(done)
        self.total = None if total is None else int(total)
        self.unit = unit
        self.detail = detail
        return self

    @property
    def finished(self) -> bool:
        """Whether the stage is complete (a known total reached)."""
        return self.total is not None and self.done >= self.total

    def __reduce__(
        self,
    ) -> tuple[Callable[..., ProgressEvent], tuple[str, str, int, int | None, str, str]]:
        # str's own pickling would drop the attributes
        return (_rebuild, (str(self), self.stage, self.done, self.total, self.unit, self.detail))


def _rebuild(
    message: str, stage: str, done: int, total: int | None, unit: str, detail: str
) -> ProgressEvent:
    return ProgressEvent(message, stage=stage, done=done, total=total, unit=unit, detail=detail)
