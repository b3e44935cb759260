"""The report's figures rendered by forked processes: the same files as a serial write,
complete when a child fails or is killed, no child left behind by a failure."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from matplotlib.figure import Figure

from hexiso.errors import InputError
from hexiso.infra.output import LOCK_SUFFIX
from hexiso.report import FigureItem, Presentation, StudyReport, present_study, write_report
from hexiso.report.render import AUTO_MAX_JOBS, render_processes
from hexiso.study import Step, StepRecord, default_steps, load_inputs, run_study

needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")


class _Probe(Figure):
    """A figure that logs the pid of every process saving it and, in ``mode``, behaves
    differently in the processes forked from the test's (``parent``):

    - ``"share"``: the test's first save waits (up to 10 s) until a child has saved one,
      so that the figures are surely shared; children save as usual;
    - ``"raise"`` and ``"kill"``: as ``"share"``, but a child's save raises or the child
      kills itself (SIGKILL);
    - ``"slow"``: a child's save sleeps a minute;
    - ``"hang"``: as ``"slow"``, and the test's first save, once a child is in its save,
      raises KeyboardInterrupt (Ctrl-C);
    - ``"fail"``: every save raises.
    """

    mode = ""
    log: Path | None = None
    parent = 0

    def savefig(self, *args: object, **kwargs: object) -> None:
        pid = os.getpid()
        if self.log is not None:
            with self.log.open("a") as fh:
                fh.write(f"{pid}\n")
        if self.mode == "fail":
            raise RuntimeError("a save that fails everywhere")
        if pid != self.parent:
            if self.mode == "raise":
                raise RuntimeError("a save that fails in a child")
            if self.mode == "kill":
                os.kill(pid, signal.SIGKILL)
            if self.mode in ("slow", "hang"):
                time.sleep(60)
        elif self.mode and self.log is not None:
            _wait_for_a_child(self.log, pid)
            if self.mode == "hang":
                raise KeyboardInterrupt
        super().savefig(*args, **kwargs)  # type: ignore[arg-type]


def _pids(log: Path) -> set[int]:
    return {int(s) for s in log.read_text().split()} if log.exists() else set()


def _wait_for_a_child(log: Path, parent: int, timeout: float = 10.0) -> None:
    """Wait until a process other than ``parent`` is in the log (once per log)."""
    waited = log.with_name(log.name + ".waited")
    deadline = time.monotonic() + timeout
    while not waited.exists() and not _pids(log) - {parent} and time.monotonic() < deadline:
        time.sleep(0.005)
    waited.touch()


def _figures(mode: str = "", log: Path | None = None) -> tuple[FigureItem, ...]:
    """Six small figures of different kinds (the same content on every call)."""
    rng = np.random.default_rng(7)

    def new(**kwargs: object) -> _Probe:
        fig = _Probe(**kwargs)  # type: ignore[arg-type]
        fig.mode, fig.log, fig.parent = mode, log, os.getpid()
        return fig

    f = np.linspace(0.0, 5.0, 400)
    curves = new(figsize=(5, 2.5), layout="constrained")
    for i, ax in enumerate(curves.subplots(1, 2).flat):
        ax.plot(f, 1 / np.abs(1 - (f / (i + 1)) ** 2 + 0.05j * f), label=f"mode {i}")
        ax.set(title=f"panel {i}", xlabel="frequency (Hz)")
        ax.legend()
    plain = new(figsize=(3, 2.5))  # no layout engine
    plain.add_subplot().scatter(*rng.normal(size=(2, 200)), s=4)
    image = new(figsize=(3, 2.5), layout="constrained")
    ax = image.add_subplot()
    image.colorbar(ax.imshow(rng.random((30, 40))), ax=ax, label="value")
    bars = new(figsize=(4, 2.5), layout="constrained")
    ax = bars.add_subplot()
    ax.bar(range(10), rng.random(10))
    for i in range(10):
        ax.text(i, 1.05, f"{i}", ha="center", fontsize=7)
    surface = new(figsize=(3, 3), layout="constrained")
    x, y = np.meshgrid(np.linspace(-2, 2, 15), np.linspace(-2, 2, 15))
    surface.add_subplot(projection="3d").plot_surface(x, y, np.sin(x) * np.cos(y))
    tiny = new(figsize=(2.5, 2), layout="constrained")
    tiny.add_subplot().plot([0, 1], [1, 0])
    named = {"curves": curves, "plain": plain, "image": image, "bars": bars}
    named |= {"surface": surface, "tiny": tiny}
    return tuple(FigureItem(k, fig, f"the {k} figure") for k, fig in named.items())


def _tiny_study():
    """Only the cubic and summary steps (milliseconds); the figures are added by a step."""
    steps = tuple(s for s in default_steps() if s.name in ("cubic", "summary"))
    return run_study(load_inputs(None, quick=True), steps)


@pytest.fixture(scope="module")
def tiny_study():
    return _tiny_study()


def _report(study, figures: tuple[FigureItem, ...]) -> StudyReport:
    step = Step("figures", "Figures", lambda ctx: Presentation(figures=figures))
    rec = StepRecord(step, step.run(None), 0.0)
    return present_study(replace(study, records=(*study.records, rec)))


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def _running(pid: int) -> bool:
    """The process ``pid`` exists and is no zombie (Linux: from /proc)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def _holds(pid: int, path: Path) -> bool:
    """The process ``pid`` has the file ``path`` open (Linux: from /proc)."""
    fds = Path(f"/proc/{pid}/fd")
    for fd in os.listdir(fds):
        with contextlib.suppress(FileNotFoundError):  # closed meanwhile
            if Path(os.readlink(fds / fd)) == path:
                return True
    return False


