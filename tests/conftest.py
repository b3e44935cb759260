"""Shared fixtures: the note's reference payload and designs."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

os.environ.setdefault("MPLBACKEND", "Agg")

from hexiso import Hexapod, IsolationSystem, RigidPayload

# Property tests draw the same cases on every machine and every run (CI starts with no
# hypothesis database): a failure is reproducible, and a pass means the same thing.
settings.register_profile("hexiso", derandomize=True, database=None, deadline=None)
settings.load_profile("hexiso")

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="session", autouse=True)
def _model_cache_of_the_session(tmp_path_factory: pytest.TempPathFactory):
    """The commands' model cache in a folder of the test session, never the user's: the
    tests that run the same telescope share it; tests of the cache use their own."""
    from hexiso.infra.cache import CACHE_ENV

    old = os.environ.get(CACHE_ENV)
    os.environ[CACHE_ENV] = str(tmp_path_factory.mktemp("model-cache"))
    yield
    if old is None:
        os.environ.pop(CACHE_ENV, None)
    else:
        os.environ[CACHE_ENV] = old


# The note's reference payload (docs/theory.md, section 6, derived
# from note Tables 4-5).
REFERENCE_MASS = 14.233  # kg
REFERENCE_INERTIA = (0.19728, 0.19728, 0.20323)  # kg m^2 about the CoM
REFERENCE_COM = (0.0, 0.0, 0.03592)  # m in {P}


@pytest.fixture
def reference_payload() -> RigidPayload:
    return RigidPayload(REFERENCE_MASS, REFERENCE_COM, REFERENCE_INERTIA)


@pytest.fixture
def cubic_hexapod() -> Hexapod:
    # Note Table 4: R_P = R_B = 0.178 m, phi = 0, theta = 120 deg, H = 0.1259 m.
    return Hexapod.symmetric(0.178, 0.178, 0.0, 120.0, 0.1259)


@pytest.fixture
def cubic_system(cubic_hexapod: Hexapod, reference_payload: RigidPayload) -> IsolationSystem:
    # Note Table 4: k = 710 N/m.
    return IsolationSystem(cubic_hexapod, reference_payload, 710.0)


@pytest.fixture
def examples_dir() -> Path:
    return EXAMPLES


#: The CI mesh size of the telescope, m (about 32k DOF).
CI_TELESCOPE_MESH = 0.06


@pytest.fixture(scope="session")
def telescope_model():
    """The built-in telescope at the CI mesh, built once per session."""
    from hexiso.telescope import build_telescope

    return build_telescope(mesh_size=CI_TELESCOPE_MESH)


@pytest.fixture(scope="session")
def telescope_superelement(telescope_model):
    """Its Craig-Bampton superelement (modes to 3 kHz)."""
    from hexiso.structure.superelement import Superelement

    return Superelement.from_telescope(telescope_model, cutoff_hz=3000.0)


@pytest.fixture(scope="session")
def telescope_clamped_modes(telescope_model):
    """Its first four clamped-interface modes (the report's mode-shape figure)."""
    return telescope_model.clamped_modes(4)
