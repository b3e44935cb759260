"""``hexiso frf FILE``: transmissibility of a design, its summary and random response."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

import numpy as np

from hexiso.cli import args as cmd
from hexiso.cli.textout import format_table, to_json
from hexiso.core.modal import DOF_NAMES
from hexiso.errors import InputError
from hexiso.infra.output import check_output_file, write_figure_atomic
from hexiso.io.document import DesignDocument
from hexiso.io.reader import FREQUENCY_RANGE_HZ
from hexiso.io.response import parse_point, read_psd_csv
from hexiso.response import (
    BasePSD,
    FrequencyResponse,
    RandomResponse,
    ResponseSummary,
    force_transmissibility,
    frequency_grid,
    model_from_design,
    random_response,
    transmissibility,
)

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from hexiso.isolator.model import Design
    from hexiso.response.model import ResponseSettings

_HELP = "transmissibility (frequency response) of a design file"
_DESCRIPTION = """
The 6x6 transmissibility of the rigid payload on the hexapod: base motion at a base point
(O_B by default) to payload motion at a payload point (O_P by default), or a force/torque on
the payload to the base reaction. Per axis: resonance peak, isolation frequency,
attenuation. With a [psd] section or --psd: RMS of the payload acceleration. Options
override the [response] section of the design file. DOF order x y z rx ry rz; SI units.
"""


def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
    """Add the ``frf`` subcommand."""
    p = cmd.add_command(sub, "frf", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(p)
    p.add_argument(
        "--fmin", type=float, default=None, help="lowest frequency, Hz (0.1; 1e-6 to 1e5)"
    )
    p.add_argument(
        "--fmax", type=float, default=None, help="highest frequency, Hz (1000; 1e-6 to 1e5)"
    )
    cmd.add_points(p, help="log-spaced frequencies (1000; at most 100000: 576 B each)")
    p.add_argument(
        "--input",
        choices=("base-motion", "payload-force"),
        default="base-motion",
        help="base motion to payload motion, or payload force to base reaction",
    )
    p.add_argument(
        "--output-point",
        default=None,
        metavar="op|com|X,Y,Z",
        help="payload point (in {P}, m) whose motion is the output / where the force acts",
    )
    p.add_argument(
        "--base-point",
        default=None,
        metavar="ob|X,Y,Z",
        help="base point (in {B}, m) of the base motion / of the base reaction",
    )
    p.add_argument(
        "--attenuation",
        default=None,
        metavar="F1,F2,...",
        help="frequencies of the attenuation summary, Hz (10,100)",
    )
    p.add_argument("--psd", default=None, metavar="CSV", help="base-acceleration PSD (CSV)")
    cmd.add_json(p, help="print one JSON object")
    p.add_argument("--plot", default=None, metavar="PNG", help="write the diagonal plot")
    p.add_argument("--grid", action="store_true", help="with --plot: the full 6x6 grid")
    p.add_argument("--rms-plot", default=None, metavar="PNG", help="write the cumulative RMS")
    cmd.add_force(p, help="replace existing --plot / --rms-plot files")
    return p


def _attenuation(text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise InputError("--attenuation", text, "comma-separated frequencies, Hz") from None
    lo, hi = FREQUENCY_RANGE_HZ
    if not values or any(not lo <= v <= hi for v in values):
        accepted = f"comma-separated frequencies from {lo:g} to {hi:g} Hz"
        raise InputError("--attenuation", text, accepted)
    return values


def _psd(args: argparse.Namespace, doc: DesignDocument) -> BasePSD | None:
    """The base PSD of ``--psd`` or of the design's [psd] section (None without one)."""
    if args.psd is not None:
        return read_psd_csv(args.psd)
    return doc.psd()


def _points(
    args: argparse.Namespace, design: Design, settings: ResponseSettings
) -> tuple[NDArray[np.float64] | None, NDArray[np.float64] | None]:
    """The payload and base points of the options or of [response], in m (None: O_P, O_B)."""
    com = np.array(design.payload.center_of_mass, dtype=float)
    output_point = parse_point(
        settings.output_point if args.output_point is None else args.output_point,
        name="response.output_point" if args.output_point is None else "--output-point",
        keywords={"op": None, "com": com},
    )
    base_point = parse_point(
        settings.base_point if args.base_point is None else args.base_point,
        name="response.base_point" if args.base_point is None else "--base-point",
        keywords={"ob": None},
    )
    return output_point, base_point


def _grid(args: argparse.Namespace, settings: ResponseSettings) -> NDArray[np.float64]:
    """The frequency grid of the options or of [response], Hz (errors name the option)."""
    fmin = settings.fmin_hz if args.fmin is None else args.fmin
    fmax = settings.fmax_hz if args.fmax is None else args.fmax
    lo, hi = FREQUENCY_RANGE_HZ
    for option, value in (("--fmin", args.fmin), ("--fmax", args.fmax)):
        if value is not None and not lo <= value <= hi:
            raise InputError(option, value, f"a frequency from {lo:g} to {hi:g} Hz")
    if args.points is not None:
        cmd.check_int_range("--points", args.points, 2, cmd.MAX_POINTS)
    points = settings.points if args.points is None else args.points
    try:
        return frequency_grid(fmin, fmax, points)
    except InputError as exc:
        raise InputError(f"--{exc.field}", exc.value, exc.accepted) from None


