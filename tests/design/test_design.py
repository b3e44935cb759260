"""Tests of hexiso.design: objectives, problems, the global solver and design maps."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

# The note's reference payload (docs/theory.md, section 6).
from note_problems import FIXED, H0, IXX, IZZ, PAYLOAD, M  # reference payload, note Table 1

from hexiso.core import closed_form as cf
from hexiso.core.geometry import Hexapod, symmetric_joints
from hexiso.design import (
    Band,
    Bound,
    DesignProblem,
    closed_form_kappa,
    design_preset,
    evaluate,
    expand,
    fixed_values,
    numerical_kappa,
    optimize,
    preset,
)
from hexiso.design.maps import design_map
from hexiso.errors import InputError, OptimizationError
from hexiso.io.config import load_design, parse_design
from hexiso.io.document import DesignDocument
from hexiso.io.writers import design_to_dict
from hexiso.isolator.model import Design
from hexiso.isolator.system import IsolationSystem

BOUND = (4 * IXX / IZZ) ** 0.25  # docs/theory.md, section 4: kappa >= (4 I/I_zz)^(1/4)


def _on_payload(rp, rb, phi, theta, H, h):
    """The designs with the note's reference payload (closed-form design variables)."""
    return cf.SymmetricDesign(
        rp, rb, phi, theta, height=H, mass=M, Ixx=IXX, Iyy=IXX, Izz=IZZ, com_height=h
    )


def _random_designs(n, seed=3):
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(0.1, 0.3, n),
        rng.uniform(0.1, 0.5, n),
        rng.uniform(0.0, 1.0, n),
        rng.uniform(1.2, 2.6, n),
        rng.uniform(0.05, 0.6, n),
        rng.uniform(-0.1, 0.1, n),
    )


# ------------------------------------------------------------------ objectives
def test_closed_form_kappa_matches_general_model():
    # docs/theory.md, sections 2-3: kappa from the eigenvalues of (J^T J, M)
    rp, rb, phi, th, H, h = _random_designs(500)
    k_cf = closed_form_kappa(_on_payload(rp, rb, phi, th, H, h))
    p, b = symmetric_joints(rp, rb, phi, th)
    com = np.zeros((500, 3))
    com[:, 2] = h
    k_num = numerical_kappa(p, b, H, M, com, np.diag([IXX, IXX, IZZ]))
    np.testing.assert_allclose(k_cf, k_num, rtol=1e-10)
    np.testing.assert_allclose(k_cf, cf.kappa(_on_payload(rp, rb, phi, th, H, h)), rtol=1e-12)


@pytest.mark.parametrize("subset", [("rx", "ry", "rz"), ("x", "y", "z"), ("z", "rz")])
def test_subset_kappa_closed_form_matches_general_model(subset):
    rp, rb, phi, th, H, h = _random_designs(300, seed=5)
    k_cf = closed_form_kappa(_on_payload(rp, rb, phi, th, H, h), subset)
    p, b = symmetric_joints(rp, rb, phi, th)
    com = np.zeros((300, 3))
    com[:, 2] = h
    k_num = numerical_kappa(p, b, H, M, com, np.diag([IXX, IXX, IZZ]), subset)
    np.testing.assert_allclose(k_cf, k_num, rtol=1e-8)


def test_kappa_does_not_depend_on_k():
    hexa = Hexapod.symmetric(0.178, 0.3, 10.0, 110.0, 0.2)
    k1 = IsolationSystem(hexa, PAYLOAD, 500.0).modes().kappa
    k2 = IsolationSystem(hexa, PAYLOAD, 4321.0).modes().kappa
    assert k1 == pytest.approx(k2, rel=1e-12)  # note Eq. 14: k cancels


def test_kappa_bound_holds_for_any_com_height():
    # docs/theory.md, section 4; the pair product does not depend on h, so the bound holds
    # for every symmetric design, decoupled or not
    rp, rb, phi, th, H, h = _random_designs(20000, seed=11)
    k = closed_form_kappa(_on_payload(rp, rb, phi, th, H, h))
    assert np.min(k) >= BOUND * (1 - 1e-12)


