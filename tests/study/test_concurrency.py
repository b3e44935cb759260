"""Two runs to one report folder, a run killed while it writes, the stale temporaries."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from hexiso.errors import InputError
from hexiso.infra.output import LOCK_SUFFIX, TMP_PREFIX, lock_output_dir
from hexiso.report import REPORT_FILES, write_report
from hexiso.study import default_steps, load_inputs, run_study


@pytest.fixture(scope="module")
def tiny_study():
    """Only the cubic and summary steps: tables, no figures (writes in milliseconds)."""
    steps = tuple(s for s in default_steps() if s.name in ("cubic", "summary"))
    return run_study(load_inputs(None, quick=True), steps)


def _study(out: Path) -> subprocess.Popen[str]:
    """``hexiso study --quick --out OUT`` in a subprocess (the quickest CLI settings)."""
    return subprocess.Popen(
        [sys.executable, "-m", "hexiso", "study", "--quick", "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # the environment now, not at import: the session's model cache folder is set
        # after the tests are collected (tests/conftest.py), never the user's
        env={**os.environ, "MPLBACKEND": "Agg"},
    )


def _wait_for(cond, proc: subprocess.Popen[str], timeout: float = 120.0) -> None:
    t0 = time.monotonic()
    while not cond():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - t0 < timeout, "timed out"
        time.sleep(0.02)


def _dead_pid() -> int:
    p = subprocess.Popen(["true"])
    p.wait()
    return p.pid


def _debris(folder: Path) -> list[str]:
    """Temporaries and lock files in ``folder`` (old and new names)."""
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def _intact(out: Path) -> None:
    for name in REPORT_FILES:
        assert (out / name).is_file()
    json.loads((out / "results.json").read_text())


def test_two_studies_to_one_folder(tmp_path: Path) -> None:
    out = tmp_path / "D"
    lock = tmp_path / f".D{LOCK_SUFFIX}"
    first = _study(out)
    _wait_for(lock.exists, first)
    second = _study(out)
    _, err2 = second.communicate(timeout=120)
    out1, err1 = first.communicate(timeout=300)
    assert first.returncode == 0, err1
    assert second.returncode == 2, err2
    line = err2.strip()
    assert len(line.splitlines()) == 1 and "Traceback" not in line
    assert str(lock) in line and f"pid {first.pid}" in line
    _intact(out)
    assert "hexiso study: report in" in out1
    # One clock: the terminal and the report's header state the same steps' time.
    said = re.search(
        r"\(steps ([0-9.]+) s, (figures [0-9.]+ s, )?report [0-9.]+ s, whole run [0-9.]+ s\)", out1
    )
    header = re.search(r"; steps ([0-9.]+) s\.\n", (out / "report.md").read_text())
    assert said and header and said.group(1) == header.group(1), (out1, header)
    assert _debris(tmp_path) == []


def test_forked_writers_of_one_study(tiny_study, tmp_path: Path) -> None:
    out = tmp_path / "rep"
    r, w = os.pipe()
    pids = []
    for _ in range(4):
        pid = os.fork()
        if pid == 0:  # pragma: no cover - the child
            os.close(w)
            os.read(r, 1)  # all four start together
            try:
                write_report(tiny_study, out)
                code = 0
            except InputError:
                code = 2
            except BaseException:
                code = 1
            os._exit(code)
        pids.append(pid)
    os.close(r)
    os.write(w, b"go!!")
    os.close(w)
    codes = [os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]) for pid in pids]
    assert sorted(codes) == [0, 2, 2, 2]
    _intact(out)
    assert _debris(tmp_path) == []


def test_report_appearing_meanwhile_is_kept(tiny_study, tmp_path: Path) -> None:
    out = tmp_path / "rep"
    with lock_output_dir(out) as lock:
        out.mkdir()  # another writer (not hexiso) made it while the study ran
        (out / "mine.txt").write_text("keep me")
        with pytest.raises(InputError, match="--force"):
            write_report(tiny_study, out, lock=lock)
    assert sorted(p.name for p in out.iterdir()) == ["mine.txt"]
    assert _debris(tmp_path) == []


def test_locked_folder_refused(tiny_study, tmp_path: Path) -> None:
    out = tmp_path / "rep"
    with (
        lock_output_dir(out),
        pytest.raises(InputError, match=r"locked by the run with pid \d+"),
    ):
        write_report(tiny_study, out)
    write_report(tiny_study, out)
    _intact(out)


def test_sigkill_during_the_write_then_a_new_run(
    tiny_study, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "D"

    def tmp_dirs() -> list[Path]:
        return [p for p in tmp_path.glob(f"{TMP_PREFIX}D.*") if p.is_dir()]

    run = _study(out)
    _wait_for(lambda: bool(tmp_dirs()), run, timeout=300)
    os.kill(run.pid, signal.SIGKILL)
    run.wait()
    assert tmp_dirs() and not out.exists()  # the killed run's half report
    # The next run removes it (its pid is dead) and says so.
    write_report(tiny_study, out)
    err = capsys.readouterr().err
    assert "removed" in err and f"pid {run.pid}" in err
    _intact(out)
    assert _debris(tmp_path) == []


def test_stale_temporaries_of_dead_runs_only(
    tiny_study, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "D"
    dead = tmp_path / f"{TMP_PREFIX}D.{_dead_pid()}.abcdefgh"
    (dead / "figures").mkdir(parents=True)
    (dead / "figures" / "x.png").write_bytes(b"half")
    dead_file = tmp_path / f"{TMP_PREFIX}D.{_dead_pid()}.xyzxyzxy"
    dead_file.write_text("half")
    live = tmp_path / f"{TMP_PREFIX}D.1.abcdefgh"  # pid 1 is alive
    live.mkdir()
    other = tmp_path / f"{TMP_PREFIX}E.{_dead_pid()}.abcdefgh"  # another target's
    other.mkdir()
    write_report(tiny_study, out)
    err = capsys.readouterr().err
    assert str(dead) in err and str(dead_file) in err
    assert not dead.exists() and not dead_file.exists()
    assert live.is_dir() and other.is_dir()
    _intact(out)
