"""Strut models: impedances, state-space force laws, parameters, the [struts] section."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hexiso.core.struts import DStrut, Hysteretic, SpringDamper
from hexiso.errors import ConfigError, HexisoError, InputError
from hexiso.io.config import load_design

F = np.array([0.01, 0.3, 1.0, 3.7, 10.0, 250.0])
S = 2j * np.pi * F

CUBIC = """
[hexapod]
payload_radius = 0.178
base_radius = 0.178
payload_pair_angle_deg = 0.0
base_pair_angle_deg = 120.0
height = 0.1259

[payload]
mass = 14.233
center_of_mass = [0.0, 0.0, 0.03592]
inertia = [0.19728, 0.19728, 0.20323]

[struts]
"""


def write(tmp_path, struts: str):
    p = tmp_path / "d.toml"
    p.write_text(CUBIC + struts)
    return p


def test_spring_damper_impedance():
    # Definition (note Fig. 3b): z = k + c s.
    m = SpringDamper(710.0, [1, 2, 3, 4, 5, 6])
    z = m.impedance(S)
    assert z.shape == (len(F), 6)
    np.testing.assert_allclose(z, 710.0 + S[:, None] * np.arange(1, 7)[None, :], rtol=1e-15)
    np.testing.assert_array_equal(m.static_stiffness, np.full(6, 710.0))
    assert m.is_dissipative and not SpringDamper(1.0).is_dissipative


def test_dstrut_impedance_and_limits():
    # Three-parameter model: z = K_A + K_B C_A s / (K_B + C_A s).
    ka, kb, ca = 700.0, 1400.0, 60.0
    m = DStrut(ka, kb, ca)
    z = m.impedance(S)
    np.testing.assert_allclose(z[:, 0], ka + kb * ca * S / (kb + ca * S), rtol=1e-14)
    np.testing.assert_allclose(m.impedance(0.0).real, ka)  # static stiffness K_A
    np.testing.assert_allclose(m.impedance(1e9j).real, ka + kb, rtol=1e-6)  # K_A + K_B


def test_dstrut_peak_loss_factor():
    # eta_max = N / (2 sqrt(1 + N)) at omega = K_B / (C_A sqrt(1 + N)) (analytic).
    m = DStrut(1.0, 3.0, 0.5)
    f = np.geomspace(0.01, 100, 20001)
    eta = m.loss_factor(f)[:, 0]
    assert eta.max() == pytest.approx(3 / (2 * 2), rel=1e-6)
    assert f[np.argmax(eta)] == pytest.approx(3 / (0.5 * 2) / (2 * math.pi), rel=1e-3)
    assert m.peak_loss_frequency_hz[0] == pytest.approx(3 / (0.5 * 2) / (2 * math.pi))


def test_dstrut_tuned():
    m = DStrut.tuned(710.0, 2.0, 1.5)
    assert m.peak_loss_frequency_hz == pytest.approx(1.5)
    fp = DStrut.fixed_point(710.0, 2.0, 1.59)
    # fixed point r^2 = 2 (1 + N) / (2 + N) = 1.5 for N = 2
    assert fp.peak_loss_frequency_hz[0] == pytest.approx(1.59 * math.sqrt(1.5))


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: DStrut.tuned(710.0, 0.0, 1.5), "stiffness_ratio"),
        (lambda: DStrut.tuned(710.0, 2.0, math.inf), "frequency_hz"),
        (lambda: DStrut.fixed_point(710.0, -1.0, 1.5), "stiffness_ratio"),
        (lambda: DStrut.fixed_point(710.0, 2.0, 0.0), "natural_frequency_hz"),
    ],
)
def test_dstrut_tuning_rejects_non_positive(call, field):
    with pytest.raises(InputError) as exc:
        call()
    assert exc.value.field == field


@pytest.mark.parametrize("model", [SpringDamper(710.0, 20.0), DStrut(710.0, [1e3] * 6, 50.0)])
def test_force_law_realises_impedance(model):
    law = model.force_law()
    np.testing.assert_allclose(law.impedance(S), model.impedance(S), rtol=1e-12)


def test_dstrut_has_one_state_per_strut():
    assert DStrut(1.0, 2.0, 3.0).force_law().n_states == 6
    assert SpringDamper(1.0).force_law().n_states == 0


def test_hysteretic():
    # z(i w) = k (1 + i eta) at every frequency; conjugate for negative frequency.
    m = Hysteretic(500.0, 0.05)
    np.testing.assert_allclose(m.impedance(S), 500.0 * (1 + 0.05j), rtol=1e-15)
    np.testing.assert_allclose(m.impedance(-S), 500.0 * (1 - 0.05j), rtol=1e-15)
    assert not m.has_state_space
    with pytest.raises(HexisoError, match="state-space"):
        m.force_law()
    with pytest.raises(InputError):
        m.impedance(1.0 + 1j)


@pytest.mark.parametrize(
    ("factory", "field"),
    [
        (lambda: SpringDamper(-1.0), "stiffness"),
        (lambda: SpringDamper(0.0), "stiffness"),
        (lambda: SpringDamper(1.0, -0.1), "damping"),
        (lambda: SpringDamper([1.0] * 5), "stiffness"),
        (lambda: DStrut(1.0, 0.0, 1.0), "k_b"),
        (lambda: DStrut(1.0, -1.0, 1.0), "k_b"),
        (lambda: DStrut(1.0, 1.0, 0.0), "c_a"),
        (lambda: DStrut(1.0, 1.0, -2.0), "c_a"),
        (lambda: DStrut(-1.0, 1.0, 1.0), "k_a"),
        (lambda: Hysteretic(1.0, -0.1), "loss_factor"),
    ],
)
def test_bad_parameters_name_the_field(factory, field):
    with pytest.raises(InputError) as exc:
        factory()
    assert exc.value.field == field


def test_design_file_dstrut(tmp_path):
    d = load_design(write(tmp_path, 'model = "d-strut"\nk_a = 710.0\nk_b = 1420.0\nc_a = 67.0\n'))
    assert isinstance(d.struts, DStrut)
    np.testing.assert_array_equal(d.stiffness, np.full(6, 710.0))  # static stiffness
    np.testing.assert_array_equal(d.damping, np.zeros(6))
    # hexiso modes still works from the static stiffness: Table 5 vertical mode.
    assert d.system().modes().frequencies_hz[2] == pytest.approx(1.59, abs=5e-3)


def test_design_file_default_spring_damper(tmp_path):
    d = load_design(write(tmp_path, "stiffness = 710.0\ndamping = [1, 1, 1, 1, 1, 2]\n"))
    assert isinstance(d.struts, SpringDamper)
    np.testing.assert_array_equal(d.struts.c, [1, 1, 1, 1, 1, 2])
    h = load_design(write(tmp_path, 'model = "hysteretic"\nstiffness = 710.0\nloss_factor = 0.1\n'))
    assert isinstance(h.struts, Hysteretic)


@pytest.mark.parametrize(
    ("struts", "field"),
    [
        ('model = "d-strut"\nk_a = 710.0\nk_b = 0.0\nc_a = 67.0\n', "struts.k_b"),
        ('model = "d-strut"\nk_a = 710.0\nk_b = 1e3\nc_a = -1.0\n', "struts.c_a"),
        ('model = "d-strut"\nk_a = 710.0\nk_b = 1e3\n', "struts.c_a"),
        ('model = "d-strut"\nk_a = 710.0\nk_b = 1e3\nc_a = 1.0\ndamping = 3.0\n', "struts.damping"),
        ("stiffness = -710.0\n", "struts.stiffness"),
        ("stiffness = 710.0\ndamping = -1.0\n", "struts.damping"),
        ('model = "maxwell"\nstiffness = 710.0\n', "struts.model"),
    ],
)
def test_design_file_bad_struts(tmp_path, struts, field):
    with pytest.raises(ConfigError) as exc:
        load_design(write(tmp_path, struts))
    assert exc.value.field == field
    assert field in str(exc.value)
