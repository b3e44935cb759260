"""The picture of a hexapod design: its artists and the compliance centre it marks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hexiso import Hexapod, RigidPayload
from hexiso.core.struts import SpringDamper
from hexiso.isolator.model import Design
from hexiso.isolator.plots import compliance_centre_height, hexapod_picture, plot_hexapod

# The note's Table 1 DI design (m, deg) with the reference payload (docs/theory.md,
# section 6): its CoM is not at the compliance centre, so the two marks differ.
RP, RB, PHI, THETA, H = 0.178, 0.2, 40.0, 80.0, 0.1
COM = (0.0, 0.0, 0.03592)


def _design(hexapod: Hexapod, k: float | list[float] = 600.0) -> Design:
    payload = RigidPayload(14.233, COM, (0.19728, 0.19728, 0.20323))
    return Design(hexapod, payload, SpringDamper(np.broadcast_to(k, 6).astype(float)))


@pytest.fixture
def design() -> Design:
    return _design(Hexapod.symmetric(RP, RB, PHI, THETA, H))


def _eq3(rp: float, rb: float, phi_deg: float, theta_deg: float, height: float) -> float:
    """h* = -R_P H e / D^2 (note Eq. 3, corrected; docs/theory.md, section 4)."""
    beta = math.radians(theta_deg - phi_deg) / 2
    e = rp - rb * math.cos(beta)
    D2 = rp**2 + rb**2 - 2 * rp * rb * math.cos(beta)
    return -rp * height * e / D2


def test_compliance_centre_is_eq3_and_decouples_k(design):
    hs = compliance_centre_height(design)
    assert hs == pytest.approx(_eq3(RP, RB, PHI, THETA, H), rel=1e-12)
    # About (0, 0, h*) the lateral translation-tilt terms of K vanish (the definition).
    K = design.system().stiffness_matrix(reference_point=[0.0, 0.0, hs])
    assert abs(K[0, 4]) < 1e-9 * K[0, 0] and abs(K[1, 3]) < 1e-9 * K[1, 1]


def test_compliance_centre_of_a_general_geometry_from_k(design):
    # The same joints without the symmetric parameters: the value read from K.
    hx = design.hexapod
    general = _design(Hexapod.from_joints(hx.payload_joints, hx.base_joints, hx.height))
    assert general.hexapod.parameters is None
    assert compliance_centre_height(general) == pytest.approx(
        _eq3(RP, RB, PHI, THETA, H), rel=1e-10
    )
    # Unequal struts take the same path (the closed form assumes equal struts).
    uneven = _design(hx, [600.0, 610.0, 590.0, 600.0, 605.0, 595.0])
    hs = compliance_centre_height(uneven)
    K = uneven.system().stiffness_matrix(reference_point=[0.0, 0.0, hs])
    assert abs(K[0, 4] * K[0, 0] - K[1, 3] * K[1, 1]) < 1e-9 * K[0, 0] ** 2


def _by_gid(ax, prefix: str) -> list:
    return [ln for ln in ax.get_lines() if (ln.get_gid() or "").startswith(prefix)]


def test_figure_has_six_struts_joints_and_both_centres(design):
    fig = plot_hexapod(design, title="t", subtitle="s")
    ax3, ax2 = fig.axes[:2]
    assert ax3.name == "3d" and ax2.name != "3d"
    for ax in (ax3, ax2):
        assert len(_by_gid(ax, "strut-")) == 6
        assert len(_by_gid(ax, "base-joints")) == 1 and len(_by_gid(ax, "payload-joints")) == 1
    # The 3-D marks, in mm: the CoM at H + h, the compliance centre at H + h* on the axis.
    (com,) = [ln for ln in ax3.get_lines() if ln.get_gid() == "com"]
    (cc,) = [ln for ln in ax3.get_lines() if ln.get_gid() == "compliance-centre"]
    _, _, zc = com.get_data_3d()
    x, y, zs = cc.get_data_3d()
    assert zc[0] == pytest.approx(1e3 * (H + COM[2]))
    assert zs[0] == pytest.approx(1e3 * (H + _eq3(RP, RB, PHI, THETA, H)))
    assert x[0] == 0 and y[0] == 0
    # Each strut joins a base joint (z = 0) to its payload joint (z = H), in mm.
    for line in _by_gid(ax3, "strut-"):
        assert sorted(line.get_data_3d()[2]) == pytest.approx([0.0, 1e3 * H])
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert any("centre of mass" in t and f"{1e3 * COM[2]:.1f} mm" in t for t in labels)
    assert any("compliance centre" in t for t in labels)
    assert ax2.get_xlabel() == "x (mm)" and ax3.get_zlabel() == "z (mm)"


def test_picture_points_are_in_frame_b(design):
    pic = hexapod_picture(design)
    assert np.allclose(pic.payload_joints[:, 2], H) and np.allclose(pic.base_joints[:, 2], 0)
    assert pic.base_radius == pytest.approx(RB) and pic.payload_radius == pytest.approx(RP)
    assert np.allclose(pic.center_of_mass, [0, 0, H + COM[2]])
