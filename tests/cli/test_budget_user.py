"""``hexiso budget`` for a new user with their own isolator (tests/user_case.py).

The user's telescope (a superelement file with 1 % modal damping), wheels, cryocooler,
500 kg bus and isolator (R_P = 250 mm, struts k = 1200 N/m, c = 9.5 N s/m). The budget
must report their isolator first, by its own label and parameters; the note's designs
beside it as references; the hard mount by the telescope and the bus only.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from hexiso.cli import main
from hexiso.core.geometry import Hexapod
from hexiso.io.document import DesignDocument
from hexiso.io.superelement import read_superelement_file
from hexiso.isolator.model import Isolator
from hexiso.optics.budget import jitter_budget
from hexiso.optics.imported import analysis_from_imported
from json_nulls import unexplained_nulls
from user_case import (
    USER_HEXAPOD,
    USER_MODAL_DAMPING,
    USER_STRUTS,
    UserCase,
    write_user_case,
)

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]
NOTE_DI = str(ROOT / "examples" / "note_di.toml")


def _json(capsys, argv: list[str]) -> dict:
    assert main([*argv, "--json"]) == 0, capsys.readouterr().err
    out = json.loads(capsys.readouterr().out)
    assert unexplained_nulls(out) == []
    return out


@pytest.fixture(scope="module")
def case(tmp_path_factory: pytest.TempPathFactory) -> UserCase:
    return write_user_case(tmp_path_factory.mktemp("user"))


@pytest.fixture(scope="module")
def budget(case: UserCase) -> dict:
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(case.argv("budget", "--json")) == 0
    return json.loads(out.getvalue())


def test_your_design_is_reported_first_by_its_label_and_parameters(budget) -> None:
    confs = budget["configurations"]
    assert list(confs) == ["none", "design", "optimal", "cubic", "fsm"]
    mine = confs["design"]
    assert (mine["label"], mine["role"]) == ("your design", "yours")
    p = mine["isolator"]
    assert p["payload_radius_m"] == USER_HEXAPOD["payload_radius"]  # 0.25, the file's
    assert p["base_radius_m"] == USER_HEXAPOD["base_radius"]
    assert p["height_m"] == USER_HEXAPOD["height"]
    assert p["strut_model"] == "spring-damper"
    assert p["stiffness_n_per_m"] == USER_STRUTS["stiffness"]
    assert p["damping_n_s_per_m"] == USER_STRUTS["damping"]  # 9.5 N s/m, not a ratio
    for key in ("optimal", "cubic"):
        assert confs[key]["role"] == "reference" and confs[key]["label"].endswith("(reference)")
    assert confs["fsm"]["fsm_on"] == "design" and confs["fsm"]["label"].startswith("your design")
    none = confs["none"]
    assert none["label"] == "hard-mounted (no isolator)"
    assert none["mounting"]["height_m"] == USER_HEXAPOD["height"]  # the rule: your H
    assert budget["telescope"]["modal_damping"] == USER_MODAL_DAMPING  # the file's 0.01
    # the scenario names the sections that gave the sources: no [psd] in this file
    assert budget["scenario"] == (
        "the sources wheels, cooler of the design file's [disturbance], on the [bus] of the "
        "design file (500 kg, rigid)"
    )
    # the struts' stroke under these sources, per isolated configuration
    assert [k for k in confs if "stroke_m" in confs[k]] == ["design", "optimal", "cubic"]
    stroke = mine["stroke_m"]
    assert len(stroke["rms_m"]) == 6 and len(stroke["worst_tonal_m"]) == 6
    speeds = stroke["tonal"]["wheels"]["worst_speed_rpm"]
    assert all(600.0 <= v <= 2400.0 for v in speeds)  # the file's wheel speed range
    assert "worst_speed_rpm" not in stroke["tonal"]["cooler"]
    assert set(stroke["load_cases_m"]) == {"tx", "ty", "tz", "rx", "ry", "rz"}


def test_the_text_names_your_design_first_with_its_values(case, capsys) -> None:
    assert main(case.argv("budget")) == 0
    text = capsys.readouterr().out
    assert "your design: R_P = 250 mm, R_B = 300 mm" in text
    assert "k = 1200 N/m, c = 9.5 N s/m (as budget.toml gives them)" in " ".join(text.split())
    assert "modal damping 0.01 (the superelement file)" in " ".join(text.split())
    assert "0.005" not in text  # the built-in default modal damping is not what was used
    rows = [x.split("total (RSS)")[0].strip() for x in text.splitlines() if "total (RSS)" in x]
    assert rows == [
        "hard-mounted (no isolator)",
        "your design",
        "note-di optimum for this payload (reference)",
        "note Table 4 cubic (reference)",
        "your design + FSM (5 Hz)",
    ]
    assert "Verdict (your design):" in text
    assert "Strut stroke under these sources" in text


def test_your_struts_reach_the_budget_unchanged(case, budget) -> None:
    """Against a budget built here without hexiso's isolator rule: the user's isolator from
    their numbers, coupled to their telescope file, hard-mounted at their H."""
    imported = read_superelement_file(case.superelement)
    doc = DesignDocument.load(case.budget)
    settings = doc.jitter_settings()
    inputs = doc.budget_inputs(settings)
    hexapod = Hexapod.symmetric(**USER_HEXAPOD)
    iso = Isolator.spring_damper(hexapod, USER_STRUTS["stiffness"], USER_STRUTS["damping"])
    analysis = analysis_from_imported(
        imported, {"design": iso}, settings, hard_mount_height_m=USER_HEXAPOD["height"]
    )
    mine = jitter_budget(analysis, inputs.sources, inputs.bus, inputs.settings)
    got = budget["configurations"]
    # the wheels' lines are solved at their own frequencies: the same to round-off
    for key in ("design", "none"):
        want = mine.sources[key]["wheels"].sweep
        assert want is not None
        tonal = got[key]["tonal"]["wheels"]
        assert tonal["worst_los_arcsec"] == pytest.approx(want.worst_los_arcsec, rel=1e-12)
        assert tonal["worst_speed_rpm"] == want.worst_speed_rpm
    # the hard mount on its own grid: the same to round-off
    assert got["none"]["rms_arcsec"]["total"] == pytest.approx(mine.rms_arcsec("none"), rel=1e-12)
    # the isolated broadband RMS on the grid refined around every isolator's modes (here
    # one isolator, there three): equal to the grid's resolution
    assert got["design"]["rms_arcsec"]["total"] == pytest.approx(
        mine.rms_arcsec("design"), rel=1e-5
    )


def test_the_hard_mount_does_not_move_with_the_isolators(case, budget, tmp_path, capsys) -> None:
    # the same files with another reference (--optimal of another design) ...
    other = _json(capsys, case.argv("budget", "--optimal", NOTE_DI))
    assert other["configurations"]["optimal"]["label"] == f"--optimal {NOTE_DI} (reference)"
    # ... and two files differing only in [struts]
    stiffer = write_user_case(
        case.budget.parent, "stiffer.toml", struts={"stiffness": 2500.0, "damping": 3.0}
    )
    third = _json(capsys, stiffer.argv("budget"))
    assert third["configurations"]["design"]["isolator"]["stiffness_n_per_m"] == 2500.0
    base = budget["configurations"]["none"]
    assert third["configurations"]["design"]["rms_arcsec"]["total"] != pytest.approx(
        budget["configurations"]["design"]["rms_arcsec"]["total"], rel=1e-3
    )  # the isolators differ ...
    for run in (other, third):
        none = run["configurations"]["none"]
        # ... the baseline does not
        assert none["rms_arcsec"]["total"] == pytest.approx(base["rms_arcsec"]["total"], rel=1e-12)
        assert none["worst_los_arcsec"] == pytest.approx(base["worst_los_arcsec"], rel=1e-12)


def test_the_bus_mounting_point_places_the_hard_mount(case, budget, capsys) -> None:
    bus = {"mass": 500.0, "center_of_mass": [0.0, 0.0, -0.6], "inertia": [120.0, 110.0, 90.0]}
    moved = write_user_case(case.budget.parent, "mounted.toml", bus={**bus, "mounting_point": 0.05})
    out = _json(capsys, moved.argv("budget"))
    none = out["configurations"]["none"]
    assert none["mounting"] == {
        "height_m": 0.05,
        "rule": "bus.mounting_point",
        "description": none["mounting"]["description"],
    }
    # the other configurations do not see it
    for key in ("design", "cubic"):
        a, b = out["configurations"][key], budget["configurations"][key]
        assert a["rms_arcsec"]["total"] == pytest.approx(b["rms_arcsec"]["total"], rel=1e-12)
    assert not np.isclose(
        none["rms_arcsec"]["total"], budget["configurations"]["none"]["rms_arcsec"]["total"]
    )


def test_without_a_design_the_adopted_one_is_said_so(case, capsys) -> None:
    plain = write_user_case(case.budget.parent, "plain.toml", hexapod={})
    out = _json(capsys, plain.argv("budget"))
    confs = out["configurations"]
    assert list(confs) == ["none", "optimal", "cubic", "fsm"]
    assert confs["optimal"]["label"] == "adopted design (note-di optimum for this payload)"
    assert confs["optimal"]["role"] == "adopted"
    assert confs["none"]["mounting"]["rule"] == "cubic"


def test_a_mounting_point_out_of_bounds_exits_2(case, capsys) -> None:
    bus = {"mass": 500.0, "center_of_mass": [0.0, 0.0, -0.6], "inertia": [120.0, 110.0, 90.0]}
    bad = write_user_case(case.budget.parent, "bad.toml", bus={**bus, "mounting_point": -1.0})
    assert main(bad.argv("budget")) == 2
    err = capsys.readouterr().err
    assert "bus.mounting_point" in err and "Traceback" not in err


def test_the_share_of_each_source_above_the_models_cutoff_is_stated(tmp_path, capsys) -> None:
    # the user's telescope valid below 260 Hz (above its highest mode, 251.6 Hz), the band
    # to 120 Hz (at most half the cut-off), the cryocooler's 7th harmonic at 315 Hz above
    # the cut-off: its share is that line's variance over the cooler's, from the lines'
    # phasors (|U|^2 / 2 per component), not from the budget's band integrals
    from dataclasses import replace

    from hexiso.io.document import DesignDocument
    from hexiso.io.superelement import write_superelement_file
    from superelement_models import bench_reduced_model

    model = bench_reduced_model(modal_damping=np.full(12, USER_MODAL_DAMPING))
    se = write_superelement_file(tmp_path / "telescope.h5", replace(model, cutoff_hz=260.0))
    case = write_user_case(tmp_path)
    text = case.budget.read_text().replace("[jitter]\n", "[jitter]\nfmax_hz = 120.0\n", 1)
    text = text.replace("harmonics = [1, 2]", "harmonics = [1, 2, 7]")
    text = text.replace("axial_n = [0.08, 0.02]", "axial_n = [0.08, 0.02, 0.04]")
    text = text.replace("lateral_n = [0.01, 0.005]", "lateral_n = [0.01, 0.005, 0.002]")
    case.budget.write_text(text)
    doc = _json(capsys, ["budget", str(case.budget), "--superelement", str(se)])
    assert doc["cutoff_hz"] == 260.0
    d = DesignDocument.load(case.budget)
    cooler = d.budget_inputs(d.jitter_settings()).sources
    (src,) = [s for s in cooler if s.name == "cooler"]
    lines = src.lines(None)
    from scipy.integrate import quad

    from hexiso.disturbance import line_shape

    var = (0.5 * np.abs(np.asarray(lines.phasors)) ** 2).sum(axis=1)  # per line
    # each line's share above the cut-off: its unit-area shape integrated numerically
    tail = [
        quad(lambda x, fl=fl: float(line_shape([x], fl, 0.01)[0]), 260.0, np.inf, limit=200)[0]
        for fl in lines.frequencies_hz
    ]
    expected = float(np.dot(var, tail) / var.sum())
    assert 0.05 < expected < 0.5
    share = doc["above_cutoff_variance_share"]
    assert share["cooler"] == pytest.approx(expected, rel=1e-6)
    assert set(share) == {s.name for s in cooler}
    assert main(["budget", str(case.budget), "--superelement", str(se)]) == 0
    out = capsys.readouterr().out
    assert "of the variance of cooler lies above the telescope model's modal cut-off 260 Hz" in out
