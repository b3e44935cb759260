"""``hexiso modes FILE``: natural frequencies and mode shapes of a design."""

from __future__ import annotations

import argparse

import numpy as np

from hexiso.cli import args as cmd
from hexiso.cli.textout import format_dof_matrix, format_mode_matrix, format_table, to_json
from hexiso.io.config import load_design
from hexiso.isolator.analysis import ModesReport, modes_report

_HELP = "natural frequencies, damping and mode shapes of a design file"
_DESCRIPTION = """
Natural frequencies (Hz), damping ratios, dominant DOF and the note's Eq. 15 mode matrix of
the rigid payload on the hexapod, about O_P, at the nominal pose.
"""


def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
    """Add the ``modes`` subcommand."""
    p = cmd.add_command(sub, "modes", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(p)
    cmd.add_json(p)
    return p


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso modes``."""
    design = load_design(args.file)
    report = modes_report(design.system())
    if args.json:
        print(to_json(report.as_dict()))
    else:
        print(format_modes_report(report))
    return 0


def format_modes_report(r: ModesReport) -> str:
    """The readable terminal form of :class:`ModesReport`."""
    m = r.modes
    has_cf = r.closed_form_hz is not None
    rows = []
    for i in range(6):
        row = [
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
        rows.append(row)
    headers = ["mode", "f (Hz)", "f_d (Hz)", "zeta", "dominant", "coupling", "energy", "kind"]
    if has_cf:
        headers.append("Eqs.5-8 (Hz)")
    parts = [
        format_table(headers, rows, title="Natural frequencies (about O_P, nominal pose)"),
        "",
        "coupling: share of the modal kinetic energy outside the dominant DOF (0 = pure);",
        "energy: the two DOF with most of it; a mode is coupled when no DOF holds 90 %.",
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
