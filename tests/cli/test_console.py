"""The console script: the command's status, with the objects of imports and of the run
frozen out of the garbage collector (no last collection over them at exit)."""

from __future__ import annotations

import subprocess
import sys
import textwrap


def test_console_freezes_the_imports_and_returns_the_status() -> None:
    script = textwrap.dedent(
        """
        import gc, sys
        from hexiso.cli import console, main
        sys.argv = ["hexiso", "--version"]
        print("version", console(), gc.get_freeze_count() > 10_000)
        gc.unfreeze()
        sys.argv = ["hexiso", "modes", "no-such-file.toml"]
        print("bad", console(), gc.get_freeze_count() > 10_000)
        gc.unfreeze()
        print("main", main(["modes", "no-such-file.toml"]), gc.get_freeze_count())
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.split("\n")
    # main() itself freezes nothing (a caller may run many commands in one process)
    assert lines[-4:-1] == ["version 0 True", "bad 2 True", "main 2 0"], done.stdout


def test_a_small_command_does_not_import_the_report_nor_scipy_integrate(
    examples_dir,
) -> None:
    """`hexiso modes` and the parser of every command leave the report, the study and
    scipy.integrate (about 0.5 s of imports together) unimported."""
    script = textwrap.dedent(
        f"""
        import sys
        from hexiso.cli import main
        status = main(["modes", {str(examples_dir / "cubic_hexapod.toml")!r}, "--json"])
        heavy = ("hexiso.report", "hexiso.study", "scipy.integrate", "matplotlib")
        print(status, [m for m in heavy if m in sys.modules])
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "0 []"


def test_a_reader_that_closes_stdout_early_gets_no_traceback(examples_dir) -> None:
    """``hexiso frf FILE --json | head -1``: the reader stops after one line; the command
    ends with 128 + SIGPIPE and nothing on stderr (it printed a BrokenPipeError
    traceback). The JSON (about 1 MB) is larger than a pipe's buffer (64 KiB), so the
    command is still writing when the reader goes away."""
    path = examples_dir / "cubic_hexapod.toml"
    cmd = [sys.executable, "-m", "hexiso", "frf", str(path), "--json"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    first = proc.stdout.readline()
    proc.stdout.close()
    status = proc.wait(timeout=120)
    err = proc.stderr.read().decode()
    assert first == b"{\n", first
    assert err == "", err
    assert status == 141
