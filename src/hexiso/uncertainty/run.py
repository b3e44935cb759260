"""A Monte Carlo run: chunks evaluated by an executor, streamed to disk, gathered.

:class:`MonteCarloTask` is what every chunk needs (the nominal design, the spec, the
reduced telescope when the line of sight is asked); :func:`evaluate_chunk` computes one
chunk from its index alone (its samples come from the seed, not from the caller), so the
results depend on neither the executor nor the number of workers. :func:`run_montecarlo`
submits the chunks not yet on disk, writes each as it completes and returns the whole
:class:`MonteCarloResult`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hexiso.core.progress import ProgressEvent
from hexiso.uncertainty.budget_los import BudgetLOS
from hexiso.uncertainty.executor import ChunkExecutor, SerialExecutor
from hexiso.uncertainty.kernel import (
    NominalDesign,
    batch_modes,
    batch_transmissibility,
    perturbed,
)
from hexiso.uncertainty.los import ReducedLOS, mass_increments
from hexiso.uncertainty.sampling import chunk_deviations, deviations_from_uniforms
from hexiso.uncertainty.spec import UncertaintySpec, quantities
from hexiso.uncertainty.stats import (
    rank_correlations,
    requirement_probability,
    saltelli_indices,
    summary,
)
from hexiso.uncertainty.store import ResultStore

__all__ = [
    "INPUT_PREFIX",
    "MonteCarloResult",
    "MonteCarloTask",
    "design_sobol_indices",
    "evaluate_chunk",
    "evaluate_deviations",
    "nominal_outputs",
    "output_names",
    "result_summary",
    "run_montecarlo",
]

Array = NDArray[np.float64]

#: Prefix of the input columns (the deviations) among a run's columns.
INPUT_PREFIX = "d:"


@dataclass(frozen=True, eq=False)
class MonteCarloTask:
    """Everything a chunk needs.

    Attributes
    ----------
    nominal : NominalDesign
    spec : UncertaintySpec
    los : ReducedLOS or None
        The telescope side of the coupled model, when ``"los"`` is in ``spec.outputs``.
    budget : BudgetLOS or None
        The jitter budget per sample, when ``"budget"`` is in ``spec.outputs``.
    """

    nominal: NominalDesign
    spec: UncertaintySpec
    los: ReducedLOS | None = None
    budget: BudgetLOS | None = None


def output_names(spec: UncertaintySpec) -> tuple[str, ...]:
    """The quantities a run computes, in order (:func:`hexiso.uncertainty.spec.quantities`)."""
    return quantities(spec.outputs)


def evaluate_chunk(
    task: MonteCarloTask,
    index: int,
    los: ReducedLOS | None = None,
    budget: BudgetLOS | None = None,
) -> dict[str, Array]:
    """The inputs (deviations, prefixed ``d:``) and outputs of chunk ``index``.

    ``los`` and ``budget`` replace ``task.los`` and ``task.budget`` (a Dask worker
    receives the scattered ones).
    """
    spec = task.spec
    D = chunk_deviations(spec, index)
    out: dict[str, Array] = {INPUT_PREFIX + n: D[:, j] for j, n in enumerate(spec.names)}
    out.update(evaluate_deviations(task, D, los, budget))
    return out


def evaluate_deviations(
    task: MonteCarloTask,
    D: Array,
    los: ReducedLOS | None = None,
    budget: BudgetLOS | None = None,
) -> dict[str, Array]:
    """The outputs of the samples of deviations ``D`` (m, d), (m,) each.

    The payload keys reach the line of sight through the telescope's rigid-body mass
    (:func:`hexiso.uncertainty.los.mass_increments`).
    """
    spec = task.spec
    batch = perturbed(task.nominal, spec, D)
    out: dict[str, Array] = {}
    if "modes" in spec.outputs:
        out.update(batch_modes(batch))
    if "transmissibility" in spec.outputs:
        out.update(batch_transmissibility(batch))
    red = los if los is not None else task.los
    if "los" in spec.outputs and red is not None:
        dM = None
        if red.rigid_mass is not None:
            dM = mass_increments(red.rigid_mass, task.nominal, spec, D)
        out["rms_los_arcsec"] = red.rms_arcsec(
            batch.payload_joints,
            batch.base_joints,
            batch.height,
            batch.stiffness,
            dM,
            batch.damping_scale,
        )
    bud = budget if budget is not None else task.budget
    if "budget" in spec.outputs and bud is not None:
        dM = mass_increments(bud.rigid_mass, task.nominal, spec, D)
        out.update(bud.evaluate(batch, task.nominal.stiffness, dM))
    return out


def nominal_outputs(task: MonteCarloTask) -> dict[str, float]:
    """The outputs of the nominal design (every deviation zero), per quantity."""
    D = np.zeros((1, task.spec.dimension))
    return {k: float(v[0]) for k, v in evaluate_deviations(task, D).items()}


@dataclass(frozen=True, eq=False)
class MonteCarloResult:
    """All samples of a run.

    Attributes
    ----------
    spec : UncertaintySpec
    inputs : mapping of str to (N,) ndarray
        The deviations, per column name (``struts.stiffness[1]``), in each key's unit
        or relative.
    outputs : mapping of str to (N,) ndarray
        ``f1_hz`` .. ``f6_hz`` (Hz), ``kappa``, ``h_minus_hstar_m`` (m),
        ``rms_los_arcsec``.
    seconds : float
        Wall-clock time of the run, s.
    resumed_chunks : int
        Chunks found on disk and not recomputed.
    """

    spec: UncertaintySpec
    inputs: Mapping[str, Array]
    outputs: Mapping[str, Array]
    seconds: float
    resumed_chunks: int = 0

    @property
    def samples(self) -> int:
        """N."""
        return int(next(iter(self.outputs.values())).shape[0])


def design_sobol_indices(task: MonteCarloTask, n: int = 4096) -> dict[str, dict[str, float]]:
    """First-order Sobol indices of the mode quantities per varied key (grouped columns).

    ``n (k + 2)`` batched evaluations (k keys) on a scrambled Sobol design
    (:func:`hexiso.uncertainty.stats.saltelli_indices`); the inputs are taken
    independent (the correlations are left out: with them the indices are not defined
    this way).

    Returns
    -------
    dict
        ``{quantity: {key: S_i}}``.
    """
    from dataclasses import replace

    spec = replace(task.spec, correlations=())
    groups = list(spec.slices().values())

    def model(D: Array) -> dict[str, Array]:
        return batch_modes(perturbed(task.nominal, spec, D))

    idx = saltelli_indices(
        model, lambda U: deviations_from_uniforms(spec, U), groups, n, seed=spec.seed
    )
    keys = [v.key for v in spec.variations]
    return {q: {k: float(x) for k, x in zip(keys, s, strict=True)} for q, s in idx.items()}


def _split(columns: Mapping[str, Array]) -> tuple[dict[str, Array], dict[str, Array]]:
    ins = {k[len(INPUT_PREFIX) :]: v for k, v in columns.items() if k.startswith(INPUT_PREFIX)}
    outs = {k: v for k, v in columns.items() if not k.startswith(INPUT_PREFIX)}
    return ins, outs


def run_montecarlo(
    task: MonteCarloTask,
    executor: ChunkExecutor | None = None,
    store: ResultStore | None = None,
    progress: Callable[[str], None] | None = None,
    *,
    max_chunks: int | None = None,
) -> MonteCarloResult:
    """Run (or continue) a Monte Carlo run.

    Parameters
    ----------
    task : MonteCarloTask
    executor : ChunkExecutor, optional
        :class:`~hexiso.uncertainty.executor.SerialExecutor` by default.
    store : ResultStore, optional
        Where each finished chunk is written (and the finished ones of an earlier run
        read back); in memory only without one.
    progress : callable, optional
        Receives a :class:`~hexiso.core.progress.ProgressEvent` per finished chunk.
    max_chunks : int, optional
        Stop after this many new chunks (an interrupted run, for tests and budgets);
        the result then holds the finished chunks only.
    """
    t0 = time.perf_counter()
    spec = task.spec
    ex = executor or SerialExecutor()
    done = store.done() if store is not None else set()
    todo = [i for i in range(spec.n_chunks) if i not in done]
    if max_chunks is not None:
        todo = todo[:max_chunks]
    if store is not None:
        store.start([INPUT_PREFIX + n for n in spec.names] + list(output_names(spec)))
    parts: dict[int, dict[str, Array]] = {}
    handle = ex.scatter(task.los) if task.los is not None else None
    bud = ex.scatter(task.budget) if task.budget is not None else None
    light = MonteCarloTask(task.nominal, spec, None, None)
    futures = [ex.submit(evaluate_chunk, light, i, handle, bud) for i in todo]
    index = {id(f): i for f, i in zip(futures, todo, strict=True)}
    try:
        for n, fut in enumerate(ex.as_completed(futures), start=1):
            i = index[id(fut)]
            parts[i] = fut.result()
            if store is not None:
                store.write(i, parts[i])
            if progress is not None:
                progress(_event(n + len(done), spec.n_chunks, spec))
    finally:
        if store is not None:  # the chunks written so far are recorded, also on Ctrl-C
            store.flush()
    if store is not None:  # the chunks done before (none without a store)
        for i in sorted(done):
            parts[i] = store.read(i)
    order = sorted(parts)
    columns = {k: np.concatenate([parts[i][k] for i in order]) for k in parts[order[0]]}
    ins, outs = _split(columns)
    return MonteCarloResult(spec, ins, outs, time.perf_counter() - t0, len(done))


def _event(done: int, total: int, spec: UncertaintySpec) -> ProgressEvent:
    samples = min(done * spec.chunk_size, spec.samples)
    return ProgressEvent(
        f"Monte Carlo: {done} of {total} chunks ({samples} samples)",
        stage="Monte Carlo",
        done=done,
        total=total,
        unit="chunks",
        detail=f"{samples} samples",
    )


def result_summary(
    result: MonteCarloResult,
    sobol: Mapping[str, Mapping[str, float]] | None = None,
    *,
    nominal: Mapping[str, float] | None = None,
    line_of_sight: Mapping[str, object] | None = None,
) -> dict[str, object]:
    """The JSON-ready summary of a run.

    Keys ``samples``, ``seconds``, ``percentiles``, ``mean``, ``std`` (each quantity),
    ``nominal`` (each quantity of the nominal design, when given), ``rank_correlations``
    (``{quantity: {input column: rho}}``), ``sobol_first_order`` (when given),
    ``line_of_sight`` (what the line of sight is computed for, when it is) and
    ``requirement`` (the probability of meeting the requirements with its 95 % Wilson
    interval, when there are requirements).
    """
    spec = result.spec
    out: dict[str, object] = {
        "samples": result.samples,
        "seconds": result.seconds,
        "method": spec.method,
        "seed": spec.seed,
        **summary(result.outputs),
    }
    if nominal is not None:
        out["nominal"] = dict(nominal)
    out["rank_correlations"] = rank_correlations(result.inputs, result.outputs)
    if line_of_sight is not None:
        out["line_of_sight"] = dict(line_of_sight)
    if sobol is not None:
        out["sobol_first_order"] = {q: dict(v) for q, v in sobol.items()}
    p = requirement_probability(result.outputs, spec.requirements)
    if p is not None:
        out["requirement"] = p.as_dict()
    return out
