"""optics.budget_stroke.actuator_demand: what the parts of an active strut do under a
budget's sources and the note's load cases, against the elongation computed by hand
(tests/optics/test_budget_stroke.py) through Preumont's IFF closed forms: the actuator's
free extension ``u = g delta / (s + g)`` (pure IFF: ``u' = -g u + g delta``), the sensed
force ``F_a = k_a (delta - u)``, the blocked force ``k_a u`` (docs/control.md)."""

from __future__ import annotations

import numpy as np
import pytest
from test_budget_stroke import _by_hand

from hexiso.core.active import DEMANDS, ActiveStrut
from hexiso.core.geometry import Hexapod
from hexiso.errors import InputError
from hexiso.isolator.model import Isolator
from hexiso.optics.budget_stroke import actuator_demand, budget_stroke, demand_rows
from hexiso.response.bus import bus_acceleration
from user_case import USER_HEXAPOD, USER_STRUTS, cooler_case

K_A, K_P, GAIN = 0.9 * USER_STRUTS["stiffness"], 0.1 * USER_STRUTS["stiffness"], 25.0


@pytest.fixture(scope="module")
def setup(tmp_path_factory: pytest.TempPathFactory):
    hexapod = Hexapod.symmetric(**USER_HEXAPOD)
    active = Isolator(hexapod, ActiveStrut(K_A, K_P, law="iff", gain=GAIN), "active")
    passive = Isolator.spring_damper(hexapod, USER_STRUTS["stiffness"], USER_STRUTS["damping"])
    case = cooler_case(tmp_path_factory.mktemp("demand"), {"active": active, "design": passive})
    return case.analysis, case.inputs, hexapod


def test_the_actuator_and_sensor_follow_the_iff_closed_form(setup) -> None:
    analysis, inputs, hexapod = setup
    (src,) = inputs.sources
    lines = src.lines(None)
    f0 = float(lines.frequencies_hz[0])
    U = lines.phasors[0]
    r = np.asarray(src.point, float)
    wrench = np.r_[U[:3], U[3:] + np.cross(r, U[:3])]
    a_b = bus_acceleration(analysis.models["active"], inputs.bus, [f0])[0] @ wrench
    delta = _by_hand(analysis, hexapod, f0, a_b, "active")
    u = GAIN / (2j * np.pi * f0 + GAIN) * delta  # Preumont: u = g delta / (s + g)
    want = {"actuator_stroke": u, "actuator_force": K_A * u, "sensor_force": K_A * (delta - u)}
    f = analysis.frequencies()
    got = actuator_demand(analysis, inputs.sources, inputs.bus, f)
    assert set(got) == {"active"}  # the passive isolator has no actuator
    assert set(got["active"]) == set(DEMANDS)
    for q, w in want.items():
        np.testing.assert_allclose(got["active"][q].tonal_m["cooler"], np.abs(w), rtol=1e-8)
        np.testing.assert_allclose(got["active"][q].rms_m, np.abs(w) / np.sqrt(2), rtol=1e-8)
    # the elongation itself is unchanged by asking for a demand
    stroke = budget_stroke(analysis, inputs.sources, inputs.bus, f)["active"]
    np.testing.assert_allclose(stroke.tonal_m["cooler"], np.abs(delta), rtol=1e-8)


def test_the_load_cases_scale_by_the_branch(setup) -> None:
    analysis, _, _ = setup
    f = np.geomspace(0.5, 200.0, 300)
    model = analysis.models["active"]
    plain = analysis.strut_stroke_m("active", f)
    demand = analysis.strut_stroke_m("active", f, demand="actuator_stroke")
    # u / delta = g / (s + g) has modulus <= 1: the actuator never moves more than the strut
    for case, v in demand.items():
        assert 0 < v <= plain[case] * (1 + 1e-12)
    # far below the gain the integrator relaxes the branch: u -> delta
    low = np.geomspace(1e-3, 2e-3, 5)
    ratio = np.abs(model.struts.demand(2j * np.pi * low)["actuator_stroke"])
    np.testing.assert_allclose(ratio, 1.0, atol=1e-6)
    with pytest.raises(InputError, match="demand"):
        analysis.strut_stroke_m("design", f, demand="actuator_stroke")


def test_the_rows_name_units(setup) -> None:
    analysis, inputs, _ = setup
    got = actuator_demand(analysis, inputs.sources, inputs.bus, analysis.frequencies())
    rows = demand_rows(got, {"active": "hybrid"})
    assert [r[1] for r in rows] == [
        "actuator stroke u (um)", "actuator force k_a u (N)", "sensed force F_a (N)",
    ]  # fmt: skip
    assert rows[0][0] == "hybrid" and rows[1][0] == ""
    stroke_um = 1e6 * float(np.max(got["active"]["actuator_stroke"].worst_tonal_m))
    assert float(rows[0][2]) == pytest.approx(stroke_um, rel=1e-3)
