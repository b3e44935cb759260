"""Forked worker processes: what a child does first, and how it is stopped.

The study forks short-lived children (the report's figures, the model cache's warm-up):
each inherits the parent's memory (nothing is pickled), writes only to the model cache
or its own temporary folder, and leaves with :func:`os._exit`, never running the
parent's clean-up. :func:`start_child` is its first call; :func:`kill_child` is how the
parent stops one. :class:`Claims` shares work among a process and its children: each
piece is done by the first that claims it.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

__all__ = ["Claims", "create_exclusively", "kill_child", "start_child"]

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


def create_exclusively(path: Path) -> bool:
    """Create the empty file ``path`` unless it exists (``O_CREAT | O_EXCL``): among
    processes that race for it, True for the one that created it.

    Raises
    ------
    OSError
        Any error but the file's existence (a missing folder, no permission).
    """
    try:
        fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666)
    except FileExistsError:
        return False
    os.close(fd)
    return True


class Claims:
    """Pieces of work claimed once among a process and the children it forks.

    A piece is named by a string; :meth:`take` creates a file of that name in a temporary
    folder made by the parent, exclusively (``O_CREAT | O_EXCL``), so exactly one
    process gets True for it. The parent removes the folder (:meth:`close`); children
    inherit the object and never remove it (they leave with :func:`os._exit`).
    """

    def __init__(self) -> None:
        self._folder = tempfile.TemporaryDirectory(prefix="hexiso-claims-")

    @property
    def folder(self) -> Path:
        """The folder of the claims."""
        return Path(self._folder.name)

    def take(self, name: str) -> bool:
        """Claim the piece ``name`` (a file name); True for the first caller only.

        Parameters
        ----------
        name : str
            The piece's name: letters, digits, ``-`` and ``_`` (a digest).

        Returns
        -------
        bool
            True when this call claimed it, False when another had (or the folder is
            gone: the parent has finished).
        """
        try:
            return create_exclusively(self.folder / name)
        except OSError:
            return False

    def close(self) -> None:
        """Remove the folder (the parent, when the work is done)."""
        self._folder.cleanup()
