"""hexiso.requirement.robust: the design that minimises a percentile of the worst case.

The case: the user's telescope file (tests/user_case.py) under one cryocooler line at 30 Hz,
an isolator stiff enough that the line falls among its modes (the lowest at least
12.5 Hz: a launch-locked or a stiff mount), the damping fixed at 2 N s/m and the
stiffness the only variable. Between two mode crossings the worst case has a narrow
valley; the nominal optimum sits in it, next to a resonance, and each strut's 3 %
stiffness tolerance (each strut on its own) splits the modes onto the line. The robust
optimum moves to the wide part of the valley.
"""

from __future__ import annotations

import numpy as np
import pytest

from hexiso.core.geometry import Hexapod
from hexiso.core.struts import SpringDamper
from hexiso.design.problem import Bound
from hexiso.errors import InputError
from hexiso.io.reader import SectionReader
from hexiso.io.uncertainty import read_uncertainty
from hexiso.isolator.model import Isolator
from hexiso.requirement import Evaluator, RequirementProblem, optimize_budget
from hexiso.requirement.robust import RobustCheck, Tolerances, robust_budget, sample_worst
from hexiso.services.budget import run_budget
from hexiso.uncertainty.budget_los import BudgetLOS
from hexiso.uncertainty.executor import LocalExecutor
from user_case import USER_HEXAPOD, cooler_case

DAMPING = 2.0  # N s/m
F_MIN = 12.5  # Hz: the cryocooler's 30 Hz line among the isolator modes


def _spec(**vary: dict) -> object:
    table = {"samples": 256, "seed": 1, "method": "sobol", "vary": vary}
    return read_uncertainty(SectionReader("uncertainty", table))


STIFFNESS_3PC = {"struts.stiffness": {"relative_sigma": 0.03, "per_strut": True}}


@pytest.fixture(scope="module")
def budget(tmp_path_factory: pytest.TempPathFactory) -> BudgetLOS:
    case = cooler_case(tmp_path_factory.mktemp("robust"))
    return BudgetLOS.from_analysis(
        case.analysis, case.imported.superelement, case.inputs, run_budget
    )


def _evaluator(budget: BudgetLOS, **kwargs: object) -> Evaluator:
    fixed = {**USER_HEXAPOD, "damping": DAMPING}
    options = {"min_isolator_hz": F_MIN, "samples": 16, "max_evaluations": 60, **kwargs}
    p = RequirementProblem((Bound("stiffness", 60e3, 140e3),), fixed, **options)  # type: ignore[arg-type]
    return Evaluator(p, budget)


def test_each_sample_is_the_general_budget_of_its_perturbed_design(budget) -> None:
    """Per sample, against the isolator built here from the deviations' columns (each
    strut's k and c scaled, the payload joints moved) and the general budget (no kernel)."""
    spec = _spec(
        **STIFFNESS_3PC, **{"hexapod.payload_joints": {"sigma": 2e-4}}
    )  # fmt: skip
    ev = _evaluator(budget)
    values = ev.problem.values(np.array([100e3]))
    D = Tolerances(spec, 99.0, 4, 4).deviations()[0]
    got = sample_worst(ev, spec, values, D)
    cols = spec.slices()  # type: ignore[attr-defined]
    h = Hexapod.symmetric(**USER_HEXAPOD)
    for i, d in enumerate(D):
        s = 1 + d[cols["struts.stiffness"]]
        joints = np.asarray(h.payload_joints) + d[cols["hexapod.payload_joints"]].reshape(6, 3)
        iso = Isolator(
            Hexapod.from_joints(joints, h.base_joints, h.height),
            SpringDamper(100e3 * s, DAMPING * s),
            "design",
        )
        want = budget.run(budget.analysis(iso), budget.inputs, kernel=None).worst_arcsec("design")
        assert got[i] == pytest.approx(want, rel=1e-9)
    # no deviation: the nominal worst case
    assert sample_worst(ev, spec, values, np.zeros((1, D.shape[1])))[0] == pytest.approx(
        ev.evaluate_values(values).worst_los_arcsec, rel=1e-12
    )


