"""optics.stroke: the struts' stroke under a budget's sources, against the strut extension
computed here by hand from the isolated model's platform response and the Jacobian:
``dl = J (x_P - G(H) x_B)`` (docs/theory.md, section 3: the base joints' motion along the
struts is the rigid base motion carried to O_P, since p_i + H e_z - b_i lies along strut i).
"""

from __future__ import annotations

import numpy as np
import pytest

from hexiso.disturbance import MeasuredSpectrum
from hexiso.io.document import DesignDocument
from hexiso.optics.budget_stroke import budget_stroke
from hexiso.response.bus import bus_acceleration
from user_case import cooler_case


@pytest.fixture(scope="module")
def setup(tmp_path_factory: pytest.TempPathFactory):
    case = cooler_case(tmp_path_factory.mktemp("stroke"))
    return case.analysis, case.inputs, case.hexapod


def _by_hand(
    analysis, hexapod, f_hz: float, a_base: np.ndarray, configuration: str = "design"
) -> np.ndarray:
    """(6,) complex: strut elongation for a base acceleration a_B (twist at O_B) at f."""
    w2 = (2 * np.pi * f_hz) ** 2
    platform = analysis.state_space(configuration).frequency_response([f_hz])[0, 2:8]
    x_p = platform @ a_base  # the platform twist at O_P, m and rad
    x_b = -a_base / w2  # the base twist at O_B
    h = hexapod.height
    t, r = x_b[:3], x_b[3:]
    x_b_at_p = np.r_[t + np.cross(r, [0.0, 0.0, h]), r]  # the rigid base carried to O_P
    return hexapod.jacobian() @ (x_p - x_b_at_p)


def test_a_tonal_line_gives_the_jacobian_extension(setup) -> None:
    analysis, inputs, hexapod = setup
    (src,) = inputs.sources
    lines = src.lines(None)
    f0 = float(lines.frequencies_hz[0])
    U = lines.phasors[0]  # the wrench at the cooler, N and N m (its own point)
    r = np.asarray(src.point, float)
    wrench = np.r_[U[:3], U[3:] + np.cross(r, U[:3])]  # the same wrench about O_B
    a_b = bus_acceleration(analysis.models["design"], inputs.bus, [f0])[0] @ wrench
    want = np.abs(_by_hand(analysis, hexapod, f0, a_b))
    f = analysis.frequencies()
    got = budget_stroke(analysis, inputs.sources, inputs.bus, f)["design"]
    np.testing.assert_allclose(got.tonal_m["cooler"], want, rtol=1e-8)
    # one line at fixed frequency: its RMS is amplitude / sqrt(2)
    np.testing.assert_allclose(got.rms_m, want / np.sqrt(2), rtol=1e-8)
    assert "cooler" not in got.tonal_speed_rpm  # no speed for a cryocooler


def test_a_broadband_base_acceleration_gives_the_integrated_extension(setup) -> None:
    analysis, _, hexapod = setup
    f = analysis.frequencies()
    S0 = 1e-8  # (m/s^2)^2/Hz along x at O_B, white over the band
    auto = np.zeros((f.size, 6))
    auto[:, 0] = S0
    src = MeasuredSpectrum.from_auto_spectra("base", f, auto, (0.0, 0.0, 0.0), location="base")
    got = budget_stroke(analysis, [src], None, f)["design"]
    dl = np.array([_by_hand(analysis, hexapod, fk, np.eye(6)[0]) for fk in f])  # per a_x
    want = np.sqrt(np.trapezoid(np.abs(dl) ** 2 * S0, f, axis=0))
    np.testing.assert_allclose(got.rms_m, want, rtol=1e-8)
    assert got.tonal_m == {}


def test_the_note_load_cases_are_beside(setup) -> None:
    analysis, inputs, _ = setup
    f = analysis.frequencies()
    got = budget_stroke(analysis, inputs.sources, inputs.bus, f)["design"]
    assert got.load_cases_m == analysis.strut_stroke_m("design", f)
    d = got.as_dict()
    assert d["max_worst_tonal_m"] == pytest.approx(float(np.max(got.worst_tonal_m)))
    assert set(d) >= {"rms_m", "worst_tonal_m", "tonal", "load_cases_m"}


WHEEL = """[jitter]
points = 200
[budget]
speed_points = 3
[bus]
mass = 500.0
center_of_mass = [0.0, 0.0, -0.6]
inertia = [120.0, 110.0, 90.0]
[[disturbance.wheels]]
name = "W1"
model = "ithaco-e"
position = [0.3, 0.1, -0.25]
spin_axis = [0.6, 0.0, 0.8]
[disturbance.wheel_speed]
rpm = [600.0, 1800.0]
"""


def test_a_wheel_at_its_worst_speed_adds_its_lines(setup, tmp_path) -> None:
    analysis, _, hexapod = setup
    (tmp_path / "wheel.toml").write_text(WHEEL)
    doc = DesignDocument.load(tmp_path / "wheel.toml")
    inputs = doc.budget_inputs(doc.jitter_settings())
    (src,) = inputs.sources
    f = analysis.frequencies()
    got = budget_stroke(analysis, inputs.sources, inputs.bus, f, speed_points=3)["design"]
    speeds = np.linspace(600.0, 1800.0, 3)
    sw = src.sweep(speeds)
    r = np.asarray(src.point, float)
    peak = np.zeros((3, 6))
    for i in range(3):
        for fl, U in zip(sw.frequencies_hz[i], sw.phasors[i], strict=True):
            if not f[0] <= fl <= f[-1]:
                continue
            wrench = np.r_[U[:3], U[3:] + np.cross(r, U[:3])]
            a_b = bus_acceleration(analysis.models["design"], inputs.bus, [fl])[0] @ wrench
            peak[i] += np.abs(_by_hand(analysis, hexapod, float(fl), a_b))
    np.testing.assert_allclose(got.tonal_m[src.name], peak.max(axis=0), rtol=1e-8)
    np.testing.assert_array_equal(got.tonal_speed_rpm[src.name], speeds[peak.argmax(axis=0)])