# ------------------------------------------------------------------ note-ldi
def _general_model(result):
    d = result.design
    hexa = Hexapod.symmetric(*(d[k] for k in list(FIXED)[:5]))
    return IsolationSystem(hexa, PAYLOAD.shifted(d["payload_offset"]), d["stiffness"]).modes()


def test_ldi_optimum_reevaluated_by_general_model(ldi):
    m = _general_model(ldi)
    np.testing.assert_allclose(m.frequencies_hz, ldi.frequencies_hz, rtol=1e-12)
    assert m.kappa == pytest.approx(ldi.kappa, rel=1e-12)
    assert ldi.kappa == pytest.approx(ldi.kappa_search, rel=1e-10)
    assert ldi.feasible
    assert all(c["satisfied"] for c in ldi.constraints)
    d = ldi.design
    assert d["payload_pair_angle_deg"] + d["base_pair_angle_deg"] == pytest.approx(120.0)
    assert 0.0 <= d["payload_pair_angle_deg"] <= 60.0
    assert 0.2 <= d["base_radius"] <= 0.5
    assert 0.095 <= d["height"] <= 0.6
    assert 500.0 <= d["stiffness"] <= 5000.0
    assert d["payload_radius"] == 0.178
    assert ldi.band_fits  # 1 to 3 Hz (note section IV.C)
    assert ldi.flat_directions == ()  # theta + phi = 120 deg fixes theta - phi
    assert ldi.certificate_gap >= -1e-12


def test_ldi_no_worse_than_dense_grid(ldi):
    phi = np.linspace(0.0, 59.9, 61)
    rb = np.linspace(0.2, 0.5, 61)
    H = np.linspace(0.095, 0.6, 61)
    P, R, Hh = np.meshgrid(phi, rb, H, indexing="ij")
    k = closed_form_kappa(_on_payload(0.178, R, np.radians(P), np.radians(120.0 - P), Hh, H0))
    i = np.unravel_index(np.argmin(k), k.shape)
    hexa = Hexapod.symmetric(0.178, R[i], P[i], 120.0 - P[i], Hh[i])
    grid_best = IsolationSystem(hexa, PAYLOAD, 1000.0).modes().kappa
    assert grid_best == pytest.approx(float(k[i]), rel=1e-10)
    assert ldi.kappa <= grid_best + 1e-12


def test_ldi_beats_note_table1(ldi):
    # note Table 1 LDI design with the reference payload: kappa 3.4627 (hexiso modes
    # examples/note_ldi.toml); the note's Table 2 claims 1.95 / 1.00
    note = IsolationSystem(Hexapod.symmetric(0.178, 0.2, 0.0, 120.0, 0.0951), PAYLOAD, 546.4)
    assert note.modes().kappa == pytest.approx(3.4627, abs=1e-4)
    assert ldi.kappa < note.modes().kappa
    assert ldi.kappa >= BOUND


def test_ldi_decoupled(ldi_decoupled, ldi):
    r = ldi_decoupled
    assert abs(r.center_of_mass_height - r.compliance_center_height) < 1e-12
    assert r.feasible
    assert r.kappa >= ldi.kappa - 1e-9  # one more constraint cannot help
    d = r.design
    hexa = Hexapod.symmetric(*(d[k] for k in list(FIXED)[:5]))
    K = IsolationSystem(hexa, PAYLOAD, d["stiffness"]).stiffness_matrix([0.0, 0.0, H0])
    # h = h*: about the CoM, K_x,ry = K_y,rx = 0 (docs/theory.md, section 4, Eq. 3)
    assert abs(K[0, 4]) < 1e-10 * K[0, 0] and abs(K[1, 3]) < 1e-10 * K[0, 0]
    assert r.certificate_gap >= -1e-12


