"""The corrected closed forms (docs/theory.md, section 4) against the general model."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from hexiso import Hexapod, IsolationSystem, RigidPayload
from hexiso.core import closed_form as cf
from hexiso.errors import InputError
from hexiso.isolator.analysis import closed_form_frequencies

RTOL = 1e-9
#: Largest f_max/f_min of the random designs. The numerical eigen-solution of (K, M)
#: gives the lowest eigenvalue to about eps * (omega_max/omega_min)^2 relative, so for
#: designs spreading their frequencies over more decades (e.g. theta - phi = 5 deg with
#: R_B << R_P: kappa ~ 2700, omega^2 ratio ~ 7e6, reference error ~ 1e-9) a 1e-9
#: comparison would test the round-off of the reference, not the closed forms. Such
#: ill-conditioned designs are excluded from the domain; 300 keeps eps kappa^2 < 2e-11.
MAX_KAPPA = 300.0


@st.composite
def designs(draw, decoupled: bool | None = None):
    """A random symmetric design with a random rigid payload on the z axis."""
    rp = draw(st.floats(0.05, 0.5))
    rb = draw(st.floats(0.05, 0.5))
    phi = draw(st.floats(0.0, 60.0))
    theta = draw(st.floats(0.0, 180.0))
    if abs(theta - phi) < 5.0:
        theta = phi + 20.0
    H = draw(st.floats(0.05, 0.6))
    k = draw(st.floats(100.0, 1e4))
    m = draw(st.floats(1.0, 100.0))
    ixx = draw(st.floats(0.05, 5.0))
    iyy = draw(st.floats(0.05, 5.0))
    # Triangle inequality of principal moments.
    izz = draw(st.floats(abs(ixx - iyy) + 0.01, ixx + iyy - 0.01)) if ixx + iyy > 0.03 else ixx
    hexapod = Hexapod.symmetric(rp, rb, phi, theta, H)
    p = hexapod.parameters
    hstar = float(cf.compliance_center_height(cf.SymmetricDesign.of(hexapod)))
    use_hstar = draw(st.booleans()) if decoupled is None else decoupled
    h = hstar if use_hstar else draw(st.floats(-0.3, 0.3))
    design = cf.SymmetricDesign(
        rp, rb, p.phi, p.theta, height=H, mass=m, Ixx=ixx, Iyy=iyy, Izz=izz, com_height=h
    )
    assume(float(cf.kappa(design)) <= MAX_KAPPA)
    payload = RigidPayload(m, [0.0, 0.0, h], [ixx, iyy, izz])
    return IsolationSystem(hexapod, payload, k)


def _closed(system: IsolationSystem) -> dict[str, np.ndarray]:
    return closed_form_frequencies(system)


def _design(system: IsolationSystem) -> cf.SymmetricDesign:
    return cf.SymmetricDesign.of(system.hexapod, system.payload, system.stiffness[0])


def _numeric_hz(system: IsolationSystem) -> np.ndarray:
    return system.modes().frequencies_hz


@settings(
    max_examples=250, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(designs())
def test_frequencies_eqs_5_to_8_equal_numerical_model(system):
    closed = cf.sorted_frequencies(_closed(system))
    np.testing.assert_allclose(closed, _numeric_hz(system), rtol=RTOL)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(designs())
def test_stiffness_matrix_closed_form(system):
    Kc = cf.stiffness_matrix(cf.SymmetricDesign.of(system.hexapod, stiffness=system.stiffness[0]))
    K = system.stiffness_matrix()
    np.testing.assert_allclose(Kc, K, rtol=0, atol=RTOL * np.max(np.abs(K)))


@settings(max_examples=200, deadline=None, derandomize=True)
@given(designs(decoupled=True))
def test_decoupled_frequencies_at_compliance_centre(system):
    pl = system.payload
    d = cf.decoupled_frequencies(_design(system))
    np.testing.assert_allclose(np.sort(np.array(list(d.values()))), _numeric_hz(system), rtol=RTOL)
    # Eq. 3: about the CoM at h = h*, K has no x/ry or y/rx coupling.
    K = system.stiffness_matrix(reference_point=pl.center_of_mass)
    scale = np.sqrt(np.abs(np.diag(K)))
    Kn = K / np.outer(scale, scale)
    assert abs(Kn[0, 4]) < 1e-9 and abs(Kn[1, 3]) < 1e-9


def test_eq3_compliance_centre_is_a_length_with_factor_H():
    # Scaling every length by s scales h* by s (the note's printed Eq. 3, without H,
    # would be scale-free: not a length).
    h1 = cf.compliance_center_height(
        cf.SymmetricDesign(0.178, 0.2, 0.0, math.radians(120.0), height=0.0951)
    )
    h2 = cf.compliance_center_height(
        cf.SymmetricDesign(0.356, 0.4, 0.0, math.radians(120.0), height=0.1902)
    )
    assert h2 == pytest.approx(2 * h1, rel=1e-12)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(designs(decoupled=True))
def test_rotational_isotropy_eqs_10_to_13(system):
    p = system.hexapod.parameters
    pl = system.payload
    _, iyy, izz = np.diag(pl.inertia)
    # Use I_xx = I_yy (the Eqs. 11-13 assumption).
    payload = RigidPayload(pl.mass, [0, 0, 0], [iyy, iyy, min(izz, 2 * iyy - 1e-3)])
    izz = payload.inertia[2, 2]
    geometry = (p.payload_radius, p.base_radius, p.phi, p.theta)
    Hs = float(cf.rotational_isotropy_height(cf.SymmetricDesign(*geometry, Iyy=iyy, Izz=izz)))
    hx = Hexapod.symmetric(
        p.payload_radius, p.base_radius, p.payload_pair_angle_deg, p.base_pair_angle_deg, Hs
    )
    hstar = float(cf.compliance_center_height(cf.SymmetricDesign(*geometry, height=Hs)))
    sysb = IsolationSystem(hx, payload.shifted(hstar), system.stiffness[0])
    numeric = sysb.modes().frequencies_hz
    rot = cf.rotational_isotropy_frequencies(
        cf.SymmetricDesign(*geometry, stiffness=system.stiffness[0], mass=pl.mass, Iyy=iyy, Izz=izz)
    )
    # Eq. 11 (z), Eq. 12 (rx = ry = rz), Eq. 13 (x = y).
    expected = np.sort([rot["z"], *[rot["rotation"]] * 3, *[rot["lateral"]] * 2])
    np.testing.assert_allclose(numeric, expected, rtol=RTOL)


def test_rotational_isotropy_kappa_for_reference_payload():
    # docs/theory.md, section 4: with H = H*, kappa = sqrt(4 I_yy/I_zz) (reference payload,
    # docs/theory.md, section 6: I_yy = 0.19728, I_zz = 0.20323 kg m^2).
    assert float(cf.rotational_isotropy_kappa(0.19728, 0.20323)) == pytest.approx(
        math.sqrt(4 * 0.19728 / 0.20323)
    )
    assert float(cf.kappa_bound(0.19728, 0.20323)) == pytest.approx((4 * 0.19728 / 0.20323) ** 0.25)


@settings(max_examples=200, deadline=None, derandomize=True)
@given(designs(decoupled=True))
def test_kappa_bound_holds_for_decoupled_designs(system):
    pl = system.payload
    ixx, iyy, izz = np.diag(pl.inertia)
    kappa = system.modes().kappa
    # Bound with the tilt inertia of the same axis; for I_xx != I_yy both pairs apply.
    assert kappa >= float(cf.kappa_bound(ixx, izz)) * (1 - 1e-12)
    assert kappa >= float(cf.kappa_bound(iyy, izz)) * (1 - 1e-12)


def test_full_isotropy_eq9_matches_note_at_beta_60():
    # Note Eq. 9 (beta = 60 deg): I_zz = 4 I_yy = 3 m R_P^2 R_B^2 / (2 (R_P^2 - R_P R_B + R_B^2)).
    m, rp, rb = 14.233, 0.178, 0.2
    req = cf.full_isotropy_requirements(
        cf.SymmetricDesign(rp, rb, 0.0, math.radians(120.0), mass=m)
    )
    note = 3 * m * rp**2 * rb**2 / (2 * (rp**2 - rp * rb + rb**2))
    assert float(req.Izz) == pytest.approx(note, rel=1e-12)
    assert float(req.Ixx) == pytest.approx(note / 4, rel=1e-12)
    assert not bool(req.physically_possible)  # I_zz = 4 I_xx > 2 I_xx


def test_full_isotropy_conditions_give_six_equal_frequencies():
    # A (non-physical) body meeting Eq. 9: all six numerical frequencies equal.
    m, rp, rb, phi, theta = 10.0, 0.15, 0.25, 10.0, 110.0
    req = cf.full_isotropy_requirements(
        cf.SymmetricDesign(rp, rb, math.radians(phi), math.radians(theta), mass=m)
    )
    hx = Hexapod.symmetric(rp, rb, phi, theta, float(req.height))
    # I_zz = 4 I_xx violates the triangle inequality, so build M directly.
    from hexiso.core.modal import modes
    from hexiso.core.payload import rigid_mass_matrix

    M = rigid_mass_matrix(
        m, [0, 0, float(req.com_height)], np.diag([float(req.Ixx), float(req.Ixx), float(req.Izz)])
    )
    J = hx.jacobian()
    f = modes(1000.0 * J.T @ J, M).frequencies_hz
    np.testing.assert_allclose(f, f[0], rtol=1e-9)


def test_cubic_closed_forms_consistent_with_reference_payload():
    """Consistency check, not a reproduction of the note: the reference payload is derived
    from note Table 5 (docs/theory.md, section 6), so the closed forms with
    it on the cubic design must give back the Table 5 frequencies it was fitted to."""
    cubic = cf.SymmetricDesign(
        0.178,
        0.178,
        0.0,
        math.radians(120.0),
        height=0.1259,
        stiffness=710.0,
        mass=14.233,
        Ixx=0.19728,
        Iyy=0.19728,
        Izz=0.20323,
        com_height=0.03592,
    )
    f = cf.sorted_frequencies(cf.natural_frequencies(cubic))
    # note Table 5 (cubic design), Hz, printed to two decimals
    np.testing.assert_allclose(f, [1.00, 1.00, 1.59, 2.34, 2.34, 2.90], atol=0.005)


def test_closed_forms_vectorise():
    H = np.linspace(0.08, 0.3, 7)
    k = cf.kappa(
        cf.SymmetricDesign(
            0.178,
            0.2,
            0.0,
            math.radians(120.0),
            height=H,
            mass=14.233,
            Ixx=0.19728,
            Iyy=0.19728,
            Izz=0.20323,
            com_height=0.03592,
        )
    )
    assert k.shape == (7,)
    for Hi, ki in zip(H, k, strict=True):
        s = IsolationSystem(
            Hexapod.symmetric(0.178, 0.2, 0.0, 120.0, Hi),
            RigidPayload(14.233, [0, 0, 0.03592], [0.19728, 0.19728, 0.20323]),
            500.0,
        )
        assert ki == pytest.approx(s.modes().kappa, rel=1e-9)


def _random_batch(n, seed):
    rng = np.random.default_rng(seed)
    rp, rb = rng.uniform(0.05, 0.5, (2, n))
    phi = np.radians(rng.uniform(0.0, 60.0, n))
    theta = np.radians(rng.uniform(70.0, 180.0, n))
    H, h = rng.uniform(0.05, 0.6, n), rng.uniform(-0.3, 0.3, n)
    ixx, iyy = rng.uniform(0.5, 1.0, (2, n))
    izz = rng.uniform(0.1, 0.9, n) * (ixx + iyy)
    return rp, rb, phi, theta, H, rng.uniform(1.0, 50.0, n), ixx, iyy, izz, h


#: The optional variables of a SymmetricDesign in the order of :func:`_random_batch`.
_BATCH = ("height", "mass", "Ixx", "Iyy", "Izz", "com_height")


def _batch_design(values, stiffness=None):
    rp, rb, phi, theta, *rest = values
    variables = dict(zip(_BATCH, rest, strict=True))
    return cf.SymmetricDesign(rp, rb, phi, theta, stiffness=stiffness, **variables)


def test_batched_closed_forms_equal_scalar_calls():
    # One call over a (4, 5) batch of designs and payloads equals 20 scalar calls, exactly.
    args = [a.reshape(4, 5) for a in _random_batch(20, seed=7)]
    w2 = cf.omega2_per_stiffness(_batch_design(args))
    kap = cf.kappa(_batch_design(args))
    f = cf.natural_frequencies(_batch_design(args, 700.0))
    assert w2.shape == (4, 5, 6) and kap.shape == (4, 5)
    for i, j in np.ndindex(4, 5):
        one = [float(a[i, j]) for a in args]
        np.testing.assert_array_equal(w2[i, j], cf.omega2_per_stiffness(_batch_design(one)))
        assert kap[i, j] == float(cf.kappa(_batch_design(one)))
        for key, value in cf.natural_frequencies(_batch_design(one, 700.0)).items():
            assert f[key][i, j] == float(value)


def test_a_missing_design_variable_is_named():
    # kappa needs the payload: the error names the variable and the function
    geometry = cf.SymmetricDesign.of(Hexapod.cubic(0.178))
    with pytest.raises(InputError, match=r"com_height = None: .* kappa needs it"):
        cf.kappa(geometry)
    with pytest.raises(InputError, match=r"stiffness = None: .* stiffness_matrix needs it"):
        cf.stiffness_matrix(geometry)
    cubic = Hexapod.cubic(0.178)
    general = Hexapod.from_joints(cubic.payload_joints, cubic.base_joints, cubic.height)
    with pytest.raises(InputError, match="symmetric hexapod"):
        cf.SymmetricDesign.of(general)


def test_kappa_from_omega2_ratio_and_degenerate_spectra():
    # kappa = sqrt(omega2_max / omega2_min) (note Eq. 14): sqrt(9 / 1) = 3 by hand
    k = cf.kappa_from_omega2([9.0, 0.0, 4.0, 1.0], [1.0, 0.0, -1.0, 0.0])
    assert k[0] == 3.0
    # a zero or negative lowest omega^2 (a mechanism or an unstable design) gives inf
    assert np.all(np.isinf(k[1:]))
