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
    from hexiso.cli.jitter import JitterRun
    from hexiso.optics.budget import BudgetInputs, JitterBudget
    from hexiso.optics.budget_stroke import StrutStroke

__all__ = ["register", "run"]

#: The files ``--out DIR`` receives.
_OUT_FILES = ("budget.json", "budget_psd.png", "budget_waterfall.png", "budget_speed.png")

_HELP = "jitter budget: disturbance sources through the bus to the line of sight"
_DESCRIPTION = """
The sources of FILE's [disturbance] (reaction wheels, cryocoolers, measured spectra) and
[psd] (or, without [disturbance], four Ithaco E-wheels in a pyramid) act on the rigid bus
of [bus] (or a stated default), which reacts; the isolator carries the telescope (built-in,
or --superelement). The isolators: FILE's own [hexapod] and [struts] first ("your
design", its struts as given; the verdict is about it), then the references, the note-di
optimum for the telescope (--optimal replaces it) and note Table 4's cubic design
(--cubic replaces it); without [hexapod] the note-di optimum is the adopted design. For
each configuration (hard-mounted at [bus] mounting_point, else at your design's base
plane, else at note Table 4's; each isolator; the first with an FSM): RMS line of sight
per source and in total (root-sum-square), the wheels' worst speed, drift and jitter at
[budget] integration_time_s, the share of each coupled mode, against [jitter]
requirement_arcsec. Arcsec in object space, SI otherwise.
"""


