"""The numerical-range check of the assembled system and the exact damping ratios.

Cases of the reliability issue (item 2 and item 7): designs the geometry check accepts
but whose modes double precision cannot resolve are refused naming the key, never
reported as 0 Hz.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import scipy.linalg

from hexiso.core.geometry import Hexapod
from hexiso.core.modal import modes
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import SpringDamper
from hexiso.errors import InputError
from hexiso.isolator.model import Design
from hexiso.isolator.system import IsolationSystem

# The note's DI design and reference payload (examples/note_di.toml).
DI = dict(
    payload_radius=0.178,
    base_radius=0.2,
    payload_pair_angle_deg=40.0,
    base_pair_angle_deg=140.0,
    height=0.0956,
)
PAYLOAD = dict(mass=14.233, center_of_mass=[0.0, 0.0, 0.03592], inertia=[0.19728, 0.19728, 0.20323])


def _system(hexapod=None, stiffness=596.9, damping=0.0, **payload):
    p = {**PAYLOAD, **payload}
    hp = hexapod if hexapod is not None else Hexapod.symmetric(**DI)
    return IsolationSystem(hp, RigidPayload(**p), stiffness, damping)


def _refused(system, key):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError) as info:
            system.modes()
    assert info.value.field == key, str(info.value)
    assert "double precision" in str(info.value)
    return info.value


def test_near_singular_pair_angles_refused_naming_the_angle():
    # theta = 60.0001 deg, phi = 60 deg, equal radii: the true lowest mode is 2.4e-6 Hz
    # (issue 11, item 2, from a 60-digit reference), a lambda_min / lambda_max of about
    # 1e-12: eigh's absolute error eps * lambda_max makes it uncertain by ~1e-4 relative,
    # and it was reported as 0 Hz. Refused (no high-precision library is installed to
    # validate a computed value).
    hp = Hexapod.symmetric(0.2, 0.2, 60.0, 60.0001, 0.1)
    err = _refused(_system(hp), "hexapod.base_pair_angle_deg")
    assert err.value == 60.0001


def test_stiffness_spread_of_1e12_refused():
    _refused(_system(stiffness=[1.0, 1.0, 1.0, 1.0, 1.0, 1e12]), "struts.stiffness")


def test_centre_of_mass_1_km_away_refused():
    _refused(_system(center_of_mass=[1000.0, 0.0, 0.0]), "payload.center_of_mass")


@pytest.mark.parametrize("mass", [1e-300, 5e-324, 2**63 - 1])
def test_mass_out_of_scale_refused(mass):
    _refused(_system(mass=mass), "payload.mass")


def test_inertia_1e300_refused():
    _refused(_system(inertia=[1e300, 1e300, 1e300]), "payload.inertia")


def test_stiffness_1e300_small_refused():
    _refused(_system(stiffness=1e-300), "struts.stiffness")


def test_design_refused_at_construction_so_every_command_agrees():
    # frf and modes read the same Design: one refusal, the same message (issue: mass =
    # 1e-300 gave different natural frequencies in frf and modes).
    with pytest.raises(InputError, match=r"payload\.mass"):
        Design(
            Hexapod.symmetric(**DI),
            RigidPayload(1e-300, PAYLOAD["center_of_mass"], PAYLOAD["inertia"]),
            SpringDamper(596.9),
        )


def test_generic_modes_refuse_a_null_mode():
    from hexiso.core.numerical_range import MIN_EIGENVALUE_RATIO, range_defect

    K = np.diag([1.0, 1.0, 1e-13])
    with pytest.raises(InputError, match="cannot be told from zero"):
        modes(K, np.eye(3))
    assert range_defect(np.diag([1.0, 2.0 * MIN_EIGENVALUE_RATIO]), np.eye(2)) is None


def test_valid_designs_unchanged_by_the_check():
    # examples/note_di.toml: f1 = 1.0318 Hz (docs/validation.md, the corrected Table 2)
    f = _system().modes().frequencies_hz
    assert f[0] == pytest.approx(1.03183985, rel=1e-8)


@pytest.mark.parametrize("c", [1.0, 1e6, 1e300])
def test_exact_proportional_damping_ratio(c):
    # C = (c / k) K: in mass-normalised modal coordinates c_j = (c / k) omega_j^2, so
    # zeta_j = c_j / (2 sqrt(k_j m_j)) = (c / k) omega_j / 2 exactly, for any size.
    sysm = _system(damping=c)
    M, K, _ = sysm.matrices()
    omega = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True))
    m = sysm.modes()
    np.testing.assert_allclose(m.damping_ratios, c / 596.9 * omega / 2, rtol=1e-9)
    assert np.all(np.isfinite(m.damping_ratios))
    assert np.array_equal(m.overdamped, m.damping_ratios > 1)
    if c > 1:
        assert np.all(m.overdamped) and np.all(m.damped_frequencies_hz == 0)


def test_non_proportional_overdamping_is_flagged():
    K = np.diag([1.0, 4.0])
    M = np.eye(2)
    C = np.array([[30.0, 1.0], [1.0, 0.1]])
    m = modes(K, M, C)
    assert m.overdamped.tolist() == [True, False]
    assert m.damped_frequencies_hz[0] == 0.0


def test_damping_matrix_must_be_positive_semidefinite():
    with pytest.raises(InputError, match="positive semi-definite"):
        modes(np.eye(6), np.eye(6), -np.eye(6))


def test_damping_beyond_double_precision_refused():
    with pytest.raises(InputError, match="damping"):
        _system(damping=1e308).modes()
