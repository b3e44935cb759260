"""The study: inputs and settings, the step machinery, the note's numbers, the CLI's bad input."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hexiso.cli import main
from hexiso.errors import ConfigError, HexisoError, InputError
from hexiso.report import present_study
from hexiso.study import (
    NOTE_TABLE5_HZ,
    Step,
    default_steps,
    load_inputs,
    run_study,
)

# Note Table 4 with the reference payload, as a design file.
CUBIC = (Path(__file__).resolve().parents[2] / "examples" / "cubic_hexapod.toml").read_text()


def _no_telescope() -> tuple[Step, ...]:
    """The default steps without the telescope, the line of sight (which needs it) and the
    budget (which needs the line of sight)."""
    return tuple(s for s in default_steps() if s.name not in ("telescope", "jitter", "budget"))


@pytest.fixture(scope="module")
def note_study():
    """The note's study without the telescope step (fast), quick settings."""
    return run_study(load_inputs(None, quick=True), _no_telescope())


@pytest.fixture(scope="module")
def note_report(note_study):
    """The presentations of ``note_study``."""
    return present_study(note_study)


def _numbers(report, name: str):
    return report.step(name).presentation.numbers


def test_builtin_inputs_are_the_note_setup() -> None:
    inputs = load_inputs(None)
    assert inputs.is_note_setup
    assert inputs.path is None
    assert inputs.settings.frequency_points == 1000 and not inputs.settings.quick
    quick = load_inputs(None, quick=True).settings
    assert quick.quick and quick.frequency_points < 1000
    assert quick.telescope_mesh_size_mm is not None  # the coarse CI mesh
    assert quick.vector_figures is False and inputs.settings.vector_figures is True
    assert load_inputs(None, mesh_size_mm=55.0).settings.telescope_mesh_size_mm == 55.0


