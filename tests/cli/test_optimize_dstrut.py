"""``hexiso optimize FILE --objective budget`` with ``[design] isolator = "d-strut"``: the
series stiffness of the file's D-struts designed to the budget (the case of
tests/requirement/test_dstrut_design.py), written as D-struts and evaluated again by
``hexiso budget``."""

from __future__ import annotations

import json

import pytest

from hexiso.cli import main
from hexiso.core.struts import DStrut
from hexiso.io.config import load_design
from user_case import COOLER, USER_HEXAPOD, write_telescope

HEXAPOD = "[hexapod]\n" + "".join(f"{k} = {v}\n" for k, v in USER_HEXAPOD.items())
STRUTS = """
[struts]
model = "d-strut"
k_a = 1200.0
k_b = 1000.0
c_a = 200.0
"""
DESIGN = """
[design]
objective = "budget"
isolator = "d-strut"
samples = 8
max_evaluations = 40

[design.variables]
k_b = [50.0, 8000.0]

[design.constraints]
min_damping_ratio = 0.1
"""


def test_the_dstrut_optimum_is_written_as_dstruts_and_evaluated_again(tmp_path, capsys):
    se = write_telescope(tmp_path)
    path = tmp_path / "dstrut.toml"
    path.write_text(COOLER + HEXAPOD + STRUTS + DESIGN)
    out = tmp_path / "out"
    argv = ["optimize", str(path), "--superelement", str(se), "--workers", "1", "--json",
            "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    r = json.loads(capsys.readouterr().out)
    best = r["best"]
    assert r["status"] == "optimal" and best["constraints"]["min_damping_ratio"]["met"]
    assert r["references"]["design"]["values"]["k_b"] == 1000.0  # your D-struts
    written = load_design(out / "budget-optimal.toml")
    assert isinstance(written.struts, DStrut)
    assert float(written.struts.k_b[0]) == pytest.approx(best["values"]["k_b"], rel=1e-12)
    # the written struts in place of the file's: hexiso budget gives the optimum
    k_b = best["values"]["k_b"]
    again = tmp_path / "again.toml"
    again.write_text(COOLER + HEXAPOD + STRUTS.replace("k_b = 1000.0", f"k_b = {k_b!r}"))
    assert main(["budget", str(again), "--superelement", str(se), "--json"]) == 0
    got = json.loads(capsys.readouterr().out)["configurations"]["design"]
    assert got["worst_los_arcsec"] == pytest.approx(best["worst_los_arcsec"], rel=1e-9)


def test_a_series_stiffness_needs_dstruts(tmp_path, capsys) -> None:
    se = write_telescope(tmp_path)
    path = tmp_path / "bad.toml"
    path.write_text(COOLER + HEXAPOD + STRUTS + DESIGN.replace('isolator = "d-strut"\n', ""))
    assert main(["optimize", str(path), "--superelement", str(se), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "design.variables.k_b" in err and "Traceback" not in err
