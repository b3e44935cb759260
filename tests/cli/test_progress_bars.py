"""Progress on stderr: stage lines always, bars only on a terminal, no iteration lines in logs."""

from __future__ import annotations

import io
import re
from pathlib import Path

import pytest

from hexiso.cli import main
from hexiso.cli import progress as progress_module
from hexiso.cli.progress import StageProgress, is_terminal
from hexiso.core.progress import ProgressEvent

#: A stage line: elapsed seconds in brackets, then the message.
LINE = re.compile(r"^  \[ *\d+\.\d s\] ")


class Terminal(io.StringIO):
    """A text stream that says it is a terminal (as a console's stderr does)."""

    def isatty(self) -> bool:
        return True


def _events(total: int | None, counts: list[int]) -> list[ProgressEvent]:
    return [
        ProgressEvent(
            f"block Lanczos: {12 * (i + 1)} vectors, {n} modes converged",
            stage="block Lanczos",
            done=n,
            total=total,
            unit="modes",
            detail=f"{12 * (i + 1)} vectors",
        )
        for i, n in enumerate(counts)
    ]


def test_is_terminal() -> None:
    assert is_terminal(Terminal())
    assert not is_terminal(io.StringIO())
    assert not is_terminal(object())  # no isatty at all
    closed = io.StringIO()
    closed.close()
    assert not is_terminal(closed)


def test_not_a_terminal_prints_the_stage_lines_only() -> None:
    out = io.StringIO()
    with StageProgress(stream=out) as p:
        p("factorising 300 DOF (auto)", prefix="telescope")
        for e in _events(6, [0, 3, 6]):
            p(e, prefix="telescope")
        p.step("jitter", "line of sight")
    lines = out.getvalue().splitlines()
    assert len(lines) == 2 and all(LINE.match(x) for x in lines)
    assert lines[0].endswith("] telescope: factorising 300 DOF (auto)")
    assert lines[1].endswith("] jitter: line of sight")
    assert "\r" not in out.getvalue() and "\x1b" not in out.getvalue()


def test_terminal_draws_one_bar_per_counted_stage() -> None:
    out = Terminal()
    with StageProgress(stream=out) as p:
        p("clamped-interface modes", prefix="telescope")
        for e in _events(6, [0, 3, 6]):
            p(e, prefix="telescope")
        p("free-free modes", prefix="telescope")
        for e in _events(None, [0, 5]):  # total unknown: a counter, still open
            p(e, prefix="telescope")
        p("line of sight", prefix="jitter")  # closes it: the line starts a line of its own
    text = out.getvalue()
    assert re.search(r"\n  \[ *\d+\.\d s\] jitter: line of sight\n$", text)
    assert "\r" in text  # redrawn in place
    assert text.count("6/6") >= 1 and "84 vectors" not in text  # the last detail: 36 vectors
    assert "36 vectors" in text and "5 modes" in text
    # one bar line per stage: the plain lines stay whole lines between them
    rows = text.replace("\r", "\n").splitlines()
    assert any(r.endswith("telescope: clamped-interface modes") for r in rows)
    assert any(r.endswith("telescope: free-free modes") for r in rows)
    # no iteration line is printed as a stage line
    assert not any(LINE.match(r) and r.endswith("modes converged") for r in rows)


class _Clock:
    """A stand-in for ``time.perf_counter``: seconds that advance only when told."""

    def __init__(self, start: float = 1000.0) -> None:
        self.now = start

    def perf_counter(self) -> float:
        return self.now


def test_bars_off_on_a_terminal_and_quiet(monkeypatch: pytest.MonkeyPatch) -> None:
    clock = _Clock()
    monkeypatch.setattr(progress_module, "time", clock)  # the clock of StageProgress
    out = Terminal()
    with StageProgress(stream=out, bars=False) as p:
        for e in _events(3, [1, 3]):
            p(e)
        clock.now += 3.04
        p("meshing")
    assert out.getvalue().splitlines()[0] == "  [   3.0 s] meshing"
    assert "\r" not in out.getvalue()
    quiet = Terminal()
    with StageProgress(stream=quiet, quiet=True) as q:
        assert q.elapsed() == 0.0
        q("meshing")
        for e in _events(3, [1, 3]):
            q(e)
        clock.now += 4.5
        assert q.elapsed() == pytest.approx(4.5)
    assert quiet.getvalue() == ""


def test_study_stderr_has_no_iteration_lines(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """``hexiso study`` through the real callback chain (eigen -> telescope -> step context
    -> CLI), its steps cut to the telescope on a coarse mesh to keep the test short."""
    import hexiso.study
    from hexiso.study import default_steps

    real = hexiso.study.run_study

    def telescope_only(inputs, steps=None, **kwargs):
        telescope = [s for s in default_steps() if s.name == "telescope"]
        return real(inputs, telescope, **kwargs)

    monkeypatch.setattr(hexiso.study, "run_study", telescope_only)
    out = tmp_path / "rep"
    assert main(["study", "--quick", "--mesh-size", "250", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "\r" not in err and "\x1b" not in err
    assert "Lanczos" not in err
    lines = err.splitlines()
    assert lines and all(LINE.match(x) for x in lines)
    assert any(x.endswith("telescope: free-free modes") for x in lines)
    assert any("telescope: factorising" in x for x in lines)
