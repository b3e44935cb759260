"""Line-of-sight sensitivity (note Eq. 19), rigid-body fit and load cases (docs/jitter.md,
sections "From structure to line of sight" and "Load cases")."""

from __future__ import annotations

import numpy as np
import pytest

from hexiso import InputError
from hexiso.core.geometry import rotation_matrix
from hexiso.optics.loadcases import frequency_grid, note_load_cases
from hexiso.optics.sensitivity import (
    CassegrainOptics,
    first_order_sensitivity,
    trace_image,
    traced_sensitivity,
)
from hexiso.optics.surface_fit import fit_matrix, rigid_body_basis, tributary_areas
from hexiso.telescope.prescription import DEFAULT_PRESCRIPTION
from hexiso.units import MILLI_G


@pytest.fixture(scope="module")
def optics():
    # Default prescription: f1 = 360 mm, m = 4, d = 250 mm, aperture 300 mm.
    return CassegrainOptics.from_prescription(DEFAULT_PRESCRIPTION)


def _rigid_motions(optics, rotation, translation=(0.0, 0.0, 0.0)):
    """Each optic's [T, R] about its own vertex for one rigid motion of the whole."""
    th = np.asarray(rotation, float)
    t = np.asarray(translation, float)
    return np.array([np.concatenate([t + np.cross(th, v), th]) for v in optics.vertices])


def test_first_order_coefficients(optics):
    # docs/jitter.md, "From structure to line of sight": M1 decenter m, M1 tilt 2f,
    # M2 decenter 1 - m, M2 tilt 2q,
    # detector decenter -1 (m = 4, f = 1.44 m, q = 0.44 m).
    L = first_order_sensitivity(optics)
    assert L[0, 0] == pytest.approx(4.0)
    assert abs(L[0, 4]) == pytest.approx(2 * 1.44)
    assert L[0, 6] == pytest.approx(1 - 4.0)
    assert abs(L[0, 10]) == pytest.approx(2 * 0.44)
    assert L[0, 12] == pytest.approx(-1.0)
    # Piston, despace and rotation about the axis do not move an on-axis image.
    for optic in range(3):
        assert np.all(L[:, 6 * optic + 2] == 0) and np.all(L[:, 6 * optic + 5] == 0)


def test_paraxial_ray_trace_reproduces_first_order(optics):
    # Exact check: real conic mirrors, a thin paraxial ring of rays, finite differences.
    L = first_order_sensitivity(optics)
    Lt = traced_sensitivity(optics, rays="paraxial", step=1e-6)
    np.testing.assert_allclose(Lt, L, atol=1e-5 * np.max(np.abs(L)))


def test_full_aperture_centroid_close_to_first_order(optics):
    # The full-aperture spot centroid includes the coma of the perturbed system; it stays
    # within 10 % of the first-order coefficients (docs/validation.md gives the numbers).
    L = first_order_sensitivity(optics)
    Lf = traced_sensitivity(optics, rays="full", step=1e-6)
    big = np.abs(L) > 0.1
    np.testing.assert_allclose(Lf[big], L[big], rtol=0.1)
    assert np.all(np.abs(Lf[~big]) < 1e-4)


def test_nominal_image_on_axis(optics):
    np.testing.assert_allclose(trace_image(optics), 0.0, atol=1e-12)


@pytest.mark.parametrize("translation", [(1e-3, 0, 0), (0, -2e-3, 0), (1e-3, 1e-3, 5e-4)])
def test_common_translation_does_not_move_image(optics, translation):
    # docs/jitter.md, "From structure to line of sight", first rigid-body check.
    T = _rigid_motions(optics, (0, 0, 0), translation)
    assert np.allclose(first_order_sensitivity(optics) @ T.ravel(), 0.0, atol=1e-15)
    np.testing.assert_allclose(trace_image(optics, T), 0.0, atol=1e-12)


@pytest.mark.parametrize("axis", [0, 1])
def test_common_rotation_moves_image_by_efl_times_angle(optics, axis):
    # docs/jitter.md, "From structure to line of sight", second check: rotate
    # everything by e about an axis normal to
    # the optical axis; the line of sight turns by e, the image moves by EFL * e.
    e = 1e-6
    rot = np.zeros(3)
    rot[axis] = e
    T = _rigid_motions(optics, rot)
    shift = first_order_sensitivity(optics) @ T.ravel()
    assert np.linalg.norm(shift) == pytest.approx(optics.efl * e, rel=1e-12)
    # The ray trace agrees: rotating the telescope by e is rotating the star by -e.
    R = rotation_matrix(*(-rot))
    star = R @ np.array([0.0, 0.0, -1.0])
    traced = trace_image(optics, rays="paraxial", star_direction=star)
    np.testing.assert_allclose(traced, shift, rtol=1e-4, atol=1e-14)


