"""The reduced telescope's RMS line of sight equals the full coupled analysis."""

from __future__ import annotations

import numpy as np
import pytest

from hexiso.core.geometry import Hexapod
from hexiso.core.struts import SpringDamper
from hexiso.isolator.model import Isolator
from hexiso.isolator.note import note_design
from hexiso.optics.imported import analysis_from_imported
from hexiso.response.random import default_base_psd
from hexiso.structure.reduced import import_reduced_model
from hexiso.uncertainty.executor import SerialExecutor
from hexiso.uncertainty.kernel import NominalDesign
from hexiso.uncertainty.los import ReducedLOS
from hexiso.uncertainty.run import MonteCarloTask, run_montecarlo
from hexiso.uncertainty.spec import Distribution, UncertaintySpec, Variation
from superelement_models import bench_reduced_model


@pytest.fixture(scope="module")
def bench():
    return import_reduced_model(bench_reduced_model())


def _rms(bench, iso, f):
    a = analysis_from_imported(bench, {"optimal": iso})
    psd = default_base_psd(a.settings.fmin_hz, a.settings.fmax_hz)
    return a, psd, a.random(psd, f).rms_arcsec["optimal"]


def test_perturbed_isolators_match_rebuilt_analyses(bench):
    # Per sample the reduced model solves only the 6 interface DOF (the telescope's modes
    # eliminated once, exactly); a full JitterAnalysis rebuilt for each perturbed isolator
    # (JitterAnalysis.random, the Schur solve of hexiso.response) must give the same RMS.
    design = note_design("cubic")
    iso = design.isolator(0.05, "optimal")
    a, psd, _ = _rms(bench, iso, None)
    red = ReducedLOS.from_analysis(a, psd, points=200)
    f = red.frequencies_hz
    rng = np.random.default_rng(5)
    nom = NominalDesign.from_design(design)
    m = 3
    P = nom.payload_joints + rng.normal(0, 2e-3, (m, 6, 3))
    B = nom.base_joints + rng.normal(0, 2e-3, (m, 6, 3))
    H = nom.height + rng.normal(0, 1e-3, m)
    k = nom.stiffness * (1 + rng.normal(0, 0.05, (m, 6)))
    got = red.rms_arcsec(P, B, H, k)
    c0 = iso.struts.viscous_damping / nom.stiffness  # the damping scales with k
    for i in range(m):
        iso_i = Isolator(Hexapod.from_joints(P[i], B[i], H[i]), SpringDamper(k[i], c0 * k[i]))
        expected = _rms(bench, iso_i, f)[2]
        assert got[i] == pytest.approx(expected, rel=1e-9)
    assert not np.allclose(got, got[0])  # the perturbations matter
    # each strut's damping scaled apart from its stiffness (struts.damping)
    d = 1 + rng.normal(0, 0.3, (m, 6))
    got_d = red.rms_arcsec(P, B, H, k, damping_scale=d)
    for i in range(m):
        struts = SpringDamper(k[i], c0 * k[i] * d[i])
        expected = _rms(bench, Isolator(Hexapod.from_joints(P[i], B[i], H[i]), struts), f)[2]
        assert got_d[i] == pytest.approx(expected, rel=1e-9)
    assert np.all(np.abs(got_d / got - 1) > 1e-4)  # the damping matters


def test_monte_carlo_of_the_line_of_sight_is_worker_independent(bench, cubic_nominal):
    design = note_design("cubic")
    a = analysis_from_imported(bench, {"optimal": design.isolator(0.05, "optimal")})
    red = ReducedLOS.from_analysis(a, default_base_psd(0.1, 1000.0), points=100)
    spec = UncertaintySpec(
        (Variation("struts.stiffness", Distribution("normal", 0.05, True), per_strut=True),),
        samples=40,
        chunk_size=16,
        outputs=("modes", "los"),
    )
    task = MonteCarloTask(cubic_nominal, spec, red)
    one = run_montecarlo(task, SerialExecutor())
    from hexiso.uncertainty.executor import LocalExecutor

    ex = LocalExecutor(2)
    try:
        two = run_montecarlo(task, ex)
    finally:
        ex.shutdown()
    np.testing.assert_array_equal(one.outputs["rms_los_arcsec"], two.outputs["rms_los_arcsec"])
    assert np.all(one.outputs["rms_los_arcsec"] > 0)
