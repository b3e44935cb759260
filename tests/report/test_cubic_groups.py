"""The report's table of a user's design groups repeated modes (one row per group, its
basis-free dominant DOFs and coupling); the note's own design keeps the note's rows."""

from __future__ import annotations

from hexiso.io.config import load_design
from hexiso.isolator.analysis import coupling_ratios, modes_report
from hexiso.report.presenters.cubic import _frequency_table
from hexiso.study.steps.cubic import CubicResult

CUBIC = "examples/cubic_hexapod.toml"


def _result(note: bool) -> CubicResult:
    design = load_design(CUBIC)
    rep = modes_report(design.system())
    return CubicResult(design, rep, note, True, coupling_ratios(rep.modes.shapes_eq15), not note)


def test_a_users_design_shows_each_repeated_pair_as_one_row() -> None:
    # the cubic example's modes: pairs at 1.0000 and 2.3400 Hz, singles at 1.59 and 2.90 Hz
    # (hexiso modes examples/cubic_hexapod.toml); their groups from Modes.repeated()
    r = _result(note=False)
    groups = r.report.modes.repeated()
    assert [g.modes for g in groups] == [(0, 1), (3, 4)]
    table = _frequency_table(r, "your design")
    assert [row[0] for row in table.rows] == ["1-2", 3, "4-5", 6]
    first = table.rows[0]
    assert first[1] == f"{groups[0].frequency_hz:.4f}" == "1.0000"
    assert first[5] == ", ".join(groups[0].dominant)
    assert first[6] == f"group: {groups[0].coupling:.3f} of its energy outside these DOFs"
    assert "2 modes at 1.0000 Hz; 2 modes at 2.3400 Hz" in table.note


def test_the_notes_design_keeps_one_row_per_mode() -> None:
    table = _frequency_table(_result(note=True), "note Table 4")
    assert [row[0] for row in table.rows] == [1, 2, 3, 4, 5, 6]
    assert "Repeated modes" not in table.note
