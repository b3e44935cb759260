"""Step ``verdict``: what a design review reads first.

The design the study is about (the user's own when the design file gives one, else the
adopted note-di optimum) with the strut stroke its load cases need, the RMS line of
sight of each configuration from the jitter budget against the requirement, and the
disturbance it assumes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexiso.services.design import ADOPTED_PROBLEM
from hexiso.study.step import Skipped, StepContext
from hexiso.study.steps.attitude import AttitudeStepResult
from hexiso.study.steps.budget import BudgetResult
from hexiso.study.steps.jitter import JitterResult
from hexiso.study.steps.montecarlo import MonteCarloStepResult
from hexiso.study.steps.optimisation import OptimisationResult
from hexiso.study.steps.requirement import (
    HYBRID_OPTIMUM_KEY,
    OPTIMUM_KEY,
    RequirementStepResult,
)
from hexiso.study.steps.summary import design_modes, h_minus_h_star

if TYPE_CHECKING:
    from hexiso.core.payload import RigidPayload
    from hexiso.isolator.model import Design
    from hexiso.study.configurations import StudyIsolator

__all__ = ["LOW_BAND_HZ", "AdoptedDesign", "Verdict", "VerdictResult", "verdict_step"]

#: The band where the isolator is stiff (below its modes), Hz: there the isolated
#: telescope's line of sight should be the hard-mounted one.
LOW_BAND_HZ = (0.1, 0.5)


@dataclass(frozen=True, eq=False)
class AdoptedDesign:
    """The adopted design and what it asks of the hardware.

    Attributes
    ----------
    design : Design
        The adopted design (its payload: the one it is optimised for).
    problem : str
        The problem it solves (``note-di``).
    mounted : bool
        Whether the payload is the telescope model's (else the study's payload).
    h_minus_h_star_m : float, m
        CoM height less compliance-centre height for the mounted payload (note Eq. 3),
        from the modes of the design with that payload.
    frequencies_hz : (6,) ndarray, Hz
        Rigid-payload modes with the mounted payload.
    strut_length_m : float, m
        Nominal strut length (the longest, for a general geometry).
    stroke_m : dict of str to float, m
        Peak strut elongation per load case on the flexible telescope (empty without
        the ``jitter`` step).
    key : str
        Its configuration key (``optimal``; ``design`` for the user's own).
    label : str
        How the outputs name it.
    isolator : StudyIsolator or None
        As the line of sight evaluated it (None without the ``jitter`` step).
    """

    design: Design
    problem: str
    mounted: bool
    h_minus_h_star_m: float
    frequencies_hz: NDArray[np.float64]
    strut_length_m: float
    stroke_m: dict[str, float]
    key: str = "optimal"
    label: str = ""
    isolator: StudyIsolator | None = None


@dataclass(frozen=True, eq=False)
class Verdict:
    """The RMS line of sight of each configuration against the requirement.

    Attributes
    ----------
    rms_arcsec : dict of str to float
        By configuration (``none``, ``optimal``, ``cubic``, ``fsm``): the budget's worst
        case (each tonal source at its worst speed, the others broadband, RSS), arcsec;
        empty without the ``budget`` step.
    requirement_arcsec : float
    scenario : str
        The disturbance, in words ("" without the budget).
    band_hz : tuple of float
        The analysed band, Hz.
    los_tx_low_arcsec : dict of str to float
        The largest tx-case line of sight over :data:`LOW_BAND_HZ`, per configuration.
    budget : dict of str to dict
        Per configuration, :meth:`hexiso.optics.budget.JitterBudget.summary`.
    first : str
        The configuration the verdict is about (``design`` or ``optimal``).
    labels : dict of str to str
        Each configuration's label.
    tolerance_p99_arcsec : float or None
        The 99th percentile of the budget's worst case of ``first`` under the Monte
        Carlo step's tolerances, arcsec (None without it).
    tolerance_samples : int
        The samples of that percentile.
    tolerance_default : bool
        Whether the tolerances are the study's default ones.
    attitude : dict or None
        The attitude loop of ``first``: ``stable``, ``meets_margins``, ``sensor``,
        ``bandwidth_hz``, ``phase_margin_deg`` and ``gain_margin_db`` (the axes'
        smallest; None: infinite), ``lowest_isolator_hz`` (the trade's, for its sensor);
        None without the ``attitude`` step.

    requirement_missed : tuple of str
        The constraints no design could meet, when the ``requirement`` step found none
        that meets them all (empty otherwise).

    With the ``requirement`` step, ``rms_arcsec``, ``budget`` and ``labels`` hold the
    budget-optimal design too (key :data:`~hexiso.study.steps.requirement.OPTIMUM_KEY`),
    unless it is infeasible.
    """

    rms_arcsec: dict[str, float]
    requirement_arcsec: float
    scenario: str
    band_hz: tuple[float, float]
    los_tx_low_arcsec: dict[str, float]
    budget: dict[str, dict[str, Any]]
    first: str = "optimal"
    labels: dict[str, str] = field(default_factory=dict)
    tolerance_p99_arcsec: float | None = None
    tolerance_samples: int = 0
    tolerance_default: bool = False
    attitude: dict[str, Any] | None = None
    requirement_missed: tuple[str, ...] = ()

    @property
    def largest_margin(self) -> str | None:
        """The design (configuration key) that meets the requirement with the largest
        margin: the lowest worst case among the isolators (the hard mount and the FSM
        configuration left out); None when none meets it."""
        designs = {k: v for k, v in self.rms_arcsec.items() if k not in ("none", "fsm")}
        met = {k: v for k, v in designs.items() if v <= self.requirement_arcsec}
        return min(met, key=lambda k: met[k]) if met else None


@dataclass(frozen=True, eq=False)
class VerdictResult:
    """The verdict's parts.

    Attributes
    ----------
    adopted : AdoptedDesign or None
        The note-di optimum for the carried payload; None unless the ``optimisation``
        step ran.
    verdict : Verdict or None
        None unless the ``jitter`` step ran.
    yours : AdoptedDesign or None
        The user's own design (the file's ``[hexapod]``) when the study is about it.
    requirement : RequirementStepResult or None
        The design to the requirement (its figures are the verdict's).
    """

    adopted: AdoptedDesign | None
    verdict: Verdict | None
    yours: AdoptedDesign | None = None
    requirement: RequirementStepResult | None = None

    @property
    def about(self) -> AdoptedDesign | None:
        """The design the verdict is about: the user's own, else the adopted one."""
        return self.yours if self.yours is not None else self.adopted


def _evaluated(
    key: str,
    design: Design,
    payload: RigidPayload,
    mounted: bool,
    jitter: JitterResult | None,
    problem: str = "",
) -> AdoptedDesign:
    """A design with the payload it carries, and what the line of sight asked of it."""
    rep = design_modes(design, payload)
    iso = None if jitter is None else jitter.configurations.get(key)
    label = iso.label if iso is not None else ""
    return AdoptedDesign(
        design,
        problem,
        mounted,
        h_minus_h_star(rep),
        np.asarray(rep.modes.frequencies_hz, float),
        float(np.max(rep.strut_lengths)),
        {} if jitter is None else dict(jitter.stroke_m.get(key, {})),
        key,
        label,
        iso,
    )


def _adopted(optimisation: OptimisationResult, jitter: JitterResult | None) -> AdoptedDesign:
    return _evaluated(
        "optimal",
        optimisation.adopted_design,
        optimisation.adopted_payload,
        optimisation.mounted_payload is not None,
        jitter,
        ADOPTED_PROBLEM,
    )


def _yours(
    ctx: StepContext, optimisation: OptimisationResult | None, jitter: JitterResult | None
) -> AdoptedDesign:
    """The user's design with the payload it carries: the telescope model's mass
    properties when the optimisation step has them, else the study's payload."""
    mounted = optimisation is not None and optimisation.mounted_payload is not None
    payload = ctx.inputs.payload if optimisation is None else optimisation.adopted_payload
    return _evaluated("design", ctx.inputs.baseline, payload, mounted, jitter)


def _attitude(first: str, att: AttitudeStepResult | None) -> dict[str, Any] | None:
    """The attitude loop of ``first`` for the verdict (None without it)."""
    if att is None or first not in att.result.loops:
        return None
    loop = att.result.loops[first]
    pm, gm = loop.smallest_margins()
    trade = att.result.trade
    c = loop.control
    return {
        "stable": loop.stable,
        "meets_margins": loop.meets(),
        "sensor": c.sensor,
        "bandwidth_hz": c.bandwidth_hz,
        "phase_margin_deg": pm,
        "gain_margin_db": gm,
        "lowest_isolator_hz": None if trade is None else trade.lowest_hz.get(c.sensor),
    }


def _verdict(
    jitter: JitterResult,
    budget: BudgetResult | None,
    mc: MonteCarloStepResult | None = None,
    att: AttitudeStepResult | None = None,
) -> Verdict:
    los = jitter.los
    f = los.frequencies_hz
    low = (f >= LOW_BAND_HZ[0]) & (f <= LOW_BAND_HZ[1])
    tx_low = {}
    if "tx" in los.image_motion_m and np.any(low):
        tx_low = {k: float(np.max(los.los_arcsec("tx", k)[low])) for k in los.configurations}
    s = jitter.settings
    b = None if budget is None else budget.budget
    return Verdict(
        {} if b is None else {c: b.worst_arcsec(c) for c in b.configurations},
        float(s.requirement_arcsec),
        "" if budget is None else budget.scenario,
        (float(s.fmin_hz), float(s.fmax_hz)),
        tx_low,
        {} if b is None else {c: b.summary(c) for c in b.configurations},
        jitter.first,
        jitter.labels,
        *_tolerance(jitter.first, mc),
        _attitude(jitter.first, att),
    )


def _with_requirement(v: Verdict, req: RequirementStepResult | None) -> Verdict:
    """``v`` with the budget-optimal design beside the others."""
    if req is None or not v.rms_arcsec:
        return v
    from dataclasses import replace

    result = req.run.result
    if result.status != "optimal":  # no design meets the constraints: said, not ranked
        return replace(v, requirement_missed=result.violated or ("a buildable design",))
    runs = {OPTIMUM_KEY: req.run}
    if req.hybrid is not None and req.hybrid.result.status == "optimal":
        runs[HYBRID_OPTIMUM_KEY] = req.hybrid
    return replace(
        v,
        rms_arcsec={**v.rms_arcsec, **{k: r.result.best.worst_los_arcsec for k, r in runs.items()}},
        budget={**v.budget, **{k: r.full_budget.summary("design") for k, r in runs.items()}},
        labels={**v.labels, **{k: req.labels[k] for k in runs}},
    )


def _tolerance(first: str, mc: MonteCarloStepResult | None) -> tuple[float | None, int, bool]:
    """The Monte Carlo's p99 of the budget's worst case of ``first``, its samples and
    whether the tolerances are the default ones."""
    if mc is None or mc.configuration != first or mc.worst_p99_arcsec is None:
        return None, 0, False
    return mc.worst_p99_arcsec, int(mc.summary["samples"]), mc.defaulted


def verdict_step(
    ctx: StepContext,
    optimisation: OptimisationResult | None = None,
    jitter: JitterResult | Skipped | None = None,
    budget: BudgetResult | Skipped | None = None,
    montecarlo: MonteCarloStepResult | Skipped | None = None,
    attitude: AttitudeStepResult | Skipped | None = None,
    requirement: RequirementStepResult | Skipped | None = None,
) -> VerdictResult:
    """The design the study is about and the budget's RMS line of sight against the
    requirement.

    Each part is None when its step did not run; the report's verdict then says less.
    """
    jit = None if isinstance(jitter, Skipped) else jitter
    bud = None if isinstance(budget, Skipped) else budget
    mc = None if isinstance(montecarlo, Skipped) else montecarlo
    att = None if isinstance(attitude, Skipped) else attitude
    req = None if isinstance(requirement, Skipped) else requirement
    return VerdictResult(
        None if optimisation is None else _adopted(optimisation, jit),
        None if jit is None else _with_requirement(_verdict(jit, bud, mc, att), req),
        _yours(ctx, optimisation, jit) if ctx.inputs.own_design else None,
        req,
    )
