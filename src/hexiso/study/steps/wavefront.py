"""Step ``wavefront``: the mirrors' deformation and the image quality (docs/wavefront.md).

The built-in telescope's mirrors as Zernike terms per telescope coordinate, the first
modes' content, the budget step's sources onto them through every configuration (the
dynamic wavefront error), and the image quality at ``[optics]``'s wavelength and detector
(:func:`hexiso.services.wavefront.run_wavefront`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from hexiso.study.step import Skipped, StepContext
from hexiso.study.steps.budget import BudgetResult

if TYPE_CHECKING:
    from hexiso.services.wavefront import WavefrontRun

__all__ = ["WavefrontStepResult", "wavefront_step"]


@dataclass(frozen=True, eq=False)
class WavefrontStepResult:
    """The wavefront error and the image quality of the study's configurations.

    Attributes
    ----------
    run : WavefrontRun
    budget : BudgetResult
        The budget step's (the configurations' labels, the line of sight).
    """

    run: WavefrontRun
    budget: BudgetResult


def wavefront_step(
    ctx: StepContext,
    budget: BudgetResult | Skipped | None = None,
    telescope: object = None,
) -> WavefrontStepResult | Skipped:
    """The dynamic wavefront error of every configuration and its image quality."""
    if budget is None or isinstance(budget, Skipped):
        return Skipped("The wavefront error takes the budget step's sources.")
    from hexiso.errors import InputError
    from hexiso.optics.image_quality import OpticsSettings
    from hexiso.services.wavefront import mirrors_of, run_wavefront

    imported = getattr(telescope, "imported", None)
    try:
        mirrors = mirrors_of(ctx.inputs.telescope_design, imported)
    except InputError:
        return Skipped(
            "The wavefront error needs the mirrors' surface points: the built-in telescope, "
            "or a superelement file with /surfaces (docs/superelement.md)."
        )
    jitter = budget.jitter
    optics = ctx.inputs.optics or OpticsSettings()
    with ctx.timer("wavefront error"):
        run = run_wavefront(
            jitter.superelement, mirrors, jitter.analysis, budget.inputs, budget.budget, optics
        )
    return WavefrontStepResult(run, budget)