# ------------------------------------------------------------------ note-di
def test_di_rotational_isotropy(di):
    f = di.frequencies_hz
    rot = [f[i] for i, d in enumerate(di.dominant_dof) if d in ("rx", "ry", "rz")]
    assert len(rot) == 3
    assert (max(rot) - min(rot)) / max(rot) < 1e-6  # f2 = f3 = f5 (note Eq. 10, corrected)
    assert abs(di.center_of_mass_height - di.compliance_center_height) < 1e-12
    assert all(c["satisfied"] for c in di.constraints)
    m = _general_model(di)
    np.testing.assert_allclose(m.frequencies_hz, f, rtol=1e-12)


def test_di_kappa_is_fixed_by_rp_and_h(di):
    # On h = h*, H = H*: e/D = t = -h/(R_P a), a = sqrt(2 I_yy/I_zz); since
    # D^2 = e^2 + R_B^2 s^2, f_rot^2/f_lat^2 = 2 m R_P^2 (1 - t^2)/I_zz for every feasible
    # design (docs/theory.md, section 4, Eqs. 12-13): the whole feasible set has one kappa.
    a = math.sqrt(2 * IXX / IZZ)
    t = -H0 / (0.178 * a)
    expected = math.sqrt(2 * M * 0.178**2 * (1 - t * t) / IZZ)
    assert di.kappa == pytest.approx(expected, rel=1e-9)
    assert any("base_radius" in s for s in di.flat_directions)


def test_di_flat_angle_direction_stated(di):
    assert "payload_pair_angle_deg + base_pair_angle_deg" in di.flat_directions
    assert "payload_pair_angle_deg + base_pair_angle_deg" in di.as_dict()["flat_directions"]


def test_adapter_reaches_rotational_isotropy_kappa():
    r = optimize(DesignDocument.load("examples/custom_problem.toml").problem())
    # docs/theory.md, section 4: with H = H*, kappa = sqrt(4 I_yy/I_zz) = 1.9706
    assert r.kappa == pytest.approx(math.sqrt(4 * IXX / IZZ), rel=1e-9)
    assert "payload_offset" in r.design_section()
    assert abs(r.center_of_mass_height - r.compliance_center_height) < 1e-12


def test_flat_direction_detected_when_both_angles_free():
    p = DesignProblem(
        name="t",
        payload=PAYLOAD,
        bounds=(
            Bound("payload_pair_angle_deg", 0.0, 60.0),
            Bound("base_pair_angle_deg", 60.0, 180.0),
            Bound("height", 0.1, 0.4),
        ),
        fixed=FIXED,
        samples=1024,
        certificate_samples=4096,
    )
    r = optimize(p)
    assert "payload_pair_angle_deg + base_pair_angle_deg" in r.flat_directions
    # and it is real: the same theta - phi gives the same kappa
    v, _ = expand(p, np.array([[10.0, 110.0, 0.2], [30.0, 130.0, 0.2]]))
    k = evaluate(p, v)
    assert k[0] == pytest.approx(k[1], rel=1e-13)


# ------------------------------------------------------------------ band rules
def test_band_rules():
    p = DesignProblem(
        name="t",
        payload=PAYLOAD,
        bounds=(Bound("height", 0.1, 0.4), Bound("stiffness", 1.0, 1e5)),
        fixed={
            **FIXED,
            "base_radius": 0.4,
            "payload_pair_angle_deg": 10.0,
            "base_pair_angle_deg": 110.0,
        },
        band=Band(1.0, 3.0, "centre"),
        samples=256,
        certificate_samples=1024,
    )
    r = optimize(p)
    f = r.frequencies_hz
    assert math.sqrt(f[0] * f[-1]) == pytest.approx(math.sqrt(3.0), rel=1e-10)
    p2 = dataclasses.replace(p, band=Band(1.0, 3.0, "lowest"))
    r2 = optimize(p2)
    assert r2.frequencies_hz[0] == pytest.approx(1.0, rel=1e-10)


# ------------------------------------------------------------------ bad input
def test_inverted_and_empty_bounds():
    with pytest.raises(InputError, match="inverted"):
        DesignProblem("t", PAYLOAD, (Bound("height", 0.5, 0.1),), FIXED)
    with pytest.raises(InputError, match="non-empty"):
        DesignProblem("t", PAYLOAD, (Bound("height", 0.2, 0.2),), FIXED)


