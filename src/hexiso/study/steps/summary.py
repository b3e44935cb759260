"""Step ``summary``: the adopted against the baseline design, from the earlier steps."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hexiso.isolator.analysis import coupling_ratios
from hexiso.study.runner import StepContext
from hexiso.study.steps.cubic import CubicResult
from hexiso.study.steps.optimisation import OptimisationResult
from hexiso.study.steps.transmissibility import TransmissibilityResult

__all__ = ["DesignComparison", "SummaryResult", "summary_step"]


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
    """

    cubic_hz: NDArray[np.float64]
    adopted_hz: NDArray[np.float64]
    cubic_coupling: float
    adopted_coupling: float
    cubic_h_minus_h_star: float
    adopted_h_minus_h_star: float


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


def _compare(cubic: CubicResult, optimisation: OptimisationResult) -> DesignComparison:
    di = optimisation.adopted
    rep = cubic.report
    h_star = rep.compliance_center_height
    return DesignComparison(
        cubic.frequencies_hz,
        np.asarray(di.frequencies_hz, float),
        float(max(cubic.coupling.tolist())),
        float(np.max(coupling_ratios(np.asarray(di.shapes_eq15)))),
        rep.com_height - (h_star or math.nan),
        di.center_of_mass_height - di.compliance_center_height,
    )


def summary_step(
    ctx: StepContext,
    cubic: CubicResult | None = None,
    optimisation: OptimisationResult | None = None,
    transmissibility: TransmissibilityResult | None = None,
) -> SummaryResult:
    """Collect the comparison of the adopted and the baseline design.

    Each part is left out (None) when the steps it compares did not run; the report's
    summary then says less. The highlights and failed checks of every step are
    collected by the summary's presenter.
    """
    designs = None if cubic is None or optimisation is None else _compare(cubic, optimisation)
    tr = transmissibility
    if tr is not None and "adopted" not in tr.summaries:
        tr = None
    return SummaryResult(designs, tr, tuple(ctx.settings.attenuation_hz))
