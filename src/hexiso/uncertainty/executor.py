"""Where the chunks run: in this process, in local processes, or on a Dask cluster.

Every executor is a :class:`concurrent.futures.Executor` (``submit``, ``map``,
``shutdown``) with two more methods the run needs: :meth:`ChunkExecutor.scatter` (an
object every task shares, sent once: the reduced telescope) and
:meth:`ChunkExecutor.as_completed` (the futures as they finish, so that each chunk is
written to disk as soon as it is done).

- :class:`SerialExecutor`: each task runs when submitted (tests, debugging).
- :class:`LocalExecutor`: a :class:`~concurrent.futures.ProcessPoolExecutor`, one BLAS
  thread per worker (threadpoolctl), the default.
- :class:`DaskExecutor`: a ``distributed.Client`` connected to a scheduler address (or
  given one), each task limited to one BLAS thread as well.

A scheduler address is ``tcp://HOST:PORT`` or ``tls://HOST:PORT``
(:func:`check_scheduler_address`); ``tls://`` takes its certificates from Dask's
configuration (``distributed.comm.tls``). A Dask scheduler can make its clients run code,
so connect only to one you trust. The connection (TCP, then Dask's handshake) must
succeed within :data:`CONNECT_TIMEOUT_S`; anything else (nothing listening, a server that
answers something other than Dask's protocol, or nothing) is an
:class:`~hexiso.errors.InputError` naming the option or key that gave the address.
"""

from __future__ import annotations

import concurrent.futures as cf
import ipaddress
import os
import re
import socket
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from typing import TYPE_CHECKING, Protocol, TypeVar, cast

from hexiso.errors import InputError

if TYPE_CHECKING:
    from distributed import Client

__all__ = [
    "CONNECT_TIMEOUT_S",
    "SCHEDULER_SCHEMES",
    "ChunkExecutor",
    "ChunkFuture",
    "DaskExecutor",
    "LocalExecutor",
    "SerialExecutor",
    "check_scheduler_address",
    "default_workers",
    "make_executor",
]

#: The schemes of a scheduler address: plain TCP and TCP with TLS (Dask's certificates).
SCHEDULER_SCHEMES: tuple[str, ...] = ("tcp", "tls")
#: Seconds a scheduler has to accept the connection and answer Dask's handshake.
CONNECT_TIMEOUT_S = 10.0
#: SCHEME://HOST:PORT, HOST a name, an IPv4 address or an IPv6 address in brackets.
_ADDRESS = re.compile(r"([a-z][a-z0-9+.-]*)://(\[[^\]]*\]|[^:/\[\]]*):([0-9]{1,5})")
_HOST_LABEL = re.compile(r"(?!-)[A-Za-z0-9-]{1,63}(?<!-)")


def _accepted(detail: str = "") -> str:
    """What a scheduler address must be, with what is wrong (``detail``) in parentheses."""
    why = f" ({detail})" if detail else ""
    return (
        f"a Dask scheduler address tcp://HOST:PORT or tls://HOST:PORT, PORT from 1 to "
        f"65535{why}; connect only to a scheduler you trust (docs/montecarlo.md)"
    )


def _valid_host(host: str) -> bool:
    """A DNS name (RFC 1123 labels), an IPv4 address or a bracketed IPv6 address."""
    if host.startswith("["):
        try:
            return ipaddress.ip_address(host[1:-1]).version == 6
        except ValueError:
            return False
    name = host[:-1] if host.endswith(".") else host
    return 0 < len(name) <= 253 and all(_HOST_LABEL.fullmatch(x) for x in name.split("."))


def check_scheduler_address(field: str, address: object) -> str:
    """A Dask scheduler address, checked: ``tcp://HOST:PORT`` or ``tls://HOST:PORT``.

    Parameters
    ----------
    field : str
        The option or key that gave it (``--scheduler``, ``uncertainty.scheduler``).
    address : object
        The value given.

    Returns
    -------
    str
        ``address``.

    Raises
    ------
    InputError
        Naming ``field``, for another scheme (``inproc://``, ``ws://``, ``ucx://``: not
        what this command connects to), a missing or malformed host, or a port outside 1 to
        65535.
    """
    if not isinstance(address, str):
        raise InputError(field, address, _accepted("a string"))
    m = _ADDRESS.fullmatch(address)
    if m is None:
        raise InputError(field, address, _accepted())
    scheme, host, port = m.group(1), m.group(2), int(m.group(3))
    if scheme not in SCHEDULER_SCHEMES:
        raise InputError(field, address, _accepted(f"not {scheme}://"))
    if not _valid_host(host):
        raise InputError(field, address, _accepted(f"not the host {host!r}"))
    if not 1 <= port <= 65535:
        raise InputError(field, address, _accepted(f"not the port {port}"))
    return address


