"""Wheels at independent speeds: the worst case takes each wheel at its own worst speed.

Against a dense search: two wheels of the example's pyramid on the bench telescope, each
wheel's RMS line of sight at 4,000 speeds (0.375 rpm apart, assembled here from the
transfer function and the wheel's lines); the largest total over every pair of speeds
(the line variances of wheels at different speeds add: their lines hold no phase) is the
sum of the two largest variances.
"""

from __future__ import annotations

import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from hexiso.io.budget import read_budget_inputs
from hexiso.io.document import DesignDocument
from hexiso.isolator.note import note_design
from hexiso.optics.budget import jitter_budget
from hexiso.optics.budget_bus import input_map, transfer_function
from hexiso.optics.imported import analysis_from_imported
from hexiso.optics.jitter import JitterSettings
from hexiso.structure.reduced import import_reduced_model
from hexiso.units import ARCSEC
from superelement_models import bench_reduced_model

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "budget"
SETTINGS = JitterSettings(points=300, fmin_hz=0.5, fmax_hz=500.0, fsm_bandwidth_hz=None)


@pytest.fixture(scope="module")
def setup():
    sections = tomllib.loads((EXAMPLE / "budget.toml").read_text())
    inputs = read_budget_inputs(sections, EXAMPLE, SETTINGS)
    wheels = inputs.sources[0]
    two = replace(wheels, wheels=wheels.wheels[:2], rpm_range=(1200.0, 2700.0))
    iso = note_design("cubic").isolator(0.05, "cubic")
    analysis = analysis_from_imported(
        import_reduced_model(bench_reduced_model()), {"cubic": iso}, SETTINGS
    )
    return analysis, inputs, two


def test_each_wheel_at_its_own_worst_speed_is_the_dense_maximum(setup) -> None:
    analysis, inputs, two = setup
    free = replace(two, independent_speeds=True)
    budget = jitter_budget(analysis, (free,), inputs.bus, inputs.settings)
    sweep = budget.sources["cubic"][free.name].sweep
    assert sweep is not None and sweep.exact is not None
    speeds = sweep.exact.wheel_speeds_rpm
    assert speeds is not None and set(speeds) == {w.name for w in two.wheels}
    # the dense search: each wheel's RMS against its own speed, then every pair
    scale = 1.0 / (analysis.efl * ARCSEC)
    tf = transfer_function(analysis, inputs.bus, {}, ["cubic"])
    grid = np.linspace(*two.rpm_range, 4001)
    sw = two.sweep(grid)
    per_wheel = []
    for _, cols in two.wheel_columns:
        f, U = sw.frequencies_hz[:, cols], sw.phasors[:, cols]
        G = input_map(two)  # the wrench at the wheels' reference point, at O_B
        inside = (f >= SETTINGS.fmin_hz) & (f <= SETTINGS.fmax_hz)
        var = np.zeros(f.shape)
        H = tf(f[inside])["cubic"]["wrench"]
        d = np.einsum("kij,kj->ki", H, (U @ G.T)[inside])
        var[inside] = 0.5 * np.sum(np.abs(d) ** 2, axis=1) * scale**2
        per_wheel.append(var.sum(axis=1))  # the wheel's variance at each speed
    dense = np.sqrt(max(per_wheel[0]) + max(per_wheel[1]))
    got = sweep.worst_los_arcsec
    assert dense * (1 - 1e-7) <= got <= dense * 1.001
    # and at least the common-speed worst case (the wheels free can only add more)
    common = jitter_budget(analysis, (two,), inputs.bus, inputs.settings)
    assert got >= common.sources["cubic"][two.name].sweep.worst_los_arcsec * (1 - 1e-12)
    assert budget.summary("cubic")["tonal"][free.name]["worst_speeds_rpm"] == speeds


def test_the_file_key_says_independent(tmp_path) -> None:
    text = (
        (EXAMPLE / "budget.toml")
        .read_text()
        .replace("rpm = [300.0, 3000.0]", "rpm = [300.0, 3000.0]\nindependent = true")
    )
    path = tmp_path / "budget.toml"
    path.write_text(text)
    (tmp_path / "base_acceleration.csv").write_text((EXAMPLE / "base_acceleration.csv").read_text())
    doc = DesignDocument.load(path)
    inputs = doc.budget_inputs(SETTINGS, None)
    assert inputs.sources[0].independent_speeds is True
    assert "independent speeds" in inputs.scenario
