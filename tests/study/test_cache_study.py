"""A study gives the same results from an empty and from a filled model cache."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hexiso.infra.cache import ModelCache
from hexiso.report import present_study
from hexiso.study import run_study
from hexiso.study.inputs import load_inputs
from hexiso.study.steps import default_steps


def _without_timings(d: Any) -> Any:
    """The results with every wall-clock entry removed."""
    if isinstance(d, dict):
        return {
            k: _without_timings(v)
            for k, v in d.items()
            if k
            not in (
                "seconds",
                "timings",
                "started",
                "timing",
                "model_seconds",
                "model_cache",
                "total_seconds",
            )
        }
    if isinstance(d, list):
        return [_without_timings(v) for v in d]
    return d


def test_results_identical_cold_and_warm(tmp_path: Path) -> None:
    cache = ModelCache(tmp_path)
    inputs = load_inputs(None, quick=True, mesh_size_mm=150.0, cache=cache)
    names = ("telescope", "jitter", "budget", "montecarlo")
    steps = [s for s in default_steps() if s.name in names]
    cold = run_study(inputs, steps)
    # the model, 2 x modes, the superelement, the adopted design's search, the Monte
    # Carlo of the budget under the default tolerances
    assert cache.hits == [] and len(cache.misses) == 6
    warm = run_study(inputs, steps)
    assert len(cache.hits) == 6 and len(cache.misses) == 6
    a = _without_timings(present_study(cold).as_dict())
    b = _without_timings(present_study(warm).as_dict())
    assert _diff(a, b) == []  # every number, to the last bit
    assert a["steps"]["jitter"]["status"] == "ok"
    assert a["steps"]["montecarlo"]["status"] == "ok"


def _diff(a: Any, b: Any, path: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in set(a) | set(b):
            out += _diff(a.get(k), b.get(k), f"{path}/{k}")
        return out
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [
            d
            for i, (x, y) in enumerate(zip(a, b, strict=True))
            for d in _diff(x, y, f"{path}[{i}]")
        ]
    return [] if a == b else [f"{path}: {str(a)[:80]} | {str(b)[:80]}"]
