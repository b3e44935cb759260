"""Step ``summary``: the adopted against the baseline design, from the earlier steps.

Both designs are compared with the payload the adopted design is optimised for (the
mounted telescope's mass properties when the ``telescope`` step ran).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from hexiso.isolator.analysis import coupling_ratios, modes_report
from hexiso.isolator.system import IsolationSystem
from hexiso.study.step import StepContext
from hexiso.study.steps.cubic import CubicResult
from hexiso.study.steps.optimisation import OptimisationResult
from hexiso.study.steps.transmissibility import TransmissibilityResult

if TYPE_CHECKING:
    from hexiso.core.payload import RigidPayload
    from hexiso.isolator.analysis import ModesReport
    from hexiso.isolator.model import Design

__all__ = ["DesignComparison", "SummaryResult", "design_modes", "h_minus_h_star", "summary_step"]


@dataclass(frozen=True)
class DesignComparison:
    """The modes of the baseline (``cubic``) and the adopted design side by side.

    Attributes
    ----------
    cubic_hz, adopted_hz : (6,) ndarray, Hz
        Natural frequencies, ascending.
    cubic_coupling, adopted_coupling : float, m/rad
        The largest translation/rotation coupling of a mode.
    cubic_h_minus_h_star, adopted_h_minus_h_star : float, m
        Centre of mass height less compliance centre height (note Eq. 3; nan when the
        baseline has no compliance centre).
    mounted : bool
        Whether both are evaluated with the telescope model's mass properties (else
        with the study's payload).
    yours : ModesReport or None
        The user's own design with the same payload, when the study is about it.
    """

    cubic_hz: NDArray[np.float64]
    adopted_hz: NDArray[np.float64]
    cubic_coupling: float
    adopted_coupling: float
    cubic_h_minus_h_star: float
    adopted_h_minus_h_star: float
    mounted: bool = False
    yours: ModesReport | None = None


@dataclass(frozen=True, eq=False)
class SummaryResult:
    """What improved: the design comparison and the transmissibility of both designs.

    Attributes
    ----------
    designs : DesignComparison or None
        None unless the ``cubic`` and ``optimisation`` steps ran.
    transmissibility : TransmissibilityResult or None
        None unless the ``transmissibility`` step ran with the adopted design.
    attenuation_hz : tuple of float, Hz
        The attenuation frequencies of the study.
    """

    designs: DesignComparison | None
    transmissibility: TransmissibilityResult | None
    attenuation_hz: tuple[float, ...]


def design_modes(design: Design, payload: RigidPayload) -> ModesReport:
    """The modes report of a design's geometry and stiffness with another payload."""
    return modes_report(IsolationSystem(design.hexapod, payload, design.stiffness))


def h_minus_h_star(rep: ModesReport) -> float:
    """h - h* of a ModesReport, m (nan without a compliance centre)."""
    h_star = rep.compliance_center_height
    return float(rep.com_height - (math.nan if h_star is None else h_star))


def _compare(
    ctx: StepContext, cubic: CubicResult, optimisation: OptimisationResult
) -> DesignComparison:
    """The designs with the payload the adopted design is optimised for."""
    payload = optimisation.adopted_payload
    rc = design_modes(ctx.inputs.cubic_design, payload)
    ra = design_modes(optimisation.adopted_design, payload)
    return DesignComparison(
        np.asarray(rc.modes.frequencies_hz, float),
        np.asarray(ra.modes.frequencies_hz, float),
        float(np.max(coupling_ratios(rc.modes.shapes_eq15))),
        float(np.max(coupling_ratios(ra.modes.shapes_eq15))),
        h_minus_h_star(rc),
        h_minus_h_star(ra),
        optimisation.mounted_payload is not None,
        design_modes(cubic.design, payload) if ctx.inputs.own_design else None,
    )


def summary_step(
    ctx: StepContext,
    cubic: CubicResult | None = None,
    optimisation: OptimisationResult | None = None,
    transmissibility: TransmissibilityResult | None = None,
) -> SummaryResult:
    """The comparison of the adopted and the baseline design.

    Each part is left out (None) when the steps it compares did not run; the report's
    summary then says less. The highlights and failed checks of every step are
    collected by the summary's presenter.
    """
    designs = None if cubic is None or optimisation is None else _compare(ctx, cubic, optimisation)
    tr = transmissibility
    if tr is not None and "adopted" not in tr.summaries:
        tr = None
    return SummaryResult(designs, tr, tuple(ctx.settings.attenuation_hz))
