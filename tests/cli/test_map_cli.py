"""Tests of ``hexiso map``: the plane asked for, the file's design marked, the legend."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hexiso.cli import main
from hexiso.cli.map import build_map
from hexiso.design import NOTE_TABLE1
from hexiso.io.config import load_design
from hexiso.io.document import DesignDocument

NOTE_LDI = "examples/note_ldi.toml"
CUBIC = "examples/cubic_hexapod.toml"
RB, PHI = "base_radius", "payload_pair_angle_deg"


def _mark(run, label):
    ax = run.figure.axes[0]
    (line,) = [ln for ln in ax.get_lines() if ln.get_gid() == f"mark:{label}"]
    return float(line.get_xdata()[0]), float(line.get_ydata()[0]), line


def test_default_plane_is_through_the_files_design():
    df = load_design(CUBIC)
    r = build_map(DesignDocument.load(CUBIC), resolution=5)
    m = r.map
    assert (m.x_name, m.y_name) == (RB, PHI) and r.optimum is None
    # The design of note Table 4 (R_B = 178 mm, phi = 0) marked, in mm and deg.
    x, y, line = _mark(r, "design of cubic_hexapod.toml")
    assert (x, y) == pytest.approx((178.0, 0.0))
    assert "design of cubic_hexapod.toml" in line.get_label()
    # The plane's centre is the design: R_B at the middle of the grid.
    assert m.x[2] == pytest.approx(0.178) and m.center[RB] == 0.178
    # kappa of the file's design, all six modes: 2.90 Hz / 1.00 Hz by note Table 5.
    f = df.system().modes().frequencies_hz
    assert r.design_kappa == pytest.approx(f.max() / f.min(), rel=1e-12)
    assert r.design_kappa == pytest.approx(2.90 / 1.00, abs=0.01)
    assert r.notes and r.notes[0].startswith("colours: kappa = f_max/f_min")


def test_given_variables_and_problem_mode():
    r = build_map(DesignDocument.load(CUBIC), "note-ldi", "height", RB, resolution=5)
    assert (r.map.x_name, r.map.y_name) == ("height", RB)
    assert r.optimum is not None and r.optimum_kappa is not None
    # The cubic's R_B = 178 mm lies below the note-ldi bound 200 mm: drawn at the edge.
    x, y, line = _mark(r, "design of cubic_hexapod.toml")
    assert y == pytest.approx(200.0) and "outside the plane" in line.get_label()
    assert x == pytest.approx(125.9)  # H of note Table 4, mm
    t1 = NOTE_TABLE1["note-ldi"]
    assert _mark(r, "note Table 1 note-ldi")[:2] == pytest.approx(
        (1e3 * t1["height"], 1e3 * t1[RB])
    )
    assert np.isfinite(r.map.kappa).any()


def test_cli_prints_what_the_contours_mean(tmp_path, capsys):
    out = tmp_path / "map.png"
    assert main(["map", CUBIC, "--out", str(out), "--resolution", "9"]) == 0
    text = capsys.readouterr().out
    assert out.read_bytes()[:4] == b"\x89PNG"
    assert "design of cubic_hexapod.toml (marked)" in text
    assert "kappa = 2.90" in text and "the figure shows:" in text
    assert "thin labelled lines: kappa 1, 2, 5, 10, 20, 50, 100 % above" in text
    assert main(["map", CUBIC, "--out", str(out), "--force", "--resolution", "5", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["plane"] == "design" and doc["marks"]["design of cubic_hexapod.toml"] == {
        RB: 0.178,
        PHI: 0.0,
    }
    assert doc["notes"] and doc["x"]["name"] == RB


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["--problem", "note-ldi", "--x", "base_pair_angle_deg", "--y", "height"], "eliminated"),
        (["--problem", "note-ldi", "--x", "mass", "--y", "height"], "a design parameter"),
        (["--problem", "note-ldi", "--x", "height", "--y", "height"], "different from --x"),
        (["--problem", "note-ldi", "--x", "payload_radius", "--y", "height"], "give it bounds"),
        (["--x", "stiffness"], "kappa does not depend on stiffness"),
        (["--x", "height", "--y", "height"], "different from --x"),
        (["--decouple"], "only with --problem"),
    ],
)
def test_map_bad_variables(tmp_path, capsys, argv, match):
    full = ["map", NOTE_LDI, *argv, "--out", str(tmp_path / "m.png"), "--resolution", "5"]
    assert main(full) == 2
    err = capsys.readouterr().err
    assert match in err and "Traceback" not in err
    assert not (tmp_path / "m.png").exists()


def test_a_problem_map_says_whose_fixed_values_it_holds(tmp_path, capsys):
    # a note-di map of a file with R_P = 0.25 m (not the note's 0.178 m): the plane is
    # the file's R_P, and the JSON says so, beside the preset's own payload offset
    with open(CUBIC, encoding="utf-8") as f:
        text = f.read().replace("payload_radius = 0.178", "payload_radius = 0.25")
    assert "payload_radius = 0.25" in text
    path = tmp_path / "own.toml"
    path.write_text(text, encoding="utf-8")
    out = tmp_path / "map.png"
    argv = ["map", str(path), "--problem", "note-di", "--out", str(out), "--resolution", "5"]
    assert main([*argv, "--json"]) == 0
    fixed = json.loads(capsys.readouterr().out)["fixed"]
    assert fixed["payload_radius"] == {"value": 0.25, "from": "file"}
    assert fixed["payload_offset"]["from"] == "preset"
