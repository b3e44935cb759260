"""The design searches through the model cache.

:func:`cached_search` runs :func:`hexiso.design.solver.search`, or reads its outcome from
the model cache (:mod:`hexiso.infra.cache`) when it ran for the same problem and effort;
:func:`cached_optimize` finishes the result from it. The key holds every field of the
problem (payload, bounds, constraints, objective, samples and seed), the search effort
and the versions of hexiso, numpy and scipy.
"""

from __future__ import annotations

from hexiso.design.problem import DesignProblem
from hexiso.design.result import DesignResult
from hexiso.design.solver import SearchOutcome
from hexiso.infra.cache import ModelCache, jsonable, library_versions

__all__ = ["cached_optimize", "cached_search", "search_key"]


def search_key(problem: DesignProblem, refine_starts: int, set_starts: int) -> dict[str, object]:
    """The cache key of a design search (JSON-ready)."""
    return {
        "problem": jsonable(problem),
        "refine_starts": int(refine_starts),
        "set_starts": int(set_starts),
        "versions": library_versions("numpy", "scipy"),
    }


def cached_search(
    problem: DesignProblem, cache: ModelCache, *, refine_starts: int = 6, set_starts: int = 12
) -> SearchOutcome:
    """:func:`hexiso.design.solver.search`, read from the cache when it holds it (and
    stored there when it ran; a process that asks while another runs it waits for it).

    Parameters
    ----------
    problem : DesignProblem
    cache : ModelCache
    refine_starts, set_starts : int
        The search effort (see :func:`hexiso.design.optimize`).

    Returns
    -------
    SearchOutcome
    """
    from hexiso.design.solver import search

    return cache.get_or_build(
        "search",
        search_key(problem, refine_starts, set_starts),
        lambda: search(problem, refine_starts=refine_starts, set_starts=set_starts),
        SearchOutcome.to_arrays,
        SearchOutcome.from_arrays,
    ).value


def cached_optimize(
    problem: DesignProblem, cache: ModelCache, *, refine_starts: int = 6, set_starts: int = 12
) -> DesignResult:
    """:func:`hexiso.design.optimize`, its search read from the cache when it holds it.

    The search (:func:`cached_search`, the costly part) is cached; the result is then
    re-evaluated at the optimum (:func:`hexiso.design.solver.finish`), so a cached and a
    computed result are equal field for field (``seconds`` is the search's own, when it
    ran).

    Parameters
    ----------
    problem : DesignProblem
    cache : ModelCache
    refine_starts, set_starts : int
        The search effort (see :func:`hexiso.design.optimize`).

    Returns
    -------
    DesignResult
    """
    from hexiso.design.solver import finish

    outcome = cached_search(problem, cache, refine_starts=refine_starts, set_starts=set_starts)
    return finish(problem, outcome)