def _gone(pid: int) -> bool:
    """The process ``pid`` is no longer running and no longer a zombie child of ours."""
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, os.WNOHANG)
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


@pytest.fixture(scope="module")
def serial_files(tiny_study, tmp_path_factory: pytest.TempPathFactory) -> dict[str, bytes]:
    """Every file of the report with the plain figures, written serially.

    Each test presents the figures anew (the same content): matplotlib lays a
    constrained-layout figure out again from its last layout at every save, so a figure
    saved twice gives other bytes, serially too.
    """
    return _files(
        write_report(_report(tiny_study, _figures()), tmp_path_factory.mktemp("s") / "r", jobs=1)
    )


@needs_fork
@pytest.mark.parametrize("jobs", [2, 3])
def test_parallel_write_gives_the_serial_files(tiny_study, serial_files, tmp_path: Path, jobs):
    log = tmp_path / "pids"
    report = _report(tiny_study, _figures("share", log))
    parallel = _files(write_report(report, tmp_path / "par", jobs=jobs))
    assert len(_pids(log)) >= 2  # a child rendered some of the figures
    pngs = sorted(k for k in serial_files if k.endswith(".png"))
    assert len(pngs) == 6 and sorted(k for k in parallel if k.endswith(".png")) == pngs
    for k in pngs:
        assert parallel[k] == serial_files[k], k
    # the SVGs too (their ids come from the key), and the HTML with the PNGs read back
    assert parallel == serial_files
    assert matplotlib.rcParams["svg.hashsalt"] is None  # set for each save only


@needs_fork
@pytest.mark.parametrize("mode", ["raise", "kill"])
def test_a_failed_child_still_gives_the_complete_report(
    tiny_study, serial_files, tmp_path: Path, mode: str
) -> None:
    log = tmp_path / "pids"
    out = write_report(_report(tiny_study, _figures(mode, log)), tmp_path / "rep", jobs=2)
    assert _pids(log) - {os.getpid()}  # a child tried, and failed
    assert _files(out) == serial_files
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pids", "pids.waited", "rep"]


