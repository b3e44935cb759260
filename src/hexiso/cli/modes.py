"""``hexiso modes FILE``: natural frequencies and mode shapes of a design."""

from __future__ import annotations

import argparse

import numpy as np

from hexiso.cli import args as cmd
from hexiso.cli.textout import format_dof_matrix, format_mode_matrix, format_table, to_json
from hexiso.core.modal import REPEATED_RTOL, ModeGroup
from hexiso.io.config import load_design
from hexiso.isolator.analysis import ModesReport, modes_report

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
