"""Craig-Bampton superelement of the telescope and the rigid-payload special case."""

from __future__ import annotations

import numpy as np
import pytest

from hexiso.structure.superelement import Superelement


def test_boundary_mass_block_is_rigid_body_mass_matrix(coarse_model, coarse_superelement):
    M6 = coarse_model.rigid_body_mass_matrix()
    np.testing.assert_allclose(
        coarse_superelement.rigid_body_mass_matrix(), M6, rtol=1e-9, atol=1e-9 * np.abs(M6).max()
    )
    # and it equals the mass matrix of the model's mass properties (docs/theory.md,
    # sections 2-3)
    np.testing.assert_allclose(
        coarse_model.mass_properties().mass_matrix(), M6, atol=1e-10 * np.abs(M6).max()
    )
    # an unconstrained body has no boundary stiffness
    assert (
        np.abs(coarse_superelement.stiffness[:6, :6]).max()
        < 1e-6 * np.abs(coarse_superelement.stiffness).max()
    )


def test_boundary_mass_block_equals_rigid_payload(coarse_model, coarse_superelement):
    from hexiso.core.payload import RigidPayload

    mp = coarse_model.mass_properties()
    payload = RigidPayload(mass=mp.mass, center_of_mass=mp.center_of_mass, inertia=mp.inertia)
    np.testing.assert_allclose(
        coarse_superelement.rigid_body_mass_matrix(), payload.mass_matrix(), rtol=1e-8, atol=1e-10
    )


def test_clamped_modes_equal_full_model(coarse_model, coarse_superelement):
    se = coarse_superelement
    # an independent solve of the unreduced clamped model (its own factorisation)
    full = coarse_model.clamped_modes(n_modes=se.n_modes)
    f_se, _ = se.modes("clamped")
    assert se.modal_frequencies_hz[-1] <= 3000.0
    np.testing.assert_allclose(f_se, full.frequencies_hz, rtol=1e-6)


def test_free_modes_reproduce_full_model_below_half_cutoff(coarse_model, coarse_superelement):
    full = coarse_model.free_modes(f_max=1500.0)
    f_se, _ = coarse_superelement.modes("free")
    n = full.frequencies_hz.size
    assert n > 12
    assert np.all(f_se[:6] < 1.0) and np.all(full.frequencies_hz[:6] < 1.0)
    np.testing.assert_allclose(f_se[6:n], full.frequencies_hz[6:n], rtol=0.005)


def test_recovery_of_rigid_motion(coarse_model, coarse_superelement):
    # a unit boundary rotation about x moves every node rigidly: u = theta x r
    from hexiso.telescope.fem import rigid_body_matrix

    se = coarse_superelement
    q = np.zeros(se.size)
    q[3] = 1.0
    for name in ("m1_surface", "m2_surface", "detector"):
        u = se.recovery[name] @ q
        expected = rigid_body_matrix(se.coordinates[name]) @ np.r_[0, 0, 0, 1.0, 0, 0]
        np.testing.assert_allclose(u, expected, atol=1e-8)
        assert se.weights[name].shape == (se.coordinates[name].shape[0],)
    # the M1 reflecting face area: pi (R^2 - r^2) up to the sag and the faceting
    area = se.weights["m1_surface"].sum()
    r_o, r_h = coarse_model.design.m1_outer_radius, 0.03
    assert area == pytest.approx(np.pi * (r_o**2 - r_h**2), rel=0.02)


def test_rigid_payload_superelement():
    class Payload:  # duck type of hexiso.core.payload.RigidPayload
        def mass_matrix(self):
            M = np.diag([10.0, 10.0, 10.0, 0.2, 0.2, 0.3])
            return M

    se = Superelement.from_rigid(Payload())
    assert se.n_modes == 0 and se.size == 6
    f, _ = se.modes("free")
    assert f.size == 6 and np.all(f == 0)
    np.testing.assert_array_equal(se.rigid_body_mass_matrix(), Payload().mass_matrix())
    f, _ = se.modes("clamped")
    assert f.size == 0


def test_effective_masses_sum_below_total(coarse_superelement):
    se = coarse_superelement
    m_eff = se.effective_masses().sum(axis=0)
    M6 = se.rigid_body_mass_matrix()
    assert np.all(m_eff <= np.diag(M6) * (1 + 1e-9))
    # modes to 3 kHz carry most of the moving mass in x and y
    assert m_eff[0] > 0.1 * M6[0, 0]
