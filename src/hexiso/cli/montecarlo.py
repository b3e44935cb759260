"""``hexiso montecarlo FILE``: the spread of a design's results under its tolerances."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexiso.cli import args as cmd
from hexiso.cli.progress import StageProgress
from hexiso.cli.textout import format_table, to_json
from hexiso.errors import ConfigError, InputError
from hexiso.io.document import DesignDocument

if TYPE_CHECKING:
    from hexiso.isolator.model import Design
    from hexiso.services.montecarlo import MonteCarloRun
    from hexiso.services.telescope import Telescope
    from hexiso.uncertainty.budget_los import BudgetLOS
    from hexiso.uncertainty.los import ReducedLOS
    from hexiso.uncertainty.run import MonteCarloResult
    from hexiso.uncertainty.spec import UncertaintySpec
    from hexiso.uncertainty.store import ResultStore

_HELP = "Monte Carlo of a design under the tolerances of its [uncertainty] section"
_DESCRIPTION = """
Samples the keys of the file's [uncertainty] section (plain Monte Carlo or scrambled
Sobol, seeded per chunk so that any number of workers gives the same samples), computes
the six frequencies, kappa and h - h* of every sample in batches (and, with outputs =
["modes", "los"], the line of sight: with [disturbance] the jitter budget's worst case
and broadband RMS per sample through the file's bus, else the RMS under the file's [psd]
or the illustrative 1 mg white base acceleration, named in the output) in local
processes or on a Dask cluster (--scheduler), and reports the nominal values,
percentiles, mean, std, rank correlations, first-order Sobol indices and the probability
of meeting [uncertainty.requirements] (with [disturbance], the budget's requirement
bounds worst_los_arcsec unless the section bounds it). With --out every finished chunk is
written to DIR/chunks and --resume continues an interrupted run. docs/montecarlo.md.
"""


def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
    """Add the ``montecarlo`` subcommand."""
    p = cmd.add_command(sub, "montecarlo", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(p, help="TOML design file with an [uncertainty] section")
    p.add_argument("--samples", type=int, default=None, metavar="N", help="sample count (>= 2)")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="seed (>= 0)")
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="a Dask scheduler you trust, tcp://HOST:PORT or tls://HOST:PORT (answering "
        "within 10 s)",
    )
    p.add_argument(
        "--workers", type=int, default=None, metavar="N", help="local processes (default: CPUs)"
    )
    cmd.add_output(p, metavar="DIR", help="folder of the chunk files, summary.json and figures")
    p.add_argument("--resume", action="store_true", help="continue the run in --out DIR")
    cmd.add_no_cache(p)
    cmd.add_json(p)
    return p


def _spec(args: argparse.Namespace, doc: DesignDocument, design: Design) -> UncertaintySpec:
    """The [uncertainty] spec with the command-line overrides, checked."""
    from hexiso.io.uncertainty import MAX_SAMPLES
    from hexiso.uncertainty.spec import line_of_sight_outputs

    spec = doc.uncertainty(design)
    if spec is None:
        raise ConfigError("uncertainty", "missing", "an [uncertainty] section (docs/montecarlo.md)")
    spec = line_of_sight_outputs(spec, doc.has("disturbance"))
    if args.samples is not None:
        spec = replace(spec, samples=cmd.check_int_range("--samples", args.samples, 2, MAX_SAMPLES))
    if args.seed is not None:
        spec = replace(spec, seed=cmd.check_int_range("--seed", args.seed, 0, 2**63 - 1))
    if args.scheduler is not None:
        from hexiso.uncertainty.executor import check_scheduler_address

        spec = replace(spec, scheduler=check_scheduler_address("--scheduler", args.scheduler))
    if args.workers is not None:
        cmd.check_int_range("--workers", args.workers, 1, 1024)
    if args.resume and not args.out:
        raise InputError("--resume", True, "--out DIR, the folder of the run to continue")
    return spec


#: The files of a run's folder besides ``chunks/``.
_OUT_FILES = ("manifest.json", "summary.json", "histograms.png", "scatter.png")


def _check_out(args: argparse.Namespace) -> None:
    """--out, before any work: a folder that can be written (it may exist with the files
    of the run only with --resume)."""
    if not args.out:
        return
    from hexiso.infra.output import check_output_files

    out = check_output_files(args.out, _OUT_FILES, option="--out", force=True)
    chunks = out / "chunks"
    if (chunks.exists() or chunks.is_symlink()) and not chunks.is_dir():
        raise InputError("--out", args.out, f"a folder whose chunks is a folder ({chunks} is not)")
    held = [n for n in (*_OUT_FILES, "chunks") if (out / n).exists()]
    if held and not args.resume:
        raise InputError(
            "--out",
            args.out,
            f"a folder without the files of an earlier run (it holds {', '.join(held)}: "
            "choose another folder, or --resume to continue that run)",
        )


def _store(
    args: argparse.Namespace, spec: UncertaintySpec, doc: DesignDocument
) -> ResultStore | None:
    """The chunk files of --out (its chunks verified before any work), or None."""
    if not args.out:
        return None
    from hexiso.infra.digest import content_digest
    from hexiso.uncertainty.store import ResultStore

    out = Path(args.out)
    # the run is the same on another cluster: the scheduler is not part of it
    fp = content_digest((replace(spec, scheduler=None), doc.digest(), out.name))[:16]
    return ResultStore(out, fp, spec.n_chunks, resume=args.resume)


def _telescope(
    args: argparse.Namespace,
    doc: DesignDocument,
    spec: UncertaintySpec,
    progress: Callable[[str], None],
) -> Telescope:
    """The telescope of the line of sight: the file's superelement or the built-in one."""
    from hexiso.services.telescope import Telescope

    file = doc.payload_file()
    if file is not None:
        from hexiso.io.superelement import read_superelement_file

        telescope = Telescope.from_file(read_superelement_file(file), file)
    elif doc.has("telescope"):
        cache = cmd.model_cache(args)
        telescope = Telescope.built_in(doc.telescope_design(), None, cache, progress=progress)
    else:
        raise ConfigError(
            "uncertainty.outputs",
            list(spec.outputs),
            '"los" or "budget" with a [telescope] section or [payload] superelement = "FILE.h5"',
        )
    return telescope


