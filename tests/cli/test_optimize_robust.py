"""``hexiso optimize FILE --objective budget --robust``: the robust design under the file's
``[uncertainty]`` (the case of tests/requirement/test_robust_budget.py: one cryocooler line
among the modes of a stiff isolator, each strut's stiffness within 3 %)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hexiso.cli import main
from hexiso.io.config import load_design
from user_case import COOLER, USER_HEXAPOD, write_telescope

ISOLATOR = (
    "[hexapod]\n"
    + "".join(f"{k} = {v}\n" for k, v in USER_HEXAPOD.items())
    + """
[struts]
stiffness = 100000.0
damping = 2.0

[design]
objective = "budget"
samples = 8
max_evaluations = 30

[design.variables]
stiffness = [60000.0, 140000.0]

[design.constraints]
min_isolator_hz = 12.5
"""
)
UNCERTAINTY = """
[uncertainty]
samples = 128
seed = 1
method = "sobol"

[uncertainty.vary]
"struts.stiffness" = { relative_sigma = 0.03, per_strut = true }
"""


def _case(folder: Path, uncertainty: str = UNCERTAINTY) -> tuple[Path, Path]:
    se = write_telescope(folder)
    path = folder / "stiff.toml"
    path.write_text(COOLER + ISOLATOR + uncertainty)
    return path, se


def test_robust_design_is_printed_written_and_checked(tmp_path, capsys) -> None:
    path, se = _case(tmp_path)
    out = tmp_path / "out"
    argv = ["optimize", str(path), "--superelement", str(se), "--robust", "--robust-samples",
            "8", "--workers", "1", "--json", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    r = json.loads(capsys.readouterr().out)["robust"]
    assert r["samples"] == 8 and r["check"]["samples"] == 64
    assert r["robust"]["feasible"] and r["check"]["significant"]
    assert r["check"]["robust_arcsec"] < r["check"]["nominal_arcsec"]
    written = load_design(out / "budget-robust.toml")  # a design file every command loads
    assert float(written.stiffness[0]) == pytest.approx(r["robust"]["values"]["stiffness"])
    # the text: the table and the check's words
    assert main(argv[:-3]) == 0
    text = capsys.readouterr().out
    assert "Robust design: p99" in text and "lower by more than its standard error" in text


@pytest.mark.parametrize(
    ("uncertainty", "extra", "field"),
    [
        ("", [], "uncertainty"),
        (UNCERTAINTY, ["--percentile", "0"], "--percentile"),
        (UNCERTAINTY.replace("samples = 128", "samples = 32"), [], "uncertainty.samples"),
        (UNCERTAINTY, ["--robust-samples", "1"], "--robust-samples"),
    ],
)
def test_bad_robust_options_exit_2_naming_the_key(tmp_path, capsys, uncertainty, extra, field):
    path, se = _case(tmp_path, uncertainty)
    argv = ["optimize", str(path), "--superelement", str(se), "--robust", "--workers", "1"]
    assert main([*argv, *extra]) == 2
    err = capsys.readouterr().err
    assert field in err and "Traceback" not in err