def _one_line(exc: BaseException) -> str:
    """``Type: message`` of an exception on one line, at most 200 characters."""
    text = " ".join(f"{type(exc).__name__}: {exc}".split())
    return text if len(text) <= 200 else text[:197] + "..."


def _connect(field: str, address: str, timeout: float) -> Client:
    """A client of the scheduler at ``address``, connected within ``timeout`` seconds.

    First a TCP connection (nothing listening is reported at once), then
    ``distributed.Client`` in a thread of its own: the client's own timeout does not cover
    every step of Dask's handshake (a server that accepts and stays silent holds it), so the
    thread is waited for ``timeout`` at most and then left behind (a daemon; it ends when
    the server closes the connection or the process exits).
    """
    from distributed import Client

    check_scheduler_address(field, address)
    accepted = f"a Dask scheduler that answers within {timeout:g} s"
    host, port = address.split("://", 1)[1].rsplit(":", 1)
    host = host.strip("[]")
    t0 = time.monotonic()
    try:
        with socket.create_connection((host, int(port)), timeout=timeout):
            pass
    except OSError as exc:
        raise InputError(
            field, address, f"{accepted} (cannot connect to {host}:{port}: {_one_line(exc)})"
        ) from None
    left = max(0.1, timeout - (time.monotonic() - t0))
    box: dict[str, object] = {}

    def start() -> None:
        try:
            box["client"] = Client(address, timeout=f"{left}s")
        except BaseException as exc:  # anything the server's answer made the client raise
            box["error"] = exc

    thread = threading.Thread(target=start, name="hexiso-dask-connect", daemon=True)
    thread.start()
    thread.join(left)
    if thread.is_alive():
        raise InputError(
            field, address, f"{accepted} (no Dask answer from {host}:{port} within {timeout:g} s)"
        )
    error = box.get("error")
    if error is not None:
        assert isinstance(error, BaseException)
        raise InputError(
            field,
            address,
            f"{accepted} ({host}:{port} did not answer as a Dask scheduler: {_one_line(error)})",
        )
    return cast("Client", box["client"])


R = TypeVar("R")
R_co = TypeVar("R_co", covariant=True)


class ChunkFuture(Protocol[R_co]):
    """What :meth:`ChunkExecutor.submit` returns: a :class:`concurrent.futures.Future`
    (serial and local executors) or a ``distributed.Future`` (Dask)."""

    def result(self, timeout: float | None = None) -> R_co:
        """The task's return value, once it has finished (its exception re-raised)."""
        ...


#: A future type an executor's :meth:`~ChunkExecutor.as_completed` hands back unchanged.
FutureT = TypeVar("FutureT", bound=ChunkFuture[object])


