"""Presenter of the ``budget`` step: the budget table, the sources, the modes, the plots."""

from __future__ import annotations

from typing import Any

from hexiso.optics.requirement import requirement_verdict
from hexiso.report.document import Check, FigureItem, Presentation, Table, figure_spec
from hexiso.report.presenters.common import PresentContext
from hexiso.report.presenters.jitter import configuration_names, configurations_numbers
from hexiso.study.steps.budget import BudgetResult

__all__ = ["present_budget"]

#: The modes listed per configuration, by their share of the variance.
TOP_MODES = 5
#: A source whose variance outside the band exceeds this share is flagged.
LEFT_OUT_LIMIT = 0.01


def _budget_table(r: BudgetResult) -> Table:
    from hexiso.optics.budget import TOTAL_KEY

    b = r.budget
    req = b.settings.requirement_arcsec
    tau = b.settings.integration_time_s
    names = configuration_names(r.jitter)
    rows = []
    for c in b.configurations:
        s = b.summary(c)
        worst = s["worst_los_arcsec"]
        rows.append(
            (
                names.get(c, c),
                f"{s['rms_arcsec'][TOTAL_KEY]:.3e}",
                f"{worst:.3e}",
                f"{worst * 1e3:.3g}",
                f"{s['worst_speed_rpm']:.0f}" if "worst_speed_rpm" in s else "",
                f"{s['drift_arcsec']:.2e} / {s['jitter_arcsec']:.2e}",
                requirement_verdict(worst, req),
            )
        )
    return Table(
        "budget",
        f"Jitter budget against the {req:g} arcsec ({req * 1e3:g} mas) RMS requirement",
        (
            "configuration",
            "RMS, speeds spread (arcsec)",
            "RMS, worst speed (arcsec)",
            "worst (mas)",
            "worst speed (rpm)",
            f"drift / jitter at {tau:g} s (arcsec)",
            "verdict (worst case)",
        ),
        tuple(rows),
        "arcsec and mas (object space), rpm",
        note="Independent sources add in variance (root-sum-square). 'Speeds spread': each "
        "wheel's speed uniform over the range (the broadband model); 'worst speed': every "
        "wheel at the speed of the largest RMS, the other sources broadband.",
    )


def _source_table(r: BudgetResult) -> Table:
    b = r.budget
    names = configuration_names(r.jitter)
    rows = []
    for c in b.configurations:
        for name, s in b.sources[c].items():
            sw = s.sweep
            line = "" if sw is None else f"{sw.worst_line[0]} at {sw.worst_line[1]:.1f} Hz"
            mode = "" if sw is None or sw.mode_hz != sw.mode_hz else f"{sw.mode_hz:.2f}"
            rows.append(
                (
                    names.get(c, c),
                    name,
                    f"{s.rms_arcsec:.3e}",
                    "" if sw is None else f"{sw.worst_los_arcsec:.3e}",
                    "" if sw is None or not sw.swept else f"{sw.worst_speed_rpm:.0f}",
                    line,
                    mode,
                )
            )
    return Table(
        "budget-sources",
        "RMS line of sight per source and configuration",
        (
            "configuration",
            "source",
            "RMS, broadband (arcsec)",
            "RMS, worst (arcsec)",
            "worst speed (rpm)",
            "strongest line there",
            "coupled mode (Hz)",
        ),
        tuple(rows),
        "arcsec, rpm, Hz",
        note="Coupled mode: the mode of the bus, isolator and telescope within 5 % of the "
        "strongest line at the worst speed (empty: a forced response between modes).",
    )


#: How the mode table names the bands that are not a mode's.
_BANDS = {
    "below": "below the first mode (rigid body, quasi-static)",
    "between": "between the modes (forced response)",
}


def _band_name(kind: str, mode_hz: float | None) -> str:
    """``mode 2.09 Hz``, or the name of a band that is not a mode's."""
    if mode_hz is None:
        return _BANDS[kind]
    return f"mode {mode_hz:.2f} Hz"