def test_fit_recovers_rigid_motion_exactly():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(40, 3)) * [0.1, 0.1, 0.01]
    w = rng.uniform(0.5, 2.0, 40)
    ref = np.array([0.0, 0.0, 0.2])
    T = np.array([1e-6, -2e-6, 3e-7, 4e-6, -1e-6, 2e-6])
    d = rigid_body_basis(X, ref) @ T
    F = fit_matrix(X, w, ref)
    np.testing.assert_allclose(F @ d, T, rtol=1e-10, atol=1e-18)


def test_fit_ignores_deformation_orthogonal_to_rigid_motion():
    # A symmetric "astigmatic" dz pattern on a ring has no rigid-body component.
    a = np.linspace(0, 2 * np.pi, 36, endpoint=False)
    X = np.column_stack([np.cos(a), np.sin(a), np.zeros_like(a)]) * 0.1
    d = np.zeros((36, 3))
    d[:, 2] = 1e-6 * np.cos(2 * a)
    T = fit_matrix(X, np.ones(36)) @ d.ravel()
    np.testing.assert_allclose(T, 0.0, atol=1e-18)


def test_fit_matches_note_eq16_basis():
    # Note Eq. 16: dx = Tx + z Ry - y Rz; dy = Ty - z Rx + x Rz; dz = Tz + y Rx - x Ry.
    x, y, z = 0.3, -0.2, 0.1
    A = rigid_body_basis([[x, y, z]])
    T = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    np.testing.assert_allclose(A @ T, [1 + z * 5 - y * 6, 2 - z * 4 + x * 6, 3 + y * 4 - x * 5])
    # and it is the rigid motion v + theta x r:
    np.testing.assert_allclose(A @ T, T[:3] + np.cross(T[3:], [x, y, z]))


def test_fit_rejects_degenerate_input():
    with pytest.raises(InputError, match="non-collinear"):
        fit_matrix([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [1, 1, 1])
    with pytest.raises(InputError, match="weights"):
        fit_matrix([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [1, -1, 1])


def test_tributary_areas_sum_to_area():
    P = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    T = np.array([[0, 1, 2], [0, 2, 3]])
    a = tributary_areas(P, T)
    assert a.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(a, [1 / 3, 1 / 6, 1 / 3, 1 / 6])


def test_note_load_cases():
    # Note Table 3: 1 mg translations, angular cases at 1e-6 rad/s^2 (docs/jitter.md, "Load cases").
    cases = note_load_cases()
    assert [c.name for c in cases] == ["tx", "ty", "tz", "rx", "ry", "rz"]
    assert cases[0].amplitude == pytest.approx(MILLI_G) == pytest.approx(9.80665e-3)
    assert cases[3].amplitude == 1e-6 and cases[3].unit == "rad/s^2"
    with pytest.raises(InputError, match="load_case"):
        note_load_cases(names=["tw"])
    with pytest.raises(InputError, match="angular"):
        note_load_cases(angular=-1.0)


def test_frequency_grid_refines_resonances():
    f = frequency_grid(0.1, 1000.0, 200, resonances_hz=[1.234, 285.0], damping_ratios=0.005)
    assert f[0] == pytest.approx(0.1) and f[-1] == pytest.approx(1000.0)
    assert 1.234 in f and 285.0 in f
    assert np.all(np.diff(f) > 0)
    near = f[(f > 285 * 0.965) & (f < 285 * 1.035)]  # +/- 3 half-power bandwidths
    assert near.size >= 21
    for bad in ({"fmin": 0.0}, {"fmax": 0.05}, {"points": 1}):
        args = {"fmin": 0.1, "fmax": 1000.0, "points": 10} | bad
        with pytest.raises(InputError):
            frequency_grid(**args)


@pytest.mark.parametrize("split", [0.0, 1e-15, 1e-12, 3e-9, 5e-8])
def test_frequency_grid_does_not_follow_round_off_in_a_degenerate_pair(split):
    """A pair of modes split by round-off (axisymmetry: up to ~1e-9 relative) gives the
    grid of the exact pair, to that round-off: no near-duplicate points, whose values,
    equal but for round-off, made spurious local maxima of the line of sight."""
    from hexiso.optics.loadcases import MERGE_RTOL

    pair = [322.7666986, 322.7666986 * (1.0 + split)]
    exact = frequency_grid(0.1, 1000.0, 400, resonances_hz=[322.7666986] * 2)
    f = frequency_grid(0.1, 1000.0, 400, resonances_hz=pair)
    assert f.size == exact.size  # 21 refinement points, not 42
    np.testing.assert_allclose(f, exact, rtol=2 * split, atol=0.0)
    assert np.all(np.diff(f) > MERGE_RTOL * f[1:])
    # a pair farther apart than the tolerance keeps both clusters
    wide = frequency_grid(0.1, 1000.0, 400, resonances_hz=[322.0, 322.0 * (1 + 1e-4)])
    assert wide.size > exact.size + 15
