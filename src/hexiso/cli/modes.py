"""``hexiso modes FILE``: natural frequencies and mode shapes of a design."""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np

from hexiso.cli import args as cmd
from hexiso.cli.textout import format_dof_matrix, format_mode_matrix, format_table, to_json
from hexiso.core.modal import REPEATED_RTOL, ModeGroup
from hexiso.core.struts import SpringDamper
from hexiso.io.config import load_design
from hexiso.isolator.analysis import ModesReport, modes_report
from hexiso.isolator.model import Design

_HELP = "natural frequencies, damping and mode shapes of a design file"
_DESCRIPTION = """
Natural frequencies (Hz), damping ratios, dominant DOF and the note's Eq. 15 mode matrix of
the rigid payload on the hexapod, about O_P, at the nominal pose. Repeated modes
(frequencies within a relative 1e-4) are one row: their energy summed over the group,
its dominant DOFs and the group's coupling, which no choice of basis inside it changes.
"""


def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
    """Add the ``modes`` subcommand."""
    p = cmd.add_command(sub, "modes", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(p)
    cmd.add_json(p)
    cmd.add_output(
        p,
        metavar="DIR",
        help="with [control]: write the root locus and the isolation trade (PNG) to DIR",
    )
    cmd.add_force(p, help="replace the files of --out")
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso modes``."""
    from hexiso.core.active import ActiveStrut
    from hexiso.errors import InputError
    from hexiso.infra.output import check_output_files

    design = load_design(args.file)
    if isinstance(design.struts, ActiveStrut):
        if args.out:
            check_output_files(args.out, _OUT_FILES, option="--out", force=args.force)
        return _closed_loop(args, design)
    if args.out:
        raise InputError("--out", args.out, "a design file with [control] (active struts)")
    report = modes_report(design.system())
    if args.json:
        print(to_json(report.as_dict()))
    else:
        print(format_modes_report(report))
    return 0


#: The files ``--out DIR`` receives (active struts).
_OUT_FILES = ("root_locus.png", "isolation_trade.png")


def _write_figures(out: str, design: Design) -> None:
    """The root locus over the gain (1/100 to 100 x the one used) and the isolation
    trade (the viscous strut's damping swept against the loop's gain swept)."""
    import sys
    from pathlib import Path

    from hexiso.errors import InputError
    from hexiso.infra.output import write_figure_atomic
    from hexiso.response import rigid_model
    from hexiso.response.active import loop_design
    from hexiso.response.active_plots import plot_isolation_trade, plot_root_locus

    try:
        d = loop_design(rigid_model(design.hexapod, design.payload, design.struts))
    except InputError:
        raise InputError(
            "--out", out, "a design with an IFF or DVF gain > 0 for the figures"
        ) from None
    fig = plot_root_locus(d.loci, d.gains, radius=d.radius_rad_s, optimal=d.gain)
    write_figure_atomic(fig, Path(out) / _OUT_FILES[0], dpi=110, fmt="png")
    write_figure_atomic(plot_isolation_trade(d.viscous, d.active), Path(out) / _OUT_FILES[1],
                        dpi=110, fmt="png")  # fmt: skip
    for name in _OUT_FILES:
        print(f"wrote {Path(out) / name}", file=sys.stderr)


def _closed_loop(args: argparse.Namespace, design: Design) -> int:
    """Active struts: the six isolator pole pairs of the closed loop (``|s| / 2 pi`` and
    ``-Re s / |s|``), the gain used, and the open loop's mode shapes (the struts'
    passive stiffness ``k_a + k_p``)."""
    from hexiso.core.active import ActiveStrut
    from hexiso.response import rigid_model
    from hexiso.response.active import damping_ratios, isolator_poles

    struts = design.struts
    if not isinstance(struts, ActiveStrut):  # pragma: no cover - checked by run
        raise TypeError("active struts")
    # a mode damped past critical no longer oscillates: fewer pairs are listed
    poles = isolator_poles(rigid_model(design.hexapod, design.payload, struts), strict=False)
    f, zeta = np.abs(poles) / (2 * np.pi), damping_ratios(poles)
    open_loop = replace(design, struts=SpringDamper(struts.stiffness, struts.c_p))
    report = modes_report(open_loop.system())
    out = report.as_dict() | {
        "frequencies_hz": f.tolist(),
        "damping_ratios": zeta.tolist(),
        "control": {
            "law": struts.law,
            "gain": struts.gain,
            "corner_hz": struts.corner_hz,
            "actuator_stiffness": float(struts.k_a[0]),
            "parallel_stiffness": float(struts.k_p[0]),
            "smallest_damping_ratio": float(np.min(zeta)),
            "open_loop_frequencies_hz": report.modes.frequencies_hz.tolist(),
        },
    }
    if args.out:
        _write_figures(args.out, design)
    if args.json:
        print(to_json(out))
        return 0
    unit = {"iff": "rad/s", "dvf": "N s/m", "transfer": "(in K(s))"}[struts.law]
    print(f"{struts.describe()}\nGain used: {struts.gain:.6g} {unit}.\n")
    f_open = report.modes.frequencies_hz
    rows = [[i + 1, f"{x:.4f}", f"{z:.4f}", f"{y:.4f}"]
            for i, (x, z, y) in enumerate(zip(f, zeta, f_open, strict=False))]  # fmt: skip
    print(format_table(
        ["pair", "closed loop |s|/2pi (Hz)", "damping ratio", "open loop (Hz)"], rows,
        title="The isolator's closed-loop pole pairs (the open loop: the struts' k_a + k_p)",
    ))  # fmt: skip
    print("\n" + format_modes_report(report))
    return 0


def _span(values: list[float], fmt: str) -> str:
    """One value when all print alike, else the range ``lo-hi``."""
    texts = [fmt.format(v) for v in values]
    return texts[0] if len(set(texts)) == 1 else f"{min(texts)}-{max(texts)}"


def _mode_row(r: ModesReport, i: int) -> list[object]:
    """The table row of a mode that is not repeated."""
    m = r.modes
    row: list[object] = [
        i + 1,
        f"{m.frequencies_hz[i]:.4f}",
        f"{m.damped_frequencies_hz[i]:.4f}",
        f"{m.damping_ratios[i]:.4f}",
        m.dominant_dof[i],
        f"{m.coupling[i]:.3f}",
        ", ".join(
            f"{d} {100 * e:.0f} %"
            for k, (d, e) in enumerate(m.energy_split(i))
            if k == 0 or e >= 0.005
        ),
        "coupled" if m.is_coupled[i] else "pure",
    ]
    if r.closed_form_hz is not None:
        row.append(f"{r.closed_form_hz[i]:.4f}")
    return row


def _group_row(r: ModesReport, g: ModeGroup) -> list[object]:
    """The one table row of a group of repeated modes (basis-free quantities only)."""
    m, idx = r.modes, list(g.modes)
    row: list[object] = [
        f"{idx[0] + 1}-{idx[-1] + 1}",
        _span([float(v) for v in m.frequencies_hz[idx]], "{:.4f}"),
        _span([float(v) for v in m.damped_frequencies_hz[idx]], "{:.4f}"),
        _span([float(v) for v in m.damping_ratios[idx]], "{:.4f}"),
        ", ".join(g.dominant),
        f"{g.coupling:.3f}",
        ", ".join(
            f"{d} {100 * e:.0f} %"
            for k, (d, e) in enumerate(g.energy_split(2 * g.size))
            if k == 0 or e >= 0.005
        ),
        f"{g.size} repeated, " + ("coupled" if g.is_coupled else "pure"),
    ]
    if r.closed_form_hz is not None:
        row.append(_span([float(v) for v in r.closed_form_hz[idx]], "{:.4f}"))
    return row


def format_modes_report(r: ModesReport) -> str:
    """The readable terminal form of :class:`ModesReport`: one row per mode, one row per
    group of repeated modes (:meth:`hexiso.core.modal.Modes.groups`)."""
    m = r.modes
    has_cf = r.closed_form_hz is not None
    groups = m.groups()
    rows = [_mode_row(r, g.modes[0]) if g.size == 1 else _group_row(r, g) for g in groups]
    repeated = [g for g in groups if g.size > 1]
    headers = ["mode", "f (Hz)", "f_d (Hz)", "zeta", "dominant", "coupling", "energy", "kind"]
    if has_cf:
        headers.append("Eqs.5-8 (Hz)")
    parts = [
        format_table(headers, rows, title="Natural frequencies (about O_P, nominal pose)"),
        "",
        "coupling: share of the modal kinetic energy outside the dominant DOF (0 = pure);",
        "energy: the two DOF with most of it; a mode is coupled when no DOF holds 90 %.",
    ]
    if repeated:
        parts += [
            f"repeated modes (frequencies within a relative {REPEATED_RTOL:.0e}): "
            + ", ".join(f"{g.size} modes at {g.frequency_hz:.4f} Hz" for g in repeated)
            + ";",
            "  one row a group: its shapes are any mix of each other, so it gets only what no "
            "mix changes:",
            "  the energy summed over its p modes, its p DOF of most energy and coupling = "
            "1 - their share.",
        ]
    parts += [
        f"kappa = f_max/f_min = {m.kappa:.4f}",
    ]
    if r.compliance_center_height is not None:
        parts.append(
            f"h* (compliance centre, Eq. 3) = {r.compliance_center_height:.5f} m; "
            f"CoM height h = {r.com_height:.5f} m; h - h* = "
            f"{r.com_height - r.compliance_center_height:+.5f} m"
        )
    if r.kappa_bound is not None:
        parts.append(f"kappa bound for decoupled designs (4 I/I_zz)^(1/4) = {r.kappa_bound:.4f}")
    parts += [
        "",
        format_mode_matrix(
            m.shapes_eq15,
            title="Mode matrix U (note Eq. 15 scaling: largest component +1; m and rad)",
        ),
    ]
    if repeated:
        parts.append(
            "columns "
            + ", ".join(f"{g.modes[0] + 1}-{g.modes[-1] + 1}" for g in repeated)
            + ": one basis of each group of repeated modes (aligned with the DOF axes); "
            "any mix of a group's columns is as valid"
        )
    parts += [
        "",
        format_dof_matrix(
            r.stiffness_matrix, title="Stiffness matrix about O_P (N/m, N/rad, N m/rad)"
        ),
        "",
        format_dof_matrix(r.mass_matrix, title="Mass matrix about O_P (kg, kg m, kg m^2)"),
        "",
        "strut lengths (m): " + " ".join(f"{v:.5f}" for v in r.strut_lengths),
    ]
    if np.any(r.system.damping):
        parts.append("strut damping (N s/m): " + " ".join(f"{v:g}" for v in r.system.damping))
    return "\n".join(parts)
