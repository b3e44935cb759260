"""The coupled model: a payload superelement on an isolator, or hard-mounted on the base.

One data object for every structure that a moving rigid base drives (docs/theory.md,
sections 2-3). The payload is a :class:`Superelement`: ``n``
generalised coordinates ``x``, the six boundary DOF (the twist of O_P) first, then the
fixed-interface modes (none for a rigid payload, :meth:`Superelement.from_rigid`).
Everything is expressed in {B} axes at the nominal pose, DOF order
[x, y, z, rx, ry, rz].

- **isolated**: six struts from the base joints to the payload joints. The strut
  elongations are ``delta = J x - J_B x_B`` with ``J`` (6, n) the hexapod Jacobian on
  the boundary DOF and ``J_B`` (6, 6), rows ``[u_i^T, ((b_i - b_0) x u_i)^T]``, the
  base twist ``x_B`` at the base point ``b_0`` to the base-joint motion along the
  struts ``u_i``. With the strut impedances ``Z(s) = diag(z_i(s))``:
  ``(s^2 M + s C + K + J^T Z J) x = J^T Z J_B x_B + F``.
- **hard-mounted** (no isolator): the boundary moves with the base, ``x_b = G x_B``
  with ``G`` (6, 6) the transport of the base twist to O_P; the modes obey
  ``M_qq q'' + C_qq q' + K_qq q = -M_qb x_b''``.

The outputs are ``y = R x``; the loads of the force transmissibility ``F = L w``. The
frequency solve is :func:`hexiso.response.transmissibility` (this stage holds only the
matrices and their static properties).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from hexiso.core.frames import point_transport
from hexiso.core.geometry import Hexapod
from hexiso.core.modal import DOF_NAMES
from hexiso.core.struts import StrutModel
from hexiso.errors import InputError
from hexiso.isolator.model import Isolator
from hexiso.structure.superelement import Superelement

__all__ = ["CoupledModel", "Mount", "axis_labels", "base_jacobian", "point_transform"]

Array = NDArray[np.float64]

Mount = Literal["isolated", "hard-mounted"]


def axis_labels(n: int, prefix: str = "q") -> tuple[str, ...]:
    """Names of ``n`` coordinates: the DOF names for six, ``q1 ... qn`` otherwise."""
    return DOF_NAMES if n == 6 else tuple(f"{prefix}{i + 1}" for i in range(n))


def _point(name: str, point: ArrayLike) -> Array:
    r = np.asarray(point, dtype=float)
    if r.shape != (3,) or not np.all(np.isfinite(r)):
        raise InputError(name, point, "3 finite coordinates, m")
    return r


def point_transform(point: ArrayLike | None) -> Array:
    """The 6x6 map from the twist at O_P to the motion of a payload point.

    Parameters
    ----------
    point : (3,) array_like or None
        The point relative to O_P (in {P} = {B} axes at the nominal pose), m; None for
        O_P itself.

    Returns
    -------
    (6, 6) ndarray
        ``[[E3, -skew(r)], [0, E3]]``: ``v_r = v_P + omega x r``.
    """
    if point is None:
        return np.eye(6)
    return point_transport(_point("output_point", point))


def base_jacobian(
    hexapod: Hexapod, base_point: ArrayLike | None = None, pose: ArrayLike | None = None
) -> Array:
    """The base Jacobian J_B: base twist at a base point to base-joint motion along struts.

    Parameters
    ----------
    hexapod : Hexapod
    base_point : (3,) array_like, optional
        b_0 in {B}, m; O_B by default.
    pose : (6,) array_like, optional
        The payload pose (sets the strut directions); nominal by default.

    Returns
    -------
    (6, 6) ndarray
        Row i ``[u_i^T, ((b_i - b_0) x u_i)^T]``; translational columns dimensionless,
        rotational ones m/rad.
    """
    u = hexapod.unit_vectors(pose)
    arm = np.array(hexapod.base_joints, dtype=float)
    if base_point is not None:
        b0 = np.asarray(base_point, dtype=float)
        if b0.shape != (3,) or not np.all(np.isfinite(b0)):
            raise InputError("base_point", base_point, "3 finite coordinates in {B}, m")
        arm = arm - b0
    return np.hstack([u, np.cross(arm, u)])


def _frozen(name: str, value: ArrayLike, rows: int | None, cols: int | None) -> Array:
    """A finite, read-only float matrix with the given number of rows and columns."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 2 or (rows is not None and arr.shape[0] != rows):
        raise InputError(name, arr.shape, f"a matrix with {rows} rows")
    if cols is not None and arr.shape[1] != cols:
        raise InputError(name, arr.shape, f"a matrix with {cols} columns")
    if not np.all(np.isfinite(arr)):
        raise InputError(name, "non-finite entries", "finite numbers only")
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