def _mode_table(r: BudgetResult) -> Table:
    b = r.budget
    names = configuration_names(r.jitter)
    rows: list[tuple[str, ...]] = []
    for c in b.configurations:
        shares = sorted(b.mode_shares(c), key=lambda ms: -ms[2])[:TOP_MODES]
        rows.extend((names.get(c, c), _band_name(k, m), f"{100 * s:.1f}") for k, m, s in shares)
    return Table(
        "budget-modes",
        f"The {TOP_MODES} bands that cost the most variance (broadband, all sources)",
        ("configuration", "band", "share of the variance (%)"),
        tuple(rows),
        "Hz, %",
        note="A mode's band runs half an octave each side of it (cut at the geometric mean "
        "with a closer neighbour); below the first band lies the rigid body and "
        "quasi-static response, between the bands the forced response; the shares of all "
        "bands add to 100 %.",
    )


def _figures(r: BudgetResult) -> tuple[FigureItem, ...]:
    from hexiso.optics.budget_plots import plot_budget_psd, plot_rms_against_speed, plot_waterfall

    b = r.budget
    names = dict(configuration_names(r.jitter))
    figs = [
        FigureItem(
            "budget-psd",
            figure_spec(plot_budget_psd, b, labels=names),
            "Line-of-sight PSD of all sources (arcsec^2/Hz, object space) and the cumulative "
            "RMS from the top of the band down (arcsec), per configuration by its label, "
            "with the requirement",
        )
    ]
    first = r.jitter.first
    worst = b.worst_sweep(first) if first in b.sources else None
    if worst is not None and worst[1].speeds_rpm.size > 1:
        name = worst[0]
        label = configuration_names(r.jitter)[first]
        figs.append(
            FigureItem(
                "budget-waterfall",
                figure_spec(plot_waterfall, b, name, first, labels=names),
                f"Waterfall of {name} on {label}: each line's RMS line of sight "
                "(arcsec, colour) at its frequency and wheel speed; grey: the harmonic "
                "lines; dotted: the coupled modes; circled: the worst",
            )
        )
        figs.append(
            FigureItem(
                "budget-speed",
                figure_spec(plot_rms_against_speed, b, name, labels=names),
                f"RMS line of sight of {name} against wheel speed (every wheel at that "
                "speed), per configuration; triangles: the worst speed",
            )
        )
    return tuple(figs)


def _checks(r: BudgetResult) -> tuple[Check, ...]:
    b = r.budget
    req = b.settings.requirement_arcsec
    out = []
    first = r.jitter.first
    if first in b.sources:
        w = b.worst_arcsec(first)
        label = configuration_names(r.jitter)[first]
        out.append(
            Check(
                f"RMS line of sight, {label}, worst case, <= {req:g} arcsec",
                b.meets(first),
                f"{w:.3e} arcsec ({requirement_verdict(w, req)})",
            )
        )
    for name, share in b.left_out.items():
        out.append(
            Check(
                f"source {name}: at most {100 * LEFT_OUT_LIMIT:g} % of its variance outside "
                "the analysed band",
                share <= LEFT_OUT_LIMIT,
                f"{100 * share:.3g} % left out",
            )
        )
    return tuple(out)


def labelled_summaries(r: BudgetResult) -> dict[str, Any]:
    """Each configuration's budget summary with its ``label``, ``role`` and
    ``isolator`` (``mounting`` for the hard-mounted one)."""
    about = configurations_numbers(r.jitter)
    b = r.budget
    out = {c: {**about.get(c, {}), **b.summary(c)} for c in b.configurations}
    for c, s in r.stroke.items():
        out[c]["stroke_m"] = s.as_dict()
    from hexiso.optics.budget_stroke import demand_summary

    for c, d in demand_summary(r.demand).items():
        out[c]["actuator_demand"] = d
    return out


