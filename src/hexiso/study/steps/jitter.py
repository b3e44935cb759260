"""Step ``jitter``: the line of sight of note Fig. 5 and the FSM curve (the RMS jitter is
the ``budget`` step's)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexiso.study.step import Skipped, StepContext
from hexiso.study.steps.optimisation import OptimisationResult
from hexiso.study.steps.telescope import ImportedTelescopeResult, TelescopeResult

if TYPE_CHECKING:
    from hexiso.isolator.model import Design, Isolator
    from hexiso.optics.jitter import JitterAnalysis, JitterSettings, LineOfSight
    from hexiso.services.telescope import Telescope
    from hexiso.structure.superelement import Superelement

__all__ = ["JitterResult", "jitter_step"]


@dataclass(frozen=True, eq=False)
class JitterResult:
    """The line of sight of the telescope on the adopted and the baseline isolator.

    Attributes
    ----------
    settings : JitterSettings
        The ``[jitter]`` settings used.
    superelement : Superelement
        The telescope's Craig-Bampton reduction.
    isolators : dict of str to Isolator
        ``optimal`` (the adopted design) and ``cubic`` (the baseline), damped.
    los : LineOfSight
        The six load cases of note Table 3 in every configuration.
    analysis : JitterAnalysis
        The coupled models of every configuration (for the budget).
    isolator_modes_hz : dict of str to ndarray, Hz
        The coupled isolator modes with the flexible telescope, per isolator.
    sensitivity : dict
        The optical sensitivity (note Eq. 19), JSON-ready.
    state_space_states : int
        States of the ``optimal`` state-space model.
    adopted_source : str
        ``"optimisation"`` (the optimisation step's result) or ``"own"`` (the note-di
        optimum for the telescope's mass properties, computed by this step).
    stroke_m : dict of str to dict of str to float, m
        ``{isolator: {load case: peak strut elongation amplitude}}``
        (:meth:`~hexiso.optics.jitter.JitterAnalysis.strut_stroke_m`).
    telescope_file : str or None
        The superelement file of an imported telescope (None: the built-in one).
    """

    settings: JitterSettings
    superelement: Superelement
    isolators: dict[str, Isolator]
    los: LineOfSight
    analysis: JitterAnalysis
    isolator_modes_hz: dict[str, NDArray[np.float64]]
    sensitivity: dict[str, Any]
    state_space_states: int
    adopted_source: str
    stroke_m: dict[str, dict[str, float]]
    telescope_file: str | None = None

    @property
    def imported(self) -> bool:
        """Whether the telescope is a superelement file's (not the built-in one)."""
        return self.telescope_file is not None

    @property
    def first_mode(self) -> tuple[float, str]:
        """The first fixed-interface telescope mode: (Hz, part); (nan, "") without modes;
        the part is "" when unknown (an imported model)."""
        se = self.superelement
        if not se.n_modes:
            return float("nan"), ""
        part = str(se.part_of_mode[0]) if se.part_of_mode else ""
        return float(se.modal_frequencies_hz[0]), part


def _adopted(
    ctx: StepContext,
    telescope: TelescopeResult | ImportedTelescopeResult,
    optimisation: OptimisationResult | None,
) -> tuple[Design, str]:
    """The adopted design: the optimisation step's, else the isolator hexiso adopts for
    the telescope's mass properties, computed here
    (:func:`hexiso.services.design.adopted_design`: the problem of the optimisation step,
    so the line of sight does not depend on whether that step ran)."""
    if optimisation is not None:
        return optimisation.adopted_design, "optimisation"
    from hexiso.services.design import ADOPTED_PROBLEM, adopted_design

    ctx.say(f"optimising {ADOPTED_PROBLEM} (no optimisation step in this study)")
    with ctx.timer(f"{ADOPTED_PROBLEM} search"):
        payload = telescope.mass_properties.as_payload()
        design, _ = adopted_design(payload, ctx.inputs.model_cache, quick=ctx.settings.quick)
    return design, "own"


def _telescope(ctx: StepContext, telescope: TelescopeResult | ImportedTelescopeResult) -> Telescope:
    """The telescope step's telescope for the jitter analysis: the file's, or the built-in
    one's Craig-Bampton reduction (solved with its clamped modes)."""
    from hexiso.services.telescope import Telescope

    if isinstance(telescope, ImportedTelescopeResult):
        return Telescope.from_file(telescope.imported, telescope.path)
    se = telescope.superelement
    if se is None:
        from hexiso.telescope.cached import telescope_superelement

        with ctx.timer("Craig-Bampton reduction"):
            ctx.say("Craig-Bampton reduction of the telescope")
            built = telescope.model if telescope.cached is None else telescope.cached
            se = telescope_superelement(built, ctx.inputs.model_cache, progress=ctx.say)
    payload = telescope.mass_properties.as_payload()
    return Telescope(se, payload, design=telescope.model.design)


def jitter_step(
    ctx: StepContext,
    telescope: TelescopeResult | ImportedTelescopeResult | Skipped,
    optimisation: OptimisationResult | None = None,
) -> JitterResult | Skipped:
    """The telescope superelement on the adopted, the baseline and no isolator.

    Parameters
    ----------
    ctx : StepContext
    telescope : TelescopeResult, ImportedTelescopeResult or Skipped
        The telescope step (required: the superelement is reduced from its model, or is
        the file's).
    optimisation : OptimisationResult, optional
        Gives the adopted (``optimal``) isolator. Fallback without it: the note-di
        optimum for the telescope's mass properties, computed by this step.
    """
    js = ctx.inputs.jitter_settings
    if js is None:
        return Skipped("The line-of-sight step is off (`study.jitter = false`).")
    if isinstance(telescope, Skipped):
        return Skipped(
            "The line-of-sight step needs the telescope step (`study.telescope = true`)."
        )
    from hexiso.services.telescope import jitter_analysis

    design, source = _adopted(ctx, telescope, optimisation)
    iso = {
        "optimal": design.isolator(js.strut_damping_ratio),
        "cubic": ctx.inputs.baseline.isolator(js.strut_damping_ratio),
    }
    tel = _telescope(ctx, telescope)
    analysis, se = jitter_analysis(tel, iso, js), tel.superelement
    with ctx.timer("line of sight"):
        ctx.say("line of sight: 6 load cases, 4 configurations")
        f = analysis.frequencies()
        los = analysis.run(f)
    with ctx.timer("strut stroke"):
        stroke = {k: analysis.strut_stroke_m(k, los.frequencies_hz) for k in iso}
    file = str(telescope.path) if isinstance(telescope, ImportedTelescopeResult) else None
    return JitterResult(
        js,
        se,
        iso,
        los,
        analysis,
        {k: np.asarray(analysis.isolator_modes_hz(k)) for k in iso},
        analysis.sensitivity_dict(),
        analysis.state_space("optimal").n_states,
        source,
        stroke,
        file,
    )
