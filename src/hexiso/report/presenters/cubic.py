"""Presenter of the ``cubic`` step: the modes of the first design, note Table 4 against
note Table 5, or the user's own design (its heading then names it)."""

from __future__ import annotations

from typing import Any

import numpy as np

from hexiso.reference import NOTE_TABLE4, NOTE_TABLE5_COUPLING, NOTE_TABLE5_HZ
from hexiso.report.document import Check, Presentation, Table
from hexiso.report.presenters.common import (
    PARAM_LABELS,
    PresentContext,
    design_doc,
    matrix_table,
    payload_text,
    toml_file,
)
from hexiso.study.steps.cubic import CubicResult

__all__ = ["present_cubic"]


def _name(r: CubicResult) -> str:
    if r.own:
        return "your design"
    return "cubic hexapod of note Table 4" if r.is_table4 else "baseline design"


#: The section's heading for the user's own design (the step's own title names the note's).
YOURS_TITLE = "Your design: its modes with a rigid payload"


def _frequency_table(r: CubicResult, config: str) -> Table:
    m, rep, note, coup = r.report.modes, r.report, r.note_setup, r.coupling
    # a design of the user's: repeated modes as one row each group (their shapes are any
    # basis of the group's subspace); the note's design keeps the note's rows per mode
    groups = {} if note else {g.modes[0]: g for g in m.repeated()}
    inside = {j for g in groups.values() for j in g.modes}
    rows: list[tuple[object, ...]] = []
    for j in range(6):
        if j in groups:
            g = groups[j]
            rows.append(
                (
                    f"{g.modes[0] + 1}-{g.modes[-1] + 1}",
                    f"{g.frequency_hz:.4f}",
                    "",
                    "",
                    "" if rep.closed_form_hz is None else f"{rep.closed_form_hz[j]:.4f}",
                    ", ".join(g.dominant),
                    f"group: {g.coupling:.3f} of its energy outside these DOFs",
                    "",
                )
            )
            continue
        if j in inside:
            continue
        rows.append(
            (
                j + 1,
                f"{m.frequencies_hz[j]:.4f}",
                f"{NOTE_TABLE5_HZ[j]:.2f}" if note else "",
                f"{m.frequencies_hz[j] - NOTE_TABLE5_HZ[j]:+.4f}" if note else "",
                "" if rep.closed_form_hz is None else f"{rep.closed_form_hz[j]:.4f}",
                m.dominant_dof[j],
                f"{coup[j]:.3f}",
                f"{NOTE_TABLE5_COUPLING[j]:.2f}" if note else "",
            )
        )
    repeated = "; ".join(f"{g.size} modes at {g.frequency_hz:.4f} Hz" for g in groups.values())
    return Table(
        "cubic-modes",
        f"Natural frequencies and mode shapes: {config}",
        (
            "mode",
            "f hexiso (Hz)",
            "f note Table 5 (Hz)",
            "difference (Hz)",
            "closed form (Hz)",
            "dominant DOF",
            "translation/rotation hexiso (m/rad)",
            "note Table 5 (m/rad)",
        ),
        tuple(rows),
        "Hz; mode-shape ratio m/rad",
        "note Table 5" if note else "",
        note=(
            "Mode shapes are compared through the translation/rotation ratio of each mode: "
            "inside a degenerate pair an eigenvector is defined only up to a rotation."
            + (
                f" Repeated modes ({repeated}) are one row each: their dominant DOFs and the "
                "share of their kinetic energy outside them belong to the group, whatever "
                "basis of it the solver returns."
                if groups
                else ""
            )
        ),
    )


def _tables(r: CubicResult, config: str) -> tuple[Table, ...]:
    design = r.design
    tables = []
    params = design.hexapod.parameters
    if params is not None:
        d = params.as_dict()
        d["stiffness"] = float(np.asarray(design.stiffness)[0])
        rows = tuple(
            (sym, f"{d[key]:.6g}", f"{NOTE_TABLE4[key]:.6g}", unit)
            for key, (sym, unit) in PARAM_LABELS.items()
        )
        tables.append(
            Table(
                "cubic-design",
                "Design: your design" if r.own else f"Design of the {_name(r)}",
                (
                    "parameter",
                    "your design" if r.own else "this study",
                    "note Table 4 (reference)" if r.own else "note Table 4",
                    "unit",
                ),
                rows,
                "m, deg, N/m",
                "note Table 4",
            )
        )
    tables.append(_frequency_table(r, config))
    tables.append(
        matrix_table(
            "cubic-mode-matrix",
            f"Mode matrix (note Eq. 15 scaling): {config}, about O_P",
            r.report.modes.shapes_eq15,
            "note Table 5 (mode shapes)" if r.note_setup else "",
        )
    )
    return tuple(tables)


