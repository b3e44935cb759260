"""The isolator hexiso adopts for a payload: the note-di optimum (note section IV).

The note designs for dynamic isotropy with the payload decoupled (h = h*, docs/theory.md,
section 4); hexiso adopts the global optimum of that problem (``note-di``, started at
note Table 1) for the payload the isolator carries, made designable first
(:func:`designable_payload`: its mass properties on a grid of 10 significant digits, and
its axisymmetric part when it is not axisymmetric). The study and the commands that need
an isolator by default (``hexiso jitter``, ``hexiso budget``) use this one function.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from hexiso.core.payload import RigidPayload
    from hexiso.design.problem import DesignProblem
    from hexiso.design.result import DesignResult
    from hexiso.infra.cache import ModelCache
    from hexiso.isolator.model import Design

__all__ = [
    "ADOPTED_PROBLEM",
    "QUICK_SEARCH",
    "adopted_design",
    "design_of",
    "designable_payload",
    "note_problem",
]

#: The problem whose optimum the note adopts.
ADOPTED_PROBLEM = "note-di"

#: The search effort of ``--quick`` (:func:`hexiso.design.optimize`): two local
#: refinements instead of six, four polished members of the optimal set instead of 12.
QUICK_SEARCH: dict[str, int] = {"refine_starts": 2, "set_starts": 4}


def designable_payload(payload: RigidPayload) -> RigidPayload:
    """The payload the note's problems are solved for: its mass properties on a grid of
    10 significant digits (so that the design does not follow round-off in the model:
    the problems have flat directions, docs/optimization.md), made axisymmetric when they
    are not (the only payload those problems can decouple; docs/theory.md, section 4)."""
    q = payload.quantized(10)
    return q if q.is_axisymmetric() else q.axisymmetric_part()


def note_problem(name: str, payload: RigidPayload) -> DesignProblem:
    """The note's problem ``name`` (a preset) for ``payload``, started at note Table 1."""
    from hexiso.design import NOTE_TABLE1, preset

    return preset(name, payload, {**NOTE_TABLE1[name], "payload_offset": 0.0})


def design_of(result: DesignResult) -> Design:
    """A design result as a :class:`~hexiso.isolator.model.Design` (undamped struts)."""
    import numpy as np

    from hexiso.core.struts import SpringDamper
    from hexiso.isolator.model import Design

    return Design(result.hexapod, result.payload, SpringDamper(np.full(6, result.stiffness)))


def adopted_design(
    payload: RigidPayload, cache: ModelCache | None = None, *, quick: bool = False
) -> tuple[Design, DesignResult]:
    """The isolator hexiso adopts for ``payload``: the ``note-di`` optimum for its
    designable part (undamped spring-damper struts, as the note's).

    Parameters
    ----------
    payload : RigidPayload
        The payload the isolator carries (a telescope model's mass properties).
    cache : ModelCache, optional
        Where the search is kept (:func:`hexiso.design.cached.cached_search`).
    quick : bool
        The smaller search effort of a quick study (:data:`QUICK_SEARCH`).

    Returns
    -------
    (Design, DesignResult)
        The design, and the optimisation result it is.
    """
    from hexiso.design.cached import cached_optimize
    from hexiso.infra.cache import ModelCache

    problem = note_problem(ADOPTED_PROBLEM, designable_payload(payload))
    effort = QUICK_SEARCH if quick else {}
    result = cached_optimize(problem, cache or ModelCache.disabled(), **effort)
    return design_of(result), result
