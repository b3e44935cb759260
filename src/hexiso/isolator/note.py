"""The note's designs and its reference payload as objects.

The published values are in :mod:`hexiso.reference`; this module builds the
:class:`~hexiso.core.payload.RigidPayload` and :class:`~hexiso.isolator.model.Design`
objects from them.
"""

from __future__ import annotations

import numpy as np

from hexiso.core.geometry import Hexapod
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import SpringDamper
from hexiso.errors import InputError
from hexiso.isolator.model import Design
from hexiso.reference import NOTE_TABLE1, NOTE_TABLE4, REFERENCE_PAYLOAD

__all__ = ["note_design", "reference_payload"]


def reference_payload() -> RigidPayload:
    """The reference payload (docs/theory.md, section 6) as a RigidPayload."""
    p = REFERENCE_PAYLOAD
    return RigidPayload(p["mass"], p["center_of_mass"], p["inertia"])


def note_design(
    name: str = "cubic", payload: RigidPayload | None = None, damping: float = 0.0
) -> Design:
    """A design of the note with the reference payload (or another).

    Parameters
    ----------
    name : {"cubic", "note-ldi", "note-di"}
        Table 4 (cubic) or a Table 1 design, as published.
    payload : RigidPayload, optional
        The reference payload by default.
    damping : float
        Strut damping, N s/m (the note gives none).

    Returns
    -------
    Design
        Six equal spring-damper struts of the published stiffness, N/m.
    """
    table = {"cubic": NOTE_TABLE4, **NOTE_TABLE1}
    if name not in table:
        raise InputError("design", name, "one of " + ", ".join(table))
    t = dict(table[name])
    k = float(t.pop("stiffness"))
    struts = SpringDamper(np.full(6, k), np.full(6, float(damping)))
    return Design(Hexapod.symmetric(**t), payload or reference_payload(), struts)
