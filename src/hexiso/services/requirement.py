"""Design to the requirement on a design file's budget (docs/requirement.md).

:func:`requirement_setup` reads the file's ``[design]`` (``objective = "budget"``) with the
values of the variables it does not vary (the file's own design, else the adopted one) and
the references beside it (your design, the note-di optimum, note Table 4); :func:`run_requirement`
searches, re-evaluates the optimum by the general (non-kernel) budget and, when asked, the
trade-off front.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

if TYPE_CHECKING:
    from hexiso.attitude.trade import AttitudeInputs
    from hexiso.core.active import ActiveStrut
    from hexiso.core.geometry import Hexapod
    from hexiso.core.struts import StrutModel
    from hexiso.infra.cache import ModelCache
    from hexiso.optics.budget import BudgetInputs, JitterBudget
    from hexiso.optics.jitter import JitterSettings
    from hexiso.requirement import (
        Evaluation,
        Evaluator,
        FrontPoint,
        RequirementProblem,
        RequirementResult,
    )
    from hexiso.requirement.robust import RobustBudgetResult
    from hexiso.services.isolators import EvaluatedIsolator
    from hexiso.services.telescope import Telescope
    from hexiso.uncertainty.budget_los import BudgetLOS
    from hexiso.uncertainty.executor import ChunkExecutor

__all__ = [
    "CONSTRAINT_HEADER",
    "DESIGN_HEADER",
    "RequirementRun",
    "RequirementSetup",
    "attitude_bandwidth_hz",
    "constraint_rows",
    "design_rows",
    "design_values",
    "requirement_setup",
    "run_requirement",
    "setup_of",
]

Progress = Callable[[str], None]


class RequirementSpec(Protocol):
    """``[design]`` with the budget objective (``hexiso.io.requirement.RequirementSection``)."""

    @property
    def hybrid(self) -> bool:
        """Whether the struts carry the ``[control]`` loop."""
        ...

    @property
    def dstrut(self) -> bool:
        """Whether the struts are D-struts."""
        ...

    @property
    def kind(self) -> str:
        """The struts designed: passive, hybrid or d-strut."""
        ...

    def problem(
        self,
        fixed: Mapping[str, float],
        attitude_bandwidth_hz: float | None = None,
        name: str = "design",
    ) -> RequirementProblem:
        """The problem with the values of the variables not varied."""
        ...


class RequirementDocument(Protocol):
    """What this module reads of a design file (:class:`hexiso.io.document.DesignDocument`)."""

    @property
    def name(self) -> str:
        """The file's name."""
        ...

    def isolator(self) -> tuple[Hexapod, StrutModel] | None:
        """``[hexapod]`` with its ``[struts]`` (None without)."""
        ...

    def mounting_point(self) -> float | None:
        """``[bus] mounting_point``, m (None without)."""
        ...

    def requirement(self) -> RequirementSpec:
        """``[design]`` with ``objective = "budget"``."""
        ...

    def attitude(self) -> AttitudeInputs | None:
        """``[attitude]`` (None without)."""
        ...

    def hybrid_loop(self) -> tuple[ActiveStrut, bool] | None:
        """``[control]``'s loop and whether its gain is to be optimised (None without)."""
        ...


def design_values(
    hexapod: Hexapod, struts: StrutModel, *, kind: str = "passive"
) -> dict[str, float] | None:
    """The variables of a symmetric hexapod on six equal spring-damper struts, or with
    ``kind`` ``"hybrid"`` on six equal IFF or DVF struts (their passive stiffness
    ``k_a + k_p``, parallel damper, gain and corner), ``"d-strut"`` on six equal D-struts
    (K_A as ``stiffness``, C_A as ``damping``, ``k_b``); None for any other design: the
    budget objective's variables do not describe it."""
    from hexiso.core.active import ActiveStrut
    from hexiso.core.struts import DStrut, SpringDamper

    p = hexapod.parameters
    loop: dict[str, float] = {}
    if kind == "hybrid" and isinstance(struts, ActiveStrut) and struts.law != "transfer":
        k, c = np.asarray(struts.stiffness, float), np.asarray(struts.c_p, float)
        loop = {"gain": float(struts.gain), "corner_hz": float(struts.corner_hz)}
    elif kind == "d-strut" and isinstance(struts, DStrut):
        k, c = np.asarray(struts.k_a, float), np.asarray(struts.c_a, float)
        if np.ptp(struts.k_b) > 0:
            return None
        loop = {"k_b": float(np.asarray(struts.k_b)[0])}
    elif isinstance(struts, SpringDamper):
        k, c = np.asarray(struts.k, float), np.asarray(struts.c, float)
    else:
        return None
    if p is None or np.ptp(k) > 0 or np.ptp(c) > 0:
        return None
    return {
        "payload_radius": float(p.payload_radius),
        "base_radius": float(p.base_radius),
        "payload_pair_angle_deg": float(p.payload_pair_angle_deg),
        "base_pair_angle_deg": float(p.base_pair_angle_deg),
        "height": float(hexapod.height),
        "stiffness": float(k[0]),
        "damping": float(c[0]),
        **loop,
    }


