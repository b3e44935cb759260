"""Transmissibility plots: coincident curves (x = y of a symmetric design) stay visible."""

from __future__ import annotations

import numpy as np
import pytest

from hexiso.core.geometry import Hexapod
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import SpringDamper
from hexiso.errors import InputError
from hexiso.response import frequency_grid, rigid_model, transmissibility
from hexiso.response.plots import coincident_curves, plot_transmissibility

# Note Table 4: the cubic hexapod, k = 710 N/m, and the reference payload (docs/theory.md,
# section 6); three-fold symmetry about z makes the x and y (rx and ry) responses equal.
CUBIC = Hexapod.symmetric(0.178, 0.178, 0.0, 120.0, 0.1259)
PAYLOAD = RigidPayload(14.233, [0.0, 0.0, 0.03592], [0.19728, 0.19728, 0.20323])
STRUTS = SpringDamper(710.0, 5.0)


def _response(payload: RigidPayload):
    return transmissibility(rigid_model(CUBIC, payload, STRUTS), frequency_grid(0.1, 1000, 80))


def test_groups_of_equal_columns() -> None:
    f = np.geomspace(0.1, 100, 50)
    a, b = 1 / (1 + f), np.sqrt(f)
    curves = np.column_stack([a, b, a * (1 + 1e-9), b * (1 + 1e-3), np.zeros_like(f), 0 * f])
    assert coincident_curves(curves) == [(0, 2), (1,), (3,), (4, 5)]
    assert coincident_curves(curves, rtol=2e-3) == [(0, 2), (1, 3), (4, 5)]
    assert coincident_curves(curves, rtol=0.0) == [(0,), (1,), (2,), (3,), (4, 5)]
    assert coincident_curves(curves.astype(complex) * 1j) == [(0, 2), (1,), (3,), (4, 5)]
    with pytest.raises(InputError):
        coincident_curves(a)


def test_symmetric_design_is_drawn_x_equals_y() -> None:
    response = _response(PAYLOAD)
    assert coincident_curves(response.diagonal()) == [(0, 1), (2,), (3, 4), (5,)]
    _, ax = plot_transmissibility(response)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["x = y", "z", "rx = ry", "rz", "||T||_F/sqrt(6)"]
    curves = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]  # not the markers
    assert len(curves) == 7  # six axes and the Frobenius curve: none left out
    solid = [ln for ln in curves if ln.get_linestyle() == "-"]
    dashed = [ln for ln in curves if ln.get_linestyle() != "-"]
    assert len(solid) == 4 and len(dashed) == 3  # y over x, ry over rx, the Frobenius curve
    # the dashed one is drawn after (over) the solid one it coincides with, another colour
    first_y = curves.index(dashed[0])
    assert curves[first_y - 1].get_linestyle() == "-"
    assert dashed[0].get_color() != curves[first_y - 1].get_color()


def test_asymmetric_design_has_one_entry_per_axis() -> None:
    # the centre of mass off the axis: x and y differ
    off = RigidPayload(14.233, [0.03, 0.0, 0.03592], [0.19728, 0.19728, 0.20323])
    response = _response(off)
    assert coincident_curves(response.diagonal()) == [(0,), (1,), (2,), (3,), (4,), (5,)]
    _, ax = plot_transmissibility(response, frobenius=False)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["x", "y", "z", "rx", "ry", "rz"]
    curves = [ln for ln in ax.get_lines() if len(ln.get_xdata()) > 2]
    assert all(ln.get_linestyle() == "-" for ln in curves)