def _checks_and_text(r: CubicResult, ctx: PresentContext) -> tuple[list[Check], list[str]]:
    m, rep = r.report.modes, r.report
    checks: list[Check] = []
    from hexiso.study.configurations import strut_text

    text = [
        f"Payload: {payload_text(ctx.inputs.payload)}. Struts: {strut_text(r.design.struts)} "
        "(as the design gives them; the natural frequencies are those of K and M)."
    ]
    if r.note_setup:
        diff = float(np.max(np.abs(m.frequencies_hz - np.array(NOTE_TABLE5_HZ))))
        cdiff = float(np.max(np.abs(r.coupling - np.array(NOTE_TABLE5_COUPLING))))
        checks.append(
            Check(
                "note Table 5 frequencies reproduced to their printed rounding (0.005 Hz)",
                diff <= 0.005,
                f"largest difference {diff:.4f} Hz",
            )
        )
        checks.append(
            Check(
                "note Table 5 mode-shape couplings reproduced to their rounding (0.005 m/rad)",
                cdiff <= 0.005 + 1e-12,
                f"largest difference {cdiff:.4f} m/rad",
            )
        )
        text.append(
            f"hexiso reproduces note Table 5 from the Table 4 design: largest frequency "
            f"difference {diff:.4f} Hz, largest mode-shape coupling difference {cdiff:.4f} m/rad."
        )
    else:
        what = (
            "Note Table 4 carries another payload here"
            if not r.own
            else "Your design (the design file's [hexapod] and [struts], struts as given) is "
            "not note Table 4 with the reference payload"
        )
        text.append(
            f"{what}, so note Table 5 does not apply; its frequencies are listed only for "
            "the note's setup."
        )
    if rep.closed_form_hz is not None:
        cf_err = float(np.max(np.abs(rep.closed_form_hz - m.frequencies_hz)))
        checks.append(
            Check(
                "closed forms (note Eqs. 5-8, corrected) equal the general model (1e-9 Hz)",
                cf_err <= 1e-9,
                f"largest difference {cf_err:.2e} Hz",
            )
        )
    return checks, text


def _numbers(r: CubicResult, doc: dict[str, Any]) -> dict[str, Any]:
    """The step's numbers: the note's Table 5 only for the note's setup, the closed forms
    and kappa's bound only for a symmetric design (left out otherwise)."""
    m, rep, note = r.report.modes, r.report, r.note_setup
    out: dict[str, Any] = {
        "design": doc,
        "note_setup": note,
        "frequencies_hz": m.frequencies_hz.tolist(),
    }
    if note:
        out["note_table5_hz"] = list(NOTE_TABLE5_HZ)
    if rep.closed_form_hz is not None:
        out["closed_form_hz"] = rep.closed_form_hz.tolist()
    out |= {
        "dominant_dof": list(m.dominant_dof),
        "mode_matrix_eq15": m.shapes_eq15.tolist(),
        "coupling_m_per_rad": r.coupling.tolist(),
    }
    if note:
        out["note_table5_coupling_m_per_rad"] = list(NOTE_TABLE5_COUPLING)
    out["kappa"] = m.kappa
    if rep.kappa_bound is not None:
        out["kappa_bound"] = rep.kappa_bound
    return out | {
        "compliance_center_height": rep.compliance_center_height,
        "center_of_mass_height": rep.com_height,
    }


def present_cubic(r: CubicResult, ctx: PresentContext) -> Presentation:
    """The baseline section: design, modes against note Table 5, the design TOML."""
    design, m = r.design, r.report.modes
    name = _name(r)
    config = f"{name}, {ctx.payload_name}, rigid payload, general 6-DOF model"
    checks, text = _checks_and_text(r, ctx)
    k = np.asarray(design.stiffness, float)
    c = np.asarray(design.damping, float)
    doc = design_doc(design.hexapod, design.payload, k, c)
    files = (
        toml_file(
            "designs/your_design.toml" if r.own else "designs/cubic.toml",
            f"the {name} with {ctx.payload_name} (loadable by hexiso modes)",
            doc,
            f"{name}, written by hexiso study\nmodes (Hz): "
            + " ".join(f"{x:.4f}" for x in m.frequencies_hz),
        ),
    )
    hl = (
        f"{'Your design' if r.own else 'Baseline'} ({name}): modes "
        f"{m.frequencies_hz[0]:.2f} to {m.frequencies_hz[-1]:.2f} Hz, "
        f"kappa = {m.kappa:.3f}"
        + (" (note Table 5 reproduced)." if r.note_setup and checks[0].passed else "."),
    )
    return Presentation(
        text=tuple(text),
        numbers=_numbers(r, design_doc(design.hexapod, design.payload, k, c)),
        tables=_tables(r, config),
        files=files,
        checks=tuple(checks),
        highlights=hl,
        title=YOURS_TITLE if r.own else "",
    )
