"""The note's three optimisations with the reference payload, solved once per session."""

from __future__ import annotations

import pytest
from note_problems import FIXED, PAYLOAD

from hexiso.design import optimize, preset


@pytest.fixture(scope="session")
def ldi():
    return optimize(preset("note-ldi", PAYLOAD, FIXED))


@pytest.fixture(scope="session")
def ldi_decoupled():
    return optimize(preset("note-ldi", PAYLOAD, FIXED, decouple=True))


@pytest.fixture(scope="session")
def di():
    return optimize(preset("note-di", PAYLOAD, FIXED))