def default_workers() -> int:
    """The CPUs this process may use (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _one_blas_thread() -> None:
    """Limit BLAS and OpenMP to one thread in this process (a worker's initializer)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl is in the montecarlo extra
        return
    threadpool_limits(limits=1)


def _single_threaded(fn: Callable[..., R], *args: object) -> R:
    """``fn(*args)`` with one BLAS thread (a Dask task: its worker may have more)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover
        return fn(*args)
    with threadpool_limits(limits=1):
        return fn(*args)


class ChunkExecutor(cf.Executor):
    """An Executor with :meth:`scatter` and :meth:`as_completed` (module docstring)."""

    #: What the progress messages call it.
    label = "executor"

    def submit(  # type: ignore[override]
        self, fn: Callable[..., R], /, *args: object, **kwargs: object
    ) -> ChunkFuture[R]:
        """Schedule ``fn(*args, **kwargs)``; its future.

        The arguments may be handles of :meth:`scatter` in place of the objects, and a
        Dask future is not a :class:`concurrent.futures.Future` (hence the looser
        signature than :meth:`concurrent.futures.Executor.submit`'s).
        """
        raise NotImplementedError

    def scatter(self, obj: object) -> object:
        """A handle of ``obj`` to pass to :meth:`submit` (the object itself here)."""
        return obj

    def as_completed(self, futures: Iterable[FutureT]) -> Iterator[FutureT]:
        """The futures in the order they finish (here the
        :class:`concurrent.futures.Future` objects this executor's :meth:`submit` made)."""
        done = cf.as_completed(cast("list[cf.Future[object]]", list(futures)))
        return cast("Iterator[FutureT]", done)


class SerialExecutor(ChunkExecutor):
    """Runs each task in this process when it is submitted."""

    label = "serial"

    def submit(self, fn: Callable[..., R], /, *args: object, **kwargs: object) -> cf.Future[R]:
        """Run ``fn(*args, **kwargs)`` now; its future is already done."""
        future: cf.Future[R] = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:
            future.set_exception(exc)
        return future


class LocalExecutor(ChunkExecutor):
    """Local worker processes, one BLAS thread each.

    Parameters
    ----------
    workers : int
        Processes (>= 1).
    """

    def __init__(self, workers: int) -> None:
        self.workers = int(workers)
        self.label = f"{self.workers} local processes"
        self._pool = cf.ProcessPoolExecutor(self.workers, initializer=_one_blas_thread)

    def submit(self, fn: Callable[..., R], /, *args: object, **kwargs: object) -> cf.Future[R]:
        """Submit to the pool."""
        return self._pool.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Stop the pool (``cancel_futures``: drop what has not started)."""
        self._pool.shutdown(wait=wait, cancel_futures=cancel_futures)


class DaskExecutor(ChunkExecutor):
    """A Dask distributed cluster.

    Parameters
    ----------
    client : distributed.Client or str
        A client, or the address of a scheduler (``tcp://host:8786``, checked by
        :func:`check_scheduler_address`) to connect to within :data:`CONNECT_TIMEOUT_S`; a
        client made here is closed by :meth:`shutdown`.
    field : str
        The option or key that gave the address, for the messages.
    """

    def __init__(self, client: Client | str, *, field: str = "uncertainty.scheduler") -> None:
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise InputError(
                field, client, "dask.distributed installed (pip install hexiso[montecarlo])"
            ) from None
        self._own = isinstance(client, str)
        if isinstance(client, str):
            client = _connect(field, client, CONNECT_TIMEOUT_S)
        if client.scheduler is None:
            raise InputError(field, client, "a Dask client connected to a scheduler")
        self.client = client
        self.label = f"Dask cluster at {client.scheduler.address}"

    def submit(  # type: ignore[override]
        self, fn: Callable[..., R], /, *args: object, **kwargs: object
    ) -> ChunkFuture[R]:
        """Submit to the cluster (a ``distributed.Future``, with ``result()``)."""
        return self.client.submit(_single_threaded, fn, *args, pure=False, **kwargs)

    def scatter(self, obj: object) -> object:
        """Send ``obj`` to every worker once; tasks receive it by reference (the handle
        is a ``distributed.Future``)."""
        return self.client.scatter(obj, broadcast=True)

    def as_completed(self, futures: Iterable[FutureT]) -> Iterator[FutureT]:
        """The futures in the order they finish."""
        from distributed import as_completed

        return iter(as_completed(list(futures)))

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Close the client if it was made here."""
        if self._own:
            self.client.close()


def make_executor(
    workers: int | None = None,
    scheduler: str | None = None,
    *,
    field: str = "uncertainty.scheduler",
) -> ChunkExecutor:
    """The executor of a run.

    Parameters
    ----------
    workers : int, optional
        Local processes (default: the CPUs available); 1 runs in this process.
    scheduler : str, optional
        A Dask scheduler address; when given, the cluster runs the chunks.
    field : str
        The option or key that gave ``scheduler``, for the messages.
    """
    if scheduler:
        return DaskExecutor(scheduler, field=field)
    n = default_workers() if workers is None else int(workers)
    if n < 1:
        raise InputError("--workers", workers, "an integer >= 1")
    return SerialExecutor() if n == 1 else LocalExecutor(n)
