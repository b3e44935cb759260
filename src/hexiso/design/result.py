"""The result of a design optimisation: the optimum, its modes, constraints and certificate.

:class:`DesignResult` carries the optimum re-evaluated by the general model, the report
of every constraint (:func:`constraint_report`) and the certificate of the global search
(see :func:`hexiso.design.solver.optimize`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexiso.core import closed_form as cf
from hexiso.core.geometry import Hexapod
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import SpringDamper
from hexiso.design.optset import OptimalSet
from hexiso.design.problem import _PHI, _THETA, PARAMETERS, UNITS, DesignProblem
from hexiso.isolator.model import Design

__all__ = ["DesignResult", "constraint_report"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class DesignResult:
    """The optimum of a design problem, re-evaluated by the general model.

    Attributes
    ----------
    problem : DesignProblem
    design : dict of str to float
        Every parameter at the optimum (units of :data:`UNITS`).
    hexapod : Hexapod
    payload : RigidPayload
        The payload with the adapter (``payload_offset``) applied.
    stiffness : float
        N/m.
    kappa : float
        kappa over the objective subset, from the general model.
    kappa_search : float
        kappa from the model the solver used (closed form when it applies).
    kappa_all : float
        f_max / f_min over all six modes (general model).
    frequencies_hz : (6,) ndarray
        Hz, ascending, general model.
    dominant_dof : tuple of str
    shapes_eq15 : (6, 6) ndarray
        Note Eq. 15 mode matrix (columns = modes; m and rad).
    compliance_center_height, center_of_mass_height : float
        h* and h, m.
    kappa_bound : float
        Lower bound of kappa for symmetric designs with this payload.
    constraints : list of dict
        Each constraint with its residual and whether it holds.
    band_fits : bool or None
        Whether the band holds the spectrum (None without a band).
    flat_directions : tuple of str
        Directions along which kappa does not change: the optimum is not unique there.
    optimal_set : OptimalSet
        The set of designs that reach the optimum kappa: dimension, ranges, two members
        (:func:`hexiso.design.optset.optimal_set`).
    evaluations : int
        Objective evaluations of the search (sample + refinement).
    certificate_evaluations : int
    seconds : float
        Wall time of the search and certificate.
    certificate_kappa : float
        Best kappa of the independent dense sample.
    certificate_gap : float
        certificate_kappa - kappa_search: >= 0 means no sampled point beats the optimum.
    optimal_set_evaluations : int
        Objective evaluations of the optimal-set analysis (included in ``seconds``).
    notes : tuple of str
    """

    problem: DesignProblem
    design: dict[str, float]
    hexapod: Hexapod
    payload: RigidPayload
    stiffness: float
    kappa: float
    kappa_search: float
    kappa_all: float
    frequencies_hz: Array
    dominant_dof: tuple[str, ...]
    shapes_eq15: Array
    compliance_center_height: float
    center_of_mass_height: float
    kappa_bound: float
    constraints: list[dict[str, Any]]
    band_fits: bool | None
    flat_directions: tuple[str, ...]
    optimal_set: OptimalSet
    evaluations: int
    certificate_evaluations: int
    seconds: float
    certificate_kappa: float
    certificate_gap: float
    optimal_set_evaluations: int = 0
    notes: tuple[str, ...] = ()

    @property
    def feasible(self) -> bool:
        """Whether every constraint holds (band excluded: see ``band_fits``)."""
        return all(c["satisfied"] for c in self.constraints if c["kind"] != "band")

    def design_section(self) -> dict[str, float]:
        """The ``[hexapod]`` keys plus ``stiffness`` (and ``payload_offset`` if varied)."""
        out = {k: self.design[k] for k in PARAMETERS[:5]}
        out["stiffness"] = self.stiffness
        if "payload_offset" in self.problem.free:
            out["payload_offset"] = self.design["payload_offset"]
        return out

    def to_design_file(self) -> Design:
        """The optimum as a design file defines it: hexapod, payload and struts.

        Returns
        -------
        Design
            The optimum's hexapod, its payload (adapter ``payload_offset`` folded in) and
            six equal undamped spring-damper struts of stiffness :attr:`stiffness`, N/m
            (the note gives its designs undamped).
        """
        return Design(self.hexapod, self.payload, SpringDamper(np.full(6, self.stiffness)))

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready results (SI, Hz, deg in ``_deg`` keys)."""
        plan = self.problem.plan()
        return {
            "problem": self.problem.name,
            "design": self.design_section(),
            "fixed": self.problem.fixed_report(),
            "kappa": self.kappa,
            "kappa_all_modes": self.kappa_all,
            "objective_modes": list(self.problem.objective),
            "frequencies_hz": self.frequencies_hz.tolist(),
            "dominant_dof": list(self.dominant_dof),
            "mode_matrix_eq15": self.shapes_eq15.tolist(),
            "compliance_center_height": self.compliance_center_height,
            "center_of_mass_height": self.center_of_mass_height,
            "h_minus_h_star": self.center_of_mass_height - self.compliance_center_height,
            "kappa_bound": self.kappa_bound,
            "constraints": self.constraints,
            "band_fits": self.band_fits,
            "flat_directions": list(self.flat_directions),
            "optimal_set": self.optimal_set.as_dict(),
            "optimal_set_evaluations": self.optimal_set_evaluations,
            "eliminated": plan.derived,
            "search_variables": list(plan.reduced),
            "evaluations": self.evaluations,
            "certificate_evaluations": self.certificate_evaluations,
            "seconds": self.seconds,
            "certificate_kappa": self.certificate_kappa,
            "certificate_gap": self.certificate_gap,
            "notes": list(self.notes),
        }


