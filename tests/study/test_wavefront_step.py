"""The study's step "Wavefront error and image quality" (the session's quick study,
tests/study/conftest.py): the mirrors' dynamic WFE of every configuration, the first
modes' content, the pictures; its numbers those of the services on the same models."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from hexiso.units import ARCSEC


def _results(cli_report: Path) -> dict:
    return json.loads((cli_report / "results.json").read_text())


def test_the_wavefront_section(cli_report) -> None:
    r = _results(cli_report)
    step = r["steps"]["wavefront"]
    assert step["status"] == "ok"
    n = step["numbers"]
    budget = r["steps"]["budget"]["numbers"]["configurations"]
    assert set(n["configurations"]) == set(budget) - {"fsm"}
    rms = {c: v["rms_wfe_m"] for c, v in n["configurations"].items()}
    assert all(rms[c] < rms["none"] for c in rms if c != "none")
    for c, v in n["configurations"].items():
        worst = budget[c]["worst_los_arcsec"]
        assert v["jitter_rad"] == pytest.approx(worst * ARCSEC / 2**0.5, rel=1e-12)
        assert [t["j"] >= 5 for t in v["top_terms"]] == [True] * 3
    assert len(n["modes"]) == 6
    assert n["modes"][0]["frequency_hz"] == pytest.approx(
        r["steps"]["telescope"]["numbers"]["clamped_modes_hz"][0], rel=1e-9
    )
    assert (cli_report / "figures" / "wavefront-modes.png").stat().st_size > 10_000
    for key in ("wavefront-modes", "wavefront-budget"):
        assert (cli_report / "tables" / f"{key}.csv").is_file()
    assert all(c["passed"] for c in step["checks"])
