"""``hexiso optimize``: a preset uses the file's fixed values unless ``--override``."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from hexiso.cli import main
from hexiso.core import closed_form as cf

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
NOTE_RP = 0.178  # m, R_P of the note's problems (note, LDI constraint list and Table 1)
FILE_RP = 0.25  # m, a file's own payload radius
IYY, IZZ = 0.19728, 0.20323  # kg m^2, the note's reference payload (docs/theory.md, section 6)


def _file(tmp_path: Path, rp: float) -> str:
    """examples/note_di.toml with another payload radius."""
    text = (EXAMPLES / "note_di.toml").read_text()
    old = "payload_radius = 0.178"
    assert old in text
    path = tmp_path / "rp.toml"
    path.write_text(text.replace(old, f"payload_radius = {rp}"))
    return str(path)


def _run(capsys, *argv: str) -> tuple[dict, str]:
    assert main(["optimize", *argv, "--json"]) == 0
    cap = capsys.readouterr()
    return json.loads(cap.out), cap.err


def _h_star_height(d: dict) -> float:
    """H* of the optimum's geometry (note Eq. 10, corrected), m: independent of the solver."""
    g = d["design"]
    return float(
        cf.rotational_isotropy_height(
            cf.SymmetricDesign(
                g["payload_radius"],
                g["base_radius"],
                math.radians(g["payload_pair_angle_deg"]),
                math.radians(g["base_pair_angle_deg"]),
                Iyy=IYY,
                Izz=IZZ,
            )
        )
    )


def test_the_file_value_is_used_and_said(tmp_path, capsys):
    d, err = _run(capsys, _file(tmp_path, FILE_RP), "--problem", "note-di")
    assert err == ""
    assert d["design"]["payload_radius"] == FILE_RP
    assert d["fixed"]["payload_radius"] == {"value": FILE_RP, "from": "file"}
    assert d["fixed"]["payload_offset"] == {"value": 0.0, "from": "preset"}
    # the physics used it: H = H* of a geometry with R_P = 0.25 m
    assert d["design"]["height"] == pytest.approx(_h_star_height(d), rel=1e-9)
    assert main(["optimize", _file(tmp_path, FILE_RP), "--problem", "note-di"]) == 0
    text = capsys.readouterr().out
    assert "fixed, file's" in text
    assert "payload_radius = 0.25 m is the file's; the note's problem has 0.178 m" in text


@pytest.mark.parametrize("problem", ["note-di", "note-ldi"])
def test_override_uses_the_preset_value_and_says_so(tmp_path, capsys, problem):
    d, err = _run(capsys, _file(tmp_path, FILE_RP), "--problem", problem, "--override")
    assert d["design"]["payload_radius"] == NOTE_RP
    assert d["fixed"]["payload_radius"] == {
        "value": NOTE_RP,
        "from": "preset",
        "file_value": FILE_RP,
    }
    lines = err.splitlines()
    assert len(lines) == 1
    assert "payload_radius" in lines[0] and "0.178" in lines[0] and "0.25" in lines[0]
    assert lines[0].startswith("hexiso optimize: --override:")


def test_the_note_file_gives_the_same_optimum_either_way(capsys):
    """examples/note_di.toml has the note's R_P: --override changes nothing but the label."""
    plain, err = _run(capsys, str(EXAMPLES / "note_di.toml"), "--problem", "note-di")
    over, err_over = _run(
        capsys, str(EXAMPLES / "note_di.toml"), "--problem", "note-di", "--override"
    )
    assert err == "" and err_over == ""  # the values agree: nothing was replaced
    assert plain["fixed"]["payload_radius"] == {"value": NOTE_RP, "from": "file"}
    assert over["fixed"]["payload_radius"]["from"] == "preset"
    for key in ("design", "kappa", "frequencies_hz", "mode_matrix_eq15", "constraints"):
        assert plain[key] == over[key]


def test_override_refused_for_a_design_section(capsys):
    assert main(["optimize", str(EXAMPLES / "custom_problem.toml"), "--override"]) == 2
    err = capsys.readouterr().err
    assert "--override" in err and "note-ldi or note-di" in err and "Traceback" not in err


def test_an_infeasible_file_value_is_named(tmp_path, capsys):
    """R_P = 0.5 m: H = H* leaves the note's 0.095-0.6 m range for every sampled geometry
    (H* = sqrt(2 I_yy/I_zz) D grows with D, note Eq. 10 corrected); the error names the
    file's value, and --override solves the note's problem instead."""
    path = _file(tmp_path, 0.5)
    assert main(["optimize", path, "--problem", "note-di"]) == 2
    err = capsys.readouterr().err
    assert "infeasible constraints" in err
    assert "Fixed by the design file: payload_radius = 0.5 m" in err
    d, _ = _run(capsys, path, "--problem", "note-di", "--override")
    assert d["design"]["payload_radius"] == NOTE_RP