@pytest.fixture(scope="module")
def robust(budget):
    ev = _evaluator(budget)
    nominal = optimize_budget(ev).best
    tol = Tolerances(_spec(**STIFFNESS_3PC), 99.0, 16, 64, 20)  # type: ignore[arg-type]
    return ev, nominal, robust_budget(ev, tol, nominal)


def test_the_robust_optimum_is_lower_on_samples_it_was_not_optimised_on(robust) -> None:
    _, nominal, r = robust
    assert nominal.feasible and r.robust.feasible
    assert r.nominal is nominal and r.samples == 16 and r.check.samples == 64
    # the nominal optimum has the lower nominal worst case, the robust one the lower p99
    assert r.nominal.worst_los_arcsec < r.robust.worst_los_arcsec
    assert r.robust_percentile < r.nominal_percentile
    c = r.check
    assert c.significant and c.difference[0] > 3 * c.difference[1]
    assert c.difference[0] == pytest.approx(c.nominal[0] - c.robust[0], rel=1e-12)
    assert c.robust[0] < 0.5 * c.nominal[0]
    # the robust optimum is away from the resonance next to the nominal one: stiffer
    assert r.robust.values["stiffness"] > 1.05 * nominal.values["stiffness"]
    d = r.as_dict()
    assert d["check"]["significant"] is True
    assert d["robust"]["percentile_arcsec"] == r.robust_percentile


def test_the_samples_do_not_depend_on_the_executor(robust) -> None:
    ev, nominal, _ = robust
    tol = Tolerances(_spec(**STIFFNESS_3PC), 99.0, 4, 4, 2)  # type: ignore[arg-type]
    serial = robust_budget(ev, tol, nominal)
    pool = LocalExecutor(2)
    try:
        local = robust_budget(ev, tol, nominal, pool)
    finally:
        pool.shutdown()
    assert local.robust_percentile == pytest.approx(serial.robust_percentile, rel=1e-12)
    assert local.check.nominal[0] == pytest.approx(serial.check.nominal[0], rel=1e-12)
    assert local.robust.values == serial.robust.values


def test_the_check_statistics() -> None:
    rng = np.random.default_rng(3)
    a = rng.normal(size=400)
    # paired: a constant offset has no sampling error
    c = RobustCheck.of(a + 5.0, a, 50.0)
    assert c.difference[0] == pytest.approx(5.0, rel=1e-12) and c.difference[1] < 1e-12
    assert c.nominal[0] == pytest.approx(np.median(a) + 5.0, rel=1e-12)
    # the median of n normal samples has the standard error sqrt(pi / 2) / sqrt(n)
    # (the asymptotic variance of a sample quantile, p (1 - p) / (n f(x_p)^2))
    assert c.robust[1] == pytest.approx(np.sqrt(np.pi / 2 / 400), rel=0.15)
    # the 90th percentile and a paired difference against a bootstrap written here
    # (8000 resamples of the sample indices, both arrays resampled alike)
    b = 2.0 * a + rng.normal(size=400)
    c = RobustCheck.of(b, a, 90.0)
    assert c.robust[0] == pytest.approx(np.percentile(a, 90.0), rel=1e-12)
    idx = np.random.default_rng(9).integers(0, 400, (8000, 400))
    pa, pb = np.percentile(a[idx], 90.0, axis=1), np.percentile(b[idx], 90.0, axis=1)
    assert c.robust[1] == pytest.approx(pa.std(ddof=1), rel=0.05)
    assert c.nominal[1] == pytest.approx(pb.std(ddof=1), rel=0.05)
    assert c.difference[1] == pytest.approx((pb - pa).std(ddof=1), rel=0.05)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"percentile": 0.0}, "--percentile"),
        ({"samples": 1}, "--robust-samples"),
        ({"samples": 200, "check_samples": 64}, "uncertainty.samples"),
    ],
)
def test_bad_tolerances_are_refused_naming_the_key(kwargs, field) -> None:
    with pytest.raises(InputError) as err:
        Tolerances(_spec(**STIFFNESS_3PC), **kwargs)  # type: ignore[arg-type]
    assert err.value.field == field
