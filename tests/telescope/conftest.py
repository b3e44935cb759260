"""The telescope tests share the session's CI-mesh model of ``tests/conftest.py``."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def coarse_model(telescope_model):
    return telescope_model


@pytest.fixture(scope="session")
def coarse_superelement(telescope_superelement):
    return telescope_superelement
