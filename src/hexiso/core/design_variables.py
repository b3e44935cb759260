"""The design variables of the closed forms (:mod:`hexiso.core.closed_form`), batched.

A :class:`SymmetricDesign` holds the variables of symmetric hexapods with equal struts
carrying a rigid payload (docs/theory.md, sections 1 and 4) as float arrays that
broadcast together: one object stands for one design or for many.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError

if TYPE_CHECKING:
    from hexiso.core.geometry import Hexapod
    from hexiso.core.payload import RigidPayload

__all__ = ["SymmetricDesign"]

Array = NDArray[np.float64]


def _array(value: ArrayLike | None) -> Array | None:
    return None if value is None else np.asarray(value, float)


@dataclass(frozen=True, eq=False, init=False)
class SymmetricDesign:
    """The design variables of the closed forms, each an array broadcast over designs.

    A symmetric hexapod (docs/theory.md, section 1) with equal struts, carrying a rigid
    payload whose centre of mass is on the z axis and whose inertia about it is diagonal.
    The four geometric variables are always given; each function of
    :mod:`hexiso.core.closed_form` names the others it needs and raises an
    :class:`~hexiso.errors.InputError` for a missing one.

    Parameters
    ----------
    payload_radius, base_radius : array_like
        R_P, R_B, m.
    phi, theta : array_like
        The payload and base pair angles, rad.
    height : array_like, optional
        H, m.
    stiffness : array_like, optional
        k, the axial stiffness of every strut, N/m.
    mass : array_like, optional
        m, kg.
    Ixx, Iyy, Izz : array_like, optional
        Principal inertia about the centre of mass, kg m^2.
    com_height : array_like, optional
        h, the centre-of-mass height above the payload joint plane, m.

    Attributes
    ----------
    payload_radius, base_radius, phi, theta : ndarray
        As given, float arrays (not copied when already float arrays).
    height, stiffness, mass, Ixx, Iyy, Izz, com_height : ndarray or None
        As given, float arrays; None where not given.

    Notes
    -----
    All the given arrays broadcast together to the batch shape ``...`` of the results.

    Examples
    --------
    The note's cubic hexapod (R_P = R_B = 0.178 m, phi = 0, theta = 120 deg,
    H = 0.1259 m) with 710 N/m struts and the reference payload, and three heights:

    >>> import numpy as np
    >>> from hexiso.core import closed_form as cf
    >>> cubic = cf.SymmetricDesign(0.178, 0.178, 0.0, np.radians(120.0), height=0.1259,
    ...     stiffness=710.0, mass=14.233, Ixx=0.19728, Iyy=0.19728, Izz=0.20323,
    ...     com_height=0.03592)
    >>> np.round(cf.sorted_frequencies(cf.natural_frequencies(cubic)), 2)
    array([1.  , 1.  , 1.59, 2.34, 2.34, 2.9 ])
    >>> taller = cf.SymmetricDesign(0.178, 0.178, 0.0, np.radians(120.0),
    ...     height=[0.1, 0.1259, 0.2])
    >>> np.round(cf.compliance_center_height(taller), 5)  # h* = -H/2 when R_P = R_B
    array([-0.05   , -0.06295, -0.1    ])
    """

    payload_radius: Array
    base_radius: Array
    phi: Array
    theta: Array
    height: Array | None
    stiffness: Array | None
    mass: Array | None
    Ixx: Array | None
    Iyy: Array | None
    Izz: Array | None
    com_height: Array | None

    def __init__(
        self,
        payload_radius: ArrayLike,
        base_radius: ArrayLike,
        phi: ArrayLike,
        theta: ArrayLike,
        *,
        height: ArrayLike | None = None,
        stiffness: ArrayLike | None = None,
        mass: ArrayLike | None = None,
        Ixx: ArrayLike | None = None,
        Iyy: ArrayLike | None = None,
        Izz: ArrayLike | None = None,
        com_height: ArrayLike | None = None,
    ) -> None:
        # frozen: the fields are set in the instance dict at once (cheaper than one
        # object.__setattr__ each: the solver builds one of these per evaluation)
        vars(self).update(
            payload_radius=np.asarray(payload_radius, float),
            base_radius=np.asarray(base_radius, float),
            phi=np.asarray(phi, float),
            theta=np.asarray(theta, float),
            height=_array(height),
            stiffness=_array(stiffness),
            mass=_array(mass),
            Ixx=_array(Ixx),
            Iyy=_array(Iyy),
            Izz=_array(Izz),
            com_height=_array(com_height),
        )

    @classmethod
    def of(
        cls,
        hexapod: Hexapod,
        payload: RigidPayload | None = None,
        stiffness: ArrayLike | None = None,
    ) -> SymmetricDesign:
        """The design variables of a symmetric hexapod, its payload and strut stiffness.

        Parameters
        ----------
        hexapod : Hexapod
            Built by :meth:`~hexiso.core.geometry.Hexapod.symmetric` (or ``cubic``).
        payload : RigidPayload, optional
            Gives m, the diagonal of the inertia about the centre of mass (I_xx, I_yy,
            I_zz) and h (the z of the centre of mass); its other entries are not read.
        stiffness : array_like, optional
            k, N/m.

        Returns
        -------
        SymmetricDesign
            Scalar design variables (batch shape ``()``).

        Raises
        ------
        InputError
            For a general geometry (no symmetric parameters).
        """
        p = hexapod.parameters
        if p is None:
            raise InputError("hexapod", "general geometry", "a symmetric hexapod for closed forms")
        geometry = (p.payload_radius, p.base_radius, p.phi, p.theta)
        if payload is None:
            return cls(*geometry, height=p.height, stiffness=stiffness)
        ixx, iyy, izz = np.diag(payload.inertia)
        return cls(
            *geometry,
            height=p.height,
            stiffness=stiffness,
            mass=payload.mass,
            Ixx=ixx,
            Iyy=iyy,
            Izz=izz,
            com_height=payload.com_height,
        )

    def require(self, name: str, by: str) -> Array:
        """The variable ``name`` (an optional one), else an InputError naming ``by``."""
        value: Array | None = getattr(self, name)
        if value is None:
            raise InputError(name, None, f"a value in the SymmetricDesign: {by} needs it")
        return value
