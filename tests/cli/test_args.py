"""The shared shape of the subcommands (``hexiso.cli.args``) and what every command keeps."""

from __future__ import annotations

import argparse

import pytest

from hexiso.cli import COMMANDS, main
from hexiso.cli import args as cmd
from hexiso.design import PRESETS


def _parser() -> argparse.ArgumentParser:
    return argparse.ArgumentParser(prog="t", exit_on_error=False)


def test_add_output_default_and_required():
    p = _parser()
    cmd.add_output(p, default="hexiso-study", metavar="DIR", help="report folder")
    assert p.parse_args([]).out == "hexiso-study"
    assert p.parse_args(["--out", "x"]).out == "x"
    assert "DIR" in p.format_help() and "report folder" in p.format_help()

    q = _parser()
    cmd.add_output(q, required=True, metavar="PNG", help="image")
    assert q.parse_args(["--out", "m.png"]).out == "m.png"
    with pytest.raises(SystemExit):  # argparse: a required option is missing
        q.parse_args([])


def test_add_mesh_size_and_points_are_optional_numbers():
    p = _parser()
    cmd.add_mesh_size(p, help="element size, mm")
    cmd.add_points(p, metavar="N", help="frequencies")
    a = p.parse_args([])
    assert a.mesh_size is None and a.points is None
    a = p.parse_args(["--mesh-size", "45", "--points", "200"])
    assert a.mesh_size == 45.0 and isinstance(a.mesh_size, float)
    assert a.points == 200 and isinstance(a.points, int)
    text = p.format_help()
    assert "--mesh-size MM" in text and "--points N" in text


def test_add_problem_offers_the_presets_and_file():
    p = _parser()
    cmd.add_problem(p, help="which problem")
    a = p.parse_args([])
    assert a.problem is None and a.decouple is False
    for name in (*PRESETS, "file"):
        assert p.parse_args(["--problem", name]).problem == name
    assert p.parse_args(["--decouple"]).decouple is True
    with pytest.raises(argparse.ArgumentError):
        p.parse_args(["--problem", "nonsense"])


class _Clock:
    """A stand-in for ``time.perf_counter``: seconds that advance only when told."""

    def __init__(self, start: float = 1000.0) -> None:
        self.now = start

    def perf_counter(self) -> float:
        return self.now


@pytest.fixture
def clock(monkeypatch: pytest.MonkeyPatch) -> _Clock:
    """The clock of :mod:`hexiso.cli.args` (its ``time`` module replaced)."""
    c = _Clock()
    monkeypatch.setattr(cmd, "time", c)
    return c


def test_progress_prints_elapsed_seconds_on_stderr(clock, capsys):
    progress = cmd.progress_printer(quiet=False)
    clock.now += 12.34
    progress("meshing")
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err == "  [  12.3 s] meshing\n"
    clock.now += 0.5
    assert progress.elapsed() == pytest.approx(12.84)


def test_progress_quiet_prints_nothing_but_keeps_time(clock, capsys):
    progress = cmd.progress_printer(quiet=True)
    assert progress.elapsed() == 0.0
    clock.now += 7.25
    progress("meshing")
    assert capsys.readouterr().err == ""
    assert progress.elapsed() == pytest.approx(7.25)


@pytest.mark.parametrize("name", COMMANDS)
def test_every_command_help_exits_0_and_lists_json(name, capsys):
    assert main([name, "--help"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: hexiso {name}")
    assert "--json" in out  # every subcommand has --json


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["telescope", "--modes", "0"], "--modes = 0: an integer from 1 to 200"),
        (["telescope", "--mesh-size", "-1"], "--mesh-size = -1.0: a positive element size"),
        (["jitter", "--points", "1"], "--points = 1: an integer >= 2"),
        (["jitter", "--mesh-size", "0"], "--mesh-size = 0.0: a positive element size in mm"),
        (["map", "x.toml", "--x", "a", "--y", "b", "--out", "m.txt"], "an image file name"),
    ],
)
def test_input_errors_exit_2_without_traceback(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"hexiso {argv[0]}: error: ")
    assert message in err
    assert "Traceback" not in err
