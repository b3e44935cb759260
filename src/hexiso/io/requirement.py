"""``[design] objective = "budget"``: a design to the requirement (docs/requirement.md).

    [design]
    objective = "budget"         # minimise the budget's worst-case RMS line of sight
    samples = 64                 # the global stage's Sobol sample
    seed = 0
    max_evaluations = 150        # the local stage (COBYLA)
    isolator = "passive"         # "hybrid": the [control] loop on the struts; "d-strut"

    [design.variables]           # [lower, upper]; m, deg, N/m, N s/m
    base_radius = [0.15, 0.35]
    height = [0.06, 0.25]
    stiffness = [100.0, 3000.0]
    damping = [0.5, 30.0]

    [design.constraints]         # each optional
    min_isolator_hz = 1.0        # the lowest isolator mode, Hz (or min_isolator_factor)
    min_isolator_factor = 10.0   # times [attitude] bandwidth_hz
    max_stroke_m = 1e-6          # under the budget's sources (tonal worst, largest strut)
    max_load_case_stroke_m = 2e-3  # under the note's load cases
    strut_length_m = [0.08, 0.4]
    min_damping_ratio = 0.05     # c omega_1 / (2 k) at the lowest isolator mode
    max_decoupling_m = 1e-3      # |h - h*|: the note's h = h* within 1 mm
    attitude_margins = true      # the [attitude] loop keeps its stated margins
    max_actuator_force_n = 0.01  # a hybrid's actuator force under the sources, N

The variables not listed keep the file's design (``[hexapod]``, ``[struts]``), else the
adopted one (the note-di optimum for the telescope). Without a ``[design]`` section
(``hexiso optimize --objective budget``) the problem is :data:`DEFAULT_REQUIREMENT`: every
variable but the interface radius R_P (the telescope's), over bounds about the note's
designs, with the lowest isolator mode at least 10 times the attitude bandwidth (the
note's rule; 1 Hz with the default 0.1 Hz) and its damping ratio at least 0.05 (the
references' own).

``isolator = "hybrid"`` designs the struts with the file's ``[control]`` loop (its law
and actuator / parallel stiffness ratio) on the varied stiffness and damping; the loop's
``gain`` (rad/s for IFF, N s/m for DVF) and ``corner_hz`` (IFF) may then be variables,
else they keep ``[control]``'s (``gain = "optimal"``: the max-min damping gain of the
starting design). ``isolator = "d-strut"`` designs three-parameter struts: ``stiffness`` is
then K_A (static), ``damping`` C_A (series damper) and ``k_b`` (N/m) the series
stiffness K_B.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from hexiso.design.problem import Bound
from hexiso.errors import ConfigError, InputError
from hexiso.io.reader import SectionReader
from hexiso.requirement.problem import (
    ACTIVE_UNITS,
    ACTIVE_VARIABLES,
    DSTRUT_UNITS,
    DSTRUT_VARIABLES,
    REQUIREMENT_UNITS,
    REQUIREMENT_VARIABLES,
    RequirementProblem,
)

__all__ = [
    "DEFAULT_REQUIREMENT",
    "REQUIREMENT_KEYS",
    "RequirementSection",
    "default_requirement",
    "read_requirement",
]

#: The keys of ``[design]`` with the budget objective.
REQUIREMENT_KEYS = (
    "objective",
    "variables",
    "constraints",
    "samples",
    "seed",
    "max_evaluations",
    "isolator",
)
#: The ``[design]`` of a file without one (module docstring): m, deg, N/m, N s/m.
DEFAULT_REQUIREMENT: dict[str, Any] = {
    "objective": "budget",
    "samples": 32,
    "max_evaluations": 120,
    "variables": {
        "base_radius": [0.13, 0.36],
        "payload_pair_angle_deg": [5.0, 60.0],
        "base_pair_angle_deg": [60.0, 150.0],
        "height": [0.05, 0.25],
        "stiffness": [100.0, 5000.0],
        "damping": [0.5, 60.0],
    },
    "constraints": {"min_isolator_factor": 10.0, "min_damping_ratio": 0.05},
}
_CONSTRAINTS = (
    "min_isolator_hz",
    "min_isolator_factor",
    "max_stroke_m",
    "max_load_case_stroke_m",
    "strut_length_m",
    "min_damping_ratio",
    "max_decoupling_m",
    "attitude_margins",
    "max_actuator_force_n",
)


@dataclass(frozen=True)
class RequirementSection:
    """What ``[design]`` gives for the budget objective, before the fixed values are
    known (the file's design or the adopted one).

    Attributes
    ----------
    bounds : tuple of Bound
    constraints : dict of str to Any
        ``min_isolator_hz``, ``max_stroke_m``, ``max_load_case_stroke_m``,
        ``strut_length_m`` as given.
    min_isolator_factor : float or None
        The lowest isolator mode's bound as a multiple of ``[attitude] bandwidth_hz``.
    samples, seed, max_evaluations : int
    defaulted : bool
        Whether it is :data:`DEFAULT_REQUIREMENT` (no ``[design]`` in the file).
    hybrid : bool
        ``isolator = "hybrid"``: the struts carry the ``[control]`` loop.
    dstrut : bool
        ``isolator = "d-strut"``: three-parameter struts.
    """

    bounds: tuple[Bound, ...]
    constraints: dict[str, Any] = field(default_factory=dict)
    min_isolator_factor: float | None = None
    samples: int = 64
    seed: int = 0
    max_evaluations: int = 150
    defaulted: bool = False
    hybrid: bool = False
    dstrut: bool = False

    @property
    def kind(self) -> str:
        """The struts designed: ``"passive"``, ``"hybrid"`` or ``"d-strut"``."""
        return "hybrid" if self.hybrid else "d-strut" if self.dstrut else "passive"

    def problem(
        self,
        fixed: Mapping[str, float],
        attitude_bandwidth_hz: float | None = None,
        name: str = "design",
    ) -> RequirementProblem:
        """The problem with the values of the variables not varied (``fixed``) and the
        attitude bandwidth (Hz; needed by ``min_isolator_factor``)."""
        c = dict(self.constraints)
        if self.min_isolator_factor is not None:
            if attitude_bandwidth_hz is None:
                raise ConfigError(
                    "design.constraints.min_isolator_factor", self.min_isolator_factor,
                    "an [attitude] section (its bandwidth_hz), or min_isolator_hz",
                )  # fmt: skip
            c["min_isolator_hz"] = self.min_isolator_factor * attitude_bandwidth_hz
        try:
            return RequirementProblem(
                self.bounds, fixed, samples=self.samples, seed=self.seed,
                max_evaluations=self.max_evaluations, name=name, active=self.hybrid,
                dstrut=self.dstrut, **c,
            )  # fmt: skip
        except InputError as exc:
            raise ConfigError(exc.field, exc.value, exc.accepted) from None


def default_requirement() -> RequirementSection:
    """:data:`DEFAULT_REQUIREMENT` read."""
    import copy
    from dataclasses import replace

    spec = read_requirement(SectionReader("design", copy.deepcopy(DEFAULT_REQUIREMENT)))
    return replace(spec, defaulted=True)


def read_requirement(section: SectionReader) -> RequirementSection:
    """``[design]`` with ``objective = "budget"`` (module docstring).

    Raises
    ------
    ConfigError
        Naming the key (``design.variables.height``, ``design.constraints.max_stroke_m``),
        the value and what is accepted.
    """
    r = SectionReader(section.name, section.table, REQUIREMENT_KEYS)
    r.string("objective", choices=("budget",))
    kind = r.string("isolator", "passive", choices=("passive", "hybrid", "d-strut"))
    hybrid, dstrut = kind == "hybrid", kind == "d-strut"
    bounds = _variables(r.table_of("variables"))
    c: dict[str, Any] = {}
    factor = None
    if r.has("constraints"):
        cr = r.table_of("constraints", known=_CONSTRAINTS)
        if cr.has("min_isolator_hz") and cr.has("min_isolator_factor"):
            raise ConfigError(
                cr.field("min_isolator_factor"), cr.table["min_isolator_factor"],
                "either min_isolator_hz or min_isolator_factor, not both",
            )  # fmt: skip
        if cr.has("min_isolator_hz"):
            c["min_isolator_hz"] = cr.number("min_isolator_hz", minimum=0.0, maximum=1e4, unit="Hz")
        if cr.has("min_isolator_factor"):
            factor = cr.number("min_isolator_factor", minimum=0.0, maximum=1e4)
        for key in ("max_stroke_m", "max_load_case_stroke_m"):
            if cr.has(key):
                c[key] = cr.number(key, minimum=0.0, maximum=10.0, unit="m")
        if cr.has("attitude_margins"):
            c["attitude_margins"] = cr.boolean("attitude_margins")
        if cr.has("min_damping_ratio"):
            c["min_damping_ratio"] = cr.number("min_damping_ratio", minimum=0.0, maximum=10.0)
        if cr.has("max_actuator_force_n"):
            c["max_actuator_force_n"] = cr.number(
                "max_actuator_force_n", minimum=0.0, maximum=1e6, unit="N"
            )
        if cr.has("max_decoupling_m"):
            c["max_decoupling_m"] = cr.number(
                "max_decoupling_m", minimum=0.0, maximum=10.0, unit="m"
            )
        if cr.has("strut_length_m"):
            c["strut_length_m"] = _pair(cr, "strut_length_m")
        cr.finish()
    samples = r.integer("samples", 64, minimum=4, maximum=2**14,
                        why="at most 16384: one budget per design")  # fmt: skip
    seed = r.integer("seed", 0, minimum=0, maximum=2**63 - 1)
    evals = r.integer("max_evaluations", 150, minimum=1, maximum=100_000)
    r.finish()
    try:
        # validated now, with placeholder values for the fixed ones
        RequirementProblem(bounds, _placeholders(bounds), active=hybrid, dstrut=dstrut, **c)
    except InputError as exc:
        raise ConfigError(exc.field, exc.value, exc.accepted) from None
    return RequirementSection(bounds, c, factor, samples, seed, evals, hybrid=hybrid, dstrut=dstrut)


def _variables(r: SectionReader) -> tuple[Bound, ...]:
    bounds = []
    for key in list(r.table):
        if key not in {**REQUIREMENT_UNITS, **ACTIVE_UNITS, **DSTRUT_UNITS}:
            raise ConfigError(
                r.field(key), r.raw(key),
                "a variable of the budget objective: "
                + ", ".join(REQUIREMENT_VARIABLES + ACTIVE_VARIABLES + DSTRUT_VARIABLES),
            )  # fmt: skip
        lo, hi = _pair(r, key)
        bounds.append(Bound(key, lo, hi))
    r.finish()
    if not bounds:
        raise ConfigError("design.variables", {}, "at least one variable with its bounds")
    return tuple(bounds)


def _pair(r: SectionReader, key: str) -> tuple[float, float]:
    raw = r.raw(key)
    unit = {**REQUIREMENT_UNITS, **ACTIVE_UNITS, **DSTRUT_UNITS}.get(key, "m")
    ok = isinstance(raw, list) and len(raw) == 2
    if not ok or any(isinstance(x, bool) or not isinstance(x, int | float) for x in raw):
        raise ConfigError(r.field(key), raw, f"[lower, upper], two numbers in {unit}")
    return float(raw[0]), float(raw[1])


def _placeholders(bounds: tuple[Bound, ...]) -> dict[str, float]:
    """Valid values of the variables not varied (the validation of the bounds alone)."""
    values = {
        "payload_radius": 0.2, "base_radius": 0.2, "payload_pair_angle_deg": 30.0,
        "base_pair_angle_deg": 90.0, "height": 0.1, "stiffness": 1000.0, "damping": 1.0,
        "gain": 10.0, "corner_hz": 0.0, "k_b": 1000.0,
    }  # fmt: skip
    varied = {b.name for b in bounds}
    return {k: v for k, v in values.items() if k not in varied}
