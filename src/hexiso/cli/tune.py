"""``hexiso telescope --tune TARGETS.toml``: model updating of the telescope FE model.

Reads the targets file (:mod:`hexiso.io.tuning`), fits the design
(:func:`hexiso.telescope.tuning.tune`), prints the residual table, the parameter table and
the sensitivity matrix (or one JSON object with ``--json``) and writes the tuned
``[telescope]`` section with ``--out``. Exit status 0 when every target is within its
tolerance, 1 otherwise (with one line on stderr naming the targets the fit did not meet),
2 on bad input.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import TYPE_CHECKING

import numpy as np

from hexiso.cli import args as cmd
from hexiso.cli.textout import format_table, to_json
from hexiso.errors import InputError

if TYPE_CHECKING:
    from hexiso.io.tuning import TuneSpec
    from hexiso.telescope.design import TelescopeDesign
    from hexiso.telescope.tuning import TuningResult

__all__ = ["format_report", "not_converged", "run_tune"]

#: Display unit and SI value per display unit of each target quantity's unit.
_SHOW: dict[str, tuple[str, float]] = {
    "kg": ("kg", 1.0),
    "m": ("mm", 1e-3),
    "kg m^2": ("kg m^2", 1.0),
    "Hz": ("Hz", 1.0),
}


def _base_design(args: argparse.Namespace, spec: TuneSpec) -> TelescopeDesign:
    """The design the fit starts from: the targets file's [telescope], else FILE/--variant."""
    from hexiso.io.document import DesignDocument

    variant = getattr(args, "variant", None)
    if spec.design is not None:
        if args.file is not None or variant is not None:
            raise InputError(
                "--tune",
                args.tune,
                "a targets file without [telescope] when FILE or --variant gives the design",
            )
        return spec.design
    return DesignDocument.load(args.file).telescope_design(variant)


def run_tune(args: argparse.Namespace) -> int:
    """Run ``hexiso telescope --tune``; returns the exit status (0: all targets met)."""
    from hexiso.infra.output import check_output_file, write_text_atomic
    from hexiso.io.telescope import design_to_mapping
    from hexiso.io.tuning import load_tune_spec, tuned_design_toml
    from hexiso.telescope.resources import check_memory
    from hexiso.telescope.tuning import TUNING_MESH_SIZE, tune

    if args.vtu:
        raise InputError("--vtu", args.vtu, "no --vtu with --tune (build the tuned file then)")
    force = bool(getattr(args, "force", False))
    out = getattr(args, "out", None)
    if out:
        check_output_file(out, option="--out", force=force)
    spec = load_tune_spec(args.tune)
    design = _base_design(args, spec)
    if args.mesh_size is not None:
        h, name = args.mesh_size * 1e-3, "--mesh-size"
    else:
        h = spec.mesh_size if spec.mesh_size is not None else TUNING_MESH_SIZE
        name = "tune.mesh_size_mm"
    check_memory(design, h, name=name)
    progress = cmd.progress_printer(quiet=bool(args.json))
    progress(f"model updating: {len(spec.parameters)} parameters, {len(spec.targets)} targets")
    result = tune(
        design,
        spec.parameters,
        spec.targets,
        mesh_size=h,
        diff_step=spec.diff_step,
        max_iterations=spec.max_iterations,
        progress=progress,
    )
    if out:
        header = (
            f"The telescope tuned by hexiso telescope --tune {args.tune} at a {h * 1e3:g} mm "
            f"mesh: every target {'met' if result.all_within else 'NOT met'}."
        )
        write_text_atomic(out, tuned_design_toml(result.design, header))
    doc = {**result.as_dict(), "telescope": design_to_mapping(result.design)}
    if out:
        doc["out"] = out
    if args.json:
        print(to_json(doc))
    else:
        print(format_report(result))
        if out:
            print(f"\ntuned [telescope] section written to {out}")
    if result.all_within:
        return 0
    print(f"hexiso telescope: {not_converged(result)}", file=sys.stderr)
    return 1


def _num(x: float, digits: int = 5) -> str:
    return "-" if not math.isfinite(x) else f"{x:.{digits}g}"


def not_converged(result: TuningResult) -> str:
    """One line: the targets a fit left outside their tolerance, with the model's value,
    the target and the tolerance, the parameters at a bound and why the solver stopped."""
    missed = [t for t in result.targets if not t.within]
    shown = []
    for t in missed:
        unit, k = _SHOW[t.target.unit]
        mode = "" if t.mode_number is None else f" (mode {t.mode_number})"
        shown.append(
            f"{t.target.label}{mode} {_num(t.value / k)} {unit} against "
            f"{_num(t.target.value / k)} +- {_num(t.target.absolute_tolerance / k, 3)}"
        )
    bound = [p.parameter.key for p in result.parameters if p.at_bound]
    at = f"; at a bound: {', '.join(bound)}" if bound else ""
    return (
        f"the fit did not converge: {len(missed)} of {len(result.targets)} targets outside "
        f"their tolerance: {'; '.join(shown)}{at} (the solver stopped after "
        f"{result.evaluations} FE evaluations: {result.message})"
    )


def format_report(result: TuningResult) -> str:
    """The three tables of a fit: residuals, parameters, sensitivities (plain text)."""
    lines = [
        f"model updating at a {result.mesh_size * 1e3:g} mm mesh: {result.evaluations} FE "
        f"evaluations, {result.iterations} iterations, {result.seconds:.0f} s; cost "
        f"{result.cost:.4g} ({result.message})",
        "",
    ]
    rows = []
    for t in result.targets:
        unit, k = _SHOW[t.target.unit]
        mode = "" if t.mode_number is None else f" (mode {t.mode_number})"
        rel = t.relative_error
        rows.append(
            [
                f"{t.target.label}{mode}, {unit}",
                _num(t.value / k, 6),
                _num(t.target.value / k, 6),
                _num(t.target.absolute_tolerance / k, 3),
                _num(t.error / k, 3),
                "-" if not math.isfinite(rel) else f"{100 * rel:+.2f}",
                "yes" if t.within else "NO",
            ]
        )
    heads = ["target", "model", "value", "tolerance", "error", "error %", "within"]
    lines.append(format_table(heads, rows, title="targets at the solution"))
    rows = [
        [
            f"[{j + 1}] {p.parameter.key}",
            _num(p.start, 6),
            _num(p.fitted, 6),
            _num(p.parameter.lower, 6),
            _num(p.parameter.upper, 6),
            "at a bound" if p.at_bound else "",
        ]
        for j, p in enumerate(result.parameters)
    ]
    heads = ["parameter", "start", "fitted", "lower", "upper", ""]
    lines += ["", format_table(heads, rows, title="parameters (the [telescope] keys' units)")]
    S = np.asarray(result.sensitivity)
    rows = [[t.target.label, *(_num(s, 3) for s in S[i])] for i, t in enumerate(result.targets)]
    heads = ["target", *(f"[{j + 1}]" for j in range(S.shape[1]))]
    title = "sensitivity at the solution: % change of the target per % change of the parameter"
    lines += ["", format_table(heads, rows, title=title)]
    return "\n".join(lines)
