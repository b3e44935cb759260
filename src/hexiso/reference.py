"""Published values of the reference note, in one place.

The note ("Design of a Vibration Isolation System for the Space Telescope") gives its
designs in Tables 1 and 4 and their frequencies in Tables 2 and 5. The reference payload
is not printed in the note: docs/theory.md, section 6, derives it
from Tables 4 and 5 (it
is the one physical solution, with the CoM beyond the payload joint plane).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

__all__ = [
    "NOTE_EQ15",
    "NOTE_TABLE1",
    "NOTE_TABLE2_HZ",
    "NOTE_TABLE4",
    "NOTE_TABLE5_COUPLING",
    "NOTE_TABLE5_HZ",
    "REFERENCE_PAYLOAD",
]

#: The reference payload: mass kg, CoM in {P} m, principal inertia about the CoM kg m^2.
REFERENCE_PAYLOAD: Mapping[str, Any] = {
    "mass": 14.233,
    "center_of_mass": (0.0, 0.0, 0.03592),
    "inertia": (0.19728, 0.19728, 0.20323),
}

#: The cubic hexapod of note Table 4 (m, deg, N/m).
NOTE_TABLE4: Mapping[str, float] = {
    "payload_radius": 0.178,
    "base_radius": 0.178,
    "payload_pair_angle_deg": 0.0,
    "base_pair_angle_deg": 120.0,
    "height": 0.1259,
    "stiffness": 710.0,
}

#: Note Table 5: natural frequencies of the cubic design, Hz.
NOTE_TABLE5_HZ: tuple[float, ...] = (1.00, 1.00, 1.59, 2.34, 2.34, 2.90)

#: Note Table 5 mode shapes read as a translation/rotation ratio per mode, m/rad.
NOTE_TABLE5_COUPLING: tuple[float, ...] = (0.13, 0.13, 0.0, 0.12, 0.12, 0.0)

#: The note's Table 1 designs, as published (m, deg, N/m).
NOTE_TABLE1: Mapping[str, Mapping[str, float]] = {
    "note-ldi": {
        "payload_radius": 0.178,
        "base_radius": 0.200,
        "payload_pair_angle_deg": 0.0,
        "base_pair_angle_deg": 120.0,
        "height": 0.0951,
        "stiffness": 546.4,
    },
    "note-di": {
        "payload_radius": 0.178,
        "base_radius": 0.200,
        "payload_pair_angle_deg": 40.0,
        "base_pair_angle_deg": 140.0,
        "height": 0.0956,
        "stiffness": 596.9,
    },
}

#: The note's Table 2 frequencies of those designs, Hz. They do not follow from Table 1
#: with any rigid payload (docs/theory.md, section 6).
NOTE_TABLE2_HZ: Mapping[str, tuple[float, ...]] = {
    "note-ldi": (1.00, 1.00, 1.92, 1.92, 1.93, 1.95),
    "note-di": (1.05, 1.05, 2.04, 2.18, 2.18, 2.18),
}

#: Note Eq. 15: the published mode matrix of the adopted (dynamic-isotropy) design.
NOTE_EQ15: tuple[tuple[float, ...], ...] = (
    (1, 0.02, 0, 0, 0, 0),
    (0.02, -1, 0, 0, 0, 0),
    (0, 0, 1, 0, 0, 0),
    (0, 0, 0, -1, 0, 0),
    (0, 0, 0, 0, 1, -0.03),
    (0, 0.02, 0, 0, -0.03, 1),
)
