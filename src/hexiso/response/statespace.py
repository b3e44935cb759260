"""State-space form of a coupled model: base acceleration in, outputs out.

States ``[y, y', w]`` with ``y = x - T0 x_B`` the motion relative to the rigid transport
of the base and ``w`` the strut internal states (docs/theory.md, sections 2-3). Since
``J T0 = J_B`` the strut elongation is ``J y`` and

    M y'' + C y' + K y + J^T f = -M T0 a_B,
    f = K_0 J y + C_0 J y' + C_w w,   w' = A_w w + B_w J y.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.modal import DOF_NAMES
from hexiso.core.struts import StrutForceLaw
from hexiso.errors import HexisoError, InputError
from hexiso.response.grid import as_frequencies
from hexiso.structure.coupled import CoupledModel, axis_labels

if TYPE_CHECKING:
    from control import StateSpace

__all__ = ["StateOutput", "StateSpaceModel", "state_space"]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

StateOutput = Literal["acceleration", "relative-displacement", "displacement"]


@dataclass(frozen=True, eq=False)
class StateSpaceModel:
    """A continuous-time linear system ``x' = A x + B u``, ``y = C x + D u`` (SI).

    Attributes
    ----------
    A : (ns, ns) ndarray
    B : (ns, m) ndarray
    C : (p, ns) ndarray
    D : (p, m) ndarray
    state_labels, input_labels, output_labels : tuple of str
    output : str
        What the outputs are (``acceleration``, ...).
    """

    A: Array
    B: Array
    C: Array
    D: Array
    state_labels: tuple[str, ...] = ()
    input_labels: tuple[str, ...] = ()
    output_labels: tuple[str, ...] = ()
    output: str = "acceleration"

    @property
    def n_states(self) -> int:
        """Number of states."""
        return int(self.A.shape[0])

    def poles(self) -> CArray:
        """Eigenvalues of A, rad/s."""
        return np.asarray(np.linalg.eigvals(self.A))

    def frequency_response(self, frequencies_hz: ArrayLike) -> CArray:
        """``C (i omega - A)^-1 B + D``: (N, p, m) complex ndarray (vectorised)."""
        f = as_frequencies(frequencies_hz)
        s = 2j * np.pi * f
        lhs = s[:, None, None] * np.eye(self.n_states) - self.A[None]
        X = np.linalg.solve(lhs, np.broadcast_to(self.B.astype(complex), (len(f), *self.B.shape)))
        return np.asarray(self.C @ X + self.D)

    def to_control(self, name: str | None = None) -> StateSpace:
        """The model as a ``control.StateSpace`` (needs the optional ``control`` package)."""
        try:
            import control
        except ImportError:  # pragma: no cover - optional dependency
            raise HexisoError(
                "to_control() needs the python-control package (pip install 'hexiso[control]')"
            ) from None
        kwargs: dict[str, Any] = {
            "inputs": list(self.input_labels) or None,
            "outputs": list(self.output_labels) or None,
            "states": list(self.state_labels) or None,
        }
        if name is not None:
            kwargs["name"] = name
        return control.ss(self.A, self.B, self.C, self.D, **kwargs)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary of the matrices and labels."""
        return {
            "A": self.A.tolist(),
            "B": self.B.tolist(),
            "C": self.C.tolist(),
            "D": self.D.tolist(),
            "state_labels": list(self.state_labels),
            "input_labels": list(self.input_labels),
            "output_labels": list(self.output_labels),
            "output": self.output,
        }


def _check_rigid_transport(model: CoupledModel, J: Array, T0: Array) -> None:
    """Refuse a model that cannot follow the base rigidly (``J T0 = J_B``, ``K T0 = 0``)."""
    scale_j = max(float(np.max(np.abs(model.base_jacobian))), 1e-300)
    if not np.allclose(J @ T0, model.base_jacobian, rtol=0, atol=1e-7 * scale_j):
        raise InputError(
            "strut_jacobian",
            "no rigid transport",
            "a structure that can follow a rigid base motion (J T0 = J_B)",
        )
    for name, mat in (("stiffness", model.stiffness), ("damping", model.damping)):
        if np.any(mat):
            ref = max(float(np.max(np.abs(mat))), 1e-300) * max(float(np.max(np.abs(T0))), 1e-300)
            if not np.allclose(mat @ T0, 0.0, rtol=0, atol=1e-7 * ref):
                raise InputError(
                    name,
                    "resists rigid motion",
                    "a structural matrix with the rigid transport T0 in its null space",
                )


def _relative_system(
    model: CoupledModel, J: Array, law: StrutForceLaw, T0: Array
) -> tuple[Array, Array]:
    """A (2n + nw, 2n + nw) and B (2n + nw, 6) of the relative-motion states."""
    n = model.n_dof
    nw = law.n_states
    Minv = np.linalg.inv(model.mass)
    K_tot = model.stiffness + J.T @ (law.stiffness[:, None] * J)
    C_tot = model.damping + J.T @ (law.damping[:, None] * J)
    A = np.zeros((2 * n + nw, 2 * n + nw))
    A[:n, n : 2 * n] = np.eye(n)
    A[n : 2 * n, :n] = -Minv @ K_tot
    A[n : 2 * n, n : 2 * n] = -Minv @ C_tot
    if nw:
        A[n : 2 * n, 2 * n :] = -Minv @ J.T @ law.output
        A[2 * n :, :n] = law.input @ J
        A[2 * n :, 2 * n :] = law.dynamics
    B = np.zeros((2 * n + nw, 6))
    B[n : 2 * n] = -T0
    return A, B


