"""Every size option has an upper limit, stated in its help and enforced before any work.

The reliability issue, item 5: ``frf --points 1e7`` (5.4 GiB), ``map --resolution
100000`` (75 GiB), ``jitter --points 1e9``, ``[design] samples = 1e9`` and
``telescope --mesh-size 1e300`` (OverflowError) are refused with exit status 2 and one
line naming the option or key.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from hexiso.cli import build_parser, main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

CUBIC = str(EXAMPLES / "cubic_hexapod.toml")


def _exit_2(capsys, argv, name):
    t0 = time.perf_counter()
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert time.perf_counter() - t0 < 30  # refused before the work, not after
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith(f"hexiso {argv[0]}: error: {name} = "), err
    return err


@pytest.mark.parametrize(
    ("argv", "name"),
    [
        (["frf", CUBIC, "--points", "10000000"], "--points"),
        (
            [
                "map",
                CUBIC,
                "--x",
                "height",
                "--y",
                "stiffness",
                "--out",
                "m.png",
                "--resolution",
                "100000",
            ],
            "--resolution",
        ),
        (["jitter", "--points", "1000000000"], "--points"),
        (["telescope", "--mesh-size", "1e300"], "--mesh-size"),
        (["jitter", "--mesh-size", "1e300"], "--mesh-size"),
        (["study", "--mesh-size", "1e300", "--out", "never-written"], "--mesh-size"),
        (["telescope", "--mesh-size", "2"], "--mesh-size"),
        (["jitter", "--mesh-size", "2"], "--mesh-size"),
        (["study", "--mesh-size", "2", "--out", "never-written"], "--mesh-size"),
    ],
)
def test_size_options_refused_before_any_work(capsys, tmp_path, monkeypatch, argv, name):
    monkeypatch.chdir(tmp_path)
    _exit_2(capsys, argv, name)
    assert not (tmp_path / "never-written").exists()


def test_memory_estimate_is_in_the_message(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    err = _exit_2(capsys, ["telescope", "--mesh-size", "2"], "--mesh-size")
    assert "GiB estimated" in err and "16 GiB" in err


@pytest.mark.parametrize(
    ("text", "name"),
    [
        ("[design]\nsamples = 1000000000\n", "design.samples"),
        ("[response]\npoints = 10000000\n", "response.points"),
        ("[jitter]\npoints = 1000000000\n", "jitter.points"),
        ("[telescope]\nmesh_size_mm = 1e300\n", "telescope.mesh_size_mm"),
        ("[study]\nmap_resolution = 100000\n", "study.map_resolution"),
        ("[study]\nfrequency_points = 10000000\n", "study.frequency_points"),
        ("[study]\nmesh_size_mm = 2\n", "study.mesh_size_mm"),
        ("[telescope]\nmesh_size_mm = 2\n", "telescope.mesh_size_mm"),
    ],
)
def test_size_keys_refused_before_any_work(capsys, tmp_path, text, name):
    base = (EXAMPLES / "custom_problem.toml").read_text()
    if text.startswith("[design]"):
        base = base.replace("samples = 8192", "samples = 1000000000")
        text = ""
    p = tmp_path / "d.toml"
    p.write_text(base + "\n" + text)
    command = {"design": "optimize", "response": "frf", "jitter": "jitter"}.get(
        name.split(".")[0], "study"
    )
    if name.startswith("telescope"):
        command = "telescope"
    argv = [command, str(p)]
    if command == "study":
        argv += ["--out", str(tmp_path / "never-written")]
    _exit_2(capsys, argv, name)
    assert not (tmp_path / "never-written").exists()


@pytest.mark.parametrize(
    ("command", "option", "limit"),
    [
        ("frf", "--points", "100000"),
        ("jitter", "--points", "100000"),
        ("map", "--resolution", "1001"),
        ("telescope", "--mesh-size", "1000"),
        ("jitter", "--mesh-size", "1000"),
        ("study", "--mesh-size", "1000"),
    ],
)
def test_help_states_the_limit(command, option, limit):
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command").choices[command]
    action = next(a for a in sub._actions if option in a.option_strings)
    assert limit in " ".join(str(action.help).replace(",", "").split()), action.help
