"""Tests of the optimal set (hexiso.design.optset): dimension, ranges, far-apart members."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from note_problems import FIXED, PAYLOAD  # the note's reference payload and Table 1 LDI design

from hexiso.core.geometry import symmetric_joints
from hexiso.design import Bound, optimize, preset
from hexiso.design.objective import numerical_kappa
from hexiso.design.optset import TOL

KEYS = ("payload_pair_angle_deg", "base_pair_angle_deg", "base_radius", "height")


def _independent_kappa(result, member):
    """kappa of a member design by the general model (numerical_kappa), not the solver's."""
    d = {**result.problem.fixed, **member}
    p, b = symmetric_joints(
        [d["payload_radius"]],
        [d["base_radius"]],
        np.radians([d["payload_pair_angle_deg"]]),
        np.radians([d["base_pair_angle_deg"]]),
    )
    pl = result.problem.payload.shifted(d["payload_offset"])
    return float(
        numerical_kappa(
            p, b, [d["height"]], pl.mass, pl.center_of_mass, pl.inertia, result.problem.objective
        )[0]
    )


def _check_form(result):
    s = result.as_dict()["optimal_set"]
    assert set(s) >= {"dimension", "ranges", "members"}
    assert set(s["ranges"]) == set(KEYS)  # the problem's free variables, design-file names
    for lo, hi in s["ranges"].values():
        assert lo <= hi
    assert len(s["members"]) == 2
    for m in s["members"]:
        assert set(m) == set(KEYS)
        k = _independent_kappa(result, m)
        assert k == pytest.approx(result.kappa_search, rel=10 * TOL)
    return s


def test_ldi_optimal_set_is_a_surface(ldi):
    s = _check_form(ldi)
    assert s["dimension"] == 2
    # the issue: at every R_B from 0.35 to 0.50 m some (phi, H) reaches the optimum
    lo, hi = s["ranges"]["base_radius"]
    assert lo <= 0.35 and hi >= 0.49
    assert ldi.flat_directions == ()  # kept as before
    a, b = s["members"]
    assert abs(a["base_radius"] - b["base_radius"]) > 0.1  # far apart


def test_ldi_decoupled_optimal_set_is_a_curve(ldi_decoupled):
    s = _check_form(ldi_decoupled)
    assert s["dimension"] == 1
    assert s["free"] == ["base_radius"]


def test_di_optimal_set(di):
    s = _check_form(di)
    # every feasible design on h = h*, H = H* has the same kappa: the whole reduced box
    assert s["dimension"] == 2
    assert "payload_pair_angle_deg + base_pair_angle_deg" in di.flat_directions


def test_unique_optimum_has_dimension_zero():
    # h = h* with R_B fixed: one free angle, the curve of the decoupled LDI cut at one R_B
    p = preset("note-ldi", PAYLOAD, FIXED, decouple=True)
    p = dataclasses.replace(
        p,
        bounds=tuple(b for b in p.bounds if b.name != "base_radius"),
        fixed={**p.fixed, "base_radius": 0.4},
        samples=1024,
        certificate_samples=4096,
    )
    r = optimize(p)
    s = r.as_dict()["optimal_set"]
    assert s["dimension"] == 0
    assert s["free"] == []
    lo, hi = s["ranges"]["payload_pair_angle_deg"]
    assert hi - lo < 1e-4


def test_no_free_variable_has_dimension_zero():
    p = preset("note-ldi", PAYLOAD, FIXED)
    p = dataclasses.replace(
        p, bounds=(Bound("stiffness", 500.0, 5000.0),), angle_sum_deg=None, fixed=FIXED
    )
    r = optimize(p)
    assert r.optimal_set.dimension == 0
    assert r.as_dict()["optimal_set"]["members"][0] == r.as_dict()["optimal_set"]["members"][1]
