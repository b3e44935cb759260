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
"""

from __future__ import annotations

import concurrent.futures as cf
import os
from collections.abc import Callable, Iterable, Iterator
from typing import TYPE_CHECKING, Protocol, TypeVar, cast

from hexiso.errors import InputError

if TYPE_CHECKING:
    from distributed import Client

__all__ = [
    "ChunkExecutor",
    "ChunkFuture",
    "DaskExecutor",
    "LocalExecutor",
    "SerialExecutor",
    "default_workers",
    "make_executor",
]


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
        A client, or the address of a scheduler (``tcp://host:8786``) to connect to; a
        client made here is closed by :meth:`shutdown`.
    """

    def __init__(self, client: Client | str) -> None:
        try:
            from distributed import Client
        except ImportError:
            raise InputError(
                "scheduler", client, "dask.distributed installed (pip install hexiso[montecarlo])"
            ) from None
        self._own = isinstance(client, str)
        if isinstance(client, str):
            try:
                client = Client(client, timeout="10s")
            except (OSError, TimeoutError) as exc:
                raise InputError(
                    "scheduler", client, f"a reachable Dask scheduler ({exc})"
                ) from None
        if client.scheduler is None:
            raise InputError("scheduler", client, "a Dask client connected to a scheduler")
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


def make_executor(workers: int | None = None, scheduler: str | None = None) -> ChunkExecutor:
    """The executor of a run.

    Parameters
    ----------
    workers : int, optional
        Local processes (default: the CPUs available); 1 runs in this process.
    scheduler : str, optional
        A Dask scheduler address; when given, the cluster runs the chunks.
    """
    if scheduler:
        return DaskExecutor(scheduler)
    n = default_workers() if workers is None else int(workers)
    if n < 1:
        raise InputError("--workers", workers, "an integer >= 1")
    return SerialExecutor() if n == 1 else LocalExecutor(n)
