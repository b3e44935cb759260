"""Geometry: symmetric and cubic constructors, pose, struts, Jacobian."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hexiso import GeometryError, Hexapod, InputError
from hexiso.core.frames import skew
from hexiso.core.geometry import nominal_jacobian, rotation_matrix, symmetric_joints


def test_cubic_struts_are_mutually_orthogonal_in_parallel_pairs():
    # docs/theory.md, section 1: phi = 0, theta = 120 deg, R_P = R_B = R, H = R/sqrt(2)
    # gives a cube: struts mutually orthogonal, in three parallel pairs.
    hx = Hexapod.cubic(0.178)
    u = hx.unit_vectors()
    G = np.abs(u @ u.T)
    expected = np.zeros((6, 6))
    for i, j in [(0, 3), (1, 4), (2, 5)]:
        expected[i, j] = expected[j, i] = 1.0
    np.fill_diagonal(expected, 1.0)
    np.testing.assert_allclose(G, expected, atol=1e-12)
    assert hx.height == pytest.approx(0.178 / math.sqrt(2), rel=1e-12)
    assert hx.height == pytest.approx(0.1259, abs=5e-5)  # note Table 4 prints 0.1259 m


def test_cubic_from_edge_matches_from_radius():
    edge = 0.2
    a = Hexapod.cubic(edge=edge)
    np.testing.assert_allclose(a.strut_lengths(), edge, rtol=1e-12)  # struts are cube edges
    b = Hexapod.cubic(edge * math.sqrt(2 / 3))
    np.testing.assert_allclose(a.payload_joints, b.payload_joints, atol=1e-15)


def test_cubic_needs_exactly_one_size():
    with pytest.raises(InputError, match="exactly one"):
        Hexapod.cubic()
    with pytest.raises(InputError, match="exactly one"):
        Hexapod.cubic(0.1, edge=0.1)


def test_symmetric_joint_layout():
    hx = Hexapod.symmetric(0.178, 0.2, 40.0, 140.0, 0.1)
    angles_p = np.degrees(np.arctan2(hx.payload_joints[:, 1], hx.payload_joints[:, 0])) % 360
    angles_b = np.degrees(np.arctan2(hx.base_joints[:, 1], hx.base_joints[:, 0])) % 360
    np.testing.assert_allclose(angles_p, [340, 20, 100, 140, 220, 260], atol=1e-9)
    np.testing.assert_allclose(angles_b, [290, 70, 50, 190, 170, 310], atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(hx.payload_joints, axis=1), 0.178)
    np.testing.assert_allclose(np.linalg.norm(hx.base_joints, axis=1), 0.2)
    # Mirror pairing: the strut length squared is D^2 + H^2 (docs/theory.md, section 1).
    beta = math.radians(50.0)
    D2 = 0.178**2 + 0.2**2 - 2 * 0.178 * 0.2 * math.cos(beta)
    np.testing.assert_allclose(hx.strut_lengths() ** 2, D2 + 0.01, rtol=1e-12)


def test_rotation_matrix_is_rz_ry_rx():
    g, b, a = 0.3, -0.2, 1.1
    Rx = np.array([[1, 0, 0], [0, math.cos(g), -math.sin(g)], [0, math.sin(g), math.cos(g)]])
    Ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    Rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
    np.testing.assert_allclose(rotation_matrix(g, b, a), Rz @ Ry @ Rx, atol=1e-15)
    # The corrected element (2, 3) of the Appendix (docs/theory.md, section 0).
    R = rotation_matrix(g, b, a)
    assert R[1, 2] == pytest.approx(
        math.sin(a) * math.sin(b) * math.cos(g) - math.cos(a) * math.sin(g)
    )


def test_skew_is_cross_product():
    a, b = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.7, -1.2])
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b))


def test_zero_pose_change_gives_nominal_jacobian(cubic_hexapod):
    np.testing.assert_array_equal(
        cubic_hexapod.jacobian(cubic_hexapod.nominal_pose), cubic_hexapod.jacobian()
    )


def test_jacobian_is_derivative_of_strut_lengths():
    # J maps the twist (velocity of O_P, angular velocity, in {B}) to elongation rates.
    hx = Hexapod.symmetric(0.15, 0.22, 20.0, 100.0, 0.12)
    pose = np.array([0.003, -0.002, 0.121, 0.02, -0.01, 0.03])
    J = hx.jacobian(pose)
    R0 = rotation_matrix(*pose[3:])
    eps = 1e-7
    for j in range(6):
        dt = np.zeros(3)
        w = np.zeros(3)
        if j < 3:
            dt[j] = eps
        else:
            w[j - 3] = eps

        def lengths(sign, dt=dt, w=w):
            # Rotate {P} by a small rotation about the {B} axes: R = exp(skew(w)) R0.
            W = skew(sign * w)
            Rw = np.eye(3) + W + W @ W / 2
            s = pose[:3] + sign * dt + hx.payload_joints @ (Rw @ R0).T - hx.base_joints
            return np.linalg.norm(s, axis=1)

        numeric = (lengths(1) - lengths(-1)) / (2 * eps)
        np.testing.assert_allclose(J[:, j], numeric, rtol=1e-6, atol=1e-9)


def test_reference_point_changes_only_rotational_arms(cubic_hexapod):
    r = np.array([0.01, -0.02, 0.05])
    J0 = cubic_hexapod.jacobian()
    J1 = cubic_hexapod.jacobian(reference_point=r)
    np.testing.assert_allclose(J1[:, :3], J0[:, :3])
    # Twist transport: v_P = v_r + w x (P - r)  =>  J_r = J_P T with T = [[I, -skew(-r)], ...]
    T = np.eye(6)
    T[:3, 3:] = -skew(-r)
    np.testing.assert_allclose(J1, J0 @ T, atol=1e-14)


@settings(max_examples=50, deadline=None, derandomize=True)
@given(
    rp=st.floats(0.05, 0.5),
    rb=st.floats(0.05, 0.5),
    phi=st.floats(0.0, 60.0),
    dtheta=st.floats(10.0, 110.0),
    H=st.floats(0.05, 0.6),
)
def test_rotating_joints_by_120_deg_leaves_struts_unchanged(rp, rb, phi, dtheta, H):
    hx = Hexapod.symmetric(rp, rb, phi, min(phi + dtheta, 180.0), H)
    R = rotation_matrix(0, 0, 2 * math.pi / 3)
    rot = Hexapod.from_joints(hx.payload_joints @ R.T, hx.base_joints @ R.T, H)
    np.testing.assert_allclose(np.sort(rot.strut_lengths()), np.sort(hx.strut_lengths()))


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"payload_radius": 0.0}, "payload_radius"),
        ({"payload_radius": -0.1}, "payload_radius"),
        ({"base_radius": 0.0}, "base_radius"),
        ({"height": 0.0}, "height"),
        ({"height": -0.1}, "height"),
        ({"height": float("nan")}, "height"),
        ({"payload_radius": float("inf")}, "payload_radius"),
        ({"payload_pair_angle_deg": -1.0}, "payload_pair_angle_deg"),
        ({"base_pair_angle_deg": 200.0}, "base_pair_angle_deg"),
        (
            {"base_radius": 0.178, "payload_pair_angle_deg": 40.0, "base_pair_angle_deg": 40.0},
            "base_pair_angle_deg",
        ),
        ({"payload_radius": "0.178"}, "payload_radius"),
    ],
)
def test_bad_symmetric_input(kwargs, field):
    args = {
        "payload_radius": 0.178,
        "base_radius": 0.2,
        "payload_pair_angle_deg": 0.0,
        "base_pair_angle_deg": 120.0,
        "height": 0.1,
    }
    args.update(kwargs)
    with pytest.raises(InputError) as exc:
        Hexapod.symmetric(**args)
    assert exc.value.field == field
    assert field in str(exc.value)


def test_bad_joint_arrays():
    good = Hexapod.cubic(0.178)
    with pytest.raises(InputError, match=r"shape \(6, 3\)"):
        Hexapod.from_joints(good.payload_joints[:5], good.base_joints, 0.1)
    with pytest.raises(InputError, match="payload_joints"):
        Hexapod.from_joints([[0, 0]] * 6, good.base_joints, 0.1)
    bad = good.payload_joints.copy()
    bad[0, 0] = np.nan
    with pytest.raises(InputError, match="finite"):
        Hexapod.from_joints(bad, good.base_joints, 0.1)


def test_duplicate_strut_is_singular():
    good = Hexapod.symmetric(0.178, 0.2, 10.0, 100.0, 0.1)
    p = good.payload_joints.copy()
    b = good.base_joints.copy()
    p[1], b[1] = p[0], b[0]
    with pytest.raises(GeometryError, match="distinct struts"):
        Hexapod.from_joints(p, b, 0.1)


def test_zero_length_strut_is_rejected():
    good = Hexapod.symmetric(0.178, 0.2, 10.0, 100.0, 0.1)
    b = good.base_joints.copy()
    b[2] = good.payload_joints[2] + [0, 0, 0.1]
    with pytest.raises(GeometryError, match="non-zero length"):
        Hexapod.from_joints(good.payload_joints, b, 0.1)


def test_rank_deficient_jacobian_is_rejected():
    # All struts vertical (theta = phi with R_P = R_B) is caught by name in symmetric();
    # in the general form it is caught by the rank check.
    p = Hexapod.symmetric(0.178, 0.178, 20.0, 40.0, 0.1).payload_joints
    with pytest.raises(GeometryError, match="rank"):
        Hexapod.from_joints(p, p, 0.1)


def test_condition_limit_is_stated():
    # A nearly vertical hexapod: theta - phi = 1e-9 deg makes the rz stiffness vanish.
    with pytest.raises(GeometryError, match="condition number"):
        Hexapod.symmetric(0.178, 0.178, 20.0, 20.0 + 1e-9, 0.1)


def test_batched_symmetric_joints_and_jacobian_equal_one_hexapod_each():
    # One batched call over (2, 3) designs equals Hexapod.symmetric / .jacobian per design.
    rng = np.random.default_rng(2)
    rp, rb, H = rng.uniform(0.1, 0.5, (3, 2, 3))
    phi, theta = rng.uniform(0.0, 60.0, (2, 3)), rng.uniform(70.0, 180.0, (2, 3))
    p, b = symmetric_joints(rp, rb, np.radians(phi), np.radians(theta))
    J = nominal_jacobian(p, b, H)
    assert p.shape == b.shape == (2, 3, 6, 3) and J.shape == (2, 3, 6, 6)
    for i, j in np.ndindex(2, 3):
        hx = Hexapod.symmetric(rp[i, j], rb[i, j], phi[i, j], theta[i, j], H[i, j])
        np.testing.assert_array_equal(p[i, j], hx.payload_joints)
        np.testing.assert_array_equal(b[i, j], hx.base_joints)
        np.testing.assert_allclose(J[i, j], hx.jacobian(), rtol=0, atol=1e-15)
