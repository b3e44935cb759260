"""``hexiso optimize FILE --objective budget``: the isolator designed to the requirement
(docs/requirement.md)."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from hexiso.cli import args as cmd

if TYPE_CHECKING:
    from hexiso.io.document import DesignDocument
    from hexiso.requirement import Evaluation
    from hexiso.requirement.robust import RobustBudgetResult, Tolerances
    from hexiso.services.requirement import RequirementRun

__all__ = ["OUT_FILES", "add_budget_options", "run_budget_objective"]

#: The files ``--out DIR`` receives (front.png with ``--pareto``, budget-robust.toml with
#: ``--robust``).
OUT_FILES = ("budget-optimal.toml", "budget-optimal.json", "front.png", "budget-robust.toml")
#: ``--robust-samples`` of the budget objective when not given (one budget per sample and
#: design: the isotropy objective's 2048 would take hours).
ROBUST_SAMPLES = 16


def add_budget_options(p: argparse.ArgumentParser) -> None:
    """``--objective``, ``--pareto``, ``--workers``, ``--scheduler`` and the analysis'
    options (telescope, points)."""
    from hexiso.cli.jitter import add_analysis_options

    p.add_argument(
        "--objective",
        choices=("isotropy", "budget"),
        default=None,
        help="isotropy (kappa, the note's) or budget (the worst-case RMS line of sight of the "
        "file's budget); default: [design] objective",
    )
    p.add_argument(
        "--pareto", type=int, default=0, metavar="N",
        help="with the budget objective: the front of N points, worst case against the "
        "lowest isolator mode",
    )  # fmt: skip
    p.add_argument(
        "--workers", type=int, default=None, metavar="N",
        help="local processes of the global stage (default: CPUs)",
    )  # fmt: skip
    p.add_argument(
        "--scheduler", default=None, metavar="ADDRESS",
        help="a Dask scheduler you trust (tcp://HOST:PORT or tls://HOST:PORT) for the global stage",
    )  # fmt: skip
    add_analysis_options(p)


def wants_budget(args: argparse.Namespace, doc: DesignDocument) -> bool:
    """Whether the run is the budget objective's (``--objective``, else ``[design]``)."""
    if args.objective is not None:
        return bool(args.objective == "budget")
    design = doc.reader("design")
    return design is not None and design.table.get("objective") == "budget"


def run_budget_objective(args: argparse.Namespace, doc: DesignDocument) -> int:
    """Run the design to the requirement: read and check everything, search, print."""
    from hexiso.cli.jitter import analysis_inputs, telescope_of
    from hexiso.cli.progress import StageProgress
    from hexiso.cli.textout import to_json
    from hexiso.infra.output import check_output_files
    from hexiso.services.requirement import requirement_setup, run_requirement
    from hexiso.uncertainty.executor import check_scheduler_address, make_executor

    tolerances = _tolerances(args, doc) if args.robust else None
    if args.pareto:
        cmd.check_int_range("--pareto", args.pareto, 2, 64)
    if args.workers is not None:
        cmd.check_int_range("--workers", args.workers, 1, 1024)
    scheduler = None
    if args.scheduler is not None:
        scheduler = check_scheduler_address("--scheduler", args.scheduler)
    if args.out:
        check_output_files(args.out, OUT_FILES, option="--out", force=args.force)
    doc.requirement()  # [design] checked before any work
    inputs = analysis_inputs(args)
    budget_inputs = doc.budget_inputs(inputs.settings, inputs.psd)
    progress = StageProgress(quiet=bool(args.json))
    with progress:
        telescope = telescope_of(inputs, args, progress)
        setup = requirement_setup(
            doc, telescope, inputs.settings, budget_inputs, cmd.model_cache(args),
            progress=progress,
        )  # fmt: skip
        executor = make_executor(args.workers, scheduler, field="--scheduler")
        try:
            run = run_requirement(setup, executor, pareto=args.pareto, progress=progress)
            if tolerances is not None:
                from hexiso.requirement.robust import robust_budget

                robust = robust_budget(
                    setup.evaluator, tolerances, run.result.best, executor, progress=progress
                )
                run = replace(run, robust=robust)
        finally:
            executor.shutdown()
    if args.out:
        _write(Path(args.out), run, telescope.payload)
    if args.json:
        print(to_json(run.as_dict()))
    else:
        print(format_run(run))
    return 0


def _tolerances(args: argparse.Namespace, doc: DesignDocument) -> Tolerances:
    """``--robust``: the file's ``[uncertainty]`` with ``--percentile`` and
    ``--robust-samples``, checked before any work."""
    from hexiso.errors import ConfigError, InputError
    from hexiso.requirement.robust import CHECK_SAMPLES, Tolerances

    spec = doc.uncertainty(None)
    if spec is None:
        raise ConfigError("uncertainty", "missing", "an [uncertainty] section with --robust")
    samples = ROBUST_SAMPLES if args.robust_samples is None else args.robust_samples
    cmd.check_int_range("--robust-samples", samples, 2, 4096)
    try:
        return Tolerances(spec, args.percentile, samples, CHECK_SAMPLES)
    except InputError as exc:
        raise ConfigError(exc.field, exc.value, exc.accepted) from None


