"""The verdict that opens the report: the design the study is about (the user's own, or
the adopted one), the RMS line of sight against the requirement, the disturbance it
rests on."""

from __future__ import annotations

from typing import Any

from hexiso.optics.requirement import requirement_verdict
from hexiso.report.document import Check, FigureItem, Presentation, Table
from hexiso.report.presenters.common import PresentContext, design_doc
from hexiso.study.configurations import configuration_dict, strut_text
from hexiso.study.steps.verdict import LOW_BAND_HZ, AdoptedDesign, Verdict, VerdictResult

__all__ = [
    "adopted_numbers",
    "verdict_table",
    "verdict_text",
]


Row = tuple[str, ...]


def _design_rows(a: AdoptedDesign, width: int) -> list[Row]:
    p = a.design.hexapod.parameters
    k = float(a.design.stiffness[0])
    pad = ("",) * (width - 4)
    rows: list[Row] = []
    if p is not None:
        rows += [
            (
                "R_P / R_B, payload / base joint radius",
                f"{p.payload_radius * 1e3:.1f} / {p.base_radius * 1e3:.1f}",
                "mm",
                "",
            ),
            (
                "phi / theta, payload / base joint pair angle",
                f"{p.payload_pair_angle_deg:.2f} / {p.base_pair_angle_deg:.2f}",
                "deg",
                "",
            ),
            ("H, platform separation", f"{p.height * 1e3:.1f}", "mm", ""),
        ]
    f = a.frequencies_hz
    length = f"{a.strut_length_m * 1e3:.1f}"
    rows += [
        _strut_row(a, k),
        *([] if a.stroke_m else [("strut length", length, "mm", "")]),
        (
            "h - h*, with the payload it carries",
            f"{a.h_minus_h_star_m:+.1e}",
            "m",
            "decoupled" if abs(a.h_minus_h_star_m) < 1e-6 else "not decoupled",
        ),
        ("natural frequencies", f"{f[0]:.3f}-{f[-1]:.3f}", "Hz", f"kappa {f[-1] / f[0]:.4f}"),
    ]
    if a.stroke_m:  # one row: the length and the stroke the load cases ask of it
        case = max(a.stroke_m, key=lambda c: a.stroke_m[c])
        rows.append(
            (
                "strut length / stroke (load cases of note Table 3)",
                f"{length} / {a.stroke_m[case] * 1e3:.3g}",
                "mm",
                f"stroke largest in case {case}",
            )
        )
    return [(*r, *pad) for r in rows]


def _strut_row(a: AdoptedDesign, k: float) -> Row:
    """The struts as evaluated: k and c of spring-dampers (how they are damped in the last
    column), any other model in words."""
    from hexiso.core.struts import SpringDamper

    struts = a.design.struts if a.isolator is None else a.isolator.isolator.struts
    how = "" if a.isolator is None else _short_damping(a.isolator.struts_given)
    if isinstance(struts, SpringDamper):
        c = float(struts.viscous_damping[0])
        return ("k / c, strut stiffness / damping", f"{k:.1f} / {c:.3g}", "N/m / N s/m", how)
    return ("struts, as evaluated", strut_text(struts), "", how)


def _short_damping(words: str) -> str:
    """How the struts are damped, shortened for the verdict table."""
    if words.startswith("c = 2 zeta k / omega_1 with "):
        return words.removeprefix("c = 2 zeta k / omega_1 with ").split(" at ")[0] + " at f_1"
    return words


def _los_rows(v: Verdict) -> list[Row]:
    """One row per configuration: the budget's worst case against the requirement, the
    design that meets it with the largest margin marked."""
    rows: list[Row] = []
    best = v.largest_margin  # the design that meets the requirement with the largest margin
    for conf, rms in v.rms_arcsec.items():
        s = v.budget.get(conf, {})
        speed = s.get("worst_speed_rpm")
        where = "" if speed is None else f", wheels {speed:.0f} rpm"
        mark = " (largest margin)" if conf == best else ""
        rows.append(
            (
                f"RMS LOS, {v.labels.get(conf, conf)}{mark}",
                f"{rms:.2e}",
                f"arcsec (worst{where})",
                requirement_verdict(rms, v.requirement_arcsec),
            )
        )
        if conf == v.first and v.tolerance_p99_arcsec is not None:
            which = "default" if v.tolerance_default else "[uncertainty]"
            rows.append(
                (
                    "  p99 under tolerances",
                    f"{v.tolerance_p99_arcsec:.2e}",
                    f"arcsec ({which}, {v.tolerance_samples} samples)",
                    requirement_verdict(v.tolerance_p99_arcsec, v.requirement_arcsec),
                )
            )
    if v.requirement_missed:
        rows.append(
            (
                "design to the requirement",
                "infeasible",
                "",
                "no design meets " + ", ".join(v.requirement_missed),
            )
        )
    a = v.attitude
    if a is not None:  # the attitude loop: stable or not, its smallest margins
        pm, gm = a["phase_margin_deg"], a["gain_margin_db"]
        ok = "margins met" if a["meets_margins"] else "margins NOT met"
        value = "unstable" if not a["stable"] else f"{pm:.1f} / {_inf(gm)}"
        rows.append(
            (
                f"attitude loop ({a['sensor']} sensor, {a['bandwidth_hz']:g} Hz)",
                value,
                "deg / dB",
                "UNSTABLE" if not a["stable"] else ok,
            )
        )
    return rows


