"""The units of a reduced model judged against its numbers (docs/superelement.md, "Units")."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from hexiso.core.frames import rigid_mass_matrix
from hexiso.io.config import MAX_LENGTH_M
from hexiso.structure.model_checks import check_reduced_model
from hexiso.structure.unit_plausibility import (
    MAX_MODEL_LENGTH_M,
    OSMIUM_DENSITY,
    ModelScale,
    assess_units,
    model_scale,
)
from superelement_models import bench_reduced_model


def test_a_uniform_ball_has_its_own_density():
    # a solid ball, radius a, density rho: m = 4/3 pi a^3 rho, I = 2/5 m a^2 about each
    # axis (closed form): the envelope density is rho, the bound reached
    a, rho = 0.3, OSMIUM_DENSITY
    m = 4 / 3 * math.pi * a**3 * rho
    scale = model_scale(rigid_mass_matrix(m, [0.1, 0, 0.2], np.eye(3) * 0.4 * m * a**2), {})
    assert scale is not None
    assert scale.density == pytest.approx(rho, rel=1e-12)
    assert scale.gyration_m == pytest.approx(math.sqrt(1.2) * a, rel=1e-12)
    assert scale.lengths_m["centre of mass"] == pytest.approx(math.hypot(0.1, 0.2), rel=1e-12)
    assert assess_units(scale, "SI").impossible == ()
    denser = model_scale(rigid_mass_matrix(1.01 * m, [0, 0, 0], np.eye(3) * 0.4 * m * a**2), {})
    assert denser is not None and assess_units(denser, "SI").impossible


def test_the_length_bound_is_the_isolators():
    assert MAX_MODEL_LENGTH_M == MAX_LENGTH_M


def test_the_bench_in_its_units_is_plausible():
    report = check_reduced_model(bench_reduced_model())
    units = report["units"]
    assert units.status == "info"
    assert units.details["impossible"] == [] and units.details["unlikely"] == []
    # 10.9 kg (8 + 2.5 + 0.4, tests/superelement_models.py); radius of gyration from the
    # principal inertias about the CoM that the bench's rigid-body mass gives
    # (tests/io/test_files_reliability.py, BEFORE)
    r = math.sqrt((0.34409432098410253 + 0.37392982852639783 + 0.3880758504894999) / 10.9)
    assert f"radius of gyration {r:.3g} m" in units.summary
    rho = 10.9 / (4 / 3 * math.pi * (r * math.sqrt(5 / 6)) ** 3)
    assert f"envelope density {rho:.3g} kg/m^3" in units.summary


def _bench_scale() -> ModelScale:
    # the bench (tests/superelement_models.py): 10.9 kg, r = 0.319 m, M2 0.45 m away,
    # its first elastic free-free mode 71.0 Hz (tests/io/test_files_reliability.py)
    return ModelScale(10.9, 0.3186, {"optic M2": 0.45}, 70.96)


def test_an_mm_t_s_model_read_as_si_is_impossible_and_reads_as_mm_t_s():
    # the file's numbers in mm-t-s read as SI: masses 1e-3, lengths 1e3 times
    wrong = _bench_scale().read_as(1e-3, 1e3)
    a = assess_units(wrong, "SI")
    texts = " ".join(f.text for f in a.impossible)
    assert "above the sound speed of diamond" in texts  # 71 Hz x 319 m = 22.6 km/s
    assert "optic M2 450 m, beyond 100 m" in texts
    assert "mass 0.0109 kg" in " ".join(f.text for f in a.unlikely)
    assert list(a.possible) == ["mm-t-s"]
    assert a.possible["mm-t-s"].mass_kg == pytest.approx(10.9)
    assert a.suggestion().startswith("the model reads as mm-t-s (mass 10.9 kg")


def test_an_si_model_read_as_mm_t_s_is_impossible_and_reads_as_si():
    wrong = _bench_scale().read_as(1e3, 1e-3)
    a = assess_units(wrong, "mm-t-s")
    assert len(a.impossible) == 1 and "above osmium's" in a.impossible[0].text
    assert list(a.possible) == ["SI"]  # m-kg-s is the same system: named once


def test_a_light_model_is_unlikely_a_warning_not_a_failure():
    # the bench with a two-hundredth of its mass: 0.0545 kg, 0.53 kg/m^3
    model = bench_reduced_model(mass=bench_reduced_model().mass / 200)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        report = check_reduced_model(model)
    units = report["units"]
    assert units.status == "warn" and report.passed
    assert "unlikely" in units.summary and "mass 0.0545 kg" in units.summary
    r = math.sqrt((0.34409432098410253 + 0.37392982852639783 + 0.3880758504894999) / 10.9)
    rho = 10.9 / 200 / (4 / 3 * math.pi * (r * math.sqrt(5 / 6)) ** 3)  # the radius kept
    assert f"envelope density {rho:.3g} kg/m^3" in units.summary
    assert "no other unit system" in units.summary


def test_an_impossible_file_fails_its_units_check():
    # an SI model whose file says mm-t-s: the file's own check fails naming units
    model = bench_reduced_model(mass=bench_reduced_model().mass * 1e12)
    report = check_reduced_model(model)
    assert report["units"].status == "fail" and not report.passed
    assert "above osmium's" in report["units"].summary
