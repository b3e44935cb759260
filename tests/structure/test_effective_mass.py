"""Modal effective masses of the fixed-interface modes, against hand calculations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hexiso.core.frames import point_transport, rigid_mass_matrix
from hexiso.structure.effective_mass import fixed_interface_modes
from hexiso.structure.reduced import ReducedModel, import_reduced_model
from superelement_models import bench_model, bench_reduced_model


def _one_mode(m: float, h: float, k: float) -> ReducedModel:
    """A 5 kg body at the interface (inertia 0.1 kg m^2) carrying a point mass m at height
    h on a spring k along x: coordinates [q_b, w], w the mass's absolute x."""
    n = 7
    M = np.zeros((n, n))
    M[:6, :6] = rigid_mass_matrix(5.0, [0, 0, 0], np.eye(3) * 0.1)
    M[6, 6] = m
    # spring stretch w - (x + h ry): the point's x for a rigid motion of the interface
    b = np.zeros(n)
    b[6] = 1.0
    b[:6] = -point_transport([0, 0, h])[0]
    K = k * np.outer(b, b)
    O = np.zeros((6, n))
    O[:, :6] = np.eye(6)
    L = np.zeros((2, 6))
    L[0, 4], L[1, 3] = 1.0, -1.0
    return ReducedModel(K, M, O, ("body",), L, 0.01)


def test_a_single_mode_has_the_point_mass_as_effective_mass():
    m, h, k = 2.0, 0.3, 8e4
    modes = fixed_interface_modes(_one_mode(m, h, k))
    assert modes is not None
    # by hand: with the interface clamped the mass vibrates alone on its spring; a rigid
    # motion of the interface carries it along x by x + h ry: Gamma = (m, 0, 0, 0, m h, 0)
    # for the mass-normalised mode 1/sqrt(m), so the effective masses m and m h^2
    assert modes.frequencies_hz[0] == pytest.approx(math.sqrt(k / m) / (2 * math.pi), rel=1e-12)
    np.testing.assert_allclose(modes.effective_mass[0], [m, 0, 0, 0, m * h**2, 0], atol=1e-12)
    # the rigid-body mass about the interface point: 5 + m along x, 0.1 + m h^2 about y
    assert modes.rigid_body_mass[0] == pytest.approx(5.0 + m, rel=1e-12)
    assert modes.rigid_body_mass[4] == pytest.approx(0.1 + m * h**2, rel=1e-12)
    assert modes.percent[0, 0] == pytest.approx(100 * m / (5.0 + m), rel=1e-12)


def test_the_bench_modes_hold_the_mirrors_mass_and_inertia():
    # the bench (tests/superelement_models.py): every mode of the mirrors on their springs
    # kept, the effective masses add up to the mirrors' own rigid-body mass about O_P (the
    # bench body, 8 kg, moves with the interface), from their definition
    modes = fixed_interface_modes(bench_reduced_model())
    assert modes is not None and modes.frequencies_hz.size == 12
    mirrors = rigid_mass_matrix(2.5, [0, 0, 0.18], np.diag([0.02, 0.02, 0.035]))
    mirrors += rigid_mass_matrix(0.4, [0, 0, 0.46], np.diag([1e-3, 1e-3, 1.5e-3]))
    np.testing.assert_allclose(modes.effective_mass.sum(axis=0), np.diag(mirrors), rtol=1e-9)
    b = bench_model()
    np.testing.assert_allclose(modes.rigid_body_mass, np.diag(b.M[:6, :6] + _mirrors_at(b)))
    np.testing.assert_allclose(
        modes.cumulative_percent[-1], 100 * np.diag(mirrors) / modes.rigid_body_mass
    )
    assert modes.cumulative_percent[-1, 0] == pytest.approx(100 * 2.9 / 10.9, rel=1e-9)


def _mirrors_at(b) -> np.ndarray:
    """The mirrors' mass matrices carried to O_P with their vertices (G^T M G)."""
    out = np.zeros((6, 6))
    for i, name in enumerate(("M1", "M2")):
        G = point_transport(b.vertices[name])
        s = slice(6 + 6 * i, 12 + 6 * i)
        out += G.T @ b.M[s, s] @ G
    return out


def test_a_craig_bampton_model_gives_the_superelement_effective_masses():
    # the bench transformed to Craig-Bampton form (interface at O_P): M_qb squared
    se = import_reduced_model(bench_reduced_model()).superelement
    cb = bench_reduced_model(
        stiffness=se.stiffness,
        mass=se.mass,
        outputs=import_reduced_model(bench_reduced_model()).output_rows,
    )
    modes = fixed_interface_modes(cb)
    assert modes is not None
    np.testing.assert_allclose(modes.frequencies_hz, se.modal_frequencies_hz, rtol=1e-9)
    em = se.effective_masses()
    # degenerate pairs (x and y) may mix: compare the sums over each frequency
    np.testing.assert_allclose(modes.effective_mass.sum(0), em.sum(0), rtol=1e-9)
    np.testing.assert_allclose(modes.effective_mass[-2:], em[-2:], rtol=1e-9, atol=1e-12)
