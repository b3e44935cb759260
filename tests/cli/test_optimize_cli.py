"""Tests of ``hexiso optimize``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from hexiso.cli import main
from hexiso.io.config import load_design

NOTE_LDI = "examples/note_ldi.toml"
PAYLOAD_TOML = """
[payload]
mass = 14.233
center_of_mass = [0.0, 0.0, 0.03592]
inertia = [0.19728, 0.19728, 0.20323]
"""  # the note's reference payload (docs/theory.md, section 6)
BASE = (
    """
[hexapod]
payload_radius = 0.178
base_radius = 0.2
payload_pair_angle_deg = 0.0
base_pair_angle_deg = 120.0
height = 0.0951

[struts]
stiffness = 546.4
"""
    + PAYLOAD_TOML
)


def _write(tmp_path, design):
    path = tmp_path / "d.toml"
    path.write_text(BASE + design)
    return str(path)


def test_optimize_json_and_out(tmp_path, capsys):
    assert (
        main(["optimize", NOTE_LDI, "--problem", "note-ldi", "--json", "--out", str(tmp_path)]) == 0
    )
    d = json.loads(capsys.readouterr().out)
    for key in (
        "design",
        "kappa",
        "frequencies_hz",
        "compliance_center_height",
        "center_of_mass_height",
        "constraints",
        "evaluations",
        "seconds",
        "certificate_gap",
    ):
        assert key in d
    assert set(d["design"]) == {
        "payload_radius",
        "base_radius",
        "payload_pair_angle_deg",
        "base_pair_angle_deg",
        "height",
        "stiffness",
    }
    assert all("residual" in c for c in d["constraints"])
    assert d["flat_directions"] == []
    # the optimum is a family: a surface in (R_B, phi, H) (docs/optimization.md)
    assert d["optimal_set"]["dimension"] == 2
    assert set(d["optimal_set"]["ranges"]) >= {"base_radius", "payload_pair_angle_deg", "height"}
    assert len(d["optimal_set"]["members"]) == 2
    # the written design loads back and has the reported frequencies
    df = load_design(tmp_path / "optimum.toml")
    m = df.system().modes()
    np.testing.assert_allclose(m.frequencies_hz, d["frequencies_hz"], rtol=1e-12)
    assert json.loads((tmp_path / "optimum.json").read_text())["kappa"] == d["kappa"]


def test_optimize_di_text(capsys):
    assert main(["optimize", "examples/note_di.toml", "--problem", "note-di"]) == 0
    out = capsys.readouterr().out
    assert "flat directions: payload_pair_angle_deg + base_pair_angle_deg" in out
    assert "optimal set: dimension 2; base_radius, payload_pair_angle_deg free" in out
    assert "[hexapod]" in out  # the printed design is a design file


def test_optimize_custom_problem_payload_offset(capsys):
    assert main(["optimize", "examples/custom_problem.toml", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert "payload_offset" in d["design"]
    # docs/theory.md, section 4: H = H*, h = h* gives kappa = sqrt(4 I_yy/I_zz)
    assert d["kappa"] == pytest.approx(math.sqrt(4 * 0.19728 / 0.20323), rel=1e-9)


@pytest.mark.parametrize(
    ("design", "match"),
    [
        ("[design.variables]\nheight = [0.5, 0.1]\n", "inverted"),
        ("[design.variables]\nheight = []\n", "empty"),
        ("[design.variables]\nheight = [0.2, 0.2]\n", "non-empty"),
        ("[design.variables]\nmass = [1.0, 2.0]\n", "a design parameter"),
        (
            "[design.variables]\nheight = [0.1, 0.5]\nbase_radius = [0.1, 0.15]\n"
            "[design.constraints]\ndecouple = true\n",
            "infeasible constraints.*Closest point",
        ),
        (
            "[design.variables]\nheight = [0.1, 0.5]\n[design.band]\nf_lo = 1.0\nf_hi = 1.2\n",
            "f_hi/f_lo >= 1.40",
        ),
        ("objective = []\n[design.variables]\nheight = [0.1, 0.5]\n", "at least two"),
        ('objective = ["q", "x"]\n[design.variables]\nheight = [0.1, 0.5]\n', "DOF names"),
        ('objective = "spin"\n[design.variables]\nheight = [0.1, 0.5]\n', "one of all"),
        (
            "[design.variables]\nheight = [0.1, 0.5]\n[design.band]\nf_lo = 3.0\nf_hi = 1.0\n",
            "f_lo < f_hi",
        ),
        (
            "[design.variables]\nbase_radius = [0.2, 0.5]\n"
            "[design.constraints]\nrotational_isotropy = true\n",
            "needs height",
        ),
        ("[design.variables]\nheight = [0.1, 0.5]\nbogus = 1\n", "a design parameter"),
        ("[design.variables]\nheight = [0.1, 0.5]\n[design.constraints]\nfoo = 1\n", "known key"),
    ],
)
def test_bad_design_section_exit_2(tmp_path, capsys, design, match):
    import re

    path = _write(tmp_path, "\n[design]\n" + design)
    assert main(["optimize", path]) == 2
    err = capsys.readouterr().err
    assert re.search(match, err), err
    assert "Traceback" not in err


def test_decouple_rejected_for_note_di(capsys):
    assert main(["optimize", NOTE_LDI, "--problem", "note-di", "--decouple"]) == 2
    assert "only with --problem note-ldi" in capsys.readouterr().err


def test_problem_file_without_section(capsys):
    assert main(["optimize", NOTE_LDI, "--problem", "file"]) == 2
    assert "[design] section" in capsys.readouterr().err
