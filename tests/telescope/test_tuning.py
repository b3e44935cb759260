"""Model updating (hexiso.telescope.tuning): recovery of known parameters, mode tracking,
sensitivities against their analytic values, and the checks of the inputs."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from hexiso.errors import InputError
from hexiso.telescope import build_telescope
from hexiso.telescope.design import NonStructuralMass, TelescopeDesign
from hexiso.telescope.tuning import (
    TuningParameter,
    TuningTarget,
    evaluate_targets,
    mode_directions,
    tune,
)

#: The recovery's coarse mesh, m (about 13k DOF: a few seconds per evaluation).
COARSE = 0.2
#: The parameters the synthetic targets are made with (the start is TelescopeDesign's:
#: 15 mm struts, a 2.15 kg electronics box).
TRUTH = {"strut_width": 0.0175, "electronics_box_mass": 1.70}


def _targets(values, tol=1e-4):
    """Mass, CoM height and the first support-frame mode at the model's own values."""
    return [
        TuningTarget("mass", values[0], tol, relative=True),
        TuningTarget("com_height", values[1], 1e-6),
        TuningTarget("frequency", values[2], tol, relative=True, part="support_frame"),
    ]


@pytest.fixture(scope="module")
def recovery():
    """Fit two parameters to targets the model itself gives at TRUTH (one fit per module)."""
    truth = TelescopeDesign(**TRUTH)
    probe = [
        TuningTarget("mass", 1.0, 1.0),
        TuningTarget("com_height", 0.0, 1.0),
        TuningTarget("frequency", 1.0, 1.0, part="support_frame"),
    ]
    values, _, _ = evaluate_targets(build_telescope(truth, COARSE), probe)
    params = [
        TuningParameter("strut_width_mm", 12.0, 22.0),
        TuningParameter("electronics_box_mass_kg", 1.0, 3.0),
    ]
    lines: list[str] = []
    result = tune(
        TelescopeDesign(), params, _targets(values), mesh_size=COARSE, progress=lines.append
    )
    return SimpleNamespace(result=result, values=values, lines=lines)


def test_tuner_recovers_known_parameters(recovery):
    r = recovery.result
    fitted = {p.parameter.key: p.fitted for p in r.parameters}
    starts = {p.parameter.key: p.start for p in r.parameters}
    assert starts == pytest.approx({"strut_width_mm": 15.0, "electronics_box_mass_kg": 2.15})
    # TRUTH in the keys' units (mm, kg); the targets are met to 1e-4, so the parameters
    # to about 1e-4 / sensitivity of their range
    assert fitted["strut_width_mm"] == pytest.approx(1e3 * TRUTH["strut_width"], abs=0.02)
    assert fitted["electronics_box_mass_kg"] == pytest.approx(
        TRUTH["electronics_box_mass"], abs=0.005
    )
    assert r.all_within and r.success
    assert r.design.strut_width == pytest.approx(1e-3 * fitted["strut_width_mm"])
    assert r.evaluations == len(recovery.lines) and r.evaluations > r.iterations
    assert all(t.mode_number == 1 for t in r.targets if t.target.quantity == "frequency")


def test_sensitivities_at_the_solution_match_their_analytic_values(recovery):
    r = recovery.result
    box = r.parameters[1].fitted
    mass = r.targets[0].value
    # a lumped mass adds to the FE mass one to one: d m / d m_box = 1 kg/kg, and its
    # normalised sensitivity is m_box / m
    assert r.jacobian[0, 1] == pytest.approx(1.0, rel=1e-8)
    assert r.sensitivity[0, 1] == pytest.approx(box / mass, rel=1e-8)
    # z_c(m_box) = (m z_c + dm z_box) / (m + dm): the forward difference over the step
    # dm (2 % of the 2 kg range) is (z_box - z_c) / (m + dm) exactly, z_box the box's
    # centre (the default budget's: 15 mm below the main plate)
    z_box = r.design.main_plate_bottom_z - 0.015
    dm = 0.02 * (3.0 - 1.0)
    fd = (z_box - r.targets[1].value) / (mass + dm)
    assert r.jacobian[1, 1] == pytest.approx(fd, rel=1e-6)
    # wider struts: a heavier and stiffer frame
    assert r.jacobian[0, 0] > 0 and r.jacobian[2, 0] > 0
    assert r.sensitivity.shape == (3, 2)


def test_tuning_result_as_dict(recovery):
    d = recovery.result.as_dict()
    assert [p["key"] for p in d["parameters"]] == ["strut_width_mm", "electronics_box_mass_kg"]
    assert [t["label"] for t in d["targets"]] == ["mass", "com_height", "f support_frame"]
    assert d["all_within"] is True and d["mesh_size_mm"] == pytest.approx(1e3 * COARSE)
    assert np.array(d["sensitivity"]).shape == (3, 2)


def test_mode_tracking_follows_the_part_when_modes_swap_order():
    """Slender detector legs bring the detector's modes below the frame's: a target on
    the frame's first mode still finds the frame's mode, now the third."""
    targets = [
        TuningTarget("frequency", 1.0, 1.0, part="support_frame"),
        TuningTarget("frequency", 1.0, 1.0, mode=1),
    ]
    stiff, m_stiff, _ = evaluate_targets(build_telescope(TelescopeDesign(), COARSE), targets)
    soft_design = TelescopeDesign(detector_leg_thickness=0.004, detector_leg_width=0.010)
    soft, m_soft, _ = evaluate_targets(build_telescope(soft_design, COARSE), targets)
    assert m_stiff == {0: 0, 1: 0} and m_soft[0] == 2
    # the frame's mode hardly moves with the detector legs; the first mode does
    assert soft[0] == pytest.approx(stiff[0], rel=0.02)
    assert soft[1] < 0.8 * stiff[1]


