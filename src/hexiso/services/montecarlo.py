"""A design's spread under the tolerances of its ``[uncertainty]`` section
(docs/montecarlo.md).

:func:`run_monte_carlo` is the one call of ``hexiso montecarlo`` and of the study's Monte
Carlo step: the samples in batches on local processes or a Dask cluster, their
percentiles and correlations, and (for the modes) first-order Sobol indices;
:func:`reduced_los` gives the reduced telescope model of the RMS line of sight per
sample; :func:`check_samples` refuses, before the run, tolerances that draw a mass, an
inertia or a strut stiffness no built isolator has.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from hexiso.isolator.model import Design
    from hexiso.optics.jitter import JitterSettings
    from hexiso.response.random import BasePSD
    from hexiso.services.telescope import Telescope
    from hexiso.uncertainty.executor import ChunkExecutor
    from hexiso.uncertainty.los import ReducedLOS
    from hexiso.uncertainty.run import MonteCarloResult
    from hexiso.uncertainty.spec import UncertaintySpec
    from hexiso.uncertainty.store import ResultStore

__all__ = ["MonteCarloRun", "check_samples", "reduced_los", "run_monte_carlo"]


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
) -> ReducedLOS:
    """The reduced model of the RMS line of sight per sample: ``telescope`` on the
    design's isolator under the base PSD ``psd`` (None: the illustrative default over the
    analysis band, :func:`hexiso.response.random.default_base_psd`).

    Parameters
    ----------
    telescope : Telescope
    design : Design
        The varied design; its struts damped to ``settings.strut_damping_ratio``.
    settings : JitterSettings
    psd : BasePSD or None
    points : int
        Frequencies of the grid (``[uncertainty] los_points``).
    """
    from hexiso.response.random import default_base_psd
    from hexiso.services.telescope import jitter_analysis
    from hexiso.uncertainty.los import ReducedLOS

    iso = {"optimal": design.isolator(settings.strut_damping_ratio, "optimal")}
    analysis = jitter_analysis(telescope, iso, settings)
    if psd is None:
        psd = default_base_psd(settings.fmin_hz, settings.fmax_hz)
    return ReducedLOS.from_analysis(analysis, psd, points=points)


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
    """
    from hexiso.uncertainty.executor import make_executor
    from hexiso.uncertainty.kernel import NominalDesign
    from hexiso.uncertainty.run import (
        MonteCarloTask,
        design_sobol_indices,
        result_summary,
        run_montecarlo,
    )

    if not checked:
        check_samples(design, spec)
    task = MonteCarloTask(NominalDesign.from_design(design), spec, los)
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
    indices = None
    if sobol and "modes" in spec.outputs and not spec.correlations:
        if progress is not None:
            progress("first-order Sobol indices of the modes")
        indices = design_sobol_indices(task, min(4096, 1 << max(1, spec.samples.bit_length() - 1)))
    return MonteCarloRun(result, indices, result_summary(result, indices), ex.label)
