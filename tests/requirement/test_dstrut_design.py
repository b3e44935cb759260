"""hexiso.requirement with D-struts (three-parameter struts: K_A in parallel with K_B in
series with C_A; ``stiffness`` is K_A, ``damping`` C_A, ``k_b`` K_B).

The user's telescope file on their hexapod (tests/user_case.py) under one cryocooler line
at 30 Hz, K_A = 1200 N/m and C_A = 200 N s/m fixed, K_B the only variable: the line sees
the high-frequency stiffness K_A + K_B, so the worst case rises with K_B (measured:
3.8e-6 arcsec at 50 N/m, 1.2e-5 at 2700 N/m) while the isolator modes' damping rises
too; the least K_B that damps every isolator mode by 10 % is optimal, found here by
bisection on the damping ratios of the coupled model's state-space poles (the dampers'
states included).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq

from hexiso.core.geometry import Hexapod
from hexiso.core.struts import DStrut
from hexiso.design.problem import Bound
from hexiso.errors import InputError
from hexiso.io.writers import isolator_to_dict
from hexiso.isolator.model import Isolator
from hexiso.requirement import Evaluator, RequirementProblem, optimize_budget
from hexiso.response.statespace import state_space
from hexiso.services.budget import run_budget
from hexiso.services.requirement import design_values
from hexiso.uncertainty.budget_los import BudgetLOS
from user_case import USER_HEXAPOD, cooler_case

FIXED = {**USER_HEXAPOD, "stiffness": 1200.0, "damping": 200.0}


@pytest.fixture(scope="module")
def budget(tmp_path_factory: pytest.TempPathFactory) -> BudgetLOS:
    case = cooler_case(tmp_path_factory.mktemp("dstrut-requirement"))
    return BudgetLOS.from_analysis(
        case.analysis, case.imported.superelement, case.inputs, run_budget
    )


def _isolator(k_b: float) -> Isolator:
    struts = DStrut(np.full(6, 1200.0), np.full(6, k_b), np.full(6, 200.0))
    return Isolator(Hexapod.symmetric(**USER_HEXAPOD), struts, "design")


def _smallest_damping(budget: BudgetLOS, k_b: float) -> float:
    model = budget.analysis(_isolator(k_b)).models["design"]
    p = np.asarray(state_space(model, "relative-displacement").poles())
    osc = p[p.imag > 1e-9 * np.abs(p)]
    low = osc[np.argsort(np.abs(osc))][:6]  # the isolator's six pole pairs
    return float(np.min(-low.real / np.abs(low)))


def test_the_series_stiffness_is_where_the_damping_bound_binds(budget) -> None:
    p = RequirementProblem(
        (Bound("k_b", 50.0, 8000.0),), FIXED, dstrut=True, min_damping_ratio=0.1,
        samples=8, max_evaluations=60,
    )  # fmt: skip
    ev = Evaluator(p, budget)
    r = optimize_budget(ev)
    assert r.status == "optimal" and r.best.binding == ("min_damping_ratio",)
    k_star = brentq(lambda k: _smallest_damping(budget, k) - 0.1, 50.0, 8000.0, xtol=1e-10)
    k_b = r.best.values["k_b"]
    assert _smallest_damping(budget, k_b) == pytest.approx(0.1, rel=1e-6)
    assert k_b == pytest.approx(k_star, rel=3e-6)
    # the optimum's struts are D-struts, and the general budget agrees
    assert isinstance(ev.isolator(r.best.values).struts, DStrut)
    full = ev.budget_of(r.best.values, kernel=False).worst_arcsec("design")
    assert full == pytest.approx(r.best.worst_los_arcsec, rel=1e-9)


def test_a_dstrut_design_reads_back_its_variables_and_writes_its_struts() -> None:
    iso = _isolator(2000.0)
    values = design_values(iso.hexapod, iso.struts, kind="d-strut")
    assert values is not None
    assert (values["stiffness"], values["k_b"], values["damping"]) == (1200.0, 2000.0, 200.0)
    assert design_values(iso.hexapod, iso.struts) is None  # not a spring-damper design
    doc = isolator_to_dict(iso, _payload())
    assert doc["struts"] == {"model": "d-strut", "k_a": 1200.0, "k_b": 2000.0, "c_a": 200.0}


def _payload():
    from hexiso.core.payload import RigidPayload

    return RigidPayload(10.9, [0.0, 0.0, 0.15], [0.37, 0.35, 0.39])


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"bounds": (Bound("k_b", 1.0, 10.0),), "dstrut": False}, "design.variables.k_b"),
        ({"bounds": (Bound("k_b", 0.0, 10.0),)}, "design.variables.k_b"),
        ({"active": True}, "design.isolator"),
    ],
)
def test_bad_dstrut_problems_are_refused_naming_the_key(kwargs, field) -> None:
    fixed = {**FIXED, "k_b": 100.0, "gain": 1.0, "corner_hz": 0.0}
    args = {"bounds": (Bound("stiffness", 50.0, 5000.0),), "fixed": fixed, "dstrut": True, **kwargs}
    with pytest.raises(InputError) as err:
        RequirementProblem(**args)  # type: ignore[arg-type]
    assert err.value.field == field
