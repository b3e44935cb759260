"""Frequency response of the rigid-payload isolator: transmissibility, summaries, state
space, reciprocity, random response, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hexiso.core.geometry import Hexapod
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import DStrut, Hysteretic, SpringDamper
from hexiso.errors import ConfigError, HexisoError, InputError
from hexiso.io.response import read_psd_csv
from hexiso.isolator.model import Isolator
from hexiso.isolator.system import IsolationSystem
from hexiso.response import (
    BasePSD,
    CoupledModel,
    force_transmissibility,
    frequency_grid,
    local_peaks,
    point_transform,
    random_response,
    rigid_model,
    state_space,
    transmissibility,
)
from hexiso.structure.superelement import Superelement

K = 546.4  # N/m, note Table 1 (LDI design)
HEX = Hexapod.symmetric(0.178, 0.200, 0.0, 120.0, 0.0951)  # note Table 1, first column
INERTIA = [0.19728, 0.19728, 0.20323]  # docs/theory.md, section 6
MASS = 14.233


def h_star() -> float:
    """Compliance-centre height of HEX (note Eq. 3, corrected in docs/theory.md, section
    "Closed forms and the corrections to the note")."""
    sys = IsolationSystem(HEX, RigidPayload(MASS, [0, 0, 0], INERTIA), K)
    h = sys.compliance_center_height
    assert h is not None
    return h


PAYLOAD = RigidPayload(MASS, [0.0, 0.0, h_star()], INERTIA)


def sdof(r, zeta):
    """Single-DOF base-excitation transmissibility (textbook, e.g. Rao, Mechanical
    Vibrations, Eq. 9.94): sqrt((1 + (2 zeta r)^2) / ((1 - r^2)^2 + (2 zeta r)^2))."""
    return np.sqrt((1 + (2 * zeta * r) ** 2) / ((1 - r**2) ** 2 + (2 * zeta * r) ** 2))


def vertical(c: float):
    sys = IsolationSystem(HEX, PAYLOAD, K, c)
    Kzz = sys.stiffness_matrix()[2, 2]
    fz = math.sqrt(Kzz / MASS) / (2 * math.pi)
    zeta = c * (2 * math.pi * fz) / (2 * K)  # C = (c/k) K
    return fz, zeta


@pytest.mark.parametrize("c", [0.5, 5.0, 20.0, 80.0, 300.0])
def test_vertical_equals_single_dof(c):
    fz, zeta = vertical(c)
    model = rigid_model(HEX, PAYLOAD, SpringDamper(K, c))
    f = np.geomspace(0.05, 500, 400)
    T = transmissibility(model, f)
    np.testing.assert_allclose(np.abs(T.values[:, 2, 2]), sdof(f / fz, zeta), rtol=1e-9, atol=0)
    # |T| = 1 at r = sqrt(2) for every damping (single-DOF property).
    assert abs(transmissibility(model, [math.sqrt(2) * fz]).values[0, 2, 2]) == pytest.approx(
        1.0, abs=1e-9
    )
    s = T.summary()
    assert s.axes[2].isolation_frequency_hz == pytest.approx(math.sqrt(2) * fz, rel=1e-9)


def test_decoupled_design_all_axes_single_dof_at_com():
    # h = h*: about the CoM, K and M are diagonal; with the base point at the CoM's
    # nominal position every axis is a single-DOF system.
    c = 15.0
    com = PAYLOAD.center_of_mass
    sys = IsolationSystem(HEX, PAYLOAD, K, c)
    Kc = sys.stiffness_matrix(reference_point=com)
    Mc = sys.mass_matrix(reference_point=com)
    assert np.max(np.abs(Kc - np.diag(np.diag(Kc)))) < 1e-9 * np.max(np.abs(Kc))
    wn = np.sqrt(np.diag(Kc) / np.diag(Mc))
    zeta = c * wn / (2 * K)
    model = rigid_model(
        HEX, PAYLOAD, SpringDamper(K, c), output_point=com, base_point=[0, 0, HEX.height + com[2]]
    )
    f = np.geomspace(0.05, 200, 300)
    T = transmissibility(model, f).values
    for i in range(6):
        np.testing.assert_allclose(
            np.abs(T[:, i, i]), sdof(2 * np.pi * f / wn[i], zeta[i]), rtol=1e-9
        )
    off = T - np.einsum("kii->ki", T)[:, :, None] * np.eye(6)
    assert np.max(np.abs(off)) < 1e-9


def test_low_frequency_limit_is_rigid_transport():
    # Quasi-static: the payload follows the base rigidly, v_P = v_B + w_B x (O_P - O_B).
    model = rigid_model(HEX, PAYLOAD, SpringDamper(K, 10.0))
    T0 = transmissibility(model, [1e-6]).values[0]
    expected = point_transform([0.0, 0.0, HEX.height])  # O_P relative to O_B
    np.testing.assert_allclose(T0.real, expected, atol=1e-9)
    np.testing.assert_allclose(model.rigid_transport(), expected, atol=1e-12)


def slope_db_per_decade(model, f1, f2, i=2):
    T = transmissibility(model, [f1, f2]).values
    return 20 * math.log10(abs(T[1, i, i]) / abs(T[0, i, i])) / math.log10(f2 / f1)


def test_high_frequency_slopes_and_dstrut_peak():
    fz, _ = vertical(1.0)
    N = 2.0
    ds = DStrut.fixed_point(K, N, fz)
    # Spring-damper of the same static stiffness with the same peak damping: its loss
    # factor c omega / k at the resonance equals the D-strut's eta_max.
    c_eq = float(ds.peak_loss_factor[0]) * K / (2 * math.pi * fz)
    sd = rigid_model(HEX, PAYLOAD, SpringDamper(K, c_eq))
    undamped = rigid_model(HEX, PAYLOAD, SpringDamper(K, 0.0))
    dm = rigid_model(HEX, PAYLOAD, ds)
    assert slope_db_per_decade(sd, 100, 1000) == pytest.approx(-20, abs=0.5)
    assert slope_db_per_decade(undamped, 100, 1000) == pytest.approx(-40, abs=0.1)
    assert slope_db_per_decade(dm, 100, 1000) == pytest.approx(-40, abs=0.1)
    f = frequency_grid(0.1, 1000, 2000)
    pk_d = transmissibility(dm, f).summary().axes[2].peak_magnitude
    pk_sd = transmissibility(sd, f).summary().axes[2].peak_magnitude
    # Fixed-point theory of the three-parameter isolator: peak 1 + 2/N.
    assert pk_d == pytest.approx(1 + 2 / N, rel=1e-6)
    assert pk_d < pk_sd


@pytest.mark.parametrize(
    "struts", [SpringDamper(K, [5, 6, 7, 8, 9, 10]), DStrut(K, 2 * K, [40, 50, 60, 70, 80, 90])]
)
def test_state_space_matches_direct_response(struts):
    com = PAYLOAD.center_of_mass
    model = rigid_model(HEX, PAYLOAD, struts, output_point=com, base_point=[0.01, -0.02, 0.0])
    f = np.geomspace(0.1, 1000, 300)
    T = transmissibility(model, f).values
    ss = state_space(model)
    H = ss.frequency_response(f)
    scale = np.max(np.abs(T))
    assert np.max(np.abs(H - T)) < 1e-9 * scale
    sysc = ss.to_control()
    Hc = np.transpose(sysc(2j * np.pi * f), (2, 0, 1))
    assert np.max(np.abs(Hc - T)) < 1e-9 * scale
    assert np.all(ss.poles().real < 0)
    # Displacement outputs: T / (i w)^2 and (T - R T0) / (i w)^2.
    s2 = (2j * np.pi * f)[:, None, None] ** 2
    Hd = state_space(model, "displacement").frequency_response(f)
    assert np.max(np.abs(Hd * s2 - T)) < 1e-9 * scale
    RT0 = model.output_matrix @ model.rigid_transport()
    Hr = state_space(model, "relative-displacement").frequency_response(f)
    assert np.max(np.abs(Hr * s2 - (T - RT0))) < 1e-9 * scale


def test_state_space_labels_and_hysteretic_refused():
    ss = state_space(rigid_model(HEX, PAYLOAD, DStrut(K, 2 * K, 60.0)))
    assert ss.A.shape == (18, 18) and ss.B.shape == (18, 6) and ss.C.shape == (6, 18)
    assert ss.input_labels[0] == "a_base_x" and ss.output_labels == (
        "x",
        "y",
        "z",
        "rx",
        "ry",
        "rz",
    )
    with pytest.raises(HexisoError, match="state-space"):
        state_space(rigid_model(HEX, PAYLOAD, Hysteretic(K, 0.05)))


@pytest.mark.parametrize(
    "struts", [SpringDamper(K, 12.0), DStrut(K, 3 * K, 45.0), Hysteretic(K, 0.1)]
)
def test_reciprocity_force_and_motion(struts):
    # T_F (wrench at a payload point -> base reaction at b0) = T^T (base motion at b0 ->
    # payload motion at that point): Maxwell-Betti reciprocity (symmetric M and J^T Z J).
    model = rigid_model(
        HEX, PAYLOAD, struts, output_point=[0.02, 0.01, 0.3], base_point=[0.0, 0.05, -0.1]
    )
    f = np.geomspace(0.1, 300, 200)
    T = transmissibility(model, f).values
    TF = force_transmissibility(model, f).values
    assert np.max(np.abs(TF - np.swapaxes(T, 1, 2))) < 1e-10 * np.max(np.abs(T))


def test_force_transmissibility_static_and_vertical():
    # Static: the whole load reaches the base; vertical term = single-DOF formula.
    c = 20.0
    fz, zeta = vertical(c)
    model = rigid_model(HEX, PAYLOAD, SpringDamper(K, c))
    TF = force_transmissibility(model, [1e-6, 3 * fz]).values
    assert TF[0, 2, 2].real == pytest.approx(1.0, abs=1e-9)
    assert abs(TF[1, 2, 2]) == pytest.approx(sdof(3.0, zeta), rel=1e-9)


def test_hysteretic_vertical():
    # k (1 + i eta): T = (1 + i eta) / (1 - r^2 + i eta) (single DOF).
    eta = 0.08
    fz, _ = vertical(1.0)
    model = rigid_model(HEX, PAYLOAD, Hysteretic(K, eta))
    r = np.array([0.3, 1.0, 2.0, 10.0])
    T = transmissibility(model, r * fz).values[:, 2, 2]
    np.testing.assert_allclose(T, (1 + 1j * eta) / (1 - r**2 + 1j * eta), rtol=1e-9)


def test_undamped_at_natural_frequency_is_refused():
    model = rigid_model(HEX, PAYLOAD, SpringDamper(K, 0.0))
    fn = model.natural_frequencies_hz()
    with pytest.raises(InputError, match="natural frequenc"):
        transmissibility(model, [0.5, fn[2], 5.0])
    with pytest.raises(InputError, match="natural frequenc"):
        force_transmissibility(model, [fn[0]])
    s = transmissibility(model, frequency_grid(0.1, 100, 200)).summary()
    assert s.undamped and s.axes[0].peak_limited_by_grid
    assert "undamped" in s.as_dict()["note"]


def test_summary_attenuation_is_exact():
    model = rigid_model(HEX, PAYLOAD, SpringDamper(K, 10.0))
    resp = transmissibility(model, frequency_grid(0.1, 1000, 50))
    s = resp.summary((10.0, 100.0, 37.0))
    direct = np.abs(np.diagonal(transmissibility(model, [10.0, 100.0, 37.0]).values, 0, 1, 2))
    for j, a in enumerate(s.axes):
        np.testing.assert_allclose(a.attenuation, direct[:, j], rtol=1e-12)
    # ||T||_F / sqrt(6) is 1 for an identity transmissibility.
    d = s.as_dict()
    assert set(d["axes"]) == {"x", "y", "z", "rx", "ry", "rz"} and "frobenius" in d


def test_generic_model_with_flexible_structure_reduces_to_rigid():
    # The generic (M, K, C) + strut layout path: a rigid payload written as two
    # coordinate sets tied by a stiff spring behaves like the rigid model at low f.
    rigid = rigid_model(HEX, PAYLOAD, SpringDamper(K, 10.0))
    M6 = rigid.mass
    n = 12
    M = np.zeros((n, n))
    M[:6, :6] = 0.5 * M6
    M[6:, 6:] = 0.5 * M6
    kt = 1e7  # N/m: 1e4 times the struts
    Ks = kt * np.block([[np.eye(6), -np.eye(6)], [-np.eye(6), np.eye(6)]])
    J = np.hstack([rigid.strut_jacobian, np.zeros((6, 6))])
    R = np.hstack([np.zeros((6, 6)), np.eye(6)])
    model = CoupledModel(M, Ks, np.zeros((n, n)), J, rigid.base_jacobian, rigid.struts, R)
    f = np.geomspace(0.1, 10, 50)  # well below the internal mode (about 190 Hz)
    np.testing.assert_allclose(
        transmissibility(model, f).values, transmissibility(rigid, f).values, rtol=1e-3, atol=1e-4
    )
    ss = state_space(model)
    np.testing.assert_allclose(
        ss.frequency_response(f), transmissibility(model, f).values, rtol=1e-8, atol=1e-9
    )


# --------------------------------------------------------------------------- grid, PSD
@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"fmin": 10.0, "fmax": 1.0}, "fmax"),
        ({"fmin": 5.0, "fmax": 5.0}, "fmax"),
        ({"fmin": 0.0}, "fmin"),
        ({"fmin": -1.0}, "fmin"),
        ({"points": 1}, "points"),
        ({"points": 2.5}, "points"),
    ],
)
def test_bad_grid(kwargs, field):
    with pytest.raises(InputError) as exc:
        frequency_grid(**kwargs)
    assert exc.value.field == field


@pytest.mark.parametrize(
    ("freqs", "values", "field"),
    [
        ([1.0, 10.0, 5.0], [1.0, 1.0, 1.0], "psd.frequencies_hz"),
        ([1.0, 1.0, 5.0], [1.0, 1.0, 1.0], "psd.frequencies_hz"),
        ([0.0, 1.0, 5.0], [1.0, 1.0, 1.0], "psd.frequencies_hz"),
        ([1.0, 10.0, 50.0], [1.0, -1.0, 1.0], "psd.z"),
        ([1.0, 10.0, 50.0], [1.0, 1.0], "psd.z"),
    ],
)
def test_bad_psd(freqs, values, field):
    with pytest.raises(InputError) as exc:
        BasePSD.from_columns(freqs, {"z": values})
    assert exc.value.field == field


def test_psd_loglog_interpolation():
    psd = BasePSD.from_columns([1.0, 100.0], {"x": [1e-6, 1e-2], "z": [0.0, 2.0]})
    v = psd.at([0.5, 1.0, 10.0, 100.0, 200.0])
    np.testing.assert_allclose(v[:, 0], [0.0, 1e-6, 1e-4, 1e-2, 0.0], rtol=1e-12)
    assert v[2, 2] == pytest.approx(2.0 * 9 / 99)  # linear where a value is zero
    assert psd.covers(1.0, 100.0) and not psd.covers(0.5, 100.0)


def test_white_noise_rms_single_dof():
    # Base white noise S0 through the single-DOF transmissibility:
    # integral_0^inf |T|^2 df = f_n pi (1 + 4 zeta^2) / (4 zeta) (Crandall & Mark,
    # Random Vibration in Mechanical Systems, the base-excited oscillator).
    c = 20.0
    fz, zeta = vertical(c)
    model = rigid_model(HEX, PAYLOAD, SpringDamper(K, c))
    f = np.geomspace(1e-3, 1e4, 20000)
    resp = transmissibility(model, f)
    S0 = 1e-6
    psd = np.zeros((len(f), 6))
    psd[:, 2] = S0
    rr = random_response(resp, psd)
    tail = 4 * zeta**2 * fz**2 / f[-1]  # integral of (2 zeta f_n / f)^2 above the grid
    exact = S0 * (fz * math.pi * (1 + 4 * zeta**2) / (4 * zeta) - tail)
    assert rr.rms[2] ** 2 == pytest.approx(exact, rel=2e-3)
    assert rr.cumulative_rms[-1, 2] == pytest.approx(rr.rms[2])
    assert np.all(np.diff(rr.cumulative_rms[:, 2]) >= 0)


def test_psd_from_csv(tmp_path):
    p = tmp_path / "psd.csv"
    p.write_text("# base PSD\nfrequency_hz,x,rz\n1,1e-6,1e-9\n100,1e-6,1e-9\n")
    psd = read_psd_csv(p)
    np.testing.assert_allclose(psd.values[:, [0, 5]], [[1e-6, 1e-9], [1e-6, 1e-9]])
    bad = tmp_path / "bad.csv"
    bad.write_text("frequency_hz,x\n10,1e-6\n1,1e-6\n")
    with pytest.raises(InputError, match=r"psd\.frequencies_hz"):
        read_psd_csv(bad)


def test_psd_require_covers_names_the_key():
    psd = BasePSD.from_columns([1.0, 100.0], {"x": [1e-6, 1e-6]})
    assert psd.require_covers(1.0, 100.0) is psd
    with pytest.raises(ConfigError, match=r"covers the analysis range 0\.5 to 100 Hz") as exc:
        psd.require_covers(0.5, 100.0, key="jitter.psd")
    assert exc.value.field == "jitter.psd" and exc.value.value == [1.0, 100.0]


def test_local_peaks_finds_the_highest_interior_maxima():
    f = np.arange(9.0)
    y = np.array([5.0, 1.0, 3.0, 2.0, 4.0, 4.0, 0.0, 6.0, 7.0])  # ends are not peaks
    assert local_peaks(f, y, count=3) == [2, 4]
    assert local_peaks(f, y, count=1) == [4]
    assert local_peaks(f[:2], y[:2]) == []


def test_rigid_model_is_the_coupled_model_of_a_rigid_superelement():
    # One code path: the rigid payload is a Superelement with no modes on the isolator.
    struts = SpringDamper(K, 10.0)
    model = rigid_model(HEX, PAYLOAD, struts)
    direct = CoupledModel.isolated(
        Superelement.from_rigid(PAYLOAD), Isolator(HEX, struts), np.eye(6)
    )
    assert isinstance(model, CoupledModel) and model.struts is struts
    f = np.geomspace(0.1, 100.0, 30)
    np.testing.assert_array_equal(
        transmissibility(direct, f).values, transmissibility(model, f).values
    )
