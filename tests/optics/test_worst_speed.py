"""The jitter budget's worst wheel speed over the whole range (hexiso.optics.worst_speed)
and the wheels' speed-spread integral (hexiso.optics.budget).

Two models: the example budget's sources (examples/budget/budget.toml: four wheels in a
pyramid, a cryocooler, a measured base spectrum, a 300 kg rigid bus) on the bench of
tests/superelement_models.py; and a single-mode reduced model (a rigid body plus one
fixed-interface mode), hard-mounted on a bus heavy enough that the bus acceleration is
the wrench over its mass, where a line's response is closed form.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from hexiso.core.frames import rigid_mass_matrix
from hexiso.disturbance import ReactionWheels, Wheel, WheelTable
from hexiso.io.document import DesignDocument
from hexiso.io.superelement import read_superelement_file, write_superelement_file
from hexiso.isolator.note import note_design
from hexiso.optics.budget import BudgetSettings, jitter_budget
from hexiso.optics.budget_bus import input_map, source_key, transfer_function, wrench_blocks
from hexiso.optics.imported import analysis_from_imported
from hexiso.optics.jitter import JitterSettings
from hexiso.response.bus import RigidBus
from hexiso.services.telescope import Telescope, jitter_analysis
from hexiso.structure.reduced import ReducedModel, import_reduced_model
from hexiso.units import ARCSEC
from superelement_models import bench_reduced_model

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "budget"
DENSE = 20_000  # speeds of the reference sweep


def _example(folder: Path, rpm: tuple[float, float], points: int):
    """The example budget's sources, bus and settings on the bench (cubic isolator of
    note Table 4), with the wheels' speed range ``rpm`` and ``points`` sampled speeds."""
    write_superelement_file(folder / "bench.h5", bench_reduced_model())
    shutil.copy(EXAMPLE / "base_acceleration.csv", folder)
    text = (EXAMPLE / "budget.toml").read_text(encoding="utf-8")
    text = text.replace("rpm = [300.0, 3000.0]", f"rpm = [{rpm[0]}, {rpm[1]}]")
    text = text.replace("speed_points = 121", f"speed_points = {points}")
    path = folder / "budget.toml"
    path.write_text(text, encoding="utf-8")
    doc = DesignDocument.load(path)
    settings = doc.jitter_settings()
    inputs = doc.budget_inputs(settings, doc.psd(covering=settings))
    telescope = Telescope.from_file(read_superelement_file(folder / "bench.h5"))
    iso = {"optimal": note_design("cubic").isolator(0.05)}
    return jitter_analysis(telescope, iso, settings), inputs


def _dense_max(analysis, source, bus, sources, band, configuration) -> tuple[float, float]:
    """The largest RMS LOS of ``source`` over DENSE speeds evenly over its range, and its
    speed: every line ``d = H(f) U`` assembled here from the transfer function and the
    source's lines (arcsec, rpm)."""
    blocks = wrench_blocks(bus, sources)
    key = source_key(source, blocks)
    speeds = np.linspace(*source.rpm_range, DENSE)
    sw = source.sweep(speeds)
    U = sw.phasors if key == source.name else sw.phasors @ input_map(source).T
    f = sw.frequencies_hz
    inside = (f >= band[0]) & (f <= band[1])
    fu, inverse = np.unique(f[inside], return_inverse=True)
    H = transfer_function(analysis, bus, blocks, [configuration])(fu)[configuration][key]
    d = np.einsum("kij,kj->ki", H[inverse], U[inside])
    var = np.zeros(f.shape)
    var[inside] = 0.5 * np.sum(np.abs(d) ** 2, axis=1)
    rms = np.sqrt(var.sum(axis=1)) / (analysis.efl * ARCSEC)
    j = int(np.argmax(rms))
    return float(rms[j]), float(speeds[j])


