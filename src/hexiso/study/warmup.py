"""The model cache filled ahead of the steps that read it, in one forked process.

A step whose costly part is cached (the design searches of ``optimisation``,
:func:`hexiso.design.cached.cached_search`) can give a ``warm`` function
(:class:`~hexiso.study.runner.Step`). :class:`Warmup` runs those functions in one
forked process from the start of the study, on the other core, while the study's
process runs the steps before them (the telescope's eigen-solution). When the study
reaches such a step, it waits until the process has warmed it, and the step then finds
its results in the cache: the same code computed them, under the same keys, so a study
gives the numbers it gives without the warm-up (a warm run's).

A warm function may need a value that a step before it computes on the way (the
telescope model's mass properties, known seconds before its modes):
``announced(step, name)`` waits until that step hands it over with
:meth:`StepContext.announce <hexiso.study.runner.StepContext.announce>`, and gives None
when the step finishes without it. A warm function may wait only for steps its own step
needs or uses (they run before it, so the study never waits for itself).

Nothing is warmed without :func:`os.fork`, without a writable model cache, or with
``enabled=False``. The process runs at the lowest priority (niceness +19: the study's
own process keeps the cores it asks for) on one BLAS thread, never writes anywhere but
the cache, closes the output folder's lock, stays silent (a failure only means that the
study computes the step itself), and is killed when the study ends or fails (and by the
kernel when the study's process is killed, on Linux).
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import pickle
import socket
import struct
import time
from collections.abc import Callable, Sequence
from types import TracebackType
from typing import Any

from hexiso.infra.fork import kill_child, start_child
from hexiso.io.study import StudyInputs
from hexiso.study.runner import Step

__all__ = ["Warmup"]

#: The forked process's niceness increment: it takes the time the study leaves.
_NICE = 19

#: How often :meth:`Warmup.finish` looks whether the process has ended, s.
_POLL = 0.02

#: A message's length prefix: unsigned 32-bit, network order.
_HEADER = struct.Struct("!I")


class Warmup:
    """Run the ``warm`` functions of a study's steps in one forked process.

    Parameters
    ----------
    inputs : StudyInputs
        The study's inputs (their model cache is filled).
    close_in_children : sequence of int
        File descriptors the forked process closes first (the output folder's lock).
    then : callable, optional
        ``then(inputs, announced)``: more work for the process after the ``warm``
        functions (e.g. :func:`hexiso.report.early.figures_ahead`), where
        ``announced(step, name)`` may wait for any step. The process then runs until
        the study ends (it is killed there if it has not finished), or until it
        finishes that work when the study waits for it (:meth:`finish`).
    enabled : bool
        False warms nothing.

    Notes
    -----
    Use as a context manager around the study and pass it to
    :func:`hexiso.study.run_study` (``warmup=``), which calls :meth:`start`,
    :meth:`before`, :meth:`announce` and :meth:`step_done`; leaving the block kills the
    process if it is still running (call :meth:`finish` first to let it end its work).
    """

    def __init__(
        self,
        inputs: StudyInputs,
        *,
        close_in_children: Sequence[int] = (),
        then: Callable[[StudyInputs, Callable[[str, str], Any]], None] | None = None,
        enabled: bool = True,
    ) -> None:
        cache = inputs.model_cache
        self._inputs = inputs
        self._close = tuple(close_in_children)
        self._then = then
        self._on = enabled and cache.enabled and hasattr(os, "fork")
        self._pid: int | None = None
        self._channel: socket.socket | None = None
        self._pending: set[str] = set()
        #: The steps the process has warmed (their names, in order).
        self.warmed: list[str] = []

    @property
    def pid(self) -> int | None:
        """The forked process's id while it runs (None before, after, or without it)."""
        return self._pid

    def start(self, order: Sequence[Step]) -> None:
        """Fork the process that runs the ``warm`` functions of ``order``, in order
        (nothing when none has one, or when disabled)."""
        steps = tuple(s for s in order if s.warm is not None)
        if not self._on or not (steps or self._then) or self._pid is not None:
            return
        ours, theirs = _channel()
        parent = os.getpid()
        try:
            pid = os.fork()
        except OSError:
            ours.close()
            theirs.close()
            return
        if pid == 0:
            self._child(steps, parent, ours.fileno(), theirs)  # never returns
        theirs.close()
        self._pid, self._channel = pid, ours
        self._pending = {s.name for s in steps}

    def finish(self, timeout: float = 120.0) -> None:
        """Let the process end its work (the ``then`` function after the study's steps),
        waiting up to ``timeout`` s, then stop it.

        Parameters
        ----------
        timeout : float
            The longest wait, s; a process still running then is killed (what it had
            not finished is done without it).
        """
        deadline = time.monotonic() + timeout
        while self._pid is not None and time.monotonic() < deadline:
            try:
                pid, _ = os.waitpid(self._pid, os.WNOHANG)
            except ChildProcessError:  # reaped elsewhere
                pid = self._pid
            if pid != 0:
                self._pid = None
                break
            time.sleep(_POLL)
        self._stop()

    def before(self, step: str) -> None:
        """Wait until the process has warmed ``step`` (or has stopped)."""
        while step in self._pending and self._channel is not None:
            data = _receive(self._channel)
            if data is None:  # the process is gone: the steps compute themselves
                self._stop()
                return
            name = data.decode()
            self._pending.discard(name)
            self.warmed.append(name)

    def announce(self, step: str, name: str, value: Any) -> None:
        """Hand ``value`` to the process as ``(step, name)`` (for ``announced``)."""
        self._send(("value", step, name, value))

    def step_done(self, step: str) -> None:
        """Tell the process that ``step`` has finished (it announces nothing more)."""
        self._send(("done", step))
        if not self._pending and self._then is None:
            self._stop()

    def __enter__(self) -> Warmup:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._stop()

    # ------------------------------------------------------------------ parent side
    def _send(self, message: tuple[Any, ...]) -> None:
        if self._channel is None:
            return
        # an OSError: the process has left (it has warmed its steps, or failed)
        with contextlib.suppress(OSError):
            _send(self._channel, pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL))

    def _stop(self) -> None:
        """Kill and reap the process (if any) and close the channel."""
        if self._pid is not None:
            kill_child(self._pid)
            self._pid = None
        if self._channel is not None:
            self._channel.close()
            self._channel = None
        self._pending = set()

    # ------------------------------------------------------------------- child side
    def _child(
        self, steps: tuple[Step, ...], parent: int, parents_end: int, channel: socket.socket
    ) -> None:
        """The forked process: each step's ``warm``, then its name up the channel."""
        code = 1
        try:
            start_child(parent, (*self._close, parents_end))
            with contextlib.suppress(OSError):
                os.nice(_NICE)  # the study's own process keeps the cores it asks for
            from threadpoolctl import threadpool_limits

            inbox = _Inbox(channel)
            # the study reports on the cache; this process stays silent
            cache = dataclasses.replace(self._inputs.model_cache, notify=None)
            inputs = dataclasses.replace(self._inputs, cache=cache)
            with threadpool_limits(1):
                for step in steps:
                    assert step.warm is not None
                    step.warm(inputs, inbox.reader(step))
                    _send(channel, step.name.encode())
                if self._then is not None:
                    self._then(inputs, inbox.reader(None))
            code = 0
        finally:
            os._exit(code)


