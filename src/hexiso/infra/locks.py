"""Exclusive locks between processes: a lock file held with :func:`fcntl.flock`.

A :class:`FileLock` is a file beside what it protects (an output folder, an entry of the
model cache being built). :meth:`FileLock.acquire` opens it, takes an exclusive
:func:`fcntl.flock` on it (waiting for the holder, or not), writes the holder's pid into
it and returns True; :meth:`FileLock.release` removes the file and closes it. The kernel
releases a lock when its holder dies, however it dies (a killed run never leaves a lock
held), and a process that took the lock of a file the holder before it removed takes
the new file's lock instead, so that two processes never both hold one path.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
from pathlib import Path
from types import TracebackType

__all__ = ["FileLock"]


class FileLock:
    """An exclusive lock on the file ``path`` (made when taken, removed when released).

    Parameters
    ----------
    path : path-like
        The lock file; its folder must exist.

    Examples
    --------
    >>> lock = FileLock("entry.lock")
    >>> lock.acquire()
    True
    >>> FileLock("entry.lock").acquire(blocking=False)  # held: another cannot take it
    False
    >>> lock.release()
    >>> FileLock("entry.lock").holder() is None
    True
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self._fd: int | None = None

    @property
    def held(self) -> bool:
        """Whether this object holds the lock."""
        return self._fd is not None

    def acquire(self, *, blocking: bool = True) -> bool:
        """Take the lock; True when taken, False when another holds it (``blocking``
        False only: a blocking call waits for it).

        Raises
        ------
        OSError
            When the lock file cannot be made (no folder, no permission).
        """
        if self._fd is not None:
            raise RuntimeError(f"{self.path} is held by this object already")
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | (0 if blocking else fcntl.LOCK_NB))
            except BlockingIOError:
                os.close(fd)
                return False
            # The holder before may have removed the file: lock the file that is there.
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if same:
                os.ftruncate(fd, 0)
                os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
                self._fd = fd
                return True
            os.close(fd)

    def holder(self) -> int | None:
        """The pid written by the process that holds the lock now (None: not held, or
        not known)."""
        try:
            fd = os.open(self.path, os.O_RDONLY)
        except OSError:
            return None
        try:
            text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
        finally:
            os.close(fd)
        return int(text) if text.isdigit() else None

    def release(self) -> None:
        """Remove the lock file and release the lock (nothing if not held)."""
        if self._fd is None:
            return
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path)
        os.close(self._fd)
        self._fd = None

    @property
    def fd(self) -> int | None:
        """The open lock file's descriptor while held (a forked child closes it)."""
        return self._fd

    def __enter__(self) -> FileLock:
        self.acquire()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.release()