def _check_against_dense(budget, analysis, inputs, source) -> dict[str, float]:
    """For the hard mount and the isolator (the FSM's is the isolator's times a smooth
    sensitivity), the reported worst case against the dense maximum: within 0.1 % and never
    0.1 % below it; the reported over the sampled worst case per configuration."""
    band = (float(budget.frequencies_hz[0]), float(budget.frequencies_hz[-1]))
    ratios = {}
    for c in budget.configurations:
        sw = budget.sources[c][source.name].sweep
        ratios[c] = sw.worst_los_arcsec / sw.sampled_worst_los_arcsec
    for c in ("none", "optimal"):
        sw = budget.sources[c][source.name].sweep
        dense, at = _dense_max(analysis, source, inputs.bus, inputs.sources, band, c)
        # a maximum is never below a sample: 1e-7 for the bounded search's tolerance
        # (without the search, at the scan's best point, 5e-7 below on the 4 speeds)
        assert sw.worst_los_arcsec >= dense * (1 - 1e-7), c
        assert sw.worst_los_arcsec == pytest.approx(dense, rel=1e-3, abs=0.0), c
        assert sw.worst_speed_rpm == pytest.approx(at, abs=2 * np.ptp(source.rpm_range) / DENSE)
    return ratios


def _wheels(inputs) -> ReactionWheels:
    return next(s for s in inputs.sources if isinstance(s, ReactionWheels))


def test_the_example_budgets_worst_case_is_the_dense_sweeps_maximum(tmp_path) -> None:
    analysis, inputs = _example(tmp_path, (300.0, 3000.0), 121)
    budget = jitter_budget(analysis, inputs.sources, inputs.bus, inputs.settings)
    ratios = _check_against_dense(budget, analysis, inputs, _wheels(inputs))
    assert min(ratios.values()) >= 1.0  # never below the sampled worst
    # the summary reports the worst case found, with the line and the mode it meets
    summary = budget.summary("none")
    sw = budget.sources["none"][_wheels(inputs).name].sweep
    assert summary["worst_speed_rpm"] == sw.worst_speed_rpm
    tonal = summary["tonal"][_wheels(inputs).name]
    assert tonal["worst_los_arcsec"] == sw.worst_los_arcsec
    assert abs(tonal["mode_hz"] / tonal["worst_line_hz"] - 1) <= 0.01


def test_four_sampled_speeds_still_find_the_crossing(tmp_path) -> None:
    # 4 speeds over 1200-2700 rpm (500 rpm apart): the wheels' h = 2 lines cross the bench's
    # coupled modes near 69-71 Hz (about 2070-2130 rpm) between two samples
    analysis, inputs = _example(tmp_path, (1200.0, 2700.0), 4)
    budget = jitter_budget(analysis, inputs.sources, inputs.bus, inputs.settings)
    ratios = _check_against_dense(budget, analysis, inputs, _wheels(inputs))
    assert min(ratios.values()) > 2.0  # the samples alone miss it by more than 2x
    sw = budget.sources["none"][_wheels(inputs).name].sweep
    label, fl = sw.worst_line
    assert label.endswith("h=2")
    assert sw.worst_speed_rpm == pytest.approx(60.0 * fl / 2.0, rel=1e-12)
    assert abs(sw.mode_hz / fl - 1) < 1e-3  # the mode the line meets
    assert any(abs(m / sw.mode_hz - 1) < 1e-12 for m in sw.exact.crossings[:, 1])


# --------------------------------------------------------------------------- one mode
MODE_HZ = 43.07  # the fixed-interface mode, Hz (2584 rpm for h = 1)
MU = 1.0  # kg^(1/2): the mode's coupling to the boundary's x translation (M_qb)
BUS_MASS = 300.0e12  # kg: a_B = W / m_b to 1e-12 (what the bus carries is 10 kg)
# N/rpm^2, the wheel's radial-force lines: against the 3e14 kg bus, a line of milliarcsec
C1 = 1e2


def _one_mode_analysis(zeta: float, points: int = 2000, band: tuple[float, float] = (1.0, 500.0)):
    """A 10 kg rigid body at O_P plus one fixed-interface mode (MODE_HZ, damping zeta)
    coupled to x; the optic P reads the modal coordinate only (its Tx row is e_q), the
    image moves by it (sensitivity 1 on Tx, EFL 1 m): dx = q, the rigid motion moves no
    image. Hard-mounted (no isolator)."""
    n = 7
    M = np.zeros((n, n))
    M[:6, :6] = rigid_mass_matrix(10.0, [0.0, 0.0, 0.0], np.diag([0.5, 0.5, 0.4]))
    M[6, 6] = 1.0
    M[0, 6] = M[6, 0] = MU
    K = np.zeros((n, n))
    K[6, 6] = (2 * np.pi * MODE_HZ) ** 2
    outputs = np.zeros((6, n))
    outputs[0, 6] = 1.0
    sens = np.zeros((2, 6))
    sens[0, 0] = 1.0
    model = ReducedModel(
        stiffness=K,
        mass=M,
        outputs=outputs,
        optics=("P",),
        sensitivity=sens,
        modal_damping=np.array([zeta]),
        reference_points=np.zeros((1, 3)),
        efl=1.0,
    )
    fmin, fmax = band
    settings = JitterSettings(points=points, fmin_hz=fmin, fmax_hz=fmax, fsm_bandwidth_hz=None)
    # imported without the file's plausibility checks: the optic follows the mode alone
    se = import_reduced_model(model)
    return analysis_from_imported(se, {}, settings, hard_mount_height_m=0.1)