def robust_rows(r: RobustBudgetResult) -> list[list[str]]:
    """The rows of the robust design's table: the worst case at the nominal values, the
    percentile on the search's samples and on the check's (with standard errors)."""
    c, q = r.check, f"p{r.percentile:g}"
    return [
        ["worst case, nominal values", f"{r.nominal.worst_los_arcsec:.4e}",
         f"{r.robust.worst_los_arcsec:.4e}"],
        [f"{q}, the search's {r.samples} samples", f"{r.nominal_percentile:.4e}",
         f"{r.robust_percentile:.4e}"],
        [f"{q}, {c.samples} other samples", f"{c.nominal[0]:.4e} +- {c.nominal[1]:.2e}",
         f"{c.robust[0]:.4e} +- {c.robust[1]:.2e}"],
    ]  # fmt: skip


def format_robust(r: RobustBudgetResult) -> str:
    """The robust design's table and what the check says."""
    from hexiso.cli.textout import format_table

    c = r.check
    title = (
        f"Robust design: p{r.percentile:g} of the worst case (arcsec) under [uncertainty], "
        f"{r.evaluations} designs in {r.seconds:.1f} s"
    )
    table = format_table(["", "nominal optimum", "robust optimum"], robust_rows(r), title=title)
    verdict = (
        "lower by more than its standard error"
        if c.significant
        else "not lower by more than its standard error: the nominal optimum is as robust"
    )
    if r.robust is r.nominal:
        verdict = (
            f"no design the search evaluated meets the constraints with a lower "
            f"p{r.percentile:g}: the nominal optimum is the robust one"
        )
    return (
        f"{table}\nOn the {c.samples} samples the search did not use the robust optimum is "
        f"{c.difference[0]:.3e} +- {c.difference[1]:.2e} arcsec (paired) below the nominal "
        f"one: {verdict}."
    )


def format_run(run: RequirementRun) -> str:
    """The text of the command: the designs side by side, the optimum's constraints, what
    the search did and can claim."""
    from hexiso.cli.textout import format_table
    from hexiso.services.requirement import (
        CONSTRAINT_HEADER,
        DESIGN_HEADER,
        constraint_rows,
        design_rows,
    )

    r, req = run.result, run.setup.evaluator.budget.requirement_arcsec
    title = (
        f"Design to the requirement ({req:g} arcsec): the budget's worst case; the variables "
        f"not varied from {run.setup.fixed_from}"
    )
    out = [format_table(list(DESIGN_HEADER), design_rows(run), title=title)]
    if r.best.constraints:
        title = "Constraints of the budget-optimal design"
        out.append(format_table(list(CONSTRAINT_HEADER), constraint_rows(r.best), title=title))
    out.append(
        f"{r.statement}.\n{r.evaluations} designs in {r.seconds:.1f} s ({r.rate_per_s:.3g} per s, "
        f"global stage on {r.executor}); the optimum re-evaluated by the general budget: "
        f"{run.full_check_arcsec:.6e} arcsec (relative difference {run.full_check_error:.1e})."
    )
    if run.front:
        frow = [
            [f"{fp.level_hz:.4g}", f"{fp.best.lowest_isolator_hz:.4g}",
             f"{fp.best.worst_los_arcsec:.4e}"]
            for fp in run.front
        ]  # fmt: skip
        fhead = ["lowest mode >= (Hz)", "lowest mode (Hz)", "worst (arcsec)"]
        title = "The front: the optimum per lowest-mode bound"
        out.append(format_table(fhead, frow, title=title))
    if run.robust is not None:
        out.append(format_robust(run.robust))
    return "\n\n".join(out)


def _design_doc(run: RequirementRun, e: Evaluation, payload: object) -> dict[str, object]:
    """The design file of an evaluated design (its [payload]: the telescope's rigid mass
    properties; a hybrid's loop as [control])."""
    from hexiso.io.writers import isolator_to_dict

    return isolator_to_dict(run.setup.evaluator.isolator(e.values), payload)  # type: ignore[arg-type]


def _write(out: Path, run: RequirementRun, payload: object) -> None:
    """budget-optimal.toml (a design file every command loads), .json, front.png,
    budget-robust.toml."""
    from hexiso.cli.textout import to_json
    from hexiso.infra.output import write_figure_atomic, write_text_atomic
    from hexiso.io.config import write_design

    best = run.result.best
    tail = (
        "The [payload] is the telescope's rigid mass properties; the sources, bus and "
        "telescope are those of the file optimised."
    )
    header = (
        f"hexiso optimize --objective budget: worst case {best.worst_los_arcsec:.6e} arcsec "
        f"({run.result.status}), lowest isolator mode {best.lowest_isolator_hz:.6g} Hz.\n{tail}"
    )
    write_design(out / OUT_FILES[0], _design_doc(run, best, payload), header)
    write_text_atomic(out / OUT_FILES[1], to_json(run.as_dict()) + "\n")
    written = list(OUT_FILES[:2])
    if run.front:
        from hexiso.requirement.plots import plot_front

        labels = {k: e.label for k, e in run.setup.references.items()}
        marks = {"budget-optimal": best, **{labels[k]: e for k, e in run.references.items()}}
        points = [fp.best for fp in run.front]
        fig = plot_front(points, marks, run.setup.evaluator.budget.requirement_arcsec)
        write_figure_atomic(fig, out / OUT_FILES[2], dpi=110, fmt="png")
        written.append(OUT_FILES[2])
    if run.robust is not None:
        r = run.robust
        header = (
            f"hexiso optimize --objective budget --robust: p{r.percentile:g} of the worst case "
            f"{r.check.robust[0]:.6e} arcsec on {r.check.samples} samples the search did not "
            f"use (nominal optimum {r.check.nominal[0]:.6e}).\n{tail}"
        )
        write_design(out / OUT_FILES[3], _design_doc(run, r.robust, payload), header)
        written.append(OUT_FILES[3])
    for name in written:
        print(f"wrote {out / name}", file=sys.stderr)
