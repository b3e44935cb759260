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
    from hexiso.structure.effective_mass import FixedInterfaceModes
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
failure, and the count of the others. Both print the free-free modes and the
fixed-interface modes (interface clamped) with their modal effective masses, and take
--json. See docs/superelement.md.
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
    } | ({"cutoff_hz": model.cutoff_hz} if model.cutoff_hz > 0 else {})


def _print_report(
    model: ReducedModel, report: CheckReport, modes: FixedInterfaceModes | None
) -> None:
    s = _summary(model)
    print(f"superelement: {s['source'] or '(no source given)'}")
    print(
        f"  {s['coordinates']} coordinates: the 6 DOF of the interface point "
        f"({', '.join(f'{x:g}' for x in s['interface_point_m'])}) m in {{P}}, then "
        f"{s['coordinates'] - 6} more; optics: {', '.join(s['optics'])}"
    )
    if "cutoff_hz" in s:
        print(f"  modal cut-off {s['cutoff_hz']:g} Hz: valid below it (jitter to half of it)")
    print("checks:")
    for c in report.checks:
        print(f"  {_MARK[c.status]}  {c.message()}")
    _print_free_modes(report)
    if modes is not None:
        _print_modes(modes)


def _print_free_modes(report: CheckReport) -> None:
    """The free-free modes: the rigid-body ones as one bound, then the elastic ones."""
    try:
        check = report["rigid_body_modes"]
    except KeyError:
        return
    if not check.details:
        return
    from hexiso.structure.model_checks import free_modes_text

    f = np.asarray(check.details["free_frequencies_hz"])
    count = int(check.value or 0)
    print(f"free-free modes (interface free): {free_modes_text(f, count, shown=12)}")


def _print_modes(modes: FixedInterfaceModes) -> None:
    """The fixed-interface modes, each with its effective masses and their shares."""
    from hexiso.structure.effective_mass import DIRECTIONS

    n = modes.frequencies_hz.size
    print(
        f"fixed-interface modes (interface clamped): {n}; modal effective mass per "
        "direction, kg (x, y, z) and kg m^2 about the interface point (rx, ry, rz), "
        "then % of the rigid-body mass (cumulative %)"
    )
    if not n:
        return
    print("  mode     f (Hz)" + "".join(f"{d:>16}" for d in DIRECTIONS))
    # round-off (below 1e-9 of the rigid-body mass) shown as 0
    pct = np.where(modes.percent < 1e-7, 0.0, modes.percent)
    cum = np.where(modes.cumulative_percent < 1e-7, 0.0, modes.cumulative_percent)
    em = np.where(pct > 0, modes.effective_mass, 0.0)
    for j in range(n):
        masses = "".join(f"{x:>16.4g}" for x in em[j])
        shares = "".join(
            f"{f'{p:.3g} % ({c:.3g})':>16}" for p, c in zip(pct[j], cum[j], strict=True)
        )
        print(f"  {j + 1:4d} {modes.frequencies_hz[j]:10.4g}{masses}")
        print(f"  {'':15}{shares}")
    rigid = "".join(f"{x:>16.4g}" for x in modes.rigid_body_mass)
    print(f"  {'rigid body':15}{rigid}")


def _modes_json(
    model: ReducedModel, report: CheckReport, modes: FixedInterfaceModes | None
) -> dict[str, Any]:
    """``free_free_modes`` (the rigid-body modes as a count and a bound, the elastic
    frequencies) and ``fixed_interface_modes``, each left out when not computed."""
    out: dict[str, Any] = {}
    check = next((c for c in report.checks if c.key == "rigid_body_modes"), None)
    if check is not None and check.details:
        f = np.asarray(check.details["free_frequencies_hz"])
        count = int(check.value or 0)
        out["free_free_modes"] = {
            "rigid_body_modes": count,
            "elastic_hz": f[count:].tolist(),
        } | ({"rigid_body_bound_hz": float(np.max(np.abs(f[:count])))} if count else {})
    if modes is not None:
        doc = modes.as_dict() | {"reference_point_m": model.interface_point.tolist()}
        out["fixed_interface_modes"] = doc
    return out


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
    from hexiso.io.layout_checks import convert_layout
    from hexiso.io.nastran import read_layout
    from hexiso.io.superelement import write_superelement_file

    out = check_output_file(
        args.out, option="--out", force=getattr(args, "force", False), suffixes=(".h5", ".hdf5")
    )
    conversion = convert_layout(read_layout(args.layout))
    model, report, modes = conversion.model, conversion.report, conversion.modes
    written = None
    if report.passed:
        written = str(write_superelement_file(out, model))
    if args.json:
        doc = {**_summary(model), **report.as_dict(), **_modes_json(model, report, modes)}
        print(to_json({**doc, "written": written}))
    else:
        _print_report(model, report, modes)
        if written:
            print(f"wrote {written}")
    return 0 if report.passed else _fail(report)


def run_check(args: argparse.Namespace) -> int:
    """``hexiso superelement check FILE.h5``."""
    from hexiso.io.superelement import read_reduced_model
    from hexiso.structure.effective_mass import fixed_interface_modes
    from hexiso.structure.model_checks import check_reduced_model

    model = read_reduced_model(Path(args.file))
    report = check_reduced_model(model)
    modes = None
    if report["mass_positive_definite"].status == "pass":
        modes = fixed_interface_modes(model)
    if args.json:
        print(to_json({**_summary(model), **report.as_dict(), **_modes_json(model, report, modes)}))
    else:
        _print_report(model, report, modes)
    return 0 if report.passed else _fail(report)
