"""Step ``montecarlo``: the design the study is about under the tolerances of
``[uncertainty]``.

Runs only when the design file has an ``[uncertainty]`` section (docs/montecarlo.md): the
six frequencies, kappa and h - h* (and the transmissibility summary when asked) of the
user's own design when the file gives one (:attr:`StudyInputs.own_design`), else of the
adopted design (the optimisation step's, else the file's design), for every sample of
the stated tolerances, in batches, on local processes or the section's Dask scheduler.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

from hexiso.study.step import Skipped, StepContext
from hexiso.study.steps.optimisation import OptimisationResult

if TYPE_CHECKING:
    from hexiso.uncertainty.run import MonteCarloResult

__all__ = ["MonteCarloStepResult", "montecarlo_step"]


@dataclass(frozen=True, eq=False)
class MonteCarloStepResult:
    """The Monte Carlo run of the study.

    Attributes
    ----------
    result : MonteCarloResult
        Every sample (:class:`hexiso.uncertainty.run.MonteCarloResult`).
    summary : dict
        :func:`hexiso.uncertainty.run.result_summary` (percentiles, mean, std, rank
        correlations, the probability of meeting the requirements).
    design_name : str
        Which design was varied, in words.
    """

    result: MonteCarloResult
    summary: dict[str, Any]
    design_name: str


def montecarlo_step(
    ctx: StepContext, optimisation: OptimisationResult | None = None
) -> MonteCarloStepResult | Skipped:
    """The spread of the modes of the design the study is about under ``[uncertainty]``:
    the user's own, else the adopted one."""
    spec = ctx.inputs.uncertainty
    if spec is None:
        return Skipped("No [uncertainty] section in the design file.")
    from hexiso.services.montecarlo import run_monte_carlo
    from hexiso.uncertainty.spec import quantities

    if ctx.inputs.own_design:
        design, name = ctx.inputs.baseline, "your design (the design file's isolator)"
    elif optimisation is not None:
        design, name = optimisation.adopted_design, "the adopted design"
    else:
        design, name = ctx.inputs.baseline, "the design file's design"
    # the line of sight per sample is hexiso montecarlo's (the study's RMS is the budget's)
    outputs = tuple(o for o in spec.outputs if o != "los") or ("modes",)
    kept = tuple(r for r in spec.requirements if r.quantity in quantities(outputs))
    spec = replace(spec, outputs=outputs, requirements=kept)
    ctx.say(f"Monte Carlo: {spec.samples} samples of {name}")
    with ctx.timer("Monte Carlo"):
        mc = run_monte_carlo(design, spec, progress=ctx.say)
    return MonteCarloStepResult(mc.result, mc.summary, name)
