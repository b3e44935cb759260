"""``hexiso optimize FILE``: the dynamic-isotropy design optimisation of a design file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexiso.cli import args as cmd
from hexiso.cli.textout import format_matrix, format_table, to_json
from hexiso.core.modal import DOF_NAMES
from hexiso.design import (
    FILE_FIXED,
    NOTE_FIXED,
    NOTE_TABLE1,
    PARAMETERS,
    PRESETS,
    UNITS,
    DesignResult,
    optimize,
)
from hexiso.infra.output import check_output_files, write_text_atomic
from hexiso.io.config import write_design
from hexiso.io.design import problem_from_file
from hexiso.io.document import DesignDocument
from hexiso.io.writers import design_to_dict, dump_toml

if TYPE_CHECKING:
    from hexiso.design.problem import DesignProblem
    from hexiso.uncertainty.spec import UncertaintySpec

#: The files ``--out DIR`` receives.
_OUT_FILES = ("optimum.toml", "optimum.json")

_HELP = "optimise the hexapod for dynamic isotropy (global search with a certificate)"
_DESCRIPTION = """
Minimise kappa = f_max/f_min over the problem's variables (a global Sobol sample, then
Nelder-Mead refinement; equalities eliminated exactly), then choose the strut stiffness by
the band rule. The payload is the design file's. --problem note-ldi or note-di are the
note's problems; 'file' (the default when the file has a [design] section) reads the
[design] section. A preset keeps the file's payload_radius (said as "from": "file");
--override puts the note's 0.178 m in its place and says so on stderr.
"""


def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
    """Add the ``optimize`` subcommand."""
    p = cmd.add_command(sub, "optimize", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(
        p,
        optional=True,
        help="TOML design file (payload, fixed values; optional with --objective budget: "
        "the default problem on the note's telescope and sources)",
    )
    cmd.add_problem(
        p, help="note-ldi, note-di, or file (the [design] section); default: file if present"
    )
    p.add_argument(
        "--override",
        action="store_true",
        help="with a preset (note-ldi, note-di): use the preset's fixed values (the note's "
        "R_P = 0.178 m) in place of the file's; said on stderr (docs/optimization.md)",
    )
    p.add_argument(
        "--robust",
        action="store_true",
        help="also minimise a percentile of kappa (the budget objective: of the worst case) "
        "under the file's [uncertainty] tolerances (sample-average approximation, common "
        "random numbers; docs/montecarlo.md, docs/requirement.md)",
    )
    p.add_argument(
        "--percentile", type=float, default=99.0, metavar="P", help="with --robust: %% (99)"
    )
    p.add_argument(
        "--robust-samples",
        type=int,
        default=None,
        metavar="N",
        help="with --robust: samples of the approximation (2048; the budget objective: 16)",
    )
    from hexiso.cli.optimize_budget import add_budget_options

    add_budget_options(p)
    cmd.add_json(p, help="print one JSON object")
    cmd.add_output(p, metavar="DIR", help="write optimum.toml and optimum.json there")
    cmd.add_force(p, help="replace optimum.toml and optimum.json in --out")
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso optimize``."""
    file = DesignDocument.load(args.file)
    from hexiso.cli.optimize_budget import run_budget_objective, wants_budget

    if wants_budget(args, file):
        return run_budget_objective(args, file)
    from hexiso.errors import InputError

    if args.file is None:
        raise InputError(
            "FILE", None, "a design file (the isotropy objective needs its payload), or "
            "--objective budget",
        )  # fmt: skip
    for option, value in (("--pareto", args.pareto), ("--scheduler", args.scheduler)):
        if value:
            raise InputError(option, value, "the budget objective (--objective budget)")
    if args.out:
        check_output_files(args.out, _OUT_FILES, option="--out", force=args.force)
    problem = problem_from_file(
        file.design(),
        file.reader("design"),
        args.problem,
        decouple=args.decouple,
        override=args.override,
    )
    for line in override_lines(problem):
        print(f"hexiso optimize: {line}", file=sys.stderr)
    spec = _robust_spec(args, file) if args.robust else None
    result = optimize(problem)
    if spec is not None:
        return _robust(args, problem, spec, result)
    doc = result_design_doc(result)
    header = (
        f"hexiso optimize, problem {problem.name}: kappa = {result.kappa:.6f}\n"
        f"frequencies (Hz): {' '.join(f'{f:.4f}' for f in result.frequencies_hz)}"
    )
    if args.out:
        out = Path(args.out)
        write_design(out / _OUT_FILES[0], doc, header)
        write_text_atomic(out / _OUT_FILES[1], to_json(result.as_dict()) + "\n")
    if args.json:
        print(to_json(result.as_dict()))
    else:
        print(format_result(result))
        print()
        print("# design file of the optimum (loadable by hexiso modes):")
        print(dump_toml(doc, header))
    return 0


