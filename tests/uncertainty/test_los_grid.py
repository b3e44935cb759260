"""The line of sight per sample: its grid converged on the nominal system, and the payload
tolerances through the telescope's rigid-body mass."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from hexiso.core.frames import mass_properties_from_matrix, rigid_mass_matrix
from hexiso.core.geometry import Hexapod
from hexiso.core.struts import SpringDamper
from hexiso.isolator.model import Isolator
from hexiso.isolator.note import note_design
from hexiso.optics.imported import analysis_from_imported
from hexiso.response.random import default_base_psd
from hexiso.structure.reduced import import_reduced_model
from hexiso.uncertainty.kernel import NominalDesign
from hexiso.uncertainty.los import ReducedLOS
from hexiso.uncertainty.los_grid import coupled_modes
from hexiso.uncertainty.run import MonteCarloTask, evaluate_deviations, nominal_outputs
from hexiso.uncertainty.spec import Distribution, UncertaintySpec, Variation
from superelement_models import bench_reduced_model


@pytest.fixture(scope="module")
def bench():
    return import_reduced_model(bench_reduced_model())


def _setup(bench, zeta=0.05):
    design = note_design("cubic")
    iso = design.isolator(zeta, "optimal")
    a = analysis_from_imported(bench, {"optimal": iso})
    psd = default_base_psd(a.settings.fmin_hz, a.settings.fmax_hz)
    return design, iso, a, psd


def _nominal(red: ReducedLOS, design) -> float:
    n = NominalDesign.from_design(design)
    one = (n.payload_joints[None], n.base_joints[None], np.array([n.height]), n.stiffness[None])
    return float(red.rms_arcsec(*one)[0])


@pytest.mark.parametrize("zeta", [0.05, 0.005])
def test_the_nominal_rms_is_converged_and_equals_the_jitter_analysis(bench, zeta):
    # The default grid (los_points = 300) refined on the nominal system: its RMS within
    # 0.1 % of a much finer grid that knows nothing of the refinement (3e5 log-spaced
    # points, 1e-4 relative apart, and 2e4 evenly spaced ones: the 5 Hz step of the
    # illustrative PSD and every resonance, over 200 points per half-power bandwidth,
    # resolved by brute force); and equal, on the same grid, to the full
    # coupled analysis (JitterAnalysis.random: the Schur solve of hexiso.response).
    design, _, a, psd = _setup(bench, zeta)
    red = ReducedLOS.from_analysis(a, psd, points=300)
    got = _nominal(red, design)
    fine = np.unique(np.r_[np.geomspace(0.1, 1000.0, 300_000), np.linspace(0.1, 1000.0, 20_001)])
    reference = _nominal(ReducedLOS.from_analysis(a, psd, frequencies_hz=fine), design)
    assert got == pytest.approx(reference, rel=1e-3)
    same = a.random(psd, red.frequencies_hz).rms_arcsec["optimal"]
    assert got == pytest.approx(same, rel=1e-9)
    # and the full analysis on its own finer grid: the grid's points bisected 3 times
    f = red.frequencies_hz
    for _ in range(3):
        f = np.sort(np.r_[f, np.sqrt(f[:-1] * f[1:])])
    assert got == pytest.approx(a.random(psd, f).rms_arcsec["optimal"], rel=1e-3)


def test_the_coupled_modes_and_their_damping_are_those_of_the_state_space(bench):
    # the first-order estimates of los_grid against the complex eigenvalues of the
    # damped coupled model (spring-damper struts: M x'' + (C + J^T c J) x' + K x = 0)
    _, iso, a, _ = _setup(bench)
    model = a.models["optimal"]
    f, zeta = coupled_modes(model)
    J = model.strut_jacobian
    K = model.static_stiffness_matrix()
    C = model.damping + J.T @ (iso.struts.viscous_damping[:, None] * J)
    n = K.shape[0]
    Minv = np.linalg.inv(model.mass)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    wn = np.abs(lam)
    order = np.argsort(wn)
    wn, z = wn[order], -lam.real[order] / wn[order]
    np.testing.assert_allclose(f, wn / (2 * np.pi), rtol=2e-3)
    np.testing.assert_allclose(zeta, z, rtol=0.05, atol=1e-4)


PAYLOAD_TOLERANCES = (
    Variation("payload.mass", Distribution("normal", 0.05, True)),
    Variation("payload.inertia", Distribution("normal", 0.05, True)),
    Variation("payload.center_of_mass", Distribution("normal", 0.01)),
    Variation("struts.stiffness", Distribution("normal", 0.05, True), per_strut=True),
)


def _sampled_mass(M_bb, spec, D):
    """The telescope's rigid-body mass properties of each sample, from the deviations
    (docs/montecarlo.md: relative mass and moments, absolute centre of mass)."""
    m, c, inertia = mass_properties_from_matrix(M_bb)
    cols = spec.slices()
    out = []
    for d in D:
        mi = m * (1 + d[cols["payload.mass"]][0])
        s = np.sqrt(1 + d[cols["payload.inertia"]])
        Ii = s[:, None] * inertia * s[None, :]
        ci = c + d[cols["payload.center_of_mass"]]
        out.append((mi, ci, Ii))
    return out


def test_payload_tolerances_reach_the_line_of_sight_through_the_rigid_body_mass(bench):
    # Each sample's RMS with its telescope mass, centre of mass and inertia equals a
    # full jitter analysis rebuilt on a superelement whose interface block carries that
    # rigid body (the modal part unchanged), to 1e-9; the rebuilt superelement's rigid
    # body is the sampled one.
    design, iso, a, psd = _setup(bench)
    red = ReducedLOS.from_analysis(a, psd, points=200)
    spec = UncertaintySpec(PAYLOAD_TOLERANCES, samples=3, outputs=("los",))
    nom = NominalDesign.from_design(design)
    task = MonteCarloTask(nom, spec, red)
    rng = np.random.default_rng(11)
    D = rng.normal(0.0, 1.0, (3, spec.dimension)) * 0.05
    got = evaluate_deviations(task, D)["rms_los_arcsec"]
    se = bench.superelement
    M_bb = se.mass[:6, :6]
    np.testing.assert_array_equal(red.rigid_mass, M_bb)
    k = nom.stiffness * (1 + D[:, spec.slices()["struts.stiffness"]])
    c0 = iso.struts.viscous_damping / nom.stiffness
    for i, (mi, ci, Ii) in enumerate(_sampled_mass(M_bb, spec, D)):
        M = np.array(se.mass)
        M[:6, :6] = M_bb - rigid_mass_matrix(*mass_properties_from_matrix(M_bb))
        M[:6, :6] += rigid_mass_matrix(mi, ci, Ii)
        rebuilt = replace(bench, superelement=replace(se, mass=M))
        m2, c2, I2 = mass_properties_from_matrix(rebuilt.superelement.mass[:6, :6])
        assert m2 == pytest.approx(mi, rel=1e-12)
        np.testing.assert_allclose(c2, ci, rtol=1e-10, atol=1e-14)
        np.testing.assert_allclose(I2, Ii, rtol=1e-10, atol=1e-14)
        iso_i = Isolator(
            Hexapod.from_joints(nom.payload_joints, nom.base_joints, nom.height),
            SpringDamper(k[i], c0 * k[i]),
        )
        expected = analysis_from_imported(rebuilt, {"optimal": iso_i})
        assert got[i] == pytest.approx(
            expected.random(psd, red.frequencies_hz).rms_arcsec["optimal"], rel=1e-9
        )
    assert np.ptp(got) > 1e-3 * got[0]  # the tolerances matter
    # the nominal sample is the nominal analysis
    assert nominal_outputs(task)["rms_los_arcsec"] == pytest.approx(
        a.random(psd, red.frequencies_hz).rms_arcsec["optimal"], rel=1e-9
    )
