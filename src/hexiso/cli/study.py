"""``hexiso study [FILE]``: the whole design study of the note, written as a report."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from hexiso.cli import args as cmd

_HELP = "the end-to-end design study of the note, written as a report"
_DESCRIPTION = """
Run the whole study: the telescope FE model, the cubic hexapod of note Table 4 against Table
5, the note's two optimisations against Tables 1 and 2 with their design maps, the
transmissibility of the adopted and cubic designs, the line of sight, and a summary. Writes
report.md, a self-contained report.html, figures (PNG, SVG), tables (CSV), results.json and
the designs (TOML) into DIR. Without FILE: the note's settings (Table 4 with the reference
payload, the built-in telescope). A FILE's [hexapod], [struts], [payload] replace the
baseline design and payload; [study] and [telescope] set the study and the telescope.
"""


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``study`` subcommand."""
    p = cmd.add_command(sub, "study", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(p, optional=True)
    cmd.add_output(p, default="hexiso-study", metavar="DIR", help="report folder (hexiso-study)")
    cmd.add_mesh_size(
        p,
        metavar="S",
        help="telescope element size, mm (default: the telescope's; 150 with --quick; at most "
        "1000, and refused when the model's memory estimate exceeds 16 GiB)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="a smoke run that checks that every step runs, in seconds: 150 mm telescope "
        "mesh (about 2,400 elements instead of 8,000), 300 frequencies instead of 1000, 41x41 "
        "design maps instead of 101x101, 6 telescope modes tabulated, two local searches per "
        "optimisation instead of six; its numbers are coarse (the report says so)",
    )
    cmd.add_force(p, help="replace an existing DIR")
    cmd.add_no_cache(p)
    cmd.add_json(p, help="print results.json on stdout (no progress)")
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso study``."""
    from hexiso.cli.progress import StageProgress
    from hexiso.cli.textout import to_json
    from hexiso.infra.output import lock_output_dir
    from hexiso.io.study import load_inputs
    from hexiso.report import present_study, write_report
    from hexiso.report.early import EarlyFigures
    from hexiso.study import run_study
    from hexiso.study.warmup import Warmup

    # stage lines on stderr, and a bar per counted stage when stderr is a terminal
    printer = StageProgress(quiet=args.json)
    # Everything that can be wrong with the input is found before any work starts; the
    # folder stays locked from its check until the report is in place.
    inputs = load_inputs(
        args.file, quick=args.quick, mesh_size_mm=args.mesh_size, cache=cmd.model_cache(args)
    )
    with printer, lock_output_dir(args.out, option="--out", force=args.force) as lock:
        out = lock.target
        # the design searches, then the figures of the steps that need no telescope
        # modes, run on the other core while the telescope is built, and each step's
        # figures are rendered into the model cache while the next runs
        with (
            EarlyFigures(inputs, close_in_children=(lock.fd,)) as early,
            Warmup(inputs, close_in_children=(lock.fd,), then=early.ahead) as warmup,
        ):
            progress = None if args.json else printer.step
            study = run_study(
                inputs,
                progress=progress,
                on_record=early.step_done,
                warmup=warmup,
                on_share=early.shared,
            )
            if early.pending or warmup.pid is not None:
                printer.step("report", "finishing the figures drawn during the study")
            t0 = time.perf_counter()
            early.wait()
            warmup.finish()
            t_figures = time.perf_counter() - t0 if early.active else None
        printer.step("report", f"writing {out}")
        t_write = time.perf_counter()
        report = present_study(study)
        write_report(report, out, force=args.force, lock=lock, cache=early.store)
        t_write = time.perf_counter() - t_write
    if args.json:
        print(to_json({**report.as_dict(), "report": str(out)}))
        return 0
    _print_summary(report, out, printer.elapsed(), t_write, t_figures)
    _print_figures(inputs.model_cache)
    return 0


def _print_figures(cache: Any) -> None:
    """How many figures the report took from the model cache (drawn there while the study
    ran, or by an earlier run) and how many it drew itself (with a cache)."""
    from hexiso.report.figcache import FIGURE_KIND

    if not cache.enabled:
        return
    prefix = f"{FIGURE_KIND}/"
    hits = sum(1 for n in cache.hits if n.startswith(prefix))
    drawn = sum(1 for n in cache.misses + cache.rejected if n.startswith(prefix))
    if hits or drawn:
        print(
            f"  figures: {hits} taken from the model cache (drawn while the study ran, or "
            f"by an earlier run), {drawn} drawn at the end"
        )


def _print_summary(
    report: Any, out: Path, seconds: float, seconds_write: float, seconds_figures: float | None
) -> None:
    """The terminal summary: where the report is, each step's time, the checks not met.

    ``seconds_figures`` is the wait for the figures drawn during the study after its last
    step (None: none were drawn during it, the report draws them all).
    """
    # The report's header states the steps' time (study.seconds): the same clock here,
    # then the figures finished after the steps, the report writing and the whole run.
    steps = report.study.seconds
    figures = "" if seconds_figures is None else f"figures {seconds_figures:.1f} s, "
    print(
        f"hexiso study: report in {out}/ (steps {steps:.1f} s, {figures}report "
        f"{seconds_write:.1f} s, whole run {seconds:.1f} s)"
    )
    print(f"  open {out / 'report.html'} (self-contained) or read {out / 'report.md'}")
    for step in report.steps:
        rec = step.record
        status = "skipped" if step.presentation.status == "skipped" else f"{rec.seconds:6.1f} s"
        print(f"  {rec.step.name:18s} {status}")
    if seconds_figures is not None:
        print(f"  {'last figures':18s} {seconds_figures:6.1f} s")
    print(f"  {'report':18s} {seconds_write:6.1f} s")
    failed = report.failed_checks()
    if failed:
        print(f"  {len(failed)} check(s) not met (stated in the report):")
        for name, c in failed:
            print(f"    {name}: {c.name} ({c.detail})")
    else:
        print(f"  all {len(report.checks())} checks met")
