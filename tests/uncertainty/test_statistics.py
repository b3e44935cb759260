"""The statistics against analytic values: perturbation theory, Sobol indices, Wilson."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import tolerances
from hexiso.core import closed_form as cf
from hexiso.core.geometry import nominal_jacobian
from hexiso.isolator.note import note_design
from hexiso.uncertainty.kernel import NominalDesign, batch_modes, perturbed
from hexiso.uncertainty.run import MonteCarloTask, design_sobol_indices, run_montecarlo
from hexiso.uncertainty.spec import Distribution, Requirement, UncertaintySpec, Variation
from hexiso.uncertainty.stats import (
    rank_correlations,
    requirement_probability,
    saltelli_indices,
    summary,
    wilson_interval,
)


def test_zero_deviation_is_the_design(cubic_nominal):
    # Note Table 5 through the design's own modes; h* from the closed form (Eq. 3).
    spec = tolerances(4)
    out = batch_modes(perturbed(cubic_nominal, spec, np.zeros((4, spec.dimension))))
    design = note_design("cubic")
    f = design.system().modes().frequencies_hz
    for i in range(6):
        np.testing.assert_allclose(out[f"f{i + 1}_hz"], f[i], rtol=1e-10)
    hstar = cf.compliance_center_height(cf.SymmetricDesign.of(design.hexapod))
    np.testing.assert_allclose(out["h_minus_hstar_m"], design.payload.com_height - hstar)
    np.testing.assert_allclose(out["kappa"], f[5] / f[0], rtol=1e-10)


def _modes(design):
    """Mass-normalised modes about O_P: lambda_i = omega_i^2 and Phi^T M Phi = I."""
    from scipy.linalg import eigh

    sysm = design.system()
    K, M = sysm.stiffness_matrix(), sysm.mass_matrix()
    lam, Phi = eigh(K, M)
    return lam, Phi


def test_frequencies_match_first_order_perturbation_theory(asymmetric_design):
    # d(omega_i^2) = phi_i^T dK phi_i (mass-normalised phi), dK = sum_s dk_s j_s^T j_s
    # (j_s the Jacobian row of strut s): a linear map of the strut deviations, so
    # sigma(omega_i^2)^2 = sum_s sigma_s^2 (j_s phi_i)^4. The mean carries the
    # second-order term sum_{j != i} E[(phi_j^T dK phi_i)^2] / (lambda_i - lambda_j) and
    # f = sqrt(lambda) / 2 pi its curvature; both are added to the prediction.
    rel = 0.005
    spec = UncertaintySpec(
        (Variation("struts.stiffness", Distribution("normal", rel, True), per_strut=True),),
        samples=16384,
        seed=11,
        chunk_size=4096,
    )
    res = run_montecarlo(MonteCarloTask(NominalDesign.from_design(asymmetric_design), spec))
    lam, Phi = _modes(asymmetric_design)
    h = asymmetric_design.hexapod
    J = nominal_jacobian(h.payload_joints[None], h.base_joints[None], np.array([h.height]))[0]
    k = asymmetric_design.stiffness
    s2 = (rel * k) ** 2  # variance of each strut's stiffness, (N/m)^2
    G = J @ Phi  # G[s, i] = j_s phi_i
    var_lam = (s2[:, None] * G**4).sum(axis=0)
    cross = (s2[:, None, None] * G[:, :, None] ** 2 * G[:, None, :] ** 2).sum(axis=0)
    gap = lam[:, None] - lam[None, :]
    np.fill_diagonal(gap, np.inf)
    mean_lam = lam + (cross / gap).sum(axis=1)
    two_pi = 2 * np.pi
    mean_f = (np.sqrt(mean_lam) - var_lam / (8 * lam**1.5)) / two_pi
    std_f = np.sqrt(var_lam) / (2 * np.sqrt(lam)) / two_pi
    n = res.samples
    for i in range(6):
        x = res.outputs[f"f{i + 1}_hz"]
        se_mean = std_f[i] / np.sqrt(n)
        se_std = std_f[i] / np.sqrt(2 * n)
        assert abs(x.mean() - mean_f[i]) < 4 * se_mean, (i, x.mean(), mean_f[i], se_mean)
        assert abs(x.std(ddof=1) - std_f[i]) < 4 * se_std + 0.01 * std_f[i], (i, x.std(), std_f[i])


def _ishigami(X):
    # Ishigami & Homma (1990), a = 7, b = 0.1, inputs uniform on [-pi, pi]
    return {"y": np.sin(X[:, 0]) + 7 * np.sin(X[:, 1]) ** 2 + 0.1 * X[:, 2] ** 4 * np.sin(X[:, 0])}


def test_sobol_indices_of_the_ishigami_function():
    # Analytic first-order indices (Saltelli et al. 2008, Global Sensitivity Analysis,
    # section 4.7): V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2, V1 = (1 + b pi^4/5)^2 / 2,
    # V2 = a^2/8, V3 = 0.
    a, b = 7.0, 0.1
    V = a**2 / 8 + b * np.pi**4 / 5 + b**2 * np.pi**8 / 18 + 0.5
    exact = np.array([0.5 * (1 + b * np.pi**4 / 5) ** 2, a**2 / 8, 0.0]) / V
    groups = [slice(0, 1), slice(1, 2), slice(2, 3)]
    S = saltelli_indices(_ishigami, lambda U: np.pi * (2 * U - 1), groups, 4096, seed=2)["y"]
    np.testing.assert_allclose(S, exact, atol=0.02)


def test_sobol_indices_of_a_linear_model_per_key(cubic_nominal):
    # A linear model y = sum_i c_i x_i of independent inputs has S_i = c_i^2 s_i^2 / sum.
    # Through the design path: f3 is the axial mode, f3^2 proportional to the sum of the
    # strut stiffnesses (kz / m), so to first order d(f3)/f3 = (mean dk/k - dm/m) / 2:
    # one common stiffness deviation (5 %) and the mass (2 %) share its variance as
    # 0.05^2 : 0.02^2.
    spec = UncertaintySpec(
        (
            Variation("struts.stiffness", Distribution("normal", 0.005, True)),
            Variation("payload.mass", Distribution("normal", 0.002, True)),
        ),
        samples=4096,
    )
    S = design_sobol_indices(MonteCarloTask(cubic_nominal, spec), 4096)["f3_hz"]
    total = 0.005**2 + 0.002**2
    assert S["struts.stiffness"] == pytest.approx(0.005**2 / total, abs=0.02)
    assert S["payload.mass"] == pytest.approx(0.002**2 / total, abs=0.02)


def test_summary_and_rank_correlations_of_known_samples():
    x = np.arange(1.0, 101.0)
    s = summary({"q": x})
    # numpy's linear percentile of 1..100: p = 1 + 99 q / 100
    assert s["percentiles"]["q"]["p50"] == pytest.approx(50.5)
    assert s["percentiles"]["q"]["p99"] == pytest.approx(99.01)
    assert s["std"]["q"] == pytest.approx(np.sqrt(100 * 101 / 12))  # n(n+1)/12, ddof = 1
    rho = rank_correlations({"a": x, "b": -(x**3)}, {"q": np.exp(x)})["q"]
    assert rho["a"] == pytest.approx(1.0) and rho["b"] == pytest.approx(-1.0)


@pytest.mark.parametrize(("k", "n"), [(0, 20), (7, 10), (950, 1000), (1000, 1000)])
def test_wilson_interval_bounds_solve_the_score_equation(k, n):
    # The Wilson bounds p0 are the roots of (p_hat - p0)^2 = z^2 p0 (1 - p0) / n (z = 1.96)
    z = 1.959963984540054
    lo, hi = wilson_interval(k, n)
    p = k / n
    for p0 in (lo, hi):
        assert (p - p0) ** 2 == pytest.approx(z**2 * p0 * (1 - p0) / n, abs=1e-12)
    assert lo <= p <= hi


def test_probability_of_meeting_the_requirements():
    out = {"kappa": np.array([1.0, 2.0, 3.0, 4.0]), "f1_hz": np.array([1.0, 1.0, 0.5, 1.0])}
    p = requirement_probability(
        out, [Requirement("kappa", maximum=3.5), Requirement("f1_hz", minimum=0.9)]
    )
    assert p is not None and p.probability == 0.5  # samples 1 and 2 only
    assert requirement_probability(out, []) is None
