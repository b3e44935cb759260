"""Shared fixtures: one coarse telescope model per test session (CI mesh)."""

from __future__ import annotations

import pytest

#: The CI mesh size, m (about 32k DOF).
CI_MESH = 0.06


@pytest.fixture(scope="session")
def coarse_model():
    from hexiso.telescope import build_telescope

    return build_telescope(mesh_size=CI_MESH)


@pytest.fixture(scope="session")
def coarse_superelement(coarse_model):
    from hexiso.superelement import Superelement

    return Superelement.from_telescope(coarse_model, cutoff_hz=3000.0)
