"""hexiso.requirement with a hybrid design: the loop's gain as a variable.

The user's telescope file on their isolator (tests/user_case.py) under one cryocooler line
at 30 Hz, the struts' 1200 N/m split 0.9 / 0.1 between the actuator and the parallel
spring, IFF with a pure integrator. Each known answer is found here by bisection on the
quantity that bounds it, computed from the coupled model independently of the search: the
closed-loop poles of its state space, and the actuator force of the budget's stroke
service.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq

from hexiso.core.active import ActiveStrut
from hexiso.core.geometry import Hexapod
from hexiso.design.problem import Bound
from hexiso.errors import InputError
from hexiso.isolator.model import Isolator
from hexiso.optics.budget_stroke import actuator_demand
from hexiso.requirement import Evaluator, RequirementProblem, optimize_budget
from hexiso.response.statespace import state_space
from hexiso.services.budget import run_budget
from hexiso.uncertainty.budget_los import BudgetLOS
from user_case import USER_HEXAPOD, USER_STRUTS, cooler_case

LOOP = ActiveStrut(0.9 * 1200.0, 0.1 * 1200.0, law="iff")
FIXED = {**USER_HEXAPOD, **USER_STRUTS, "corner_hz": 0.0}


@pytest.fixture(scope="module")
def budget(tmp_path_factory: pytest.TempPathFactory) -> BudgetLOS:
    case = cooler_case(tmp_path_factory.mktemp("hybrid-requirement"))
    return BudgetLOS.from_analysis(
        case.analysis, case.imported.superelement, case.inputs, run_budget
    )


def _analysis(budget: BudgetLOS, gain: float):
    struts = replace(LOOP.scaled_to(1200.0, USER_STRUTS["damping"]), gain=gain)
    return budget.analysis(Isolator(Hexapod.symmetric(**USER_HEXAPOD), struts, "design"))


def _smallest_damping(budget: BudgetLOS, gain: float) -> float:
    p = np.asarray(
        state_space(_analysis(budget, gain).models["design"], "relative-displacement").poles()
    )
    osc = p[p.imag > 1e-9 * np.abs(p)]
    low = osc[np.argsort(np.abs(osc))][:6]  # the isolator's six pole pairs
    return float(np.min(-low.real / np.abs(low)))


def test_the_gain_is_where_the_damping_bound_binds(budget) -> None:
    """Below the max-min gain the worst case rises with the gain (measured: 6.53e-6 at
    0.3 rad/s, 6.71e-6 at 14 rad/s), so the least gain that damps every isolator mode by
    20 % is optimal."""
    p = RequirementProblem(
        (Bound("gain", 0.3, 15.0),), FIXED, active=True, min_damping_ratio=0.2,
        samples=8, max_evaluations=60,
    )  # fmt: skip
    r = optimize_budget(Evaluator(p, budget, loop=LOOP))
    assert r.status == "optimal" and r.best.binding == ("min_damping_ratio",)
    g_star = brentq(lambda g: _smallest_damping(budget, g) - 0.2, 0.3, 15.0, xtol=1e-12)
    # on the bound to the tolerance a constraint is met by (1e-6 of its limit: the gain
    # then to about 1.4 times that, the damping ratio rising as g^0.7 here)
    g = r.best.values["gain"]
    assert _smallest_damping(budget, g) == pytest.approx(0.2, rel=1e-6)
    assert g == pytest.approx(g_star, rel=3e-6)


def test_the_actuator_force_bound_binds(budget) -> None:
    """Above about 140 rad/s the worst case falls with the gain and the actuator force
    rises: the optimum is the gain whose force is the bound."""
    limit = 4.5e-6  # N
    p = RequirementProblem(
        (Bound("gain", 100.0, 1e4),), FIXED, active=True, max_actuator_force_n=limit,
        samples=8, max_evaluations=60,
    )  # fmt: skip
    r = optimize_budget(Evaluator(p, budget, loop=LOOP))
    assert r.status == "optimal" and r.best.binding == ("max_actuator_force_n",)

    def force(g: float) -> float:
        a = _analysis(budget, g)
        b = run_budget(a, budget.inputs)
        d = actuator_demand(a, budget.inputs.sources, budget.inputs.bus, b.frequencies_hz,
                            speed_points=budget.inputs.settings.speed_points)  # fmt: skip
        return float(np.max(d["design"]["actuator_force"].worst_tonal_m))

    g = r.best.values["gain"]
    assert r.best.constraints["max_actuator_force_n"][0] == pytest.approx(force(g), rel=1e-9)
    g_star = brentq(lambda g: force(g) - limit, 100.0, 1e4, xtol=1e-10)
    assert g == pytest.approx(g_star, rel=1e-6)


def test_a_passive_design_evaluated_beside_the_hybrid_is_passive(budget) -> None:
    p = RequirementProblem((Bound("gain", 1.0, 100.0),), FIXED, active=True)
    ev = Evaluator(p, budget, loop=LOOP)
    passive = {**USER_HEXAPOD, **USER_STRUTS}
    assert type(ev.isolator(passive).struts).__name__ == "SpringDamper"
    hybrid = ev.isolator(p.values(np.array([10.0])))
    assert isinstance(hybrid.struts, ActiveStrut) and hybrid.struts.gain == 10.0
    np.testing.assert_allclose(hybrid.struts.stiffness, 1200.0, rtol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"bounds": (Bound("gain", 1.0, 10.0),), "active": False}, "design.variables.gain"),
        ({"max_actuator_force_n": 1.0, "active": False}, "design.constraints.max_actuator_force_n"),
        ({"bounds": (Bound("gain", 0.0, 10.0),)}, "design.variables.gain"),
        ({"max_actuator_force_n": -1.0}, "design.constraints.max_actuator_force_n"),
    ],
)
def test_bad_hybrid_problems_are_refused_naming_the_key(kwargs, field) -> None:
    fixed = {**FIXED, "gain": 10.0}
    args = {"bounds": (Bound("stiffness", 50.0, 5000.0),), "fixed": fixed, "active": True, **kwargs}
    with pytest.raises(InputError) as err:
        RequirementProblem(**args)  # type: ignore[arg-type]
    assert err.value.field == field