BUS = RigidBus(BUS_MASS, [0.0, 0.0, 0.0], [60.0e12, 60.0e12, 45.0e12])


def _one_line_wheel(rpm: tuple[float, float], harmonics=(1.0,)) -> ReactionWheels:
    """One wheel at O_B spinning about z, radial-force lines of C1 N/rpm^2."""
    table = WheelTable.from_rows("one", [("radial_force", h, C1) for h in harmonics])
    return ReactionWheels((Wheel.with_spin_axis("w", table, [0.0, 0.0, 0.0], [0, 0, 1]),), rpm)


def test_a_lightly_damped_mode_between_samples_is_found(tmp_path) -> None:
    # zeta = 1e-3: the peak's half-power band is +-2.6 rpm at 2584 rpm; 4 samples 500 rpm
    # apart miss it, 121 samples 12.5 rpm apart too
    analysis = _one_mode_analysis(1e-3)
    wheels = _one_line_wheel((1200.0, 2700.0), (1.0, 2.0, 2.9))
    for points, missed_by in ((4, 5.0), (121, 1.5)):
        b = jitter_budget(analysis, [wheels], BUS, BudgetSettings(speed_points=points))
        band = (float(b.frequencies_hz[0]), float(b.frequencies_hz[-1]))
        sw = b.sources["none"][wheels.name].sweep
        dense, at = _dense_max(analysis, wheels, BUS, [wheels], band, "none")
        assert sw.worst_speed_rpm == pytest.approx(at, abs=2 * 1500.0 / DENSE)
        assert sw.worst_los_arcsec >= dense * (1 - 1e-7)
        assert sw.worst_los_arcsec == pytest.approx(dense, rel=1e-3, abs=0.0)
        assert sw.worst_speed_rpm == pytest.approx(60 * MODE_HZ, rel=1e-4)  # h = 1 meets it
        assert sw.worst_line[0].endswith("h=1")
        assert sw.mode_hz == pytest.approx(MODE_HZ, rel=1e-9)
        assert sw.worst_los_arcsec > missed_by * sw.sampled_worst_los_arcsec, points


def _spread_closed_form(zeta: float, h: float, rpm: tuple[float, float]) -> float:
    """The speed-spread RMS LOS of the one-mode model's one line, arcsec (closed form).

    Hard-mounted, the mode obeys ``q'' + 2 zeta w1 q' + w1^2 q = -MU a_x`` (``M_qb`` =
    MU on x), the bus acceleration is ``a_x = F_x / m_b`` (the wheel at O_B, the bus's
    CoM, so no rotation; the carried 10 kg against m_b = 3e14 kg is left out, 3e-14), and
    the radial force has ``|F_x| = C1 Omega^2``. The image moves by ``dx = q`` (EFL 1 m),
    so a line at ``w = c Omega`` (``c = 2 pi h / 60``) has the variance

        v(Omega) = K Omega^4 / |w1^2 - w^2 + 2 i zeta w1 w|^2,  K = (MU C1 / m_b)^2 / 2

    (m^2), and the speed uniform over [W1, W2] gives the mean
    ``sigma^2 = (1 / (W2 - W1)) int_W1^W2 v dOmega``. With ``r = c Omega / w1``:

        sigma^2 = K w1 / (c^5 (W2 - W1)) int_r1^r2 r^4 / D(r) dr,
        D(r) = (1 - r^2)^2 + (2 zeta r)^2 = (r^2 + p r + 1)(r^2 - p r + 1),
        p = 2 sqrt(1 - zeta^2),

    and ``r^4 / D = 1 + (a r^2 - 1) / D`` with ``a = 2 (1 - 2 zeta^2)``. In partial
    fractions ``(a r^2 - 1) / D = (A r + B) / (r^2 + p r + 1) + (-A r + B) / (r^2 - p r
    + 1)`` with ``B = -1/2`` and ``A = -(a + 1) / (2 p)``; both quadratics are
    ``(r +- p/2)^2 + zeta^2``, so

        int r^4 / D dr = r + (A / 2) ln((r^2 + p r + 1) / (r^2 - p r + 1))
                         + ((B - A p / 2) / zeta) [atan((r + p/2) / zeta)
                                                  + atan((r - p/2) / zeta)].
    """
    w1 = 2 * np.pi * MODE_HZ
    c = 2 * np.pi * h / 60.0
    p = 2 * np.sqrt(1 - zeta**2)
    a = 2 * (1 - 2 * zeta**2)
    A, B = -(a + 1) / (2 * p), -0.5

    def F(r: float) -> float:
        log = np.log((r * r + p * r + 1) / (r * r - p * r + 1))
        atan = np.arctan((r + p / 2) / zeta) + np.arctan((r - p / 2) / zeta)
        return float(r + A / 2 * log + (B - A * p / 2) / zeta * atan)

    W1, W2 = rpm
    K = 0.5 * (MU * C1 / BUS_MASS) ** 2
    var = K * w1 / (c**5 * (W2 - W1)) * (F(c * W2 / w1) - F(c * W1 / w1))
    return float(np.sqrt(var)) / ARCSEC


