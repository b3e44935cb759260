"""``hexiso jitter``: the RMS line of sight against the requirement, the PSD, the files."""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import pytest

from hexiso.cli import main
from hexiso.optics.jitter import DEFAULT_REQUIREMENT_ARCSEC
from hexiso.optics.requirement import requirement_verdict

ROOT = Path(__file__).resolve().parents[2]
#: A coarse telescope and few frequencies: the output, not the numbers, is under test.
FAST = ["--mesh-size", "250", "--points", "100", "--optimal", str(ROOT / "examples/note_di.toml")]

#: The keys of the JSON before the RMS jitter was always computed (they stay).
KEYS = {
    "sensitivity",
    "isolator_modes_hz",
    "telescope_modes_hz",
    "settings",
    "seconds",
    "frequencies_hz",
}


def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()  # not terminals
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def default_psd_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str, str]:
    """``hexiso jitter --out DIR`` without a FILE: the illustrative default PSD."""
    out = tmp_path_factory.mktemp("jitter") / "out"
    code, stdout, stderr = _run(["jitter", *FAST, "--out", str(out)])
    assert code == 0, stderr
    return out, stdout, stderr


@pytest.fixture(scope="module")
def file_psd_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict, str]:
    """``hexiso jitter FILE --json`` with a [psd] section and a 0.01 arcsec requirement."""
    d = tmp_path_factory.mktemp("jitter-file")
    f = d / "jitter.toml"
    f.write_text(
        "[jitter]\nrequirement_arcsec = 0.01\n"
        "[psd]\nfrequencies_hz = [0.1, 1000.0]\n"
        "x = [1e-8, 1e-8]\ny = [1e-8, 1e-8]\nz = [1e-8, 1e-8]\n"
        "rx = [0.0, 0.0]\nry = [0.0, 0.0]\nrz = [0.0, 0.0]\n"
    )
    code, stdout, stderr = _run(["jitter", str(f), *FAST, "--json"])
    assert code == 0, stderr
    return f, json.loads(stdout), stderr


def test_out_prints_the_rms_and_verdict_of_every_configuration(default_psd_run) -> None:
    out, stdout, _ = default_psd_run
    result = json.loads((out / "jitter.json").read_text())
    rms = result["random"]["rms_arcsec"]
    assert set(rms) == {"none", "optimal", "cubic", "fsm"}
    # each row by the configuration's label (services.isolators: no design in the file, so
    # --optimal's design is the adopted one, note Table 4 a reference)
    names = {k: v["label"] for k, v in result["configurations"].items()}
    assert names["none"] == "hard-mounted (no isolator)"
    assert names["optimal"] == f"--optimal {ROOT / 'examples/note_di.toml'}"
    assert names["cubic"] == "note Table 4 cubic (reference)"
    assert names["fsm"] == names["optimal"] + " + FSM (5 Hz)"
    assert [result["configurations"][k]["role"] for k in names] == [
        "baseline",
        "adopted",
        "reference",
        "adopted",
    ]
    assert f"requirement ({DEFAULT_REQUIREMENT_ARCSEC:g} arcsec RMS)" in stdout
    for key, value in rms.items():
        verdict = requirement_verdict(value, DEFAULT_REQUIREMENT_ARCSEC)
        assert result["random"]["verdict"][key] == verdict
        row = [x for x in stdout.splitlines() if x.strip().startswith(names[key] + " ")]
        row = [x for x in row if not (key == "optimal" and "FSM" in x)]
        assert len(row) == 1 and f"{value:.4g}" in row[0] and row[0].endswith(verdict), row
    # the verdict agrees with the requirement check of the analysis
    for key, meets in result["random"]["meets_requirement"].items():
        assert result["random"]["verdict"][key].startswith("meets" if meets else "fails")


