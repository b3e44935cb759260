"""hexiso.requirement: the isolator designed to the jitter budget.

The case with a known answer: the user's telescope file (tests/user_case.py) on their
isolator, one cryocooler line at 30 Hz (tests/optics/test_budget_stroke.py), the strut
damping fixed and the stiffness the only variable. Far above the isolator modes the line
of sight falls with the stiffness (|T| ~ |k + i omega c| / (m omega^2)), so the optimum
under "lowest isolator mode >= f_min" is the stiffness whose lowest mode is f_min: found
here by bisection on the coupled model's modes, independently of the search.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq

from hexiso.core.geometry import Hexapod
from hexiso.core.struts import SpringDamper
from hexiso.design.problem import Bound
from hexiso.errors import InputError
from hexiso.isolator.model import Isolator
from hexiso.requirement import Evaluator, RequirementProblem, optimize_budget, pareto_front
from hexiso.services.budget import run_budget
from hexiso.uncertainty.budget_los import BudgetLOS
from hexiso.uncertainty.executor import LocalExecutor, SerialExecutor
from user_case import USER_HEXAPOD, USER_STRUTS, cooler_case

F_MIN = 2.0  # Hz, the lowest isolator mode's bound


@pytest.fixture(scope="module")
def budget(tmp_path_factory: pytest.TempPathFactory) -> BudgetLOS:
    case = cooler_case(tmp_path_factory.mktemp("requirement"))
    return BudgetLOS.from_analysis(
        case.analysis, case.imported.superelement, case.inputs, run_budget
    )


def _problem(**kwargs: object) -> RequirementProblem:
    fixed = {**USER_HEXAPOD, "damping": USER_STRUTS["damping"]}
    options = {"min_isolator_hz": F_MIN, "samples": 16, "max_evaluations": 200, **kwargs}
    return RequirementProblem((Bound("stiffness", 50.0, 5000.0),), fixed, **options)  # type: ignore[arg-type]


def _lowest_hz(budget: BudgetLOS, k: float) -> float:
    iso = Isolator(
        Hexapod.symmetric(**USER_HEXAPOD), SpringDamper(np.full(6, k), np.full(6, 9.5)), "design"
    )
    return float(budget.analysis(iso).models["design"].natural_frequencies_hz()[0])


def test_the_optimum_stiffness_is_at_the_lowest_mode_bound(budget) -> None:
    ev = Evaluator(_problem(), budget)
    r = optimize_budget(ev)
    assert r.status == "optimal"
    k_star = brentq(lambda k: _lowest_hz(budget, k) - F_MIN, 50.0, 5000.0, xtol=1e-12, rtol=1e-14)
    assert r.best.values["stiffness"] == pytest.approx(k_star, rel=1e-6)
    assert r.best.lowest_isolator_hz == pytest.approx(F_MIN, rel=1e-6)
    assert r.best.binding == ("min_isolator_hz",)
    # the bound is active: a little stiffer is worse, and the sample's best is not better
    stiffer = ev.evaluate(np.array([1.01 * k_star]))
    assert stiffer.worst_los_arcsec > r.best.worst_los_arcsec
    assert r.best.worst_los_arcsec <= min(e.worst_los_arcsec for e in r.sample if e.feasible)
    # the kept kernel and the general budget agree
    full = ev.budget_of(r.best.values, kernel=False).worst_arcsec("design")
    assert full == pytest.approx(r.best.worst_los_arcsec, rel=1e-9)


def test_the_outcome_does_not_depend_on_the_executor(budget) -> None:
    ev = Evaluator(_problem(samples=8, max_evaluations=20), budget)
    serial = optimize_budget(ev, SerialExecutor())
    pool = LocalExecutor(2)
    try:
        local = optimize_budget(ev, pool)
    finally:
        pool.shutdown()
    a = [e.worst_los_arcsec for e in serial.sample]
    b = [e.worst_los_arcsec for e in local.sample]
    np.testing.assert_allclose(b, a, rtol=1e-12)
    assert local.best.values["stiffness"] == pytest.approx(
        serial.best.values["stiffness"], rel=1e-9
    )


def test_a_bound_no_design_meets_is_infeasible_with_the_least_violating(budget) -> None:
    ev = Evaluator(_problem(min_isolator_hz=500.0, max_evaluations=40), budget)
    r = optimize_budget(ev)
    assert r.status == "infeasible"
    assert r.violated == ("min_isolator_hz",)
    assert "min_isolator_hz" in r.statement and "least-violating" in r.statement
    # the least-violating design is the stiffest the bounds allow
    assert r.best.values["stiffness"] == pytest.approx(5000.0, rel=1e-3)
    assert r.as_dict()["status"] == "infeasible"


def test_the_front_is_monotone_and_starts_at_the_single_optimum(budget) -> None:
    ev = Evaluator(_problem(samples=16, max_evaluations=60), budget)
    single = optimize_budget(ev)
    front = pareto_front(ev, 4, sample=single.evaluated)
    assert len(front) >= 2
    f = [fp.best.lowest_isolator_hz for fp in front]
    w = [fp.best.worst_los_arcsec for fp in front]
    assert np.all(np.diff(f) > 0) and np.all(np.diff(w) > 0)  # no point dominated
    assert front[0].level_hz == pytest.approx(F_MIN)
    # its end at the problem's bound starts from the single optimum: no worse
    assert w[0] <= single.best.worst_los_arcsec
    assert w[0] == pytest.approx(single.best.worst_los_arcsec, rel=1e-6)  # the bound is active
    for fp in front:  # each point meets its own bound, which is active
        assert fp.best.lowest_isolator_hz == pytest.approx(fp.level_hz, rel=1e-6)
    # its other end: the single optimum at the highest bound
    top = optimize_budget(Evaluator(_problem(min_isolator_hz=front[-1].level_hz), budget))
    assert w[-1] == pytest.approx(top.best.worst_los_arcsec, rel=1e-6)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"bounds": (Bound("stiffness", -1.0, 10.0),)}, "design.variables.stiffness"),
        ({"bounds": (Bound("stiffness", 10.0, 1.0),)}, "design.variables.stiffness"),
        ({"bounds": (Bound("gain", 1.0, 10.0),)}, "design.variables.gain"),
        ({"min_isolator_hz": -1.0}, "design.constraints.min_isolator_hz"),
        ({"strut_length_m": (0.3, 0.1)}, "design.constraints.strut_length_m"),
    ],
)
def test_bad_problems_are_refused_naming_the_key(kwargs, field) -> None:
    fixed = {**USER_HEXAPOD, "damping": 9.5}
    args = {"bounds": (Bound("stiffness", 50.0, 5000.0),), "fixed": fixed, **kwargs}
    with pytest.raises(InputError) as err:
        RequirementProblem(**args)  # type: ignore[arg-type]
    assert err.value.field == field


def test_a_search_read_back_from_its_arrays_is_the_same(budget) -> None:
    from hexiso.requirement.search import front_from_arrays, result_from_arrays, result_to_arrays

    ev = Evaluator(_problem(samples=8, max_evaluations=10, min_damping_ratio=0.01), budget)
    r = optimize_budget(ev)
    assert list(r.best.constraints) == ["min_isolator_hz", "min_damping_ratio"]
    front = pareto_front(ev, 2, sample=r.sample, evaluations=4)
    arrays = result_to_arrays(r, front)
    back = result_from_arrays(arrays, ev)
    again = front_from_arrays(arrays, ev)
    assert [(f.level_hz, f.evaluations, f.best.as_dict()) for f in again] == [
        (f.level_hz, f.evaluations, f.best.as_dict()) for f in front
    ]
    assert (back.status, back.statement, back.seconds) == (r.status, r.statement, r.seconds)
    assert len(back.sample) == len(r.sample) and len(back.local) == len(r.local)
    for a, b in zip([*back.sample, *back.local], [*r.sample, *r.local], strict=True):
        assert a.as_dict() == b.as_dict()
        assert list(a.constraints) == list(b.constraints)  # in the problem's order
    assert back.best.as_dict() == r.best.as_dict()


def test_the_attitude_margins_bind_where_the_loop_loses_them(budget) -> None:
    """A fine guidance sensor at 0.05 Hz: softer struts lose the loop's stated margins
    (30 deg, 6 dB; docs/attitude.md), so the optimum stiffness is where the smallest
    margin ratio reaches 1: found here by bisection on the loop itself."""
    from hexiso.attitude.loop import analyse_loop
    from hexiso.response.attitude import AttitudeControl

    control = AttitudeControl(sensor="telescope", bandwidth_hz=0.05)
    fixed = {**USER_HEXAPOD, "damping": USER_STRUTS["damping"]}
    p = RequirementProblem(
        (Bound("stiffness", 50.0, 1200.0),), fixed, attitude_margins=True, samples=4,
        max_evaluations=40,
    )  # fmt: skip
    r = optimize_budget(Evaluator(p, budget, control))
    assert r.status == "optimal" and r.best.binding == ("attitude_margins",)

    def ratio(k: float) -> float:
        iso = Isolator(
            Hexapod.symmetric(**USER_HEXAPOD),
            SpringDamper(np.full(6, k), np.full(6, 9.5)),
            "design",
        )
        loop = analyse_loop(budget.analysis(iso).models["design"], budget.inputs.bus, control)
        pm, gm = loop.smallest_margins()
        return min(abs(pm) / 30.0, gm / 6.0) - 1.0 if loop.stable else -1.0

    k_star = brentq(ratio, 60.0, 1200.0, xtol=1e-10)
    assert r.best.values["stiffness"] == pytest.approx(k_star, rel=1e-5)


def test_the_decoupling_constraint_holds_h_at_the_compliance_centre(budget) -> None:
    """``max_decoupling_m``: |h - h*| from the compliance centre of the numerical
    stiffness matrix (K = J^T k J transported along z until K_x,ry vanishes), here, and
    the height where h = h* found by bisection on it."""
    from hexiso.core.frames import mass_properties_from_matrix
    from hexiso.core.geometry import nominal_jacobian
    from hexiso.uncertainty.kernel import compliance_center_heights

    com_z = float(mass_properties_from_matrix(budget.rigid_mass)[1][2])
    geometry = {**USER_HEXAPOD, "base_pair_angle_deg": 60.0}  # h* > 0: reaches the CoM

    def h_minus_hstar(H: float) -> float:
        h = Hexapod.symmetric(**{**geometry, "height": H})
        J = nominal_jacobian(np.asarray(h.payload_joints), np.asarray(h.base_joints), H)
        K = 1000.0 * np.swapaxes(J, -1, -2) @ J
        return com_z - float(compliance_center_heights(K[None])[0])

    fixed = {**geometry, **USER_STRUTS}
    del fixed["height"]
    p = RequirementProblem(
        (Bound("height", 0.05, 0.4),), fixed, max_decoupling_m=1e-4, samples=8,
        max_evaluations=60,
    )  # fmt: skip
    ev = Evaluator(p, budget)
    r = optimize_budget(ev)
    H0 = brentq(h_minus_hstar, 0.05, 0.4, xtol=1e-14)
    H = r.best.values["height"]
    assert r.status == "optimal"
    value, limit, _ = r.best.constraints["max_decoupling_m"]
    assert value == pytest.approx(abs(h_minus_hstar(H)), abs=1e-12)
    assert value <= limit * (1 + 1e-6)
    assert abs(H - H0) < 0.05 * abs(H0)  # near the decoupled height
    # without the constraint the optimum is elsewhere: the constraint is what holds it
    free = optimize_budget(Evaluator(replace(p, max_decoupling_m=None), budget))
    assert abs(h_minus_hstar(free.best.values["height"])) > 10 * limit
