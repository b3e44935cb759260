"""The note's designs and reference payload as objects (hexiso.isolator.note)."""

from __future__ import annotations

import numpy as np
import pytest

from hexiso.errors import InputError
from hexiso.isolator.model import Design
from hexiso.isolator.note import note_design, reference_payload
from hexiso.reference import NOTE_TABLE4, REFERENCE_PAYLOAD


def test_note_design_is_table4_with_the_reference_payload():
    d = note_design("cubic")
    assert d.hexapod.parameters.as_dict() == {
        k: v for k, v in NOTE_TABLE4.items() if k != "stiffness"
    }
    np.testing.assert_array_equal(d.stiffness, np.full(6, NOTE_TABLE4["stiffness"]))
    p = reference_payload()
    assert p.mass == REFERENCE_PAYLOAD["mass"]  # 14.233 kg
    np.testing.assert_array_equal(np.diag(p.inertia), REFERENCE_PAYLOAD["inertia"])
    np.testing.assert_array_equal(d.payload.inertia, p.inertia)
    assert isinstance(d, Design) and d.struts.is_dissipative is False  # the note gives no damping
    with pytest.raises(InputError, match="one of cubic"):
        note_design("square")
