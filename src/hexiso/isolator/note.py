"""The note's designs and its reference payload as objects.

The published values are in :mod:`hexiso.reference`; this module builds the
:class:`~hexiso.core.payload.RigidPayload` and :class:`~hexiso.isolator.model.Design`
objects from them, and says whether a design or a payload is the note's
(:func:`is_table4`, :func:`is_reference_payload`).
"""

from __future__ import annotations

import math

import numpy as np

from hexiso.core.geometry import Hexapod
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import SpringDamper
from hexiso.errors import InputError
from hexiso.isolator.model import Design
from hexiso.reference import NOTE_TABLE1, NOTE_TABLE4, REFERENCE_PAYLOAD

__all__ = ["is_reference_payload", "is_table4", "note_design", "reference_payload"]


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

    Examples
    --------
    >>> d = note_design("cubic")  # note Table 4
    >>> d.hexapod.parameters.height, float(d.stiffness[0])
    (0.1259, 710.0)
    >>> d.payload.mass
    14.233
    """
    table = {"cubic": NOTE_TABLE4, **NOTE_TABLE1}
    if name not in table:
        raise InputError("design", name, "one of " + ", ".join(table))
    t = dict(table[name])
    k = float(t.pop("stiffness"))
    struts = SpringDamper(np.full(6, k), np.full(6, float(damping)))
    return Design(Hexapod.symmetric(**t), payload or reference_payload(), struts)


def is_table4(design: Design) -> bool:
    """Whether a design is note Table 4 (the cubic hexapod, k = 710 N/m).

    Examples
    --------
    >>> is_table4(note_design("cubic")), is_table4(note_design("note-di"))
    (True, False)
    """
    p = design.hexapod.parameters
    if p is None:
        return False
    d = p.as_dict()
    k = np.asarray(design.stiffness, float)
    same = all(math.isclose(d[key], NOTE_TABLE4[key], abs_tol=1e-9) for key in d)
    return bool(same and np.allclose(k, NOTE_TABLE4["stiffness"], rtol=1e-9))


def is_reference_payload(payload: RigidPayload) -> bool:
    """Whether a payload is the note's reference payload (docs/theory.md, section 6).

    Examples
    --------
    >>> is_reference_payload(reference_payload())
    True
    """
    ref = REFERENCE_PAYLOAD
    return bool(
        math.isclose(payload.mass, ref["mass"], rel_tol=1e-9)
        and np.allclose(payload.center_of_mass, ref["center_of_mass"], atol=1e-9)
        and np.allclose(payload.inertia, np.diag(ref["inertia"]), atol=1e-9)
    )