def _robust_spec(args: argparse.Namespace, doc: DesignDocument) -> UncertaintySpec:
    """The [uncertainty] tolerances of ``--robust``, checked before the work."""
    from hexiso.errors import ConfigError, InputError

    if not doc.has("uncertainty"):
        raise ConfigError("uncertainty", "missing", "an [uncertainty] section with --robust")
    if not 0.0 < args.percentile <= 100.0:
        raise InputError("--percentile", args.percentile, "a percentage in (0, 100]")
    spec = doc.uncertainty(doc.design())
    if spec is None:
        raise ConfigError("uncertainty", "missing", "an [uncertainty] section with --robust")
    if args.robust_samples is None:
        args.robust_samples = 2048
    cmd.check_int_range("--robust-samples", args.robust_samples, 2, spec.samples)
    return spec


def _robust(
    args: argparse.Namespace, problem: DesignProblem, spec: UncertaintySpec, result: DesignResult
) -> int:
    """``--robust``: the nominal and the robust design side by side."""
    from hexiso.uncertainty.robust import robust_optimize

    r = robust_optimize(
        problem, spec, percentile=args.percentile, samples=args.robust_samples, nominal=result
    )
    doc = r.as_dict()
    if args.out:
        out = Path(args.out)
        d = r.design
        write_design(
            out / _OUT_FILES[0],
            design_to_dict(d.hexapod, d.payload, d.stiffness, d.damping),
            f"hexiso optimize --robust, problem {problem.name}: kappa p{args.percentile:g} = "
            f"{r.robust_kappa[1]:.6f} ({r.samples} samples)",
        )
        write_text_atomic(out / _OUT_FILES[1], to_json(doc) + "\n")
    if args.json:
        print(to_json(doc))
        return 0
    names = [k for k in PARAMETERS if k in r.values]
    rows = [
        [k, f"{r.nominal.design[k]:.6g}", f"{r.values[k]:.6g}", UNITS.get(k, "")] for k in names
    ]
    rows.append(
        ["kappa (nominal values)", f"{r.nominal_kappa[0]:.6f}", f"{r.robust_kappa[0]:.6f}", ""]
    )
    rows.append(
        [f"kappa p{r.percentile:g}", f"{r.nominal_kappa[1]:.6f}", f"{r.robust_kappa[1]:.6f}", ""]
    )
    print(
        format_table(
            ["quantity", "nominal optimum", "robust design", "unit"],
            rows,
            title=f"Robust design, problem {problem.name}: kappa p{r.percentile:g} over "
            f"{r.samples} samples (common random numbers)",
        )
    )
    return 0


def override_lines(problem: DesignProblem) -> list[str]:
    """One line for each file value a preset's replaced (``--override``)."""
    return [
        f"--override: {key} = {problem.fixed[key]:g} {UNITS[key]} (the {problem.name} "
        f"preset's) used in place of the file's {file_value:g} {UNITS[key]}"
        for key, file_value in problem.replaced.items()
        if file_value != problem.fixed[key]
    ]


def _fixed_how(p: DesignProblem, key: str) -> str:
    """The ``how`` of a fixed parameter: fixed, and by whom."""
    source = p.fixed_from.get(key, "file")
    if key in p.replaced:
        return f"fixed, {source}'s (--override; file: {p.replaced[key]:g})"
    return {"file": "fixed, file's", "preset": "fixed, preset's", "default": "fixed"}.get(
        source, "fixed"
    )


