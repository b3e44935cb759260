"""``hexiso montecarlo FILE``: the spread of a design's results under its tolerances."""

from __future__ import annotations

import argparse
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

from hexiso.cli import args as cmd
from hexiso.cli.progress import StageProgress
from hexiso.cli.textout import format_table, to_json
from hexiso.errors import ConfigError, InputError

_HELP = "Monte Carlo of a design under the tolerances of its [uncertainty] section"
_DESCRIPTION = """
Samples the keys of the file's [uncertainty] section (plain Monte Carlo or scrambled
Sobol, seeded per chunk so that any number of workers gives the same samples), computes
the six frequencies, kappa and h - h* of every sample in batches (and the RMS line of
sight through the reduced telescope with outputs = ["modes", "los"]) in local processes
or on a Dask cluster (--scheduler), and reports percentiles, mean, std, rank
correlations, first-order Sobol indices and the probability of meeting
[uncertainty.requirements]. With --out every finished chunk is written to DIR/chunks
and --resume continues an interrupted run. docs/montecarlo.md.
"""


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``montecarlo`` subcommand."""
    p = cmd.add_command(sub, "montecarlo", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(p, help="TOML design file with an [uncertainty] section")
    p.add_argument("--samples", type=int, default=None, metavar="N", help="sample count (>= 2)")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="seed (>= 0)")
    p.add_argument(
        "--scheduler", default=None, metavar="ADDRESS", help="Dask scheduler (tcp://host:8786)"
    )
    p.add_argument(
        "--workers", type=int, default=None, metavar="N", help="local processes (default: CPUs)"
    )
    cmd.add_output(p, metavar="DIR", help="folder of the chunk files, summary.json and figures")
    p.add_argument("--resume", action="store_true", help="continue the run in --out DIR")
    cmd.add_no_cache(p)
    cmd.add_json(p)
    return p


def _spec(args: argparse.Namespace, design: Any) -> Any:
    """The [uncertainty] spec with the command-line overrides, checked."""
    from hexiso.io.uncertainty import MAX_SAMPLES, read_uncertainty

    r = design.section("uncertainty")
    if r is None:
        raise ConfigError("uncertainty", "missing", "an [uncertainty] section (docs/montecarlo.md)")
    spec = read_uncertainty(r, design)
    if args.samples is not None:
        spec = replace(spec, samples=cmd.check_int_range("--samples", args.samples, 2, MAX_SAMPLES))
    if args.seed is not None:
        spec = replace(spec, seed=cmd.check_int_range("--seed", args.seed, 0, 2**63 - 1))
    if args.scheduler is not None:
        if not args.scheduler.strip():
            raise InputError("--scheduler", args.scheduler, "a scheduler address")
        spec = replace(spec, scheduler=args.scheduler)
    if args.workers is not None:
        cmd.check_int_range("--workers", args.workers, 1, 1024)
    if args.resume and not args.out:
        raise InputError("--resume", True, "--out DIR, the folder of the run to continue")
    return spec


def _store(args: argparse.Namespace, spec: Any, design: Any) -> Any:
    """The chunk files of --out (checked before any work), or None."""
    if not args.out:
        return None
    from hexiso.infra.digest import content_digest
    from hexiso.uncertainty.store import ResultStore

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError("--out", args.out, "a folder (it is a file)")
    fp = content_digest((spec, dict(design.sections), out.name))[:16]
    return ResultStore(out, fp, spec.n_chunks, resume=args.resume)


def _reduced_los(args: argparse.Namespace, design: Any, spec: Any, progress: Any) -> Any:
    """The reduced telescope of the line of sight (built once), or None."""
    if "los" not in spec.outputs:
        return None
    from hexiso.cli.jitter import file_psd_of, jitter_settings_of
    from hexiso.response.random import default_base_psd
    from hexiso.uncertainty.los import ReducedLOS

    doc = dict(design.sections)
    ns = argparse.Namespace(fsm_bandwidth=None, points=None, file=args.file)
    settings = jitter_settings_of(ns, doc)
    psd = file_psd_of(ns, doc, settings) or default_base_psd(settings.fmin_hz, settings.fmax_hz)
    iso = {"optimal": design.isolator(settings.strut_damping_ratio, "optimal")}
    if "superelement" in doc.get("payload", {}):
        from hexiso.io.superelement import read_superelement_file
        from hexiso.optics.imported import analysis_from_imported

        raw = Path(doc["payload"]["superelement"])
        path = raw if raw.is_absolute() else Path(args.file).resolve().parent / raw
        analysis = analysis_from_imported(read_superelement_file(path), iso, settings)
    elif "telescope" in doc:
        from hexiso.io.telescope import load_design as load_telescope
        from hexiso.optics.jitter import analysis_from_telescope
        from hexiso.telescope.cached import telescope_model, telescope_superelement

        telescope = load_telescope(args.file)
        cache = cmd.model_cache(args)
        built = telescope_model(telescope, None, cache, progress=progress)
        progress("Craig-Bampton reduction")
        se = telescope_superelement(built, cache, progress=progress)
        analysis = analysis_from_telescope(telescope, se, iso, settings)
    else:
        raise ConfigError(
            "uncertainty.outputs",
            list(spec.outputs),
            '"los" with a [telescope] section or [payload] superelement = "FILE.h5"',
        )
    return ReducedLOS.from_analysis(analysis, psd, points=spec.los_points)


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso montecarlo``."""
    from hexiso.io.config import load_design
    from hexiso.uncertainty.executor import make_executor
    from hexiso.uncertainty.kernel import NominalDesign
    from hexiso.uncertainty.run import MonteCarloTask, design_sobol_indices, run_montecarlo

    design = load_design(args.file)
    spec = _spec(args, design)
    store = _store(args, spec, design)
    with StageProgress(quiet=args.json) as progress:
        los = _reduced_los(args, design, spec, progress)
        task = MonteCarloTask(NominalDesign.from_design(design), spec, los)
        executor = make_executor(args.workers, spec.scheduler)
        progress(f"{spec.samples} samples in {spec.n_chunks} chunks on {executor.label}")
        try:
            result = run_montecarlo(task, executor, store, progress)
        except BaseException:
            executor.shutdown(wait=False, cancel_futures=True)
            raise
        executor.shutdown()
        sobol = None
        if "modes" in spec.outputs and not spec.correlations:
            progress("first-order Sobol indices of the modes")
            sobol = design_sobol_indices(
                task, min(4096, 1 << max(1, spec.samples.bit_length() - 1))
            )
    return _report(args, result, sobol, store)


