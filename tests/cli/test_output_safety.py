"""Output options of every command: checked before any work, written atomically, --force.

The tests run as root in CI, and root passes every permission bit (a ``chmod 0o500``
folder is writable for root), so the unwritable locations are ones that fail for root
too: a path under a regular *file* (ENOTDIR) and a path under ``/proc`` (no files can be
created there, ENOENT).
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

import hexiso.cli.frf
import hexiso.cli.jitter
import hexiso.cli.map
import hexiso.cli.optimize
import hexiso.study
import hexiso.telescope.cached
from hexiso.cli import main
from hexiso.infra import output

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
CUBIC = str(EXAMPLES / "cubic_hexapod.toml")
NOTE_DI = str(EXAMPLES / "note_di.toml")


def _no_work(*args: object, **kwargs: object) -> None:
    raise AssertionError("the work started before the output was checked")


@pytest.fixture
def no_work(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make the first step of every command's work fail the test (reading and checking
    the inputs comes before the output check, and is no work)."""
    monkeypatch.setattr(hexiso.cli.frf, "model_from_design", _no_work)
    monkeypatch.setattr(hexiso.cli.map, "build_map", _no_work)
    monkeypatch.setattr(hexiso.cli.optimize, "optimize", _no_work)
    monkeypatch.setattr(hexiso.cli.jitter, "jitter_analysis_of", _no_work)
    monkeypatch.setattr(hexiso.telescope.cached, "telescope_model", _no_work)
    monkeypatch.setattr(hexiso.study, "run_study", _no_work)


# Each command with the output option under test: argv with the target in place of {}.
FILE_OPTIONS = {
    "frf --plot": ["frf", CUBIC, "--plot", "{}"],
    "frf --rms-plot": ["frf", CUBIC, "--rms-plot", "{}"],
    "map --out": ["map", CUBIC, "--x", "height", "--y", "base_radius", "--out", "{}"],
    "telescope --vtu": ["telescope", "--vtu", "{}"],
}
DIR_OPTIONS = {
    "optimize --out": ["optimize", NOTE_DI, "--out", "{}"],
    "jitter --out": ["jitter", "--out", "{}"],
    "study --out": ["study", "--quick", "--out", "{}"],
}
ALL = {**FILE_OPTIONS, **DIR_OPTIONS}
SUFFIX = {"telescope --vtu": ".vtu"}


def _argv(key: str, target: Path | str) -> list[str]:
    return [str(target) if a == "{}" else a for a in ALL[key]]


def _refused(key: str, target: Path | str, capsys: pytest.CaptureFixture[str]) -> str:
    """Run the command, expect exit 2 with one line naming the option; return it."""
    assert main(_argv(key, target)) == 2
    err = capsys.readouterr().err.strip()
    option = key.split()[1]
    assert "Traceback" not in err and len(err.splitlines()) == 1, err
    assert f"{option} = " in err and str(target) in err, err
    return err


