"""Presenter of the ``jitter`` step: the line-of-sight table, checks, note Fig. 5."""

from __future__ import annotations

from typing import Any

import numpy as np

from hexiso.optics.coupled import los_table_rows
from hexiso.reference import NOTE_TABLE5_HZ
from hexiso.report.document import Check, FigureItem, Presentation, Table, figure_spec
from hexiso.report.presenters.common import PresentContext, isolators_table
from hexiso.report.presenters.fig5 import fig5_table, los_at, los_symmetry
from hexiso.study.steps.jitter import JitterResult

__all__ = ["JITTER_CHECK_HZ", "present_jitter"]

#: The frequencies at which the isolation of the line of sight is checked, Hz.
JITTER_CHECK_HZ = (10.0, 30.0, 100.0)
#: The lateral load cases whose isolation is checked.
_LATERAL = ("tx", "ty", "rx", "ry")


def _los_table(r: JitterResult) -> Table:
    """Peak and LOS at the check frequencies per load case and configuration.

    The rows of :func:`hexiso.optics.coupled.los_table_rows`, as ``hexiso jitter`` prints.
    """
    names = configuration_names(r)
    rows = [
        (case, names.get(conf, conf), f"{peak:.3e}", f"{fp:.3g}", *(f"{v:.3e}" for v in at))
        for case, conf, peak, fp, at in los_table_rows(r.los, JITTER_CHECK_HZ)
    ]
    return Table(
        "los-summary",
        f"Line of sight per load case and configuration ({telescope_words(r)}, "
        f"{r.superelement.n_modes} fixed-interface modes, {r.telescope_damping}; each "
        "isolator's struts as in the table of the evaluated isolators)",
        (
            "load case",
            "configuration",
            "max LOS (arcsec)",
            "at (Hz)",
            *(f"LOS at {fq:g} Hz (arcsec)" for fq in JITTER_CHECK_HZ),
        ),
        tuple(rows),
        "arcsec (object space), Hz",
        "note Fig. 5",
    )


def telescope_words(r: JitterResult) -> str:
    """The telescope in words: the built-in FE model, or the superelement file."""
    if r.imported:
        return f"imported telescope, superelement file `{r.telescope_file}`"
    return "built-in telescope FE model"


def configuration_names(r: JitterResult) -> dict[str, str]:
    """The label of each configuration of the line of sight (``none``, the isolators,
    ``fsm``)."""
    return r.labels


def configurations_numbers(r: JitterResult) -> dict[str, Any]:
    """Each configuration's ``label`` and ``role`` with its ``isolator`` (the
    parameters, SI); ``none`` with its ``mounting``, ``fsm`` with the isolator it is on
    (:func:`hexiso.services.isolators.configuration_descriptions`)."""
    return r.descriptions


def _none_peak_hz(r: JitterResult) -> float:
    return float(r.los.frequencies_hz[np.argmax(r.los.los_arcsec("tx", "none"))])


def _checks(r: JitterResult) -> tuple[Check, ...]:
    """The checks of note section VI."""
    los = r.los
    confs = los.configurations
    tx_peak = max(float(los.los_arcsec("tx", c).max()) for c in confs)
    axial = max(float(los.los_arcsec(c, k).max()) for c in ("tz", "rz") for k in confs)
    sym = los_symmetry(r)
    first_key = r.first
    missed = [
        f"{c} at {fq:g} Hz"
        for c in _LATERAL
        for fq in JITTER_CHECK_HZ
        if not los_at(r, c, first_key, fq) < los_at(r, c, "none", fq)
    ]
    reduces = not missed
    first, first_part = r.first_mode
    none_peak_f = _none_peak_hz(r)
    cubic_modes = r.isolator_modes_hz["cubic"][:6]
    dev = float(np.max(np.abs(cubic_modes / np.array(NOTE_TABLE5_HZ) - 1)))
    general = (
        Check(
            f"{configuration_names(r)[first_key]}: the isolator reduces the LOS at 10, 30 "
            "and 100 Hz (tx, ty, rx, ry)",
            reduces,
            "" if reduces else "not at " + ", ".join(missed),
        ),
    )
    if r.imported:
        # an imported telescope need not be axisymmetric nor the note's
        return general
    return (
        Check(
            "z and rz load cases: LOS below 1e-3 of the tx peak (symmetry)",
            axial < 1e-3 * tx_peak,
            f"max {axial:.3e} arcsec against tx peak {tx_peak:.3e}",
        ),
        Check(
            "tx and ty curves agree within 1 %, as do rx and ry",
            sym < 0.01,
            f"largest relative difference {sym:.2e}",
        ),
        general[0],
        Check(
            "without isolator the LOS peaks at the first telescope mode (note: 285 Hz)",
            bool(abs(none_peak_f / first - 1) < 0.01) if r.superelement.n_modes else False,
            f"peak at {none_peak_f:.1f} Hz; first mode {first:.1f} Hz ({first_part})",
        ),
        Check(
            "cubic isolator modes with the flexible telescope within 3 % of note Table 5",
            dev < 0.03,
            "modes "
            + ", ".join(f"{x:.3f}" for x in cubic_modes)
            + f" Hz; largest deviation {dev * 100:.2f} %",
        ),
    )