def _report(args: argparse.Namespace, result: Any, sobol: Any, store: Any) -> int:
    from hexiso.uncertainty.run import result_summary

    doc = result_summary(result, sobol)
    if store is not None:
        _write(Path(args.out), result, doc)
    if args.json:
        print(to_json(doc))
    else:
        print(_text(doc))
    return 0


def _write(out: Path, result: Any, doc: dict[str, Any]) -> None:
    from hexiso.infra.output import write_figure_atomic, write_text_atomic
    from hexiso.uncertainty.plots import plot_histograms, plot_scatter

    write_text_atomic(out / "summary.json", to_json(doc))
    fig = plot_histograms(result.outputs, doc["percentiles"])
    write_figure_atomic(fig, out / "histograms.png")
    fig = plot_scatter(result.inputs, result.outputs, doc["rank_correlations"])
    write_figure_atomic(fig, out / "scatter.png")


def _text(doc: dict[str, Any]) -> str:
    pct, mean, std = doc["percentiles"], doc["mean"], doc["std"]
    rows = [
        [
            q,
            *(f"{pct[q][k]:.6g}" for k in ("p1", "p5", "p50", "p95", "p99")),
            f"{mean[q]:.6g}",
            f"{std[q]:.3g}",
        ]
        for q in pct
    ]
    title = f"Monte Carlo: {doc['samples']} samples ({doc['method']}), {doc['seconds']:.1f} s"
    parts = [
        format_table(
            ["quantity", "p1", "p5", "p50", "p95", "p99", "mean", "std"], rows, title=title
        )
    ]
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