@pytest.mark.usefixtures("no_work")
@pytest.mark.parametrize("key", ALL)
def test_under_a_file(key: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # ENOTDIR for root too.
    f = tmp_path / "file"
    f.write_text("x")
    err = _refused(key, f / "sub" / f"out{SUFFIX.get(key, '.png')}", capsys)
    assert "is a file" in err
    assert f.read_text() == "x"


@pytest.mark.usefixtures("no_work")
@pytest.mark.parametrize("key", ALL)
def test_unwritable_location(key: str, capsys: pytest.CaptureFixture[str]) -> None:
    # Nothing can be created in /proc, not even by root.
    err = _refused(key, f"/proc/hexiso/out{SUFFIX.get(key, '.png')}", capsys)
    assert "a writable location" in err and "/proc" in err


@pytest.mark.usefixtures("no_work")
@pytest.mark.parametrize("key", FILE_OPTIONS)
def test_a_folder_where_a_file_is_meant(
    key: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    d = tmp_path / f"d{SUFFIX.get(key, '.png')}"
    d.mkdir()
    assert "a folder of that name exists" in _refused(key, d, capsys)
    assert list(d.iterdir()) == []  # telescope --vtu DIR wrote DIR/tmpXXXX.vtu


@pytest.mark.usefixtures("no_work")
@pytest.mark.parametrize("key", DIR_OPTIONS)
def test_a_file_where_a_folder_is_meant(
    key: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    f = tmp_path / "file"
    f.write_text("x")
    assert "a file of that name exists" in _refused(key, f, capsys)


@pytest.mark.usefixtures("no_work")
@pytest.mark.parametrize("key", FILE_OPTIONS)
def test_an_existing_file_needs_force(
    key: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    f = tmp_path / f"old{SUFFIX.get(key, '.png')}"
    f.write_text("keep me")
    assert "--force" in _refused(key, f, capsys)
    assert f.read_text() == "keep me"


@pytest.mark.usefixtures("no_work")
@pytest.mark.parametrize(
    ("key", "name"),
    [("optimize --out", "optimum.toml"), ("jitter --out", "jitter.json")],
)
def test_existing_files_in_an_output_folder_need_force(
    key: str, name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / name).write_text("keep me")
    err = _refused(key, tmp_path, capsys)
    assert "--force" in err and name in err
    assert (tmp_path / name).read_text() == "keep me"


def _left(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if p.name.startswith("."))


def test_frf_plot_with_force_replaces_atomically(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    f = tmp_path / "t.png"
    f.write_text("old")
    assert main(["frf", CUBIC, "--plot", str(f), "--force"]) == 0
    assert f.read_bytes().startswith(b"\x89PNG") and _left(tmp_path) == []
    # Valid use as before: a new file in a new folder.
    assert main(["frf", CUBIC, "--plot", str(tmp_path / "new" / "t.png")]) == 0
    assert (tmp_path / "new" / "t.png").read_bytes().startswith(b"\x89PNG")


def test_map_leaves_no_temporary(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "d.png"
    argv = [*_argv("map --out", out), "--resolution", "5"]
    assert main(argv) == 0
    assert "wrote" in capsys.readouterr().out
    assert out.read_bytes().startswith(b"\x89PNG")
    assert [p.name for p in tmp_path.iterdir()] == ["d.png"]  # no .d.png.tmp.png


def test_optimize_out_twice(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "o"
    assert main(_argv("optimize --out", out)) == 0
    first = (out / "optimum.toml").read_text()
    capsys.readouterr()
    assert main(_argv("optimize --out", out)) == 2
    assert "--force" in capsys.readouterr().err
    assert main([*_argv("optimize --out", out), "--force"]) == 0
    assert (out / "optimum.toml").read_text() == first
    assert sorted(p.name for p in out.iterdir()) == ["optimum.json", "optimum.toml"]


def test_atomic_write_removes_its_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "a.txt"
    target.write_text("old")

    def fail(*args: object) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(output.os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        output.write_text_atomic(target, "new")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_atomic_write_refuses_a_folder(tmp_path: Path) -> None:
    (tmp_path / "d").mkdir()
    with pytest.raises(IsADirectoryError, match="is a folder"):
        output.write_bytes_atomic(tmp_path / "d", b"x")
    assert [p.name for p in tmp_path.iterdir()] == ["d"]


def test_atomic_write_removes_temporaries_of_killed_writers(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    dead = subprocess.Popen(["true"])
    dead.wait()
    stale = tmp_path / f"{output.TMP_PREFIX}t.png.{dead.pid}.abcdefgh"
    stale.write_bytes(b"half")
    live = tmp_path / f"{output.TMP_PREFIX}t.png.1.abcdefgh"  # pid 1 is alive
    live.write_bytes(b"half")
    other = tmp_path / f"{output.TMP_PREFIX}t.png.5.{dead.pid}.abcdefgh"  # of "t.png.5"
    other.write_bytes(b"half")
    assert main(["frf", CUBIC, "--plot", str(tmp_path / "t.png")]) == 0
    assert f"removed {stale}" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["t.png", live.name, other.name])


def test_rms_plot_without_psd_refused_before_the_solve(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(hexiso.cli.frf, "transmissibility", _no_work)
    assert main(["frf", CUBIC, "--rms-plot", str(tmp_path / "r.png")]) == 2
    assert "[psd]" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
