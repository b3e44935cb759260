"""Repeated modes as groups: basis-free energy, dominant DOFs and coupling."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.linalg

from hexiso import Hexapod, IsolationSystem, RigidPayload
from hexiso.core import closed_form as cf
from hexiso.core.modal import REPEATED_RTOL, Modes, modes
from hexiso.errors import InputError

REFERENCE_MASS = 14.233  # kg, the note's reference payload (docs/theory.md, section 6)
REFERENCE_INERTIA = (0.19728, 0.19728, 0.20323)  # kg m^2 about the CoM, same source


def _rotation(p: int, seed: int) -> np.ndarray:
    """A random p x p orthogonal matrix, not close to a permutation."""
    q, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(p, p)))
    return q


def _rotated(m: Modes, members: tuple[int, ...], q: np.ndarray) -> Modes:
    """``m`` with the shapes of ``members`` replaced by another mass-normalised basis of
    their subspace (``Phi Q``) and the per-mode shares recomputed from it."""
    shapes = m.shapes.copy()
    shapes[:, list(members)] = m.shapes[:, list(members)] @ q
    e = m.mass_diagonal[:, None] * shapes**2
    return dataclasses.replace(m, shapes=shapes, energy_shares=e / e.sum(axis=0))


def quadruple_system() -> IsolationSystem:
    """The cubic geometry with h = h* (note Eq. 3) and the height at which the lateral
    translation and the tilt frequencies of the decoupled design are equal:
    3 k D^2/(m L^2) = 3 k H^2 R_P^2 R_B^2 s^2/(I D^2 L^2) (docs/theory.md, section 4,
    :func:`hexiso.core.closed_form.decoupled_frequencies`), so H = D^2 sqrt(I/m)/(R_P R_B s):
    x, y, rx and ry at one frequency."""
    rp = rb = 0.178  # m, note Table 4
    phi, theta = 0.0, 120.0  # deg, note Table 4
    g = cf.geometry_terms(rp, rb, math.radians(phi), math.radians(theta), 0.0)
    H = float(g.D2 * math.sqrt(REFERENCE_INERTIA[0] / REFERENCE_MASS) / (rp * rb * g.s))
    d = cf.SymmetricDesign(rp, rb, math.radians(phi), math.radians(theta), height=H)
    hstar = float(cf.compliance_center_height(d))
    payload = RigidPayload(REFERENCE_MASS, [0.0, 0.0, hstar], REFERENCE_INERTIA)
    return IsolationSystem(Hexapod.symmetric(rp, rb, phi, theta, H), payload, 710.0)


def triple_system() -> IsolationSystem:
    """h = h* and H = H* (note Eqs. 3 and 10, corrected): f_rx = f_ry = f_rz."""
    rp, rb, phi, theta = 0.178, 0.21, 37.0, 86.0  # m, m, deg, deg (near the note-di optimum)
    base = cf.SymmetricDesign(
        rp, rb, math.radians(phi), math.radians(theta), Iyy=REFERENCE_INERTIA[1], Izz=0.20323
    )
    H = float(cf.rotational_isotropy_height(base))
    d = cf.SymmetricDesign(rp, rb, math.radians(phi), math.radians(theta), height=H)
    payload = RigidPayload(
        REFERENCE_MASS, [0.0, 0.0, float(cf.compliance_center_height(d))], REFERENCE_INERTIA
    )
    return IsolationSystem(Hexapod.symmetric(rp, rb, phi, theta, H), payload, 600.0)


def test_cubic_pairs_are_groups(cubic_system):
    m = cubic_system.modes()
    groups = m.groups()
    # note Table 5: 1.00, 1.00, 1.59, 2.34, 2.34, 2.90 Hz - two pairs
    assert [g.modes for g in groups] == [(0, 1), (2,), (3, 4), (5,)]
    assert [g.modes for g in m.repeated()] == [(0, 1), (3, 4)]
    for g in groups:
        assert g.energy.sum() == pytest.approx(1.0, rel=1e-12)
        assert g.size == len(g.dominant)


def test_group_energy_against_the_two_dof_subsystem(cubic_system):
    """Independent path: the x-ry subsystem of the symmetric design (its x/ry coupling is
    the only one of x, docs/theory.md, section 4) has the lower mode of the 1 Hz pair;
    the y-rx subsystem its mirror. The group's energy is half of each mode's."""
    K, M = cubic_system.stiffness_matrix(), cubic_system.mass_matrix()
    sub = [0, 4]  # x, ry
    w, phi = scipy.linalg.eigh(K[np.ix_(sub, sub)], M[np.ix_(sub, sub)])
    e = np.diag(M)[sub] * phi[:, 0] ** 2
    e = e / e.sum()
    g = cubic_system.modes().groups()[0]
    assert g.frequency_hz == pytest.approx(math.sqrt(w[0]) / (2 * math.pi), rel=1e-12)
    np.testing.assert_allclose(g.energy[[0, 4]], e / 2, atol=1e-12)
    np.testing.assert_allclose(g.energy[[1, 3]], e / 2, atol=1e-12)  # y, rx mirror x, ry
    assert g.dominant == (("x", "y") if e[0] > e[1] else ("rx", "ry"))
    assert g.coupling == pytest.approx(1.0 - max(e), abs=1e-12)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("system", ["cubic", "triple", "quadruple"])
def test_group_quantities_do_not_depend_on_the_basis(system, seed, cubic_system):
    m = {"cubic": cubic_system, "triple": triple_system(), "quadruple": quadruple_system()}[
        system
    ].modes()
    before = m.groups()
    for g in m.repeated():
        r = _rotated(m, g.modes, _rotation(g.size, seed))
        # the per-mode shares do change: they belong to the basis ...
        assert np.max(np.abs(r.energy_shares - m.energy_shares)) > 0.01
        # ... the group's quantities do not
        for a, b in zip(before, r.groups(), strict=True):
            assert a.modes == b.modes and a.dominant == b.dominant
            np.testing.assert_allclose(b.energy, a.energy, rtol=0, atol=1e-12)
            assert b.coupling == pytest.approx(a.coupling, abs=1e-12)


def test_triple_and_quadruple_designs():
    t = triple_system().modes()
    # note Eq. 10 (corrected): f_rx = f_ry = f_rz at H = H*, h = h*
    assert [g.size for g in t.repeated()] == [2, 3]
    assert t.repeated()[1].dominant == ("rx", "ry", "rz")
    q = quadruple_system().modes()
    group = q.repeated()
    assert [g.modes for g in group] == [(0, 1, 2, 3)]
    assert group[0].dominant == ("x", "y", "rx", "ry")
    # decoupled: the four modes live in x, y, rx, ry and nowhere else
    assert group[0].coupling == pytest.approx(0.0, abs=1e-12)
    # while the basis chosen inside the group shows per-mode couplings that mean nothing
    assert np.max(q.coupling[:4]) > 0.1


def test_single_modes_are_groups_of_one(cubic_system):
    m = cubic_system.modes()
    for g in m.groups():
        if g.size == 1:
            (j,) = g.modes
            np.testing.assert_allclose(g.energy, m.energy_shares[:, j], rtol=0, atol=1e-15)
            assert g.coupling == pytest.approx(1.0 - m.energy_shares[:, j].max(), abs=1e-15)
            assert g.frequency_hz == m.frequencies_hz[j]


@pytest.mark.parametrize(
    ("gap", "sizes"),
    [(0.5 * REPEATED_RTOL, [2]), (2.0 * REPEATED_RTOL, [1, 1]), (0.0, [2])],
)
def test_the_tolerance_decides(gap, sizes):
    # two uncoupled unit masses: f2/f1 = sqrt(k2/k1) = 1 + gap (closed form)
    K = np.diag([1000.0, 1000.0 * (1.0 + gap) ** 2])
    m = modes(K, np.eye(2))
    assert [g.size for g in m.groups()] == sizes


def test_bad_tolerance_is_refused(cubic_system):
    with pytest.raises(InputError, match="rtol"):
        cubic_system.modes().groups(rtol=-1.0)


def test_json_groups_and_their_meaning(cubic_system):
    d = cubic_system.modes().as_dict()
    assert [g["modes"] for g in d["groups"]] == [[1, 2], [4, 5]]  # 1-based
    assert d["repeated_rtol"] == REPEATED_RTOL
    assert "coupling" in d["per_mode_of_groups"]
    assert set(d["groups"][0]) == {
        "modes",
        "frequency_hz",
        "frequency_range_hz",
        "energy",
        "dominant",
        "coupling",
    }
