"""Presenter of the ``transmissibility`` step: per-axis table, bands, the figure."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hexiso.report.document import FigureItem, Presentation, Table, figure_spec
from hexiso.report.figures import plot_transmissibility_pair
from hexiso.report.presenters.common import DOF, PresentContext, fmt
from hexiso.study.configurations import configuration_dict
from hexiso.study.steps.transmissibility import (
    BAND_MARGIN_DB,
    HIGH_FACTOR,
    HybridComparison,
    TransmissibilityResult,
)

__all__ = ["describe_struts", "design_names", "present_transmissibility"]

#: The line style of each design label in the figure, in words.
_STYLE_WORDS = {
    "design": "heavy dashed",
    "adopted": "solid",
    "hybrid": "dash-dot-dot",
    "cubic": "dotted",
}


def describe_struts(struts: Any) -> str:
    """A short description of a strut model with rounded values."""
    from hexiso.core.struts import SpringDamper

    if isinstance(struts, SpringDamper):
        k = np.asarray(struts.static_stiffness, float)
        c = np.asarray(struts.viscous_damping, float)
        return f"spring-damper, k = {k[0]:.1f} N/m, c = {c[0]:.3g} N s/m (per strut)"
    return str(struts.describe())


def design_names(r: TransmissibilityResult) -> dict[str, str]:
    """The report's name of each design label."""
    if r.configurations:
        return {lab: c.label for lab, c in r.configurations.items()}
    return {
        "adopted": "adopted (hexiso note-di optimum)",
        "cubic": "cubic (note Table 4)" if r.baseline_is_table4 else "baseline",
    }


def _config(r: TransmissibilityResult, ctx: PresentContext) -> str:
    names = design_names(r)
    struts = "; ".join(
        f"{names[lab]}: {describe_struts(r.struts[lab])}"
        + (f", damping {r.configurations[lab].struts_given}" if lab in r.configurations else "")
        for lab in r.responses
    )
    return (
        f"base motion at O_B to payload motion at O_P, {ctx.payload_name} rigid; "
        f"struts as evaluated ({struts})"
    )


def _table(r: TransmissibilityResult, ctx: PresentContext) -> Table:
    names = design_names(r)
    rows = []
    for j, dof in enumerate(DOF):
        for lab in r.responses:
            a = r.summaries[lab].axes[j]
            rows.append(
                (
                    dof,
                    names[lab],
                    f"{a.peak_frequency_hz:.3f}",
                    f"{a.peak_magnitude:.3f}",
                    fmt(a.isolation_frequency_hz, ".3f"),
                    *(f"{20 * math.log10(v):.1f}" if v > 0 else "" for v in a.attenuation),
                )
            )
    att_h = tuple(f"|T| at {x:g} Hz (dB)" for x in ctx.inputs.settings.attenuation_hz)
    return Table(
        "transmissibility",
        f"Transmissibility per axis (diagonal terms): {_config(r, ctx)}",
        ("axis", "design", "peak f (Hz)", "peak |T|", "isolation from (Hz)", *att_h),
        tuple(rows),
        "Hz; |T| dimensionless (m/m, rad/rad); dB = 20 log10 |T|",
    )


def _hybrid_table(h: HybridComparison, names: dict[str, str]) -> Table:
    """The hybrid beside the passive design: peak, high-frequency transmissibility and
    smallest damping ratio, with the falls in dB."""
    rows = [
        (
            names[k],
            f"{h.peak[k]:.3g}",
            f"{20 * math.log10(h.peak[k]):.1f}",
            f"{h.high[k]:.3g}",
            f"{20 * math.log10(h.high[k]):.1f}",
            f"{h.smallest_damping[k]:.3f}",
        )
        for k in (h.passive, "hybrid")
    ]
    rows.append(("fall (dB)", "", f"{h.peak_fall_db:.1f}", "", f"{h.high_fall_db:.1f}", ""))
    return Table(
        "transmissibility-hybrid",
        f"The hybrid beside the passive design it is made of ({names[h.passive]}): the "
        f"largest singular value of the transmissibility about the isolator modes (a tenth "
        f"of the first mode, {h.first_mode_hz:.3g} Hz, to {HIGH_FACTOR / 3:.3g} times it) and "
        f"at {HIGH_FACTOR:g} times the first mode ({HIGH_FACTOR * h.first_mode_hz:.4g} Hz), "
        "the smallest damping ratio of the isolator pole pairs",
        ("design", "peak", "peak (dB)", f"at {HIGH_FACTOR:g} x f1", "(dB)", "smallest zeta"),
        tuple(rows),
        "dimensionless; dB = 20 log10",
    )


