"""Design optimisation: the dynamic-isotropy objective, design problems and a global solver.

The objective (note Eqs. 4 and 14; docs/theory.md, section 4) is the isotropy index
``kappa = f_max / f_min`` over all six modes or over a subset of them. With equal struts
it does not depend on the strut stiffness k, so a problem is solved in two steps: the
geometry minimises kappa, then k places the spectrum in the frequency band (note section
IV.C: 1 to 3 Hz).

Modules:

- :mod:`hexiso.design.problem`: :class:`Bound`, :class:`Band`, :class:`Plan`,
  :class:`DesignProblem` and its validation; :data:`PARAMETERS` and their units.
- :mod:`hexiso.design.objective`: kappa of many designs at once (closed form or general
  model), :func:`expand` (the exact elimination of the equalities), :func:`evaluate`.
- :mod:`hexiso.design.presets`: the note's problems (:func:`preset`, :data:`PRESETS`)
  and the band rule :func:`band_stiffness`.
- :mod:`hexiso.design.solver` and :mod:`hexiso.design.result`: :func:`optimize` and
  :class:`DesignResult` (certificate, constraint report, flat directions).
- :mod:`hexiso.design.optset`: :class:`OptimalSet`, :func:`optimal_set`: the set of
  designs reaching the optimum (dimension, ranges, two far-apart members).
- :mod:`hexiso.design.maps`, :mod:`hexiso.design.plots`: kappa maps of a design plane.

Reading a problem from a design file's ``[design]`` section is in
:mod:`hexiso.io.design`.

References
----------
.. [1] The seed note, section IV, Eqs. 3-14 and Tables 1-2.
"""

from __future__ import annotations

from hexiso.design.objective import (
    closed_form_kappa,
    evaluate,
    expand,
    numerical_kappa,
    numerical_omega2,
)
from hexiso.design.optset import OptimalSet, optimal_set
from hexiso.design.presets import (
    FILE_FIXED,
    NOTE_FIXED,
    PRESETS,
    band_stiffness,
    band_stiffnesses,
    design_preset,
    fixed_values,
    preset,
)
from hexiso.design.problem import (
    BAND_RULES,
    OBJECTIVE_GROUPS,
    PARAMETERS,
    UNITS,
    Band,
    Bound,
    DesignProblem,
    Plan,
)
from hexiso.design.result import DesignResult
from hexiso.design.solver import optimize
from hexiso.reference import NOTE_TABLE1, NOTE_TABLE2_HZ

__all__ = [
    "BAND_RULES",
    "FILE_FIXED",
    "NOTE_FIXED",
    "NOTE_TABLE1",
    "NOTE_TABLE2_HZ",
    "OBJECTIVE_GROUPS",
    "PARAMETERS",
    "PRESETS",
    "UNITS",
    "Band",
    "Bound",
    "DesignProblem",
    "DesignResult",
    "OptimalSet",
    "Plan",
    "band_stiffness",
    "band_stiffnesses",
    "closed_form_kappa",
    "design_preset",
    "evaluate",
    "expand",
    "fixed_values",
    "numerical_kappa",
    "numerical_omega2",
    "optimal_set",
    "optimize",
    "preset",
]