def _plots(
    args: argparse.Namespace,
    response: FrequencyResponse,
    summary: ResponseSummary,
    random: RandomResponse | None,
) -> None:
    """Write the ``--plot`` and ``--rms-plot`` images that were asked for."""
    if args.plot:
        from hexiso.response.plots import plot_transmissibility, plot_transmissibility_grid

        note = ""
        if args.grid:
            fig, _ = plot_transmissibility_grid(response)
        else:
            fig, _ = plot_transmissibility(response, summary=summary)
            note = _coincident_note(response)
        write_figure_atomic(fig, args.plot, dpi=120, fmt="png")
        print(f"wrote {args.plot}{note}", file=sys.stderr)
    if args.rms_plot and random is not None:  # refused before the work without a PSD
        from hexiso.response.plots import plot_cumulative_rms

        fig, _ = plot_cumulative_rms(random)
        write_figure_atomic(fig, args.rms_plot, dpi=120, fmt="png")
        print(f"wrote {args.rms_plot}", file=sys.stderr)


def _coincident_note(response: FrequencyResponse) -> str:
    """``" (x = y, rx = ry: coincident, drawn dashed over each other)"``, or "" if none."""
    from hexiso.response.plots import coincident_curves

    names = response.input_labels
    same = [" = ".join(names[j] for j in g) for g in coincident_curves(response.diagonal())]
    same = [t for t in same if "=" in t]
    return f" ({', '.join(same)}: coincident, drawn dashed over each other)" if same else ""


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso frf``."""
    for option, path in (("--plot", args.plot), ("--rms-plot", args.rms_plot)):
        if path:
            check_output_file(path, option=option, force=args.force)
    doc = DesignDocument.load(args.file)
    design = doc.design()
    psd = _psd(args, doc)
    if args.rms_plot and (psd is None or args.input != "base-motion"):
        raise InputError("--rms-plot", args.rms_plot, "a design with a [psd] section or --psd CSV")
    settings = doc.response_settings()
    f = _grid(args, settings)
    att = settings.attenuation_hz if args.attenuation is None else _attenuation(args.attenuation)
    output_point, base_point = _points(args, design, settings)
    model = model_from_design(design, output_point=output_point, base_point=base_point)
    solve = force_transmissibility if args.input == "payload-force" else transmissibility
    response = solve(model, f)
    summary = response.summary(att)

    random = None
    if psd is not None and args.input == "base-motion":
        random = random_response(response, psd)
    _plots(args, response, summary, random)

    if args.json:
        out = response.as_dict(summary=summary)
        if random is not None:
            out["random"] = random.as_dict()
            out["random"]["psd_covers_grid"] = psd.covers(f[0], f[-1]) if psd else None
        print(to_json(out))
    else:
        print(format_frf(response, summary, random))
    return 0


def _fmt(x: float | None, spec: str = "{:.4g}") -> str:
    return "-" if x is None else spec.format(x)


def _axis_rows(summary: ResponseSummary) -> list[list[str]]:
    """One row per axis and the Frobenius row of the per-axis table."""
    rows = []
    for a in (*summary.axes, summary.frobenius):
        rows.append(
            [
                a.name,
                f"{a.peak_frequency_hz:.4f}",
                f"{a.peak_magnitude:.4g}",
                f"{a.peak_db:.2f}",
                _fmt(a.isolation_frequency_hz),
                *(
                    f"{v:.3g} ({db:.1f})"
                    for v, db in zip(a.attenuation, a.attenuation_db(), strict=True)
                ),
            ]
        )
    return rows


def _random_table(random: RandomResponse) -> str:
    """The RMS table of the random response."""
    return format_table(
        ["axis", "input RMS", "output RMS acc", "output RMS disp"],
        [
            [
                n,
                f"{random.input_rms[i]:.4g}",
                f"{random.rms[i]:.4g}",
                f"{random.displacement_rms[i]:.4g}",
            ]
            for i, n in enumerate(DOF_NAMES)
        ],
        title="Random response (m/s^2, rad/s^2; displacement m, rad)",
    )


def format_frf(
    response: FrequencyResponse, summary: ResponseSummary, random: RandomResponse | None
) -> str:
    """The readable terminal form of ``hexiso frf``."""
    f = response.frequencies_hz
    d = response.description
    if response.kind == "payload-force":
        what = "Force transmissibility: payload force/torque to base reaction"
    else:
        what = "Transmissibility: base motion to payload motion"
    att_heads = [f"|T| {a:g} Hz (dB)" for a in summary.axes[0].attenuation_hz]
    parts = [
        f"{what}, {len(f)} frequencies {f[0]:g}-{f[-1]:g} Hz",
        f"struts: {d.get('strut_model', '?')}",
        f"payload point (in {{P}}, m): {d.get('output_point_in_P_m')}; "
        f"base point (in {{B}}, m): {d.get('base_point_in_B_m')}",
        "natural frequencies (static strut stiffness, Hz): "
        + " ".join(f"{x:.4f}" for x in response.natural_frequencies_hz),
        "",
        format_table(
            ["axis", "peak f (Hz)", "peak |T|", "peak dB", "isolation f (Hz)", *att_heads],
            _axis_rows(summary),
            title="Per axis (diagonal terms; frobenius = ||T||_F / sqrt(6))",
        ),
        "isolation f: |T| < 1 from there up to the end of the grid ('-': not reached).",
    ]
    if summary.undamped:
        parts.append(
            "undamped system: the response is infinite at the natural frequencies; the "
            "peaks shown are the largest values on the grid."
        )
    if random is not None:
        parts += ["", _random_table(random)]
    return "\n".join(parts)
