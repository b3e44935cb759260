"""One design's jitter budget and constraints (docs/requirement.md).

:class:`Evaluator` turns a point of a :class:`~hexiso.requirement.problem.RequirementProblem`
into an isolator (the symmetric hexapod of its five parameters on six equal struts:
spring-dampers, D-struts, or the ``[control]`` loop's active struts for a hybrid) and
evaluates it on the telescope, sources and bus of a
:class:`hexiso.uncertainty.budget_los.BudgetLOS` (the telescope's condensed modes and the
sources' spectra kept across designs): the worst-case RMS line of sight (each tonal source
at its exact worst speed, the others' broadband RMS, root-sum-square) and each constraint
asked, as a margin ``g`` (>= 0 met, relative to its limit).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import InputError
from hexiso.requirement.problem import REQUIREMENT_UNITS, RequirementProblem

if TYPE_CHECKING:
    from hexiso.core.active import ActiveStrut
    from hexiso.isolator.model import Isolator
    from hexiso.optics.budget import JitterBudget
    from hexiso.response.attitude import AttitudeControl
    from hexiso.uncertainty.budget_los import BudgetLOS

__all__ = ["CONSTRAINT_UNITS", "MET_TOLERANCE", "Evaluation", "Evaluator"]

Array = NDArray[np.float64]

#: Each constraint's unit (its value and limit).
CONSTRAINT_UNITS: dict[str, str] = {
    "min_isolator_hz": "Hz",
    "max_stroke_m": "m",
    "max_load_case_stroke_m": "m",
    "strut_length_m": "m",
    "min_damping_ratio": "-",
    "max_decoupling_m": "m",
    "attitude_margins": "-",
    "max_actuator_force_n": "N",
}
#: A constraint counts as met when its margin is at least minus this (relative to its
#: limit: a lowest mode 1e-6 below its bound is on it).
MET_TOLERANCE = 1e-6
#: The worst case given to a design that cannot be built (degenerate geometry), arcsec.
_UNBUILT = 1e3


@dataclass(frozen=True)
class Evaluation:
    """One design evaluated.

    Attributes
    ----------
    x : (d,) ndarray
        The problem's variables.
    values : dict of str to float
        Every variable (:data:`~hexiso.requirement.problem.REQUIREMENT_UNITS`).
    worst_los_arcsec : float
        The budget's worst case, arcsec (``_UNBUILT`` for a design that cannot be built).
    constraints : dict of str to (float, float, float)
        Per constraint asked: (value, limit, margin ``g``); ``g >= 0`` met. The strut
        length's value is the length farthest outside (or nearest) its bounds.
    lowest_isolator_hz : float
        The lowest isolator mode (coupled, fixed base), Hz (nan when not built).
    error : str
        Why the design could not be built ("" when it was).
    """

    x: Array
    values: dict[str, float]
    worst_los_arcsec: float
    constraints: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    lowest_isolator_hz: float = float("nan")
    error: str = ""

    @property
    def violation(self) -> float:
        """The sum of the constraints' shortfalls ``max(0, -g)`` (0: feasible)."""
        if self.error:
            return 1e6
        return float(sum(max(0.0, -g) for _, _, g in self.constraints.values()))

    @property
    def feasible(self) -> bool:
        """Whether every constraint is met (to :data:`MET_TOLERANCE` of its limit)."""
        return not self.error and not self.missed

    @property
    def missed(self) -> tuple[str, ...]:
        """The constraints not met (:data:`MET_TOLERANCE`)."""
        return tuple(k for k, (_, _, g) in self.constraints.items() if g < -MET_TOLERANCE)

    @property
    def binding(self) -> tuple[str, ...]:
        """The constraints violated, or active (``|g| <= 1e-3``)."""
        return tuple(k for k, (_, _, g) in self.constraints.items() if g <= 1e-3)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready, SI: ``values``, ``worst_los_arcsec``, ``lowest_isolator_hz``,
        ``constraints`` (``value``, ``limit``, ``margin``, ``unit``, ``met``), ``feasible``."""
        return {
            "values": dict(self.values),
            "worst_los_arcsec": self.worst_los_arcsec,
            "lowest_isolator_hz": self.lowest_isolator_hz,
            "constraints": {
                k: {
                    "value": v,
                    "limit": lim,
                    "margin": g,
                    "unit": CONSTRAINT_UNITS[k],
                    "met": bool(g >= -MET_TOLERANCE),
                }
                for k, (v, lim, g) in self.constraints.items()
            },
            "feasible": self.feasible,
            **({"error": self.error} if self.error else {}),
        }


@dataclass(frozen=True, eq=False)
class Evaluator:
    """Evaluates designs of ``problem`` on the budget of ``budget`` (module docstring).

    Picklable: sent to worker processes (the budget's kernel travels empty and each
    process fills its own).

    Parameters
    ----------
    problem : RequirementProblem
    budget : BudgetLOS
        The telescope, the sources, the bus and the budget settings
        (:func:`hexiso.services.montecarlo.budget_los`).
    attitude : AttitudeControl, optional
        The attitude loop of the ``attitude_margins`` constraint (None: the default
        loop, :class:`hexiso.response.attitude.AttitudeControl`).
    loop : ActiveStrut, optional
        The struts' loop of a hybrid problem (its law and the actuator / parallel
        stiffness ratio; the gain and corner frequency are the design's). A design whose
        values have a ``gain`` is the hybrid, one without it the passive design: the
        lowest isolator mode and the damping ratio of a hybrid are its closed-loop
        isolator poles' (the smallest ``|s| / 2 pi`` and ``-Re s / |s|``,
        :func:`hexiso.response.active.isolator_poles`).
    """

    problem: RequirementProblem
    budget: BudgetLOS
    attitude: AttitudeControl | None = None
    loop: ActiveStrut | None = None

    def __post_init__(self) -> None:
        if self.problem.active and self.loop is None:
            raise InputError("control", None, "a [control] loop for a hybrid design")

    def isolator(self, values: dict[str, float]) -> Isolator:
        """The isolator of a full set of ``values``."""
        from hexiso.core.geometry import Hexapod
        from hexiso.core.struts import SpringDamper
        from hexiso.isolator.model import Isolator
        from hexiso.uncertainty.budget_los import CONFIGURATION

        hexapod = Hexapod.symmetric(
            values["payload_radius"],
            values["base_radius"],
            values["payload_pair_angle_deg"],
            values["base_pair_angle_deg"],
            values["height"],
        )
        k, c = values["stiffness"], values["damping"]
        if "k_b" in values:  # D-struts: K_A, K_B, C_A
            from hexiso.core.struts import DStrut

            struts = DStrut(np.full(6, k), np.full(6, values["k_b"]), np.full(6, c))
            return Isolator(hexapod, struts, CONFIGURATION)
        if self.loop is not None and "gain" in values:
            from dataclasses import replace

            active = self.loop.scaled_to(k, c)
            active = replace(active, gain=values["gain"], corner_hz=values["corner_hz"])
            return Isolator(hexapod, active, CONFIGURATION)
        return Isolator(hexapod, SpringDamper(np.full(6, k), np.full(6, c)), CONFIGURATION)

    def budget_of(self, values: dict[str, float], *, kernel: bool = True) -> JitterBudget:
        """The full budget of a design (``kernel=False``: without the kept kernel, the
        general path every command takes)."""
        b = self.budget
        analysis = b.analysis(self.isolator(values))
        return b.run(analysis, b.inputs, kernel=b.kernel if kernel else None)

    def evaluate(self, x: Array) -> Evaluation:
        """The design at ``x`` (d,): its worst case and its constraints."""
        return self.evaluate_values(self.problem.values(np.asarray(x, float)))

    def evaluate_values(self, values: dict[str, float]) -> Evaluation:
        """The design of a full set of ``values`` (a reference design may lie outside
        the problem's bounds and fixed values): its worst case and its constraints."""
        from hexiso.uncertainty.budget_los import CONFIGURATION

        p = self.problem
        x = p.point(values)
        try:
            isolator = self.isolator(values)
        except InputError as exc:
            return Evaluation(x, values, _UNBUILT, error=str(exc))
        b = self.budget
        analysis = b.analysis(isolator)
        budget = b.run(analysis, b.inputs, kernel=b.kernel)
        lowest, zeta = _lowest_mode(analysis, values)
        out: dict[str, tuple[float, float, float]] = {}
        if p.min_isolator_hz is not None:
            out["min_isolator_hz"] = (lowest, p.min_isolator_hz, lowest / p.min_isolator_hz - 1)
        if p.max_stroke_m is not None or p.max_load_case_stroke_m is not None:
            out.update(self._stroke(analysis, budget))
        if p.max_actuator_force_n is not None and "gain" in values:
            v = self._actuator_force(analysis, budget)
            out["max_actuator_force_n"] = (
                v,
                p.max_actuator_force_n,
                1 - v / p.max_actuator_force_n,
            )
        if p.strut_length_m is not None:
            out["strut_length_m"] = _length(isolator, p.strut_length_m)
        if p.attitude_margins:
            out["attitude_margins"] = self._margins(analysis.models[CONFIGURATION])
        if p.min_damping_ratio is not None:
            out["min_damping_ratio"] = (zeta, p.min_damping_ratio, zeta / p.min_damping_ratio - 1)
        if p.max_decoupling_m is not None:
            v = self.decoupling_m(values)
            out["max_decoupling_m"] = (v, p.max_decoupling_m, 1 - v / p.max_decoupling_m)
        out = {k: out[k] for k in p.constraint_names if k in out}  # the problem's order
        return Evaluation(x, values, budget.worst_arcsec(CONFIGURATION), out, lowest)

    def decoupling_m(self, values: dict[str, float]) -> float:
        """``|h - h*|``, m: the telescope's centre-of-mass height above the payload joint
        plane from the compliance centre's (closed form, note Eq. 3 corrected)."""
        from hexiso.core.closed_form import compliance_center_height
        from hexiso.core.design_variables import SymmetricDesign
        from hexiso.core.frames import mass_properties_from_matrix

        _, com, _ = mass_properties_from_matrix(self.budget.rigid_mass)
        d = SymmetricDesign(
            values["payload_radius"], values["base_radius"],
            np.radians(values["payload_pair_angle_deg"]),
            np.radians(values["base_pair_angle_deg"]), height=values["height"],
        )  # fmt: skip
        return abs(float(com[2]) - float(compliance_center_height(d)))

    def _stroke(self, analysis: Any, budget: JitterBudget) -> dict[str, tuple[float, float, float]]:
        from hexiso.optics.budget_stroke import budget_stroke
        from hexiso.uncertainty.budget_los import CONFIGURATION

        p, inputs = self.problem, self.budget.inputs
        s = budget_stroke(
            analysis, inputs.sources, inputs.bus, budget.frequencies_hz,
            speed_points=inputs.settings.speed_points,
        )[CONFIGURATION]  # fmt: skip
        out = {}
        if p.max_stroke_m is not None:
            v = float(np.max(s.worst_tonal_m))
            out["max_stroke_m"] = (v, p.max_stroke_m, 1 - v / p.max_stroke_m)
        if p.max_load_case_stroke_m is not None:
            v = max(s.load_cases_m.values())
            out["max_load_case_stroke_m"] = (
                v,
                p.max_load_case_stroke_m,
                1 - v / p.max_load_case_stroke_m,
            )
        return out

    def _actuator_force(self, analysis: Any, budget: JitterBudget) -> float:
        """The largest strut's actuator force under the sources (tonal worst case), N."""
        from hexiso.optics.budget_stroke import actuator_demand
        from hexiso.uncertainty.budget_los import CONFIGURATION

        inputs = self.budget.inputs
        d = actuator_demand(
            analysis, inputs.sources, inputs.bus, budget.frequencies_hz,
            speed_points=inputs.settings.speed_points,
        )[CONFIGURATION]  # fmt: skip
        return float(np.max(d["actuator_force"].worst_tonal_m))

    def _margins(self, model: Any) -> tuple[float, float, float]:
        """(value, 1, value - 1): the smallest ratio of the loop's phase and gain margins
        to the stated ones over the axes (0 when unstable; at most 1e3)."""
        from hexiso.attitude.loop import analyse_loop
        from hexiso.response.attitude import AttitudeControl
        from hexiso.response.bus import RigidBus

        bus = self.budget.inputs.bus
        if not isinstance(bus, RigidBus):
            raise InputError("design.constraints.attitude_margins", True, "a rigid [bus]")
        control = self.attitude or AttitudeControl()
        loop = analyse_loop(model, bus, control)
        if not loop.stable:
            return 0.0, 1.0, -1.0
        pm, gm = loop.smallest_margins()
        ratios = [1e3]
        if pm is not None:
            ratios.append(abs(pm) / control.phase_margin_deg)
        if gm is not None:
            ratios.append(gm / control.gain_margin_db)
        r = min(ratios)
        return r, 1.0, r - 1.0

    def rescore(self, e: Evaluation) -> Evaluation:
        """``e`` (evaluated for another lowest-mode bound) with this problem's
        ``min_isolator_hz`` margin; the budget and the other constraints as they were."""
        from dataclasses import replace

        limit = self.problem.min_isolator_hz
        out = {k: v for k, v in e.constraints.items() if k != "min_isolator_hz"}
        if limit is not None and not e.error:
            f = e.lowest_isolator_hz
            out = {"min_isolator_hz": (f, limit, f / limit - 1), **out}
        return replace(e, constraints=out)

    def evaluate_many(self, X: Sequence[Array]) -> list[Evaluation]:
        """:meth:`evaluate` of each point (a chunk of the global stage)."""
        return [self.evaluate(x) for x in X]


def _lowest_mode(analysis: Any, values: dict[str, float]) -> tuple[float, float]:
    """(lowest isolator mode in Hz, its damping ratio): the spring-damper design's
    undamped mode and ``c omega_1 / (2 k)``; a hybrid's (``gain`` in ``values``) or a
    D-strut design's (``k_b``) isolator poles (closed loop; with the dampers' states),
    the smallest ``|s| / 2 pi`` and the smallest ``-Re s / |s|`` (a mode damped past
    critical counts 1)."""
    from hexiso.uncertainty.budget_los import CONFIGURATION

    if "gain" not in values and "k_b" not in values:
        f = float(analysis.isolator_modes_hz(CONFIGURATION)[0])
        return f, values["damping"] * 2 * np.pi * f / (2 * values["stiffness"])
    from hexiso.response.active import damping_ratios, isolator_poles

    poles = isolator_poles(analysis.models[CONFIGURATION], strict=False)
    if poles.size == 0:
        return float("nan"), 1.0
    return float(np.min(np.abs(poles)) / (2 * np.pi)), float(np.min(damping_ratios(poles)))


def _length(isolator: Isolator, bounds: tuple[float, float]) -> tuple[float, float, float]:
    """(length, limit, margin) of the strut length farthest from its bounds' inside."""
    lengths = np.asarray(isolator.hexapod.strut_lengths(), float)
    lo, hi = bounds
    g_lo = float(np.min(lengths)) / lo - 1 if lo > 0 else np.inf
    g_hi = 1 - float(np.max(lengths)) / hi
    if g_lo < g_hi:
        return float(np.min(lengths)), lo, g_lo
    return float(np.max(lengths)), hi, g_hi


def unit(name: str) -> str:
    """A variable's or a constraint's unit."""
    from hexiso.requirement.problem import ACTIVE_UNITS, DSTRUT_UNITS

    units = {**REQUIREMENT_UNITS, **ACTIVE_UNITS, **DSTRUT_UNITS}
    return units.get(name) or CONSTRAINT_UNITS[name]
