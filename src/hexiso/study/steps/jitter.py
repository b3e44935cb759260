"""Step ``jitter``: the line of sight of note Fig. 5 and the FSM curve (the RMS jitter is
the ``budget`` step's)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexiso.study.configurations import StudyIsolator, study_isolators
from hexiso.study.step import Skipped, StepContext
from hexiso.study.steps.optimisation import OptimisationResult
from hexiso.study.steps.telescope import ImportedTelescopeResult, TelescopeResult

if TYPE_CHECKING:
    from hexiso.isolator.model import Design, Isolator
    from hexiso.optics.jitter import JitterAnalysis, JitterSettings, LineOfSight
    from hexiso.services.isolators import HardMount
    from hexiso.services.telescope import Telescope
    from hexiso.structure.superelement import Superelement

__all__ = ["JitterResult", "jitter_step"]


@dataclass(frozen=True, eq=False)
class JitterResult:
    """The line of sight of the telescope on every evaluated isolator and hard-mounted.

    Attributes
    ----------
    settings : JitterSettings
        The ``[jitter]`` settings used.
    superelement : Superelement
        The telescope's Craig-Bampton reduction.
    isolators : dict of str to Isolator
        The evaluated isolators as coupled, in order (:mod:`hexiso.study.configurations`):
        ``design`` (the file's, when it is the user's), ``optimal`` (the note-di optimum),
        ``cubic`` (note Table 4).
    los : LineOfSight
        The six load cases of note Table 3 in every configuration.
    analysis : JitterAnalysis
        The coupled models of every configuration (for the budget).
    isolator_modes_hz : dict of str to ndarray, Hz
        The coupled isolator modes with the flexible telescope, per isolator.
    sensitivity : dict
        The optical sensitivity (note Eq. 19), JSON-ready.
    state_space_states : int
        States of the first isolator's state-space model.
    adopted_source : str
        ``"optimisation"`` (the optimisation step's result) or ``"own"`` (the note-di
        optimum for the telescope's mass properties, computed by this step).
    stroke_m : dict of str to dict of str to float, m
        ``{isolator: {load case: peak strut elongation amplitude}}``
        (:meth:`~hexiso.optics.jitter.JitterAnalysis.strut_stroke_m`).
    telescope_file : str or None
        The superelement file of an imported telescope (None: the built-in one).
    configurations : dict of str to StudyIsolator
        Each isolator's label, role, design and how its struts are damped (the keys of
        ``isolators``).
    telescope_damping : str
        The telescope's structural damping used, in words (the ``[jitter]`` modal
        damping of the built-in telescope, the file's own for an imported one).
    hard_mount : HardMount or None
        Where the hard-mounted telescope (``none``) is fixed to the bus (None: at the
        first isolator's base plane).
    telescope : dict
        The telescope and the modal damping used, JSON-ready
        (:meth:`hexiso.services.telescope.Telescope.damping_dict`).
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
    configurations: dict[str, StudyIsolator] = field(default_factory=dict)
    telescope_damping: str = ""
    hard_mount: HardMount | None = None
    telescope: dict[str, Any] = field(default_factory=dict)

    @property
    def first(self) -> str:
        """The key of the isolator the study is about (the first evaluated)."""
        return next(iter(self.isolators))

    @property
    def descriptions(self) -> dict[str, dict[str, Any]]:
        """What each configuration is, JSON-ready: ``label``, ``role`` and ``isolator``
        (``mounting`` for ``none``; the mirror for ``fsm``), in order
        (:func:`hexiso.services.isolators.configuration_descriptions`)."""
        from hexiso.services.isolators import configuration_descriptions

        fsm = self.settings.fsm_bandwidth_hz if "fsm" in self.los.configurations else None
        return configuration_descriptions(self.configurations, self.mount, fsm)

    @property
    def mount(self) -> HardMount:
        """Where the hard-mounted telescope is fixed to the bus."""
        if self.hard_mount is not None:
            return self.hard_mount
        from hexiso.services.isolators import HardMount

        h = float(self.isolators[self.first].hexapod.height)  # jitter_analysis's default
        return HardMount(
            h,
            "first isolator",
            f"the telescope's interface fixed to the bus at the base plane of the first "
            f"isolator (H = {1e3 * h:.4g} mm above O_B)",
        )

    @property
    def labels(self) -> dict[str, str]:
        """The label of every configuration: ``none``, the isolators, ``fsm``."""
        return {k: str(d["label"]) for k, d in self.descriptions.items()}

    @property
    def fsm_base(self) -> str:
        """The isolator the ``fsm`` configuration puts the mirror on."""
        on = self.analysis.fsm_configuration
        return self.first if on is None else on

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
    configurations = study_isolators(ctx.inputs, design, js.strut_damping_ratio)
    iso = {k: c.isolator for k, c in configurations.items()}
    tel = _telescope(ctx, telescope)
    mount = ctx.inputs.hard_mount
    height = None if mount is None else mount.height_m
    analysis = jitter_analysis(tel, iso, js, hard_mount_height_m=height)
    se = tel.superelement
    with ctx.timer("line of sight"):
        ctx.say(f"line of sight: 6 load cases, {len(iso) + 2} configurations")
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
        analysis.state_space(next(iter(iso))).n_states,
        source,
        stroke,
        file,
        configurations,
        telescope_damping(tel, js),
        mount,
        tel.damping_dict(js),
    )


def telescope_damping(telescope: Telescope, settings: JitterSettings) -> str:
    """The telescope's structural damping the analysis uses, in words: the built-in
    telescope's ``[jitter] modal_damping``; a superelement file's own damping (its
    modal damping ratios, or its damping matrix)."""
    imported = telescope.imported
    if imported is None:
        return (
            f"modal damping ratio {settings.modal_damping:g} on every fixed-interface mode "
            "(`[jitter] modal_damping`)"
        )
    model = imported.model
    if model.damping is not None:
        return "the superelement file's own damping matrix"
    zeta = np.atleast_1d(np.asarray(model.modal_damping, float))
    if zeta.size == 0:
        return "no fixed-interface modes to damp"
    lo, hi = float(zeta.min()), float(zeta.max())
    ratio = f"{lo:g}" if lo == hi else f"{lo:g} to {hi:g}"
    return f"modal damping ratio {ratio} (the superelement file's own)"