def result_design_doc(result: DesignResult) -> dict[str, Any]:
    """The optimum as a design-file document (the adapter is folded into the payload)."""
    d = result.to_design_file()
    return design_to_dict(d.hexapod, d.payload, d.stiffness, d.damping)


def _design_table(r: DesignResult) -> str:
    """The optimum's parameters, how each was found, and note Table 1 beside them."""
    p = r.problem
    plan = p.plan()
    note = NOTE_TABLE1.get(p.name.split()[0])
    rows = []
    for key in PARAMETERS:
        if key == "payload_offset" and "payload_offset" not in p.free:
            continue
        how = "free" if key in plan.reduced else plan.derived.get(key, "")
        if key == "stiffness" and key in p.free:
            how = f"band rule ({p.band.rule})" if p.band is not None else "fixed"
        elif key not in p.free:
            how = _fixed_how(p, key)
        row = [key, f"{r.design[key]:.6g}", UNITS[key], how]
        if note is not None:
            row.insert(2, f"{note[key]:.6g}" if key in note else "")
        rows.append(row)
    headers = ["parameter", "optimum", "unit", "how"]
    if note is not None:
        headers.insert(2, "note Table 1")
    return format_table(headers, rows, title="Design (cf. note Table 1)")


def format_result(r: DesignResult) -> str:
    """The readable result: the note's Tables 1 and 2 plus what they omit."""
    p = r.problem
    parts = [
        f"Problem {p.name}: {p.description or 'custom'}; objective modes: "
        + ", ".join(p.objective),
        "",
        _design_table(r),
        "",
        format_table(
            ["mode", "f (Hz)", "dominant"],
            [
                [i + 1, f"{f:.4f}", d]
                for i, (f, d) in enumerate(zip(r.frequencies_hz, r.dominant_dof, strict=True))
            ],
            title="Natural frequencies, general model (cf. note Table 2)",
        ),
        "",
        f"kappa = {r.kappa:.6f} (all modes: {r.kappa_all:.6f}); lower bound for symmetric "
        f"designs with this payload (4 I/I_zz)^(1/4) = {r.kappa_bound:.4f}",
        f"h* = {r.compliance_center_height:.6f} m, h = {r.center_of_mass_height:.6f} m, "
        f"h - h* = {r.center_of_mass_height - r.compliance_center_height:+.3e} m",
        f"search: {r.evaluations} evaluations, {r.seconds:.2f} s; certificate: best of "
        f"{r.certificate_evaluations} independent samples kappa = {r.certificate_kappa:.6f}, "
        f"gap = {r.certificate_gap:+.3e} (>= 0: no sample beats the optimum)",
    ]
    if r.flat_directions:
        parts.append("flat directions: " + "; ".join(r.flat_directions))
    parts.append(r.optimal_set.sentence())
    parts += [
        "",
        format_table(
            ["constraint", "residual", "holds"],
            [
                [c["name"], f"{c['residual']:.3e}", "yes" if c["satisfied"] else "NO"]
                for c in r.constraints
            ],
            title="Constraints",
        ),
        "",
        format_matrix(
            r.shapes_eq15,
            DOF_NAMES,
            [f"mode {i + 1}" for i in range(6)],
            fmt="{:8.3f}",
            title="Mode matrix U (note Eq. 15 scaling; m and rad)",
        ),
    ]
    notes = [*_file_value_notes(p), *r.notes]
    if notes:
        parts += ["", *("note: " + n for n in notes)]
    return "\n".join(parts)


def _file_value_notes(p: DesignProblem) -> list[str]:
    """A preset's fixed values that are the file's and not the note's, one line each."""
    note = NOTE_FIXED if p.name.split()[0] in PRESETS else {}
    return [
        f"{key} = {p.fixed[key]:g} {UNITS[key]} is the file's; the note's problem has "
        f"{note[key]:g} {UNITS[key]} (--override uses it)"
        for key in FILE_FIXED
        if key in note
        and key not in p.free
        and p.fixed_from.get(key) == "file"
        and p.fixed[key] != note[key]
    ]
