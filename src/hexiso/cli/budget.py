"""``hexiso budget``: the jitter budget of a design file's disturbance sources."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexiso.cli import args as cmd
from hexiso.cli.jitter import add_analysis_options, analysis_inputs, jitter_analysis_of
from hexiso.errors import InputError

if TYPE_CHECKING:
    from hexiso.optics.budget import BudgetInputs, JitterBudget

__all__ = ["register", "run"]

#: The files ``--out DIR`` receives.
_OUT_FILES = ("budget.json", "budget_psd.png", "budget_waterfall.png", "budget_speed.png")

_HELP = "jitter budget: disturbance sources through the bus to the line of sight"
_DESCRIPTION = """
The sources of FILE's [disturbance] (reaction wheels, cryocoolers, measured spectra) and
[psd] (or, without [disturbance], four Ithaco E-wheels in a pyramid) act on the rigid bus
of [bus] (or a stated default), which reacts; the isolator carries the telescope (built-in,
or --superelement). For each configuration (no isolator, the optimal and the cubic
isolator, the optimal one with an FSM): RMS line of sight per source and in total
(root-sum-square), the wheels' worst speed, drift and jitter at [budget]
integration_time_s, the share of each coupled mode, against [jitter] requirement_arcsec.
Arcsec in object space, SI otherwise.
"""


def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
    """Add the ``budget`` subcommand."""
    p = cmd.add_command(sub, "budget", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(
        p, help="TOML file with [disturbance], [bus], [budget] (and [telescope], [jitter])"
    )
    add_analysis_options(p)
    cmd.add_json(p, help="print one JSON object: per configuration rms_arcsec, margin, meets")
    cmd.add_output(p, metavar="DIR", help="write budget.json and the budget's figures to DIR")
    cmd.add_force(p, help="replace the files of --out")
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso budget``."""
    from hexiso.cli.progress import StageProgress
    from hexiso.cli.textout import to_json
    from hexiso.infra.output import check_output_files
    from hexiso.services.budget import budget_summary, run_budget

    if not args.file:
        raise InputError("FILE", None, "a design file with the disturbance sources")
    progress = StageProgress(quiet=bool(args.json))
    if args.out:
        check_output_files(args.out, _OUT_FILES, option="--out", force=args.force)
    analysed = analysis_inputs(args)
    inputs = analysed.doc.budget_inputs(analysed.settings, analysed.psd)
    with progress:
        analysis, _ = jitter_analysis_of(analysed, args, progress)
        progress("jitter budget")
        budget = run_budget(analysis, inputs, progress=progress)
    result = {**budget_summary(budget, inputs), "seconds": progress.elapsed()}
    if args.out:
        _write(Path(args.out), budget, result)
    if args.json:
        print(to_json(result))
        return 0
    print(_text(budget, inputs))
    return 0


def _write(out: Path, budget: Any, result: dict[str, Any]) -> None:
    """budget.json (with the curves) and the figures in ``out``."""
    from hexiso.cli.textout import to_json
    from hexiso.infra.output import write_figure_atomic, write_text_atomic
    from hexiso.optics.budget_plots import (
        plot_budget_psd,
        plot_rms_against_speed,
        plot_waterfall,
    )

    write_text_atomic(out / _OUT_FILES[0], to_json({**result, **budget.as_dict(curves=True)}))
    written = [_OUT_FILES[0]]
    write_figure_atomic(plot_budget_psd(budget), out / _OUT_FILES[1], dpi=110, fmt="png")
    written.append(_OUT_FILES[1])
    worst = budget.worst_sweep("optimal") if "optimal" in budget.sources else None
    if worst is not None and worst[1].speeds_rpm.size > 1:
        fig = plot_waterfall(budget, worst[0], "optimal")
        write_figure_atomic(fig, out / _OUT_FILES[2], dpi=110, fmt="png")
        fig = plot_rms_against_speed(budget, worst[0])
        write_figure_atomic(fig, out / _OUT_FILES[3], dpi=110, fmt="png")
        written += list(_OUT_FILES[2:])
    for name in written:
        print(f"wrote {out / name}", file=sys.stderr)


def _text(budget: JitterBudget, inputs: BudgetInputs) -> str:
    """The budget table, one line per configuration and source."""
    from hexiso.optics.budget import TOTAL_KEY, TOTAL_LABEL
    from hexiso.optics.requirement import requirement_verdict

    req = budget.settings.requirement_arcsec
    lines = [
        f"Disturbance: {inputs.scenario}.",
        f"Requirement {req:g} arcsec RMS ({req * 1e3:g} mas); drift/jitter at "
        f"{budget.settings.integration_time_s:g} s.",
        "",
        f"{'configuration':<14} {'source':<16} {'RMS spread':>11} {'RMS worst':>11} "
        f"{'worst rpm':>9}  verdict",
    ]
    for c in budget.configurations:
        s = budget.summary(c)
        for name, src in budget.sources[c].items():
            sw = src.sweep
            rpm = "" if sw is None or not sw.swept else f"{sw.worst_speed_rpm:.0f}"
            lines.append(
                f"{c:<14} {name:<16} {src.rms_arcsec:>11.3e} {src.worst_arcsec:>11.3e} {rpm:>9}"
            )
        worst = s["worst_los_arcsec"]
        lines.append(
            f"{c:<14} {TOTAL_LABEL:<16} {s['rms_arcsec'][TOTAL_KEY]:>11.3e} {worst:>11.3e} "
            f"{'':>9}  {requirement_verdict(worst, req)}"
        )
    f = budget.frequencies_hz
    for name, share in budget.left_out.items():
        if share > 0:
            lines.append(
                f"note: the band {f[0]:g}-{f[-1]:g} Hz leaves out {100 * share:.3g} % of the "
                f"variance of {name}"
            )
    return "\n".join(lines)
