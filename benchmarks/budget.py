"""Benchmark: jitter budgets per second, the reference path against the budget kernel.

The default study's sources (examples/budget/budget.toml: four wheels swept over
``--speeds`` speeds with the exact worst case, the cryocooler, the measured base spectrum,
the rigid bus) on the reduced built-in telescope (``--mesh-size``, coarse by default)
carried by the note's cubic isolator, one isolated configuration, no FSM. Per budget:

- the reference path: ``jitter_budget(..., method="reference")``, every configuration
  through the general solve of ``transmissibility`` and every spectrum afresh;
- the kernel: ``jitter_budget(..., kernel=kernel)`` with one
  :class:`hexiso.optics.budget_kernel.BudgetKernel` kept over the designs (the telescope
  condensed on its boundary and the spectra at the frequencies every design is solved
  at), as a Monte Carlo or a design search keeps it;

each the best of ``--repeat`` rounds in this process, one BLAS thread, the designs a
fixed set of perturbed cubic isolators (5 % per strut, 0.5 mm joints). Then the largest
relative difference of the two paths' budgets, the frequencies one kernel budget solves
and its flop count against the machine's dense rate (numpy's LAPACK Cholesky, as
benchmarks/fe_modes.py measures it), and the kernel's budgets per second on two
processes (``concurrent.futures``, fork). The analysis (the coupled models) is built
once and counts in neither. The last line reads ``budgets/s N (Rx today's) at M lines``:
N on two processes, R the one-process kernel over the reference path, M the tonal lines.

    python benchmarks/budget.py [--mesh-size MM] [--speeds 121] [--repeat 3] [--designs 8]
"""

from __future__ import annotations

import argparse
import contextlib
import time
import tomllib
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from hexiso.core.geometry import Hexapod
from hexiso.io.budget import read_budget_inputs
from hexiso.isolator.model import Isolator
from hexiso.isolator.note import note_design
from hexiso.optics.budget import BudgetSettings, jitter_budget
from hexiso.optics.budget_kernel import BudgetKernel
from hexiso.optics.jitter import JitterSettings, analysis_from_telescope, jitter_analysis
from hexiso.response.condensed import CondensedPayload
from hexiso.structure.superelement import Superelement
from hexiso.telescope import build_telescope
from hexiso.uncertainty.los import scaled_struts

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "budget"
#: Real flops of one frequency of the condensed solve (module docstring of
#: hexiso.response.condensed): the strut products (2 x 72 x 6 x 2), the 6 x 6 complex
#: LU with 6 right-hand sides (~ 8 n^3 / 3 + 8 n^2 m), the outputs and the apparent mass
#: (8 x 6 x 6 x 8), the rigid bus's 6 x 6 solve with 6 right-hand sides and the image
#: rows (2 x 6 x 6 x 8).
FLOPS_PER_FREQUENCY = 2 * 72 * 6 * 2 + 2 * (8 * 6**3 / 3 + 8 * 6**2 * 6) + 8 * 6 * 6 * 8 + 576


def dense_cholesky_rate(n: int = 3000, repeat: int = 3) -> float:
    """GF/s of numpy's (LAPACK) dense Cholesky of an n x n SPD matrix, n^3 / 3 flops."""
    rng = np.random.default_rng(0)
    B = rng.standard_normal((n, n))
    A = B @ B.T + n * np.eye(n)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        np.linalg.cholesky(A)
        best = min(best, time.perf_counter() - t0)
    return n**3 / 3.0 / best / 1e9


def _difference(a: Any, b: Any) -> float:
    """The largest relative difference of two budgets' PSDs, RMS, sweeps and worst cases."""
    worst = 0.0
    for c in b.configurations:
        worst = max(worst, abs(a.worst_arcsec(c) / b.worst_arcsec(c) - 1))
        for name, s in b.sources[c].items():
            t = a.sources[c][name]
            worst = max(worst, float(np.max(np.abs(t.psd - s.psd)) / np.max(s.psd)))
            worst = max(worst, abs(t.rms_arcsec / s.rms_arcsec - 1))
            if s.sweep is not None:
                d = np.max(np.abs(t.sweep.rms_arcsec - s.sweep.rms_arcsec))
                worst = max(worst, float(d / np.max(s.sweep.rms_arcsec)))
    return worst


# the state of a worker process of the two-process run (set before the fork)
_WORK: dict[str, Any] = {}


def _budgets(designs: list[int]) -> float:
    """Worker: the kernel's budgets of the designs ``designs``, their worst cases summed."""
    w = _WORK
    kernel = BudgetKernel()
    total = 0.0
    for i in designs:
        a = w["analyses"][i]
        total += jitter_budget(a, w["sources"], w["bus"], w["cfg"], kernel=kernel).worst_arcsec("d")
    return total


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh-size", type=float, default=80.0, help="mm (default 80)")
    ap.add_argument("--speeds", type=int, default=121, help="wheel speeds (default 121)")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--designs", type=int, default=8, help="perturbed designs (default 8)")
    args = ap.parse_args()
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # the library's default threads
        print("BLAS threads: the library's default (threadpoolctl is not installed)")
        limit: contextlib.AbstractContextManager[object] = contextlib.nullcontext()
    else:
        print("BLAS threads: 1")
        limit = threadpool_limits(1)
    with limit:
        _run(args)


