"""``hexiso jitter`` for a new user with their own isolator (tests/user_case.py): their
design first, labelled, with its parameters; the hard-mounted RMS the same whatever the
isolators compared."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import pytest

from hexiso.cli import main
from json_nulls import unexplained_nulls
from user_case import USER_STRUTS, UserCase, write_user_case

NOTE_DI = str(Path(__file__).resolve().parents[2] / "examples" / "note_di.toml")


def _json(argv: list[str]) -> dict:
    out = io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
        assert main([*argv, "--json"]) == 0
    doc = json.loads(out.getvalue())
    assert unexplained_nulls(doc) == []
    return doc


@pytest.fixture(scope="module")
def case(tmp_path_factory: pytest.TempPathFactory) -> UserCase:
    return write_user_case(tmp_path_factory.mktemp("user-jitter"))


def test_jitter_reports_your_design_first_and_a_fixed_hard_mount(case) -> None:
    mine = _json(case.argv("jitter"))
    confs = mine["configurations"]
    assert list(confs) == ["none", "design", "optimal", "cubic", "fsm"]
    assert list(mine["random"]["rms_arcsec"]) == list(confs)
    assert confs["design"]["isolator"]["damping_n_s_per_m"] == USER_STRUTS["damping"]
    assert mine["telescope"]["modal_damping"] == 0.01  # the file's, not [jitter]'s 0.005
    other = _json(case.argv("jitter", "--optimal", NOTE_DI))
    stiffer = write_user_case(case.budget.parent, "stiffer.toml", struts={"stiffness": 2500.0})
    third = _json(stiffer.argv("jitter"))
    base = mine["random"]["rms_arcsec"]["none"]
    for run in (other, third):
        assert run["random"]["rms_arcsec"]["none"] == pytest.approx(base, rel=1e-12)
    # the isolators compared did change
    assert third["random"]["rms_arcsec"]["design"] != pytest.approx(
        mine["random"]["rms_arcsec"]["design"], rel=1e-3
    )


def test_jitter_text_prints_every_isolator_and_the_telescope(case, capsys) -> None:
    assert main(case.argv("jitter")) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "your design: R_P = 250 mm" in text and "c = 9.5 N s/m" in text
    assert "note-di optimum for this payload (reference):" in text
    assert "note Table 4 cubic (reference):" in text
    assert "imported from" in text and "modal damping 0.01 (the superelement file)" in text