@needs_fork
def test_a_figure_that_cannot_be_rendered_is_named(tiny_study, tmp_path: Path) -> None:
    log = tmp_path / "pids"
    figures = _figures("", log)
    broken = _Probe()
    broken.mode, broken.log = "fail", log
    report = _report(tiny_study, (*figures[:3], FigureItem("broken", broken, "x"), *figures[3:]))
    (tmp_path / "out").mkdir()
    with pytest.raises(RuntimeError, match="fails everywhere") as info:
        write_report(report, tmp_path / "out" / "rep", jobs=2)
    assert "while rendering the report figure 'broken'" in info.value.__notes__
    assert list((tmp_path / "out").iterdir()) == []  # no report, no temporary folder
    for pid in _pids(log) - {os.getpid()}:
        assert _gone(pid)


@needs_fork
def test_interrupt_kills_and_reaps_the_child(tiny_study, tmp_path: Path) -> None:
    log = tmp_path / "pids"
    report = _report(tiny_study, _figures("hang", log))
    (tmp_path / "out").mkdir()
    t = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        write_report(report, tmp_path / "out" / "rep", jobs=2)
    assert time.monotonic() - t < 30  # the parent did not wait for the child's minute
    children = _pids(log) - {os.getpid()}
    assert children and all(_gone(pid) for pid in children)
    assert list((tmp_path / "out").iterdir()) == []


def test_jobs(tiny_study, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(InputError, match="jobs"):
            write_report(tiny_study, tmp_path / "rep", jobs=bad)  # type: ignore[arg-type]
    assert not (tmp_path / "rep").exists()
    assert render_processes(5, 3) == 3 and render_processes(None, 1) == 1
    if hasattr(os, "fork"):
        cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
        assert render_processes(None, 20) == min(cpus or 1, AUTO_MAX_JOBS)
        assert render_processes(2, 20) == 2
    monkeypatch.delattr(os, "fork", raising=False)
    assert render_processes(None, 20) == 1 and render_processes(4, 20) == 1


def test_serial_write_forks_nothing_and_keeps_the_layout_engine(
    tiny_study, serial_files, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def no_fork() -> int:
        raise AssertionError("forked")

    monkeypatch.setattr(os, "fork", no_fork, raising=False)
    figures = _figures()
    engines = [f.drawn.get_layout_engine() for f in figures]
    out = write_report(_report(tiny_study, figures), tmp_path / "rep", jobs=1)
    assert _files(out) == serial_files
    assert [f.drawn.get_layout_engine() for f in figures] == engines


_KILLED_WRITER = """
import sys
from pathlib import Path
sys.path.insert(0, sys.argv[1])
from test_figure_rendering import _figures, _report, _tiny_study
from hexiso.report import write_report
write_report(_report(_tiny_study(), _figures("slow", Path(sys.argv[2]))), sys.argv[3], jobs=2)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG")
def test_a_killed_writer_takes_its_child_along(
    tiny_study, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    log, out = tmp_path / "pids", tmp_path / "out" / "rep"
    lock = out.parent / f".rep{LOCK_SUFFIX}"
    args = [sys.executable, "-c", _KILLED_WRITER, str(Path(__file__).parent), str(log), str(out)]
    writer = subprocess.Popen(args, env={**os.environ, "MPLBACKEND": "Agg"})
    child = 0
    try:
        deadline = time.monotonic() + 120
        while len(_pids(log)) < 2:  # the writer and its child, sleeping in a save
            assert writer.poll() is None and time.monotonic() < deadline
            time.sleep(0.01)
        (child,) = _pids(log) - {writer.pid}
        assert _holds(writer.pid, lock) and not _holds(child, lock)
        writer.kill()
        writer.wait()
        deadline = time.monotonic() + 10
        while _running(child) and time.monotonic() < deadline:
            time.sleep(0.01)
        assert not _running(child)
    finally:  # nothing left running when the test fails
        writer.kill()
        writer.wait()
        if child and _running(child):
            os.kill(child, signal.SIGKILL)
    # The folder is not locked, and the next run removes the killed run's temporary.
    write_report(tiny_study, out)
    assert f"pid {writer.pid}" in capsys.readouterr().err
    assert sorted(p.name for p in out.parent.iterdir()) == ["rep"]
