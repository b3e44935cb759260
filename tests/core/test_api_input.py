"""Bad arguments to the public API are refused with an InputError naming them.

Issue 11, items 9 and 10: booleans and strings are not numbers; ragged joints, short
poses, non-numeric, empty, non-square, non-symmetric or indefinite matrices are refused.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hexiso.core.geometry import Hexapod, rotation_matrix
from hexiso.core.modal import modes
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import SpringDamper
from hexiso.errors import InputError
from hexiso.isolator.model import Design, Isolator, modal_damping
from hexiso.isolator.system import IsolationSystem

COM = [0.0, 0.0, 0.03592]
INERTIA = [0.19728, 0.19728, 0.20323]


def _payload():
    return RigidPayload(14.233, COM, INERTIA)


def _field(call, *args, **kwargs):
    with pytest.raises(InputError) as info:
        call(*args, **kwargs)
    return info.value.field


@pytest.mark.parametrize(
    "joints",
    [
        "abc",
        [["a", "b", "c"]] * 6,
        [[0.1, 0.0, 0.0]] * 5 + [[0.1, 0.0]],  # ragged
    ],
)
def test_from_joints_refuses_bad_joints(joints):
    good = Hexapod.cubic(0.178)
    assert _field(Hexapod.from_joints, joints, good.base_joints, good.height) == "payload_joints"
    assert _field(Hexapod.from_joints, good.payload_joints, joints, good.height) == "base_joints"


def test_from_joints_refuses_a_string_height():
    good = Hexapod.cubic(0.178)
    assert _field(Hexapod.from_joints, good.payload_joints, good.base_joints, "0.1") == "height"


@pytest.mark.parametrize("hexapod, payload", [(None, "P"), ("H", None)])
def test_isolation_system_checks_its_types(hexapod, payload):
    hp = Hexapod.cubic(0.178)
    args = (hp if hexapod else None, _payload() if payload else None)
    expected = "hexapod" if hexapod is None else "payload"
    assert _field(IsolationSystem, *args, 710.0) == expected


def test_design_checks_its_types():
    assert _field(Design, Hexapod.cubic(0.178), _payload(), 710.0) == "struts"


def test_short_pose_refused():
    sysm = IsolationSystem(Hexapod.cubic(0.178), _payload(), 710.0)
    with pytest.raises(InputError, match="a pose of 6"):
        sysm.modes(pose=[0, 0])
    with pytest.raises(InputError, match="a pose of 6"):
        sysm.hexapod.jacobian(pose=[0, 0])


@pytest.mark.parametrize("angle", ["a", math.nan, math.inf, True])
def test_rotation_matrix_refuses_non_numbers(angle):
    assert _field(rotation_matrix, angle, 0.0, 0.0) == "gamma"
    assert _field(rotation_matrix, 0.0, 0.0, angle) == "alpha"


@pytest.mark.parametrize(
    "K, M, field",
    [
        ("a", "b", "K"),
        (np.zeros((0, 0)), np.zeros((0, 0)), "K"),
        (np.ones((2, 3)), np.eye(2), "K"),
        (np.eye(2), np.array([[1.0, 0.5], [0.0, 1.0]]), "M"),
        (np.eye(2), np.eye(3), "M"),
        ([[True, False], [False, True]], np.eye(2), "K"),
    ],
)
def test_modes_refuses_bad_matrices(K, M, field):
    assert _field(modes, K, M) == field


def test_modes_refuses_indefinite_damping():
    assert _field(modes, np.eye(6), np.eye(6), -np.eye(6)) == "C"


@pytest.mark.parametrize("mass", [True, np.True_, "14", b"14"])
def test_payload_mass_must_be_a_number(mass):
    assert _field(RigidPayload, mass, COM, INERTIA) == "mass"


def test_payload_arrays_refuse_booleans_and_strings():
    assert _field(RigidPayload, 14.0, [True, 0, 0], INERTIA) == "center_of_mass"
    assert _field(RigidPayload, 14.0, ["0", "0", "0"], INERTIA) == "center_of_mass"
    assert _field(RigidPayload, 14.0, COM, [True, True, True]) == "inertia"
    assert _field(RigidPayload, 14.0, COM, np.array(["1", "1", "1"])) == "inertia"


def test_strut_values_refuse_booleans():
    hp = Hexapod.cubic(0.178)
    assert _field(IsolationSystem, hp, _payload(), [True] * 6) == "stiffness"
    assert _field(SpringDamper, [True] * 6) == "stiffness"
    assert _field(Isolator.spring_damper, hp, True) == "stiffness"


def test_symmetric_constructor_refuses_booleans():
    assert _field(Hexapod.symmetric, True, 0.2, 40.0, 140.0, 0.1) == "payload_radius"
    assert _field(Hexapod.cubic, np.True_) == "radius"


def test_modal_damping_ratio_refuses_booleans():
    assert _field(modal_damping, SpringDamper(710.0), 6.0, True) == "strut_damping_ratio"