def test_out_states_the_default_psd_and_names_the_files(default_psd_run) -> None:
    out, stdout, stderr = default_psd_run
    text = " ".join(stdout.split())  # the PSD sentence is wrapped
    assert "PSD: the illustrative default (no [psd] section)" in text
    assert "from 5 to 1000 Hz" in text and "nothing below 5 Hz" in text
    assert "1 mg RMS per translation" in text  # 1 mg: default_base_psd (docs/jitter.md)
    for name in ("los_panels.png", "jitter.json"):
        assert f"wrote {out / name}" in stderr
    result = json.loads((out / "jitter.json").read_text())
    assert result["psd"]["source"] == "default"
    assert set(result) >= KEYS
    # the built-in telescope and the modal damping used: [jitter]'s default 0.005
    # (docs/jitter.md, "The model")
    tel = result["telescope"]
    assert tel["source"] == "built-in" and tel["modal_damping"] == 0.005
    assert f"built-in Cassegrain (variant {tel['variant']!r})" in text
    assert "modal damping 0.005 ([jitter] modal_damping)" in text
    assert result["hard_mount"]["rule"] == "cubic"  # no design, no [bus] in the file


def test_progress_is_stage_lines_without_iterations(default_psd_run) -> None:
    _, _, stderr = default_psd_run
    assert "\r" not in stderr and "Lanczos" not in stderr
    stage = [x for x in stderr.splitlines() if not x.startswith("wrote ")]
    assert stage and all(re.match(r"^  \[ *\d+\.\d s\] ", x) for x in stage)
    assert any(x.endswith("] Craig-Bampton reduction") for x in stage)


def test_json_with_a_psd_file(file_psd_run) -> None:
    f, result, stderr = file_psd_run
    assert stderr == ""  # --json: no progress
    assert set(result) >= KEYS
    assert result["psd"]["source"] == "file" and str(f) in result["psd"]["description"]
    rnd = result["random"]
    assert rnd["requirement_arcsec"] == 0.01
    for key, value in rnd["rms_arcsec"].items():
        assert rnd["verdict"][key] == requirement_verdict(value, 0.01)
    # no rotation in this PSD, translations white from 0.1 Hz: more RMS than nothing
    assert all(v > 0 for v in rnd["rms_arcsec"].values())


def test_imported_telescope_gives_the_built_in_line_of_sight(
    tmp_path: Path, telescope_model, telescope_superelement
) -> None:
    """``hexiso jitter --superelement FILE.h5`` of the exported built-in telescope gives
    the line of sight of the built-in path on the same isolators (round trip)."""
    from dataclasses import replace

    import numpy as np

    from hexiso.io.config import load_design
    from hexiso.io.superelement import export_telescope
    from hexiso.isolator.note import note_design
    from hexiso.optics.jitter import JitterSettings, analysis_from_telescope

    path = tmp_path / "telescope.h5"
    export_telescope(telescope_model, telescope_superelement, telescope_model.design, path)
    optimal = ROOT / "examples/note_di.toml"
    argv = ["jitter", "--superelement", str(path), "--points", "100", "--optimal", str(optimal)]
    code, stdout, stderr = _run([*argv, "--json"])
    assert code == 0, stderr
    got = json.loads(stdout)
    assert got["telescope_source"] == str(path)
    s = replace(JitterSettings(), points=100)
    iso = {
        "optimal": load_design(optimal).isolator(s.strut_damping_ratio, "optimal"),
        "cubic": note_design("cubic").isolator(s.strut_damping_ratio, "cubic"),
    }
    # no [hexapod] in the file, no [bus] mounting_point: the hard mount at note Table 4's H
    h = note_design("cubic").hexapod.height
    ref = analysis_from_telescope(
        telescope_model.design, telescope_superelement, iso, s, hard_mount_height_m=h
    )
    los = ref.run(np.asarray(got["frequencies_hz"]))
    for case, confs in got["los_arcsec"].items():
        for conf, values in confs.items():
            want = los.los_arcsec(case, conf)
            assert np.allclose(values, want, rtol=1e-9, atol=1e-12 * want.max()), (case, conf)
    for conf in ("optimal", "cubic"):
        assert np.allclose(got["coupled_modes_hz"][conf], ref.isolator_modes_hz(conf), rtol=1e-9)
    code, _, stderr = _run([*argv, "--mesh-size", "100"])
    assert code == 2 and "--mesh-size" in stderr