def _inf(x: float | None) -> str:
    return "inf" if x is None else f"{x:.1f}"


def verdict_table(adopted: AdoptedDesign | None, verdict: Verdict | None) -> Table | None:
    """The verdict table: the design it is about (``adopted``: the user's own or the
    adopted one), then the budget's RMS line of sight per configuration, that design
    first. Returns None when neither part was computed."""
    rows: list[Row] = []
    if adopted is not None:
        rows += _design_rows(adopted, 4)
    if verdict is not None:
        rows += _los_rows(verdict)
    if not rows:
        return None
    req = f"; requirement {verdict.requirement_arcsec:g} arcsec RMS" if verdict else ""
    name = "the adopted design" if adopted is None or not adopted.label else adopted.label
    return Table(
        "verdict",
        f"Verdict: {name} and the RMS line of sight of the jitter budget{req}",
        ("quantity", "value", "unit", "verdict"),
        tuple(rows),
        "as stated per row",
    )


def disturbance_text(v: Verdict) -> str:
    """The disturbance the RMS verdict assumes."""
    if not v.scenario:
        return "No jitter budget was computed (the `budget` step did not run)."
    return (
        "The RMS is the jitter budget's worst case over the wheel speeds, "
        f"{v.band_hz[0]:g}-{v.band_hz[1]:g} Hz (sources and assumptions: the budget section)."
    )


def verdict_text(adopted: AdoptedDesign | None, verdict: Verdict | None, payload: str) -> str:
    """The verdict paragraph (Markdown) about ``adopted`` (the user's own design or the
    adopted one); "" when there is nothing to say."""
    parts: list[str] = []
    key = "optimal"
    if adopted is not None:
        key = adopted.key
        carried = "the telescope model's mass properties" if adopted.mounted else payload
        if adopted.problem:
            parts.append(
                f"The adopted isolator (the {adopted.problem} optimum for {carried}; no "
                "isolator of your own in the design file)"
            )
        else:
            parts.append(
                f"The isolator of the design file ({adopted.label or 'your design'}: "
                f"{_design_words(adopted)}), carrying {carried},"
            )
    if verdict is not None:
        req = verdict.requirement_arcsec
        rms = verdict.rms_arcsec
        if key in rms:
            parts.append(
                f"against the {req:g} arcsec RMS requirement: "
                f"**{requirement_verdict(rms[key], req)}** ({rms[key]:.2e} arcsec)"
                + (
                    f"; without an isolator the telescope {requirement_verdict(rms['none'], req)}"
                    if "none" in rms
                    else ""
                )
                + (
                    "; the references: "
                    + ", ".join(
                        f"{verdict.labels.get(k, k)} {requirement_verdict(rms[k], req)}"
                        for k in rms
                        if k not in (key, "none", "fsm")
                    )
                    if key == "design"
                    else ""
                )
                + "."
            )
        parts.append(disturbance_text(verdict))
    return "**Verdict.** " + " ".join(parts) if parts else ""


def _design_words(a: AdoptedDesign) -> str:
    """The design's geometry and struts in a few words."""
    p = a.design.hexapod.parameters
    geo = (
        f"R_P {p.payload_radius * 1e3:.1f} mm, R_B {p.base_radius * 1e3:.1f} mm, "
        f"H {p.height * 1e3:.1f} mm"
        if p is not None
        else f"general hexapod, H {a.design.hexapod.height * 1e3:.1f} mm"
    )
    struts = strut_text(a.design.struts if a.isolator is None else a.isolator.isolator.struts)
    return f"{geo}; {struts}"


def adopted_numbers(adopted: AdoptedDesign, verdict: Verdict | None) -> dict[str, Any]:
    """The entry of ``results.json`` of the adopted design, or of the user's own (SI);
    ``problem`` only for the adopted one, ``label``, ``role`` and ``isolator`` when the
    line of sight evaluated it."""
    d = adopted.design
    head: dict[str, Any] = {"problem": adopted.problem} if adopted.problem else {}
    if adopted.isolator is not None:
        head |= configuration_dict(adopted.isolator)
    return head | {
        "payload": "telescope model" if adopted.mounted else "study payload",
        "design": design_doc(d.hexapod, d.payload, d.stiffness, d.damping),
        "h_minus_h_star_m": adopted.h_minus_h_star_m,
        "frequencies_hz": adopted.frequencies_hz.tolist(),
        "strut_length_m": adopted.strut_length_m,
        "stroke_m": dict(adopted.stroke_m),
        "los_tx_low_arcsec": {} if verdict is None else dict(verdict.los_tx_low_arcsec),
        "los_tx_low_band_hz": list(LOW_BAND_HZ),
    }


