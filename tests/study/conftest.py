"""The quick study written once per test session (shared by the report and verdict tests)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from hexiso.cli import main


@pytest.fixture(scope="session")
def cli_report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``hexiso study --quick`` end to end, telescope included (read-only for the tests).

    It runs on a model cache of its own, empty: everything it reports is computed in
    this process (the session's cache may hold models built by other processes, equal
    only to round-off), so that a run without cache can be compared with it bit for bit.
    """
    from hexiso.infra.cache import CACHE_ENV

    out = tmp_path_factory.mktemp("cli") / "hexiso-study"
    old = os.environ.get(CACHE_ENV)
    os.environ[CACHE_ENV] = str(tmp_path_factory.mktemp("cli-cache"))
    try:
        assert main(["study", "--quick", "--out", str(out)]) == 0
    finally:
        if old is None:
            os.environ.pop(CACHE_ENV, None)
        else:
            os.environ[CACHE_ENV] = old
    return out
