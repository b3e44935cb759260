"""The isolator: one object for a hexapod and its strut models, with the damping rule.

Every analysis that mounts something on a hexapod (rigid-payload modes, the
transmissibility, the coupled line of sight) takes an :class:`Isolator`; the strut
model it carries is the one read from the design file, passed on unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from hexiso.core.checks import positive
from hexiso.core.geometry import Hexapod
from hexiso.core.numerical_range import check_design_range
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import SpringDamper, StrutModel, strut_values
from hexiso.errors import InputError
from hexiso.isolator.system import IsolationSystem, require_types

__all__ = ["Design", "Isolator", "modal_damping"]


def modal_damping(struts: StrutModel, omega_1: float, zeta: float) -> StrutModel:
    """The one damping rule: undamped spring-damper struts get ``c = 2 zeta k / omega_1``.

    The note gives its designs without damping. Struts that are spring-dampers with no
    viscous damping get ``c_i = 2 zeta k_i / omega_1``: C is then proportional to K and
    the lowest isolator mode (at ``omega_1``) has the damping ratio ``zeta``, mode j
    ``zeta omega_j / omega_1`` (docs/theory.md, section 3). Any other strut model, or a
    spring-damper that already has damping, is returned unchanged.

    Parameters
    ----------
    struts : StrutModel
        The six strut models.
    omega_1 : float
        The lowest natural frequency of the isolator with its payload, rad/s (> 0).
    zeta : float
        The damping ratio of that mode (>= 0).

    Returns
    -------
    StrutModel
    """
    zeta = positive("strut_damping_ratio", zeta, allow_zero=True)
    if zeta == 0 or not isinstance(struts, SpringDamper) or np.any(struts.viscous_damping):
        return struts
    if not (math.isfinite(omega_1) and omega_1 > 0):
        raise InputError("omega_1", omega_1, "a finite angular frequency > 0, rad/s")
    k = np.asarray(struts.static_stiffness, float)
    return SpringDamper(k, 2.0 * zeta * k / omega_1)


@dataclass(frozen=True)
class Isolator:
    """A hexapod isolator: geometry and the six strut models.

    Attributes
    ----------
    hexapod : Hexapod
        The geometry.
    struts : StrutModel
        The strut models (spring-damper, D-strut, hysteretic).
    label : str
        For reports.
    """

    hexapod: Hexapod
    struts: StrutModel
    label: str = ""

    @property
    def stiffness(self) -> np.ndarray:
        """(6,) ndarray, N/m: the static axial stiffness of each strut."""
        return np.asarray(self.struts.static_stiffness, float)

    def with_modal_damping(self, omega_1: float, zeta: float) -> Isolator:
        """This isolator with :func:`modal_damping` applied to its struts."""
        return Isolator(self.hexapod, modal_damping(self.struts, omega_1, zeta), self.label)

    @classmethod
    def spring_damper(
        cls, hexapod: Hexapod, stiffness: ArrayLike, damping: ArrayLike = 0.0, label: str = ""
    ) -> Isolator:
        """An isolator of spring-damper struts, k in N/m and c in N s/m (one or six)."""
        k = strut_values("stiffness", stiffness, allow_zero=False, unit="N/m")
        c = strut_values("damping", damping, allow_zero=True, unit="N s/m")
        return cls(hexapod, SpringDamper(k, c), label)


@dataclass(frozen=True, eq=False)
class Design:
    """What a design file defines: a hexapod, its struts and the rigid payload on it.

    Attributes
    ----------
    hexapod : Hexapod
        The geometry ([hexapod]).
    payload : RigidPayload
        The payload ([payload]).
    struts : StrutModel
        The strut models ([struts]), passed unchanged to every analysis.
    """

    hexapod: Hexapod
    payload: RigidPayload
    struts: StrutModel

    def __post_init__(self) -> None:
        require_types(self.hexapod, self.payload)
        if not isinstance(self.struts, StrutModel):
            raise InputError("struts", self.struts, "a hexiso strut model (e.g. SpringDamper)")
        check_design_range(self.hexapod, self.payload, self.stiffness)

    @property
    def stiffness(self) -> np.ndarray:
        """(6,) ndarray, N/m: the static axial stiffness z(0) of each strut."""
        return np.asarray(self.struts.static_stiffness, float)

    @property
    def damping(self) -> np.ndarray:
        """(6,) ndarray, N s/m: the viscous damping of each strut."""
        return np.asarray(self.struts.viscous_damping, float)

    def system(self) -> IsolationSystem:
        """The rigid-payload isolation system (static stiffness, viscous damping)."""
        return IsolationSystem(self.hexapod, self.payload, self.stiffness, self.damping)

    def isolator(self, damping_ratio: float = 0.0, label: str = "") -> Isolator:
        """The isolator of this design, with :func:`modal_damping` applied.

        Parameters
        ----------
        damping_ratio : float
            zeta of the lowest mode of this design's rigid payload, given to undamped
            spring-damper struts (the note's designs are given so); other struts are
            taken as they are.
        label : str
            For reports.
        """
        iso = Isolator(self.hexapod, self.struts, label)
        if damping_ratio == 0:
            return iso
        w1 = 2.0 * np.pi * float(self.system().modes().frequencies_hz[0])
        return iso.with_modal_damping(w1, damping_ratio)
