"""The wavefront error and the image quality of a budget (docs/wavefront.md).

:func:`run_wavefront` fits the built-in telescope's mirrors (their Zernike terms per
telescope coordinate, combined in the pupil: :func:`hexiso.optics.wfe.mirror_wavefront`),
takes the budget's sources onto them through every configuration
(:func:`hexiso.optics.wfe.wavefront_budget`) and gives per configuration the image
quality at ``[optics]``'s wavelength and detector: the Strehl ratio of the wavefront error
(Marechal, Z5 and up with focus), the Strehl loss of the budget's jitter and the jitter's
MTF at the detector's Nyquist frequency. The first telescope modes' Zernike content says
which mirror deformation each mode carries.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from hexiso.errors import InputError

if TYPE_CHECKING:
    from hexiso.optics.budget import BudgetInputs, JitterBudget
    from hexiso.optics.image_quality import OpticsSettings
    from hexiso.optics.jitter import JitterAnalysis
    from hexiso.optics.wfe import MirrorSurface, MirrorWavefront, WavefrontBudget
    from hexiso.structure.superelement import Superelement
    from hexiso.telescope.design import TelescopeDesign

__all__ = [
    "IMAGE_HEADER",
    "MODE_HEADER",
    "WavefrontRun",
    "image_rows",
    "mirrors_of",
    "mode_rows",
    "run_wavefront",
]

#: The telescope modes whose content is given.
MODES = 6
#: The columns of :func:`image_rows`.
IMAGE_HEADER = (
    "configuration", "RMS WFE Z5+ (nm)", "per mirror (nm)", "focus (nm)",
    "terms carrying it (coupled mode)", "Strehl (WFE)",
    "jitter per axis (mas)", "Strehl (jitter)", "jitter MTF at Nyquist", "requirement",
)  # fmt: skip
#: The columns of :func:`mode_rows`.
MODE_HEADER = ("mode", "frequency (Hz)", "primary share", "terms carrying it", "fit residual")


@dataclass(frozen=True, eq=False)
class WavefrontRun:
    """The wavefront error and the image quality of every configuration.

    Attributes
    ----------
    mirrors : MirrorWavefront
    budget : WavefrontBudget
    optics : OpticsSettings
    image : dict of str to dict of str to float
        Per configuration: ``strehl_wfe``, ``jitter_rad`` (per axis), ``strehl_jitter``,
        ``mtf_nyquist``, and each mirror's own RMS WFE (Z5 and up, its sag error doubled,
        each tonal source at that mirror's worst speed) as ``<mirror>_rms_wfe_m``.
    diameter_m : float
        The aperture's diameter of the jitter's Strehl loss, m.
    nyquist_cycles_per_rad : float
    frequencies_hz : (n,) ndarray
        The telescope's fixed-interface modes, Hz.
    mode_shapes : dict of str to ((k, 2) ndarray, (k, m) ndarray)
        Per mirror its nodes' (x, y) about the axis (m) and the first modes' sag error at
        each (m per unit modal coordinate).
    fit_residual : dict of str to (modes,) ndarray
        Per mirror, the RMS the Zernike fit leaves of each of the first :data:`MODES`
        modes' deformation over the deformation's RMS.
    """

    mirrors: MirrorWavefront
    budget: WavefrontBudget
    optics: OpticsSettings
    image: dict[str, dict[str, float]]
    diameter_m: float
    nyquist_cycles_per_rad: float
    frequencies_hz: Any = field(repr=False, default=None)
    mode_shapes: dict[str, tuple[Any, Any]] = field(repr=False, default_factory=dict)
    fit_residual: dict[str, Any] = field(repr=False, default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready, SI: the budget per configuration with its image quality, the
        settings, the first modes' content."""
        b = self.budget.as_dict()
        req = self.optics.wfe_requirement_m
        for c, d in b["configurations"].items():
            d.update(self.image[c])
            if req is not None:
                d["meets_wfe_requirement"] = bool(d["rms_wfe_m"] <= req)
        return {
            **b,
            "wavelength_m": self.optics.wavelength_m,
            "pixel_pitch_m": self.optics.pixel_pitch_m,
            **({"wfe_requirement_m": req} if req is not None else {}),
            "diameter_m": self.diameter_m,
            "nyquist_cycles_per_rad": self.nyquist_cycles_per_rad,
            "terms_fitted": {k: s.zernike.terms for k, s in self.mirrors.surfaces.items()},
            "modes": mode_content(self, MODES),
        }


