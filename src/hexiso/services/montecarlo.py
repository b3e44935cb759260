"""A design's spread under the tolerances of its ``[uncertainty]`` section
(docs/montecarlo.md).

:func:`run_monte_carlo` is the one call of ``hexiso montecarlo`` and of the study's Monte
Carlo step: the samples in batches on local processes or a Dask cluster, their
percentiles and correlations, and (for the modes) first-order Sobol indices;
:func:`reduced_los` gives the reduced telescope model of the RMS line of sight per
sample under a base PSD, :func:`budget_los` the jitter budget per sample (the file's
``[disturbance]`` sources through its bus); :func:`check_samples` refuses, before the
run, tolerances that draw a mass, an inertia or a strut stiffness no built isolator has.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from hexiso.isolator.model import Design
    from hexiso.optics.budget import BudgetInputs
    from hexiso.optics.jitter import JitterSettings
    from hexiso.response.random import BasePSD
    from hexiso.services.telescope import Telescope
    from hexiso.uncertainty.budget_los import BudgetLOS
    from hexiso.uncertainty.executor import ChunkExecutor
    from hexiso.uncertainty.los import ReducedLOS
    from hexiso.uncertainty.run import MonteCarloResult, MonteCarloTask
    from hexiso.uncertainty.spec import UncertaintySpec
    from hexiso.uncertainty.store import ResultStore

__all__ = [
    "ILLUSTRATIVE_DISTURBANCE",
    "MonteCarloRun",
    "budget_los",
    "check_samples",
    "line_of_sight_info",
    "reduced_los",
    "run_monte_carlo",
    "with_budget_requirement",
]

#: What the line of sight is computed for without ``[psd]`` and ``[disturbance]``.
ILLUSTRATIVE_DISTURBANCE = (
    "the illustrative 1 mg white base acceleration (no [psd] or [disturbance] in the file)"
)


@dataclass(frozen=True, eq=False)
class MonteCarloRun:
    """A Monte Carlo run and its summary.

    Attributes
    ----------
    result : MonteCarloResult
        Every sample.
    sobol : dict or None
        First-order Sobol indices of the mode quantities per varied key (None when not
        asked, or with correlated inputs).
    summary : dict
        :func:`hexiso.uncertainty.run.result_summary`: percentiles, mean, std, rank
        correlations, the probability of meeting the requirements, the Sobol indices.
    executor : str
        Where the samples ran, in words.
    """

    result: MonteCarloResult
    sobol: dict[str, dict[str, float]] | None
    summary: dict[str, Any]
    executor: str


def reduced_los(
    telescope: Telescope,
    design: Design,
    settings: JitterSettings,
    psd: BasePSD | None,
    points: int,
    *,
    disturbance: str | None = None,
) -> ReducedLOS:
    """The reduced model of the RMS line of sight per sample: ``telescope`` on the
    design's isolator under the base PSD ``psd`` (None: the illustrative default over the
    analysis band, :func:`hexiso.response.random.default_base_psd`), on a grid converged
    on the nominal system (:func:`hexiso.uncertainty.los_grid.los_grid`).

    Parameters
    ----------
    telescope : Telescope
    design : Design
        The varied design; its struts damped to ``settings.strut_damping_ratio``.
    settings : JitterSettings
    psd : BasePSD or None
    points : int
        Log-spaced frequencies of the first grid (``[uncertainty] los_points``).
    disturbance : str, optional
        ``psd`` in words (default: :data:`ILLUSTRATIVE_DISTURBANCE` without ``psd``, the
        ``[psd]`` table's extent with it).
    """
    from hexiso.response.random import default_base_psd
    from hexiso.services.telescope import jitter_analysis
    from hexiso.uncertainty.los import ReducedLOS

    iso = {"optimal": design.isolator(settings.strut_damping_ratio, "optimal")}
    analysis = jitter_analysis(telescope, iso, settings)
    if disturbance is None:
        disturbance = ILLUSTRATIVE_DISTURBANCE
        if psd is not None:
            f = psd.frequencies_hz
            disturbance = (
                f"the base acceleration of the file's [psd] ({f.size} points from {f[0]:g} "
                f"to {f[-1]:g} Hz)"
            )
    if psd is None:
        psd = default_base_psd(settings.fmin_hz, settings.fmax_hz)
    red = ReducedLOS.from_analysis(analysis, psd, points=points)
    return red.with_disturbance(disturbance)


def budget_los(
    telescope: Telescope, design: Design, settings: JitterSettings, inputs: BudgetInputs
) -> BudgetLOS:
    """The jitter budget per sample: ``telescope`` on the design's isolator (struts damped
    to ``settings.strut_damping_ratio``), the sources, bus and requirement of ``inputs``
    (:class:`hexiso.uncertainty.budget_los.BudgetLOS`).

    Raises
    ------
    InputError
        For an isolator that does not fit the telescope (the nominal one is checked).
    """
    from hexiso.services.budget import run_budget
    from hexiso.services.telescope import jitter_analysis
    from hexiso.uncertainty.budget_los import CONFIGURATION, BudgetLOS

    iso = design.isolator(settings.strut_damping_ratio, CONFIGURATION)
    analysis = jitter_analysis(telescope, {CONFIGURATION: iso}, settings)
    return BudgetLOS.from_analysis(analysis, telescope.superelement, inputs, run_budget)


def with_budget_requirement(spec: UncertaintySpec, requirement_arcsec: float) -> UncertaintySpec:
    """``spec`` with ``worst_los_arcsec <= requirement_arcsec`` among its requirements,
    unless it bounds ``worst_los_arcsec`` already (or has no ``"budget"`` output)."""
    from dataclasses import replace

    from hexiso.uncertainty.spec import Requirement

    if "budget" not in spec.outputs or any(
        r.quantity == "worst_los_arcsec" for r in spec.requirements
    ):
        return spec
    req = Requirement("worst_los_arcsec", maximum=float(requirement_arcsec))
    return replace(spec, requirements=(*spec.requirements, req))


def line_of_sight_info(
    spec: UncertaintySpec, los: ReducedLOS | None, budget: BudgetLOS | None
) -> dict[str, Any] | None:
    """What the line of sight of a run is computed for (the summary's ``line_of_sight``):
    ``disturbance`` in words, ``frequencies`` of the reduced model's grid, the budget's
    ``requirement_arcsec``; None without a line of sight."""
    out: dict[str, Any] = {}
    if "budget" in spec.outputs and budget is not None:
        out["budget"] = {
            "disturbance": f"the [disturbance] budget: {budget.inputs.scenario}",
            "requirement_arcsec": budget.requirement_arcsec,
            "quantities": {
                "worst_los_arcsec": "each tonal source at its worst speed, the others' "
                "broadband RMS, root-sum-square",
                "spread_los_arcsec": "every source's broadband RMS (the wheels spread over "
                "their speeds), root-sum-square",
            },
        }
    if "los" in spec.outputs and los is not None:
        out["rms_los_arcsec"] = {
            "disturbance": los.disturbance or ILLUSTRATIVE_DISTURBANCE,
            "frequencies": int(los.frequencies_hz.size),
        }
    return out or None


def check_samples(design: Design, spec: UncertaintySpec) -> None:
    """Refuse ``spec`` if a draw of its run gives ``design`` a non-physical mass, inertia or
    strut stiffness (:func:`hexiso.uncertainty.physical.check_draws`).

    Raises
    ------
    ConfigError
        Naming the key's scale, its value and the share of the draws that are not physical.
    """
    from hexiso.uncertainty.kernel import NominalDesign
    from hexiso.uncertainty.physical import check_draws

    check_draws(NominalDesign.from_design(design), spec)


def run_monte_carlo(
    design: Design,
    spec: UncertaintySpec,
    *,
    los: ReducedLOS | None = None,
    budget: BudgetLOS | None = None,
    workers: int | None = None,
    store: ResultStore | None = None,
    sobol: bool = False,
    progress: Callable[[str], None] | None = None,
    executor: ChunkExecutor | None = None,
    checked: bool = False,
) -> MonteCarloRun:
    """The samples of ``design`` under ``spec``, and their summary.

    Parameters
    ----------
    design : Design
        The nominal design.
    spec : UncertaintySpec
        The tolerances, the sample count and seed, the outputs, the requirements, the
        Dask scheduler (``spec.scheduler``; None: local processes).
    los : ReducedLOS, optional
        The telescope side of the line of sight (with ``"los"`` in ``spec.outputs``).
    budget : BudgetLOS, optional
        The jitter budget per sample (with ``"budget"`` in ``spec.outputs``, or ``"los"``
        and no ``los``: :func:`budget_los`).
    workers : int, optional
        Local processes (default: the CPUs available).
    store : ResultStore, optional
        Where each finished chunk is written (and read back on resume).
    sobol : bool
        Also the first-order Sobol indices of the modes (not with correlated inputs).
    progress : callable, optional
        Status lines.
    executor : ChunkExecutor, optional
        Where the chunks run (the caller shuts it down); default
        :func:`hexiso.uncertainty.executor.make_executor` of ``workers`` and
        ``spec.scheduler``, shut down here.
    checked : bool
        The draws were checked already (:func:`check_samples`); else they are checked
        first.

    Returns
    -------
    MonteCarloRun

    Raises
    ------
    ConfigError
        Before anything runs or is written, for a tolerance with non-physical draws.
    InputError
        For a requirement on a line of sight not computed
        (:func:`hexiso.uncertainty.spec.line_of_sight_outputs`).
    """
    from hexiso.uncertainty.executor import make_executor
    from hexiso.uncertainty.kernel import NominalDesign
    from hexiso.uncertainty.run import MonteCarloTask, run_montecarlo
    from hexiso.uncertainty.spec import line_of_sight_outputs

    if "budget" not in spec.outputs:  # "los" is the budget's when only a budget is given
        spec = line_of_sight_outputs(spec, budget is not None and los is None)
    if not checked:
        check_samples(design, spec)
    task = MonteCarloTask(NominalDesign.from_design(design), spec, los, budget)
    own = executor is None
    ex = make_executor(workers, spec.scheduler) if executor is None else executor
    if progress is not None:
        progress(f"{spec.samples} samples in {spec.n_chunks} chunks on {ex.label}")
    try:
        result = run_montecarlo(task, ex, store, progress)
    except BaseException:
        if own:
            ex.shutdown(wait=False, cancel_futures=True)
        raise
    if own:
        ex.shutdown()
    return _finish(task, result, sobol, progress, ex.label)


def _finish(
    task: MonteCarloTask,
    result: MonteCarloResult,
    sobol: bool,
    progress: Callable[[str], None] | None,
    label: str,
) -> MonteCarloRun:
    """The run with its Sobol indices (when asked), nominal values and summary."""
    from hexiso.uncertainty.run import design_sobol_indices, nominal_outputs, result_summary

    spec = task.spec
    indices = None
    if sobol and "modes" in spec.outputs and not spec.correlations:
        if progress is not None:
            progress("first-order Sobol indices of the modes")
        indices = design_sobol_indices(task, min(4096, 1 << max(1, spec.samples.bit_length() - 1)))
    if progress is not None:
        progress("the nominal design")
    summary = result_summary(
        result,
        indices,
        nominal=nominal_outputs(task),
        line_of_sight=line_of_sight_info(spec, task.los, task.budget),
    )
    return MonteCarloRun(result, indices, summary, label)
