"""``hexiso superelement``: import a reduced model from Nastran, check a superelement file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hexiso.cli import args as cmd
from hexiso.cli.textout import to_json

if TYPE_CHECKING:
    from hexiso.structure.model_checks import CheckReport
    from hexiso.structure.reduced import ReducedModel

__all__ = ["register", "run_check", "run_convert"]

_HELP = "import a reduced model (Nastran OP4) as a superelement file, and check one"
_DESCRIPTION = """
'convert LAYOUT.toml --out FILE.h5' reads the OP4 file and the matrices a layout file names
(stiffness, mass, the optics' rigid-body motions, the optical sensitivity), converts them to
SI, checks them and writes the superelement file (HDF5). 'check FILE.h5' runs the same
checks on a superelement file. Each check names the matrix and its worst value; a failed
check exits with status 2 (and convert writes nothing) with one error line: the first
failure, and the count of the others. Both take --json. See docs/superelement.md.
"""

_MARK = {"pass": "ok  ", "fail": "FAIL", "warn": "warn", "skip": "skip", "info": "info"}


def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
    """Add the ``superelement`` subcommand and its ``convert`` and ``check`` actions."""
    p = cmd.add_command(sub, "superelement", _no_action, help=_HELP, description=_DESCRIPTION)
    actions = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    conv = actions.add_parser(
        "convert",
        help="OP4 file and layout to a checked superelement file",
        description="Read the layout file and its OP4 file, convert to SI, check, write FILE.h5.",
    )
    conv.set_defaults(handler=run_convert)
    conv.add_argument("layout", metavar="LAYOUT.toml", help="the layout file ([superelement])")
    cmd.add_output(
        conv, metavar="FILE.h5", help="the superelement file to write (.h5 or .hdf5)", required=True
    )
    cmd.add_force(conv, help="replace an existing FILE.h5")
    cmd.add_json(conv, help="print the checks as one JSON object")
    chk = actions.add_parser(
        "check",
        help="check a superelement file",
        description="Run the import checks on a superelement file (HDF5).",
    )
    chk.set_defaults(handler=run_check)
    chk.add_argument("file", metavar="FILE.h5", help="a superelement file")
    cmd.add_json(chk, help="print the checks as one JSON object")
    return p


def _no_action(args: argparse.Namespace) -> int:  # pragma: no cover - argparse requires one
    return 2


def _summary(model: ReducedModel) -> dict[str, Any]:
    return {
        "source": model.source,
        "form": model.form,
        "coordinates": model.size,
        "optics": list(model.optics),
        "source_units": model.source_units,
        "stored_units": "SI (m, kg, s, rad)",
        "interface_point_m": model.interface_point.tolist(),
    }


def _print_report(model: ReducedModel, report: CheckReport) -> None:
    s = _summary(model)
    print(f"superelement: {s['source'] or '(no source given)'}")
    print(
        f"  {s['coordinates']} coordinates: the 6 DOF of the interface point "
        f"({', '.join(f'{x:g}' for x in s['interface_point_m'])}) m in {{P}}, then "
        f"{s['coordinates'] - 6} more; optics: {', '.join(s['optics'])}"
    )
    print("checks:")
    for c in report.checks:
        print(f"  {_MARK[c.status]}  {c.message()}")
    try:
        rigid = report["rigid_body_modes"].details
    except KeyError:
        rigid = {}
    if rigid:
        f = np.asarray(rigid["free_frequencies_hz"])
        shown = " ".join(f"{x:.4g}" for x in f[:12])
        print(
            f"free-free frequencies (interface free), Hz: {shown}" + (" ..." if f.size > 12 else "")
        )


def _fail(report: CheckReport) -> int:
    """One error line: the first failed check in full, then the count and names of the
    others (the report above, or the JSON, gives each of them in full)."""
    first, *more = report.failures
    tail = ""
    if more:
        names = ", ".join(f"{c.matrix} {c.key}" for c in more)
        tail = f"; {len(more)} more failed check{'s' if len(more) > 1 else ''}: {names}"
    print(f"hexiso superelement: error: {first.message()}{tail}", file=sys.stderr)
    return 2


def run_convert(args: argparse.Namespace) -> int:
    """``hexiso superelement convert LAYOUT --out FILE.h5``."""
    from hexiso.infra.output import check_output_file
    from hexiso.io.nastran import model_from_layout, read_layout
    from hexiso.io.superelement import write_superelement_file
    from hexiso.structure.model_checks import check_reduced_model

    out = check_output_file(
        args.out, option="--out", force=getattr(args, "force", False), suffixes=(".h5", ".hdf5")
    )
    model = model_from_layout(read_layout(args.layout))
    report = check_reduced_model(model)
    written = None
    if report.passed:
        written = str(write_superelement_file(out, model))
    if args.json:
        print(to_json({**_summary(model), **report.as_dict(), "written": written}))
    else:
        _print_report(model, report)
        if written:
            print(f"wrote {written}")
    return 0 if report.passed else _fail(report)


def run_check(args: argparse.Namespace) -> int:
    """``hexiso superelement check FILE.h5``."""
    from hexiso.io.superelement import read_reduced_model
    from hexiso.structure.model_checks import check_reduced_model

    model = read_reduced_model(Path(args.file))
    report = check_reduced_model(model)
    if args.json:
        print(to_json({**_summary(model), **report.as_dict()}))
    else:
        _print_report(model, report)
    return 0 if report.passed else _fail(report)
