"""System matrices and modes of the rigid-payload isolator; note Table 5."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hexiso import Hexapod, InputError, IsolationSystem, RigidPayload, modes
from hexiso.core.frames import skew
from hexiso.core.geometry import rotation_matrix
from hexiso.core.modal import subspace_angle

# Note Table 5 (cubic design, Table 4): natural frequencies, Hz.
TABLE5_HZ = [1.00, 1.00, 1.59, 2.34, 2.34, 2.90]


def test_reference_payload_consistent_with_table5_frequencies(cubic_system):
    """Consistency check, not a validation: the reference payload's mass properties are
    derived from note Tables 4 and 5 (docs/theory.md, section 6),
    so the cubic design with it must give back the Table 5 frequencies."""
    f = cubic_system.modes().frequencies_hz
    np.testing.assert_allclose(f, TABLE5_HZ, atol=0.005)


def test_cubic_design_stiffness_matrix_reference_values(cubic_system):
    # docs/theory.md, section 6: the stiffness of the cubic
    # design about O_P.
    K = cubic_system.stiffness_matrix()
    ref = {
        (0, 0): 1419.74,
        (1, 1): 1419.74,
        (2, 2): 1420.53,
        (3, 3): 22.504,
        (4, 4): 22.504,
        (5, 5): 67.474,
    }
    for (i, j), v in ref.items():
        assert K[i, j] == pytest.approx(v, rel=1e-4)
    assert abs(K[0, 4]) == pytest.approx(89.372, rel=1e-4)
    assert abs(K[1, 3]) == pytest.approx(89.372, rel=1e-4)


def test_reference_payload_consistent_with_table5_mode_shape_couplings(cubic_system):
    """Consistency check, not a validation: the reference payload is derived from note
    Table 5 (docs/theory.md, section 6), so the cubic design with
    it must give back the Table 5 mode-shape couplings."""
    # Note Table 5: mode 1 [0, -0.13, 0, 1, 0.01, 0], mode 4 [0, 0.12, 0, 1, 0, 0]
    # (about 0.13 m/rad in the first pair, 0.12 in the second). The pairs are
    # degenerate, so compare the invariant translation/rotation ratio.
    m = cubic_system.modes()
    U = m.shapes_eq15
    for pair, coupling in (((0, 1), 0.13), ((3, 4), 0.12)):
        for j in pair:
            trans = np.linalg.norm(U[:3, j])
            rot = np.linalg.norm(U[3:, j])
            assert trans / rot == pytest.approx(coupling, abs=0.005)
    assert m.dominant_dof[2] == "z" and m.dominant_dof[5] == "rz"
    np.testing.assert_allclose(U[:, 2], [0, 0, 1, 0, 0, 0], atol=1e-9)
    np.testing.assert_allclose(U[:, 5], [0, 0, 0, 0, 0, 1], atol=1e-9)


def test_mode_shapes_are_mass_normalised(cubic_system):
    M, K, _ = cubic_system.matrices()
    m = cubic_system.modes()
    V = m.shapes
    np.testing.assert_allclose(V.T @ M @ V, np.eye(6), atol=1e-10)
    np.testing.assert_allclose(V.T @ K @ V, np.diag(m.omega**2), atol=1e-8)
    # Eq. 15 scaling: largest-magnitude component +1.
    assert np.all(np.isclose(np.max(m.shapes_eq15, axis=0), 1.0))
    assert np.all(np.max(np.abs(m.shapes_eq15), axis=0) <= 1.0 + 1e-12)


@st.composite
def systems(draw):
    rp, rb = draw(st.floats(0.05, 0.4)), draw(st.floats(0.05, 0.4))
    phi = draw(st.floats(0.0, 60.0))
    theta = phi + draw(st.floats(10.0, 110.0))
    H = draw(st.floats(0.05, 0.5))
    com = [draw(st.floats(-0.05, 0.05)), draw(st.floats(-0.05, 0.05)), draw(st.floats(-0.2, 0.3))]
    a, b = draw(st.floats(0.05, 1.0)), draw(st.floats(0.05, 1.0))
    c = draw(st.floats(abs(a - b) + 0.01, a + b - 0.01))
    rot = rotation_matrix(*[draw(st.floats(-1.0, 1.0)) for _ in range(3)])
    inertia = rot @ np.diag([a, b, c]) @ rot.T
    k = [draw(st.floats(200.0, 5000.0)) for _ in range(6)]
    return IsolationSystem(
        Hexapod.symmetric(rp, rb, phi, theta, H),
        RigidPayload(draw(st.floats(1.0, 50.0)), com, inertia),
        k,
    )


@settings(max_examples=60, deadline=None)
@given(systems())
def test_stiffness_is_symmetric_positive_semidefinite(system):
    K = system.stiffness_matrix()
    np.testing.assert_allclose(K, K.T, atol=1e-12 * np.max(np.abs(K)))
    assert np.min(np.linalg.eigvalsh(K)) >= -1e-10 * np.max(np.abs(K))


@settings(max_examples=60, deadline=None)
@given(systems(), st.lists(st.floats(-0.3, 0.3), min_size=3, max_size=3))
def test_reference_point_move_is_a_congruence(system, r):
    # docs/theory.md, sections 2-3: moving the reference point is
    # a congruence transform of K, C and M: X_r = T^T X_P T, and the natural frequencies
    # do not change.
    r = np.array(r)
    T = np.eye(6)
    T[:3, 3:] = skew(r)  # v_P = v_r + w x (P - r) = v_r + skew(r) w  (P - r = -r)
    M0, K0, _ = system.matrices()
    M1, K1, _ = system.matrices(reference_point=r)
    np.testing.assert_allclose(K1, T.T @ K0 @ T, atol=1e-9 * np.max(np.abs(K0)))
    np.testing.assert_allclose(M1, T.T @ M0 @ T, atol=1e-12 * np.max(np.abs(M0)))
    # The round-off of a generalised eigenvalue is about eps * lambda_max, so frequency j
    # is resolved to a relative ~ eps (f_max / f_j)^2 / 2: strict at 1e-9 for a
    # well-spread design, looser only for the low modes of a badly spread one (kappa 2450
    # gives 1.3e-9 on the lowest mode).
    f0 = system.modes().frequencies_hz
    bound = 1e-9 + 4 * np.finfo(float).eps * (f0[-1] / f0) ** 2
    f1 = system.modes(reference_point=r).frequencies_hz
    assert np.all(np.abs(f1 - f0) <= bound * f0), (f1 - f0) / f0


@settings(max_examples=40, deadline=None)
@given(systems())
def test_rotating_every_joint_by_120_deg_leaves_frequencies(system):
    hx = system.hexapod
    R = rotation_matrix(0.0, 0.0, 2 * math.pi / 3)
    rot = Hexapod.from_joints(hx.payload_joints @ R.T, hx.base_joints @ R.T, hx.height)
    # Equal struts: the rotation permutes struts; the payload stays as it is.
    pl = system.payload
    k = np.full(6, system.stiffness[0])
    a = IsolationSystem(hx, pl, k).modes().frequencies_hz
    b = IsolationSystem(rot, pl, k).modes().frequencies_hz
    # Rotating the joints about z is the same as rotating the payload by -120 deg.
    pl_rot = RigidPayload(pl.mass, R.T @ pl.center_of_mass, R.T @ pl.inertia @ R)
    c = IsolationSystem(hx, pl_rot, k).modes().frequencies_hz
    np.testing.assert_allclose(b, c, rtol=1e-9)
    if np.allclose(pl.center_of_mass[:2], 0) and np.allclose(
        pl.inertia[:2, :2], pl.inertia[0, 0] * np.eye(2)
    ):
        np.testing.assert_allclose(a, b, rtol=1e-9)


def test_rotating_symmetric_design_by_120_deg_leaves_frequencies(cubic_system):
    hx = cubic_system.hexapod
    R = rotation_matrix(0.0, 0.0, 2 * math.pi / 3)
    rot = Hexapod.from_joints(hx.payload_joints @ R.T, hx.base_joints @ R.T, hx.height)
    a = cubic_system.modes().frequencies_hz
    b = IsolationSystem(rot, cubic_system.payload, 710.0).modes().frequencies_hz
    np.testing.assert_allclose(a, b, rtol=1e-12)


def test_pose_change_of_zero_returns_nominal(cubic_system):
    hx = cubic_system.hexapod
    np.testing.assert_array_equal(
        cubic_system.stiffness_matrix(pose=hx.nominal_pose), cubic_system.stiffness_matrix()
    )


def test_per_strut_stiffness_and_damping():
    hx = Hexapod.symmetric(0.178, 0.2, 10.0, 110.0, 0.1)
    pl = RigidPayload(10.0, [0, 0, 0.05], [0.1, 0.12, 0.15])
    k = np.array([500.0, 600, 700, 800, 900, 1000])
    c = np.array([1.0, 2, 3, 4, 5, 6])
    s = IsolationSystem(hx, pl, k, c)
    J = hx.jacobian()
    np.testing.assert_allclose(s.stiffness_matrix(), J.T @ np.diag(k) @ J)
    np.testing.assert_allclose(s.damping_matrix(), J.T @ np.diag(c) @ J)
    assert s.compliance_center_height is not None


def test_proportional_damping_ratios(cubic_hexapod, reference_payload):
    # Equal struts: C = (c/k) K, so zeta_j = c omega_j / (2 k) exactly.
    k, c = 710.0, 20.0
    s = IsolationSystem(cubic_hexapod, reference_payload, k, c)
    m = s.modes()
    np.testing.assert_allclose(m.damping_ratios, c * m.omega / (2 * k), rtol=1e-8)
    np.testing.assert_allclose(
        m.damped_frequencies_hz, m.frequencies_hz * np.sqrt(1 - m.damping_ratios**2), rtol=1e-8
    )


def test_overdamped_mode_reports_zero_damped_frequency():
    K = np.diag([1.0, 100.0])
    M = np.eye(2)
    C = np.diag([10.0, 0.1])  # mode 1: zeta = 5 (overdamped); mode 2: zeta = 0.005
    m = modes(K, M, C)
    assert m.damping_ratios[0] == pytest.approx(5.0)
    assert m.damped_frequencies_hz[0] == 0.0
    assert m.damping_ratios[1] == pytest.approx(0.005)


def test_degenerate_pairs_have_canonical_basis(cubic_system):
    # Build the same system with joints rotated by 120 deg: same spectrum, and the
    # degenerate-pair subspaces coincide (compared by subspace angle, not componentwise).
    hx = cubic_system.hexapod
    R = rotation_matrix(0.0, 0.0, 2 * math.pi / 3)
    rot = Hexapod.from_joints(hx.payload_joints @ R.T, hx.base_joints @ R.T, hx.height)
    a = cubic_system.modes().shapes
    b = IsolationSystem(rot, cubic_system.payload, 710.0).modes().shapes
    for pair in ((0, 1), (3, 4)):
        assert subspace_angle(a[:, pair], b[:, pair]) < 1e-8
    # The canonical basis makes the shapes identical, too.
    np.testing.assert_allclose(np.abs(a), np.abs(b), atol=1e-8)


def test_modes_rejects_bad_matrices():
    with pytest.raises(InputError, match="square"):
        modes(np.ones((2, 3)), np.eye(2))
    with pytest.raises(InputError, match="symmetric"):
        modes(np.array([[1.0, 2.0], [0.0, 1.0]]), np.eye(2))
    with pytest.raises(InputError, match="positive definite"):
        modes(np.eye(2), np.diag([1.0, -1.0]))
    with pytest.raises(InputError, match="finite"):
        modes(np.diag([1.0, np.nan]), np.eye(2))


@pytest.mark.parametrize(
    ("k", "c", "field"),
    [
        (-1.0, 0.0, "stiffness"),
        (0.0, 0.0, "stiffness"),
        ([700.0] * 5, 0.0, "stiffness"),
        (float("nan"), 0.0, "stiffness"),
        (710.0, -1.0, "damping"),
        (710.0, [1.0] * 7, "damping"),
        (True, 0.0, "stiffness"),
    ],
)
def test_bad_strut_values(cubic_hexapod, reference_payload, k, c, field):
    with pytest.raises(InputError) as exc:
        IsolationSystem(cubic_hexapod, reference_payload, k, c)
    assert exc.value.field == field
