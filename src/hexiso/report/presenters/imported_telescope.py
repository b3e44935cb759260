"""Presenter of the ``telescope`` step for a superelement file: checks, mass, modes."""

from __future__ import annotations

from typing import Any

import numpy as np

from hexiso.report.document import Check, Presentation, Table
from hexiso.report.presenters.common import PresentContext, payload_text, pct
from hexiso.report.presenters.telescope import mass_table
from hexiso.study.steps.telescope import ImportedTelescopeResult

__all__ = ["present_imported_telescope"]


def _check_table(r: ImportedTelescopeResult) -> Table:
    """Every check of the file (docs/superelement.md), as ``hexiso superelement check``."""
    return Table(
        "telescope-file-checks",
        f"Checks of the superelement file {r.path.name}",
        ("check", "matrix", "status", "found", "accepted"),
        tuple((c.title, c.matrix, c.status, c.summary, c.accepted) for c in r.checks.checks),
        "as stated per check",
    )


def _mode_tables(r: ImportedTelescopeResult) -> tuple[Table, Table]:
    se = r.imported.superelement
    em = se.effective_masses()
    total = np.diag(se.rigid_body_mass_matrix())
    clamped = Table(
        "telescope-clamped-modes",
        f"Fixed-interface modes of the superelement file {r.path.name} (interface clamped: "
        "no isolator), with their effective masses",
        ("mode", "f (Hz)", "m_x", "m_y", "m_z", "I_rx", "I_ry", "I_rz"),
        (
            *(
                (j + 1, f"{f:.2f}", *(f"{v:.4g}" for v in em[j]))
                for j, f in enumerate(se.modal_frequencies_hz)
            ),
            (
                "sum / rigid body",
                "",
                *(
                    f"{100 * s / t:.1f} %" if t > 0 else "-"
                    for s, t in zip(em.sum(0), total, strict=True)
                ),
            ),
        ),
        "Hz; effective mass kg (x, y, z) and kg m^2 (rx, ry, rz, about O_P); the last row is "
        "the modes' share of the rigid-body mass (the rest is residual mass of the boundary)",
    )
    free = Table(
        "telescope-free-modes",
        f"Free-free modes of the superelement file {r.path.name}",
        ("mode", "f (Hz)", "kind"),
        tuple(
            (j + 1, f"{f:.2f}", "rigid body" if j < 6 else "elastic")
            for j, f in enumerate(r.free_modes_hz)
        ),
        "Hz",
    )
    return clamped, free


def _numbers(r: ImportedTelescopeResult) -> dict[str, Any]:
    mp, se, m = r.mass_properties, r.imported.superelement, r.imported.model
    return {
        "file": str(r.path),
        "source": m.source,
        "source_units": m.source_units,
        "form": m.form,
        "coordinates": se.size,
        "fixed_interface_modes": se.n_modes,
        "cutoff_hz": se.cutoff_hz,
        "optics": list(r.imported.optics),
        "efl_m": r.imported.efl,
        "mass": mp.mass,
        "center_of_mass": mp.center_of_mass.tolist(),
        "inertia": mp.inertia.tolist(),
        "interface_height": 0.0,
        "com_height_above_interface": float(mp.center_of_mass[2]),
        "reference": r.payload.to_dict(),
        "clamped_modes_hz": se.modal_frequencies_hz.tolist(),
        "clamped_effective_mass": se.effective_masses().tolist(),
        "free_modes_hz": r.free_modes_hz.tolist(),
        "checks": r.checks.as_dict(),
        "asymmetry": mp.as_payload().asymmetry(),
    }


def present_imported_telescope(r: ImportedTelescopeResult, ctx: PresentContext) -> Presentation:
    """The telescope section of an imported model: the file, its checks, mass, modes."""
    mp, payload, se, m = r.mass_properties, r.payload, r.imported.superelement, r.imported.model
    clamped, free = _mode_tables(r)
    f1 = float(se.modal_frequencies_hz[0]) if se.n_modes else float("nan")
    first = f"first fixed-interface mode {f1:.1f} Hz" if se.n_modes else "no elastic modes"
    text: tuple[str, ...] = (
        f"The telescope is the superelement file `{r.path.name}` ({m.source or 'no source given'}"
        f"; written from {m.source_units} units, stored in SI): {se.size} coordinates, "
        f"{se.n_modes} fixed-interface modes, optics {', '.join(r.imported.optics)}, "
        f"effective focal length {r.imported.efl:.4g} m (docs/superelement.md).",
        "Its boundary mass is the payload the isolator is designed for "
        f"({payload_text(mp.as_payload())}); "
        f"{first}; compared with {ctx.payload_name} ({payload_text(payload)}).",
    )
    body = mp.as_payload()
    if not body.is_axisymmetric():
        a = body.asymmetry()
        text = (
            *text,
            f"The model is not axisymmetric (CoM {1e3 * a['com_offset_m']:.3g} mm off the z "
            f"axis, |I_xx - I_yy| {a['ixx_iyy_relative']:.2g} and products of inertia "
            f"{a['products_relative']:.2g} of the largest moment): the isolator is designed "
            "for its axisymmetric part (the CoM on the axis, I_xx = I_yy), the only payload "
            "a symmetric hexapod decouples (docs/theory.md, section 4); every response is "
            "computed with the model itself.",
        )
    checks = tuple(
        Check(f"{c.matrix}: {c.title}", c.status != "fail", c.summary)
        for c in r.checks.checks
        if c.status in ("pass", "fail")
    )
    warned = [c.message() for c in r.checks.checks if c.status == "warn"]
    hl = [
        f"Telescope from {r.path.name}: mass {mp.mass:.3f} kg ({pct(mp.mass, payload.mass)} "
        f"against the study payload), {first}."
    ]
    hl.extend(f"File check warning: {w}." for w in warned)
    title = f"Mass properties of the superelement file {r.path.name} against {ctx.payload_name}"
    return Presentation(
        text=text,
        numbers=_numbers(r),
        tables=(mass_table(mp, payload, title, "file"), _check_table(r), clamped, free),
        checks=checks,
        highlights=tuple(hl),
        title=f"The telescope: the superelement file {r.path.name} (imported)",
    )
