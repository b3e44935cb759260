"""Forked worker processes (``hexiso.infra.fork.Forked``): they inherit the work, close the
output lock, run niced on one BLAS thread, stay silent, and never outlive their parent."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from hexiso.infra.fork import Forked

needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")


def _write_pid(path: Path) -> None:
    """Write this process's id into ``path`` at once (renamed into place: a reader that
    sees the file sees the whole number)."""
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(str(os.getpid()))
    os.replace(tmp, path)


def _wait_for(path: Path, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not path.exists():
        assert time.monotonic() < deadline, f"{path} did not appear"
        time.sleep(0.01)


@needs_fork
def test_work_runs_in_a_niced_process_on_one_blas_thread(tmp_path: Path) -> None:
    big = list(range(100_000))  # inherited, not pickled
    read, write = os.pipe()

    def work() -> None:
        from threadpoolctl import threadpool_info

        threads = max(p["num_threads"] for p in threadpool_info())
        try:
            os.fstat(write)
            closed = False
        except OSError:
            closed = True
        facts = f"{os.getpid()} {os.nice(0)} {threads} {closed} {sum(big)}"
        (tmp_path / "facts").write_text(facts)

    with Forked(close=(write,), nice=19) as forked:
        assert forked.start(work)
        forked.wait()
        assert not forked.busy
    os.close(read)
    os.close(write)
    pid, nice, threads, closed, total = (tmp_path / "facts").read_text().split()
    assert int(pid) != os.getpid()
    assert int(nice) == min(os.nice(0) + 19, 19) and int(threads) == 1
    assert closed == "True" and int(total) == sum(big)


@needs_fork
def test_a_failing_work_is_silent(tmp_path: Path, capfd: pytest.CaptureFixture[str]) -> None:
    def fails() -> None:
        raise RuntimeError("work that fails")

    with Forked() as forked:
        assert forked.start(fails)
        forked.wait()
    out, err = capfd.readouterr()
    assert out == "" and err == ""


@needs_fork
def test_leaving_the_block_kills_and_reaps_the_processes(tmp_path: Path) -> None:
    def sleeps() -> None:
        _write_pid(tmp_path / "pid")
        time.sleep(60.0)

    t0 = time.monotonic()
    with pytest.raises(RuntimeError, match="the caller fails"), Forked() as forked:
        forked.start(sleeps)
        _wait_for(tmp_path / "pid")
        assert forked.busy
        raise RuntimeError("the caller fails")
    assert time.monotonic() - t0 < 30.0
    pid = int((tmp_path / "pid").read_text())
    with pytest.raises(ChildProcessError):  # reaped: no zombie left
        os.waitpid(pid, os.WNOHANG)
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


def test_disabled_forks_nothing() -> None:
    ran: list[int] = []
    with Forked(enabled=False) as forked:
        assert not forked.start(lambda: ran.append(1))
        assert not forked.busy
    assert ran == []


@needs_fork
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_a_process_dies_with_its_parent(tmp_path: Path) -> None:
    """The parent is killed (no clean-up runs): the kernel kills its forked process."""
    pidfile = tmp_path / "pid"
    script = textwrap.dedent(
        f"""
        import os, time
        from pathlib import Path
        from hexiso.infra.fork import Forked

        def sleeps():
            tmp = Path({str(pidfile)!r} + ".tmp")
            tmp.write_text(str(os.getpid()))
            os.replace(tmp, {str(pidfile)!r})  # seen whole, or not at all
            time.sleep(60.0)

        forked = Forked()
        forked.start(sleeps)
        while not Path({str(pidfile)!r}).exists():
            time.sleep(0.01)
        os._exit(0)  # the parent leaves without killing it
        """
    )
    done = subprocess.run([sys.executable, "-c", script], timeout=60)
    assert done.returncode == 0
    pid = int(pidfile.read_text())
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    raise AssertionError(f"the forked process {pid} outlived its parent")
