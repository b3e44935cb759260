"""One prescription type: a telescope's (with its aperture) and a file's (first order)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hexiso.errors import GeometryError, InputError
from hexiso.optics.sensitivity import prescription_sensitivity
from hexiso.structure.prescription import FIRST_ORDER_FIELDS, CassegrainPrescription
from hexiso.telescope import DEFAULT_PRESCRIPTION, default_design
from hexiso.telescope import CassegrainPrescription as TelescopePrescription


def test_the_telescope_and_the_reduced_models_share_the_type():
    assert TelescopePrescription is CassegrainPrescription
    assert isinstance(default_design().prescription, CassegrainPrescription)
    first = DEFAULT_PRESCRIPTION.without_aperture()
    assert first == CassegrainPrescription.first_order(0.36, 0.25, 4.0)
    assert (first.primary_diameter, first.primary_hole_diameter, first.field_half_angle) == (
        None,
        None,
        None,
    )
    assert first.efl == DEFAULT_PRESCRIPTION.efl
    np.testing.assert_array_equal(
        prescription_sensitivity(first), prescription_sensitivity(DEFAULT_PRESCRIPTION)
    )
    assert FIRST_ORDER_FIELDS == ("primary_focal_length", "separation", "magnification")


def test_a_first_order_prescription_is_checked_by_validate_with_the_callers_names():
    bad = CassegrainPrescription.first_order(0.36, 0.30, 4.0)  # focus in front of M1
    with pytest.raises(InputError) as e:
        bad.validate("superelement.sensitivity")
    assert e.value.field == "superelement.sensitivity.separation"
    assert not isinstance(e.value, GeometryError)
    with pytest.raises(InputError, match=r"sensitivity\.magnification"):
        CassegrainPrescription.first_order(0.36, 0.25, 1.0).validate()
    good = CassegrainPrescription.first_order(0.36, 0.25, 4.0)
    assert good.validate() is good


def test_an_aperture_is_given_whole_or_not_at_all():
    with pytest.raises(GeometryError) as e:
        dataclasses.replace(DEFAULT_PRESCRIPTION, primary_hole_diameter=None)
    assert e.value.field == "primary_hole_diameter_mm"
