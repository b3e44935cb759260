"""Forked worker processes: the one process mechanism of the study's speed-ups.

:class:`Forked` runs functions in processes forked from the calling one
(:mod:`multiprocessing` with the ``fork`` start method): a function and everything it
reads are inherited, not pickled (a figure's arguments may hold a 100 MB telescope model
or a local function). Each process first closes the descriptors it must not hold (the
output folder's lock), has the kernel kill it when its parent dies (Linux), lowers its
priority (``nice``) and runs its BLAS on one thread, so that the calling process keeps
the cores it asks for. It writes only to the model cache (its entries are built under
their locks, :meth:`hexiso.infra.cache.ModelCache.building`, so that no two processes
build one entry and a process that wants an entry being built waits for it), stays
silent (a failure only means that the caller does the work itself) and leaves with
:func:`os._exit`, never running the caller's clean-up. Leaving the ``with`` block kills
the processes still running.

Without :func:`os.fork`, or with ``enabled=False``, nothing is forked: :meth:`start`
returns False and the caller does the work itself.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Sequence
from multiprocessing.process import BaseProcess
from types import TracebackType

__all__ = ["Forked"]

#: ``prctl`` option: the signal a process gets when its parent dies (linux/prctl.h).
_PR_SET_PDEATHSIG = 1


class Forked:
    """Functions run in processes forked from this one.

    Parameters
    ----------
    close : sequence of int
        File descriptors each process closes first (the output folder's lock).
    nice : int
        Niceness increment of each process (19: it takes only the time the caller
        leaves).
    enabled : bool
        False forks nothing.

    Examples
    --------
    >>> from pathlib import Path
    >>> with Forked(nice=19) as forked:
    ...     started = forked.start(lambda: Path("done").write_text("yes"))
    ...     forked.wait()
    >>> not started or Path("done").read_text() == "yes"
    True
    """

    def __init__(self, *, close: Sequence[int] = (), nice: int = 0, enabled: bool = True) -> None:
        self._close = tuple(close)
        self._nice = int(nice)
        self.enabled = enabled and hasattr(os, "fork")
        self._processes: list[BaseProcess] = []

    def start(self, work: Callable[[], object]) -> bool:
        """Run ``work()`` in a new forked process; False when nothing was forked
        (disabled, or the fork failed: do the work here)."""
        if not self.enabled:
            return False
        context = multiprocessing.get_context("fork")
        process = context.Process(
            target=_child, args=(work, os.getpid(), self._close, self._nice), daemon=False
        )
        try:
            process.start()
        except OSError:
            return False
        self._processes.append(process)
        return True

    @property
    def busy(self) -> bool:
        """Whether a forked process is still running (the finished ones are reaped)."""
        self._processes = [p for p in self._processes if p.is_alive()]
        return bool(self._processes)

    def wait(self, timeout: float | None = None) -> None:
        """Wait until every process has ended (at most ``timeout`` s in all)."""
        import time

        deadline = None if timeout is None else time.monotonic() + timeout
        for p in self._processes:
            left = None if deadline is None else max(0.0, deadline - time.monotonic())
            p.join(left)
        self._processes = [p for p in self._processes if p.is_alive()]

    def kill(self) -> None:
        """Kill and reap every process still running."""
        for p in self._processes:
            with contextlib.suppress(OSError, ValueError):
                p.kill()
                p.join()
        self._processes = []

    def __enter__(self) -> Forked:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.kill()


def _child(work: Callable[[], object], parent: int, close: tuple[int, ...], nice: int) -> None:
    """A forked process: close ``close``, die with ``parent``, be nice, work, leave."""
    code = 1
    try:
        for fd in close:
            with contextlib.suppress(OSError):
                os.close(fd)
        if sys.platform.startswith("linux"):
            with contextlib.suppress(OSError, AttributeError):
                libc = ctypes.CDLL(None, use_errno=True)
                libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        if os.getppid() != parent:  # the parent died before the signal was asked for
            os._exit(1)
        if nice:
            with contextlib.suppress(OSError):
                os.nice(nice)
        from threadpoolctl import threadpool_limits

        with threadpool_limits(1):
            work()
        code = 0
    except BaseException:  # silent: the caller does what was not done
        code = 1
    finally:
        os._exit(code)