def _budget_design(args: argparse.Namespace, doc: DesignDocument) -> tuple[Telescope, Design, str]:
    """The telescope, the design and the isolator in words of a budget file without
    ``[payload]``: the file's telescope (``[telescope]``, the built-in one by default)
    carried by the file's ``[hexapod]``/``[struts]``, or by the adopted design (the
    note-di optimum for the telescope's mass properties) without them."""
    from hexiso.isolator.model import Design
    from hexiso.services.isolators import ADOPTED_LABEL, YOURS_LABEL
    from hexiso.services.telescope import Telescope

    if not doc.has("disturbance"):
        raise ConfigError(
            "payload", "missing", "a [payload] section, or [disturbance] for the budget's telescope"
        )
    cache = cmd.model_cache(args)
    with StageProgress(quiet=args.json) as progress:
        telescope = Telescope.built_in(doc.telescope_design(), None, cache, progress=progress)
        own = doc.isolator()
        if own is not None:
            return telescope, Design(own[0], telescope.payload, own[1]), YOURS_LABEL
        from hexiso.services.design import adopted_design

        progress("optimising the note-di design for the telescope's mass properties")
        adopted, _ = adopted_design(telescope.payload, cache)
    return telescope, replace(adopted, payload=telescope.payload), ADOPTED_LABEL


def _line_of_sight(
    args: argparse.Namespace,
    doc: DesignDocument,
    design: Design,
    spec: UncertaintySpec,
    progress: Callable[[str], None],
    telescope: Telescope | None = None,
) -> tuple[ReducedLOS | None, BudgetLOS | None]:
    """The reduced telescope of the RMS line of sight and the budget per sample (each
    built once when asked), or None (``telescope``: the one already built)."""
    if "los" not in spec.outputs and "budget" not in spec.outputs:
        return None, None
    from hexiso.services.montecarlo import budget_los, reduced_los

    settings = doc.jitter_settings()
    psd = doc.psd(covering=settings)
    telescope = telescope or _telescope(args, doc, spec, progress)
    red = bud = None
    if "los" in spec.outputs:
        red = reduced_los(telescope, design, settings, psd, spec.los_points)
    if "budget" in spec.outputs:
        bud = budget_los(telescope, design, settings, doc.budget_inputs(settings, psd))
    return red, bud


