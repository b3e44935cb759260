"""The optics' positions read from the output rows, and their order against a prescription.

A rigid rotation ``theta`` of the interface moves an optic at lever arm ``r`` (from the
interface point) by ``theta x r``: its rows' translation-per-rotation block is
``-skew(r)`` (docs/theory.md, section 11), so the rows give each optic's position. A
first-order Cassegrain prescription places the vertices on the optical axis (z of {P}):
the secondary ``d`` above the primary, the focal plane ``back_focal_distance`` below it
(docs/theory.md, section 8). :func:`identify_order` compares the two for every order of
the three optics; the order whose positions fit, when it is not the one given, says
which output rows belong to which optic.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hexiso.structure.prescription import CassegrainPrescription
from hexiso.structure.reduced import ReducedModel

__all__ = [
    "ORDER_MATCH",
    "ROLES",
    "OrderIdentification",
    "identify_order",
    "lever_arm",
    "lever_arms",
    "optics_order_text",
    "prescription_vertices",
    "rows_order",
]

Array = NDArray[np.float64]

#: The optics of a prescription, in the order a layout lists them.
ROLES = ("primary", "secondary", "focal plane")
#: An order fits when every vertex is within this share of the prescription's largest
#: length of where the prescription puts it (a vertex grid placed to a few millimetres
#: on a metre-sized telescope fits; another order misses by a separation or more).
ORDER_MATCH = 0.05


def lever_arm(block: Array) -> Array:
    """r (3,) from a translation-per-rotation block ``B = -skew(r)`` (its skew part)."""
    A = 0.5 * (block - block.T)
    return np.array([A[1, 2], A[2, 0], A[0, 1]])


def lever_arms(outputs: Array, R: Array, optics: tuple[str, ...]) -> dict[str, Array]:
    """Each optic's lever arm from the interface point, m.

    Parameters
    ----------
    outputs : (6 k, n) ndarray
        The output rows.
    R : (n, 6) ndarray
        The rigid-body modes (unit motions of the interface point).
    optics : tuple of str
        The k names.
    """
    return {
        name: lever_arm((outputs[6 * i : 6 * i + 6] @ R)[:3, 3:]) for i, name in enumerate(optics)
    }


def prescription_vertices(p: CassegrainPrescription[None]) -> Array:
    """(3, 3): the primary's, the secondary's and the focus's positions relative to the
    primary's vertex, on the optical axis z of {P}, m."""
    z = np.array([0.0, p.separation, -p.back_focal_distance])
    out = np.zeros((3, 3))
    out[:, 2] = z
    return out


@dataclass(frozen=True)
class OrderIdentification:
    """The optics' rows against a prescription's vertices.

    Attributes
    ----------
    given_error : float
        How far the rows given as primary, secondary, focal plane are from the
        prescription's vertices: the largest distance over its largest length.
    best : tuple of int
        ``best[j]``: the row block (0, 1, 2) that fits role j of :data:`ROLES` best.
    best_error : float
        Its error, as ``given_error``.
    """

    given_error: float
    best: tuple[int, ...]
    best_error: float

    @property
    def reordered(self) -> bool:
        """True when the rows fit another order and not the one given."""
        return (
            self.best != (0, 1, 2)
            and self.best_error <= ORDER_MATCH
            and self.given_error > ORDER_MATCH
        )

    def indicated(self, names: tuple[str, ...]) -> tuple[str, ...]:
        """The names in the order of the rows, each name taken as the role of its place."""
        role_of_block = {block: j for j, block in enumerate(self.best)}
        return tuple(names[role_of_block[b]] for b in range(len(names)))


def _fit_error(points: Array, vertices: Array, scale: float) -> float:
    """Largest distance of ``points`` from ``vertices`` after the best common shift."""
    shift = np.mean(points - vertices, axis=0)
    return float(np.max(np.linalg.norm(points - vertices - shift, axis=1)) / scale)


def identify_order(arms: Array, prescription: CassegrainPrescription[None]) -> OrderIdentification:
    """Which row block is which optic of the prescription (module docstring).

    Parameters
    ----------
    arms : (3, 3) ndarray
        The lever arms of the three row blocks, in their order, m.
    prescription : CassegrainPrescription
        In m.

    Returns
    -------
    OrderIdentification
    """
    vertices = prescription_vertices(prescription)
    scale = float(np.max(np.abs(vertices)))
    errors = {
        perm: _fit_error(arms[list(perm)], vertices, scale)
        for perm in itertools.permutations(range(3))
    }
    best = min(errors, key=lambda k: errors[k])
    return OrderIdentification(errors[(0, 1, 2)], tuple(best), errors[best])


def rows_order(model: ReducedModel, R: Array) -> tuple[str, ...] | None:
    """The optics' names in the order the rows indicate, when it is not the given one
    (a model with a prescription and three optics; :func:`identify_order`), else None.

    Parameters
    ----------
    model : ReducedModel
    R : (n, 6) ndarray
        Its rigid-body modes (:meth:`ReducedModel.rigid_body_modes`).
    """
    if model.prescription is None or model.n_optics != 3:
        return None
    arms = lever_arms(model.outputs, R, model.optics)
    found = identify_order(np.array([arms[o] for o in model.optics]), model.prescription)
    return found.indicated(model.optics) if found.reordered else None


def optics_order_text(given: tuple[str, ...], indicated: tuple[str, ...]) -> str:
    """What the rows say of the optics' order, in words."""
    roles = ", ".join(f"{n} the {r}" for n, r in zip(given, ROLES, strict=True))
    return (
        f"the optics {list(given)} are read as {roles}, but the output rows' lever arms fit "
        f"the prescription's vertices in the order {list(indicated)}"
    )
