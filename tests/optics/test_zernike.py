"""Zernike polynomials and the deformation of a mirror as Zernike terms.

The polynomials against prysm's (an independent implementation, a test-only dependency)
for j = 1..36; terms imposed analytically on the built-in primary's surface nodes (the CI
mesh) recovered jointly; a rigid-body motion of the mirror leaving no deformation.
"""

from __future__ import annotations

import numpy as np
import pytest

from hexiso.errors import InputError
from hexiso.optics.wavefront import SurfaceZernike, conic_slope
from hexiso.optics.zernike import ZernikeFit, noll_to_nm, zernike, zernike_basis
from hexiso.telescope.prescription import conic_sag


def test_the_polynomials_are_prysms_to_1e_12() -> None:
    prysm = pytest.importorskip("prysm.polynomials")
    rng = np.random.default_rng(0)
    rho, theta = rng.uniform(0.0, 1.0, 2000), rng.uniform(-np.pi, np.pi, 2000)
    for j in range(1, 37):
        n, m = prysm.noll_to_nm(j)
        assert noll_to_nm(j) == (n, m)
        want = prysm.zernike_nm(n, m, rho, theta, norm=True)
        np.testing.assert_allclose(zernike(j, rho, theta), want, rtol=0, atol=1e-12)


def test_the_polynomials_are_orthonormal_on_the_disk() -> None:
    """Gauss-Legendre in rho^2 (exact for the polynomials' products up to n = 8) and the
    trapezoidal rule in theta (exact for the trigonometric products)."""
    t, w = np.polynomial.legendre.leggauss(12)
    rho = np.sqrt((t + 1) / 2)  # u = rho^2 uniform on [0, 1]: d(area) = pi du dtheta / (2 pi)
    theta = np.linspace(0.0, 2 * np.pi, 40, endpoint=False)
    R, T = np.meshgrid(rho, theta, indexing="ij")
    W = (w / 2)[:, None] * np.full(theta.size, 1.0 / theta.size)[None, :]
    B = zernike_basis(45, (R * np.cos(T)).ravel(), (R * np.sin(T)).ravel(), 1.0)
    G = B.T @ (W.ravel()[:, None] * B)
    np.testing.assert_allclose(G, np.eye(45), atol=1e-12)


@pytest.fixture(scope="module")
def primary(telescope_model):
    """The built-in primary's reflecting-surface nodes about its vertex, their areas and
    its prescription."""
    d = telescope_model.design
    p = d.prescription
    nodes = telescope_model.node_sets["m1_surface"]
    X = np.array(telescope_model.mesh.nodes[nodes], float)
    X[:, 2] -= d.m1_vertex_z
    return X, np.asarray(telescope_model.node_weights["m1_surface"]), p, d.m1_outer_radius


def test_the_nodes_lie_on_the_prescription(primary) -> None:
    X, _, p, _ = primary
    r = np.hypot(X[:, 0], X[:, 1])
    np.testing.assert_allclose(X[:, 2], conic_sag(r, p.primary_radius, p.primary_conic), atol=1e-9)


def test_terms_imposed_on_the_primary_are_recovered_jointly(primary) -> None:
    X, w, _, outer = primary
    fit = ZernikeFit(X[:, 0], X[:, 1], w, outer, 21)
    a = np.random.default_rng(1).normal(size=21) * 1e-8  # m
    s = zernike_basis(21, X[:, 0], X[:, 1], outer) @ a
    np.testing.assert_allclose(fit.coefficients(s), a, rtol=0, atol=1e-10 * np.abs(a).max())
    assert fit.residual_rms(s) < 1e-12 * np.abs(a).max()


def test_a_rigid_motion_of_the_mirror_leaves_no_deformation(primary) -> None:
    X, w, p, outer = primary
    surf = SurfaceZernike(X, w, p.primary_radius, p.primary_conic, outer, terms=36)
    from hexiso.optics.surface_fit import rigid_body_basis

    T = np.array([1e-5, -2e-5, 3e-5, 2e-5, -1e-5, 4e-5])  # m, rad
    d = rigid_body_basis(X) @ T
    amplitude = np.abs(d).max()
    assert np.abs(surf.coefficients(d)).max() < 1e-12 * amplitude
    assert surf.rms(d) < 1e-12 * amplitude


def test_an_axial_bump_is_its_sag_and_a_lateral_shift_its_slope(primary) -> None:
    """Displacements along the axis of the deformation's shape are its sag error; the
    same shape across the axis (radially outward) is minus the slope times it. A trefoil
    has no rigid-body part (each of the six motions' weights integrates cos 3 theta
    against cos, sin theta or 1 to zero), so the fit removes nothing but round-off."""
    X, w, p, outer = primary
    surf = SurfaceZernike(X, w, p.primary_radius, p.primary_conic, outer, terms=36)
    r = np.hypot(X[:, 0], X[:, 1])
    bump = 1e-8 * np.cos(3 * np.arctan2(X[:, 1], X[:, 0])) * (r / outer) ** 3  # trefoil
    d = np.zeros_like(X)
    d[:, 2] = bump
    c = surf.coefficients(d.ravel())
    assert abs(c[9]) == pytest.approx(1e-8 / np.sqrt(8), rel=1e-6)  # Z10 = sqrt(8) rho^3 cos 3t
    lateral = np.zeros_like(X)
    lateral[:, 0], lateral[:, 1] = bump * X[:, 0] / r, bump * X[:, 1] / r
    e = surf.error_of(lateral.ravel())
    slope = conic_slope(r, p.primary_radius, p.primary_conic)
    np.testing.assert_allclose(e, -slope * bump, rtol=0, atol=1e-6 * 1e-8)


def test_bad_fits_are_refused() -> None:
    with pytest.raises(InputError) as err:
        ZernikeFit(np.zeros(3), np.zeros(3), np.ones(3), 1.0, 6)
    assert err.value.field == "zernike terms"
    with pytest.raises(InputError):
        noll_to_nm(0)
