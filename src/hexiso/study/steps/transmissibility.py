"""Step ``transmissibility``: base motion at O_B to payload motion at O_P, each design.

The designs are the study's isolators (:mod:`hexiso.study.configurations`) under the
labels of this step: ``design`` (the user's own, its struts as given), ``adopted`` (the
note-di optimum) and ``cubic`` (note Table 4)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexiso.response.grid import intervals
from hexiso.study.configurations import StudyIsolator, study_isolators
from hexiso.study.step import StepContext
from hexiso.study.steps.optimisation import OptimisationResult

__all__ = [
    "BAND_MARGIN_DB",
    "DOF",
    "HybridComparison",
    "TransmissibilityResult",
    "transmissibility_step",
]

#: Smallest difference of two transmissibilities counted as better or worse, dB.
BAND_MARGIN_DB = 1.0
#: The DOF order of the responses.
DOF = ("x", "y", "z", "rx", "ry", "rz")
#: The hybrid's high-frequency isolation is compared at this many times the first mode.
HIGH_FACTOR = 100.0


@dataclass(frozen=True, eq=False)
class HybridComparison:
    """The hybrid design beside the passive one it is made of (rigid payload).

    Attributes
    ----------
    passive : str
        The passive design's label (``adopted``).
    first_mode_hz : float
        The passive design's first isolator mode, Hz: both are compared about it.
    peak, high : dict of str to float
        Per design (``passive``, ``hybrid``): the largest singular value of the
        transmissibility from a tenth of the first mode to ``HIGH_FACTOR / 3`` times it,
        and at ``HIGH_FACTOR`` times it (:func:`hexiso.response.active.peak_and_high`).
    smallest_damping : dict of str to float
        Per design: the smallest damping ratio of its isolator pole pairs.
    poles : (6,) complex ndarray
        The hybrid's isolator pole pairs (upper half plane), rad/s.
    loop : LoopDesign
        The hybrid's root locus and isolation trade
        (:func:`hexiso.response.active.loop_design`).
    """

    passive: str
    first_mode_hz: float
    peak: dict[str, float]
    high: dict[str, float]
    smallest_damping: dict[str, float]
    poles: NDArray[np.complex128]
    loop: Any

    @property
    def peak_fall_db(self) -> float:
        """How much lower the hybrid's peak is, dB (> 0: lower)."""
        return float(20 * np.log10(self.peak[self.passive] / self.peak["hybrid"]))

    @property
    def high_fall_db(self) -> float:
        """How much less the hybrid transmits at ``HIGH_FACTOR`` x the first mode, dB."""
        return float(20 * np.log10(self.high[self.passive] / self.high["hybrid"]))

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: every attribute but the loop and the poles, the hybrid's isolator
        modes (``frequencies_hz``, ``|s| / 2 pi``; ``damping_ratios``, ``-Re s / |s|``),
        the falls in dB, the gain."""
        return {
            "passive": self.passive,
            "first_mode_hz": self.first_mode_hz,
            "high_at_hz": HIGH_FACTOR * self.first_mode_hz,
            "peak": dict(self.peak),
            "high": dict(self.high),
            "smallest_damping_ratio": dict(self.smallest_damping),
            "frequencies_hz": (np.abs(self.poles) / (2 * np.pi)).tolist(),
            "damping_ratios": (-self.poles.real / np.abs(self.poles)).tolist(),
            "peak_fall_db": self.peak_fall_db,
            "high_fall_db": self.high_fall_db,
            "gain": self.loop.gain,
        }


def _hybrid(evaluated: dict[str, StudyIsolator], passive: str) -> HybridComparison:
    """The hybrid (``evaluated["hybrid"]``) against ``evaluated[passive]``."""
    from hexiso.response import rigid_model
    from hexiso.response.active import damping_ratios, isolator_poles, loop_design, peak_and_high

    models = {
        k: rigid_model(c.design.hexapod, c.design.payload, c.isolator.struts)
        for k, c in evaluated.items()
        if k in (passive, "hybrid")
    }
    f1 = float(models[passive].natural_frequencies_hz()[0])
    pairs = {k: peak_and_high(m, f1, HIGH_FACTOR) for k, m in models.items()}
    poles = {k: isolator_poles(m, strict=False) for k, m in models.items()}
    zeta = {k: float(np.min(damping_ratios(p))) for k, p in poles.items()}
    return HybridComparison(
        passive,
        f1,
        {k: p for k, (p, _) in pairs.items()},
        {k: h for k, (_, h) in pairs.items()},
        zeta,
        poles["hybrid"],
        loop_design(models["hybrid"]),
    )


@dataclass(frozen=True, eq=False)
class TransmissibilityResult:
    """The transmissibility of each design, the first one the study is about.

    Attributes
    ----------
    frequencies_hz : (n,) ndarray, Hz
    damping_ratio : float
        zeta of the lowest mode given to the references' undamped struts.
    struts : dict of str to StrutModel
        The strut models as evaluated, by label (``design``, ``adopted``, ``cubic``).
    responses : dict of str to FrequencyResponse
        The transmissibility (6, 6) per frequency, by label.
    summaries : dict of str to TransmissibilitySummary
        Peaks, isolation frequency, attenuation at ``attenuation_hz``, by label.
    lower_hz, higher_hz : dict of str to list of [float, float]
        Per DOF: frequency bands (Hz) where the first design transmits at least
        ``BAND_MARGIN_DB`` less (more) than note Table 4; empty with only that one.
    baseline_is_table4 : bool
    configurations : dict of str to StudyIsolator
        Each design's label, role and strut damping, by label.
    hybrid : HybridComparison or None
        With ``[control]``: the hybrid beside the adopted passive design.
    """

    frequencies_hz: NDArray[np.float64]
    damping_ratio: float
    struts: dict[str, Any]
    responses: dict[str, Any]
    summaries: dict[str, Any]
    lower_hz: dict[str, list[list[float]]]
    higher_hz: dict[str, list[list[float]]]
    baseline_is_table4: bool
    configurations: dict[str, StudyIsolator] = field(default_factory=dict)
    hybrid: HybridComparison | None = None

    @property
    def first(self) -> str:
        """The label of the design the study is about."""
        return next(iter(self.responses))


def _bands(f: NDArray[np.float64], responses: dict[str, Any]) -> tuple[dict, dict]:
    """Bands where the first design transmits at least 1 dB less (more) than the cubic."""
    lower: dict[str, list[list[float]]] = {}
    higher: dict[str, list[list[float]]] = {}
    first = next(iter(responses))
    if first != "cubic":
        da = np.abs(responses[first].diagonal())
        dc = np.abs(responses["cubic"].diagonal())
        margin = 10 ** (BAND_MARGIN_DB / 20)
        for j, dof in enumerate(DOF):
            lower[dof] = intervals(f, da[:, j] * margin < dc[:, j])
            higher[dof] = intervals(f, da[:, j] > dc[:, j] * margin)
    return lower, higher


def transmissibility_step(
    ctx: StepContext, optimisation: OptimisationResult | None = None
) -> TransmissibilityResult:
    """Transmissibility of each design: the user's own (when the file gives one), the
    adopted (note-di optimum) and note Table 4's cubic design.

    Parameters
    ----------
    ctx : StepContext
    optimisation : OptimisationResult, optional
        Gives the adopted design; without it that one is left out.

    Notes
    -----
    The user's design is evaluated with its struts as the file gives them. The
    references' isolators are :meth:`hexiso.isolator.model.Design.isolator` with
    ``study.strut_damping_ratio``: undamped spring-damper struts get the modal damping
    rule at the lowest mode; dissipative struts keep their own.
    """
    from hexiso.isolator.note import is_table4
    from hexiso.response import frequency_grid, rigid_model, transmissibility

    s = ctx.settings
    f = frequency_grid(s.fmin_hz, s.fmax_hz, s.frequency_points)
    zeta = s.strut_damping_ratio
    adopted = None if optimisation is None else optimisation.adopted_design
    evaluated = {
        ("adopted" if k == "optimal" else k): c
        for k, c in study_isolators(ctx.inputs, adopted, zeta).items()
    }
    responses: dict[str, Any] = {}
    summaries: dict[str, Any] = {}
    struts_used: dict[str, Any] = {}
    for label, c in evaluated.items():
        ctx.say(f"transmissibility of the {label} design ({f.size} frequencies)")
        design, struts = c.design, c.isolator.struts
        struts_used[label] = struts
        with ctx.timer(f"{label} response"):
            T = transmissibility(rigid_model(design.hexapod, design.payload, struts), f)
            summaries[label] = T.summary(s.attenuation_hz)
        responses[label] = T
    lower, higher = _bands(f, responses)
    hybrid = None
    if "hybrid" in evaluated and "adopted" in evaluated:
        with ctx.timer("hybrid against passive"):
            hybrid = _hybrid(evaluated, "adopted")
    return TransmissibilityResult(
        f,
        zeta,
        struts_used,
        responses,
        summaries,
        lower,
        higher,
        is_table4(ctx.inputs.cubic_design),
        evaluated,
        hybrid,
    )
