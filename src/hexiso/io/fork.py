"""Forked worker processes: what a child does first, and how it is stopped.

The study forks short-lived children (the report's figures, the model cache's warm-up):
each inherits the parent's memory (nothing is pickled), writes only to the model cache
or its own temporary folder, and leaves with :func:`os._exit`, never running the
parent's clean-up. :func:`start_child` is its first call; :func:`kill_child` is how the
parent stops one.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
from collections.abc import Sequence

__all__ = ["kill_child", "start_child"]

#: ``prctl`` option: the signal a process gets when its parent dies (linux/prctl.h).
_PR_SET_PDEATHSIG = 1


def start_child(parent: int, close: Sequence[int]) -> None:
    """The first thing a forked child does: close the descriptors ``close`` (the output
    folder's lock), and have the kernel kill it when ``parent`` dies (Linux); leave at
    once if it has.

    Parameters
    ----------
    parent : int
        The parent's process id, read before :func:`os.fork`.
    close : sequence of int
        File descriptors the child must not hold.
    """
    for fd in close:
        with contextlib.suppress(OSError):
            os.close(fd)
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:
        os._exit(1)


def kill_child(pid: int) -> None:
    """Kill the child ``pid`` (SIGKILL) and reap it; nothing if it is gone already."""
    with contextlib.suppress(ProcessLookupError):
        os.kill(pid, signal.SIGKILL)
    with contextlib.suppress(ChildProcessError):
        os.waitpid(pid, 0)