def _mass(value: ArrayLike) -> Array:
    M = np.asarray(value, dtype=float)
    if M.ndim != 2 or M.shape[0] != M.shape[1]:
        raise InputError("mass", M.shape, "a square matrix")
    M = _frozen("mass", M, M.shape[0], M.shape[0])
    scale = max(float(np.max(np.abs(M))), 1e-300)
    if not np.allclose(M, M.T, rtol=0, atol=1e-10 * scale):
        raise InputError("mass", "not symmetric", "a symmetric matrix")
    try:
        np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        raise InputError("mass", "not positive definite", "a positive definite matrix") from None
    return M


@dataclass(frozen=True, eq=False)
class CoupledModel:
    """A structure driven by a rigid base, on six struts or hard-mounted (module docstring).

    Attributes
    ----------
    mass : (n, n) ndarray
        M, symmetric positive definite (kg, kg m, kg m^2 in the boundary block).
    stiffness : (n, n) ndarray
        K, the structure's own stiffness without the struts (zero for a rigid payload).
    damping : (n, n) ndarray
        C, the structure's own damping without the struts.
    strut_jacobian : (6, n) ndarray or None
        J: coordinates to payload-joint motion along the struts; None when hard-mounted.
    base_jacobian : (6, 6) ndarray
        Isolated: J_B, the base twist at the base point to the base-joint motion along
        the struts (dimensionless, m/rad). Hard-mounted: G, the base twist to the
        boundary twist at O_P.
    struts : StrutModel or None
        The strut force law (None when hard-mounted).
    output_matrix : (p, n) ndarray
        R: coordinates to outputs.
    load_matrix : (n, q) ndarray or None
        L: applied loads to generalised forces (force transmissibility); R^T when None.
    output_labels : tuple of str
        p names.
    description : mapping
        Points, strut model and configuration, for reports.
    input_labels : tuple of str
        Names of the base-motion inputs (the base twist components).
    """

    mass: Array
    stiffness: Array
    damping: Array
    strut_jacobian: Array | None
    base_jacobian: Array
    struts: StrutModel | None
    output_matrix: Array
    load_matrix: Array | None = None
    output_labels: tuple[str, ...] = ()
    description: Mapping[str, Any] = field(default_factory=dict)
    input_labels: tuple[str, ...] = DOF_NAMES

    def __post_init__(self) -> None:
        M = _mass(self.mass)
        n = M.shape[0]
        object.__setattr__(self, "mass", M)
        object.__setattr__(self, "stiffness", _frozen("stiffness", self.stiffness, n, n))
        object.__setattr__(self, "damping", _frozen("damping", self.damping, n, n))
        object.__setattr__(
            self, "base_jacobian", _frozen("base_jacobian", self.base_jacobian, 6, 6)
        )
        if (self.strut_jacobian is None) != (self.struts is None):
            raise InputError(
                "struts", self.struts, "struts and a strut Jacobian together, or neither"
            )
        if self.strut_jacobian is not None:
            J = _frozen("strut_jacobian", self.strut_jacobian, 6, n)
            object.__setattr__(self, "strut_jacobian", J)
            if not isinstance(self.struts, StrutModel):
                raise InputError("struts", self.struts, "a StrutModel (SpringDamper, DStrut, ...)")
        elif n < 6:
            raise InputError("mass", M.shape, "at least the six boundary DOF")
        R = _frozen("output_matrix", self.output_matrix, None, n)
        object.__setattr__(self, "output_matrix", R)
        if self.load_matrix is not None:
            object.__setattr__(
                self, "load_matrix", _frozen("load_matrix", self.load_matrix, n, None)
            )
        if not self.output_labels:
            object.__setattr__(self, "output_labels", axis_labels(R.shape[0], "y"))
        elif len(self.output_labels) != R.shape[0]:
            raise InputError("output_labels", self.output_labels, f"{R.shape[0]} names")
        if len(self.input_labels) != 6:
            raise InputError("input_labels", self.input_labels, "6 names")

    # ---------------------------------------------------------------- constructors
    @classmethod
    def isolated(
        cls,
        payload: Superelement,
        isolator: Isolator,
        output_matrix: ArrayLike,
        *,
        damping: ArrayLike | None = None,
        base_point: ArrayLike | None = None,
        output_labels: Sequence[str] = (),
        description: Mapping[str, Any] | None = None,
    ) -> CoupledModel:
        """The payload on the isolator's six struts over the moving base.

        Parameters
        ----------
        payload : Superelement
            Boundary DOF (the platform twist at O_P) first; a rigid payload has no modes.
        isolator : Isolator
            Its payload joints are on the platform; its strut model is used unchanged.
        output_matrix : (p, 6 + n_modes) array_like
            Outputs per coordinate.
        damping : (6 + n_modes, 6 + n_modes) array_like, optional
            The payload's own damping (zero by default).
        base_point : (3,) array_like, optional
            The base point of the input twist, in {B}, m; O_B by default.
        output_labels : sequence of str
        description : mapping, optional
            Added to ``{"configuration": "isolated", "strut_model": ...}``.
        """
        n = payload.size
        J = np.zeros((6, n))
        J[:, :6] = isolator.hexapod.jacobian()
        desc = {"configuration": "isolated", "strut_model": isolator.struts.describe()}
        desc.update(description or {})
        return cls(
            payload.mass,
            payload.stiffness,
            np.zeros((n, n)) if damping is None else np.asarray(damping, float),
            J,
            base_jacobian(isolator.hexapod, base_point),
            isolator.struts,
            np.asarray(output_matrix, float),
            None,
            tuple(output_labels),
            desc,
        )

    @classmethod
    def hard_mounted(
        cls,
        payload: Superelement,
        output_matrix: ArrayLike,
        *,
        offset: float = 0.0,
        damping: ArrayLike | None = None,
        output_labels: Sequence[str] = (),
    ) -> CoupledModel:
        """The payload with its boundary fixed to the moving base ("no isolator").

        Parameters
        ----------
        payload : Superelement
        output_matrix : (p, 6 + n_modes) array_like
        offset : float
            Height of O_P above O_B, m (the isolator's height, so that the isolated and
            the hard-mounted payload see the same base motion at O_B).
        damping : (6 + n_modes, 6 + n_modes) array_like, optional
            The payload's own damping (zero by default).
        output_labels : sequence of str
        """
        n = payload.size
        G = point_transport(np.array([0.0, 0.0, float(offset)]))
        return cls(
            payload.mass,
            payload.stiffness,
            np.zeros((n, n)) if damping is None else np.asarray(damping, float),
            None,
            G,
            None,
            np.asarray(output_matrix, float),
            None,
            tuple(output_labels),
            {"configuration": "hard-mounted", "offset_m": float(offset)},
        )

    # ---------------------------------------------------------------- properties
    @property
    def mount(self) -> Mount:
        """``"isolated"`` (on struts) or ``"hard-mounted"``."""
        return "hard-mounted" if self.strut_jacobian is None else "isolated"

    @property
    def n_dof(self) -> int:
        """Number of structural coordinates n."""
        return int(self.mass.shape[0])

    @property
    def loads(self) -> Array:
        """L (n, q): the load matrix (R^T by default)."""
        return self.output_matrix.T if self.load_matrix is None else self.load_matrix

    @property
    def is_undamped(self) -> bool:
        """True when neither the struts nor the structure dissipate energy."""
        strut = self.struts is not None and self.struts.is_dissipative
        return not strut and not np.any(self.damping)

    def _isolated(self) -> tuple[Array, StrutModel]:
        if self.strut_jacobian is None or self.struts is None:
            raise InputError("model", self.mount, "an isolated model (on struts)")
        return self.strut_jacobian, self.struts

    def static_stiffness_matrix(self) -> Array:
        """K + J^T diag(z_i(0)) J: (n, n) ndarray (isolated models)."""
        J, struts = self._isolated()
        return np.asarray(self.stiffness + J.T @ (struts.static_stiffness[:, None] * J))

    def natural_frequencies_hz(self) -> Array:
        """Undamped natural frequencies, (k,) ndarray, Hz.

        Isolated: of all n coordinates with the static strut stiffness; hard-mounted: of
        the modes with the boundary held (the fixed-interface modes).
        """
        if self.strut_jacobian is None:
            K, M = self.stiffness[6:, 6:], self.mass[6:, 6:]
            if K.shape[0] == 0:
                return np.zeros(0)
        else:
            K, M = self.static_stiffness_matrix(), self.mass
        lam = scipy.linalg.eigh(K, M, eigvals_only=True)
        return np.asarray(np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi))

    def rigid_transport(self) -> Array:
        """T0 (n, 6): the structure's motion when it follows the base rigidly.

        Isolated: the static solution ``(K + J^T K_0 J) T0 = J^T K_0 J_B`` (for a rigid
        payload ``T0 = J^-1 J_B``); hard-mounted: ``[G; 0]``.
        """
        if self.strut_jacobian is None:
            T = np.zeros((self.n_dof, 6))
            T[:6] = self.base_jacobian
            return T
        J, struts = self._isolated()
        k0 = struts.static_stiffness
        A = self.static_stiffness_matrix()
        # Jacobi scaling: structural and strut stiffness may differ by many decades.
        d = np.sqrt(np.abs(np.diag(A)))
        d[d == 0] = 1.0
        T0 = np.linalg.solve(
            A / np.outer(d, d), (J.T @ (k0[:, None] * self.base_jacobian)) / d[:, None]
        )
        return np.asarray(T0 / d[:, None])

    def with_outputs(self, output_matrix: ArrayLike, output_labels: Sequence[str]) -> CoupledModel:
        """The same model with other outputs ``y = R x``."""
        R = np.asarray(output_matrix, float)
        return replace(self, output_matrix=R, output_labels=tuple(output_labels))
