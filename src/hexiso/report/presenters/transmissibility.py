"""Presenter of the ``transmissibility`` step: per-axis table, bands, the figure."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hexiso.report.document import FigureItem, Presentation, Table, figure_spec
from hexiso.report.figures import plot_transmissibility_pair
from hexiso.report.presenters.common import DOF, PresentContext, fmt
from hexiso.study.configurations import configuration_dict
from hexiso.study.steps.transmissibility import BAND_MARGIN_DB, TransmissibilityResult

__all__ = ["describe_struts", "design_names", "present_transmissibility"]

#: The line style of each design label in the figure, in words.
_STYLE_WORDS = {"design": "heavy dashed", "adopted": "solid", "cubic": "dotted"}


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
    return Presentation(
        text=text, numbers=numbers, tables=(_table(r, ctx),), figures=(figure,), title=title
    )