def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
    """Add the ``budget`` subcommand."""
    p = cmd.add_command(sub, "budget", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(
        p, help="TOML file with [disturbance], [bus], [budget] (and [telescope], [jitter])"
    )
    add_analysis_options(p)
    p.add_argument(
        "--wfe", action="store_true",
        help="also the mirrors' dynamic wavefront error (Zernike terms) and the image quality "
        "at [optics]' wavelength and detector (the built-in telescope; docs/wavefront.md)",
    )  # fmt: skip
    cmd.add_json(p, help="print one JSON object: per configuration rms_arcsec, margin, meets")
    cmd.add_output(p, metavar="DIR", help="write budget.json and the budget's figures to DIR")
    cmd.add_force(p, help="replace the files of --out")
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso budget``."""
    from hexiso.cli.progress import StageProgress
    from hexiso.cli.textout import to_json
    from hexiso.infra.output import check_output_files
    from hexiso.services.budget import budget_summary, run_budget, run_demand, run_stroke

    if not args.file:
        raise InputError("FILE", None, "a design file with the disturbance sources")
    progress = StageProgress(quiet=bool(args.json))
    if args.out:
        check_output_files(args.out, _OUT_FILES, option="--out", force=args.force)
    analysed = analysis_inputs(args)
    inputs = analysed.doc.budget_inputs(analysed.settings, analysed.psd)
    optics = analysed.doc.optics()  # [optics] checked before any work
    with progress:
        run_ = jitter_analysis_of(analysed, args, progress)
        progress("jitter budget")
        budget = run_budget(run_.analysis, inputs, progress=progress)
        progress("strut stroke")
        stroke = run_stroke(run_.analysis, inputs, budget)
        demand = run_demand(run_.analysis, inputs, budget)
        wfe = None
        if args.wfe:
            from hexiso.services.wavefront import mirrors_of, run_wavefront

            progress("wavefront error")
            t = run_.telescope
            mirrors = mirrors_of(t.design, t.imported)
            wfe = run_wavefront(t.superelement, mirrors, run_.analysis, inputs, budget, optics)
    described = run_.configurations()
    result = {
        **budget_summary(budget, inputs, described, stroke, demand),
        "hard_mount": run_.hard_mount.as_dict(),
        "telescope": run_.telescope_dict(),
        **({"wavefront": wfe.as_dict()} if wfe is not None else {}),
        "seconds": progress.elapsed(),
    }
    if args.out:
        _write(Path(args.out), budget, result, run_)
    if args.json:
        print(to_json(result))
        return 0
    print(_text(budget, inputs, run_))
    print(_stroke_text(stroke, run_.labels()))
    if demand:
        print(_demand_text(demand, run_.labels()))
    if wfe is not None:
        print(wavefront_text(wfe, run_.labels()))
    return 0


def wavefront_text(wfe: Any, names: dict[str, str]) -> str:
    """The wavefront error and image quality table, and the first modes' content."""
    from hexiso.cli.textout import format_table
    from hexiso.services.wavefront import IMAGE_HEADER, MODE_HEADER, image_rows, mode_rows

    o = wfe.optics
    title = (
        f"Wavefront error in the pupil (reflection doubled; Z1-Z3 are the line of sight's) "
        f"and image quality at {1e9 * o.wavelength_m:g} nm, D = {wfe.diameter_m:.3g} m, "
        f"{1e6 * o.pixel_pitch_m:g} um pixels"
    )
    a = format_table(list(IMAGE_HEADER), image_rows(wfe, names), title=title)
    title = "The telescope's first modes: the pupil's Zernike content per unit modal coordinate"
    return a + "\n\n" + format_table(list(MODE_HEADER), mode_rows(wfe), title=title)


def _write(out: Path, budget: JitterBudget, result: dict[str, Any], run_: JitterRun) -> None:
    """budget.json (with the curves) and the figures in ``out``, captioned with what was
    evaluated."""
    from hexiso.cli.jitter import legend_labels
    from hexiso.cli.textout import to_json
    from hexiso.infra.output import write_figure_atomic, write_text_atomic
    from hexiso.optics.budget_plots import (
        plot_budget_psd,
        plot_rms_against_speed,
        plot_waterfall,
    )
    from hexiso.optics.plots import add_caption

    curves = budget.as_dict(curves=True)
    curves["configurations"] = result["configurations"]  # with the labels and parameters
    write_text_atomic(out / _OUT_FILES[0], to_json({**result, **curves}))
    written = [_OUT_FILES[0]]
    labels = legend_labels(run_)
    caption = run_.description_lines()
    fig = add_caption(plot_budget_psd(budget, labels=labels), caption)
    write_figure_atomic(fig, out / _OUT_FILES[1], dpi=110, fmt="png")
    written.append(_OUT_FILES[1])
    first = run_.analysis.fsm_configuration
    worst = budget.worst_sweep(first) if first in budget.sources else None
    if first is not None and worst is not None and worst[1].speeds_rpm.size > 1:
        fig = add_caption(plot_waterfall(budget, worst[0], first, labels=labels), caption)
        write_figure_atomic(fig, out / _OUT_FILES[2], dpi=110, fmt="png")
        fig = add_caption(plot_rms_against_speed(budget, worst[0], labels=labels), caption)
        write_figure_atomic(fig, out / _OUT_FILES[3], dpi=110, fmt="png")
        written += list(_OUT_FILES[2:])
    for name in written:
        print(f"wrote {out / name}", file=sys.stderr)


def _stroke_text(stroke: dict[str, StrutStroke], names: dict[str, str]) -> str:
    """The struts' stroke per isolated configuration: per strut the tonal sources at their
    worst speed (amplitudes added) and the broadband RMS, with the note's load cases."""
    from hexiso.cli.textout import format_table
    from hexiso.optics.budget_stroke import stroke_rows

    rows = [list(r) for r in stroke_rows(stroke, names)]
    return "\n" + format_table(
        ["configuration", "strut", "tonal worst (um)", "broadband RMS (um)", "note 1 mg (um)"],
        rows,
        title="Strut stroke under these sources: each tonal source at its worst speed "
        "(amplitudes added), the broadband RMS; beside, the largest of the note's load cases",
    )


def _demand_text(demand: dict[str, dict[str, StrutStroke]], names: dict[str, str]) -> str:
    """What the active struts' actuators and force sensors must do (the largest strut)."""
    from hexiso.cli.textout import format_table
    from hexiso.optics.budget_stroke import demand_rows

    return "\n" + format_table(
        ["configuration", "quantity", "tonal worst", "broadband RMS", "note 1 mg"],
        [list(r) for r in demand_rows(demand, names)],
        title="Active struts under these sources (the largest strut): the actuator's free "
        "stroke, the force it blocks, the force sensor's range",
    )


def _text(budget: JitterBudget, inputs: BudgetInputs, run_: JitterRun) -> str:
    """What was evaluated, then the budget table, one line per configuration and source."""
    from hexiso.optics.budget import TOTAL_KEY, TOTAL_LABEL
    from hexiso.optics.requirement import requirement_verdict

    req = budget.settings.requirement_arcsec
    names = run_.labels()
    width = max(len("configuration"), *(len(names.get(c, c)) for c in budget.configurations))
    lines = [
        f"Disturbance: {inputs.scenario}.",
        f"Requirement {req:g} arcsec RMS ({req * 1e3:g} mas); drift/jitter at "
        f"{budget.settings.integration_time_s:g} s.",
        *run_.description_lines(),
        "",
        f"{'configuration':<{width}} {'source':<16} {'RMS spread':>11} {'RMS worst':>11} "
        f"{'worst rpm':>9}  verdict",
    ]
    for c in budget.configurations:
        s = budget.summary(c)
        name_c = names.get(c, c)
        for name, src in budget.sources[c].items():
            sw = src.sweep
            rpm = "" if sw is None or not sw.swept else f"{sw.worst_speed_rpm:.0f}"
            if sw is not None and sw.exact is not None and sw.exact.wheel_speeds_rpm:
                rpm = "each own"  # the wheels at independent speeds: in the JSON
            lines.append(
                f"{name_c:<{width}} {name:<16} {src.rms_arcsec:>11.3e} "
                f"{src.worst_arcsec:>11.3e} {rpm:>9}"
            )
        worst = s["worst_los_arcsec"]
        lines.append(
            f"{name_c:<{width}} {TOTAL_LABEL:<16} {s['rms_arcsec'][TOTAL_KEY]:>11.3e} "
            f"{worst:>11.3e} {'':>9}  {requirement_verdict(worst, req)}"
        )
    first = next(iter(run_.isolators.values()))
    worst = budget.worst_arcsec(first.key)
    lines += [
        "",
        f"Verdict ({first.label}): worst {worst:.3e} arcsec against {req:g} arcsec: "
        f"{requirement_verdict(worst, req)}.",
    ]
    f = budget.frequencies_hz
    for name, share in budget.left_out.items():
        if share > 0:
            lines.append(
                f"note: the band {f[0]:g}-{f[-1]:g} Hz leaves out {100 * share:.3g} % of the "
                f"variance of {name}"
            )
    lines += [cutoff_note(budget, name) for name in budget.above_cutoff]
    return "\n".join(lines)


def cutoff_note(budget: JitterBudget, name: str) -> str:
    """One line: the share of a source's variance above the telescope model's modal
    cut-off (the model is not valid there)."""
    share = budget.above_cutoff[name]
    return (
        f"note: {100 * share:.3g} % of the variance of {name} lies above the telescope "
        f"model's modal cut-off {budget.cutoff_hz:g} Hz, where the model does not hold"
    )
