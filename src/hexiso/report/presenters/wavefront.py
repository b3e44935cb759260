"""Presenter of the ``wavefront`` step: the mirrors' deformation in the telescope's first
modes, the dynamic wavefront error of each configuration and the image quality."""

from __future__ import annotations

from hexiso.report.document import Check, FigureItem, Presentation, Table, figure_spec
from hexiso.report.presenters.common import PresentContext
from hexiso.study.steps.wavefront import WavefrontStepResult

__all__ = ["present_wavefront"]


def present_wavefront(r: WavefrontStepResult, ctx: PresentContext) -> Presentation:
    """The wavefront error and image quality section."""
    from hexiso.optics.wavefront_plots import plot_mode_deformation
    from hexiso.services.wavefront import IMAGE_HEADER, MODE_HEADER, image_rows, mode_rows

    run = r.run
    o = run.optics
    names = r.budget.jitter.labels
    numbers = run.as_dict()
    fitted = ", ".join(f"{k} {v}" for k, v in numbers["terms_fitted"].items())
    text = (
        "Each mirror's reflecting face, its rigid-body fit (the line of sight's) removed, as "
        "the sag error along the optical axis (the prescription's slope), fitted jointly by "
        "area-weighted least squares to Noll's unit-RMS Zernike terms on its outer radius "
        f"(the terms its nodes determine: {fitted}; on the primary's annulus and on a mesh "
        "they are not orthogonal). In the pupil each mirror's terms add, doubled by the "
        "reflection and signed by the light's direction; Z1-Z3 are the line of sight's, the "
        "RMS is over Z5 and up, focus (Z4) apart.",
        "The budget's sources through each configuration onto the pupil's terms (each tonal "
        "source at its speed of largest WFE). Image quality at "
        f"{1e9 * o.wavelength_m:g} nm on the {run.diameter_m:.3g} m aperture: the Strehl ratio "
        "of the WFE (Marechal), that of the jitter (the budget's worst case per axis, "
        "Gaussian) and the jitter MTF at the Nyquist frequency of "
        f"{1e6 * o.pixel_pitch_m:g} um pixels.",
    )
    tables = (
        Table(
            "wavefront-modes",
            "The telescope's first fixed-interface modes: the share of the primary in the "
            "two mirrors' own WFE and the pupil's terms carrying it (per unit modal coordinate)",
            MODE_HEADER,
            tuple(tuple(x) for x in mode_rows(run)),
            "Hz; shares of the variance (Z5 and up)",
        ),
        Table(
            "wavefront-budget",
            "Dynamic wavefront error and image quality per configuration (the budget's sources)",
            IMAGE_HEADER,
            tuple(tuple(x) for x in image_rows(run, names)),
            "nm of WFE (pupil), mas per axis, Strehl and MTF dimensionless",
        ),
    )
    figures = (
        FigureItem(
            "wavefront-modes",
            figure_spec(plot_mode_deformation, run.mode_shapes, list(run.frequencies_hz)),
            "The mirrors in the telescope's first modes: each surface node at its (x, y), "
            "coloured by the sag error with the rigid-body fit removed, each mode scaled to "
            "its largest over both mirrors (the shape; a mode's scale is arbitrary).",
        ),
    )
    configs = numbers["configurations"]
    iso = {c: v for c, v in configs.items() if c != "none"}
    checks = (
        Check(
            "every isolator cuts the mirrors' deformation of the hard-mounted telescope",
            "none" in configs and all(v["rms_wfe_m"] < configs["none"]["rms_wfe_m"]
                                      for v in iso.values()),
            ", ".join(f"{names.get(c, c)} {1e9 * v['rms_wfe_m']:.3g} nm"
                      for c, v in configs.items()),
        ),
    )  # fmt: skip
    first = r.budget.jitter.first
    v = configs.get(first)
    highlight = (
        f"Wavefront error of {names.get(first, first)}: {1e9 * v['rms_wfe_m']:.3g} nm RMS "
        f"(Z5+), Strehl {v['strehl_wfe']:.6f} from the WFE and {v['strehl_jitter']:.4f} from "
        f"the jitter at {1e9 * o.wavelength_m:g} nm."
        if v is not None
        else ""
    )
    return Presentation(
        text=text, numbers=numbers, tables=tables, figures=figures, checks=checks,
        highlights=(highlight,) if highlight else (),
    )  # fmt: skip