def test_bound_of_a_fixed_variable_is_named():
    problem = DesignProblem("t", PAYLOAD, (Bound("height", 0.1, 0.2),), FIXED)
    assert problem.bound_of("height") == Bound("height", 0.1, 0.2)
    with pytest.raises(InputError, match=r"design.variables = 'base_radius': .*with bounds"):
        problem.bound_of("base_radius")


def test_not_a_design_parameter():
    with pytest.raises(InputError, match="a design parameter"):
        DesignProblem("t", PAYLOAD, (Bound("mass", 1.0, 2.0),), FIXED)


def test_band_narrower_than_bound():
    with pytest.raises(InputError, match=r"f_hi/f_lo >= 1\.40"):
        preset_band = Band(1.0, 1.3)
        DesignProblem("t", PAYLOAD, (Bound("height", 0.1, 0.2),), FIXED, band=preset_band)


def test_objective_naming_no_mode():
    with pytest.raises(InputError, match="at least two"):
        DesignProblem("t", PAYLOAD, (Bound("height", 0.1, 0.2),), FIXED, objective=())
    with pytest.raises(InputError, match="DOF names"):
        DesignProblem("t", PAYLOAD, (Bound("height", 0.1, 0.2),), FIXED, objective=("q", "x"))


def test_infeasible_constraints_give_closest_point():
    # h = h* through the height needs R_B cos(beta) > R_P for h > 0 (Eq. 3): impossible
    # with R_B < R_P
    p = DesignProblem(
        "t",
        PAYLOAD,
        (Bound("base_radius", 0.1, 0.15), Bound("height", 0.1, 0.5)),
        FIXED,
        decouple=True,
        samples=256,
    )
    with pytest.raises(OptimizationError, match=r"infeasible constraints.*Closest point"):
        optimize(p)


def test_design_map_vectorised(ldi):
    p = preset("note-ldi", PAYLOAD, FIXED)
    dm = design_map(p, "payload_pair_angle_deg", "height", ldi.design, resolution=31)
    assert dm.kappa.shape == (31, 31)
    assert np.nanmin(dm.kappa) >= ldi.kappa - 1e-9
    with pytest.raises(InputError, match="eliminated"):
        design_map(p, "base_pair_angle_deg", "height", ldi.design)
    with pytest.raises(InputError, match="design parameter"):
        design_map(p, "mass", "height", ldi.design)


def test_fixed_values_of_note_file():
    df = load_design("examples/note_di.toml")
    fx = fixed_values(df)
    assert fx["stiffness"] == 596.9  # note Table 1, dynamic isotropy column
    assert fx["payload_pair_angle_deg"] == 40.0


def test_to_design_file_is_the_optimum(di):
    d = di.to_design_file()
    assert isinstance(d, Design)
    assert d.hexapod is di.hexapod and d.payload is di.payload
    np.testing.assert_array_equal(d.stiffness, np.full(6, di.stiffness))
    np.testing.assert_array_equal(d.damping, np.zeros(6))  # undamped, as the note gives them
    np.testing.assert_allclose(d.system().modes().frequencies_hz, di.frequencies_hz, rtol=1e-12)
    # the design file it writes reads back as the same design
    back = parse_design(design_to_dict(d.hexapod, d.payload, d.stiffness, d.damping))
    assert fixed_values(back) == {**di.design_section(), "payload_offset": 0.0}


def test_problem_from_file_presets_and_design_section():
    doc = DesignDocument.load("examples/note_di.toml")
    p = doc.problem("note-di")
    assert p.name == "note-di" and p.rotational_isotropy
    assert p.fixed["stiffness"] == 596.9  # note Table 1, dynamic isotropy column
    assert doc.problem().name == "note-ldi"  # no [design] section
    with pytest.raises(InputError, match=r"\[design\] section"):
        doc.problem("file")
    custom = DesignDocument.load("examples/custom_problem.toml").problem()
    assert custom.name == "custom_problem.toml" and "payload_offset" in custom.free
    # the presets of hexiso.design, which reads no file (docs/architecture.md)
    assert design_preset(doc.design(), "note-di").fixed == p.fixed
