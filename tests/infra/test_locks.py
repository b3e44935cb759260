"""Locks between processes (``hexiso.infra.locks``) and the model cache's build lock:
an entry wanted by two processes at once is built once."""

from __future__ import annotations

import os
import signal
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from hexiso.infra.arrays import pack, unpack
from hexiso.infra.cache import ModelCache
from hexiso.infra.locks import FileLock

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")


def _child_holding(path: Path, seconds: float) -> int:
    """A forked process that takes the lock of ``path``, says so (a file), then sleeps."""
    ready = path.with_suffix(".ready")
    pid = os.fork()
    if pid == 0:
        try:
            FileLock(path).acquire()
            ready.touch()
            time.sleep(seconds)
        finally:
            os._exit(0)
    while not ready.exists():
        time.sleep(0.01)
    return pid


def test_a_lock_is_exclusive_and_dies_with_its_holder(tmp_path: Path) -> None:
    path = tmp_path / "x.lock"
    pid = _child_holding(path, 30.0)
    lock = FileLock(path)
    try:
        assert not lock.acquire(blocking=False)
        assert lock.holder() == pid
    finally:
        os.kill(pid, signal.SIGKILL)  # killed while holding it: the kernel releases it
        os.waitpid(pid, 0)
    assert lock.acquire(blocking=False)
    assert lock.holder() == os.getpid()
    lock.release()
    assert not path.exists()


def test_a_blocking_acquire_waits_for_the_holder(tmp_path: Path) -> None:
    path = tmp_path / "x.lock"
    pid = _child_holding(path, 0.5)
    t0 = time.perf_counter()
    with FileLock(path):
        waited = time.perf_counter() - t0
    os.waitpid(pid, 0)
    assert waited > 0.2


@dataclass(frozen=True)
class _Value:
    number: float


def test_an_entry_wanted_by_two_processes_is_built_once(tmp_path: Path) -> None:
    cache = ModelCache(tmp_path / "cache")
    builds = tmp_path / "builds"
    builds.mkdir()

    def build() -> _Value:
        (builds / str(os.getpid())).touch()
        time.sleep(0.5)  # long enough for the other process to ask meanwhile
        return _Value(2.5)

    def get() -> object:
        return cache.get_or_build("thing", {"k": 1}, build, pack, lambda a: unpack(_Value, a))

    pid = os.fork()
    if pid == 0:
        code = 1
        try:
            code = 0 if get().value == _Value(2.5) else 1  # type: ignore[attr-defined]
        finally:
            os._exit(code)
    time.sleep(0.1)  # the child builds first
    mine = get()
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0
    assert mine.value == _Value(2.5) and mine.from_cache  # type: ignore[attr-defined]
    assert len(list(builds.iterdir())) == 1  # built by one process only
    assert not list((tmp_path / "cache" / "thing").glob(".lock-*"))
