"""Step ``transmissibility``: base motion at O_B to payload motion at O_P, two designs."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexiso.response.grid import intervals
from hexiso.study.step import StepContext
from hexiso.study.steps.optimisation import OptimisationResult

__all__ = [
    "BAND_MARGIN_DB",
    "DOF",
    "TransmissibilityResult",
    "transmissibility_step",
]

#: Smallest difference of two transmissibilities counted as better or worse, dB.
BAND_MARGIN_DB = 1.0
#: The DOF order of the responses.
DOF = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True, eq=False)
class TransmissibilityResult:
    """The transmissibility of the adopted and the baseline (``cubic``) design.

    Attributes
    ----------
    frequencies_hz : (n,) ndarray, Hz
    damping_ratio : float
        zeta of the lowest mode given to undamped struts.
    struts : dict of str to StrutModel
        The damped strut models, by label (``adopted``, ``cubic``).
    responses : dict of str to FrequencyResponse
        The transmissibility (6, 6) per frequency, by label.
    summaries : dict of str to TransmissibilitySummary
        Peaks, isolation frequency, attenuation at ``attenuation_hz``, by label.
    lower_hz, higher_hz : dict of str to list of [float, float]
        Per DOF: frequency bands (Hz) where the adopted design transmits at least
        ``BAND_MARGIN_DB`` less (more) than the baseline; empty without the adopted one.
    baseline_is_table4 : bool
    """

    frequencies_hz: NDArray[np.float64]
    damping_ratio: float
    struts: dict[str, Any]
    responses: dict[str, Any]
    summaries: dict[str, Any]
    lower_hz: dict[str, list[list[float]]]
    higher_hz: dict[str, list[list[float]]]
    baseline_is_table4: bool


def _bands(f: NDArray[np.float64], responses: dict[str, Any]) -> tuple[dict, dict]:
    """Bands where the adopted design transmits at least 1 dB less (more) than the cubic."""
    lower: dict[str, list[list[float]]] = {}
    higher: dict[str, list[list[float]]] = {}
    if "adopted" in responses:
        da = np.abs(responses["adopted"].diagonal())
        dc = np.abs(responses["cubic"].diagonal())
        margin = 10 ** (BAND_MARGIN_DB / 20)
        for j, dof in enumerate(DOF):
            lower[dof] = intervals(f, da[:, j] * margin < dc[:, j])
            higher[dof] = intervals(f, da[:, j] > dc[:, j] * margin)
    return lower, higher


def transmissibility_step(
    ctx: StepContext, optimisation: OptimisationResult | None = None
) -> TransmissibilityResult:
    """Transmissibility of the adopted (note-di optimum) and the baseline design.

    Parameters
    ----------
    ctx : StepContext
    optimisation : OptimisationResult, optional
        Gives the adopted design; without it only the baseline is computed.

    Notes
    -----
    Each design's isolator is :meth:`hexiso.isolator.model.Design.isolator` with
    ``study.strut_damping_ratio``: undamped spring-damper struts get the modal damping
    rule at the lowest mode; a baseline with dissipative struts keeps its own.
    """
    from hexiso.isolator.note import is_table4
    from hexiso.response import frequency_grid, rigid_model, transmissibility

    s = ctx.settings
    f = frequency_grid(s.fmin_hz, s.fmax_hz, s.frequency_points)
    b = ctx.inputs.baseline
    designs = {} if optimisation is None else {"adopted": optimisation.adopted_design}
    designs["cubic"] = b
    zeta = s.strut_damping_ratio
    responses: dict[str, Any] = {}
    summaries: dict[str, Any] = {}
    struts_used: dict[str, Any] = {}
    for label, design in designs.items():
        ctx.say(f"transmissibility of the {label} design ({f.size} frequencies)")
        struts = design.isolator(zeta).struts
        struts_used[label] = struts
        with ctx.timer(f"{label} response"):
            T = transmissibility(rigid_model(design.hexapod, design.payload, struts), f)
            summaries[label] = T.summary(s.attenuation_hz)
        responses[label] = T
    lower, higher = _bands(f, responses)
    return TransmissibilityResult(
        f, zeta, struts_used, responses, summaries, lower, higher, is_table4(b)
    )
