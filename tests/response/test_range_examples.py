"""Examples through the solvers: no Python warning, exact damping (issue 11, item 2)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from hexiso.io.config import load_design
from hexiso.isolator.system import IsolationSystem
from hexiso.response import model_from_design, transmissibility

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def test_cubic_damping_1e6_gives_4424_7():
    # issue 11, item 2: examples/cubic_hexapod.toml with damping = 1e6 N s/m has
    # zeta_1 = 4424.7 (proportional damping), reported as 1.0 before.
    d = load_design(EXAMPLES / "cubic_hexapod.toml")
    sysm = IsolationSystem(d.hexapod, d.payload, d.stiffness, 1e6)
    assert sysm.modes().damping_ratios[0] == pytest.approx(4424.7016, rel=1e-7)


@pytest.mark.parametrize("name", sorted(p.name for p in EXAMPLES.glob("*.toml")))
def test_examples_run_without_warnings(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        d = load_design(EXAMPLES / name)
        d.system().modes()
        transmissibility(model_from_design(d), np.geomspace(0.1, 1000.0, 50))