def _with_base_states(A: Array, B: Array, R: Array, T0: Array) -> tuple[Array, Array, Array]:
    """A, B, C with the base displacement and velocity appended as 12 states.

    The outputs are then the absolute ``R x = R (y + T0 x_B)``.
    """
    ns, n = A.shape[0], T0.shape[0]
    A2 = np.zeros((ns + 12, ns + 12))
    A2[:ns, :ns] = A
    A2[ns : ns + 6, ns + 6 :] = np.eye(6)
    B2 = np.zeros((ns + 12, 6))
    B2[:ns] = B
    B2[ns + 6 :] = np.eye(6)
    C = np.zeros((R.shape[0], ns + 12))
    C[:, :n] = R
    C[:, ns : ns + 6] = R @ T0
    return A2, B2, C


def state_space(model: CoupledModel, output: StateOutput = "acceleration") -> StateSpaceModel:
    """State-space model of an isolated model from base acceleration (6 inputs) to outputs.

    Parameters
    ----------
    model : CoupledModel
        Isolated (on struts).
    output : {"acceleration", "relative-displacement", "displacement"}
        ``acceleration``: absolute acceleration of the outputs (R x''), whose transfer
        function is the transmissibility T(s); ``relative-displacement``:
        R (x - T0 x_B), the motion relative to the rigid transport of the base;
        ``displacement``: absolute R x (adds the base displacement and velocity as 12
        states, double integrators).

    Returns
    -------
    StateSpaceModel

    Notes
    -----
    See the module docstring. This needs ``K T0 = 0`` and ``C T0 = 0`` (the structure
    does not resist being carried rigidly), which holds for a rigid payload and for a
    free-free superelement.

    Raises
    ------
    HexisoError
        For a strut model without a state-space form (hysteretic).

    Examples
    --------
    The note's cubic hexapod on k = 710 N/m, c = 2 N s/m struts with the reference
    payload: 12 states, whose acceleration outputs are the transmissibility.

    >>> import numpy as np
    >>> from hexiso import Hexapod, RigidPayload
    >>> from hexiso.core.struts import SpringDamper
    >>> from hexiso.response import rigid_model, transmissibility
    >>> hexapod = Hexapod.symmetric(0.178, 0.178, 0.0, 120.0, 0.1259)
    >>> payload = RigidPayload(14.233, [0, 0, 0.03592], [0.19728, 0.19728, 0.20323])
    >>> model = rigid_model(hexapod, payload, SpringDamper(710.0, 2.0))
    >>> ss = state_space(model)
    >>> ss.A.shape, ss.B.shape, ss.C.shape
    ((12, 12), (12, 6), (6, 12))
    >>> print(np.unique(np.round(np.abs(ss.poles().imag) / (2 * np.pi), 2)))  # damped, Hz
    [1.   1.59 2.34 2.9 ]
    >>> bool(np.allclose(ss.frequency_response([10.0]), transmissibility(model, [10.0]).values))
    True
    """
    if output not in ("acceleration", "relative-displacement", "displacement"):
        raise InputError(
            "output", output, "one of acceleration, relative-displacement, displacement"
        )
    if model.strut_jacobian is None or model.struts is None:
        raise InputError("model", model.mount, "an isolated model (on struts)")
    J = model.strut_jacobian
    law = model.struts.force_law()
    n = model.n_dof
    T0 = model.rigid_transport()
    _check_rigid_transport(model, J, T0)
    A, B = _relative_system(model, J, law, T0)
    labels = (
        tuple(f"y_{c}" for c in axis_labels(n))
        + tuple(f"dy_{c}" for c in axis_labels(n))
        + tuple(law.state_labels or (f"w{i + 1}" for i in range(law.n_states)))
    )
    A, B, C, labels = _outputs(output, A, B, model.output_matrix, T0, labels)
    return StateSpaceModel(
        A,
        B,
        C,
        np.zeros((C.shape[0], 6)),
        state_labels=labels,
        input_labels=tuple(f"a_base_{c}" for c in DOF_NAMES),
        output_labels=model.output_labels,
        output=output,
    )


def _outputs(
    output: StateOutput, A: Array, B: Array, R: Array, T0: Array, labels: tuple[str, ...]
) -> tuple[Array, Array, Array, tuple[str, ...]]:
    """A, B, the output matrix C of ``output`` (outputs ``R``) and the state labels; the
    base displacement and velocity states added for ``displacement``."""
    n = R.shape[1]
    if output == "acceleration":
        return A, B, R @ A[n : 2 * n], labels
    if output == "relative-displacement":
        C = np.zeros((R.shape[0], A.shape[0]))
        C[:, :n] = R
        return A, B, C, labels
    A, B, C = _with_base_states(A, B, R, T0)
    base = tuple(f"base_{c}" for c in DOF_NAMES) + tuple(f"dbase_{c}" for c in DOF_NAMES)
    return A, B, C, labels + base
