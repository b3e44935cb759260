"""Modal analysis of a rigid-payload isolation system, with its closed-form check."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core import closed_form as cf
from hexiso.core.modal import Modes
from hexiso.isolator.system import IsolationSystem

__all__ = [
    "ModesReport",
    "closed_form_applicable",
    "closed_form_frequencies",
    "coupling_ratios",
    "modes_report",
]

Array = NDArray[np.float64]


def closed_form_applicable(system: IsolationSystem) -> bool:
    """Whether the closed forms of the note hold: symmetric geometry, equal struts,
    CoM on the z axis and a diagonal inertia about the CoM."""
    p = system.payload
    return bool(
        system.hexapod.parameters is not None
        and np.all(system.stiffness == system.stiffness[0])
        and np.allclose(p.center_of_mass[:2], 0.0, atol=1e-15)
        and np.allclose(p.inertia, np.diag(np.diag(p.inertia)), rtol=0, atol=1e-15)
    )


def closed_form_frequencies(system: IsolationSystem) -> dict[str, Array]:
    """The six frequencies of note Eqs. 5-8 (corrected) for a system, Hz.

    See :func:`hexiso.core.closed_form.natural_frequencies`; valid when
    :func:`closed_form_applicable` holds (the first strut's stiffness is used).
    """
    design = cf.SymmetricDesign.of(system.hexapod, system.payload, system.stiffness[0])
    return cf.natural_frequencies(design)


@dataclass(frozen=True, eq=False)
class ModesReport:
    """Modes of a system with the matrices and checks the ``modes`` command prints.

    Attributes
    ----------
    system : IsolationSystem
    modes : Modes
        About O_P at the nominal pose.
    stiffness_matrix, mass_matrix : (6, 6) ndarray
        About O_P (SI).
    strut_lengths : (6,) ndarray
        m.
    compliance_center_height : float or None
        h*, m (None for a general geometry).
    com_height : float
        h, m.
    closed_form_hz : (6,) ndarray or None
        The sorted frequencies of note Eqs. 5-8 when they apply.
    kappa_bound : float or None
        (4 I_yy/I_zz)^(1/4) when the closed forms apply.
    """

    system: IsolationSystem
    modes: Modes
    stiffness_matrix: Array
    mass_matrix: Array
    strut_lengths: Array
    compliance_center_height: float | None
    com_height: float
    closed_form_hz: Array | None
    kappa_bound: float | None

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready results (SI, Hz): the compliance centre, the closed forms and kappa's
        bound left out where they do not apply (a general geometry)."""
        out: dict[str, Any] = self.modes.as_dict()
        out.update(
            {
                "kappa": self.modes.kappa,
                "stiffness_matrix": self.stiffness_matrix.tolist(),
                "mass_matrix": self.mass_matrix.tolist(),
                "strut_lengths": self.strut_lengths.tolist(),
            }
        )
        if self.compliance_center_height is not None:
            out["compliance_center_height"] = self.compliance_center_height
        out["center_of_mass_height"] = self.com_height
        if self.closed_form_hz is not None:
            out["closed_form_frequencies_hz"] = self.closed_form_hz.tolist()
        if self.kappa_bound is not None:
            out["kappa_bound"] = self.kappa_bound
        out.update(
            {
                "units": {
                    "frequencies": "Hz",
                    "mode_shapes": "m and rad per unit, DOF order x y z rx ry rz, about O_P",
                    "stiffness_matrix": "N/m, N/rad, N m/rad",
                    "mass_matrix": "kg, kg m, kg m^2",
                    "lengths": "m",
                },
            }
        )
        return out


def modes_report(system: IsolationSystem) -> ModesReport:
    """Modes of ``system`` about O_P, with the closed-form frequencies where they apply."""
    m = system.modes()
    K = system.stiffness_matrix()
    M = system.mass_matrix()
    closed: Array | None = None
    bound: float | None = None
    if closed_form_applicable(system):
        closed = cf.sorted_frequencies(closed_form_frequencies(system))
        ixx, iyy, izz = np.diag(system.payload.inertia)
        bound = float(cf.kappa_bound(min(ixx, iyy), izz))
    return ModesReport(
        system=system,
        modes=m,
        stiffness_matrix=K,
        mass_matrix=M,
        strut_lengths=system.hexapod.strut_lengths(),
        compliance_center_height=system.compliance_center_height,
        com_height=system.payload.com_height,
        closed_form_hz=closed,
        kappa_bound=bound,
    )


def coupling_ratios(shapes_eq15: ArrayLike) -> NDArray[np.float64]:
    """Per mode: |largest translation| / |largest rotation|, m/rad (0 if no rotation).

    Parameters
    ----------
    shapes_eq15 : (6, 6) array_like
        Mode matrix about O_P, columns scaled as note Eq. 15 (m and rad).

    Returns
    -------
    (6,) ndarray, m/rad
    """
    S = np.asarray(shapes_eq15, float)
    t = np.max(np.abs(S[:3]), axis=0)
    r = np.max(np.abs(S[3:]), axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(r > 1e-9, t / np.where(r > 1e-9, r, 1.0), 0.0)
    return np.asarray(np.where(t < 1e-9, 0.0, out))
