"""Step ``montecarlo``: the design the study is about under its tolerances.

The tolerances are the design file's ``[uncertainty]`` section, else the study's default
ones (:data:`DEFAULT_TOLERANCES`: 5 % per strut on stiffness and on damping, 0.5 mm on
each joint coordinate, :data:`DEFAULT_SAMPLES` samples; docs/montecarlo.md). They apply to
the user's own design when the file gives one (:attr:`StudyInputs.own_design`), else to
the adopted design (the optimisation step's, else the file's design): the six
frequencies, kappa and h - h* of every sample and, when the budget step ran, the jitter
budget of every sample (its worst case and broadband RMS through the same sources and
bus, :mod:`hexiso.uncertainty.budget_los`; with the file's own tolerances when its
``outputs`` name ``"los"`` or ``"budget"``), in batches on local processes or the
section's Dask scheduler.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexiso.study.step import Skipped, StepContext
from hexiso.study.steps.budget import BudgetResult
from hexiso.study.steps.optimisation import OptimisationResult

if TYPE_CHECKING:
    from hexiso.isolator.model import Design
    from hexiso.uncertainty.budget_los import BudgetLOS
    from hexiso.uncertainty.run import MonteCarloResult
    from hexiso.uncertainty.spec import UncertaintySpec

__all__ = [
    "DEFAULT_SAMPLES",
    "DEFAULT_TOLERANCES",
    "MonteCarloStepResult",
    "default_spec",
    "montecarlo_step",
    "run_key",
]

#: The study's tolerances without an ``[uncertainty]`` section: ``(key, relative, sigma,
#: per strut)``, normal deviations: 5 % of each strut's stiffness and, apart, of its
#: damping; 0.5 mm on each coordinate of each payload and base joint.
DEFAULT_TOLERANCES: tuple[tuple[str, bool, float, bool], ...] = (
    ("struts.stiffness", True, 0.05, True),
    ("struts.damping", True, 0.05, True),
    ("hexapod.payload_joints", False, 5e-4, False),
    ("hexapod.base_joints", False, 5e-4, False),
)
#: Samples of the default tolerances (the quick study: :data:`DEFAULT_QUICK_SAMPLES`).
DEFAULT_SAMPLES = 16
DEFAULT_QUICK_SAMPLES = 8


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
    defaulted : bool
        Whether the tolerances are the study's default ones (no ``[uncertainty]``).
    configuration : str
        The budget's configuration of the varied design (``design`` or ``optimal``), ""
        without the budget.
    """

    result: MonteCarloResult
    summary: dict[str, Any]
    design_name: str
    defaulted: bool = False
    configuration: str = ""

    @property
    def worst_p99_arcsec(self) -> float | None:
        """The 99th percentile of the budget's worst case over the samples, arcsec (None
        without the budget)."""
        pct = self.summary.get("percentiles", {}).get("worst_los_arcsec")
        return None if pct is None else float(pct["p99"])


def default_spec(samples: int = DEFAULT_SAMPLES) -> UncertaintySpec:
    """The study's default tolerances (:data:`DEFAULT_TOLERANCES`), Sobol samples, seed 0,
    the modes only (the step adds the budget when it ran)."""
    from hexiso.uncertainty.spec import Distribution, UncertaintySpec, Variation

    variations = tuple(
        Variation(key, Distribution("normal", sigma, relative), per_strut=per_strut)
        for key, relative, sigma, per_strut in DEFAULT_TOLERANCES
    )
    return UncertaintySpec(variations, samples=samples, method="sobol", chunk_size=8)


def tolerances_text(spec: UncertaintySpec) -> str:
    """The tolerances in words: ``struts.stiffness 5 % per strut, ...``."""
    words = []
    for v in spec.variations:
        d = v.distribution
        size = f"{100 * d.scale:g} %" if d.relative else f"{d.scale:g} (SI)"
        if v.key.endswith("_joints") and not d.relative:
            size = f"{d.scale * 1e3:g} mm"
        words.append(f"{v.key} {size}{' per strut' if v.per_strut else ''} ({d.kind})")
    return ", ".join(words)


def budget_los_of(budget: BudgetResult, key: str) -> BudgetLOS:
    """The budget per sample of the budget step's configuration ``key``."""
    from hexiso.services.budget import run_budget
    from hexiso.uncertainty.budget_los import CONFIGURATION, BudgetLOS

    analysis = budget.jitter.analysis
    one = replace(analysis, models={CONFIGURATION: analysis.models[key]}, fsm=None)
    return BudgetLOS.from_analysis(one, budget.jitter.superelement, budget.inputs, run_budget)


