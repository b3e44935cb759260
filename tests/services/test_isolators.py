"""services.isolators: which isolators an analysis evaluates, in which order, as what.

The new user's files (tests/user_case.py) give their own isolator: it comes first, with
the struts exactly as the file gives them (k = 1200 N/m, c = 9.5 N s/m, the values of
user_case.USER_STRUTS), labelled as theirs; the note's designs beside it are references.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hexiso.core.payload import RigidPayload
from hexiso.core.struts import DStrut, SpringDamper
from hexiso.errors import ConfigError
from hexiso.io.config import load_design
from hexiso.io.document import DesignDocument
from hexiso.isolator.note import note_design
from hexiso.optics.jitter import JitterSettings
from hexiso.reference import NOTE_TABLE4
from hexiso.services.isolators import evaluated_isolators, hard_mount, parameters_text
from json_nulls import unexplained_nulls
from user_case import USER_HEXAPOD, USER_STRUTS, budget_text, write_user_case

#: The bench's mass properties (tests/superelement_models.py: 8 + 2.5 + 0.4 kg), about
#: what the isolator carries; the exact values do not matter to these tests.
PAYLOAD = RigidPayload(10.9, [0.0, 0.0, 0.15], [0.37, 0.35, 0.39])
SETTINGS = JitterSettings(strut_damping_ratio=0.05)
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _doc(tmp_path: Path, **kwargs: object) -> DesignDocument:
    return DesignDocument.load(write_user_case(tmp_path, **kwargs).budget)


@pytest.fixture(scope="module")
def user(tmp_path_factory: pytest.TempPathFactory) -> dict:
    doc = DesignDocument.load(write_user_case(tmp_path_factory.mktemp("user")).budget)
    # --optimal given (a file of the examples): no note-di search needed
    return evaluated_isolators(
        doc, PAYLOAD, SETTINGS, optimal=load_design(EXAMPLES / "note_di.toml")
    )


def test_your_design_comes_first_then_the_references(user) -> None:
    assert list(user) == ["design", "optimal", "cubic"]
    assert [e.role for e in user.values()] == ["yours", "reference", "reference"]
    assert user["design"].label == "your design"
    assert user["cubic"].label == "note Table 4 cubic (reference)"
    assert user["optimal"].label.startswith("--optimal ") and user["optimal"].label.endswith(
        "note_di.toml (reference)"
    )


def test_your_struts_reach_the_isolator_unchanged(user) -> None:
    struts = user["design"].isolator.struts
    assert isinstance(struts, SpringDamper)
    np.testing.assert_array_equal(struts.k, np.full(6, USER_STRUTS["stiffness"]))
    np.testing.assert_array_equal(struts.c, np.full(6, USER_STRUTS["damping"]))
    assert user["design"].design.struts is struts
    assert user["design"].design.payload is PAYLOAD  # it carries the telescope
    p = user["design"].isolator.hexapod.parameters
    assert p is not None and p.as_dict() == USER_HEXAPOD


def test_undamped_struts_of_your_design_are_damped_by_the_rule_and_say_so(tmp_path) -> None:
    # c = 0 would leave every isolator mode undamped (an unbounded RMS under a broadband
    # source): the file's undamped spring-damper struts get the [jitter] ratio on the
    # lowest mode of the carried payload, c = 2 zeta k / omega_1 (docs/theory.md,
    # section 3), and the outputs say the file gave none
    from hexiso.isolator.model import Design

    doc = _doc(tmp_path, struts={"stiffness": 1200.0})  # damping 0 (the default)
    cubic = note_design("cubic")
    ev = evaluated_isolators(doc, PAYLOAD, SETTINGS, optimal=cubic, cubic=cubic)
    hexapod, struts = doc.isolator()
    w1 = 2 * np.pi * Design(hexapod, PAYLOAD, struts).system().modes().frequencies_hz[0]
    np.testing.assert_allclose(
        ev["design"].isolator.struts.viscous_damping, 2 * 0.05 * 1200.0 / w1, rtol=1e-12
    )
    assert ev["design"].struts_given.startswith(f"{doc.name} gives no damping: damped to zeta")
    assert "[jitter] strut_damping_ratio" in ev["design"].parameters()["struts_given"]
    # the references, given undamped as the note gives them, are damped by the rule:
    # c = 2 zeta k / omega_1 (docs/theory.md, section 3) on their own payload's mode
    w1 = 2 * np.pi * cubic.system().modes().frequencies_hz[0]
    np.testing.assert_allclose(
        ev["cubic"].isolator.struts.viscous_damping, 2 * 0.05 * 710.0 / w1, rtol=1e-12
    )


def test_a_d_strut_of_your_file_is_kept(tmp_path) -> None:
    struts = {"model": "d-strut", "k_a": 700.0, "k_b": 1400.0, "c_a": 30.0}
    doc = _doc(tmp_path, struts=struts)
    cubic = note_design("cubic")
    ev = evaluated_isolators(doc, PAYLOAD, SETTINGS, optimal=cubic, cubic=cubic)
    s = ev["design"].isolator.struts
    assert isinstance(s, DStrut)
    np.testing.assert_array_equal(s.c_a, np.full(6, 30.0))
    d = ev["design"].parameters()
    assert (d["strut_model"], d["k_a_n_per_m"], d["k_b_n_per_m"], d["c_a_n_s_per_m"]) == (
        "d-strut",
        700.0,
        1400.0,
        30.0,
    )


def test_the_parameters_are_json_in_si(user) -> None:
    d = user["design"].parameters()
    assert d == {
        "payload_radius_m": 0.25,
        "base_radius_m": 0.30,
        "payload_pair_angle_deg": 20.0,
        "base_pair_angle_deg": 100.0,
        "height_m": 0.18,
        "strut_model": "spring-damper",
        "stiffness_n_per_m": 1200.0,
        "damping_n_s_per_m": 9.5,
        "struts_given": "as budget.toml gives them",
    }
    cubic = user["cubic"].parameters()
    assert cubic["payload_radius_m"] == NOTE_TABLE4["payload_radius"]
    assert cubic["height_m"] == NOTE_TABLE4["height"]
    assert "zeta = 0.05" in cubic["struts_given"]
    for e in user.values():
        doc = json.loads(json.dumps(e.parameters()))
        assert unexplained_nulls(doc) == []


def test_the_parameters_line_states_the_values(user) -> None:
    line = parameters_text(user["design"])
    assert line.startswith("your design: R_P = 250 mm, R_B = 300 mm")
    assert "k = 1200 N/m, c = 9.5 N s/m (as budget.toml gives them)" in line


def test_a_general_hexapod_gives_its_joints(tmp_path) -> None:
    cubic = note_design("cubic").hexapod
    joints = {
        "payload_joints": cubic.payload_joints.tolist(),
        "base_joints": cubic.base_joints.tolist(),
        "height": cubic.height,
    }
    doc = _doc(tmp_path, hexapod=joints)
    ev = evaluated_isolators(doc, PAYLOAD, SETTINGS, optimal=note_design("cubic"))
    d = ev["design"].parameters()
    np.testing.assert_allclose(d["payload_joints_m"], cubic.payload_joints, atol=1e-15)
    assert "payload_radius_m" not in d and d["height_m"] == cubic.height
    assert "general joints" in parameters_text(ev["design"])


def test_without_a_design_the_adopted_one_is_said_to_be_so(tmp_path) -> None:
    doc = _doc(tmp_path, hexapod={})
    ev = evaluated_isolators(doc, PAYLOAD, SETTINGS, optimal=note_design("note-di"))
    assert list(ev) == ["optimal", "cubic"]
    assert ev["optimal"].role == "adopted" and ev["optimal"].label == "--optimal"
    assert ev["cubic"].role == "reference"


def test_the_adopted_design_is_the_note_di_optimum(tmp_path) -> None:
    from hexiso.services.design import adopted_design

    doc = _doc(tmp_path, hexapod={})
    ev = evaluated_isolators(doc, PAYLOAD, SETTINGS)
    assert ev["optimal"].label == "adopted design (note-di optimum for this payload)"
    design, _ = adopted_design(PAYLOAD)
    got = ev["optimal"].isolator.hexapod.parameters
    assert got is not None and got == design.hexapod.parameters


def test_hexapod_without_struts_is_refused(tmp_path) -> None:
    path = tmp_path / "d.toml"
    path.write_text(budget_text().split("[struts]")[0])
    with pytest.raises(ConfigError, match=r"struts.*a \[struts\] section with \[hexapod\]"):
        DesignDocument.load(path).isolator()


def test_the_hard_mount_follows_the_bus_then_your_design_then_the_cubic(tmp_path) -> None:
    assert hard_mount(_doc(tmp_path)).height_m == USER_HEXAPOD["height"]
    assert hard_mount(_doc(tmp_path)).rule == "design"
    no_design = hard_mount(_doc(tmp_path, hexapod={}))
    assert (no_design.height_m, no_design.rule) == (NOTE_TABLE4["height"], "cubic")
    bus = {"mass": 500.0, "center_of_mass": [0.0, 0.0, -0.6], "inertia": [120.0, 110.0, 90.0]}
    given = hard_mount(_doc(tmp_path, bus={**bus, "mounting_point": 0.21}))
    assert (given.height_m, given.rule) == (0.21, "bus.mounting_point")
    assert "mounting_point" in given.description


@pytest.mark.parametrize("value", [-0.1, 101.0, "high"])
def test_a_mounting_point_out_of_bounds_is_refused(tmp_path, value) -> None:
    bus = {"mass": 500.0, "center_of_mass": [0.0, 0.0, -0.6], "inertia": [120.0, 110.0, 90.0]}
    doc = _doc(tmp_path, bus={**bus, "mounting_point": value})
    with pytest.raises(ConfigError, match=r"bus\.mounting_point"):
        doc.mounting_point()


def test_a_cubic_file_is_a_reference_labelled_by_its_file(tmp_path) -> None:
    path = EXAMPLES / "cubic_hexapod.toml"
    cubic = load_design(path)
    ev = evaluated_isolators(_doc(tmp_path), PAYLOAD, SETTINGS, optimal=cubic, cubic=cubic)
    assert ev["cubic"].label == f"--cubic {path} (reference)"
    assert ev["cubic"].role == "reference"
    assert ev["cubic"].isolator.hexapod is cubic.hexapod


def test_the_hybrid_of_an_active_design_splits_its_passive_stiffness() -> None:
    """An --optimal design that already has active struts (a written hybrid optimum):
    the hybrid takes its passive k_a + k_p, not its static stiffness (IFF's k_p alone)."""
    from hexiso.core.active import ActiveStrut
    from hexiso.core.geometry import Hexapod
    from hexiso.core.payload import RigidPayload
    from hexiso.isolator.model import Design
    from hexiso.services.isolators import hybrid_isolator

    hexapod = Hexapod.symmetric(0.178, 0.178, 0.0, 120.0, 0.1259)
    payload = RigidPayload(14.233, [0.0, 0.0, 0.03592], [0.19728, 0.19728, 0.20323])
    own = ActiveStrut(1080.0, 120.0, 9.5, law="iff", gain=10.0)
    loop = ActiveStrut(0.8, 0.2, 3.0, law="iff", gain=7.0)  # alpha 0.2 on 1 N/m
    iso, words = hybrid_isolator(Design(hexapod, payload, own), loop, False, payload)
    np.testing.assert_allclose(iso.struts.stiffness, 1200.0, rtol=1e-12)
    np.testing.assert_allclose(iso.struts.k_p, 240.0, rtol=1e-12)
    assert iso.struts.gain == 7.0 and "1200 N/m" in words
