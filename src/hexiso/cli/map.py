"""``hexiso map FILE --x VAR --y VAR --out map.png``: a kappa contour map of a design plane."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from hexiso.cli import args as cmd
from hexiso.cli.textout import to_json
from hexiso.design import NOTE_TABLE1, optimize
from hexiso.design.maps import check_map_variables, design_map
from hexiso.errors import InputError
from hexiso.io.config import load_design
from hexiso.io.design import problem_from_file
from hexiso.io.output import check_output_file, write_figure_atomic
from hexiso.io.study import MAX_MAP_RESOLUTION

_HELP = "contour map of kappa over two design variables"
_DESCRIPTION = """
Optimise the problem, then map kappa (and the band-fitted frequencies) over two of its
search variables, the others held at the optimum and the eliminated ones following their
equations. The note's Table 1 designs and the optimum are marked.
"""


def register(sub: Any) -> argparse.ArgumentParser:
    """Add the ``map`` subcommand."""
    p = cmd.add_command(sub, "map", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(p)
    p.add_argument("--x", required=True, metavar="VAR", help="variable on the x axis")
    p.add_argument("--y", required=True, metavar="VAR", help="variable on the y axis")
    cmd.add_output(p, required=True, metavar="PNG", help="image file to write")
    cmd.add_problem(p)
    p.add_argument(
        "--resolution",
        type=int,
        default=121,
        help="grid points per axis (121; 3 to 1001: 1001^2 evaluations of kappa)",
    )
    cmd.add_json(p, help="also print the map as JSON")
    cmd.add_force(p, help="replace an existing --out file")
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso map``."""
    cmd.check_int_range("--resolution", args.resolution, 3, MAX_MAP_RESOLUTION)
    out = Path(args.out)
    if out.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise InputError("--out", args.out, "an image file name ending in .png, .pdf or .svg")
    check_output_file(out, option="--out", force=args.force)
    df = load_design(args.file)
    problem = problem_from_file(df, args.problem, decouple=args.decouple)
    check_map_variables(problem, args.x, args.y)
    result = optimize(problem)
    dmap = design_map(problem, args.x, args.y, result.design, args.resolution)
    from hexiso.design.plots import plot_design_map

    marks = {f"{k} (Table 1)": v for k, v in NOTE_TABLE1.items()}
    fig, _ = plot_design_map(
        dmap, optimum=result.design, marks=marks, title=f"{problem.name}: kappa"
    )
    write_figure_atomic(fig, out, dpi=120)
    if args.json:
        print(to_json(dmap.as_dict()))
    else:
        print(f"wrote {out}: kappa over {args.x} x {args.y}, optimum kappa = {result.kappa:.6f}")
    return 0