def montecarlo_step(
    ctx: StepContext,
    optimisation: OptimisationResult | None = None,
    budget: BudgetResult | Skipped | None = None,
) -> MonteCarloStepResult | Skipped:
    """The spread of the modes and of the jitter budget of the design the study is about
    (the user's own, else the adopted one) under the file's tolerances or the default
    ones."""
    from hexiso.services.montecarlo import run_monte_carlo, with_budget_requirement
    from hexiso.uncertainty.spec import quantities

    spec = ctx.inputs.uncertainty
    defaulted = spec is None
    if spec is None:
        spec = default_spec(DEFAULT_QUICK_SAMPLES if ctx.settings.quick else DEFAULT_SAMPLES)
    if ctx.inputs.own_design:
        design, name = ctx.inputs.baseline, "your design (the design file's isolator)"
    elif optimisation is not None:
        design, name = optimisation.adopted_design, "the adopted design"
    else:
        design, name = ctx.inputs.baseline, "the design file's design"
    bud, key = None, ""
    # the budget per sample: always with the default tolerances; with the file's, when
    # its outputs ask for the line of sight ("los" or "budget": the study's is the budget)
    wanted = defaulted or any(o in ("los", "budget") for o in spec.outputs)
    if isinstance(budget, BudgetResult) and wanted:  # the verdict's design, as evaluated
        key = budget.jitter.first
        bud = budget_los_of(budget, key)
        design = budget.jitter.configurations[key].design
        name = (
            "your design (the design file's isolator)" if key == "design" else "the adopted design"
        )
    elif defaulted:
        return Skipped("No [uncertainty] section and no jitter budget to vary.")
    # the line of sight per sample is the budget's (the study's RMS is the budget's)
    outputs = tuple(o for o in spec.outputs if o not in ("los", "budget"))
    outputs = (*(outputs or ("modes",)), *(("budget",) if bud is not None else ()))
    kept = tuple(r for r in spec.requirements if r.quantity in quantities(outputs))
    spec = replace(spec, outputs=outputs, requirements=kept)
    if bud is not None:
        spec = with_budget_requirement(spec, bud.requirement_arcsec)
    which = "the default tolerances" if defaulted else "the [uncertainty] tolerances"
    ctx.say(f"Monte Carlo: {spec.samples} samples of {name} under {which}")

    def build() -> tuple[MonteCarloResult, dict[str, Any]]:
        mc = run_monte_carlo(design, spec, budget=bud, progress=ctx.say)
        return mc.result, mc.summary

    with ctx.timer("Monte Carlo"):
        result, summary = ctx.inputs.model_cache.get_or_build(
            "montecarlo", run_key(design, spec, bud), build, _encode, _decode(spec)
        ).value
    return MonteCarloStepResult(result, summary, name, defaulted, key)


def run_key(design: Design, spec: UncertaintySpec, budget: BudgetLOS | None) -> dict[str, Any]:
    """The model-cache key of a run: the design, the tolerances and the sample plan, the
    budget per sample (the telescope, the sources, the bus, the settings: every field but
    the callable and the kernel's tables), the library versions."""
    from hexiso.infra.cache import jsonable, library_versions

    bud = None
    if budget is not None:
        skip = ("run", "kernel")
        bud = {
            f.name: jsonable(getattr(budget, f.name)) for f in fields(budget) if f.name not in skip
        }
    return {
        "design": jsonable(design),
        "spec": jsonable(spec),
        "budget": bud,
        "versions": library_versions("numpy", "scipy"),
    }


def _encode(value: tuple[MonteCarloResult, dict[str, Any]]) -> dict[str, NDArray[Any]]:
    import json

    result, summary = value
    text = json.dumps(summary, allow_nan=True).encode("utf-8")
    return {
        **{f"input:{k}": np.asarray(v) for k, v in result.inputs.items()},
        **{f"output:{k}": np.asarray(v) for k, v in result.outputs.items()},
        "seconds": np.array(result.seconds),
        "summary": np.frombuffer(text, np.uint8),
    }


def _decode(
    spec: UncertaintySpec,
) -> Callable[[Mapping[str, NDArray[Any]]], tuple[MonteCarloResult, dict[str, Any]]]:
    def decode(arrays: Mapping[str, NDArray[Any]]) -> tuple[MonteCarloResult, dict[str, Any]]:
        import json

        from hexiso.uncertainty.run import MonteCarloResult

        def part(prefix: str) -> dict[str, NDArray[Any]]:
            return {
                k[len(prefix) :]: np.asarray(v) for k, v in arrays.items() if k.startswith(prefix)
            }

        summary = json.loads(bytes(np.asarray(arrays["summary"], np.uint8)).decode("utf-8"))
        result = MonteCarloResult(spec, part("input:"), part("output:"), float(arrays["seconds"]))
        return result, summary

    return decode
