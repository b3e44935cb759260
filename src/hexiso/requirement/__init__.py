"""Design to the requirement: the isolator that minimises the jitter budget's worst case.

hexiso's other design search (:mod:`hexiso.design`) optimises the note's proxy, dynamic
isotropy, and places the modes in a band taken as given. This package optimises what is
required: the worst-case RMS line of sight of a budget (its sources through its bus on
the telescope), over the geometry and the struts, under constraints a design review
asks for (the lowest isolator mode against the attitude loop, the struts' stroke under
the sources and the note's load cases, the strut length) (docs/requirement.md).

Modules:

- :mod:`hexiso.requirement.problem`: :class:`RequirementProblem` (variables, fixed
  values, constraints) and its validation.
- :mod:`hexiso.requirement.evaluate`: :class:`Evaluator`, one design's budget and
  constraints (:class:`Evaluation`).
- :mod:`hexiso.requirement.search`: :func:`optimize_budget` (a Sobol sample spread over
  an executor, then COBYLA from the best), :class:`RequirementResult`, and
  :func:`pareto_front` (the worst case against the lowest isolator mode).
- :mod:`hexiso.requirement.robust`: :func:`~hexiso.requirement.robust.robust_budget`, a
  percentile of the worst case under the ``[uncertainty]`` tolerances, checked on samples
  the search did not use.
"""

from hexiso.requirement.evaluate import Evaluation, Evaluator
from hexiso.requirement.problem import (
    REQUIREMENT_UNITS,
    REQUIREMENT_VARIABLES,
    RequirementProblem,
)
from hexiso.requirement.search import (
    FrontPoint,
    RequirementResult,
    optimize_budget,
    pareto_front,
)

__all__ = [
    "REQUIREMENT_UNITS",
    "REQUIREMENT_VARIABLES",
    "Evaluation",
    "Evaluator",
    "FrontPoint",
    "RequirementProblem",
    "RequirementResult",
    "optimize_budget",
    "pareto_front",
]
