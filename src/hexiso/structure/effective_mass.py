"""The fixed-interface modes of a reduced model and their modal effective masses.

With the interface clamped (``q_b = 0``) the model's other coordinates vibrate in the
modes ``Phi`` of ``(K_qq, M_qq)``, mass-normalised. A rigid-body motion of the interface,
``x = R u`` with ``R = [E6; Psi]``, ``Psi = -K_qq^-1 K_qb`` (the static motion of the
free structure), excites mode j through its participation factors
``Gamma_j = Phi_j^T M_q: R`` (6,), ``M_q:`` the rows of M of the other coordinates; its
effective mass in direction i is ``Gamma_ji^2``: kg for x, y, z and kg m^2 for rx, ry,
rz, rotations about the interface point. This is Nastran's MEFFMASS of a base-driven
model (the b-set as the base). Summed over every mode of a complete set they give
``diag(M_q:R^T M_qq^-1 M_q:R)``: the rigid-body mass matrix's diagonal less the part
that moves with the interface itself (for a Craig-Bampton model with mass-normalised
modes, ``M_qb`` squared, :meth:`hexiso.structure.superelement.Superelement.effective_masses`);
each is given as a percentage of the rigid-body mass matrix's diagonal ``R^T M R``,
with the cumulative percentage over the modes in ascending frequency.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from hexiso.structure.reduced import ReducedModel

__all__ = ["DIRECTIONS", "FixedInterfaceModes", "fixed_interface_modes"]

Array = NDArray[np.float64]

#: The directions of the effective masses, rotations about the interface point.
DIRECTIONS = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True)
class FixedInterfaceModes:
    """The fixed-interface modes of a model and their effective masses.

    Attributes
    ----------
    frequencies_hz : (n_modes,) ndarray
        Ascending, Hz.
    effective_mass : (n_modes, 6) ndarray
        kg (x, y, z) and kg m^2 (rx, ry, rz about the interface point).
    rigid_body_mass : (6,) ndarray
        The diagonal of the rigid-body mass matrix about the interface point, kg, kg m^2.
    """

    frequencies_hz: Array
    effective_mass: Array
    rigid_body_mass: Array

    @property
    def percent(self) -> Array:
        """(n_modes, 6): each effective mass in % of the rigid-body mass."""
        return np.asarray(100.0 * self.effective_mass / self.rigid_body_mass[None, :])

    @property
    def cumulative_percent(self) -> Array:
        """(n_modes, 6): the modes up to each one, in % of the rigid-body mass."""
        return np.cumsum(self.percent, axis=0)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready, with the units."""
        return {
            "directions": list(DIRECTIONS),
            "frequencies_hz": self.frequencies_hz.tolist(),
            "effective_mass": self.effective_mass.tolist(),
            "effective_mass_units": "kg (x, y, z), kg m^2 about the interface point (rx, ry, rz)",
            "rigid_body_mass": self.rigid_body_mass.tolist(),
            "percent_of_rigid_body_mass": self.percent.tolist(),
            "cumulative_percent": self.cumulative_percent.tolist(),
        }


def fixed_interface_modes(model: ReducedModel) -> FixedInterfaceModes | None:
    """The fixed-interface modes of a model and their effective masses (module docstring).

    Parameters
    ----------
    model : ReducedModel
        On its own coordinates (interface at its point), SI.

    Returns
    -------
    FixedInterfaceModes or None
        None when the coordinates besides the interface have a mechanism (``K_qq`` not
        positive definite) or the mass matrix is not positive definite.
    """
    R = model.rigid_body_modes()
    if R is None:
        return None
    K = 0.5 * (model.stiffness + model.stiffness.T)
    M = 0.5 * (model.mass + model.mass.T)
    rigid = np.diag(R.T @ M @ R).copy()
    if model.size == 6:
        return FixedInterfaceModes(np.zeros(0), np.zeros((0, 6)), rigid)
    try:
        lam, Phi = sla.eigh(K[6:, 6:], M[6:, 6:])
    except np.linalg.LinAlgError:
        return None
    gamma = Phi.T @ (M[6:, :] @ R)
    f = np.sqrt(np.clip(lam, 0.0, None)) / (2 * math.pi)
    return FixedInterfaceModes(f, np.asarray(gamma**2), rigid)