def _hybrid_figures(h: HybridComparison, names: dict[str, str]) -> tuple[FigureItem, ...]:
    """The isolation trade with both designs marked, and the hybrid's root locus."""
    from hexiso.response.active_plots import plot_isolation_trade, plot_root_locus

    d = h.loop
    marks = {names[k]: (h.peak[k], h.high[k]) for k in (h.passive, "hybrid")}
    return (
        FigureItem(
            "isolation-trade",
            figure_spec(plot_isolation_trade, d.viscous, d.active, marks),
            f"The trade a passive strut cannot escape (rigid payload, log-log, "
            f"dimensionless): peak transmissibility about the isolator modes against the "
            f"transmissibility at {HIGH_FACTOR:g} times the first mode ({d.first_mode_hz:.3g} "
            "Hz), the viscous damping of the hybrid's struts swept (30 values, zeta 0.05 % to "
            "100 %) and its loop gain swept (1/100 to 100 times the gain used); the two "
            "designs marked.",
        ),
        FigureItem(
            "root-locus",
            figure_spec(plot_root_locus, d.loci, d.gains, radius=d.radius_rad_s, optimal=d.gain),
            f"Root locus of the hybrid's isolator (rigid payload; rad/s): the closed-loop "
            f"poles over the gain, 1/100 to 100 times the gain used ({d.gain:.4g}, marked), "
            "colour the gain (log); grey lines of damping ratio 0.1 to 0.9.",
        ),
    )


def present_transmissibility(r: TransmissibilityResult, ctx: PresentContext) -> Presentation:
    """The transmissibility section: per-axis summary, the figure and every curve."""
    s = ctx.inputs.settings
    f = r.frequencies_hz
    names = design_names(r)
    labels = list(r.responses)
    desc = {lab: describe_struts(r.struts[lab]) for lab in labels}
    figure = FigureItem(
        "transmissibility",
        figure_spec(plot_transmissibility_pair, r.responses, names, f),
        f"Transmissibility |T_ii| per axis (dimensionless; log-log, Hz): {_config(r, ctx)}. "
        + "; ".join(f"{_STYLE_WORDS[lab]}: {names[lab]}" for lab in labels if lab in _STYLE_WORDS)
        + " (line styles of note Fig. 5); grey: |T| = 1.",
    )
    numbers = {
        "frequencies_hz": f.tolist(),
        "struts": desc,
        "strut_damping_ratio": r.damping_ratio,
        "summaries": {lab: r.summaries[lab].as_dict() for lab in labels},
        "diagonal_magnitude": {
            lab: np.abs(r.responses[lab].diagonal()).T.tolist() for lab in labels
        },
        f"{r.first}_lower_than_cubic_hz": r.lower_hz,
        f"{r.first}_higher_than_cubic_hz": r.higher_hz,
        "band_margin_db": BAND_MARGIN_DB,
        "natural_frequencies_hz": {
            lab: r.responses[lab].natural_frequencies_hz.tolist() for lab in labels
        },
    }
    if r.configurations:
        numbers["configurations"] = {
            lab: configuration_dict(c) for lab, c in r.configurations.items()
        }
    text = (
        f"Every design carries {ctx.payload_name}. Struts: "
        + "; ".join(f"{names[lab]}: {desc[lab]}" for lab in labels)
        + f". Frequencies {s.fmin_hz:g} to {s.fmax_hz:g} Hz, {f.size} points.",
    )
    title = (
        "Isolator transmissibility: your design and the references"
        if "design" in r.responses
        else ""
    )
    tables: tuple[Table, ...] = (_table(r, ctx),)
    figures: tuple[FigureItem, ...] = (figure,)
    highlights: tuple[str, ...] = ()
    h = r.hybrid
    if h is not None:
        numbers["hybrid"] = h.as_dict()
        tables += (_hybrid_table(h, names),)
        figures += _hybrid_figures(h, names)
        highlights = (
            f"Hybrid ({r.struts['hybrid'].law.upper()}, gain {h.loop.gain:.4g}): the peak about "
            "the isolator modes "
            f"{h.peak_fall_db:.1f} dB lower than the passive design's "
            f"({h.peak[h.passive]:.3g} to {h.peak['hybrid']:.3g}), "
            f"{h.high_fall_db:.1f} dB less transmitted at {HIGH_FACTOR:g} x the first mode.",
        )
    return Presentation(
        text=text,
        numbers=numbers,
        tables=tables,
        figures=figures,
        title=title,
        highlights=highlights,
    )
