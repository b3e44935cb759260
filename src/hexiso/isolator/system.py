"""The isolation system: a hexapod carrying a rigid payload, and its M, K, C matrices."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.checks import finite_array
from hexiso.core.geometry import POSE_ACCEPTED, Hexapod, rotation_matrix
from hexiso.core.numerical_range import check_design_range
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import strut_values
from hexiso.errors import InputError

if TYPE_CHECKING:
    from hexiso.core.modal import Modes

__all__ = ["IsolationSystem", "require_types", "strut_values"]

Array = NDArray[np.float64]


def require_types(hexapod: object, payload: object) -> None:
    """An InputError unless ``hexapod`` is a Hexapod and ``payload`` a RigidPayload."""
    if not isinstance(hexapod, Hexapod):
        raise InputError("hexapod", hexapod, "a hexiso.Hexapod")
    if not isinstance(payload, RigidPayload):
        raise InputError("payload", payload, "a hexiso.RigidPayload")


@dataclass(frozen=True, eq=False)
class IsolationSystem:
    """A rigid payload on a hexapod of spring-damper struts (note Fig. 3b, Eq. 2).

    Attributes
    ----------
    hexapod : Hexapod
        The geometry.
    payload : RigidPayload
        The payload.
    stiffness : (6,) ndarray
        k_i, axial strut stiffness, N/m (> 0). A number is broadcast to the six struts.
    damping : (6,) ndarray
        c_i, axial strut damping, N s/m (>= 0). A number is broadcast.

    Examples
    --------
    The note's cubic hexapod with 710 N/m struts and the reference payload: the modes of
    note Table 5 and the compliance centre h* = -H/2 (Eq. 3):

    >>> import numpy as np
    >>> from hexiso import Hexapod, IsolationSystem, RigidPayload
    >>> payload = RigidPayload(14.233, [0.0, 0.0, 0.03592], [0.19728, 0.19728, 0.20323])
    >>> system = IsolationSystem(Hexapod.cubic(0.178), payload, stiffness=710.0)
    >>> m = system.modes()
    >>> np.round(m.frequencies_hz, 2)
    array([1.  , 1.  , 1.59, 2.34, 2.34, 2.9 ])
    >>> round(m.kappa, 3), round(system.compliance_center_height, 4)
    (2.9, -0.0629)
    >>> np.round(np.diag(system.stiffness_matrix()), 1)  # about O_P: N/m, N m/rad
    array([1420. , 1420. , 1420. ,   22.5,   22.5,   67.5])

    With 5 N s/m of viscous damping in each strut:

    >>> damped = IsolationSystem(Hexapod.cubic(0.178), payload, 710.0, damping=5.0)
    >>> np.round(damped.modes().damping_ratios, 3)
    array([0.022, 0.022, 0.035, 0.052, 0.052, 0.064])
    """

    hexapod: Hexapod
    payload: RigidPayload
    stiffness: Array
    damping: Array = 0.0  # type: ignore[assignment]  # broadcast to (6,) on construction

    def __post_init__(self) -> None:
        require_types(self.hexapod, self.payload)
        object.__setattr__(
            self,
            "stiffness",
            strut_values("stiffness", self.stiffness, allow_zero=False, unit="N/m"),
        )
        object.__setattr__(
            self, "damping", strut_values("damping", self.damping, allow_zero=True, unit="N s/m")
        )

    def _rotation(self, pose: ArrayLike | None) -> Array:
        if pose is None:
            return np.eye(3)
        q = finite_array("pose", pose, (6,), accepted=POSE_ACCEPTED)
        return rotation_matrix(q[3], q[4], q[5])

    def stiffness_matrix(
        self, reference_point: ArrayLike | None = None, pose: ArrayLike | None = None
    ) -> Array:
        """K = J^T diag(k_i) J about a point (note Appendix).

        See docs/theory.md, sections 2-3.

        Parameters
        ----------
        reference_point : (3,) array_like, optional
            In {P}, m; O_P by default.
        pose : (6,) array_like, optional
            The pose; nominal by default.

        Returns
        -------
        (6, 6) ndarray
            N/m, N/rad, N m/rad blocks, DOF order [x, y, z, rx, ry, rz].
        """
        J = self.hexapod.jacobian(pose, reference_point)
        return J.T @ (self.stiffness[:, None] * J)

    def damping_matrix(
        self, reference_point: ArrayLike | None = None, pose: ArrayLike | None = None
    ) -> Array:
        """C = J^T diag(c_i) J about a point, (6, 6) ndarray, N s/m (and N m s/rad)."""
        J = self.hexapod.jacobian(pose, reference_point)
        return J.T @ (self.damping[:, None] * J)

    def mass_matrix(
        self, reference_point: ArrayLike | None = None, pose: ArrayLike | None = None
    ) -> Array:
        """The payload mass matrix about a point, in {B} axes, (6, 6) ndarray (kg...)."""
        return self.payload.mass_matrix(reference_point, self._rotation(pose))

    def matrices(
        self, reference_point: ArrayLike | None = None, pose: ArrayLike | None = None
    ) -> tuple[Array, Array, Array]:
        """(M, K, C) about a point, each (6, 6)."""
        return (
            self.mass_matrix(reference_point, pose),
            self.stiffness_matrix(reference_point, pose),
            self.damping_matrix(reference_point, pose),
        )

    def modes(
        self, reference_point: ArrayLike | None = None, pose: ArrayLike | None = None
    ) -> Modes:
        """The modes of the system about a point (O_P by default)."""
        from hexiso.core.modal import modes

        check_design_range(self.hexapod, self.payload, self.stiffness)
        with np.errstate(all="ignore"):
            M, K, C = self.matrices(reference_point, pose)
        if not (np.all(np.isfinite(C)) and np.all(np.isfinite(K))):
            raise InputError(
                "damping" if np.all(np.isfinite(K)) else "stiffness",
                (self.damping if np.all(np.isfinite(K)) else self.stiffness).tolist(),
                "strut values whose matrices are finite in double precision (they overflow)",
            )
        return modes(K, M, C if np.any(self.damping) else None)

    @property
    def compliance_center_height(self) -> float | None:
        """h*, the compliance centre height above the payload joint plane, m (Eq. 3).

        None for a general geometry (no closed form).
        """
        if self.hexapod.parameters is None:
            return None
        from hexiso.core.closed_form import SymmetricDesign, compliance_center_height

        return float(compliance_center_height(SymmetricDesign.of(self.hexapod)))
