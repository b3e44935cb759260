"""The study: inputs and settings, the step machinery, the note's numbers, the CLI's bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from hexiso.cli import main
from hexiso.errors import ConfigError, InputError
from hexiso.study import (
    NOTE_TABLE5_HZ,
    Check,
    Step,
    StepResult,
    StudyContext,
    Table,
    default_steps,
    load_inputs,
    run_study,
)

# Note Table 4 with the reference payload, as a design file.
CUBIC = (Path(__file__).resolve().parents[2] / "examples" / "cubic_hexapod.toml").read_text()


def _no_telescope() -> tuple[Step, ...]:
    return tuple(s for s in default_steps() if s.name != "telescope")


@pytest.fixture(scope="module")
def note_study():
    """The note's study without the telescope step (fast), quick settings."""
    return run_study(load_inputs(None, quick=True), _no_telescope())


def test_builtin_inputs_are_the_note_setup() -> None:
    inputs = load_inputs(None)
    assert inputs.is_note_setup
    assert inputs.path is None
    assert inputs.settings.frequency_points == 1000 and not inputs.settings.quick
    quick = load_inputs(None, quick=True).settings
    assert quick.quick and quick.frequency_points < 1000
    assert quick.telescope_mesh_size_mm is not None  # the coarse CI mesh
    assert load_inputs(None, mesh_size_mm=55.0).settings.telescope_mesh_size_mm == 55.0


def test_study_section_is_read_and_checked(tmp_path: Path) -> None:
    f = tmp_path / "d.toml"
    f.write_text(CUBIC + "\n[study]\nfrequency_points = 50\ntelescope = false\n")
    inputs = load_inputs(f)
    assert inputs.settings.frequency_points == 50
    assert inputs.telescope_design is None
    assert inputs.is_note_setup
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


def test_cubic_step_reproduces_note_table5(note_study) -> None:
    rec = note_study.record("cubic")
    n = rec.result.numbers
    assert np.allclose(n["frequencies_hz"], NOTE_TABLE5_HZ, atol=0.005)  # note Table 5
    # Note Table 5 mode shapes: about 0.13 m/rad in the first pair, 0.12 in the second.
    c = n["coupling_m_per_rad"]
    assert c[0] == pytest.approx(0.13, abs=0.005) and c[3] == pytest.approx(0.12, abs=0.005)
    assert all(ch.passed for ch in rec.result.checks)
    table = next(t for t in rec.result.tables if t.key == "cubic-modes")
    assert table.source == "note Table 5"


def test_optimisation_step_numbers(note_study) -> None:
    n = note_study.record("optimisation").result.numbers
    # docs/optimization.md: note-di kappa 2.0844 for the reference payload; bound 1.4037.
    assert n["optima"]["note-di"]["kappa"] == pytest.approx(2.0844, abs=1e-4)
    assert n["optima"]["note-ldi"]["kappa"] == pytest.approx(2.0149, abs=1e-4)
    assert n["kappa_bound"] == pytest.approx(1.4037, abs=1e-4)
    # The note's Table 2 does not follow from its Table 1 designs (equations.md section 6).
    assert min(n["table2_vs_table1_max_difference_hz"].values()) > 0.5
    assert set(n["maps"]) == {"note-ldi", "note-di"}
    keys = {f.key for f in note_study.record("optimisation").result.figures}
    assert {"spectra", "map-note-ldi", "map-note-di"} <= keys


def test_transmissibility_and_summary(note_study) -> None:
    n = note_study.record("transmissibility").result.numbers
    assert set(n["summaries"]) == {"adopted", "cubic"}
    f = np.asarray(n["frequencies_hz"])
    assert f.size == note_study.inputs.settings.frequency_points
    # The adopted design isolates x better than the cubic one above its modes.
    bands = n["adopted_lower_than_cubic_hz"]["x"]
    assert any(lo < 10.0 and hi >= 999.0 for lo, hi in bands)
    s = note_study.record("summary").result
    assert any("narrower" in t for t in s.text)
    assert s.tables and s.tables[0].key == "summary"


def test_jitter_is_an_extension_point(note_study) -> None:
    rec = note_study.record("jitter")
    assert rec.result.status == "skipped" and rec.result.text


def test_timings_cover_every_step(note_study) -> None:
    rows = note_study.timing_rows()
    assert {r[0] for r in rows} == {rec.step.name for rec in note_study.records}
    assert all(t >= 0 for _, _, t in rows)
    d = note_study.as_dict()
    json.dumps(d)  # JSON-ready
    assert d["total_seconds"] == pytest.approx(note_study.seconds)
    assert any(t["stage"] == "note-di search" for t in d["timings"])


def test_custom_step_api_and_progress(capsys: pytest.CaptureFixture[str]) -> None:
    seen: list[tuple[str, str]] = []

    def mine(ctx: StudyContext) -> StepResult:
        rep = ctx.shared["cubic_report"]  # left by the cubic step
        ctx.say("working")
        with ctx.timer("inner"):
            f1 = float(rep.modes.frequencies_hz[0])
        return StepResult(
            numbers={"f1": f1},
            tables=(Table("mine", "My table", ("a",), ((1,),), "Hz"),),
            checks=(Check("f1 near 1 Hz", math.isclose(f1, 1.0, abs_tol=0.01)),),
            highlights=("mine done",),
        )

    steps = [s for s in default_steps() if s.name in ("cubic", "summary")]
    steps.insert(1, Step("mine", "My step", mine))
    inputs = load_inputs(None, quick=True)
    study = run_study(inputs, steps, progress=lambda s, m: seen.append((s, m)))
    assert ("mine", "working") in seen
    rec = study.record("mine")
    assert rec.result.numbers["f1"] == pytest.approx(1.0, abs=0.01)
    assert rec.result.timings["inner"] >= 0
    assert "mine done" in study.record("summary").result.numbers["highlights"]
    # Used as a library without a callback: nothing is printed.
    capsys.readouterr()
    run_study(inputs, [s for s in default_steps() if s.name == "cubic"])
    assert capsys.readouterr() == ("", "")
    with pytest.raises(InputError, match="unique"):
        run_study(inputs, [steps[0], steps[0]])


def test_custom_payload_is_not_compared_with_table5(tmp_path: Path) -> None:
    f = tmp_path / "mine.toml"
    f.write_text(CUBIC.replace("mass = 14.233", "mass = 20.0") + "\n[study]\ntelescope = false\n")
    inputs = load_inputs(f, quick=True)
    assert not inputs.is_note_setup
    study = run_study(inputs, [s for s in default_steps() if s.name == "cubic"])
    res = study.record("cubic").result
    assert res.numbers["note_table5_hz"] is None
    assert not any("Table 5" in c.name for c in res.checks)