def mirrors_of(design: TelescopeDesign | None, imported: Any = None) -> dict[str, MirrorSurface]:
    """The mirrors of a telescope: the built-in ``design``'s, or those of a superelement
    file's surfaces (``imported``: an ImportedSuperelement).

    Raises
    ------
    InputError
        For a superelement file without surfaces.
    """
    from hexiso.optics.wfe import builtin_mirrors, imported_mirrors

    if design is not None:
        return builtin_mirrors(design)
    surfaces = () if imported is None else imported.model.surfaces
    if not surfaces:
        raise InputError(
            "superelement", "no /surfaces", "a superelement file with its mirrors' surface "
            "points (/surfaces: docs/superelement.md), or the built-in telescope",
        )  # fmt: skip
    return imported_mirrors(surfaces)


def run_wavefront(
    superelement: Superelement,
    mirrors: Mapping[str, MirrorSurface],
    analysis: JitterAnalysis,
    inputs: BudgetInputs,
    budget: JitterBudget,
    optics: OpticsSettings,
    *,
    shapes: int = 4,
) -> WavefrontRun:
    """The wavefront error and the image quality of ``budget``'s configurations, the
    telescope reduced to ``superelement`` with its ``mirrors`` (:func:`mirrors_of`; the
    first is the aperture of the jitter's Strehl loss); the first ``shapes`` modes'
    deformation of each mirror kept for the pictures."""
    from hexiso.optics.image_quality import (
        jitter_mtf,
        jitter_strehl,
        marechal_strehl,
        nyquist_cycles_per_rad,
    )
    from hexiso.optics.wfe import mirror_wavefront, wavefront_budget
    from hexiso.units import ARCSEC

    surfaces = dict(mirrors)
    mw = mirror_wavefront(superelement, surfaces, optics.zernike_terms)

    def budget_of(rows: Any) -> Any:
        return wavefront_budget(
            analysis, rows, inputs.sources, inputs.bus, budget.frequencies_hz,
            speed_points=inputs.settings.speed_points,
        )  # fmt: skip

    wfe = budget_of(mw.pupil_rows)
    # each mirror's own WFE (its sag error doubled by the reflection), its own worst speeds
    own = {
        k: {c: w.rms_m for c, w in budget_of(abs(m.pupil_sign) * mw.surface_rows[k])
            .configurations.items()}
        for k, m in surfaces.items()
    }  # fmt: skip
    D = 2.0 * float(next(iter(surfaces.values())).outer_radius)
    nyq = nyquist_cycles_per_rad(optics.pixel_pitch_m, float(analysis.efl))
    image = {}
    for c, w in wfe.configurations.items():
        total = float(np.hypot(w.rms_m, w.focus_rms_m))
        # the budget's worst case combines both axes: sigma per axis, the jitter isotropic
        sigma = budget.worst_arcsec(c) * ARCSEC / np.sqrt(2.0)
        image[c] = {
            "strehl_wfe": float(marechal_strehl(total, optics.wavelength_m)),
            "jitter_rad": float(sigma),
            "strehl_jitter": float(jitter_strehl(sigma, D, optics.wavelength_m)),
            "mtf_nyquist": float(jitter_mtf(sigma, nyq)),
        }
    freqs = np.asarray(superelement.modal_frequencies_hz, float)
    k = min(max(shapes, MODES), freqs.size)
    deformed, residual = {}, {}
    for name, m in surfaces.items():  # each mode's sag error at each node, m per unit
        R = np.asarray(superelement.recovery[m.node_set])[:, 6 : 6 + k]
        X = np.asarray(superelement.coordinates[m.node_set]) - np.asarray(m.vertex)
        e = mw.surfaces[name].error_of(R)
        deformed[name] = (X[:, :2], e[:, :shapes])
        # what the fit leaves of each mode's deformation (the fit's residual), a share
        whole = np.asarray(mw.surfaces[name].rms(R), float)
        left = np.asarray(mw.surfaces[name].zernike.residual_rms(e), float)
        residual[name] = np.where(whole > 0, left / np.where(whole > 0, whole, 1.0), 0.0)
    for c in image:
        image[c].update({f"{k}_rms_wfe_m": own[k][c] for k in own})
    return WavefrontRun(mw, wfe, optics, image, D, nyq, freqs, deformed, residual)


