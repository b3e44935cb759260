"""Presenter of the ``optimisation`` step: note Tables 1 and 2, Eq. 15, kappa, the maps."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from hexiso.design import NOTE_TABLE1, NOTE_TABLE2_HZ, PRESETS
from hexiso.isolator.analysis import coupling_ratios
from hexiso.reference import NOTE_EQ15, NOTE_TABLE5_HZ
from hexiso.report.document import Check, ExtraFile, FigureItem, Presentation, Table, figure_spec
from hexiso.report.figures import design_map_figure, hexapod_figure, plot_spectra
from hexiso.report.presenters.common import (
    PARAM_LABELS,
    PresentContext,
    design_doc,
    matrix_table,
    payload_text,
    toml_file,
)
from hexiso.services.design import ADOPTED_PROBLEM
from hexiso.study.steps.optimisation import OptimisationResult

if TYPE_CHECKING:
    from hexiso.core.payload import RigidPayload
    from hexiso.isolator.analysis import ModesReport

__all__ = ["present_optimisation"]


def _adopted_mark(r: OptimisationResult) -> str:
    """ " (adopted)" when the note-di optimum for the study's payload is the adopted design
    (no telescope model: else the adopted design is the one for its mass properties)."""
    return " (adopted)" if r.mounted is None else ""


def _adopted_for(r: OptimisationResult, ctx: PresentContext) -> str:
    """For which payload the adopted design is the note-di optimum, in words."""
    if r.mounted_payload is not None:
        return "the telescope model's mass properties"
    return ctx.payload_name


def _h_minus_h_star(rep: ModesReport) -> float | None:
    """h - h* of a ModesReport, m (None without a compliance centre)."""
    if rep.compliance_center_height is None:
        return None
    return float(rep.com_height - rep.compliance_center_height)


def _disagreement(r: OptimisationResult) -> list[tuple[str, float]]:
    """Per problem: largest |Table 1 design frequency - Table 2 value|, Hz."""
    out = []
    for name in PRESETS:
        f = r.note_designs[name].modes.frequencies_hz
        out.append((name, float(np.max(np.abs(f - np.array(NOTE_TABLE2_HZ[name]))))))
    return out


def _design_table(r: OptimisationResult, ctx: PresentContext) -> Table:
    ldi, di = r.optima["note-ldi"], r.optima["note-di"]
    rows = tuple(
        (
            sym,
            f"{NOTE_TABLE1['note-ldi'][key]:.6g}",
            f"{ldi.design_section()[key]:.6g}",
            f"{NOTE_TABLE1['note-di'][key]:.6g}",
            f"{di.design_section()[key]:.6g}",
            unit,
        )
        for key, (sym, unit) in PARAM_LABELS.items()
    )
    return Table(
        "optimisation-designs",
        f"Designs of the two problems with {ctx.payload_name}: the note's Table 1 and "
        "hexiso's global optima",
        (
            "parameter",
            "note Table 1 LDI",
            "hexiso note-ldi",
            "note Table 1 DI",
            "hexiso note-di" + _adopted_mark(r),
            "unit",
        ),
        rows,
        "m, deg, N/m",
        "note Table 1",
        note="; ".join(
            f"{n}: flat directions {', '.join(o.flat_directions)}"
            for n, o in r.optima.items()
            if o.flat_directions
        ),
    )


def _frequency_rows(r: OptimisationResult) -> list[tuple[object, ...]]:
    ldi, di = r.optima["note-ldi"], r.optima["note-di"]
    nl, nd = r.note_designs["note-ldi"].modes, r.note_designs["note-di"].modes
    rows: list[tuple[object, ...]] = [
        (
            j + 1,
            f"{NOTE_TABLE2_HZ['note-ldi'][j]:.2f}",
            f"{nl.frequencies_hz[j]:.4f} {nl.dominant_dof[j]}",
            f"{ldi.frequencies_hz[j]:.4f} {ldi.dominant_dof[j]}",
            f"{NOTE_TABLE2_HZ['note-di'][j]:.2f}",
            f"{nd.frequencies_hz[j]:.4f} {nd.dominant_dof[j]}",
            f"{di.frequencies_hz[j]:.4f} {di.dominant_dof[j]}",
        )
        for j in range(6)
    ]

    def t2_kappa(name: str) -> float:
        v = NOTE_TABLE2_HZ[name]
        return max(v) / min(v)

    def hh(rep: ModesReport) -> str:
        h = _h_minus_h_star(rep)
        return "" if h is None else f"{h:+.5f}"

    rows.append(
        (
            "kappa",
            f"{t2_kappa('note-ldi'):.3f}",
            f"{nl.kappa:.4f}",
            f"{ldi.kappa_all:.4f}",
            f"{t2_kappa('note-di'):.3f}",
            f"{nd.kappa:.4f}",
            f"{di.kappa_all:.4f}",
        )
    )
    rows.append(
        (
            "h - h* (m)",
            "",
            hh(r.note_designs["note-ldi"]),
            f"{ldi.center_of_mass_height - ldi.compliance_center_height:+.5f}",
            "",
            hh(r.note_designs["note-di"]),
            f"{di.center_of_mass_height - di.compliance_center_height:+.5f}",
        )
    )
    return rows


def _frequency_table(r: OptimisationResult, ctx: PresentContext) -> Table:
    return Table(
        "optimisation-frequencies",
        f"Natural frequencies (general 6-DOF model, {ctx.payload_name}; dominant DOF "
        "beside each): the note's Table 2, what its Table 1 designs really give, hexiso's optima",
        (
            "mode",
            "note Table 2 LDI",
            "note Table 1 LDI design",
            "hexiso note-ldi",
            "note Table 2 DI",
            "note Table 1 DI design",
            "hexiso note-di",
        ),
        tuple(_frequency_rows(r)),
        "Hz; h - h* in m",
        "note Table 2",
    )


def _kappa_table(r: OptimisationResult) -> Table:
    rows = tuple(
        (
            n,
            f"{o.kappa:.6f}",
            f"{o.kappa_all:.6f}",
            f"{o.kappa_bound:.4f}",
            f"{o.certificate_kappa:.6f}",
            f"{o.certificate_gap:+.2e}",
            o.evaluations + o.certificate_evaluations,
            "yes" if o.feasible else "NO",
            {True: "yes", False: "NO", None: ""}[o.band_fits],
        )
        for n, o in r.optima.items()
    )
    return Table(
        "optimisation-kappa",
        "Isotropy index kappa = f_max/f_min of the optima against the lower bound "
        "(4 I/I_zz)^(1/4) for symmetric designs, with the global-search certificate",
        (
            "problem",
            "kappa (objective modes)",
            "kappa (all modes)",
            "bound",
            "best kappa of the certificate sample",
            "certificate gap",
            "evaluations",
            "constraints hold",
            "spectrum in 1-3 Hz",
        ),
        rows,
        "dimensionless",
        "note Eqs. 4, 14",
    )


def _matrix_tables(r: OptimisationResult, ctx: PresentContext) -> tuple[Table, ...]:
    pn = ctx.payload_name
    return (
        matrix_table(
            "optimisation-mode-matrix-di",
            f"Mode matrix of the adopted design (hexiso note-di optimum, {pn}), about O_P",
            r.optima["note-di"].shapes_eq15,
            "note Eq. 15",
        ),
        matrix_table(
            "optimisation-mode-matrix-note-eq15",
            "Mode matrix as published for the note's adopted design (note Eq. 15)",
            np.array(NOTE_EQ15),
            "note Eq. 15",
        ),
        matrix_table(
            "optimisation-mode-matrix-table1-di",
            f"Mode matrix of the note's Table 1 DI design ({pn}), about O_P",
            r.note_designs["note-di"].modes.shapes_eq15,
            "note Eq. 15",
        ),
        matrix_table(
            "optimisation-mode-matrix-ldi",
            f"Mode matrix of the hexiso note-ldi optimum ({pn}), about O_P",
            r.optima["note-ldi"].shapes_eq15,
        ),
    )


def _spectra_figure(r: OptimisationResult, ctx: PresentContext) -> FigureItem:
    nd = r.note_designs
    spectra = {
        "note Table 2 LDI": np.array(NOTE_TABLE2_HZ["note-ldi"]),
        "note Table 1 LDI design": nd["note-ldi"].modes.frequencies_hz,
        "hexiso note-ldi": r.optima["note-ldi"].frequencies_hz,
        "note Table 2 DI": np.array(NOTE_TABLE2_HZ["note-di"]),
        "note Table 1 DI design": nd["note-di"].modes.frequencies_hz,
        "hexiso note-di" + _adopted_mark(r): r.optima["note-di"].frequencies_hz,
    }
    if ctx.inputs.own_design and r.baseline_hz is not None:
        spectra["your design"] = r.baseline_hz  # the cubic step's design: the file's own
    else:
        spectra["cubic (note Table 4)"] = (
            np.array(NOTE_TABLE5_HZ) if r.baseline_hz is None else r.baseline_hz
        )
    return FigureItem(
        "spectra",
        figure_spec(plot_spectra, spectra),
        f"Natural frequencies of each design ({ctx.payload_name}, rigid payload, "
        "general model; Hz); the 1-3 Hz band of the note shaded. Published values "
        "(note Tables 2 and 5) and what the designs really give.",
        "note Tables 2 and 5",
    )


def _map_figures(r: OptimisationResult, ctx: PresentContext) -> list[FigureItem]:
    from hexiso.design.plots import contour_notes, plain_axis_label

    figures = []
    for name, mr in r.maps.items():
        dmap, problem, opt = mr.map, mr.problem, r.optima[name]
        fig = figure_spec(
            design_map_figure, name, dmap, opt.design, {f"note Table 1 {name}": NOTE_TABLE1[name]}
        )
        others = ", ".join(
            f"{PARAM_LABELS[k][0]} = {v:.4g} {PARAM_LABELS[k][1]}"
            for k, v in opt.design.items()
            if k in problem.plan().reduced and k not in (dmap.x_name, dmap.y_name)
        )
        figures.append(
            FigureItem(
                f"map-{name}",
                fig,
                f"Design map of problem {name} ({problem.description}; "
                f"{ctx.payload_name}): kappa (dimensionless) over "
                f"{plain_axis_label(dmap.x_name)} ({dmap.x.size} points) and "
                f"{plain_axis_label(dmap.y_name)} ({dmap.y.size} points), "
                + (f"{others} at the optimum, " if others else "")
                + "the eliminated variables following their equations; star: optimum, "
                "square: the note's Table 1 design of this problem projected onto the "
                "plane (its other parameters differ from the plane's). "
                + "".join(f"{n[0].upper()}{n[1:]}. " for n in contour_notes(dmap)).rstrip(),
                "note Table 1",
            )
        )
    return figures


def _hexapod_figure(r: OptimisationResult, ctx: PresentContext) -> FigureItem:
    from hexiso.isolator.plots import compliance_centre_height

    design = r.adopted_design
    h = float(design.payload.center_of_mass[2])
    hs = compliance_centre_height(design)
    carried = _adopted_for(r, ctx)
    fig = figure_spec(
        hexapod_figure, design, f"Adopted design (hexiso {ADOPTED_PROBLEM} optimum for {carried})"
    )
    return FigureItem(
        "adopted-hexapod",
        fig,
        f"The adopted hexapod (hexiso {ADOPTED_PROBLEM} optimum for {carried}) to "
        "scale, in mm, frame {B} (O_B at the centre of the base joint plane, O_P at height "
        "H): 3-D view and top view; struts numbered in the design file's order, base "
        "joints squares, payload joints circles, platforms the circles of the joint radii. "
        f"Open circle: payload centre of mass, h = {1e3 * h:.2f} mm above O_P; diamond: "
        f"compliance centre, h* = {1e3 * hs:.2f} mm (Eq. 3, corrected); "
        + (
            "h - h* = 0 (to 1e-9 m): the design is decoupled."
            if abs(h - hs) < 1e-9
            else f"h - h* = {1e3 * (h - hs):+.3f} mm."
        ),
        "",
    )


def _files(r: OptimisationResult) -> list[ExtraFile]:
    files = []
    for name, o in r.optima.items():
        label = "adopted design, " if name == ADOPTED_PROBLEM and r.mounted is None else ""
        files.append(
            toml_file(
                f"designs/{name}-optimum.toml",
                f"hexiso optimum of {name} ({label}kappa {o.kappa:.4f})",
                design_doc(o.hexapod, o.payload, o.stiffness),
                f"hexiso optimum of problem {name}, written by hexiso study\nfrequencies (Hz): "
                + " ".join(f"{x:.4f}" for x in o.frequencies_hz),
            )
        )
        rep = r.note_designs[name]
        files.append(
            toml_file(
                f"designs/{name}-note-table1.toml",
                f"the note's Table 1 design of {name}",
                design_doc(rep.system.hexapod, rep.system.payload, rep.system.stiffness),
                f"note Table 1 design of {name}, written by hexiso study\nfrequencies (Hz): "
                + " ".join(f"{x:.4f}" for x in rep.modes.frequencies_hz),
            )
        )
    m = r.mounted
    if m is not None:
        files.append(
            toml_file(
                "designs/adopted.toml",
                f"the adopted design: {ADOPTED_PROBLEM} optimum for the telescope model's mass "
                f"properties (kappa {m.kappa:.4f})",
                design_doc(m.hexapod, m.payload, m.stiffness),
                f"adopted design ({ADOPTED_PROBLEM} optimum for the telescope model's mass "
                "properties), written by hexiso study\nfrequencies (Hz): "
                + " ".join(f"{x:.4f}" for x in m.frequencies_hz),
            )
        )
    return files


def _rotational_bound(payload: RigidPayload) -> float:
    """kappa with rotational isotropy, sqrt(4 min(I_xx, I_yy) / I_zz) (dimensionless)."""
    I = np.diag(payload.inertia)
    return math.sqrt(4 * min(I[0], I[1]) / I[2])


def _text(r: OptimisationResult, disagree: list[tuple[str, float]]) -> list[str]:
    ldi, di = r.optima["note-ldi"], r.optima["note-di"]
    rep_di = r.note_designs["note-di"]
    h_t1 = _h_minus_h_star(rep_di)
    c_di = float(np.max(coupling_ratios(di.shapes_eq15)))
    c_t1 = float(np.max(coupling_ratios(rep_di.modes.shapes_eq15)))
    return [
        f"Payload: {payload_text(r.payload)}.",
        "**Where the note disagrees with itself.** Its Table 2 does not follow from its "
        "Table 1 designs: "
        + "; ".join(
            f"for {n} the Table 1 design really gives "
            + ", ".join(f"{x:.3f}" for x in r.note_designs[n].modes.frequencies_hz)
            + f" Hz (largest difference {d:.3f} Hz from Table 2)"
            for n, d in disagree
        )
        + ". hexiso reports both side by side and tunes nothing to Table 2.",
        f"kappa bound for symmetric designs with this payload: (4 I/I_zz)^(1/4) = "
        f"{ldi.kappa_bound:.4f}; with rotational isotropy (H = H*) kappa = sqrt(4 I_yy/I_zz) "
        f"= {_rotational_bound(r.payload):.4f} only when the rotational frequency lies between "
        f"the other two. The note-di optimum has kappa = {di.kappa:.4f}: on h = h*, H = H* "
        "every feasible design with R_P fixed has the same kappa (the flat directions say so).",
        "Mode matrices (note Eq. 15): the published matrix is nearly diagonal (off-diagonal "
        f"terms up to 0.03). hexiso's note-di optimum is decoupled (h = h*): its only "
        f"off-diagonal terms, {c_di:.3f} m/rad, are the rotation about the centre of mass seen "
        f"at O_P. The note's own Table 1 DI design, with this payload, is not decoupled "
        f"(h - h* = {math.nan if h_t1 is None else h_t1:+.4f} m) and couples translation and "
        f"rotation by up to {c_t1:.3f} m/rad.",
        "**The optima are families, not points.** "
        + " ".join(f"{n}: {o.optimal_set.sentence()}." for n, o in r.optima.items()),
    ]


def _checks(r: OptimisationResult) -> list[Check]:
    checks = []
    for n, o in r.optima.items():
        residual = max(
            (abs(float(c["residual"])) for c in o.constraints if c["kind"] != "band"),
            default=0.0,
        )
        checks.append(
            Check(
                f"{n}: optimum meets every constraint",
                o.feasible,
                f"{sum(c['kind'] != 'band' for c in o.constraints)} constraints, largest "
                "residual " + format(residual, ".1e"),
            )
        )
        checks.append(
            Check(
                f"{n}: no point of the independent certificate sample beats the optimum",
                o.certificate_gap >= -1e-9,
                f"gap {o.certificate_gap:+.2e}",
            )
        )
    return checks


def _numbers(r: OptimisationResult, disagree: list[tuple[str, float]]) -> dict[str, Any]:
    return {
        "payload": r.payload.to_dict(),
        "optima": {n: o.as_dict() for n, o in r.optima.items()},
        "note_table1": {n: dict(NOTE_TABLE1[n]) for n in PRESETS},
        "note_table2_hz": {n: list(NOTE_TABLE2_HZ[n]) for n in PRESETS},
        "note_table1_designs": {
            n: {
                "frequencies_hz": rep.modes.frequencies_hz.tolist(),
                "dominant_dof": list(rep.modes.dominant_dof),
                "kappa": rep.modes.kappa,
                "mode_matrix_eq15": rep.modes.shapes_eq15.tolist(),
                "h_minus_h_star": None
                if rep.compliance_center_height is None
                else rep.com_height - rep.compliance_center_height,
            }
            for n, rep in r.note_designs.items()
        },
        "table2_vs_table1_max_difference_hz": dict(disagree),
        "note_eq15": [list(row) for row in NOTE_EQ15],
        "kappa_bound": r.optima["note-ldi"].kappa_bound,
        "kappa_rotational_isotropy": _rotational_bound(r.payload),
        "maps": {n: m.map.as_dict() for n, m in r.maps.items()},
    }


def present_optimisation(r: OptimisationResult, ctx: PresentContext) -> Presentation:
    """The optimisation section: note Tables 1 and 2, Eq. 15, kappa, maps, designs."""
    ldi, di = r.optima["note-ldi"], r.optima["note-di"]
    nd = r.note_designs
    disagree = _disagreement(r)
    tables = (
        _design_table(r, ctx),
        _frequency_table(r, ctx),
        _kappa_table(r),
        *_matrix_tables(r, ctx),
    )
    figures = (_hexapod_figure(r, ctx), _spectra_figure(r, ctx), *_map_figures(r, ctx))
    hl = (
        f"Optimisation: note-ldi kappa {ldi.kappa:.4f} (note's Table 1 LDI design: "
        f"{nd['note-ldi'].modes.kappa:.4f}); note-di kappa {di.kappa:.4f} (note's "
        f"Table 1 DI design: {nd['note-di'].modes.kappa:.4f}); bound {ldi.kappa_bound:.4f}.",
        "The note's Table 2 does not follow from its Table 1 designs (largest differences "
        + ", ".join(f"{n} {d:.3f} Hz" for n, d in disagree)
        + ").",
    )
    return Presentation(
        text=tuple(_text(r, disagree)),
        numbers=_numbers(r, disagree),
        tables=tables,
        figures=figures,
        files=tuple(_files(r)),
        checks=tuple(_checks(r)),
        highlights=hl,
    )
