"""``hexiso study`` end to end: cold (empty model cache), warm (cache filled), ``--quick``.

Each run is the command as a user types it, in a new process (interpreter start and
imports included), timed by the wall clock around it; the model cache is a temporary
folder (``HEXISO_CACHE_DIR``) emptied before every cold run. Prints, per scenario, the
whole run and each step's time from its results.json, the best of ``--repeat`` runs, the
targets of docs/performance.md with met / not met, whether the warm results equal the
cold ones (every number of results.json but the timings) and whether the warm figure files
are byte for byte the cold ones (the warm run takes them from the cache), the
factorisation backend, and
a reference of this machine's speed measured in the same run (a dense LAPACK Cholesky's
rate and a pure-Python loop's), so that figures of different days or machines can be
compared.

With ``--against SRC`` (the ``src`` folder of another checkout), every run of this
version is followed by the same run of that one (``PYTHONPATH=SRC``, its own caches), so
that both meet the same machine; it then prints each scenario's median for both and
their ratio (this version / the other), and whether their results.json are equal.

    python benchmarks/study.py [--repeat 2] [--scenarios cold,warm,quick] [--against SRC]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

#: The targets, s (docs/performance.md).
TARGETS = {"cold": 20.0, "warm": 6.0, "quick": 8.0}

#: The command line of each scenario (``warm`` runs after a cold run filled the cache).
ARGS = {"cold": [], "warm": [], "quick": ["--quick"]}

_TIMING_KEYS = ("seconds", "timings", "started", "timing", "model_seconds", "model_cache")


def machine_reference() -> dict[str, float]:
    """This machine's speed now: dense Cholesky GF/s (n = 3000) and Python loop Mops/s."""
    n = 3000
    rng = np.random.default_rng(0)
    a = rng.standard_normal((n, n))
    a = a @ a.T + n * np.eye(n)
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        np.linalg.cholesky(a)
        best = min(best, time.perf_counter() - t0)
    t0 = time.perf_counter()
    s = 0
    for i in range(3_000_000):
        s += i
    loop = time.perf_counter() - t0
    return {"cholesky_gflops": n**3 / 3 / best / 1e9, "python_mops": 3.0 / loop}


def _strip(d: Any) -> Any:
    """results.json without the wall-clock entries."""
    if isinstance(d, dict):
        return {
            k: _strip(v)
            for k, v in d.items()
            if k not in _TIMING_KEYS and not k.endswith("_seconds")
        }
    if isinstance(d, list):
        return [_strip(v) for v in d]
    return d


def run_once(
    args: list[str], cache: Path, out: Path, src: Path | None = None
) -> tuple[float, dict[str, Any]]:
    """One ``hexiso study`` in a new process: wall seconds and its results.json (``src``:
    the package of another source tree, put first on ``PYTHONPATH``)."""
    env = {**os.environ, "HEXISO_CACHE_DIR": str(cache), "MPLBACKEND": "Agg"}
    if src is not None:
        env["PYTHONPATH"] = str(src)
    cmd = [sys.executable, "-m", "hexiso", "study", *args, "--out", str(out), "--force"]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{proc.stderr[-2000:]}")
    return wall, json.loads((out / "results.json").read_text(encoding="utf-8"))


def _figure_files(out: Path) -> dict[str, bytes]:
    """The report's figure files of the run written to ``out``, by name."""
    return {p.name: p.read_bytes() for p in sorted((out / "figures").glob("*"))}


def _steps(results: dict[str, Any]) -> dict[str, float]:
    return {k: float(v.get("seconds", 0.0)) for k, v in results["steps"].items()}


def _scenario(name: str, work: Path, src: Path | None) -> tuple[float, dict[str, Any]]:
    """One run of a scenario in its own caches under ``work``."""
    cache = work / ("cache-quick" if name == "quick" else "cache")
    if name in ("cold", "quick"):
        shutil.rmtree(cache, ignore_errors=True)
    elif not cache.is_dir():  # warm needs a filled cache
        run_once(ARGS["cold"], cache, work / "fill", src)
    return run_once(ARGS[name], cache, work / name, src)


def compare(scenarios: list[str], repeat: int, other: Path, work: Path) -> None:
    """This version and the one of ``other`` alternating, run by run: medians, ratios."""
    walls: dict[tuple[str, str], list[float]] = {}
    same: dict[str, bool] = {}
    for r in range(repeat):
        for name in scenarios:
            res = {}
            for tag, src in (("this", None), ("other", other)):
                wall, res[tag] = _scenario(name, work / tag, src)
                walls.setdefault((name, tag), []).append(wall)
                print(f"  run {r + 1} {name:5s} {tag:5s} {wall:6.1f} s")
            same[name] = same.get(name, True) and _strip(res["this"]) == _strip(res["other"])
    print(f"\n{'scenario':9s}{'this, s':>9s}{'other, s':>10s}{'ratio':>7s}  results equal")
    for name in scenarios:
        a, b = (float(np.median(walls[(name, t)])) for t in ("this", "other"))
        print(f"{name:9s}{a:9.2f}{b:10.2f}{a / b:7.2f}  {same[name]}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2, help="runs of each scenario, best counts")
    ap.add_argument("--scenarios", default="cold,warm,quick", help="comma-separated")
    ap.add_argument("--against", type=Path, default=None, help="src folder of another version")
    a = ap.parse_args(argv)
    from hexiso.core.eigen import auto_backend

    scenarios = [s for s in a.scenarios.split(",") if s]
    ref = machine_reference()
    print(
        f"machine now: dense Cholesky {ref['cholesky_gflops']:.1f} GF/s, Python loop "
        f"{ref['python_mops']:.1f} Mops/s; load {os.getloadavg()[0]:.2f}; "
        f"factorisation backend {auto_backend()}"
    )
    work = Path(tempfile.mkdtemp(prefix="hexiso-bench-study-"))
    if a.against is not None:
        try:
            compare(scenarios, a.repeat, a.against.resolve(), work)
        finally:
            shutil.rmtree(work, ignore_errors=True)
        return 0
    best: dict[str, tuple[float, dict[str, Any]]] = {}
    try:
        for r in range(a.repeat):
            for name in scenarios:
                wall, res = _scenario(name, work, None)
                print(f"  run {r + 1} {name:5s} {wall:6.1f} s")
                if name not in best or wall < best[name][0]:
                    best[name] = (wall, res)
        print(f"\n{'scenario':9s}{'whole, s':>10s}{'target':>8s}  met  steps (s)")
        for name, (wall, res) in best.items():
            steps = ", ".join(f"{k} {v:.1f}" for k, v in _steps(res).items() if v >= 0.05)
            met = "yes" if wall <= TARGETS[name] else "NO"
            print(f"{name:9s}{wall:10.1f}{TARGETS[name]:8.0f}  {met:4s} {steps}")
        if "cold" in best and "warm" in best:
            same = _strip(best["cold"][1]) == _strip(best["warm"][1])
            print(f"warm results equal the cold ones (every number but timings): {same}")
            figs = [_figure_files(work / n) for n in ("cold", "warm")]
            print(
                f"warm figures byte for byte the cold ones: {figs[0] == figs[1]} "
                f"({len(figs[0])} files)"
            )
            print(f"warm / cold: {best['warm'][0] / best['cold'][0]:.2f}")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
