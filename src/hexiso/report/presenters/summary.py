"""Presenter of the ``summary`` step: what improved, and every step's findings."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexiso.report.document import Presentation, Table
from hexiso.report.presenters.common import DOF, PresentContext, fmt
from hexiso.study.steps.summary import DesignComparison, SummaryResult
from hexiso.study.steps.transmissibility import BAND_MARGIN_DB, TransmissibilityResult

__all__ = ["present_summary"]


def _yours(d: DesignComparison) -> tuple[NDArray[np.float64], float, float] | None:
    """The user's design's frequencies (Hz), largest coupling (m/rad) and h - h* (m)."""
    if d.yours is None:
        return None
    from hexiso.isolator.analysis import coupling_ratios
    from hexiso.study.steps.summary import h_minus_h_star

    m = d.yours.modes
    hz = np.asarray(m.frequencies_hz, float)
    return hz, float(np.max(coupling_ratios(m.shapes_eq15))), h_minus_h_star(d.yours)


def _design_rows(d: DesignComparison) -> list[tuple[object, ...]]:
    fc, fa = d.cubic_hz, d.adopted_hz
    spread_c, spread_a = fc[-1] - fc[0], fa[-1] - fa[0]
    y = _yours(d)

    def first(values: tuple[str, ...]) -> tuple[str, ...]:
        return () if y is None else values

    return [
        (
            "lowest to highest natural frequency",
            *first((f"{y[0][0]:.3f} to {y[0][-1]:.3f}",) if y else ()),
            f"{fc[0]:.3f} to {fc[-1]:.3f}",
            f"{fa[0]:.3f} to {fa[-1]:.3f}",
            f"{100 * (spread_a / spread_c - 1):+.1f} % width",
            "Hz",
        ),
        (
            "kappa = f_max/f_min",
            *first((f"{y[0][-1] / y[0][0]:.4f}",) if y else ()),
            f"{fc[-1] / fc[0]:.4f}",
            f"{fa[-1] / fa[0]:.4f}",
            f"{100 * ((fa[-1] / fa[0]) / (fc[-1] / fc[0]) - 1):+.1f} %",
            "-",
        ),
        (
            "largest translation/rotation coupling of a mode",
            *first((f"{y[1]:.3f}",) if y else ()),
            f"{d.cubic_coupling:.3f}",
            f"{d.adopted_coupling:.3f}",
            "",
            "m/rad",
        ),
        (
            "h - h* (decoupling, note Eq. 3)",
            *first((fmt(y[2], "+.4f"),) if y else ()),
            fmt(d.cubic_h_minus_h_star, "+.4f"),
            f"{d.adopted_h_minus_h_star:+.1e}",
            "",
            "m",
        ),
    ]


def _design_text(d: DesignComparison) -> str:
    fc, fa = d.cubic_hz, d.adopted_hz
    spread_c, spread_a = fc[-1] - fc[0], fa[-1] - fa[0]
    y = _yours(d)
    head = (
        ""
        if y is None
        else f"Your design puts its six modes in {y[0][0]:.2f}-{y[0][-1]:.2f} Hz (kappa "
        f"{y[0][-1] / y[0][0]:.3f}, h - h* = {y[2]:+.3g} m). As references: "
    )
    return head + (
        f"the adopted design (hexiso note-di optimum) puts its six modes in "
        f"{fa[0]:.2f}-{fa[-1]:.2f} Hz against {fc[0]:.2f}-{fc[-1]:.2f} Hz for the cubic "
        f"design: the resonance band is {100 * (1 - spread_a / spread_c):.0f} % narrower "
        f"(kappa {fa[-1] / fa[0]:.3f} against {fc[-1] / fc[0]:.3f}), and its modes are "
        "decoupled about the centre of mass (h = h*)."
    )


def _attenuation_rows(tr: TransmissibilityResult, att_hz: tuple[float, ...]) -> list[tuple]:
    sa = tr.summaries["adopted"].as_dict()["axes"]
    sc = tr.summaries["cubic"].as_dict()["axes"]
    sy = tr.summaries["design"].as_dict()["axes"] if "design" in tr.summaries else None
    att = [a for a in att_hz if a >= 10.0] or list(att_hz)
    rows = []
    for dof in DOF:
        for fz in att:
            k = list(att_hz).index(fz)
            a = sa[dof]["attenuation"][k]["db"]
            c = sc[dof]["attenuation"][k]["db"]
            y = None if sy is None else sy[dof]["attenuation"][k]["db"]
            if a is None or c is None or (sy is not None and y is None):
                continue
            mine = () if y is None else (f"{y:.1f}",)
            rows.append(
                (
                    f"|T_{dof}{dof}| at {fz:g} Hz",
                    *mine,
                    f"{c:.1f}",
                    f"{a:.1f}",
                    f"{a - c:+.1f} dB",
                    "dB",
                )
            )
    return rows


def _band_text(tr: TransmissibilityResult) -> str:
    bands, worse = tr.lower_hz, tr.higher_hz
    band_text = "; ".join(
        f"{dof}: "
        + (", ".join(f"{lo:.3g}-{hi:.4g} Hz" for lo, hi in bands[dof]) if bands[dof] else "nowhere")
        for dof in DOF
    )
    worse_text = "; ".join(
        f"{dof}: " + ", ".join(f"{lo:.3g}-{hi:.4g} Hz" for lo, hi in worse[dof])
        for dof in DOF
        if worse[dof]
    )
    return (
        f"Frequency bands where {_first_name(tr)} transmits at least {BAND_MARGIN_DB:g} dB "
        f"less base motion than the cubic design (diagonal terms): {band_text}. It "
        f"transmits at least {BAND_MARGIN_DB:g} dB more in: {worse_text or 'no band'}. "
        "Well below the modes both transmit |T| = 1."
    )


def _first_name(tr: TransmissibilityResult) -> str:
    """The first design of the transmissibility in words."""
    return "your design" if tr.first == "design" else "the adopted design"


def _findings(ctx: PresentContext, text: list[str], numbers: dict[str, Any]) -> None:
    """Append every earlier step's highlights, failed checks and skips."""
    highlights = [h for _, p in ctx.earlier for h in p.highlights]
    failed = [(name, c) for name, p in ctx.earlier for c in p.checks if not c.passed]
    if failed:
        text.append(
            "**Checks not met:** "
            + "; ".join(f"{name}: {c.name} ({c.detail})" for name, c in failed)
            + "."
        )
    else:
        text.append("Every check the study makes is met.")
    skipped = [name for name, p in ctx.earlier if p.status == "skipped"]
    if skipped:
        text.append("Steps not run: " + ", ".join(skipped) + " (see their sections).")
    if highlights:
        text.append("Findings of each step:")
        text.extend(f"- {h}" for h in highlights)
    numbers["highlights"] = highlights
    numbers["checks_failed"] = [{"step": n, **c.as_dict()} for n, c in failed]


