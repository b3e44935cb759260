"""The telescope acceptance checks (hexiso.telescope.acceptance), on made-up models."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hexiso.isolator.note import reference_payload
from hexiso.telescope.acceptance import TELESCOPE_LIMITS, acceptance_checks
from hexiso.telescope.model import MassProperties, Modes

REF = reference_payload()  # 14.233 kg, I = (0.19728, 0.19728, 0.20323) kg m^2, h = 0.03592 m
PARTS = ("support_frame", "primary_mirror")


def _modes(freqs, dominant=0):
    f = np.asarray(freqs, float)
    energy = np.zeros((f.size, 2))
    energy[:, dominant] = 1.0
    return Modes(f, np.zeros((3, f.size)), energy, PARTS, None, "clamped")


def _case(mass=1.0, inertia=1.0, dz=0.0, f1=200.0, part=0, rigid=0.01, seventh=200.0):
    com = REF.center_of_mass + np.array([0.0, 0.0, dz])
    mp = MassProperties(REF.mass * mass, com, REF.inertia * inertia)
    free = _modes([rigid] * 6 + [seventh])
    return {c.key: c for c in acceptance_checks(mp, _modes([f1, 2 * f1], part), free, REF)}


def test_the_reference_itself_passes():
    checks = _case()
    assert list(checks) == [
        "mass",
        "inertia",
        "com_height",
        "first_mode",
        "first_mode_support_frame",
        "six_rigid_modes",
    ]
    assert all(c.passed for c in checks.values())
    assert checks["mass"].name == "telescope mass within 3 % of the payload mass"
    assert checks["mass"].detail == "14.233 kg against 14.233 kg (+0.00 %)"


@pytest.mark.parametrize(
    ("key", "inside", "outside"),
    [
        ("mass", {"mass": 1.029}, {"mass": 1.031}),  # 3 %
        ("inertia", {"inertia": 0.91}, {"inertia": 0.89}),  # 10 %
        ("com_height", {"dz": 0.0049}, {"dz": 0.0051}),  # 5 mm
        ("first_mode", {"f1": 449.0}, {"f1": 451.0}),  # 150-450 Hz
        ("first_mode", {"f1": 151.0}, {"f1": 149.0}),
        ("first_mode_support_frame", {"part": 0}, {"part": 1}),
        ("six_rigid_modes", {"rigid": 0.9}, {"rigid": 1.1}),  # below 1 Hz
        ("six_rigid_modes", {"seventh": 10.5}, {"seventh": 9.5}),  # seventh above 10 Hz
    ],
)
def test_each_limit(key, inside, outside):
    assert _case(**inside)[key].passed
    checks = _case(**outside)
    assert not checks[key].passed
    assert all(c.passed for k, c in checks.items() if k != key)


def test_limits_are_frozen_and_replaceable():
    with pytest.raises(dataclasses.FrozenInstanceError):
        TELESCOPE_LIMITS.mass = 0.5  # type: ignore[misc]
    loose = dataclasses.replace(TELESCOPE_LIMITS, mass=0.05)
    mp = MassProperties(REF.mass * 1.04, REF.center_of_mass, REF.inertia)
    free = _modes([0.0] * 6 + [100.0])
    (mass_check, *_) = acceptance_checks(mp, _modes([200.0]), free, REF, loose)
    assert mass_check.passed and mass_check.name.startswith("telescope mass within 5 %")