@dataclass(frozen=True, eq=False)
class RequirementSetup:
    """The problem, its evaluator and the references (:func:`requirement_setup`).

    Attributes
    ----------
    evaluator : Evaluator
    references : dict of str to EvaluatedIsolator
        Your design (``design``, when the file has one), the note-di optimum
        (``optimal``) and note Table 4 (``cubic``), as every command evaluates them.
    fixed_from : str
        Where the values of the variables not varied come from, in words.
    """

    evaluator: Evaluator
    references: dict[str, EvaluatedIsolator]
    fixed_from: str


def requirement_setup(
    doc: RequirementDocument,
    telescope: Telescope,
    settings: JitterSettings,
    inputs: BudgetInputs,
    cache: ModelCache | None = None,
    *,
    progress: Progress | None = None,
) -> RequirementSetup:
    """The design to the requirement of ``doc`` on ``telescope`` under ``inputs``: the
    references are the isolators every command evaluates
    (:func:`hexiso.services.isolators.evaluated_isolators`), the fixed values the first's.

    Raises
    ------
    ConfigError
        For a ``[design]`` that is not the budget objective's, bad bounds or constraints,
        or a file design the variables cannot describe.
    """
    from hexiso.errors import ConfigError
    from hexiso.services.isolators import evaluated_isolators
    from hexiso.services.montecarlo import budget_los

    spec = doc.requirement()
    loop = doc.hybrid_loop() if spec.hybrid else None
    if spec.hybrid and loop is None:
        raise ConfigError("design.isolator", "hybrid", "a [control] section (the struts' loop)")
    refs = evaluated_isolators(doc, telescope.payload, settings, cache, progress=progress)
    first = next(iter(refs.values()))
    budget = budget_los(telescope, first.design, settings, inputs)
    return setup_of(spec, refs, budget, doc.attitude(), doc.name, loop=loop)


def attitude_bandwidth_hz(attitude: AttitudeInputs | None) -> float:
    """The attitude bandwidth, Hz: ``[attitude]``'s, else the default loop's (the note's
    0.1 Hz)."""
    from hexiso.response.attitude import AttitudeControl

    control = AttitudeControl() if attitude is None else attitude.control
    return float(control.bandwidth_hz)


def setup_of(
    spec: RequirementSpec,
    references: Mapping[str, EvaluatedIsolator],
    budget: BudgetLOS,
    attitude: AttitudeInputs | None,
    name: str = "design",
    *,
    loop: tuple[ActiveStrut, bool] | None = None,
) -> RequirementSetup:
    """The setup of ``spec`` with the values the first of ``references`` gives the
    variables not varied, evaluated on ``budget``; ``attitude``: the ``[attitude]`` loop
    (None: the default one) of the lowest-mode factor and the margins; ``loop``: a
    hybrid's (``[control]``: the struts and whether the gain is the optimal one, then
    that of the first reference's hybrid carrying the telescope's rigid mass).

    Raises
    ------
    ConfigError
        When the first reference is not a symmetric hexapod on six equal spring-damper
        struts, or for a constraint ``spec`` cannot state.
    """
    from hexiso.errors import ConfigError
    from hexiso.requirement import Evaluator

    refs = dict(references)
    first = next(iter(refs.values()))
    fixed = design_values(first.isolator.hexapod, first.isolator.struts, kind=spec.kind)
    if fixed is None:
        raise ConfigError(
            "hexapod", first.isolator.hexapod.parameters or "payload_joints",
            "a symmetric hexapod on six equal spring-damper struts (the budget objective's "
            "variables; six equal D-struts with isolator = \"d-strut\")",
        )  # fmt: skip
    active = None
    if loop is not None:
        active, fixed = _hybrid_fixed(loop, fixed, first.isolator.hexapod, budget)
    problem = spec.problem(fixed, attitude_bandwidth_hz(attitude), name=name)
    words = {"design": f"your design ({name})", "optimal": "the adopted design"}
    control = None if attitude is None else attitude.control
    evaluator = Evaluator(problem, budget, control, active)
    return RequirementSetup(evaluator, refs, words.get(first.key, first.label))


