"""Strut elongation per unit base motion, and the illustrative spectrum's start."""

from __future__ import annotations

import numpy as np
import pytest

from hexiso.core.geometry import Hexapod
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import SpringDamper
from hexiso.errors import InputError
from hexiso.response import default_base_psd, rigid_model, strut_elongation, transmissibility
from hexiso.response.random import MICROVIBRATION_FMIN_HZ
from hexiso.units import MILLI_G

HEX = Hexapod.symmetric(0.178, 0.200, 0.0, 120.0, 0.0951)  # note Table 1, LDI column
PAYLOAD = RigidPayload(14.233, [0, 0, 0.03592], [0.19728, 0.19728, 0.20323])  # note Table 5
K = 546.4  # N/m, note Table 1


def test_undamped_struts_balance_the_payload_inertia() -> None:
    """Newton: -omega^2 M x + J^T k delta = 0 for every base motion (undamped springs),
    with x the payload twist and delta the strut elongations (docs/theory.md, 2-3)."""
    model = rigid_model(HEX, PAYLOAD, SpringDamper(K))
    f = np.array([0.3, 1.7, 4.0, 25.0])
    x = transmissibility(model, f).values  # (N, 6, 6): twist of O_P per base motion
    d = strut_elongation(model, f).values  # (N, 6, 6)
    J = model.strut_jacobian
    for k, fk in enumerate(f):
        inertia = -((2 * np.pi * fk) ** 2) * model.mass @ x[k]
        springs = J.T @ (K * d[k])
        assert np.allclose(inertia + springs, 0.0, atol=1e-9 * np.abs(springs).max())


def test_elongation_is_the_change_of_strut_length() -> None:
    """For a base translation, the elongation is the length change of the struts under
    the relative pose of the payload (finite differences on the geometry)."""
    model = rigid_model(HEX, PAYLOAD, SpringDamper(K, 30.0))
    f = np.array([0.8, 2.5])
    x = transmissibility(model, f).values.real
    d = strut_elongation(model, f).values.real
    eps, L0 = 1e-7, HEX.strut_lengths()
    for k in range(f.size):
        for j in range(3):
            rel = x[k][:, j] - np.eye(6)[j]  # payload pose relative to the moved base
            fd = (HEX.strut_lengths(HEX.nominal_pose + eps * rel) - L0) / eps
            assert np.allclose(fd, d[k][:, j], rtol=1e-5, atol=1e-7)


def test_elongation_vanishes_at_zero_frequency_and_needs_struts() -> None:
    model = rigid_model(HEX, PAYLOAD, SpringDamper(K, 30.0))
    assert np.abs(strut_elongation(model, [0.0]).values).max() < 1e-12
    from hexiso.structure.coupled import CoupledModel
    from hexiso.structure.superelement import Superelement

    hard = CoupledModel.hard_mounted(Superelement.from_rigid(PAYLOAD), np.eye(6))
    with pytest.raises(InputError, match="isolated"):
        strut_elongation(hard, [1.0])


def test_illustrative_spectrum_start_keeps_the_rms() -> None:
    """1 mg RMS per translation and 1e-6 rad/s^2 per rotation whatever the start."""
    for start in (MICROVIBRATION_FMIN_HZ, 0.1):
        psd = default_base_psd(0.1, 1000.0, start_hz=start)
        f = np.linspace(0.1, 1000.0, 400001)
        s = psd.at(f)
        rms = np.sqrt(np.trapezoid(s, f, axis=0))
        assert rms[:3] == pytest.approx([MILLI_G] * 3, rel=1e-3)
        assert rms[3:] == pytest.approx([1e-6] * 3, rel=1e-3)
        below = f < start * 0.999
        assert np.all(s[below] == 0.0)
    with pytest.raises(InputError, match="start_hz"):
        default_base_psd(0.1, 10.0, start_hz=20.0)
