"""The jitter budget of a design file's disturbance sources, through the bus, on every
configuration of a jitter analysis (docs/jitter.md).

:func:`run_budget` is the one call of ``hexiso budget`` and of the study's budget step:
the sources (:mod:`hexiso.disturbance`), the bus and the settings of
:class:`~hexiso.optics.budget.BudgetInputs` through :func:`hexiso.optics.budget.jitter_budget`;
:func:`budget_summary` is its JSON-ready summary.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from hexiso.optics.budget import BudgetInputs, JitterBudget
    from hexiso.optics.jitter import JitterAnalysis

__all__ = ["budget_summary", "run_budget"]


def run_budget(
    analysis: JitterAnalysis,
    inputs: BudgetInputs,
    *,
    progress: Callable[[str], None] | None = None,
) -> JitterBudget:
    """The jitter budget of ``inputs``' sources on every configuration of ``analysis``.

    Parameters
    ----------
    analysis : JitterAnalysis
        The coupled models (:func:`hexiso.services.telescope.jitter_analysis`).
    inputs : BudgetInputs
        The sources, the bus and the settings (the file's, or the defaults).
    progress : callable, optional
        Status lines.

    Returns
    -------
    JitterBudget
        Per configuration and source: RMS line of sight, worst wheel speed, drift and
        jitter, the share of each coupled mode (arcsec in object space).
    """
    from hexiso.optics.budget import jitter_budget

    return jitter_budget(analysis, inputs.sources, inputs.bus, inputs.settings, progress=progress)


def budget_summary(budget: JitterBudget, inputs: BudgetInputs) -> dict[str, Any]:
    """The budget, JSON-ready: the scenario in words, the requirement (arcsec), each
    configuration's summary (RMS per source and in total, margin, verdict) and the share
    of each source's variance outside the analysis band."""
    return {
        "scenario": inputs.scenario,
        "requirement_arcsec": inputs.settings.requirement_arcsec,
        "configurations": {c: budget.summary(c) for c in budget.configurations},
        "left_out_variance_share": dict(budget.left_out),
    }
