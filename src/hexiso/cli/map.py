"""``hexiso map FILE --out map.png``: a kappa map of a design plane, the file's design marked.

Without ``--problem`` the plane passes through the file's own design (no optimisation):
two of its parameters vary around their values, kappa over all six modes. With
``--problem`` the plane is that problem's, through its optimum.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexiso.cli import args as cmd
from hexiso.cli.textout import to_json
from hexiso.design import NOTE_TABLE1, PRESETS, fixed_values, optimize
from hexiso.design.maps import (
    DEFAULT_MAP_VARIABLES,
    DesignMap,
    check_map_variables,
    default_map_variables,
    design_map,
    plane_problem,
)
from hexiso.errors import InputError
from hexiso.infra.output import check_output_file, write_figure_atomic
from hexiso.io.document import DesignDocument
from hexiso.io.study import MAX_MAP_RESOLUTION

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from hexiso.design.problem import DesignProblem

__all__ = ["MapRun", "build_map", "register", "run"]

_HELP = "contour map of kappa over two design variables, the file's design marked"
_DESCRIPTION = """
Map kappa = f_max/f_min over two design variables. By default the plane passes through
the file's own design: --x and --y (default base_radius and payload_pair_angle_deg) vary
around its values (lengths +-50 %, angles +-30 deg), the other parameters keep the file's
values, kappa is over all six modes, nothing is optimised. With --problem the plane is
that problem's (note-ldi, note-di, or file: the [design] section): the problem is
optimised and the plane passes through the optimum, its variables over their bounds, the
eliminated ones following their equations. The file's design is marked in both; the
terminal and the figure's legend say what each line and area means.
"""

#: The default plane's variables, in order of preference, when --x or --y is not given.
_CANDIDATES = (*DEFAULT_MAP_VARIABLES, "height", "base_pair_angle_deg", "payload_radius")


def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
    """Add the ``map`` subcommand."""
    p = cmd.add_command(sub, "map", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(p)
    p.add_argument("--x", default=None, metavar="VAR", help="variable on the x axis")
    p.add_argument("--y", default=None, metavar="VAR", help="variable on the y axis")
    cmd.add_output(p, required=True, metavar="PNG", help="image file to write")
    cmd.add_problem(
        p,
        help="map this problem's plane through its optimum (note-ldi, note-di, or file: the "
        "[design] section); default: the plane through FILE's design, no optimisation",
    )
    p.add_argument(
        "--resolution",
        type=int,
        default=121,
        help="grid points per axis (121; 3 to 1001: 1001^2 evaluations of kappa)",
    )
    cmd.add_json(p, help="also print the map as JSON")
    cmd.add_force(p, help="replace an existing --out file")
    return p


@dataclass(frozen=True, eq=False)
class MapRun:
    """What ``hexiso map`` computed and draws.

    Attributes
    ----------
    map : DesignMap
    problem : DesignProblem
        The plane's problem (:func:`~hexiso.design.maps.plane_problem`, or the one asked).
    design_label : str
        The legend label of the file's design.
    marks : dict of str to dict
        The marked designs (the file's first), label to design variables (SI, deg).
    optimum : dict of str to float or None
        The optimum's design with ``--problem``.
    design_kappa : float
        kappa of the file's design over all six modes (general model).
    optimum_kappa : float or None
        The optimum's kappa (objective modes) with ``--problem``.
    notes : list of str
        What the figure's lines and areas mean (also its legend).
    figure : matplotlib.figure.Figure
    """

    map: DesignMap
    problem: DesignProblem
    design_label: str
    marks: dict[str, dict[str, float]]
    optimum: dict[str, float] | None
    design_kappa: float
    optimum_kappa: float | None
    notes: list[str]
    figure: Figure

    def as_dict(self) -> dict[str, Any]:
        """The JSON of ``--json``: the map, and what is marked and drawn (``optimum``
        only with ``--problem``)."""
        x, y = self.map.x_name, self.map.y_name
        out = {
            **self.map.as_dict(),
            "plane": "problem" if self.optimum is not None else "design",
            "problem": self.problem.name,
            "marks": {k: {x: v[x], y: v[y]} for k, v in self.marks.items() if x in v and y in v},
            "design_kappa": self.design_kappa,
            "fixed": self.problem.fixed_report(),
        }
        if self.optimum is not None:  # the plane through a problem's optimum
            out["optimum"] = self.optimum
            out["optimum_kappa"] = self.optimum_kappa
        out["notes"] = self.notes
        return out


def _variables(x: str | None, y: str | None, defaults: tuple[str, str]) -> tuple[str, str]:
    """--x and --y, the missing ones from ``defaults`` (then :data:`_CANDIDATES`)."""
    pool = [v for v in (*defaults, *_CANDIDATES) if v not in (x, y)]
    if x is None:
        x = pool.pop(0)
    if y is None:
        y = next(v for v in pool if v != x)
    return x, y


def build_map(
    doc: DesignDocument,
    problem_name: str | None = None,
    x: str | None = None,
    y: str | None = None,
    resolution: int = 121,
    *,
    decouple: bool = False,
) -> MapRun:
    """The map ``hexiso map`` draws (see the module docstring), with its figure.

    Parameters
    ----------
    doc : DesignDocument
        The file: its design is marked, and is the plane's centre without a problem.
    problem_name : {"note-ldi", "note-di", "file"} or None
        None: the plane through the file's design.
    x, y : str or None
        The mapped variables (defaults: see :func:`_variables`).
    resolution : int
        Grid points per axis.
    decouple : bool
        Add h = h* to the problem (``--decouple``; with a problem only).
    """
    from hexiso.design.plots import contour_notes, plot_design_map

    df = doc.design()
    name = df.path.name if df.path is not None else "the design file"
    label = f"design of {name}"
    own = fixed_values(df)
    if problem_name is None:
        if decouple:
            raise InputError("--decouple", True, "only with --problem note-ldi or file")
        x, y = _variables(x, y, DEFAULT_MAP_VARIABLES)
        problem = plane_problem(df, x, y, name=name)
        center, optimum, opt_kappa = own, None, None
        title = f"{name}: $\\kappa$ (all six modes) through its design"
    else:
        problem = doc.problem(problem_name, decouple=decouple)
        if x is None or y is None:
            x, y = _variables(x, y, default_map_variables(problem))
        check_map_variables(problem, x, y)
        result = optimize(problem)
        center, optimum, opt_kappa = result.design, dict(result.design), result.kappa
        title = f"{problem.name}: $\\kappa$ through the optimum"
    dmap = design_map(problem, x, y, center, resolution)
    marks = {label: own}
    if problem_name in PRESETS:
        marks[f"note Table 1 {problem_name}"] = dict(NOTE_TABLE1[problem_name])
    f = df.system().modes().frequencies_hz
    fig, _ = plot_design_map(dmap, optimum=optimum, marks=marks, title=title)
    return MapRun(
        dmap,
        problem,
        label,
        marks,
        optimum,
        float(f[-1] / f[0]),
        opt_kappa,
        contour_notes(dmap),
        fig,
    )


def _summary(out: Path, r: MapRun) -> str:
    """The terminal text: the plane, the marked designs and what the figure shows."""
    from hexiso.design.plots import VARIABLE_AXES, plain_axis_label

    m = r.map
    ax, ay = VARIABLE_AXES[m.x_name], VARIABLE_AXES[m.y_name]

    def at(d: dict[str, float]) -> str:
        return (
            f"{m.x_name} = {d[m.x_name] * ax.scale:.4g} {ax.unit}, "
            f"{m.y_name} = {d[m.y_name] * ay.scale:.4g} {ay.unit}"
        )

    plane = (
        f"the plane of problem {r.problem.name} through its optimum"
        if r.optimum is not None
        else f"the plane through the {r.design_label}, other parameters at its values"
    )
    d = r.marks[r.design_label]
    inside = m.x[0] <= d[m.x_name] <= m.x[-1] and m.y[0] <= d[m.y_name] <= m.y[-1]
    lines = [
        f"wrote {out}: kappa over {plain_axis_label(m.x_name)} x {plain_axis_label(m.y_name)}",
        f"  {plane}; {m.x_name} {m.x[0] * ax.scale:.4g} to {m.x[-1] * ax.scale:.4g} {ax.unit}, "
        f"{m.y_name} {m.y[0] * ay.scale:.4g} to {m.y[-1] * ay.scale:.4g} {ay.unit} "
        f"({m.x.size} x {m.y.size} points)",
        f"  {r.design_label} (marked{'' if inside else ' at the edge: outside the plane'}): "
        f"{at(d)}, kappa = {r.design_kappa:.6f} (all six modes)",
    ]
    if r.optimum is not None and r.optimum_kappa is not None:
        lines.append(f"  optimum (star): {at(r.optimum)}, kappa = {r.optimum_kappa:.6f}")
    return "\n".join([*lines, "  the figure shows:", *(f"    - {n}" for n in r.notes)])


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso map``."""
    cmd.check_int_range("--resolution", args.resolution, 3, MAX_MAP_RESOLUTION)
    out = Path(args.out)
    if out.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise InputError("--out", args.out, "an image file name ending in .png, .pdf or .svg")
    check_output_file(out, option="--out", force=args.force)
    doc = DesignDocument.load(args.file)
    r = build_map(doc, args.problem, args.x, args.y, args.resolution, decouple=args.decouple)
    write_figure_atomic(r.figure, out, dpi=120)
    if args.json:
        print(to_json(r.as_dict()))
    else:
        print(_summary(out, r))
    return 0