def _hybrid_fixed(
    loop: tuple[ActiveStrut, bool], fixed: dict[str, float], hexapod: Hexapod, budget: BudgetLOS
) -> tuple[ActiveStrut, dict[str, float]]:
    """The loop of a hybrid problem and the fixed values with its gain and corner."""
    from hexiso.core.frames import mass_properties_from_matrix
    from hexiso.core.payload import RigidPayload
    from hexiso.errors import ConfigError
    from hexiso.response import rigid_model
    from hexiso.response.active import optimal_gain

    struts, optimal = loop
    if struts.law == "transfer":
        raise ConfigError("control.law", "transfer", "iff or dvf (a gain to design)")
    out = {"gain": struts.gain, "corner_hz": struts.corner_hz, **fixed}
    if optimal and not fixed.get("gain"):  # the file's own active struts keep their gain
        on = struts.scaled_to(fixed["stiffness"], fixed["damping"])
        payload = RigidPayload(*mass_properties_from_matrix(budget.rigid_mass))
        out["gain"] = optimal_gain(rigid_model(hexapod, payload, on), on).gain
    return struts, out


@dataclass(frozen=True, eq=False)
class RequirementRun:
    """The search and what it is compared with.

    Attributes
    ----------
    setup : RequirementSetup
    result : RequirementResult
    references : dict of str to Evaluation
        Each reference design evaluated by the same budget and constraints (those the
        variables describe).
    full_budget : JitterBudget
        The optimum's budget by the general path (no kernel), configuration ``design``.
    front : list of FrontPoint
        The trade-off front (empty unless asked).
    robust : RobustBudgetResult, optional
        The robust design under the file's tolerances (``--robust``).
    """

    setup: RequirementSetup
    result: RequirementResult
    references: dict[str, Evaluation]
    full_budget: JitterBudget
    front: list[FrontPoint] = field(default_factory=list)
    robust: RobustBudgetResult | None = None

    @property
    def full_check_arcsec(self) -> float:
        """The optimum's worst case by the general budget, arcsec."""
        from hexiso.uncertainty.budget_los import CONFIGURATION

        return self.full_budget.worst_arcsec(CONFIGURATION)

    @property
    def full_check_error(self) -> float:
        """|full / kernel - 1| of the optimum's worst case."""
        return abs(self.full_check_arcsec / self.result.best.worst_los_arcsec - 1)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: the result, the references (label and evaluation), the check,
        the front."""
        labels = {k: e.label for k, e in self.setup.references.items()}
        return {
            **self.result.as_dict(),
            "fixed_from": self.setup.fixed_from,
            "requirement_arcsec": self.setup.evaluator.budget.requirement_arcsec,
            "references": {
                k: {"label": labels[k], **e.as_dict()} for k, e in self.references.items()
            },
            "full_budget_check": {
                "worst_los_arcsec": self.full_check_arcsec,
                "relative_difference": self.full_check_error,
            },
            "front": [{"min_isolator_hz": fp.level_hz, **fp.best.as_dict()} for fp in self.front],
            **({"robust": self.robust.as_dict()} if self.robust is not None else {}),
        }


def run_requirement(
    setup: RequirementSetup,
    executor: ChunkExecutor | None = None,
    *,
    pareto: int = 0,
    progress: Progress | None = None,
    result: RequirementResult | None = None,
    front: list[FrontPoint] | None = None,
) -> RequirementRun:
    """Search (:func:`hexiso.requirement.optimize_budget`; ``result``: a search already
    made, e.g. kept in the model cache), check the optimum by the general budget,
    evaluate the references and, with ``pareto`` > 1, the front (``front``: one already
    made)."""
    from hexiso.requirement import optimize_budget, pareto_front

    ev = setup.evaluator
    if result is None:
        result = optimize_budget(ev, executor, progress=progress)
    refs = {}
    for key, iso in setup.references.items():
        values = design_values(iso.isolator.hexapod, iso.isolator.struts, kind=ev.problem.kind)
        if values is not None:
            refs[key] = ev.evaluate_values(values)
    if front is None:
        front = (
            pareto_front(ev, pareto, executor, sample=result.evaluated, progress=progress)
            if pareto > 1
            else []
        )
    result = _with_front_end(result, front, ev.problem.min_isolator_hz)
    full = ev.budget_of(result.best.values, kernel=False)
    return RequirementRun(setup, result, refs, full, front)


def _with_front_end(
    result: RequirementResult, front: list[FrontPoint], bound_hz: float | None
) -> RequirementResult:
    """``result`` with the front's end at the problem's own bound when that is better
    (the front continues from designs the single search did not start from)."""
    from dataclasses import replace

    if not front or bound_hz is None or front[0].level_hz != bound_hz:
        return result
    end = front[0].best
    if result.status == "optimal" and end.worst_los_arcsec >= result.best.worst_los_arcsec:
        return result
    statement = result.statement + "; the front's end at the same bound was better and is taken"
    return replace(result, best=end, status="optimal", statement=statement)


#: The columns of :func:`design_rows`.
DESIGN_HEADER = (
    "design", "R_P (mm)", "R_B (mm)", "phi (deg)", "theta (deg)", "H (mm)", "k (N/m)",
    "c (N s/m)", "lowest mode (Hz)", "worst (arcsec)", "requirement", "constraints met",
)  # fmt: skip
#: The columns of :func:`constraint_rows`.
CONSTRAINT_HEADER = ("constraint", "value", "limit", "margin", "")


def _row(name: str, e: Evaluation, requirement: float) -> list[str]:
    from hexiso.optics.requirement import requirement_verdict

    v = e.values
    met = "yes" if e.feasible else "no: " + ", ".join(e.missed or (e.error,))
    if "gain" in v:
        name += f", hybrid: gain {v['gain']:.4g}, corner {v['corner_hz']:.3g} Hz"
    return [
        name,
        f"{1e3 * v['payload_radius']:.4g}", f"{1e3 * v['base_radius']:.4g}",
        f"{v['payload_pair_angle_deg']:.4g}", f"{v['base_pair_angle_deg']:.4g}",
        f"{1e3 * v['height']:.4g}", f"{v['stiffness']:.4g}", f"{v['damping']:.4g}",
        f"{e.lowest_isolator_hz:.4g}", f"{e.worst_los_arcsec:.4e}",
        requirement_verdict(e.worst_los_arcsec, requirement), met,
    ]  # fmt: skip


def design_rows(run: RequirementRun, optimum: str = "") -> list[list[str]]:
    """The rows of :data:`DESIGN_HEADER`: the optimum (``optimum``: its name; default
    ``budget-optimal (status)``), then each reference the variables describe."""
    r, req = run.result, run.setup.evaluator.budget.requirement_arcsec
    labels = {k: e.label for k, e in run.setup.references.items()}
    rows = [_row(optimum or f"budget-optimal ({r.status})", r.best, req)]
    return rows + [_row(labels[k], e, req) for k, e in run.references.items()]


def constraint_rows(e: Evaluation) -> list[list[str]]:
    """The rows of :data:`CONSTRAINT_HEADER`: each constraint's value, limit, margin and
    whether it is met."""
    from hexiso.requirement.evaluate import unit

    def text(x: float, k: str) -> str:
        u = unit(k)
        return f"{x:.4g}" if u == "-" else f"{x:.4g} {u}"

    return [
        [k, text(v, k), text(lim, k), f"{g:+.3g}", "VIOLATED" if k in e.missed else "met"]
        for k, (v, lim, g) in e.constraints.items()
    ]