def test_study_section_is_read_and_checked(tmp_path: Path) -> None:
    f = tmp_path / "d.toml"
    f.write_text(CUBIC + "\n[study]\nfrequency_points = 50\ntelescope = false\n")
    inputs = load_inputs(f)
    assert inputs.settings.frequency_points == 50
    assert inputs.telescope_design is None
    assert inputs.is_note_setup
    f.write_text(CUBIC + "\n[study]\nquick = true\nvector_figures = true\n")
    assert load_inputs(f).settings.vector_figures is True  # the file wins over quick
    f.write_text(CUBIC + '\n[study]\nvector_figures = "yes"\n')
    with pytest.raises(ConfigError, match=r"study\.vector_figures"):
        load_inputs(f)
    f.write_text(CUBIC + "\n[study]\nbogus = 1\n")
    with pytest.raises(ConfigError, match=r"study\.bogus"):
        load_inputs(f)
    f.write_text(CUBIC + '\n[study]\nstrut_damping_ratio = "a lot"\n')
    with pytest.raises(ConfigError, match=r"study\.strut_damping_ratio"):
        load_inputs(f)
    f.write_text(CUBIC + "\n[study]\nfmin_hz = 10.0\nfmax_hz = 1.0\n")
    with pytest.raises(ConfigError, match=r"study\.fmax_hz"):
        load_inputs(f)
    with pytest.raises(InputError, match="--mesh-size"):
        load_inputs(None, mesh_size_mm=-1.0)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        (CUBIC.replace("mass = 14.233", "mass = -1.0"), "payload.mass"),
        (CUBIC + "\n[study]\nmap_resolution = 1\n", "study.map_resolution"),
        (CUBIC + "\n[telescope]\nno_such_key_mm = 3\n", "telescope.no_such_key_mm"),
        (CUBIC + "\n[jitter]\nfsm_bandwidth_hz = 5.0\npoints = 1\n", "jitter.points"),
        ("not toml [", "valid TOML"),
    ],
)
def test_cli_bad_file_exit_2_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, needle: str
) -> None:
    f = tmp_path / "bad.toml"
    f.write_text(text)
    out = tmp_path / "report"
    assert main(["study", str(f), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err
    assert not out.exists()


def test_cli_missing_file_and_bad_mesh(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "r"
    assert main(["study", str(tmp_path / "nope.toml"), "--out", str(out)]) == 2
    assert "not found" in capsys.readouterr().err
    assert main(["study", "--mesh-size", "0", "--out", str(out)]) == 2
    assert "--mesh-size" in capsys.readouterr().err
    assert not out.exists()


def test_cubic_step_is_consistent_with_note_table5(note_study, note_report) -> None:
    """The reference payload is derived from note Table 5 (its inertia from the Table 5
    frequencies), so matching Table 5 is a consistency check of the step and its
    presenter, not an independent reproduction of the note."""
    res = note_study.result("cubic")
    assert np.allclose(res.frequencies_hz, NOTE_TABLE5_HZ, atol=0.005)  # note Table 5
    p = note_report.step("cubic").presentation
    n = p.numbers
    assert n["frequencies_hz"] == res.frequencies_hz.tolist()
    # Note Table 5 mode shapes: about 0.13 m/rad in the first pair, 0.12 in the second.
    c = n["coupling_m_per_rad"]
    assert c[0] == pytest.approx(0.13, abs=0.005) and c[3] == pytest.approx(0.12, abs=0.005)
    assert all(ch.passed for ch in p.checks)
    table = next(t for t in p.tables if t.key == "cubic-modes")
    assert table.source == "note Table 5"


def test_optimisation_step_numbers(note_study, note_report) -> None:
    n = _numbers(note_report, "optimisation")
    # docs/optimization.md: note-di kappa 2.0844 for the reference payload; bound 1.4037.
    assert n["optima"]["note-di"]["kappa"] == pytest.approx(2.0844, abs=1e-4)
    assert n["optima"]["note-ldi"]["kappa"] == pytest.approx(2.0149, abs=1e-4)
    assert n["kappa_bound"] == pytest.approx(1.4037, abs=1e-4)
    # The note's Table 2 does not follow from its Table 1 designs (docs/theory.md).
    assert min(n["table2_vs_table1_max_difference_hz"].values()) > 0.5
    assert set(n["maps"]) == {"note-ldi", "note-di"}
    keys = {f.key for f in note_report.step("optimisation").presentation.figures}
    assert {"spectra", "map-note-ldi", "map-note-di"} <= keys
    res = note_study.result("optimisation")
    assert res.adopted.kappa == n["optima"]["note-di"]["kappa"]
    assert np.array_equal(res.adopted_design.stiffness, np.full(6, res.adopted.stiffness))


def test_transmissibility_and_summary(note_study, note_report) -> None:
    n = _numbers(note_report, "transmissibility")
    assert set(n["summaries"]) == {"adopted", "cubic"}
    f = np.asarray(n["frequencies_hz"])
    assert f.size == note_study.inputs.settings.frequency_points
    # The adopted design isolates x better than the cubic one above its modes.
    bands = n["adopted_lower_than_cubic_hz"]["x"]
    assert any(lo < 10.0 and hi >= 999.0 for lo, hi in bands)
    s = note_report.step("summary").presentation
    assert any("narrower" in t for t in s.text)
    assert s.tables and s.tables[0].key == "summary"


def test_jitter_without_telescope_is_skipped(tmp_path: Path) -> None:
    """With the telescope off, the telescope step (added for jitter) and jitter skip."""
    f = tmp_path / "d.toml"
    f.write_text(CUBIC + "\n[study]\ntelescope = false\n")
    jitter = [s for s in default_steps() if s.name == "jitter"]
    study = run_study(load_inputs(f, quick=True), jitter)
    assert [r.step.name for r in study.records] == ["telescope", "jitter"]
    assert all(r.skipped for r in study.records)
    assert "needs the telescope step" in study.result("jitter").reason
    p = present_study(study).step("jitter").presentation
    assert p.status == "skipped" and p.text


def test_timings_cover_every_step(note_study) -> None:
    rows = note_study.timing_rows()
    assert {r[0] for r in rows} == {rec.step.name for rec in note_study.records}
    for rec in note_study.records:
        # Sub-stages are inside their step: their sum never exceeds the step's time.
        assert 0.0 <= sum(rec.timings.values()) <= rec.seconds
    # Steps that build a model or solve something take real time, as do their stages.
    for name in ("cubic", "optimisation", "transmissibility"):
        rec = note_study.record(name)
        assert rec.seconds > 0 and rec.timings and all(t > 0 for t in rec.timings.values())
    assert note_study.seconds >= sum(rec.seconds for rec in note_study.records)
    d = present_study(note_study).as_dict()
    json.dumps(d)  # JSON-ready
    assert d["total_seconds"] == pytest.approx(note_study.seconds)
    assert any(t["stage"] == "note-di search" and t["seconds"] > 0 for t in d["timings"])


def test_missing_dependency_names_the_step() -> None:
    def mine(ctx, nothing):
        raise AssertionError("not run")

    with pytest.raises(HexisoError, match=r"'nothing' \(step 'mine' needs it\)"):
        run_study(load_inputs(None, quick=True), [Step("mine", "Mine", mine, needs=("nothing",))])


def test_subset_of_steps_adds_the_required_ones(note_study) -> None:
    """A step's required dependencies are added and run first; optional ones are not."""
    steps = [s for s in default_steps() if s.name in ("summary", "cubic")]
    study = run_study(note_study.inputs, steps)
    assert [r.step.name for r in study.records] == ["cubic", "summary"]
    res = study.result("summary")
    assert res.designs is None and res.transmissibility is None
    # transmissibility without the optimisation step: only the baseline (its fallback).
    tr = [s for s in default_steps() if s.name == "transmissibility"]
    res = run_study(note_study.inputs, tr).result("transmissibility")
    assert set(res.responses) == {"cubic"} and res.lower_hz == {}


def test_custom_payload_is_not_compared_with_table5(tmp_path: Path) -> None:
    f = tmp_path / "mine.toml"
    f.write_text(CUBIC.replace("mass = 14.233", "mass = 20.0") + "\n[study]\ntelescope = false\n")
    inputs = load_inputs(f, quick=True)
    assert not inputs.is_note_setup
    study = run_study(inputs, [s for s in default_steps() if s.name == "cubic"])
    assert not study.result("cubic").note_setup
    p = present_study(study).step("cubic").presentation
    assert "note_table5_hz" not in p.numbers
    assert "note_table5_coupling_m_per_rad" not in p.numbers
    assert not any("Table 5" in c.name for c in p.checks)
