"""Frequency response, transmissibility, state space and random response of an isolator.

The model is a :class:`~hexiso.structure.coupled.CoupledModel`: a payload superelement
(the flexible telescope, or a rigid payload with no modes) on six struts over a moving
rigid base, or hard-mounted on it (docs/theory.md, sections 2-3).
This package solves it:

- :mod:`hexiso.response.grid`: frequency grids and the intervals of a mask on them;
- :mod:`hexiso.response.solve`: the one frequency solve (:func:`transmissibility`,
  :func:`force_transmissibility`);
- :mod:`hexiso.response.frf`: :class:`FrequencyResponse` with labelled inputs and
  outputs, its summaries and the peak finder;
- :mod:`hexiso.response.statespace`: the state-space form;
- :mod:`hexiso.response.random`: base-acceleration PSDs and the random response;
- :mod:`hexiso.response.model`: the rigid-payload model of a design.
"""

from __future__ import annotations

from hexiso.response.frf import (
    DEFAULT_ATTENUATION_HZ,
    AxisSummary,
    FrequencyResponse,
    ResponseSummary,
    local_peaks,
)
from hexiso.response.grid import frequency_grid, intervals
from hexiso.response.model import ResponseSettings, model_from_design, rigid_model
from hexiso.response.random import (
    MICROVIBRATION_FMIN_HZ,
    BasePSD,
    RandomResponse,
    default_base_psd,
    random_response,
)
from hexiso.response.solve import (
    RESONANCE_TOLERANCE,
    force_transmissibility,
    frequency_response,
    strut_elongation,
    transmissibility,
)
from hexiso.response.statespace import StateSpaceModel, state_space
from hexiso.structure.coupled import CoupledModel, base_jacobian, point_transform

__all__ = [
    "DEFAULT_ATTENUATION_HZ",
    "MICROVIBRATION_FMIN_HZ",
    "RESONANCE_TOLERANCE",
    "AxisSummary",
    "BasePSD",
    "CoupledModel",
    "FrequencyResponse",
    "RandomResponse",
    "ResponseSettings",
    "ResponseSummary",
    "StateSpaceModel",
    "base_jacobian",
    "default_base_psd",
    "force_transmissibility",
    "frequency_grid",
    "frequency_response",
    "intervals",
    "local_peaks",
    "model_from_design",
    "point_transform",
    "random_response",
    "rigid_model",
    "state_space",
    "strut_elongation",
    "transmissibility",
]