class _Inbox:
    """The forked process's end of the announcements: what arrived, what finished."""

    def __init__(self, channel: socket.socket) -> None:
        self._channel = channel
        self._values: dict[tuple[str, str], Any] = {}
        self._done: set[str] = set()
        self._closed = False

    def reader(self, step: Step | None) -> Any:
        """``announced(step_name, name)`` for the warm function of ``step`` (None: for
        the work after them, which may wait for any step)."""
        allowed = None if step is None else set(step.needs) | set(step.uses)
        who = "" if step is None else step.name

        def announced(source: str, name: str) -> Any:
            if allowed is not None and source not in allowed:
                raise ValueError(
                    f"step {who!r} can wait only for the steps it needs or uses "
                    f"({sorted(allowed)}), not {source!r}"
                )
            return self._wait(source, name)

        return announced

    def _wait(self, source: str, name: str) -> Any:
        while (source, name) not in self._values and source not in self._done:
            if self._closed:
                return None
            data = _receive(self._channel)
            if data is None:
                self._closed = True
                continue
            message = pickle.loads(data)
            if message[0] == "value":
                self._values[(message[1], message[2])] = message[3]
            else:
                self._done.add(message[1])
        return self._values.get((source, name))


def _channel() -> tuple[socket.socket, socket.socket]:
    """A connected pair of sockets; writing to one whose peer has left raises an
    OSError, never SIGPIPE (a library may have restored its default action)."""
    a, b = socket.socketpair()
    nosigpipe = getattr(socket, "SO_NOSIGPIPE", None)  # BSD and macOS
    if nosigpipe is not None:
        for s in (a, b):
            s.setsockopt(socket.SOL_SOCKET, nosigpipe, 1)
    return a, b


def _send(channel: socket.socket, data: bytes) -> None:
    """One length-prefixed message (Linux: ``MSG_NOSIGNAL``, no SIGPIPE)."""
    flags = getattr(socket, "MSG_NOSIGNAL", 0)
    message = _HEADER.pack(len(data)) + data
    while message:
        message = message[channel.send(message, flags) :]


def _read_exactly(channel: socket.socket, n: int) -> bytes | None:
    """``n`` bytes, or None when the peer has left."""
    chunks: list[bytes] = []
    while n > 0:
        try:
            chunk = channel.recv(n)
        except OSError:
            return None
        if not chunk:
            return None
        chunks.append(chunk)
        n -= len(chunk)
    return b"".join(chunks)


def _receive(channel: socket.socket) -> bytes | None:
    """One length-prefixed message (None when the peer has left)."""
    header = _read_exactly(channel, _HEADER.size)
    if header is None:
        return None
    (n,) = _HEADER.unpack(header)
    return _read_exactly(channel, n)
