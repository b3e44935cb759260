"""Progress on stderr: one line per stage, and a bar per counted stage on a terminal.

The computations report through ``progress(message)``; a message of a counted stage is a
:class:`~hexiso.core.progress.ProgressEvent` (the block Lanczos iterations of
:func:`hexiso.core.eigen.eigenmodes`). :class:`StageProgress` prints every plain message
as a line with the elapsed seconds, as :class:`hexiso.cli.args.Progress` does. The
events drive a progress bar (tqdm) when the stream is a terminal; otherwise (a file, a
pipe, a CI log) they print nothing, so a log holds the stage lines only, without
repeated iteration lines and without the bar's carriage returns and escape codes.
"""

from __future__ import annotations

import sys
import time
from types import TracebackType
from typing import TYPE_CHECKING, TextIO

from hexiso.core.progress import ProgressEvent

if TYPE_CHECKING:
    from tqdm import tqdm

__all__ = ["StageProgress", "is_terminal"]


def is_terminal(stream: object) -> bool:
    """Whether ``stream`` is an interactive terminal (False when it cannot say)."""
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty()) if callable(isatty) else False
    except (OSError, ValueError):  # a closed or detached stream
        return False


class StageProgress:
    """A ``progress(message)`` for the command line: stage lines, and bars on a terminal.

    Parameters
    ----------
    quiet : bool
        Print nothing (``--json``); :meth:`elapsed` still counts.
    stream : text stream, optional
        Where to print (default: ``sys.stderr`` when called).
    bars : bool, optional
        Draw the counted stages as bars; default: whether ``stream`` is a terminal.

    Notes
    -----
    Use it as a context manager (or call :meth:`close`) so that an open bar is finished
    before anything else is printed. A plain message closes the bar of the stage before
    it; an event of another stage, or one that completes its stage, too.
    """

    def __init__(
        self, *, quiet: bool = False, stream: TextIO | None = None, bars: bool | None = None
    ) -> None:
        self._quiet = quiet
        self._stream = stream
        self._bars = bars
        self._bar: tqdm[None] | None = None
        self._bar_key: tuple[str, str] | None = None
        self._t_start = time.perf_counter()

    @property
    def stream(self) -> TextIO:
        """The stream printed to."""
        return self._stream if self._stream is not None else sys.stderr

    @property
    def bars(self) -> bool:
        """Whether counted stages are drawn as bars."""
        return is_terminal(self.stream) if self._bars is None else self._bars

    def elapsed(self) -> float:
        """Seconds since this printer was made, s."""
        return time.perf_counter() - self._t_start

    def __call__(self, message: str, prefix: str = "") -> None:
        """Report ``message`` (``prefix``: the study step it belongs to, or "")."""
        if self._quiet:
            return
        if isinstance(message, ProgressEvent):
            if self.bars:
                self._update_bar(message, prefix)
            return
        self.close()
        head = f"{prefix}: " if prefix else ""
        print(f"  [{self.elapsed():6.1f} s] {head}{message}", file=self.stream)

    def step(self, step: str, message: str) -> None:
        """The study's ``progress(step, message)``: :meth:`__call__` with the step's name."""
        self(message, prefix=step)

    def _update_bar(self, event: ProgressEvent, prefix: str) -> None:
        key = (prefix, event.stage)
        if self._bar is not None and self._bar_key != key:
            self.close()
        if self._bar is None:
            from tqdm import tqdm

            head = f"{prefix}: " if prefix else ""
            self._bar = tqdm(
                total=event.total,
                desc=f"  [{self.elapsed():6.1f} s] {head}{event.stage}",
                unit=f" {event.unit}" if event.unit else "it",
                file=self.stream,
                leave=True,
                dynamic_ncols=True,
            )
            self._bar_key = key
        bar = self._bar
        if event.total is not None and bar.total != event.total:
            bar.total = event.total
        bar.set_postfix_str(event.detail, refresh=False)
        if event.done >= bar.n:
            bar.update(event.done - bar.n)
        else:
            bar.n = event.done
            bar.refresh()
        if event.finished:
            self.close()

    def close(self) -> None:
        """Finish the open bar, if any (it stays on the terminal, complete)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
            self._bar_key = None

    def __enter__(self) -> StageProgress:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
