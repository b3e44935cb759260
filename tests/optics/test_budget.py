"""The jitter budget (hexiso.optics.budget): sources through the bus to the line of sight.

The model is the bench of tests/superelement_models.py (a rigid bench with two mirrors on
springs) on the cubic isolator of note Table 4: small, so every check runs in a moment.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from hexiso.disturbance import MeasuredSpectrum, ReactionWheels, Wheel, WheelTable
from hexiso.errors import InputError
from hexiso.io.superelement import read_superelement_file, write_superelement_file
from hexiso.isolator.note import note_design
from hexiso.optics.budget import BudgetSettings, drift_weight, jitter_budget
from hexiso.optics.imported import analysis_from_imported
from hexiso.optics.jitter import JitterSettings
from hexiso.response.bus import RigidBus, bus_state_space, carried_rigid_mass
from hexiso.units import ARCSEC
from superelement_models import bench_reduced_model

BAND = (1.0, 400.0)


@pytest.fixture(scope="module")
def analysis(tmp_path_factory):
    path = tmp_path_factory.mktemp("budget") / "bench.h5"
    write_superelement_file(path, bench_reduced_model())
    iso = {"optimal": note_design("cubic").isolator(0.05)}
    settings = JitterSettings(points=300, fmin_hz=0.5, fmax_hz=500.0, fsm_bandwidth_hz=5.0)
    return analysis_from_imported(read_superelement_file(path), iso, settings)


def _spectrum(name: str, kind: str, diag, shape=None, point=(0.0, 0.0, 0.0)) -> MeasuredSpectrum:
    """A flat (or ``shape(f)``-weighted) CSD over BAND with the diagonal ``diag``."""
    f = np.geomspace(*BAND, 60)
    w = np.ones_like(f) if shape is None else shape(f)
    S = np.zeros((f.size, 6, 6), complex)
    S[:, np.arange(6), np.arange(6)] = w[:, None] * np.asarray(diag, float)
    return MeasuredSpectrum(name, f, S, np.asarray(point, float), kind=kind, location="bus")


BUS = RigidBus(300.0, [0.0, 0.0, -0.5], [60.0, 60.0, 45.0])  # docs/disturbances.md default
WRENCH = [1e-4, 2e-4, 5e-5, 1e-5, 3e-5, 2e-5]  # N^2/Hz and (N m)^2/Hz


def test_an_infinite_bus_gives_the_base_motion_result(analysis) -> None:
    # a_B = M_b^-1 W when the bus outweighs what it carries: the wrench source on a bus of
    # 1e12 times the default mass gives the acceleration source M_b^-1 S M_b^-1
    big = RigidBus(300.0e12, [0.0, 0.0, -0.5], [60.0e12, 60.0e12, 45.0e12])
    Minv = np.linalg.inv(big.mass_matrix())
    wrench = _spectrum("w", "wrench", WRENCH)
    acc = MeasuredSpectrum(
        "a", wrench.frequencies_hz, Minv @ wrench.values @ Minv.T, np.zeros(3), location="base"
    )
    on_bus = jitter_budget(analysis, [wrench], big)
    on_base = jitter_budget(analysis, [acc])
    for c in on_bus.configurations:
        a, b = on_bus.psd(c), on_base.psd(c)
        assert np.max(np.abs(a - b)) <= 1e-9 * np.max(b), c


def test_a_finite_bus_gives_less_where_what_it_carries_moves_with_it(analysis) -> None:
    # Against the bus acceleration M_b^-1 W without reaction: below the coupled modes the
    # carried structure adds its mass (a_B = (M_b + M_c)^-1 W), so the LOS is lower; the
    # hard-mounted telescope (modes above the band's wrench content) is lower overall.
    # Just above an isolator mode the payload moves against the bus (Re Z < 0) and the bus
    # accelerates more: no bound there (docs/theory.md, section 13).
    Minv = np.linalg.inv(BUS.mass_matrix())
    wrench = _spectrum("w", "wrench", WRENCH)
    acc = MeasuredSpectrum(
        "a", wrench.frequencies_hz, Minv @ wrench.values @ Minv.T, np.zeros(3), location="base"
    )
    on_bus = jitter_budget(analysis, [wrench], BUS)
    free = jitter_budget(analysis, [acc])
    assert on_bus.rms_arcsec("none") < free.rms_arcsec("none")
    # far below the hard-mounted bench's first mode (69 Hz) the bus and the bench move as
    # one rigid body: a_B = (M_b + M_c)^-1 W, M_c the bench's rigid mass at O_B
    Mc = carried_rigid_mass(analysis.models["none"])
    Ninv = np.linalg.inv(BUS.mass_matrix() + Mc)
    rigid = MeasuredSpectrum(
        "r", wrench.frequencies_hz, Ninv @ wrench.values @ Ninv.T, np.zeros(3), location="base"
    )
    together = jitter_budget(analysis, [rigid])
    f = on_bus.frequencies("none")  # the hard mount's own grid
    low = (f >= BAND[0]) & (f <= 2.0)
    ratio = on_bus.psd("none")[low] / together.psd("none")[low]
    np.testing.assert_allclose(ratio, 1.0, atol=5e-3)  # (f / 69 Hz)^2 < 1e-3


def test_independent_sources_add_in_variance(analysis) -> None:
    s1 = _spectrum("s1", "wrench", WRENCH, shape=lambda f: (f / 10.0) ** -1)
    # the same power law (exact under log-log interpolation), other directions
    s2 = _spectrum("s2", "wrench", WRENCH[::-1], shape=lambda f: 3.0 * (f / 10.0) ** -1)
    both = MeasuredSpectrum(
        "sum", s1.frequencies_hz, s1.values + s2.values, np.zeros(3), kind="wrench"
    )
    apart = jitter_budget(analysis, [s1, s2], BUS)
    summed = jitter_budget(analysis, [both], BUS)
    for c in apart.configurations:
        rss = np.hypot(apart.sources[c]["s1"].rms_arcsec, apart.sources[c]["s2"].rms_arcsec)
        assert apart.rms_arcsec(c) == pytest.approx(rss, rel=1e-12)
        assert summed.rms_arcsec(c) == pytest.approx(rss, rel=1e-9)


def test_cumulative_drift_jitter_and_mode_shares_add_up(analysis) -> None:
    b = jitter_budget(analysis, [_spectrum("w", "wrench", WRENCH)], BUS, BudgetSettings())
    for c in b.configurations:
        cum, total = b.cumulative_arcsec(c), b.rms_arcsec(c)
        assert cum[0] == pytest.approx(total, rel=1e-9)  # from the top down to the bottom
        assert cum[-1] == 0.0 and np.all(np.diff(cum) <= 1e-15 * total)
        drift, jitter = b.drift_jitter_arcsec(c)
        assert drift**2 + jitter**2 == pytest.approx(total**2, rel=1e-6)
        shares = [s for _, _, s in b.mode_shares(c)]
        assert sum(shares) == pytest.approx(1.0, rel=1e-9)


def test_drift_weight_is_the_mean_over_the_exposure() -> None:
    # mean of cos(2 pi f t) over [0, tau] has amplitude |sin(pi f tau) / (pi f tau)| about
    # the window's centre: its square is the drift share of the line's variance
    tau, f = 0.1, np.array([0.3, 4.0, 25.0])
    t = np.linspace(-tau / 2, tau / 2, 200001)
    mean = np.array([np.trapezoid(np.cos(2 * np.pi * x * t), t) / tau for x in f])
    np.testing.assert_allclose(drift_weight(f, tau), mean**2, rtol=1e-8)
    assert drift_weight([10.0], tau)[0] == pytest.approx(0.0, abs=1e-30)  # a full period


def _one_line_wheel(speed: float) -> ReactionWheels:
    """One wheel, one radial-force harmonic h = 1 of C = 1e-6 N/rpm^2."""
    table = WheelTable.from_rows("test", [("radial_force", 1.0, 1e-6)])
    wheel = Wheel.with_spin_axis("w", table, [0.2, 0.1, -0.3], [0.0, 0.6, 0.8])
    return ReactionWheels((wheel,), (speed - 1.0, speed))


def test_a_tonal_line_equals_the_time_simulation(analysis) -> None:
    speed = 1200.0  # rpm: the h = 1 line at 20 Hz
    wheels = _one_line_wheel(speed)
    b = jitter_budget(analysis, [wheels], BUS, BudgetSettings(speed_points=2))
    sweep = b.sources["optimal"][wheels.name].sweep
    assert sweep.speeds_rpm[-1] == speed
    expected = sweep.rms_arcsec[-1]
    # the coupled state space with the bus, driven by u(t) = Re(U exp(i w t))
    lines = wheels.lines(speed)
    U, fl = lines.phasors[0], lines.frequencies_hz[0]
    sys_ = bus_state_space(analysis.models["optimal"], BUS, "displacement")
    w = 2 * np.pi * fl
    t = np.arange(0.0, 80.0, 1.0 / (fl * 40))
    u = np.real(U[None, :] * np.exp(1j * w * t)[:, None])
    _, y, _ = signal.lsim((sys_.A, sys_.B, sys_.C, sys_.D), u, t)
    steady = t > 60.0
    ts, d = t[steady], y[steady, :2]  # image motion dx, dy (m)
    # fit a sinusoid at the line plus a drift (the free bus) per axis
    X = np.column_stack([np.cos(w * ts), np.sin(w * ts), np.ones_like(ts), ts])
    coef = np.linalg.lstsq(X, d, rcond=None)[0]
    amp2 = np.sum(coef[:2] ** 2)  # |D_x|^2 + |D_y|^2
    simulated = np.sqrt(amp2 / 2) / (analysis.efl * ARCSEC)
    assert simulated == pytest.approx(expected, rel=0.01)


def test_the_worst_speed_is_where_a_line_meets_a_mode(analysis) -> None:
    table = WheelTable.from_rows("test", [("radial_force", 1.0, 1e-6)])
    wheel = Wheel.with_spin_axis("w", table, [0.2, 0.1, -0.3], [0.0, 0.6, 0.8])
    wheels = ReactionWheels((wheel,), (30.0, 300.0))  # the h = 1 line from 0.5 to 5 Hz
    b = jitter_budget(analysis, [wheels], BUS, BudgetSettings(speed_points=400))
    sw = b.sources["none"][wheels.name].sweep
    assert np.isnan(sw.mode_hz)  # hard-mounted: no mode below 5 Hz
    sw = b.sources["optimal"][wheels.name].sweep
    _, fl = sw.worst_line
    assert abs(sw.mode_hz / fl - 1) <= 0.05  # an isolator mode responsible
    assert sw.worst_speed_rpm == pytest.approx(60 * fl, rel=1e-12)


def test_a_wrench_without_a_bus_is_refused(analysis) -> None:
    with pytest.raises(InputError, match="bus"):
        jitter_budget(analysis, [_spectrum("w", "wrench", WRENCH)])
    with pytest.raises(InputError, match="integration_time_s"):
        BudgetSettings(integration_time_s=0.0)
    with pytest.raises(InputError, match="sources"):
        jitter_budget(analysis, [], BUS)


def _bus_file(tmp_path, K=None, M=None, n=6):
    """A bus superelement file: the default bus's rigid body at O_B (6 DOF, or more with
    ``K`` and ``M``), with one source point P at (0.2, 0.1, -0.3) m."""
    from hexiso.core.frames import point_transport
    from hexiso.structure.reduced import ReducedModel

    point = np.array([0.2, 0.1, -0.3])
    Mr = BUS.mass_matrix()
    mass = Mr if M is None else M
    stiffness = np.zeros((n, n)) if K is None else K
    rows = np.zeros((6, n))
    rows[:, :6] = point_transport(point)
    model = ReducedModel(
        stiffness=stiffness,
        mass=mass,
        outputs=rows,
        optics=("P",),
        sensitivity=np.zeros((2, 6)),
        modal_damping=0.01,
        reference_points=point[None, :],
        efl=1.0,
    )
    return write_superelement_file(tmp_path / "bus.h5", model), point


def test_a_rigid_bus_file_gives_the_rigid_bus_result(analysis, tmp_path) -> None:
    from hexiso.io.budget import read_bus

    path, point = _bus_file(tmp_path)
    flexible = read_bus({"superelement": str(path), "points": {"w": "P"}}, tmp_path)
    # a wrench at P on the file's bus equals that wrench moved to O_B on the rigid bus
    # and a wrench given about another point (O_B) is moved to P first
    for where in (point, np.zeros(3)):
        src = _spectrum("w", "wrench", WRENCH, point=where)
        on_file = jitter_budget(analysis, [src], flexible)
        on_rigid = jitter_budget(analysis, [src], BUS)
        for c in on_file.configurations:
            a, b = on_file.psd(c), on_rigid.psd(c)
            assert np.max(np.abs(a - b)) <= 1e-9 * np.max(b), c


def test_a_flexible_bus_mode_shows_in_the_budget(analysis, tmp_path) -> None:
    from hexiso.io.budget import read_bus

    # the rigid bus plus a 40 Hz appendage coupled to the boundary's x translation
    n = 7
    M = np.zeros((n, n))
    M[:6, :6] = BUS.mass_matrix()
    M[6, 6] = 1.0
    M[0, 6] = M[6, 0] = 3.0  # kg^(1/2): the mode's participation in x
    K = np.zeros((n, n))
    K[6, 6] = (2 * np.pi * 40.0) ** 2
    path, point = _bus_file(tmp_path, K, M, n)
    flexible = read_bus({"superelement": str(path), "points": {"w": "P"}}, tmp_path)
    src = _spectrum("w", "wrench", WRENCH, point=point)
    b = jitter_budget(analysis, [src], flexible)
    rigid = jitter_budget(analysis, [src], BUS)
    f = b.frequencies_hz
    near = (f > 30.0) & (f < 50.0)
    ratio = b.psd("optimal")[near] / rigid.psd("optimal")[near]
    assert ratio.max() > 2.0 or ratio.min() < 0.5  # the appendage mode changes the LOS
    far = f < 5.0
    np.testing.assert_allclose(b.psd("optimal")[far], rigid.psd("optimal")[far], rtol=0.05)
    with pytest.raises(InputError, match="bus point"):
        jitter_budget(analysis, [_spectrum("other", "wrench", WRENCH)], flexible)


def test_mode_bands_are_half_octaves_cut_between_close_modes() -> None:
    from hexiso.optics.budget import mode_bands

    modes, lo, hi = mode_bands([10.0, 1.2, 1.0, 1.2, 5000.0], 0.1, 1000.0)
    np.testing.assert_allclose(modes, [1.0, 1.2, 10.0])  # sorted, merged, inside the band
    gm = np.sqrt(1.2)  # the geometric mean of 1 and 1.2 Hz
    np.testing.assert_allclose(lo, [1 / np.sqrt(2), gm, 10 / np.sqrt(2)], rtol=1e-15)
    np.testing.assert_allclose(hi, [gm, 1.2 * np.sqrt(2), 10 * np.sqrt(2)], rtol=1e-15)


def test_a_cryocooler_costs_the_variance_of_its_lines(analysis) -> None:
    # A fixed-drive source: the budget's RMS is its lines' LOS (each |d_k|^2 / 2 at its
    # frequency) spread over unit-area line shapes, so it equals the tonal RMS to the
    # share of the line shapes inside the band and grid (docs/theory.md, section 13).
    from hexiso.disturbance import Cryocooler

    amp = np.zeros((2, 6))
    amp[:, 2] = [0.05, 0.02]  # N along the compressor axis
    amp[:, 0] = [0.005, 0.004]
    cooler = Cryocooler("cooler", 40.0, np.array([1, 2]), amp, np.array([0.0, 0.4, -0.2]))
    b = jitter_budget(analysis, [cooler], BUS)
    for c in b.configurations:
        src = b.sources[c]["cooler"]
        assert src.rms_arcsec == pytest.approx(src.sweep.worst_los_arcsec, rel=2e-3), c
