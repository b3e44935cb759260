"""Presenter of the ``telescope`` step: mass properties, modes, checks, the VTU file."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from hexiso.report.document import (
    Check,
    ExtraFile,
    FigureItem,
    Presentation,
    Table,
    figure_spec,
)
from hexiso.report.presenters.common import PresentContext, payload_text, pct
from hexiso.study.steps.telescope import TelescopeResult
from hexiso.telescope.acceptance import TELESCOPE_LIMITS, acceptance_checks
from hexiso.telescope.plotting import DEFORMATION_FRACTION, plot_mesh_views, plot_mode_shapes

__all__ = [
    "FIGURE_MODES",
    "mass_table",
    "present_telescope",
    "telescope_section_figures",
]


def mass_table(mp: Any, payload: Any, title: str, model_column: str = "FE model") -> Table:
    """The telescope model's mass properties (``mp``: MassProperties) against a payload.

    ``title`` names the model and the payload; the table key is ``telescope-mass``.
    """
    I_fe, I_ref = np.diag(mp.inertia), np.diag(payload.inertia)
    h_fe, h_ref = float(mp.center_of_mass[2]), payload.com_height
    rows = [
        ("mass", f"{mp.mass:.3f}", f"{payload.mass:.3f}", pct(mp.mass, payload.mass), "kg"),
        *(
            (
                f"I_{a} about the CoM",
                f"{I_fe[i]:.5f}",
                f"{I_ref[i]:.5f}",
                pct(I_fe[i], I_ref[i]),
                "kg m^2",
            )
            for i, a in enumerate(("xx", "yy", "zz"))
        ),
        (
            "CoM height above the interface",
            f"{h_fe:.4f}",
            f"{h_ref:.4f}",
            f"{1e3 * (h_fe - h_ref):+.1f} mm",
            "m",
        ),
    ]
    return Table(
        "telescope-mass",
        title,
        ("quantity", model_column, "payload", "difference", "unit"),
        tuple(rows),
        "kg, kg m^2 (about the CoM, axes of {P}), m",
    )


def _checks(r: TelescopeResult) -> tuple[Check, ...]:
    """The acceptance checks of :func:`hexiso.telescope.acceptance.acceptance_checks`."""
    found = acceptance_checks(r.mass_properties, r.clamped, r.free, r.payload, TELESCOPE_LIMITS)
    return tuple(Check(c.name, c.passed, c.detail) for c in found)


def _effective_mass(r: TelescopeResult) -> Any:
    cm = r.clamped
    n = cm.frequencies_hz.size
    return np.asarray(cm.effective_mass) if cm.effective_mass is not None else np.zeros((n, 6))


def _mode_tables(r: TelescopeResult) -> tuple[Table, Table, Table]:
    cm, free_f, used_mm = r.clamped, r.free.frequencies_hz, r.mesh_size_mm
    em = _effective_mass(r)
    clamped = Table(
        "telescope-clamped-modes",
        f"Telescope modes with the interface clamped (no isolator), mesh {used_mm:g} mm",
        ("mode", "f (Hz)", "part (max strain energy)", "m_x", "m_y", "m_z", "I_rx", "I_ry", "I_rz"),
        tuple(
            (
                j + 1,
                f"{f:.1f}",
                p,
                *(f"{v:.3f}" for v in em[j, :3]),
                *(f"{v:.4f}" for v in em[j, 3:]),
            )
            for j, (f, p) in enumerate(zip(cm.frequencies_hz, cm.dominant_parts, strict=True))
        ),
        "Hz; effective mass kg (x, y, z) and kg m^2 (rx, ry, rz, about O_P)",
        note="The note's telescope shows its support-frame resonance at 285 Hz (note Fig. 5c, d).",
    )
    free = Table(
        "telescope-free-modes",
        f"Telescope free-free modes (interface tied rigidly to O_P), mesh {used_mm:g} mm",
        ("mode", "f (Hz)", "kind"),
        tuple(
            (j + 1, f"{f:.2f}", "rigid body" if j < 6 else p)
            for j, (f, p) in enumerate(zip(free_f, r.free.dominant_parts, strict=True))
        ),
        "Hz",
    )
    parts = Table(
        "telescope-part-masses",
        "Telescope mass budget per part (structural parts and lumped masses)",
        ("part", "mass (kg)"),
        (
            *((k, f"{v:.3f}") for k, v in r.part_masses.items()),
            ("total (FE model)", f"{r.mass_properties.mass:.3f}"),
        ),
        "kg",
    )
    return clamped, free, parts


def _numbers(r: TelescopeResult) -> dict[str, Any]:
    mp, cm, fm = r.mass_properties, r.clamped, r.free
    return {
        "mesh_size_mm": r.mesh_size_mm,
        "dofs": r.model.ndof,
        "elements": int(r.model.mesh.tets.shape[0]),
        "mass": mp.mass,
        "center_of_mass": mp.center_of_mass.tolist(),
        "inertia": mp.inertia.tolist(),
        "interface_height": r.model.interface_height,
        "com_height_above_interface": float(mp.center_of_mass[2]) - r.model.interface_height,
        "reference": r.payload.to_dict(),
        "part_masses": r.part_masses,
        "clamped_modes_hz": cm.frequencies_hz.tolist(),
        "clamped_mode_parts": list(cm.dominant_parts),
        "clamped_effective_mass": _effective_mass(r).tolist(),
        "free_modes_hz": fm.frequencies_hz.tolist(),
        "free_mode_parts": list(fm.dominant_parts),
        "model_seconds": dict(r.model.seconds),
        "model_cache": _cache_text(r),
    }


def _cache_text(r: TelescopeResult) -> str:
    """Whether the model was built or read from the model cache (and its entry)."""
    c = r.cached
    if c is None or not c.from_cache:
        return "built"
    from hexiso.infra.cache import key_digest

    return f"read from the model cache (entry telescope/{key_digest(c.key)[:16]})"


#: Mode shapes drawn in the report (the first ones, interface clamped).
FIGURE_MODES = 4


def telescope_section_figures(r: TelescopeResult) -> tuple[FigureItem, FigureItem]:
    """The mesh (two views) and the first clamped-interface mode shapes."""
    model, cm = r.model, r.clamped
    n = min(FIGURE_MODES, cm.frequencies_hz.size)
    mesh = FigureItem("telescope-mesh", figure_spec(plot_mesh_views, model), "")
    spec = figure_spec(
        plot_mode_shapes,
        model,
        cm,
        indices=tuple(range(n)),
        title="First telescope modes, interface clamped (no isolator); grey: undeformed",
    )
    shapes = FigureItem("telescope-modes", spec, "")
    listed = "; ".join(
        f"mode {j + 1} {cm.frequencies_hz[j]:.1f} Hz ({cm.dominant_parts[j]})" for j in range(n)
    )
    return (
        dataclasses.replace(
            mesh,
            caption=f"The telescope finite-element mesh ({r.mesh_size_mm:g} mm, "
            f"{model.mesh.tets.shape[0]} tetrahedra, {model.ndof} DOF), boundary triangles "
            "coloured by part, mm in frame {P} (z = 0 at the interface with the payload "
            "platform): the whole model, and the far half cut at y = 0 showing the mirrors, "
            "the main plate and the detector inside.",
        ),
        dataclasses.replace(
            shapes,
            caption=f"The first {n} telescope modes with the interface clamped (no isolator): "
            "boundary surface displaced by the mode shape (largest displacement drawn at "
            f"{DEFORMATION_FRACTION:.0%} of the model's size), coloured by displacement "
            f"magnitude normalised to its largest, undeformed surface in grey; {listed} "
            "(part: the most strain energy).",
        ),
    )


def _variant_text(variant: str) -> str:
    """Which built-in telescope the study uses, in one sentence."""
    if variant == "note":
        return (
            "The built-in Cassegrain telescope, `note` variant (the default): the parametric "
            "telescope updated by `hexiso telescope --tune` to the note's 285 Hz "
            "support-frame mode with the reference payload's mass properties "
            '(docs/telescope.md, "Model updating").'
        )
    if variant:
        return f"The built-in Cassegrain telescope, `{variant}` variant."
    return "The built-in Cassegrain telescope."


def present_telescope(r: TelescopeResult, ctx: PresentContext) -> Presentation:
    """The telescope section: mass properties against the payload, modes, VTU."""
    ref_name = ctx.payload_name
    mp, cm, payload = r.mass_properties, r.clamped, r.payload
    model, used_mm = r.model, r.mesh_size_mm
    f1 = float(cm.frequencies_hz[0])
    checks = _checks(r)
    clamped, free, parts = _mode_tables(r)

    def write_modes(path: Path) -> None:
        from hexiso.io.vtu import write_vtu

        write_vtu(model, path, cm)

    files = (
        ExtraFile(
            "modes/telescope_clamped_modes.vtu",
            f"mesh, part ids and the {cm.frequencies_hz.size} clamped-interface mode shapes "
            "(ParaView)",
            writer=write_modes,
        ),
    )
    text = (
        f"{_variant_text(getattr(model.design, 'variant', ''))} "
        f"Meshed with quadratic tetrahedra at {used_mm:g} mm "
        f"({model.mesh.tets.shape[0]} elements, {model.ndof} DOF), compared with {ref_name} "
        f"({payload_text(payload)}). Model {_cache_text(r)}.",
        f"First clamped-interface mode {f1:.1f} Hz ({cm.dominant_parts[0]}); first free-free "
        f"elastic mode {r.free.frequencies_hz[6]:.1f} Hz.",
    )
    failed = [c for c in checks if not c.passed]
    hl = [
        f"Telescope FE model ({used_mm:g} mm mesh): mass {mp.mass:.3f} kg "
        f"({pct(mp.mass, payload.mass)} against the payload), first clamped mode {f1:.1f} Hz "
        f"({cm.dominant_parts[0]})."
    ]
    if failed:
        hl.append("Telescope checks not met: " + "; ".join(c.name for c in failed) + ".")
    return Presentation(
        text=text,
        numbers=_numbers(r),
        tables=(
            mass_table(
                mp,
                payload,
                f"Telescope mass properties (FE model, mesh {used_mm:g} mm, {model.ndof} DOF) "
                f"against {ref_name}",
            ),
            parts,
            clamped,
            free,
        ),
        figures=telescope_section_figures(r),
        files=files,
        checks=checks,
        highlights=tuple(hl),
    )