def constraint_report(
    p: DesignProblem, design: dict[str, float], f: Array, hstar: float, h: float
) -> list[dict[str, Any]]:
    """Every constraint of a problem at a design, with its residual and whether it holds.

    Parameters
    ----------
    p : DesignProblem
    design : dict of str to float
        Every parameter (units of :data:`~hexiso.design.problem.UNITS`).
    f : (6,) ndarray
        The design's natural frequencies, ascending, Hz.
    hstar, h : float
        The compliance-centre and centre-of-mass heights, m.

    Returns
    -------
    list of dict
        ``name``, ``kind`` (bound, inequality, equality, band), ``residual`` (units of
        the constraint) and ``satisfied``, plus ``value`` for bounds and inequalities.
    """
    out: list[dict[str, Any]] = []

    def add(name: str, kind: str, residual: float, satisfied: bool, **extra: float) -> None:
        out.append(
            {"name": name, "kind": kind, "residual": residual, "satisfied": satisfied, **extra}
        )

    for b in p.bounds:
        x = design[b.name]
        res = max(b.lower - x, x - b.upper, 0.0)
        add(
            f"{b.lower:g} <= {b.name} <= {b.upper:g} {UNITS[b.name]}",
            "bound",
            res,
            res <= 1e-12 * max(1.0, abs(b.upper)),
            value=x,
        )
    sep = abs(design[_THETA] - design[_PHI])
    add(
        f"|theta - phi| >= {p.min_angle_difference_deg:g} deg (theta != phi)",
        "inequality",
        max(p.min_angle_difference_deg - sep, 0.0),
        sep >= p.min_angle_difference_deg,
        value=sep,
    )
    if p.angle_sum_deg is not None:
        r = design[_THETA] + design[_PHI] - p.angle_sum_deg
        add(f"theta + phi = {p.angle_sum_deg:g} deg", "equality", r, abs(r) <= 1e-9)
    if p.decouple:
        r = h - hstar
        add("h = h* (Eq. 3)", "equality", r, abs(r) <= 1e-9)
    if p.rotational_isotropy:
        r = design["height"] - _rotational_isotropy_height(p, design)
        add("H = H* (Eq. 10, corrected)", "equality", r, abs(r) <= 1e-9)
    if p.band is not None:
        r = max(p.band.f_lo - f[0], f[-1] - p.band.f_hi, 0.0)
        add(
            f"{p.band.f_lo:g} <= f <= {p.band.f_hi:g} Hz (band, rule {p.band.rule})",
            "band",
            float(r),
            bool(r <= 1e-9),
        )
    return out


def _rotational_isotropy_height(p: DesignProblem, design: dict[str, float]) -> float:
    """H* of a design (note Eq. 10, corrected), m."""
    _, iyy, izz = p.inertia_diag
    return float(
        cf.rotational_isotropy_height(
            cf.SymmetricDesign(
                design["payload_radius"],
                design["base_radius"],
                math.radians(design[_PHI]),
                math.radians(design[_THETA]),
                Iyy=iyy,
                Izz=izz,
            )
        )
    )
