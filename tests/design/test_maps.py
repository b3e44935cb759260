"""Design maps: the constraints that bound the feasible region, h - h*, the plane through
a design, and their figures (artists and labels, not pixels)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from note_problems import FIXED, PAYLOAD

from hexiso import Hexapod
from hexiso.core.struts import SpringDamper
from hexiso.design import PARAMETERS, preset
from hexiso.design.maps import MapConstraint, design_map, plane_problem, point_kappa
from hexiso.design.objective import constraint_terms, expand
from hexiso.design.plots import (
    ISO_KAPPA_RISES,
    VARIABLE_AXES,
    axis_label,
    contour_notes,
    is_flat,
    plot_design_map,
)
from hexiso.errors import InputError
from hexiso.isolator.model import Design

RB, PHI = "base_radius", "payload_pair_angle_deg"


@pytest.fixture(scope="module")
def di_map(di):
    return design_map(preset("note-di", PAYLOAD, FIXED), RB, PHI, di.design, resolution=25)


@pytest.fixture(scope="module")
def ldi_map(ldi):
    return design_map(preset("note-ldi", PAYLOAD, FIXED), RB, PHI, ldi.design, resolution=25)


def test_constraint_terms_add_up_to_the_violation(ldi):
    p = preset("note-ldi", PAYLOAD, FIXED)
    assert p.plan().reduced == (RB, PHI, "height")
    # R_B (m), phi (deg), H (m): inside, R_B below its bound, theta = phi, all out
    X = np.array([[0.3, 10.0, 0.2], [0.1, 10.0, 0.2], [0.3, 60.0, 0.2], [0.6, 70.0, 0.9]])
    v, viol = expand(p, X)
    total = sum(constraint_terms(p, v).values())
    np.testing.assert_array_equal(total, viol)
    assert viol[0] == 0 and (viol[1:] > 0).all()


def test_note_di_is_flat_and_its_region_is_closed_by_h_star_bound(di_map):
    # note-di: h = h* and H = H* leave kappa constant over the plane (the optimum's flat
    # directions); the plane's right edge is where H = H* passes its upper bound 0.6 m.
    assert is_flat(di_map)
    H = di_map.derived["height"]
    upper = di_map.violated[MapConstraint("upper", "height", 0.6)]
    assert upper.any() and (H[upper] > 0.6).all()
    assert (H[di_map.feasible] <= 0.6).all()
    # Disjoint masks whose union is the infeasible region.
    masks = np.stack(list(di_map.violated.values()))
    assert (masks.sum(axis=0) == (~di_map.feasible).astype(int)).all()
    # On this plane every design is decoupled: h - h* = 0 (Eq. 3 is an equality of it).
    assert np.nanmax(np.abs(di_map.decoupling)) < 1e-12


def test_flat_map_draws_the_feasible_region_not_colours(di_map, di):
    fig, ax = plot_design_map(di_map, optimum=di.design, title="t")
    assert len(fig.axes) == 1  # no colour bar of a constant
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("feasible: $\\kappa$ = 2.084") for t in labels)
    assert any(t == "infeasible: $H$ > 600 mm (upper bound)" for t in labels)
    notes = contour_notes(di_map)
    assert notes[0].startswith("shaded green: the feasible region")
    assert any("H > 600 mm" in n for n in notes)


def test_non_flat_map_explains_its_lines(ldi_map, ldi):
    assert not is_flat(ldi_map)
    fig, ax = plot_design_map(ldi_map, optimum=ldi.design)
    assert len(fig.axes) == 2  # the colour bar of kappa
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("= 3: above it the spectrum cannot fit the band" in t for t in labels)
    # The iso-kappa lines: 1 % ... 100 % above the plane's lowest kappa.
    kmin = float(np.nanmin(ldi_map.kappa))
    iso = [c for c in ax.collections if c.get_linewidth()[0] == 0.5]
    assert list(iso[0].levels) == pytest.approx([kmin * (1 + r) for r in ISO_KAPPA_RISES])
    assert any(t.startswith("h = h*") for t in labels)
    # The plane crosses h = h*: h - h* changes sign, and equals Eq. 3 at the optimum's
    # nearest grid point (checked against the isolation system's compliance centre).
    d = ldi_map.decoupling
    assert np.nanmin(d) < 0 < np.nanmax(d)
    i = int(np.argmin(np.abs(ldi_map.x - ldi.design[RB])))
    j = int(np.argmin(np.abs(ldi_map.y - ldi.design[PHI])))
    x, y = float(ldi_map.x[i]), float(ldi_map.y[j])
    hx = Hexapod.symmetric(0.178, x, y, 120.0 - y, ldi.design["height"])
    sysd = Design(hx, PAYLOAD, SpringDamper(np.full(6, 1000.0))).system()
    assert d[j, i] == pytest.approx(PAYLOAD.com_height - sysd.compliance_center_height)


def test_axes_use_symbols_and_marks_are_whole(ldi_map, ldi):
    assert set(VARIABLE_AXES) == set(PARAMETERS)
    _fig, ax = plot_design_map(
        ldi_map,
        optimum=ldi.design,
        marks={"corner": {RB: 0.2, PHI: 0.0}, "out": {RB: 0.1, PHI: 5.0}},
    )
    assert ax.get_xlabel() == axis_label(RB) == "base radius $R_B$ (mm)"
    assert ax.get_ylabel() == "payload pair angle $\\varphi$ (deg)"
    lines = {ln.get_gid(): ln for ln in ax.get_lines() if ln.get_gid()}
    corner, out = lines["mark:corner"], lines["mark:out"]
    assert not corner.get_clip_on()
    assert (corner.get_xdata()[0], corner.get_ydata()[0]) == (200.0, 0.0)  # mm, deg
    # The axes leave a margin around the plane: a mark on its corner is inside them.
    assert ax.get_xlim()[0] < 200.0 and ax.get_ylim()[0] < 0.0
    # A design outside the plane is drawn at its edge and says so.
    assert out.get_xdata()[0] == 200.0 and "outside the plane" in out.get_label()


def test_plane_through_a_design(cubic_hexapod, reference_payload):
    design = Design(cubic_hexapod, reference_payload, SpringDamper(np.full(6, 710.0)))
    p = plane_problem(design, RB, "height", name="cubic")
    assert p.plan().reduced == (RB, "height")
    # The design at the centre of the plane (lengths +-50 %).
    assert p.bound(RB).lower == pytest.approx(0.089) and p.bound(RB).upper == pytest.approx(0.267)
    dm = design_map(p, RB, "height", {}, resolution=5)
    assert dm.x[2] == pytest.approx(0.178) and dm.y[2] == pytest.approx(0.1259)
    # kappa at the centre is the design's own: f_max/f_min of its six modes (note Table 5).
    f = design.system().modes().frequencies_hz
    assert dm.kappa[2, 2] == pytest.approx(f[-1] / f[0], rel=1e-9)
    k, ok = point_kappa(p, {RB: 0.178, "height": 0.1259})
    assert ok and k == pytest.approx(f[-1] / f[0], rel=1e-9)
    # The frequencies at the design's stiffness (710 N/m), at the centre (note Table 5)
    # and at a corner: the general modal analysis of the hexapod built there.
    assert np.all(dm.stiffness == 710.0)
    assert (dm.f_min[2, 2], dm.f_max[2, 2]) == pytest.approx((f[0], f[-1]), rel=1e-9)
    corner = Hexapod.symmetric(0.178, float(dm.x[0]), 0.0, 120.0, float(dm.y[-1]))
    fc = Design(corner, reference_payload, SpringDamper(np.full(6, 710.0)))
    fc_hz = fc.system().modes().frequencies_hz
    assert (dm.f_min[-1, 0], dm.f_max[-1, 0]) == pytest.approx((fc_hz[0], fc_hz[-1]), rel=1e-9)
    doc = dm.as_dict()
    assert doc["f_min_hz"][2][2] == dm.f_min[2, 2] and "null_means" not in doc
    assert "band_ratio" not in doc  # a design's plane has no band
    for bad in ("stiffness", "mass"):
        with pytest.raises(InputError):
            plane_problem(design, bad, "height")
    # Angles +-30 deg within 0-180: phi = 0 gives [0, 30].
    q = plane_problem(design, PHI, "height")
    assert (q.bound(PHI).lower, q.bound(PHI).upper) == (0.0, 30.0)
    assert math.isclose(q.bound("height").upper, 1.5 * 0.1259)