def present_verdict(r: VerdictResult, ctx: PresentContext) -> Presentation:
    """The verdict section: one paragraph and one table (the report opens with it)."""
    numbers: dict[str, Any] = {}
    if r.adopted is not None:
        numbers["adopted_design"] = adopted_numbers(r.adopted, r.verdict)
    if r.yours is not None:
        numbers["your_design"] = adopted_numbers(r.yours, r.verdict)
    v = r.verdict
    if v is not None:
        numbers["verdict_about"] = v.first
        numbers["rms_arcsec"] = dict(v.rms_arcsec)
        numbers["requirement_arcsec"] = v.requirement_arcsec
        numbers["verdict"] = {
            k: requirement_verdict(x, v.requirement_arcsec) for k, x in v.rms_arcsec.items()
        }
        numbers["disturbance"] = v.scenario
        numbers["band_hz"] = list(v.band_hz)
        numbers["budget"] = v.budget
        if v.attitude is not None:
            numbers["attitude"] = {"null_means": "an infinite margin, or none found", **v.attitude}
        if v.tolerance_p99_arcsec is not None:
            numbers["tolerances"] = {
                "p99_worst_los_arcsec": v.tolerance_p99_arcsec,
                "samples": v.tolerance_samples,
                "default": v.tolerance_default,
                "verdict": requirement_verdict(v.tolerance_p99_arcsec, v.requirement_arcsec),
            }
        best = v.largest_margin
        numbers["largest_margin"] = {
            "null_means": "no design meets the requirement",
            "configuration": best,
            "label": None if best is None else v.labels.get(best, best),
        }
    text = verdict_text(r.about, r.verdict, ctx.payload_name)
    table = verdict_table(r.about, r.verdict)
    figures: tuple[FigureItem, ...] = ()
    if r.requirement is not None:
        from hexiso.report.presenters.requirement import requirement_figures

        figures = requirement_figures(r.requirement)
    return Presentation(
        text=(
            text or "No verdict: the optimisation and line-of-sight steps did not run.",
            _reading(r),
        ),
        numbers=numbers,
        tables=() if table is None else (table,),
        figures=figures,
        checks=_checks(r),
    )


def _checks(r: VerdictResult) -> tuple[Check, ...]:
    """The adopted design is decoupled for the payload it carries, and so it follows the
    base below its modes like the hard-mounted telescope."""
    out: list[Check] = []
    a, v = r.adopted, r.verdict
    # with the user's design the adopted one is a reference: its checks say so
    ref = "" if r.yours is None else "the reference note-di optimum: "
    if a is not None and a.mounted:
        out.append(
            Check(
                f"{ref}adopted design decoupled for the mounted telescope: |h - h*| < 1e-6 m",
                abs(a.h_minus_h_star_m) < 1e-6,
                f"h - h* = {a.h_minus_h_star_m:+.2e} m",
            )
        )
    if v is not None and {"none", "optimal"} <= set(v.los_tx_low_arcsec):
        lo, hi = LOW_BAND_HZ
        ratio = v.los_tx_low_arcsec["optimal"] / v.los_tx_low_arcsec["none"]
        out.append(
            Check(
                f"{ref}tx line of sight at {lo:g}-{hi:g} Hz within a factor 2 of the "
                "hard-mounted telescope's (no static tilt from the isolator)",
                0.5 <= ratio <= 2.0,
                f"adopted {v.los_tx_low_arcsec['optimal']:.2e}, hard-mounted "
                f"{v.los_tx_low_arcsec['none']:.2e} arcsec (ratio {ratio:.3g})",
            )
        )
    return tuple(out)


def _reading(r: VerdictResult) -> str:
    """How to read the verdict table (after it)."""
    text = (
        'Verdict words: "meets with margin Rx" when the RMS is R times below the '
        'requirement, "fails by Rx" when it is R times above. '
        + (
            "Your design (the design file's [hexapod] and [struts], its struts as given) "
            "comes first in every later section; the note-di optimum for this payload and "
            "note Table 4's cubic hexapod are references beside it."
            if r.yours is not None
            else "The design file gives no isolator of its own: the adopted design (the "
            "note-di optimum for the payload it carries) is the isolator of every later "
            "section, note Table 4's cubic hexapod the reference."
        )
        + " The strut stroke is the largest strut elongation amplitude over the harmonic "
        "load cases of note Table 3 on the flexible telescope."
    )
    if r.verdict is not None and r.verdict.scenario:
        text += (
            " Bring the mission's sources as `[disturbance]` and its bus as `[bus]` "
            "(docs/jitter.md)."
        )
    if r.adopted is not None and r.adopted.mounted:
        text += (
            " The note's own problems are solved for the reference payload in the "
            "optimisation section (the comparison with note Tables 1 and 2)."
        )
    return text