@pytest.mark.parametrize(
    ("zeta", "h", "rpm"),
    [
        (0.02, 1.0, (1200.0, 2700.0)),  # the mode (2584 rpm) inside the range
        (0.02, 2.9, (300.0, 3000.0)),  # 14.5-145 Hz: the mode inside, ends off the grid
        (0.05, 1.0, (2700.0, 3000.0)),  # the range above the mode
    ],
)
def test_the_speed_spread_rms_of_one_line_is_the_closed_form(zeta, h, rpm) -> None:
    # 20,000 log points from 10 to 200 Hz: the trapezoid on the smooth part within 3e-7
    analysis = _one_mode_analysis(zeta, points=20_000, band=(10.0, 200.0))
    wheels = _one_line_wheel(rpm, (h,))
    b = jitter_budget(analysis, [wheels], BUS, BudgetSettings(speed_points=2))
    got = b.sources["none"][wheels.name].rms_arcsec
    expected = _spread_closed_form(zeta, h, rpm)
    assert got == pytest.approx(expected, rel=1e-6, abs=0.0)  # relative only


def test_the_waterfall_marks_the_crossings_and_the_worst_point() -> None:
    from hexiso.optics.budget_plots import plot_waterfall

    analysis = _one_mode_analysis(1e-3)
    wheels = _one_line_wheel((1200.0, 2700.0), (1.0, 2.0, 2.9))
    b = jitter_budget(analysis, [wheels], BUS, BudgetSettings(speed_points=4))
    fig = plot_waterfall(b, wheels.name, "none")
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    # the mode (43.07 Hz) meets h = 1 at 2584.2 rpm and h = 2 at 1292.1 rpm, inside the range
    cross = lines["a line meets a coupled mode"]
    np.testing.assert_allclose(np.sort(cross.get_xdata()), [MODE_HZ, MODE_HZ], rtol=1e-12)
    speeds = np.sort(cross.get_ydata())
    np.testing.assert_allclose(speeds, [60 * MODE_HZ / 2, 60 * MODE_HZ], rtol=1e-12)
    sw = b.sources["none"][wheels.name].sweep
    worst = lines["worst speed (exact)"]
    assert worst.get_ydata()[0] == sw.worst_speed_rpm
    assert worst.get_xdata()[0] == pytest.approx(MODE_HZ, rel=1e-4)


def test_a_wheel_with_no_line_in_the_band_has_a_zero_worst_case() -> None:
    # the one-mode model's band starts at 1 Hz: an h = 1 line below 60 rpm never enters it
    analysis = _one_mode_analysis(1e-2)
    wheels = _one_line_wheel((10.0, 50.0))
    b = jitter_budget(analysis, [wheels], BUS, BudgetSettings(speed_points=5))
    sw = b.sources["none"][wheels.name].sweep
    assert sw.worst_los_arcsec == 0.0 and np.isnan(sw.mode_hz)
    assert 10.0 <= sw.worst_speed_rpm <= 50.0
