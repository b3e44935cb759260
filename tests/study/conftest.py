"""The quick study written once per test session (shared by the report and verdict tests)."""

from __future__ import annotations

from pathlib import Path

import pytest

from hexiso.cli import main


@pytest.fixture(scope="session")
def cli_report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``hexiso study --quick`` end to end, telescope included (read-only for the tests)."""
    out = tmp_path_factory.mktemp("cli") / "hexiso-study"
    assert main(["study", "--quick", "--out", str(out)]) == 0
    return out