def mode_content(run: WavefrontRun, count: int) -> list[dict[str, Any]]:
    """The first ``count`` telescope modes: frequency, the primary's share of the two
    mirrors' own WFE (Z5 and up, squared) per unit modal coordinate, and the three pupil
    terms carrying most of it."""
    from hexiso.optics.wfe import FIRST_KEPT
    from hexiso.optics.zernike import zernike_name

    pupil = run.mirrors.mode_content(count)[:, FIRST_KEPT - 1 :]
    # each mirror's own wavefront error (twice its sag error) per unit modal coordinate
    own = {k: np.sum(np.square(r[FIRST_KEPT - 1 :, 6 : 6 + count]), axis=0)
           for k, r in run.mirrors.surface_rows.items()}  # fmt: skip
    every = np.sum(list(own.values()), axis=0)
    out = []
    for i, a in enumerate(pupil):
        total = float(np.sum(a**2))
        m1 = own.get("primary")
        share = float(m1[i] / every[i]) if m1 is not None and every[i] > 0 else 0.0
        top = np.argsort(a**2)[::-1][:3]
        terms = [
            {
                "j": int(j) + FIRST_KEPT,
                "name": zernike_name(int(j) + FIRST_KEPT),
                "share": float(a[j] ** 2 / total) if total > 0 else 0.0,
            }
            for j in top
        ]
        f = float(run.frequencies_hz[i])
        left = {k: float(r[i]) for k, r in run.fit_residual.items() if i < r.size}
        out.append({"mode": i + 1, "frequency_hz": f, "primary_share": share, "top_terms": terms,
                    "fit_residual": left})  # fmt: skip
    return out


def _terms(top: list[dict[str, Any]]) -> str:
    return ", ".join(f"{t['name']} {100 * t['share']:.0f} %" + _mode(t) for t in top)


def _mode(t: Mapping[str, Any]) -> str:
    """`` (mode 344 Hz)``: the coupled mode nearest the term's peak, when known."""
    return f" (mode {t['coupled_mode_hz']:.4g} Hz)" if "coupled_mode_hz" in t else ""


def image_rows(run: WavefrontRun, names: Mapping[str, str]) -> list[list[str]]:
    """The rows of :data:`IMAGE_HEADER`, one per configuration (``names``: its label)."""
    from hexiso.units import ARCSEC

    d = run.as_dict()
    req = run.optics.wfe_requirement_m
    rows = []
    for c, v in d["configurations"].items():
        verdict = "" if req is None else ("meets" if v["meets_wfe_requirement"] else "fails")
        rows.append(
            [
                names.get(c, c), f"{1e9 * v['rms_wfe_m']:.3g}", _mirrors(run, v),
                f"{1e9 * v['focus_rms_m']:.3g}",
                _terms(v["top_terms"]), f"{v['strehl_wfe']:.6f}",
                f"{1e3 * v['jitter_rad'] / ARCSEC:.3g}",
                f"{v['strehl_jitter']:.6f}", f"{v['mtf_nyquist']:.6f}", verdict,
            ]
        )  # fmt: skip
    return rows


def _mirrors(run: WavefrontRun, v: Mapping[str, Any]) -> str:
    """``primary 0.1, secondary 0.05``: each mirror's own RMS WFE, nm."""
    return ", ".join(f"{k} {1e9 * v[f'{k}_rms_wfe_m']:.3g}" for k in run.mirrors.surfaces)


def mode_rows(run: WavefrontRun, count: int = MODES) -> list[list[str]]:
    """The rows of :data:`MODE_HEADER`: the first ``count`` telescope modes."""
    return [
        [str(m["mode"]), f"{m['frequency_hz']:.4g}", f"{100 * m['primary_share']:.0f} %",
         _terms(m["top_terms"]),
         ", ".join(f"{k} {100 * v:.2g} %" for k, v in m["fit_residual"].items())]
        for m in mode_content(run, count)
    ]  # fmt: skip
