"""The jitter budget of a design file's disturbance sources, through the bus, on every
configuration of a jitter analysis (docs/jitter.md).

:func:`run_budget` is the one call of ``hexiso budget`` and of the study's budget step:
the sources (:mod:`hexiso.disturbance`), the bus and the settings of
:class:`~hexiso.optics.budget.BudgetInputs` through :func:`hexiso.optics.budget.jitter_budget`;
:func:`budget_summary` is its JSON-ready summary.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from hexiso.optics.budget import BudgetInputs, JitterBudget
    from hexiso.optics.budget_kernel import BudgetKernel
    from hexiso.optics.budget_stroke import StrutStroke
    from hexiso.optics.jitter import JitterAnalysis

__all__ = ["budget_summary", "run_budget", "run_demand", "run_stroke"]


def run_budget(
    analysis: JitterAnalysis,
    inputs: BudgetInputs,
    *,
    progress: Callable[[str], None] | None = None,
    kernel: BudgetKernel | None = None,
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
    kernel : BudgetKernel, optional
        Kept by a caller that computes the budgets of many isolators on one telescope
        (:class:`hexiso.optics.budget_kernel.BudgetKernel`); a new one by default.

    Returns
    -------
    JitterBudget
        Per configuration and source: RMS line of sight, worst wheel speed, drift and
        jitter, the share of each coupled mode (arcsec in object space).
    """
    from hexiso.optics.budget import jitter_budget

    return jitter_budget(
        analysis, inputs.sources, inputs.bus, inputs.settings, progress=progress, kernel=kernel
    )


def run_stroke(
    analysis: JitterAnalysis, inputs: BudgetInputs, budget: JitterBudget
) -> dict[str, StrutStroke]:
    """The struts' stroke under ``inputs``' sources, per isolated configuration of
    ``analysis``, on the budget's grid (:func:`hexiso.optics.budget_stroke.budget_stroke`)."""
    from hexiso.optics.budget_stroke import budget_stroke

    return budget_stroke(
        analysis,
        inputs.sources,
        inputs.bus,
        budget.frequencies_hz,
        speed_points=inputs.settings.speed_points,
    )


def run_demand(
    analysis: JitterAnalysis, inputs: BudgetInputs, budget: JitterBudget
) -> dict[str, dict[str, StrutStroke]]:
    """What the active struts' actuators and force sensors must do under ``inputs``'
    sources and the note's load cases, per configuration with active struts
    (:func:`hexiso.optics.budget_stroke.actuator_demand`; empty without)."""
    from hexiso.optics.budget_stroke import actuator_demand

    return actuator_demand(
        analysis,
        inputs.sources,
        inputs.bus,
        budget.frequencies_hz,
        speed_points=inputs.settings.speed_points,
    )


def budget_summary(
    budget: JitterBudget,
    inputs: BudgetInputs,
    descriptions: Mapping[str, Mapping[str, Any]] | None = None,
    stroke: Mapping[str, StrutStroke] | None = None,
    demand: Mapping[str, Mapping[str, StrutStroke]] | None = None,
) -> dict[str, Any]:
    """The budget, JSON-ready: the scenario in words, the requirement (arcsec), each
    configuration's summary (RMS per source and in total, margin, verdict), the share
    of each source's variance outside the analysis band and, with a telescope model valid
    below a stated modal cut-off, ``cutoff_hz`` and the share of each source's variance
    above it (``above_cutoff_variance_share``).

    ``descriptions``: what each configuration is (``label``, ``role``, ``isolator`` or
    ``mounting``: :func:`hexiso.services.isolators.configuration_descriptions`), put
    first in its summary; ``stroke``: each isolated configuration's strut stroke
    (:func:`run_stroke`) as its ``stroke_m``; ``demand``: each configuration with active
    struts, what their parts must do (:func:`run_demand`) as its ``actuator_demand``."""
    from hexiso.optics.budget_stroke import demand_summary

    described = descriptions or {}
    strokes = {k: v.as_dict() for k, v in (stroke or {}).items()}
    demands = demand_summary(demand or {})
    return {
        "scenario": inputs.scenario,
        "requirement_arcsec": inputs.settings.requirement_arcsec,
        "configurations": {
            c: {
                **described.get(c, {}),
                **budget.summary(c),
                **({"stroke_m": strokes[c]} if c in strokes else {}),
                **({"actuator_demand": demands[c]} if c in demands else {}),
            }
            for c in budget.configurations
        },
        "left_out_variance_share": dict(budget.left_out),
        **(
            {"cutoff_hz": budget.cutoff_hz, "above_cutoff_variance_share": budget.above_cutoff}
            if budget.cutoff_hz > 0
            else {}
        ),
    }
