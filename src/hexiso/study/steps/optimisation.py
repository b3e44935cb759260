"""Step ``optimisation``: the note's problems ``note-ldi`` and ``note-di``, their maps.

The two problems are solved for the study's payload (the reference payload of note
Table 5 by default: the comparison with note Tables 1 and 2). The adopted design is the
``note-di`` optimum for the payload the isolator actually carries: the telescope model's
mass properties when the ``telescope`` step ran (else the study's payload), so that it
is decoupled (h = h*, docs/theory.md, section 4) for that payload.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from hexiso.services.design import (
    ADOPTED_PROBLEM,
    QUICK_SEARCH,
    design_of,
    designable_payload,
    note_problem,
)
from hexiso.study.step import Skipped, StepContext
from hexiso.study.steps.cubic import CubicResult
from hexiso.study.steps.telescope import ImportedTelescopeResult, TelescopeResult

if TYPE_CHECKING:
    from hexiso.core.payload import RigidPayload
    from hexiso.design.maps import DesignMap
    from hexiso.design.problem import DesignProblem
    from hexiso.design.result import DesignResult
    from hexiso.isolator.analysis import ModesReport
    from hexiso.isolator.model import Design
    from hexiso.study.inputs import StudyInputs, StudySettings
    from hexiso.telescope.model import MassProperties

__all__ = [
    "DesignMapResult",
    "MountedMass",
    "OptimisationResult",
    "mounted_payload",
    "optimisation_step",
    "optimisation_warm",
]


@dataclass(frozen=True, eq=False)
class DesignMapResult:
    """A design map of a problem: kappa over two of its reduced variables.

    Attributes
    ----------
    map : DesignMap
    problem : DesignProblem
        The problem it maps.
    """

    map: DesignMap
    problem: DesignProblem


@dataclass(frozen=True, eq=False)
class OptimisationResult:
    """The optima of the note's problems and the note's own Table 1 designs.

    Attributes
    ----------
    payload : RigidPayload
        The payload of the study (the comparison with note Tables 1 and 2).
    optima : dict of str to DesignResult
        The global optimum of each problem (``note-ldi``, ``note-di``) for ``payload``.
    note_designs : dict of str to ModesReport
        The modes of the note's Table 1 design of each problem, with this payload.
    maps : dict of str to DesignMapResult
        The design map of each problem with two or more geometric variables.
    adopted_design : Design
        The adopted design (:attr:`adopted` as a design, undamped spring-damper struts).
    baseline_hz : (6,) ndarray or None, Hz
        The baseline's frequencies when the ``cubic`` step ran (for the spectra figure).
    mounted_payload : RigidPayload or None
        The telescope model's rigid-body properties (None when the ``telescope`` step
        did not run: the adopted design is then the one for ``payload``).
    mounted : DesignResult or None
        The ``note-di`` optimum for ``mounted_payload``.
    """

    payload: RigidPayload
    optima: dict[str, DesignResult]
    note_designs: dict[str, ModesReport]
    maps: dict[str, DesignMapResult]
    adopted_design: Design
    baseline_hz: NDArray[np.float64] | None
    mounted_payload: RigidPayload | None = None
    mounted: DesignResult | None = None

    @property
    def adopted(self) -> DesignResult:
        """The DesignResult of the adopted design: the ``note-di`` optimum for the
        mounted payload (for the study's payload without a telescope model)."""
        return self.optima[ADOPTED_PROBLEM] if self.mounted is None else self.mounted

    @property
    def adopted_payload(self) -> RigidPayload:
        """The payload the adopted design is optimised for (RigidPayload)."""
        return self.payload if self.mounted_payload is None else self.mounted_payload


@dataclass(frozen=True, eq=False)
class MountedMass:
    """All that the optimisation step reads of the telescope step's result: its mass
    properties (to compute the step ahead of the study,
    :func:`hexiso.study.steps.results_ahead`).

    Attributes
    ----------
    mass_properties : MassProperties
    """

    mass_properties: MassProperties


def mounted_payload(
    telescope: TelescopeResult | ImportedTelescopeResult | MountedMass | Skipped | None,
) -> RigidPayload | None:
    """The telescope model's rigid-body properties as a RigidPayload (None without it).

    A model that is not axisymmetric (an imported one, or round-off in its CoM) gives its
    axisymmetric part (:meth:`~hexiso.core.payload.RigidPayload.axisymmetric_part`): the
    symmetric hexapod's decoupling needs it (docs/theory.md, section 4).
    """
    if telescope is None or isinstance(telescope, Skipped):
        return None
    return _mounted_from(telescope.mass_properties)


def _mounted_from(mass_properties: MassProperties | None) -> RigidPayload | None:
    """:func:`mounted_payload` from the telescope step's mass properties."""
    return None if mass_properties is None else designable_payload(mass_properties.as_payload())


def _note_table1_report(name: str, payload: RigidPayload) -> ModesReport:
    """The modes of the note's Table 1 design of problem ``name`` with ``payload``."""
    from hexiso.core.geometry import Hexapod
    from hexiso.design import NOTE_TABLE1
    from hexiso.isolator.analysis import modes_report
    from hexiso.isolator.system import IsolationSystem

    t1 = NOTE_TABLE1[name]
    hexapod = Hexapod.symmetric(
        t1["payload_radius"],
        t1["base_radius"],
        t1["payload_pair_angle_deg"],
        t1["base_pair_angle_deg"],
        t1["height"],
    )
    return modes_report(IsolationSystem(hexapod, payload, np.full(6, t1["stiffness"])))


def _effort(settings: StudySettings) -> dict[str, int]:
    """The search effort of the study's settings (:data:`QUICK_SEARCH` at ``--quick``)."""
    return QUICK_SEARCH if settings.quick else {}


def optimisation_warm(inputs: StudyInputs) -> None:
    """Fill the model cache with the step's design searches (the ``warm`` of
    :class:`~hexiso.study.step.Step`): those of the study's payload at once, the
    mounted payload's as soon as the ``telescope`` step has stored its model
    (:func:`~hexiso.study.steps.telescope.mass_properties_of`).

    Parameters
    ----------
    inputs : StudyInputs
    """
    from hexiso.design import PRESETS
    from hexiso.design.cached import cached_search
    from hexiso.study.steps.telescope import mass_properties_of

    payload = designable_payload(inputs.payload)
    effort = _effort(inputs.settings)
    for name in PRESETS:
        cached_search(note_problem(name, payload), inputs.model_cache, **effort)
    mounted_pl = _mounted_from(mass_properties_of(inputs))
    if mounted_pl is not None:
        problem = note_problem(ADOPTED_PROBLEM, mounted_pl)
        cached_search(problem, inputs.model_cache, **effort)


def optimisation_step(
    ctx: StepContext,
    cubic: CubicResult | None = None,
    telescope: TelescopeResult | ImportedTelescopeResult | MountedMass | Skipped | None = None,
) -> OptimisationResult:
    """Solve ``note-ldi`` and ``note-di`` for the study's payload and map them; solve
    ``note-di`` for the mounted telescope (the adopted design).

    Parameters
    ----------
    ctx : StepContext
    cubic : CubicResult, optional
        The baseline's modes, shown beside the optima (the ``cubic`` step, when it ran).
    telescope : TelescopeResult, optional
        The telescope model whose mass properties the adopted design is optimised for.
        Fallback without it: the adopted design is the ``note-di`` optimum for the
        study's payload.
    """
    from hexiso.design import PRESETS
    from hexiso.design.cached import cached_optimize
    from hexiso.design.maps import design_map

    payload = designable_payload(ctx.inputs.payload)
    effort = _effort(ctx.settings)
    cache = ctx.inputs.model_cache
    optima: dict[str, DesignResult] = {}
    note_reps: dict[str, ModesReport] = {}
    maps: dict[str, DesignMapResult] = {}
    for name in PRESETS:
        ctx.say(f"optimising {name} (global search and certificate)")
        problem = note_problem(name, payload)
        with ctx.timer(f"{name} search"):
            optima[name] = cached_optimize(problem, cache, **effort)
        note_reps[name] = _note_table1_report(name, payload)
        geo = [v for v in problem.plan().reduced if v != "stiffness"]
        if len(geo) >= 2:
            with ctx.timer(f"{name} map"):
                m = design_map(
                    problem, geo[0], geo[1], optima[name].design, ctx.settings.map_resolution
                )
            maps[name] = DesignMapResult(m, problem)
    mounted_pl = mounted_payload(telescope)
    mounted = None
    if mounted_pl is not None:
        ctx.say(f"optimising {ADOPTED_PROBLEM} for the telescope model's mass properties")
        with ctx.timer(f"{ADOPTED_PROBLEM} search, mounted payload"):
            mounted = cached_optimize(note_problem(ADOPTED_PROBLEM, mounted_pl), cache, **effort)
    return OptimisationResult(
        payload,
        optima,
        note_reps,
        maps,
        design_of(optima[ADOPTED_PROBLEM] if mounted is None else mounted),
        None if cubic is None else cubic.frequencies_hz,
        mounted_pl,
        mounted,
    )
