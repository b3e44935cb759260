"""The examples and the README's API example run as they are."""

from __future__ import annotations

import re
import runpy
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.mark.parametrize("script", ["custom_payload.py", "custom_problem.py"])
def test_example_scripts_run(script, capsys):
    runpy.run_path(str(EXAMPLES / script), run_name="__main__")
    out = capsys.readouterr().out
    assert "kappa" in out


def test_custom_problem_reaches_rotational_isotropy(capsys):
    runpy.run_path(str(EXAMPLES / "custom_problem.py"), run_name="__main__")
    out = capsys.readouterr().out
    # h = h* with the rotational subset as objective: the three rotational modes can be
    # made equal (kappa of the subset = 1, docs/theory.md, section "Closed forms and the
    # corrections to the note").
    kappa = float(re.search(r"kappa \(rotational modes\): ([0-9.]+)", out).group(1))
    assert kappa == pytest.approx(1.0, abs=1e-6)


def test_readme_python_example_runs(capsys):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README.md has a Python example"
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "2.9" in out and "peak_frequency_hz" in out


def test_user_guide_python_examples_run(tmp_path, monkeypatch, capsys):
    # The user guide's API examples (the study example is run by tests/test_report.py).
    monkeypatch.chdir(tmp_path)
    text = (ROOT / "docs" / "user-guide.md").read_text()
    blocks = [
        b for b in re.findall(r"```python\n(.*?)```", text, flags=re.S) if "run_study" not in b
    ]
    assert len(blocks) >= 2
    for block in blocks:
        exec(compile(block, "docs/user-guide.md", "exec"), {})
    assert "1.59" in capsys.readouterr().out
