"""The shared input checks of hexiso.core.checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hexiso.core.checks import finite, finite_array, positive
from hexiso.core.payload import RigidPayload
from hexiso.errors import InputError


@pytest.mark.parametrize("bad", ["1.0", True, None, math.nan, math.inf])
def test_finite_rejects_non_numbers(bad):
    with pytest.raises(InputError) as exc:
        finite("x", bad)
    assert exc.value.field == "x"


def test_positive_bounds_and_unit():
    assert positive("k", 2.5) == 2.5
    assert positive("c", 0.0, allow_zero=True) == 0.0
    for bad in (0.0, -1.0):
        with pytest.raises(InputError, match=r"> 0, Hz"):
            positive("f", bad, unit="Hz")
    with pytest.raises(InputError, match=r">= 0"):
        positive("c", -1e-12, allow_zero=True)


def test_finite_array_shape_and_values():
    assert finite_array("p", [1, 2, 3], (3,)).dtype == np.float64
    for bad in ([1.0, 2.0], [1.0, math.nan, 0.0], "abc"):
        with pytest.raises(InputError, match="three numbers"):
            finite_array("p", bad, (3,), accepted="three numbers")


@pytest.mark.parametrize("mass", [0.0, -1.0, math.inf, "1", True])
def test_payload_mass_checked(mass):
    with pytest.raises(InputError) as exc:
        RigidPayload(mass, [0.0, 0.0, 0.1], [1.0, 1.0, 1.0])
    assert exc.value.field == "mass"
