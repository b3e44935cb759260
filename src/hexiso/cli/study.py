"""``hexiso study [FILE]``: the whole design study of the note, written as a report."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any


def register(sub: Any) -> None:
    """Add the ``study`` subcommand."""
    p = sub.add_parser(
        "study",
        help="the end-to-end design study of the note, written as a report",
        description=(
            "Run the whole study: the telescope FE model, the cubic hexapod of note Table 4 "
            "against Table 5, the note's two optimisations against Tables 1 and 2 with their "
            "design maps, the transmissibility of the adopted and cubic designs, the line of "
            "sight, and a summary. Writes report.md, a self-contained report.html, figures "
            "(PNG, SVG), tables (CSV), results.json and the designs (TOML) into DIR. Without "
            "FILE: the note's settings (Table 4 with the reference payload, the built-in "
            "telescope). A FILE's [hexapod], [struts], [payload] replace the baseline design "
            "and payload; [study] and [telescope] set the study and the telescope."
        ),
    )
    p.add_argument("file", nargs="?", default=None, metavar="FILE", help="TOML design file")
    p.add_argument(
        "--out", default="hexiso-study", metavar="DIR", help="report folder (hexiso-study)"
    )
    p.add_argument(
        "--mesh-size",
        type=float,
        default=None,
        metavar="S",
        help="telescope element size, mm (default: the telescope's; 100 with --quick)",
    )
    p.add_argument(
        "--quick", action="store_true", help="coarse mesh, fewer frequencies (CI settings)"
    )
    p.add_argument("--force", action="store_true", help="replace an existing DIR")
    p.add_argument("--json", action="store_true", help="print results.json on stdout (no progress)")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso study``."""
    from hexiso.cli.textout import to_json
    from hexiso.io.study import load_inputs
    from hexiso.report import check_output_dir, present_study, write_report
    from hexiso.study import run_study

    t_start = time.perf_counter()
    # Everything that can be wrong with the input is found before any work starts.
    inputs = load_inputs(args.file, quick=args.quick, mesh_size_mm=args.mesh_size)
    out = check_output_dir(args.out, force=args.force)

    def progress(step: str, message: str) -> None:
        print(f"  [{time.perf_counter() - t_start:6.1f} s] {step}: {message}", file=sys.stderr)

    study = run_study(inputs, progress=None if args.json else progress)
    if not args.json:
        progress("report", f"writing {out}")
    t_write = time.perf_counter()
    report = present_study(study)
    write_report(report, out, force=args.force)
    t_write = time.perf_counter() - t_write
    failed = report.failed_checks()
    if args.json:
        print(to_json({**report.as_dict(), "report": str(out)}))
        return 0
    print(f"hexiso study: report in {out}/ ({time.perf_counter() - t_start:.1f} s)")
    print(f"  open {out / 'report.html'} (self-contained) or read {out / 'report.md'}")
    for step in report.steps:
        rec = step.record
        status = "skipped" if step.presentation.status == "skipped" else f"{rec.seconds:6.1f} s"
        print(f"  {rec.step.name:18s} {status}")
    print(f"  {'report':18s} {t_write:6.1f} s")
    if failed:
        print(f"  {len(failed)} check(s) not met (stated in the report):")
        for name, c in failed:
            print(f"    {name}: {c.name} ({c.detail})")
    else:
        print(f"  all {len(report.checks())} checks met")
    return 0
