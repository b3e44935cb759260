"""The verdict: the adopted design is optimised for the payload it carries, and the report
opens with the RMS line of sight against the requirement."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hexiso.core.payload import RigidPayload
from hexiso.core.struts import SpringDamper
from hexiso.design import optimize
from hexiso.optics.requirement import requirement_verdict
from hexiso.reference import REFERENCE_PAYLOAD
from hexiso.response import rigid_model, transmissibility
from hexiso.services.design import note_problem


def _results(report: Path) -> dict:
    return json.loads((report / "results.json").read_text())


def test_adopted_design_is_decoupled_for_the_mounted_telescope(cli_report: Path) -> None:
    res = _results(cli_report)
    a = res["adopted_design"]
    assert a["payload"] == "telescope model"
    assert abs(a["h_minus_h_star_m"]) < 1e-6  # h = h*, docs/theory.md section 4
    mp = res["steps"]["telescope"]["numbers"]
    # the model's mass properties on the 10-significant-digit grid of designable_payload
    assert a["design"]["payload"]["mass"] == pytest.approx(mp["mass"], rel=1e-9)
    assert a["design"]["payload"]["center_of_mass"][2] == pytest.approx(
        mp["com_height_above_interface"], rel=1e-9
    )


def test_low_frequency_line_of_sight_follows_the_hard_mounted_one(cli_report: Path) -> None:
    """Below the isolator modes a decoupled isolator adds no static tilt: the tx line of
    sight at 0.1-0.5 Hz is within a factor 2 of the hard-mounted telescope's."""
    low = _results(cli_report)["adopted_design"]["los_tx_low_arcsec"]
    assert 0.5 <= low["optimal"] / low["none"] <= 2.0
    assert low["cubic"] > 100 * low["none"]  # the cubic isolator rocks the telescope


def test_verdict_opens_the_report(cli_report: Path) -> None:
    md = (cli_report / "report.md").read_text()
    sections = [ln for ln in md.splitlines() if ln.startswith("## ")]
    assert sections[0] == "## Verdict"
    head = md[: md.index(sections[1])]
    assert "Table: Verdict" in head and "0.007 arcsec" in head
    assert "jitter budget's worst case" in head  # where the RMS comes from
    res = _results(cli_report)
    v = res["verdict"]
    assert set(v["rms_arcsec"]) == {"none", "optimal", "cubic", "fsm", "budget_optimal"}
    for conf, rms in v["rms_arcsec"].items():
        assert v["verdict"][conf] == requirement_verdict(rms, v["requirement_arcsec"])
        assert v["verdict"][conf] in head
    # the verdict is the budget's worst case (docs/jitter.md)
    for conf, rms in v["rms_arcsec"].items():
        assert rms == v["budget"][conf]["worst_los_arcsec"]
    assert "Ithaco E-wheels" in v["disturbance"]
    stroke = res["adopted_design"]["stroke_m"]
    assert set(stroke) == {"tx", "ty", "tz", "rx", "ry", "rz"} and stroke["tx"] > 0


def test_design_for_the_reference_payload_tilts_the_real_one() -> None:
    """The note-di optimum of the reference payload, carrying a payload whose CoM is
    0.37 mm higher, tilts under a lateral base acceleration below its modes; the optimum
    for that payload does not (h = h*: x and ry decouple, docs/theory.md section 4)."""
    ref = RigidPayload(
        REFERENCE_PAYLOAD["mass"], REFERENCE_PAYLOAD["center_of_mass"], REFERENCE_PAYLOAD["inertia"]
    )
    real = ref.shifted(0.00037)  # the CoM 0.37 mm higher, as on the 45 mm mesh
    tilt = {}
    for name, designed_for in (("reference", ref), ("real", real)):
        r = optimize(note_problem("note-di", designed_for))
        model = rigid_model(r.hexapod, real, SpringDamper(r.stiffness, 1.0))
        f = np.array([0.1, 0.3])
        T = transmissibility(model, f).values  # twist of O_P per base twist
        tilt[name] = np.abs(T[:, 4, 0]) / (2 * np.pi * f) ** 2  # ry per base x accel, rad/(m/s^2)
    assert np.all(tilt["real"] < 1e-3 * tilt["reference"])


def test_fig5_statements_sit_beside_the_study_numbers(cli_report: Path) -> None:
    """The note's eight Fig. 5 statements are in the report, each with this study's
    numbers and a verdict that matches the study's own checks."""
    jit = _results(cli_report)["steps"]["jitter"]
    rows = jit["tables"]["fig5-statements"]["rows"]
    assert len(rows) == 8
    assert {r[2] for r in rows} <= {"yes", "partly", "no", "the mechanism"}
    checks = {c["name"]: c["passed"] for c in jit["checks"]}
    sym = next(v for k, v in checks.items() if k.startswith("tx and ty curves agree"))
    axial = next(v for k, v in checks.items() if k.startswith("z and rz load cases"))
    assert (rows[2][2] == "yes") == sym
    assert (rows[7][2] == "yes") == axial
    # every statement that does not fully agree gives its reason
    assert all(r[3] for r in rows if r[2] != "yes")
    md = (cli_report / "report.md").read_text()
    assert "Table: The note's statements on its Fig. 5" in md


def test_the_adopted_design_does_not_follow_round_off() -> None:
    # note-di has flat directions: the member it returns moved with 1e-16 changes of the
    # payload; on the 10-digit grid of designable_payload it does not
    from hexiso.core.payload import RigidPayload
    from hexiso.design import optimize
    from hexiso.services.design import designable_payload, note_problem

    body = RigidPayload(
        14.2273757803, [3e-17, -1e-17, 0.0359878973], [0.1970106766, 0.1970106766, 0.2031622504]
    )
    nudged = RigidPayload(
        body.mass * (1 + 2**-52), body.center_of_mass * (1 - 2**-52), body.inertia * (1 + 2**-52)
    )
    a = optimize(note_problem("note-di", designable_payload(body))).design
    b = optimize(note_problem("note-di", designable_payload(nudged))).design
    assert a == b
