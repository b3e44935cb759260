"""Benchmark: the study report's figures rendered serially and shared with forked processes.

Runs the quick study (the default study with ``--full``) once, then, best of ``--repeat``
runs each, renders every figure of a freshly presented study as PNG and SVG
(:func:`hexiso.report.render.render_figures`) with one process and with ``--jobs``, and
writes the whole report (:func:`hexiso.report.write_report`) both ways. Prints the wall
seconds, their ratio, the CPU seconds of this process and of its forked children, the
load average (other jobs on the machine take CPUs from both runs) and whether the files
are the same.

    python benchmarks/report.py [--full] [--jobs N] [--repeat R]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

from hexiso.report import present_study, write_report
from hexiso.report.render import render_figures, render_processes
from hexiso.study import run_study
from hexiso.study.inputs import load_inputs


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def _figures(study: object) -> list:
    report = present_study(study)  # type: ignore[arg-type]
    return [f for s in report.steps for f in s.presentation.figures]


def _clock() -> tuple[float, float, float]:
    """Wall seconds, CPU seconds of this process and of its reaped children."""
    t = os.times()
    return time.perf_counter(), t.user + t.system, t.children_user + t.children_system


def _time_figures(study: object, jobs: int, tmp: Path, tag: str) -> tuple[list[float], dict]:
    figures = _figures(study)
    root = tmp / tag
    t = _clock()
    render_figures(figures, root, jobs=jobs)
    return [b - a for a, b in zip(t, _clock(), strict=True)], _files(root)


def _time_report(study: object, jobs: int, tmp: Path, tag: str) -> tuple[list[float], dict]:
    report = present_study(study)  # type: ignore[arg-type]
    t = _clock()
    out = write_report(report, tmp / tag, jobs=jobs)
    seconds = [b - a for a, b in zip(t, _clock(), strict=True)]
    files = {k: v for k, v in _files(out).items() if k != "results.json"}
    return seconds, files


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="the default study, not --quick")
    ap.add_argument("--jobs", type=int, default=None, help="processes (default: automatic)")
    ap.add_argument("--repeat", type=int, default=3, help="runs of each, best kept (3)")
    args = ap.parse_args()

    t = time.perf_counter()
    study = run_study(load_inputs(None, quick=not args.full))
    figures = _figures(study)
    jobs = args.jobs or render_processes(None, len(figures))
    print(
        f"{'default' if args.full else 'quick'} study in {time.perf_counter() - t:.1f} s: "
        f"{len(figures)} figures; CPUs usable {len(os.sched_getaffinity(0))}; jobs {jobs}"
    )
    print(f"  load average before: {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        for what, run in (("figures", _time_figures), ("whole report", _time_report)):
            best = {1: [float("inf")] * 3, jobs: [float("inf")] * 3}
            files: dict[int, dict] = {}
            for r in range(args.repeat):
                for j in (1, jobs):
                    seconds, files[j] = run(study, j, tmp, f"{what[0]}-{j}-{r}")
                    best[j] = min(best[j], seconds)  # the fastest run, with its CPU s
            same_png = {k: v for k, v in files[1].items() if k.endswith(".png")} == {
                k: v for k, v in files[jobs].items() if k.endswith(".png")
            }
            same_all = files[1] == files[jobs]
            (w1, c1, _), (wj, cj, kj) = best[1], best[jobs]
            print(
                f"{what:13s} serial {w1:6.2f} s, {jobs} processes {wj:6.2f} s, "
                f"ratio {w1 / wj:.2f}x (best of {args.repeat}; CPU s: serial {c1:.2f}, "
                f"parallel {cj:.2f} + children {kj:.2f}); "
                f"PNG identical {same_png}, all files identical {same_all}"
            )
    print(f"  load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
