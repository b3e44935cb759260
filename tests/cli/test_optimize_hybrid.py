"""``hexiso optimize FILE --objective budget`` with ``[design] isolator = "hybrid"``: the
gain of the file's ``[control]`` loop designed to the budget (the case of
tests/requirement/test_hybrid_design.py: the least gain that damps every isolator mode by
20 %), written with its loop and evaluated again by ``hexiso budget``."""

from __future__ import annotations

import json
import re

import pytest

from hexiso.cli import main
from hexiso.io.config import load_design
from user_case import COOLER, USER_HEXAPOD, write_telescope

FILE = (
    COOLER
    + "[hexapod]\n"
    + "".join(f"{k} = {v}\n" for k, v in USER_HEXAPOD.items())
    + """
[struts]
stiffness = 1200.0
damping = 9.5

[control]
law = "iff"
gain = 10.0
parallel_stiffness = 120.0

[design]
objective = "budget"
isolator = "hybrid"
samples = 8
max_evaluations = 40

[design.variables]
gain = [0.3, 15.0]

[design.constraints]
min_damping_ratio = 0.2
max_actuator_force_n = 1.0
"""
)


def test_the_hybrid_optimum_is_written_with_its_loop_and_evaluated_again(tmp_path, capsys):
    se = write_telescope(tmp_path)
    path = tmp_path / "hybrid.toml"
    path.write_text(FILE)
    out = tmp_path / "out"
    argv = ["optimize", str(path), "--superelement", str(se), "--workers", "1", "--json",
            "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    r = json.loads(capsys.readouterr().out)
    best = r["best"]
    assert r["status"] == "optimal" and set(best["constraints"]) == {
        "min_damping_ratio", "max_actuator_force_n",
    }  # fmt: skip
    assert best["constraints"]["min_damping_ratio"]["value"] == pytest.approx(0.2, rel=1e-6)
    # your design is the file's hybrid (its gain), the note's references are passive
    refs = r["references"]
    assert refs["design"]["values"]["gain"] == 10.0
    assert all("gain" not in refs[k]["values"] for k in ("optimal", "cubic"))
    written = (out / "budget-optimal.toml").read_text()
    assert "[control]" in written
    load_design(out / "budget-optimal.toml")
    # the file with the optimum's gain is the optimum (your design), and the written
    # file as --optimal carries its own loop (written as [control])
    again = tmp_path / "again.toml"
    gain = best["values"]["gain"]
    again.write_text(re.sub(r"gain = 10\.0", f"gain = {gain!r}", FILE.split("[design]")[0]))
    argv = ["budget", str(again), "--superelement", str(se), "--optimal",
            str(out / "budget-optimal.toml"), "--json"]  # fmt: skip
    assert main(argv) == 0
    got = json.loads(capsys.readouterr().out)["configurations"]
    for key in ("design", "optimal"):
        assert got[key]["worst_los_arcsec"] == pytest.approx(best["worst_los_arcsec"], rel=1e-9)


@pytest.mark.parametrize(
    ("change", "field"),
    [
        (('isolator = "hybrid"\n', ""), "design.variables.gain"),
        (('isolator = "hybrid"', 'isolator = "active"'), "design.isolator"),
        (('[control]\nlaw = "iff"\ngain = 10.0\nparallel_stiffness = 120.0\n', ""),
         "design.isolator"),
    ],
)  # fmt: skip
def test_bad_hybrid_designs_exit_2_naming_the_key(tmp_path, capsys, change, field) -> None:
    se = write_telescope(tmp_path)
    path = tmp_path / "bad.toml"
    path.write_text(FILE.replace(*change))
    assert main(["optimize", str(path), "--superelement", str(se), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert field in err and "Traceback" not in err