def _requirement_given(doc: DesignDocument) -> bool:
    """Whether the file states the line-of-sight requirement ([jitter] requirement_arcsec)."""
    r = doc.reader("jitter")
    return r is not None and r.has("requirement_arcsec")


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso montecarlo``.

    Before any work: --out, the file's sections, the chunks of --resume, the draws of the
    tolerances (:func:`hexiso.services.montecarlo.check_samples`) and the connection to
    the Dask scheduler.
    """
    from hexiso.services.montecarlo import check_samples, run_monte_carlo
    from hexiso.uncertainty.executor import make_executor

    _check_out(args)
    doc = DesignDocument.load(args.file)
    telescope: Telescope | None = None
    isolator = None
    design: Design
    if doc.has("payload"):
        design = doc.design()
    else:  # a budget file: the telescope is the payload
        telescope, design, isolator = _budget_design(args, doc)
    spec = _spec(args, doc, design)
    if "budget" in spec.outputs and _requirement_given(doc):
        from hexiso.services.montecarlo import with_budget_requirement

        spec = with_budget_requirement(spec, doc.jitter_settings().requirement_arcsec)
    store = _store(args, spec, doc)
    check_samples(design, spec)
    field = "--scheduler" if args.scheduler is not None else "uncertainty.scheduler"
    executor = make_executor(args.workers, spec.scheduler, field=field)
    try:
        with StageProgress(quiet=args.json) as progress:
            los, budget = _line_of_sight(args, doc, design, spec, progress, telescope)
            mc = run_monte_carlo(
                design,
                spec,
                los=los,
                budget=budget,
                store=store,
                sobol=True,
                progress=progress,
                executor=executor,
                checked=True,
            )
    except BaseException:
        executor.shutdown(wait=False, cancel_futures=True)
        raise
    executor.shutdown()
    if isolator is not None:
        mc = replace(mc, summary={"isolator": isolator, **mc.summary})
    return _report(args, mc, store)


def _report(args: argparse.Namespace, mc: MonteCarloRun, store: ResultStore | None) -> int:
    doc = mc.summary
    if store is not None:
        _write(Path(args.out), mc.result, doc)
    if args.json:
        print(to_json(doc))
    else:
        print(_text(doc))
    return 0


def _write(out: Path, result: MonteCarloResult, doc: dict[str, Any]) -> None:
    from hexiso.infra.output import write_figure_atomic, write_text_atomic
    from hexiso.uncertainty.plots import plot_histograms, plot_scatter

    write_text_atomic(out / "summary.json", to_json(doc))
    fig = plot_histograms(result.outputs, doc["percentiles"])
    write_figure_atomic(fig, out / "histograms.png")
    fig = plot_scatter(result.inputs, result.outputs, doc["rank_correlations"])
    write_figure_atomic(fig, out / "scatter.png")


def _text(doc: dict[str, Any]) -> str:
    pct, mean, std = doc["percentiles"], doc["mean"], doc["std"]
    nominal = doc.get("nominal", {})
    rows = [
        [
            q,
            f"{nominal[q]:.6g}" if q in nominal else "",
            *(f"{pct[q][k]:.6g}" for k in ("p1", "p5", "p50", "p95", "p99")),
            f"{mean[q]:.6g}",
            f"{std[q]:.3g}",
        ]
        for q in pct
    ]
    title = f"Monte Carlo: {doc['samples']} samples ({doc['method']}), {doc['seconds']:.1f} s"
    head = ["quantity", "nominal", "p1", "p5", "p50", "p95", "p99", "mean", "std"]
    parts = [format_table(head, rows, title=title)]
    if "isolator" in doc:
        parts.append(f"isolator: {doc['isolator']}")
    for q, info in doc.get("line_of_sight", {}).items():
        names = ", ".join(info.get("quantities", {q: ""}))
        parts.append(f"line of sight ({names}): {info['disturbance']}")
    req = doc.get("requirement")
    if req:
        lo, hi = req["confidence_interval_95"]
        parts.append(
            f"P({' and '.join(req['requirements'])}) = {req['probability']:.4f} "
            f"(95 % interval {lo:.4f} to {hi:.4f})"
        )
    sob = doc.get("sobol_first_order")
    if sob and "kappa" in sob:
        shares = ", ".join(f"{k} {v:.2f}" for k, v in sob["kappa"].items() if math.isfinite(v))
        parts.append(f"first-order Sobol indices of kappa: {shares}")
    return "\n".join(parts)
