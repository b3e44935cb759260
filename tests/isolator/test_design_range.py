"""A design file outside the numerical range is refused naming its key (issue 11, item 2)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from hexiso.errors import InputError
from hexiso.io.config import parse_design

NOTE_DI = Path(__file__).resolve().parents[2] / "examples" / "note_di.toml"


@pytest.mark.parametrize(
    "section, key, value",
    [
        ("payload", "mass", 1e-300),
        ("payload", "mass", 2**63 - 1),
        ("payload", "center_of_mass", [1000.0, 0.0, 0.0]),
        ("payload", "inertia", [1e300, 1e300, 1e300]),
        ("struts", "stiffness", [1.0, 1.0, 1.0, 1.0, 1.0, 1e12]),
        ("struts", "stiffness", 1e-300),
    ],
)
def test_design_file_refused_naming_the_key(section, key, value):
    doc = tomllib.loads(NOTE_DI.read_text())
    doc[section][key] = value
    with pytest.raises(InputError) as info:
        parse_design(doc)
    assert info.value.field == f"{section}.{key}"


def test_near_singular_symmetric_design_names_the_base_angle():
    doc = tomllib.loads(NOTE_DI.read_text())
    doc["hexapod"].update(
        payload_radius=0.2,
        base_radius=0.2,
        payload_pair_angle_deg=60.0,
        base_pair_angle_deg=60.0001,
    )
    with pytest.raises(InputError) as info:
        parse_design(doc)
    assert info.value.field == "hexapod.base_pair_angle_deg"