def test_mode_directions_from_effective_masses(telescope_model):
    """The group with the largest share of effective mass: synthetic modes, then the
    built-in telescope's first modes (a lateral pair of the frame, then its axial mode)."""
    m6 = np.array([10.0, 10.0, 10.0, 2.0, 2.0, 1.0])
    fake = SimpleNamespace(
        effective_mass=np.array(
            [
                [1.0, 0.0, 0.0, 0.0, 0.5, 0.0],  # x with rocking about y: lateral
                [0.0, 0.0, 3.0, 0.0, 0.0, 0.0],  # z: axial
                [0.0, 0.0, 2.0, 0.0, 0.0, 0.5],  # shares z 20 %, rz 50 %: torsion
                [0.0, 0.0, 1.5, 0.4, 0.0, 0.0],  # shares z 15 %, rx 20 %: lateral
            ]
        )
    )
    assert mode_directions(fake, m6) == ["lateral", "axial", "torsion", "lateral"]
    modes = telescope_model.clamped_modes(3)
    m6 = np.diag(telescope_model.mass_properties().mass_matrix())
    assert mode_directions(modes, m6) == ["lateral", "lateral", "axial"]
    targets = [
        TuningTarget("frequency", 1.0, 1.0, part="support_frame", direction="axial"),
        TuningTarget("frequency", 1.0, 1.0, direction="lateral"),
    ]
    values, chosen, _ = evaluate_targets(telescope_model, targets)
    assert chosen == {0: 2, 1: 0}
    assert values == pytest.approx(modes.frequencies_hz[[2, 0]], rel=1e-6)


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: TuningParameter("strut_colour_mm", 1, 2), "tune.parameters"),
        (lambda: TuningParameter("mesh_size_mm", 40, 60), "tune.parameters"),
        (lambda: TuningParameter("strut_width_mm", 20, 12), "tune.parameters.strut_width_mm"),
        (lambda: TuningTarget("volume", 1.0, 1.0), "tune.targets"),
        (lambda: TuningTarget("mass", 14.0, 0.0), "tune.targets.mass.tolerance"),
        (lambda: TuningTarget("com_x", 0.0, 0.1, relative=True), "tune.targets.com_x.relative"),
        (lambda: TuningTarget("frequency", 285.0, 1.0), "tune.modes"),
        (lambda: TuningTarget("frequency", 285.0, 1.0, part="frame"), "tune.modes.part"),
        (lambda: TuningTarget("frequency", 285.0, 1.0, direction="up"), "tune.modes.direction"),
        (lambda: TuningTarget("frequency", 285.0, 1.0, part="support_frame", mode=1), "tune.modes"),
        (lambda: TuningTarget("mass", 14.0, 1.0, part="support_frame"), "tune.targets.mass"),
    ],
)
def test_bad_parameters_and_targets_name_the_field(make, field):
    with pytest.raises(InputError) as err:
        make()
    assert err.value.field == field


def test_bad_problems_are_refused_before_any_model_is_built():
    mass = [TuningTarget("mass", 14.0, 0.01)]
    width = [TuningParameter("strut_width_mm", 12, 20)]
    d = TelescopeDesign()
    cases = [
        (d, [], mass, "tune.parameters"),
        (d, width, [], "tune.targets"),
        (d, width * 2, mass, "tune.parameters"),
        (d, [TuningParameter("strut_width_mm", 16, 20)], mass, "tune.parameters.strut_width_mm"),
        (
            d.with_(masses=(NonStructuralMass("box", 2.0, "main_plate_back", (0, 0, 0)),)),
            [TuningParameter("electronics_box_mass_kg", 1, 3)],
            mass,
            "tune.parameters.electronics_box_mass_kg",
        ),
    ]
    for design, params, targets, field in cases:
        with pytest.raises(InputError) as err:
            tune(design, params, targets, mesh_size=COARSE, progress=pytest.fail)
        assert err.value.field == field
    with pytest.raises(InputError, match=r"tune\.diff_step"):
        tune(d, width, mass, diff_step=0.0, progress=pytest.fail)


def _fake_build(fail_first: int):
    """A stand-in for build_telescope: an analytic model, mass = 10 kg + the box's mass,
    whose first ``fail_first`` calls raise MeshError (as gmsh does on a bad geometry)."""
    from hexiso.errors import MeshError
    from hexiso.telescope.model import MassProperties

    calls = {"n": 0}

    def build(design, mesh_size, mesh=None):
        calls["n"] += 1
        if calls["n"] <= fail_first:
            raise MeshError("gmsh produced an empty mesh")
        mp = MassProperties(10.0 + design.electronics_box_mass, np.zeros(3), np.eye(3))
        return SimpleNamespace(mass_properties=lambda: mp, interface_height=0.0, mesh=None)

    return build


def test_a_failed_mesh_is_tried_again_then_reported(monkeypatch):
    import hexiso.telescope.model as model

    params = [TuningParameter("electronics_box_mass_kg", 1.0, 3.0)]
    targets = [TuningTarget("mass", 11.5, 1e-6, relative=True)]
    monkeypatch.setattr(model, "build_telescope", _fake_build(fail_first=1))
    lines: list[str] = []
    r = tune(TelescopeDesign(), params, targets, progress=lines.append)
    assert "the mesher failed" in lines[0]
    # mass = 10 kg + m_box: the box must be 1.5 kg
    assert r.parameters[0].fitted == pytest.approx(1.5, abs=1e-5) and r.all_within
    monkeypatch.setattr(model, "build_telescope", _fake_build(fail_first=2))
    from hexiso.errors import MeshError

    with pytest.raises(MeshError, match=r"empty mesh at \{'electronics_box_mass_kg': 2\.15\}"):
        tune(TelescopeDesign(), params, targets)