def _demand_table(r: BudgetResult) -> Table:
    """Per configuration with active struts: the actuator's free stroke, the force it
    blocks and the force sensor's range (the largest strut)."""
    from hexiso.optics.budget_stroke import demand_rows

    return Table(
        "budget-actuator",
        "Active struts under these sources (the largest strut): the actuator's free stroke "
        "u, the force it blocks k_a u and the force sensor's range F_a; each tonal source "
        "at its worst speed (amplitudes added), the broadband RMS, the largest of the note's "
        "load cases",
        ("isolator", "quantity", "tonal, worst speed", "broadband RMS", "note load case"),
        tuple(demand_rows(r.demand, configuration_names(r.jitter))),
        "um (stroke) and N (forces)",
    )


def _stroke_table(r: BudgetResult) -> Table:
    """Per isolated configuration and strut: the tonal sources at their worst speed
    (amplitudes added) and the broadband RMS; beside, the largest of the note's cases."""
    from hexiso.optics.budget_stroke import stroke_rows

    rows = stroke_rows(r.stroke, configuration_names(r.jitter))
    return Table(
        "budget-stroke",
        "Strut stroke under these sources, per isolator and strut: each tonal source at its "
        "worst speed (amplitudes added), the broadband RMS; beside, the largest of the "
        "note's load cases (note Table 3)",
        (
            "isolator",
            "strut",
            "tonal, worst speed (um)",
            "broadband RMS (um)",
            "note load case (um)",
        ),
        tuple(rows),
        "um (strut elongation amplitude and RMS)",
    )


def present_budget(r: BudgetResult, ctx: PresentContext) -> Presentation:
    """The jitter budget section."""
    from hexiso.optics.budget import TOTAL_KEY

    b = r.budget
    f = b.frequencies_hz
    text: tuple[str, ...] = (
        f"Disturbance: {r.scenario}.",
        "Each source's loads act on the bus, which reacts: the bus acceleration is "
        "(M_b + Z)^-1 W with Z the apparent mass of what it carries (docs/theory.md, "
        f"section 13), over {f[0]:g}-{f[-1]:g} Hz ({f.size} frequencies). The tonal sweep "
        f"takes {b.settings.speed_points} wheel speeds over the range; the broadband model "
        "spreads each wheel's speed uniformly over it.",
    )
    if b.above_cutoff:
        shares = ", ".join(f"{100 * v:.3g} % of {n}'s" for n, v in b.above_cutoff.items())
        text += (
            f"The telescope model holds below its modal cut-off, {b.cutoff_hz:g} Hz: {shares} "
            "variance lies above it and is left out.",
        )
    numbers: dict[str, Any] = {"scenario": r.scenario, **b.as_dict(curves=True)}
    numbers["configurations"] = labelled_summaries(r)
    hl = []
    first = r.jitter.first
    if first in b.sources:
        s = b.summary(first)
        hl.append(
            f"Jitter budget, {configuration_names(r.jitter)[first]}: worst case "
            f"{s['worst_los_arcsec']:.3g} arcsec "
            f"({requirement_verdict(s['worst_los_arcsec'], b.settings.requirement_arcsec)}), "
            f"speeds spread {s['rms_arcsec'][TOTAL_KEY]:.3g} arcsec."
        )
    st = r.stroke.get(first)
    if st is not None:
        hl.append(
            f"Strut stroke, {configuration_names(r.jitter)[first]}, under these sources: "
            f"{1e6 * float(st.worst_tonal_m.max()):.3g} um (tonal, worst speed), "
            f"{1e6 * float(st.rms_m.max()):.3g} um RMS (broadband), the largest strut."
        )
    return Presentation(
        text=text,
        numbers=numbers,
        tables=(_budget_table(r), _source_table(r), _mode_table(r))
        + ((_stroke_table(r),) if r.stroke else ())
        + ((_demand_table(r),) if r.demand else ()),
        figures=_figures(r),
        checks=_checks(r),
        highlights=tuple(hl),
    )