def _text(r: JitterResult) -> tuple[str, ...]:
    js = r.settings
    names = configuration_names(r)
    on = "; ".join(f"`{k}`: {names[k]}" for k in r.isolators)
    text: tuple[str, ...] = (
        f"The telescope superelement sits on each evaluated isolator ({on}) and directly "
        f"on the bus (`none`: {names['none']}, {r.mount.description}); `fsm` is "
        f"{r.configurations[r.fsm_base].label} with a fast "
        f"steering mirror of {js.fsm_bandwidth_hz:g} Hz bandwidth acting on the line of "
        "sight. Load cases of note Table 3: "
        f"{js.translational_acceleration:g} m/s^2 along x, y, z and "
        f"{js.angular_acceleration:g} rad/s^2 about x, y, z, from {js.fmin_hz:g} to "
        f"{js.fmax_hz:g} Hz ({r.los.frequencies_hz.size} frequencies, refined around every "
        f"resonance). Telescope damping: {r.telescope_damping}.",
        (
            f"The telescope is the superelement file `{r.telescope_file}`: the optics' "
            "rigid-body motions are its output rows and L_img (note Eq. 19) its sensitivity "
            "(docs/superelement.md)."
            if r.imported
            else "The telescope is the built-in FE model. The optical sensitivity L_img "
            "(note Eq. 19) comes from the prescription and is checked by ray tracing; the "
            "rigid-body motions of M1, M2 and the detector are area-weighted fits of their "
            "FE nodes (note Eqs. 16-18)."
        ),
        "The RMS line of sight is the jitter budget's (next section): the sources "
        "through the bus to these coupled models.",
    )
    if r.adopted_source == "own":
        text = (
            *text,
            "Without the optimisation step in this study, the `optimal` isolator is the "
            "note-di optimum for this payload, computed by this step.",
        )
    not_reduced = [
        f"{c} at {fq:g} Hz"
        for c in _LATERAL
        for fq in JITTER_CHECK_HZ
        if not los_at(r, c, "cubic", fq) < los_at(r, c, "none", fq)
    ]
    if not_reduced:
        text = (
            *text,
            f"The {names['cubic']} isolator does not reduce the LOS at: "
            + ", ".join(not_reduced)
            + " (its lateral modes rock the telescope).",
        )
    return text


def _mode_text(r: JitterResult) -> str:
    """The first telescope mode in words: ``285 Hz, frame`` (the part when known)."""
    first, part = r.first_mode
    return f"{first:.0f} Hz" + (f", {part}" if part else "")


def _highlights(r: JitterResult) -> tuple[str, ...]:
    names = configuration_names(r)
    others = ", ".join(
        f"{names[k]} to {los_at(r, 'tx', k, 100):.2e}" for k in r.isolators if k != r.first
    )
    return (
        f"Line of sight (note Fig. 5): without isolator the tx case peaks at "
        f"{float(np.max(r.los.los_arcsec('tx', 'none'))):.3g} arcsec at "
        f"{_none_peak_hz(r):.0f} Hz (first telescope mode {_mode_text(r)}); at "
        f"100 Hz {names[r.first]} cuts the tx LOS from {los_at(r, 'tx', 'none', 100):.2e} to "
        f"{los_at(r, 'tx', r.first, 100):.2e} arcsec" + (f", {others}." if others else "."),
    )


def _figures(r: JitterResult) -> tuple[FigureItem]:
    from hexiso.optics.plots import CONFIGURATION_STYLES, plot_los_panels

    first, first_part = r.first_mode
    label = f"{first:.0f} Hz: first telescope mode" + (f" ({first_part})" if first_part else "")
    annotate: dict[str, float] = {label: first} if r.superelement.n_modes else {}
    names = configuration_names(r)
    curves = "; ".join(
        f"{line_words(CONFIGURATION_STYLES.get(k, {}))}: {names[k]}" for k in r.los.configurations
    )
    return (
        FigureItem(
            "los-panels",
            figure_spec(plot_los_panels, r.los, annotate=annotate, labels=dict(names)),
            "Line-of-sight magnitude (arcsec, object space) per load case, "
            f"{telescope_words(r)}; {curves}",
            "note Fig. 5",
        ),
    )


def line_words(style: Any) -> str:
    """A curve's line style in words (``dashed``, ``solid``, ``heavy solid``, ...)."""
    ls = {"--": "dashed", "-": "solid", ":": "dotted", "-.": "dash-dot"}.get(
        str(style.get("ls", "-")), "solid"
    )
    return ("heavy " if float(style.get("lw", 1.5)) >= 2.0 else "") + ls


def present_jitter(r: JitterResult, ctx: PresentContext) -> Presentation:
    """The line-of-sight section: table, checks, note Fig. 5."""
    numbers: dict[str, Any] = {
        "line_of_sight": r.los.as_dict(),
        "sensitivity": r.sensitivity,
        "isolator_modes_hz": {k: v.tolist() for k, v in r.isolator_modes_hz.items()},
        "telescope_modes_hz": r.superelement.modal_frequencies_hz.tolist(),
        "state_space_states": r.state_space_states,
        "adopted_design_source": r.adopted_source,
        "telescope_damping": r.telescope_damping,
        "telescope": r.telescope,
        "configurations": configurations_numbers(r),
    }
    fig5 = None if r.imported else fig5_table(r)  # the note's statements: its telescope
    return Presentation(
        text=_text(r),
        numbers=numbers,
        tables=(isolators_table(r.configurations), _los_table(r))
        + (() if fig5 is None else (fig5,)),
        figures=_figures(r),
        checks=_checks(r),
        highlights=_highlights(r),
    )