def present_summary(r: SummaryResult, ctx: PresentContext) -> Presentation:
    """The summary section: adopted against cubic design, then every step's findings."""
    text: list[str] = []
    rows: list[tuple[Any, ...]] = []
    numbers: dict[str, Any] = {}
    d = r.designs
    if d is not None:
        rows += _design_rows(d)
        numbers["resonance_band_hz"] = {
            "cubic": [d.cubic_hz[0], d.cubic_hz[-1]],
            "adopted": [d.adopted_hz[0], d.adopted_hz[-1]],
        }
        if d.yours is not None:
            hz = d.yours.modes.frequencies_hz
            numbers["resonance_band_hz"] = {
                "design": [float(hz[0]), float(hz[-1])],
                **numbers["resonance_band_hz"],
            }
        text.append(_design_text(d))
    tr = r.transmissibility
    if tr is not None:
        rows += _attenuation_rows(tr, r.attenuation_hz)
        numbers[f"{tr.first}_lower_than_cubic_hz"] = tr.lower_hz
        numbers[f"{tr.first}_higher_than_cubic_hz"] = tr.higher_hz
        text.append(_band_text(tr))
    payload = "the mounted telescope's mass properties" if d is not None and d.mounted else ""
    own = d is not None and d.yours is not None
    table = Table(
        "summary",
        ("Your design beside the references: " if own else "")
        + "Adopted (hexiso note-di optimum) against cubic design (note Table 4), "
        + (payload or ctx.payload_name),
        (
            "quantity",
            *(("your design",) if own else ()),
            "cubic (reference)" if own else "cubic",
            "adopted (reference)" if own else "adopted",
            "change (adopted against cubic)" if own else "change",
            "unit",
        ),
        tuple(rows),
        "as stated per row; dB = 20 log10 |T| (negative: less transmitted)",
    )
    _findings(ctx, text, numbers)
    return Presentation(text=tuple(text), numbers=numbers, tables=(table,) if rows else ())