def _run(args: argparse.Namespace) -> None:
    t = time.perf_counter()
    model = build_telescope(mesh_size=args.mesh_size * 1e-3)
    se = Superelement.from_telescope(model)
    print(
        f"telescope: {model.ndof} DOF at {args.mesh_size:g} mm, {se.n_modes} modes, "
        f"built and reduced in {time.perf_counter() - t:.1f} s"
    )
    settings = JitterSettings(fsm_bandwidth_hz=None)
    cubic = note_design("cubic").isolator(0.05)
    full = analysis_from_telescope(model.design, se, {"d": cubic}, settings)
    nominal = replace(full, models={"d": full.models["d"]})
    sections = tomllib.loads((EXAMPLE / "budget.toml").read_text())
    inputs = read_budget_inputs(sections, EXAMPLE, settings)
    cfg = BudgetSettings(
        inputs.settings.requirement_arcsec, inputs.settings.integration_time_s, args.speeds
    )
    sources, bus = inputs.sources, inputs.bus
    # perturbed cubic isolators: 5 % per strut on the impedance, 0.5 mm on each joint
    rng = np.random.default_rng(0)
    h = cubic.hexapod
    analyses = []
    m = nominal.models["d"]
    for _ in range(args.designs):
        hexapod = Hexapod.from_joints(
            h.payload_joints + rng.normal(0, 5e-4, (6, 3)),
            h.base_joints + rng.normal(0, 5e-4, (6, 3)),
            h.height,
        )
        iso = Isolator(hexapod, scaled_struts(cubic.struts, 1 + rng.normal(0, 0.05, 6)), "d")
        a = jitter_analysis(
            se,
            m.output_matrix,
            nominal.sensitivity,
            nominal.efl,
            {"d": iso},
            settings,
            damping=m.damping,
            sensitivity_columns=nominal.sensitivity_columns,
        )
        analyses.append(replace(a, models={"d": a.models["d"]}, fsm=None))

    kernel = BudgetKernel()
    ref = [jitter_budget(a, sources, bus, cfg, method="reference") for a in analyses]
    mine = [jitter_budget(a, sources, bus, cfg, kernel=kernel) for a in analyses]
    diff = max(_difference(x, y) for x, y in zip(mine, ref, strict=True))
    sweep = mine[0].sources["d"]["wheels"].sweep
    lines = int(np.count_nonzero(sweep.line_rms_arcsec > 0)) if sweep is not None else 0
    print(
        f"sources: {', '.join(s.name for s in sources)}; {mine[0].frequencies('d').size} grid "
        f"frequencies, {lines} tonal lines ({args.speeds} speeds, exact worst case); "
        f"{args.designs} perturbed cubic designs"
    )

    def best(fn: Any) -> float:
        out = np.inf
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            for a in analyses:
                fn(a)
            out = min(out, (time.perf_counter() - t0) / len(analyses))
        return out

    t_ref = best(lambda a: jitter_budget(a, sources, bus, cfg, method="reference"))
    t_ker = best(lambda a: jitter_budget(a, sources, bus, cfg, kernel=kernel))
    print(f"reference path (general solve):   {t_ref * 1e3:8.2f} ms per budget")
    print(f"kernel (condensed, kept):         {t_ker * 1e3:8.2f} ms per budget")
    print(f"largest relative difference of the budgets: {diff:.2e}")

    # the frequencies one kernel budget solves (every call of the condensed solve)
    counted: list[int] = []
    original = CondensedPayload.base_motion

    def counting(self: CondensedPayload, model: Any, f: Any) -> Any:
        counted.append(int(np.size(f)))
        return original(self, model, f)

    CondensedPayload.base_motion = counting  # type: ignore[method-assign]
    try:
        jitter_budget(analyses[0], sources, bus, cfg, kernel=kernel)
    finally:
        CondensedPayload.base_motion = original  # type: ignore[method-assign]
    n_f = sum(counted)
    flops = n_f * FLOPS_PER_FREQUENCY
    dense = dense_cholesky_rate()
    print(
        f"one kernel budget: {len(counted)} condensed solves at {n_f} frequencies, "
        f"~{flops / 1e6:.1f} Mflop ({FLOPS_PER_FREQUENCY:.0f} per frequency): "
        f"{flops / t_ker / 1e9:.2f} GF/s against the dense Cholesky's {dense:.2f} GF/s "
        f"({flops / t_ker / 1e9 / dense:.3f} of it)"
    )

    # two processes, each with its own kernel, the designs split between them
    _WORK.update(analyses=analyses, sources=sources, bus=bus, cfg=cfg)
    rounds = max(1, args.repeat)
    work = [list(range(len(analyses))) * rounds] * 2
    with ProcessPoolExecutor(2, mp_context=get_context("fork")) as pool:
        list(pool.map(_budgets, [[0], [0]]))  # each worker's kernel and imports warm
        t0 = time.perf_counter()
        list(pool.map(_budgets, work))
        wall = time.perf_counter() - t0
    rate2 = 2 * len(work[0]) / wall
    print(f"kernel on 2 processes: {rate2:.1f} budgets/s")
    print(f"budgets/s {rate2:.1f} ({t_ref / t_ker:.1f}x today's) at {lines} lines")


if __name__ == "__main__":
    main()
