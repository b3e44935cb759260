"""``hexiso study [FILE]``: the whole design study of the note, written as a report."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import TYPE_CHECKING

from hexiso.cli import args as cmd

if TYPE_CHECKING:
    from hexiso.report.figcache import FigureCache
    from hexiso.report.results import StudyReport

_HELP = "the end-to-end design study of the note, written as a report"
_DESCRIPTION = """
Run the whole study: the telescope FE model, the cubic hexapod of note Table 4 against Table
5, the note's two optimisations against Tables 1 and 2 with their design maps, the
transmissibility, the line of sight, the jitter budget, and a summary. Writes report.md, a
self-contained report.html, figures (PNG, SVG), tables (CSV), results.json and the designs
(TOML) into DIR. Without FILE: the note's settings (Table 4 with the reference payload, the
built-in telescope); the adopted design (the note-di optimum for the carried payload) is
evaluated, note Table 4 beside it. A FILE's own [hexapod] and [struts] are your design: the
study is about it (first in every table, its struts as given, the verdict's), the note-di
optimum and note Table 4 beside it as references; [payload] sets the payload, [study] and
[telescope] the study and the telescope.
"""


def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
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
    from hexiso.infra.fork import Forked
    from hexiso.infra.output import lock_output_dir
    from hexiso.report import present_study, write_report
    from hexiso.report.ahead import figures_ahead
    from hexiso.report.render import study_figure_cache
    from hexiso.study import default_steps, run_study
    from hexiso.study.inputs import load_inputs
    from hexiso.study.warmup import warm_up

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
        # modes, run on the other core (niced) while the telescope is built
        with Forked(close=(lock.fd,), nice=19) as ahead:
            warm_up(ahead, inputs, default_steps(), then=figures_ahead)
            progress = None if args.json else printer.step
            study = run_study(inputs, progress=progress)
        # (leaving the block kills the work ahead: of no use now, and niced it would hold
        # up a figure it has started; its lock goes with it and the figure is drawn below)
        printer.step("report", f"writing {out}")
        t_write = time.perf_counter()
        report = present_study(study)
        store = study_figure_cache(inputs)
        ready = _figures_ready(report, store)
        # the figures not drawn yet: this process and a forked one, each by the first
        write_report(report, out, force=args.force, lock=lock, cache=store)
        t_write = time.perf_counter() - t_write
    if args.json:
        print(to_json({**report.as_dict(), "report": str(out)}))
        return 0
    _print_summary(report, out, printer.elapsed(), t_write)
    if ready is not None:
        total = sum(len(s.presentation.figures) for s in report.steps)
        print(
            f"  figures: {ready} of {total} in the model cache when the steps ended (drawn "
            "while the study ran, or by an earlier run)"
        )
    return 0


def _figures_ready(report: StudyReport, store: FigureCache | None) -> int | None:
    """How many of the report's figures the model cache holds now (None: no cache)."""
    if store is None:
        return None
    figures = [f for s in report.steps for f in s.presentation.figures]
    return sum(1 for f in figures if (key := store.key(f)) is not None and store.has(key))


def _print_isolators(report: StudyReport) -> None:
    """The evaluated isolators, one line each, the one the verdict is about first."""
    from hexiso.services.isolators import parameters_text
    from hexiso.study.steps.jitter import JitterResult

    try:
        jitter = report.study.result("jitter")
    except KeyError:
        return
    if not isinstance(jitter, JitterResult) or not jitter.configurations:
        return
    print("  isolators evaluated (the first is the one the verdict is about):")
    for iso in jitter.configurations.values():
        print(f"    {parameters_text(iso)}")


def _print_summary(report: StudyReport, out: Path, seconds: float, seconds_write: float) -> None:
    """The terminal summary: where the report is, each step's time, the checks not met."""
    # The report's header states the steps' time (study.seconds): the same clock here,
    # then the report writing (with the figures not drawn yet) and the whole run.
    steps = report.study.seconds
    print(
        f"hexiso study: report in {out}/ (steps {steps:.1f} s, report "
        f"{seconds_write:.1f} s, whole run {seconds:.1f} s)"
    )
    print(f"  open {out / 'report.html'} (self-contained) or read {out / 'report.md'}")
    _print_isolators(report)
    for step in report.steps:
        rec = step.record
        status = "skipped" if step.presentation.status == "skipped" else f"{rec.seconds:6.1f} s"
        print(f"  {rec.step.name:18s} {status}")
    print(f"  {'report':18s} {seconds_write:6.1f} s")
    failed = report.failed_checks()
    if failed:
        print(f"  {len(failed)} check(s) not met (stated in the report):")
        for name, c in failed:
            print(f"    {name}: {c.name} ({c.detail})")
    else:
        print(f"  all {len(report.checks())} checks met")
