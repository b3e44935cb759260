"""FE checks against analytic solutions: box mass properties, cantilever bending."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hexiso.core import frames
from hexiso.core.eigen import eigenmodes
from hexiso.telescope import fem
from hexiso.telescope.materials import Material

AL = Material("al", E=70e9, nu=0.0, rho=2700.0)


def _box_mesh(L, b, h, nx, ny, nz):
    from skfem import MeshTet

    m = MeshTet.init_tensor(
        np.linspace(0, L, nx + 1), np.linspace(0, b, ny + 1), np.linspace(0, h, nz + 1)
    )
    return m.p.T.copy(), m.t.T.copy()


def test_box_mass_and_inertia_exact():
    # a box a x b x c, offset from the origin: m = rho a b c,
    # I_xx about the CoM = m (b^2 + c^2) / 12 (rigid-body formula)
    a, b, c = 0.3, 0.2, 0.1
    p, t = _box_mesh(a, b, c, 3, 2, 2)
    p = p + np.array([0.05, -0.1, 0.2])
    asm = fem.assemble(p, t, np.zeros(len(t), dtype=int), [AL])
    Phi = fem.rigid_body_modes(asm)
    m, com, I = frames.mass_properties_from_matrix(Phi.T @ (asm.M @ Phi))
    m_ref = AL.rho * a * b * c
    assert m == pytest.approx(m_ref, rel=1e-12)
    np.testing.assert_allclose(
        com, [0.05 + a / 2, -0.1 + b / 2, 0.2 + c / 2], rtol=1e-12, atol=1e-14
    )
    I_ref = m_ref / 12 * np.diag([b**2 + c**2, a**2 + c**2, a**2 + b**2])
    np.testing.assert_allclose(I, I_ref, rtol=1e-10, atol=1e-12 * m_ref)


def test_rigid_body_strain_free():
    p, t = _box_mesh(0.2, 0.1, 0.1, 2, 1, 1)
    asm = fem.assemble(p, t, np.zeros(len(t), dtype=int), [AL])
    Phi = fem.rigid_body_modes(asm, reference=(0.1, 0.0, 0.0))
    assert np.abs(asm.K @ Phi).max() < 1e-6 * abs(asm.K).max()


def _cantilever_f1(nx, n_cross):
    L, b, h = 0.5, 0.02, 0.02
    p, t = _box_mesh(L, b, h, nx, n_cross, n_cross)
    asm = fem.assemble(p, t, np.zeros(len(t), dtype=int), [AL])
    free = np.nonzero(asm.dof_coords[:, 0] > 1e-12)[0]
    K = asm.K[free][:, free]
    M = asm.M[free][:, free]
    f, _, _ = eigenmodes(K, M, n_modes=2)
    return f[0]


def euler_bernoulli_f1():
    # f1 = (beta1 L)^2 / (2 pi L^2) sqrt(E I / (rho A)), beta1 L = 1.875104
    # (clamped-free beam, e.g. Blevins, Formulas for Natural Frequency, Table 8-1)
    L, b, h = 0.5, 0.02, 0.02
    EI = AL.E * b * h**3 / 12
    return 1.875104**2 / (2 * math.pi * L**2) * math.sqrt(EI / (AL.rho * b * h))


def test_cantilever_first_bending_within_1_percent():
    # stated mesh: 50 x 2 x 2 boxes of 6 tetrahedra, quadratic; L/h = 25, nu = 0
    f = _cantilever_f1(50, 2)
    assert f == pytest.approx(euler_bernoulli_f1(), rel=0.01)


def test_cantilever_converges_under_refinement():
    # conforming elements on nested meshes: the frequency falls monotonically and the
    # successive differences shrink (at least 3x per halving of the element length)
    fs = [_cantilever_f1(nx, 1) for nx in (5, 10, 20, 40)]
    assert fs[0] > fs[1] > fs[2] > fs[3]
    d = np.diff(fs)
    assert abs(d[1]) < abs(d[0]) / 3 and abs(d[2]) < abs(d[1]) / 3
    # and the limit is within 1% of Euler-Bernoulli (shear makes it slightly lower)
    assert fs[3] == pytest.approx(euler_bernoulli_f1(), rel=0.01)


def test_lumped_mass_rbe3_exact_rigid_properties():
    p, t = _box_mesh(0.2, 0.2, 0.02, 2, 2, 1)
    asm = fem.assemble(p, t, np.zeros(len(t), dtype=int), [AL])
    tri = np.array([[0, 1, 4]])
    top = np.nonzero(np.isclose(p[:, 2], 0.0))[0]
    del tri
    w = np.ones(top.size)
    Ml = fem.lumped_mass_matrix(asm, top, w, 2.0, (0.1, 0.1, -0.05), (0.01, 0.02, 0.03))
    Phi = fem.rigid_body_modes(asm)
    m, c, I = frames.mass_properties_from_matrix(Phi.T @ (Ml @ Phi))
    assert m == pytest.approx(2.0, rel=1e-12)
    np.testing.assert_allclose(c, [0.1, 0.1, -0.05], atol=1e-12)
    np.testing.assert_allclose(I, np.diag([0.01, 0.02, 0.03]), atol=1e-12)
