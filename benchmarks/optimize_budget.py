"""The design to the requirement of the default study: its wall time against the 60 s
target, the evaluations per second, and one design's budget through the search's kept
kernel against the general budget every command computes (the baseline, same run).

The default problem (:data:`hexiso.io.requirement.DEFAULT_REQUIREMENT`: the note
telescope at the default mesh, four E-wheels on the 300 kg bus, every variable but R_P,
the lowest isolator mode at least 1 Hz), the global stage on ``--workers`` local
processes.

    python benchmarks/optimize_budget.py [--workers 2] [--repeat 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from hexiso.infra.cache import ModelCache
from hexiso.io.document import DesignDocument
from hexiso.services.requirement import requirement_setup, run_requirement
from hexiso.services.telescope import Telescope
from hexiso.uncertainty.budget_los import CONFIGURATION
from hexiso.uncertainty.executor import make_executor

TARGET_S = 60.0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2, help="local processes (2)")
    ap.add_argument("--repeat", type=int, default=3, help="budgets of each path, the best counts")
    args = ap.parse_args(argv)
    doc = DesignDocument.load(None)
    settings = doc.jitter_settings()
    inputs = doc.budget_inputs(settings)
    cache = ModelCache.default()
    telescope = Telescope.built_in(doc.telescope_design(), None, cache)
    setup = requirement_setup(doc, telescope, settings, inputs, cache)
    ev = setup.evaluator
    values = ev.problem.values(ev.problem.point(ev.problem.fixed | _mid(ev)))
    general, kept = np.inf, np.inf
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        a = ev.budget_of(values, kernel=False).worst_arcsec(CONFIGURATION)
        general = min(general, time.perf_counter() - t0)
        t0 = time.perf_counter()
        e = ev.evaluate_values(values)
        kept = min(kept, time.perf_counter() - t0)
    print(
        f"one design: general budget {general:.3f} s, the search's evaluation {kept:.3f} s "
        f"(x{general / kept:.2f}); worst case {a:.6e} vs {e.worst_los_arcsec:.6e} arcsec"
    )
    executor = make_executor(args.workers)
    t0 = time.perf_counter()
    try:
        run = run_requirement(setup, executor)
    finally:
        executor.shutdown()
    wall = time.perf_counter() - t0
    r = run.result
    verdict = "met" if wall <= TARGET_S else "MISSED"
    print(
        f"search: {r.evaluations} designs in {wall:.1f} s ({r.evaluations / wall:.2f} per s, "
        f"{args.workers} workers); target {TARGET_S:g} s: {verdict}"
    )
    print(
        f"optimum {r.best.worst_los_arcsec:.4e} arcsec ({r.status}); adopted "
        f"{run.references['optimal'].worst_los_arcsec:.4e}, cubic "
        f"{run.references['cubic'].worst_los_arcsec:.4e}; general-budget check "
        f"{run.full_check_error:.1e}"
    )
    return 0


def _mid(ev: object) -> dict[str, float]:
    """The middle of the problem's box."""
    p = ev.problem  # type: ignore[attr-defined]
    return dict(zip(p.names, (p.lower + p.upper) / 2, strict=True))


if __name__ == "__main__":
    raise SystemExit(main())
