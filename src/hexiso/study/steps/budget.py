"""Step ``budget``: the jitter budget of the disturbance sources (docs/jitter.md).

The sources are the design file's ``[disturbance]`` (and ``[psd]``), else the default:
four Ithaco E-wheels in a pyramid on a rigid bus (:data:`hexiso.io.budget.DEFAULT_SCENARIO_TEXT`,
the assumptions stated in the report). They act through the bus, which reacts, on every
configuration of the ``jitter`` step's coupled models.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from hexiso.study.step import Skipped, StepContext
from hexiso.study.steps.jitter import JitterResult

if TYPE_CHECKING:
    from hexiso.optics.budget import BudgetInputs, JitterBudget
    from hexiso.optics.budget_stroke import StrutStroke

__all__ = ["BudgetResult", "budget_step"]


@dataclass(frozen=True, eq=False)
class BudgetResult:
    """The jitter budget and what it assumes.

    Attributes
    ----------
    budget : JitterBudget
        Per configuration and source (:class:`hexiso.optics.budget.JitterBudget`).
    inputs : BudgetInputs
        The sources, the bus and the settings (:class:`hexiso.optics.budget.BudgetInputs`).
    jitter : JitterResult
        The coupled models it ran on (their isolators, labels and roles).
    stroke : dict of str to StrutStroke
        Per isolated configuration, the struts' stroke under the same sources
        (:func:`hexiso.services.budget.run_stroke`).
    demand : dict of str to dict of str to StrutStroke
        Per configuration with active struts, what their actuators and force sensors
        must do (:func:`hexiso.services.budget.run_demand`; empty without).
    """

    budget: JitterBudget
    inputs: BudgetInputs
    jitter: JitterResult
    stroke: dict[str, StrutStroke] = field(default_factory=dict)
    demand: dict[str, dict[str, StrutStroke]] = field(default_factory=dict)

    @property
    def scenario(self) -> str:
        """The disturbance in words."""
        return str(self.inputs.scenario)


def budget_step(ctx: StepContext, jitter: JitterResult | Skipped) -> BudgetResult | Skipped:
    """The budget of the study's sources on the jitter step's configurations."""
    b = ctx.inputs.budget
    if isinstance(jitter, Skipped) or b is None:
        return Skipped("The budget needs the line-of-sight step (`study.jitter = true`).")
    from hexiso.services.budget import run_budget, run_demand, run_stroke

    with ctx.timer("jitter budget"):
        ctx.say(f"jitter budget: {len(b.sources)} source(s) on every configuration")
        budget = run_budget(jitter.analysis, b, progress=ctx.say)
    with ctx.timer("strut stroke"):
        ctx.say("strut stroke under the sources")
        stroke = run_stroke(jitter.analysis, b, budget)
        demand = run_demand(jitter.analysis, b, budget)
    return BudgetResult(budget, b, jitter, stroke, demand)
