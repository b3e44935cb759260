"""The rigid-body kernels of hexiso.core.frames (docs/theory.md, sections 2-3)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from hexiso.core.frames import (
    mass_properties_from_matrix,
    point_transport,
    rigid_body_basis,
    rigid_mass_matrix,
    skew,
)

FINITE = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
VEC = arrays(np.float64, (3,), elements=FINITE)
DETERMINISTIC = settings(derandomize=True, max_examples=100, deadline=None)


@DETERMINISTIC
@given(VEC, VEC)
def test_skew_is_the_cross_product(a, b):
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b), rtol=1e-14, atol=1e-12)
    np.testing.assert_array_equal(skew(a), -skew(a).T)


def test_skew_is_batched():
    v = np.arange(12.0).reshape(2, 2, 3)
    S = skew(v)
    assert S.shape == (2, 2, 3, 3)
    np.testing.assert_array_equal(S[1, 0], skew(v[1, 0]))


@DETERMINISTIC
@given(VEC, VEC, VEC)
def test_point_transport_is_v_plus_omega_cross_r(v, omega, r):
    twist = np.concatenate([v, omega])
    moved = point_transport(r) @ twist
    np.testing.assert_allclose(moved[:3], v + np.cross(omega, r), rtol=1e-13, atol=1e-11)
    np.testing.assert_array_equal(moved[3:], omega)


def test_rigid_body_basis_stacks_the_point_translations():
    r = np.array([[0.1, -0.2, 0.3], [1.0, 0.5, -0.4], [0.0, 0.0, 2.0]])
    B = rigid_body_basis(r)
    assert B.shape == (9, 6)
    twist = np.array([0.01, -0.02, 0.03, 0.4, -0.5, 0.6])
    expected = np.concatenate([twist[:3] + np.cross(twist[3:], ri) for ri in r])
    np.testing.assert_allclose(B @ twist, expected, rtol=1e-14, atol=1e-15)


def _body(seed: int) -> tuple[float, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(3, 3))
    return float(rng.uniform(1, 20)), rng.normal(size=3), A @ A.T + np.eye(3)


def test_rigid_mass_matrix_batched_equals_the_loop():
    bodies = [_body(s) for s in range(5)]
    m = np.array([b[0] for b in bodies])
    c = np.array([b[1] for b in bodies])
    inertia = np.array([b[2] for b in bodies])
    batched = rigid_mass_matrix(m, c, inertia)
    assert batched.shape == (5, 6, 6)
    for k, (mk, ck, Ik) in enumerate(bodies):
        np.testing.assert_array_equal(batched[k], rigid_mass_matrix(mk, ck, Ik))


def test_rigid_mass_matrix_is_the_kinetic_energy():
    # 2 T = m |v + omega x c|^2 + omega^T I_c omega for the twist (v, omega) at O.
    m, c, inertia = _body(7)
    v, omega = np.array([0.3, -0.1, 0.2]), np.array([-0.5, 0.7, 0.4])
    vc = v + np.cross(omega, c)
    two_T = m * vc @ vc + omega @ inertia @ omega
    q = np.concatenate([v, omega])
    assert q @ rigid_mass_matrix(m, c, inertia) @ q == pytest.approx(two_T, rel=1e-13)


@pytest.mark.parametrize("seed", range(4))
def test_mass_properties_from_matrix_is_the_inverse(seed):
    m, c, inertia = _body(seed)
    m2, c2, I2 = mass_properties_from_matrix(rigid_mass_matrix(m, c, inertia))
    assert m2 == pytest.approx(m, rel=1e-14)
    np.testing.assert_allclose(c2, c, rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(I2, inertia, rtol=1e-12, atol=1e-13)
