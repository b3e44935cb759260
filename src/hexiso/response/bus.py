"""Disturbances that enter through a spacecraft bus that reacts (docs/bus.md).

The isolator (or the hard-mounted telescope) stands on a bus at the base point O_B of
{B} (docs/theory.md, section 0). A source wrench ``W`` (forces N and torques N m about
O_B, {B} axes, order [Fx, Fy, Fz, Mx, My, Mz]) on the bus moves it; what the bus carries
pushes back on it with the wrench ``-Z(f) a_B`` for a base acceleration ``a_B``
(m/s^2, rad/s^2 at O_B). With the bus's mass matrix ``M_b`` about O_B:

    M_b a_B = W - Z a_B,   so   a_B = (M_b + Z)^-1 W,

and every base-motion transfer ``H_a`` (outputs per base acceleration) gives the
transfer per source wrench ``H_W = H_a (M_b + Z)^-1``.

The apparent mass ``Z`` comes from the one frequency solve
(:func:`hexiso.response.solve.transmissibility`): with ``T0`` the rigid transport of
the base (``J T0 = J_B``, ``K T0 = 0``, ``C T0 = 0``) the wrench the base exerts on the
carried structure is, by virtual work along ``T0``, ``T0^T M x''``; so
``Z = T0^T M X(f)`` with ``X`` the coordinates per base motion, the transmissibility
of the outputs ``T0^T M``. ``Z(0) = T0^T M T0``, the carried rigid-body mass about O_B.

A flexible bus (:class:`~hexiso.structure.bus.BusSuperelement`) is solved per
frequency in accelerations ``a = -omega^2 x``:
``(M + E Z E^T - K / omega^2 - i C / omega) a = R^T w``, ``E`` the boundary DOF.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.checks import finite_array
from hexiso.core.frames import point_transport
from hexiso.core.modal import DOF_NAMES
from hexiso.core.payload import RigidPayload
from hexiso.errors import InputError
from hexiso.response.frf import FrequencyResponse
from hexiso.response.grid import as_frequencies
from hexiso.response.solve import solve_batched, transmissibility
from hexiso.response.statespace import StateSpaceModel, _check_rigid_transport, state_space
from hexiso.structure.bus import BusSuperelement
from hexiso.structure.coupled import CoupledModel

__all__ = [
    "Bus",
    "BusSuperelement",
    "RigidBus",
    "apparent_mass",
    "bus_acceleration",
    "bus_state_space",
    "carried_rigid_mass",
    "per_base_acceleration",
    "with_apparent_mass_outputs",
    "wrench_at_base",
    "wrench_transfer",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

BusOutput = Literal["acceleration", "displacement"]


@dataclass(frozen=True, eq=False)
class RigidBus:
    """A rigid spacecraft bus, in {B} coordinates with origin O_B (the base point).

    Attributes
    ----------
    mass : float
        m_b, kg (> 0).
    center_of_mass : (3,) ndarray
        The centre of mass relative to O_B, {B} axes, m.
    inertia : (3, 3) ndarray
        The inertia about the centre of mass, {B} axes, kg m^2 (three principal values
        are accepted and made diagonal); symmetric positive definite, principal moments
        obeying the triangle inequality.
    """

    mass: float
    center_of_mass: Array
    inertia: Array

    def __post_init__(self) -> None:
        # The checks and the mass matrix are those of the rigid payload (one formula).
        try:
            body = RigidPayload(self.mass, self.center_of_mass, self.inertia)
        except InputError as e:
            raise InputError(f"bus.{e.field}", e.value, e.accepted) from None
        object.__setattr__(self, "mass", body.mass)
        object.__setattr__(self, "center_of_mass", body.center_of_mass)
        object.__setattr__(self, "inertia", body.inertia)

    def mass_matrix(self) -> Array:
        """M_b, the (6, 6) rigid-body mass matrix about O_B, {B} axes (kg, kg m, kg m^2).

        ``[[m E3, -m skew(c)], [m skew(c), I_c + m skew(c)^T skew(c)]]`` (docs/theory.md,
        section 3), DOF order [x, y, z, rx, ry, rz]. A read-only array, computed once.
        """
        return self._mass_matrix

    @cached_property
    def _mass_matrix(self) -> Array:
        M = RigidPayload(self.mass, self.center_of_mass, self.inertia).mass_matrix()
        M.setflags(write=False)
        return M


Bus = RigidBus | BusSuperelement


def wrench_at_base(wrench: ArrayLike, point: ArrayLike) -> Array:
    """A wrench at a point of the bus moved to O_B: ``F_O = F``, ``M_O = M + r x F``.

    Parameters
    ----------
    wrench : (..., 6) array_like
        [Fx, Fy, Fz, Mx, My, Mz] about the point, N and N m, {B} axes (complex allowed).
    point : (3,) array_like
        r, the point relative to O_B, {B} axes, m.

    Returns
    -------
    (..., 6) ndarray
        The same wrench about O_B: ``G(r)^T w`` with ``G(r)`` the twist transport
        (:func:`hexiso.core.frames.point_transport`), the dual of moving a twist.
    """
    r = finite_array("point", point, (3,), accepted="3 finite coordinates relative to O_B, m")
    w = np.asarray(wrench)
    if w.ndim == 0 or w.shape[-1] != 6:
        raise InputError("wrench", np.shape(wrench), "an array of shape (..., 6): N, N m")
    if not np.all(np.isfinite(w)):
        raise InputError("wrench", "non-finite entries", "finite numbers only")
    return np.asarray(w @ point_transport(r))


def carried_rigid_mass(model: CoupledModel) -> Array:
    """The rigid-body mass of what the bus carries, about the model's base point.

    Parameters
    ----------
    model : CoupledModel
        Isolated or hard-mounted; its structure must follow the base rigidly with no
        internal force (``K T0 = 0``, ``C T0 = 0``).

    Returns
    -------
    (6, 6) ndarray
        ``T0^T M T0`` (kg, kg m, kg m^2), ``T0`` the rigid transport
        (:meth:`CoupledModel.rigid_transport`): the limit of :func:`apparent_mass` at
        0 Hz.
    """
    T0 = _rigid_transport(model)
    return np.asarray(T0.T @ model.mass @ T0)


def _rigid_transport(model: CoupledModel) -> Array:
    """T0, checked to be a rigid motion of the carried structure."""
    T0 = model.rigid_transport()
    # Hard-mounted: the boundary DOF follow the base (x_b = G x_B), J = [E6, 0].
    J = model.strut_jacobian if model.strut_jacobian is not None else np.eye(6, model.n_dof)
    _check_rigid_transport(model, J, T0)
    return T0


def with_apparent_mass_outputs(model: CoupledModel) -> CoupledModel:
    """``model`` with the six rows ``T0^T M`` after its own outputs: their
    transmissibility is Z (:func:`apparent_mass`), so one solve gives both."""
    T0 = _rigid_transport(model)
    return model.with_outputs(
        np.vstack([model.output_matrix, T0.T @ model.mass]),
        (*model.output_labels, *(f"Z_{c}" for c in DOF_NAMES)),
    )


def apparent_mass(model: CoupledModel, frequencies_hz: ArrayLike) -> CArray:
    """Z(f): the wrench the carried structure exerts on the base is ``-Z a_B``.

    Parameters
    ----------
    model : CoupledModel
        Isolated (a rigid or Craig-Bampton payload on struts) or hard-mounted; the base
        twist is at its base point (O_B for the models built with the default).
    frequencies_hz : (N,) array_like
        Hz (>= 0).

    Returns
    -------
    (N, 6, 6) complex ndarray
        ``Z = T0^T M X(f)`` (module docstring) in kg, kg m, kg m^2 (wrench about the
        base point per base acceleration there). ``Z(0) = T0^T M T0``
        (:func:`carried_rigid_mass`); symmetric for reciprocal struts.
    """
    f = as_frequencies(frequencies_hz)
    n = model.output_matrix.shape[0]
    return np.asarray(transmissibility(with_apparent_mass_outputs(model), f).values[:, n:])


def bus_acceleration(
    model: CoupledModel,
    bus: Bus,
    frequencies_hz: ArrayLike,
    *,
    apparent: CArray | None = None,
) -> CArray:
    """Base acceleration per source wrench, the carried structure reacting on the bus.

    Parameters
    ----------
    model : CoupledModel
        What the bus carries (see :func:`apparent_mass`).
    bus : RigidBus or BusSuperelement
        A rigid bus (wrenches about O_B), or a flexible one (wrenches about each of its
        source points).
    frequencies_hz : (N,) array_like
        Hz; >= 0 for a rigid bus, > 0 for a flexible one.
    apparent : (N, 6, 6) complex ndarray, optional
        :func:`apparent_mass` of ``model`` at these frequencies when already solved.

    Returns
    -------
    (N, 6, m) complex ndarray
        ``a_B`` (m/s^2, rad/s^2 at O_B) per unit source wrench (N, N m): ``(M_b + Z)^-1``
        for a rigid bus (m = 6); for a flexible bus m = 6 k, the wrenches at the k points
        in order.
    """
    f = as_frequencies(frequencies_hz)
    if not isinstance(bus, RigidBus | BusSuperelement):
        raise InputError("bus", type(bus).__name__, "a RigidBus or a BusSuperelement")
    Z = apparent_mass(model, f) if apparent is None else np.asarray(apparent)
    if isinstance(bus, RigidBus):
        eye = np.broadcast_to(np.eye(6, dtype=complex), Z.shape)
        return solve_batched(bus.mass_matrix()[None] + Z, eye, f)
    return _flexible_bus(Z, bus, f)
    raise InputError("bus", type(bus).__name__, "a RigidBus or a BusSuperelement")


def _flexible_bus(Z: CArray, bus: BusSuperelement, f: Array) -> CArray:
    """a_B per wrench at each source point, (N, 6, 6 k), of a flexible bus carrying a
    structure of apparent mass ``Z``."""
    if np.any(f <= 0):
        raise InputError(
            "frequencies_hz", float(f.min()), "frequencies > 0 Hz for a flexible bus (free-free)"
        )
    w = 2 * np.pi * f
    D = np.asarray(
        bus.mass[None].astype(complex)
        - bus.stiffness[None] / (w**2)[:, None, None]
        - 1j * bus.damping[None] / w[:, None, None]
    )
    D[:, :6, :6] += Z
    rhs = np.broadcast_to(bus.point_rows.T.astype(complex), (f.size, *bus.point_rows.T.shape))
    return np.asarray(solve_batched(D, rhs, f)[:, :6, :])


def _transfer_values(transfer: ArrayLike | FrequencyResponse, f: Array) -> CArray:
    if isinstance(transfer, FrequencyResponse):
        if not np.array_equal(transfer.frequencies_hz, f):
            raise InputError("transfer", "another grid", "a response on the frequencies given")
        transfer = transfer.values
    H = np.asarray(transfer)
    if H.ndim != 3 or H.shape[0] != f.size or H.shape[2] != 6:
        raise InputError(
            "transfer", H.shape, f"an ({f.size}, q, 6) array: outputs per base acceleration"
        )
    return np.asarray(H, dtype=complex)


def wrench_transfer(
    model: CoupledModel,
    bus: Bus,
    frequencies_hz: ArrayLike,
    transfer: ArrayLike | FrequencyResponse,
) -> CArray:
    """Outputs per source wrench: ``H_W = H_a (M_b + Z)^-1`` (:func:`bus_acceleration`).

    Parameters
    ----------
    model : CoupledModel
        What the bus carries.
    bus : RigidBus or BusSuperelement
    frequencies_hz : (N,) array_like
        Hz.
    transfer : (N, q, 6) array_like or FrequencyResponse
        H_a, any output per unit base acceleration at O_B (for instance the line of sight
        per base acceleration, :func:`per_base_acceleration`), on the same frequencies.

    Returns
    -------
    (N, q, m) complex ndarray
        Output per unit source wrench (output unit per N or N m); m = 6 for a rigid bus,
        6 k for a flexible one.
    """
    f = as_frequencies(frequencies_hz)
    H = _transfer_values(transfer, f)
    return np.asarray(H @ bus_acceleration(model, bus, f))


def per_base_acceleration(response: FrequencyResponse) -> CArray:
    """Displacement outputs per unit base acceleration of a base-motion response.

    Parameters
    ----------
    response : FrequencyResponse
        A transmissibility (outputs per unit base displacement), frequencies > 0 Hz.

    Returns
    -------
    (N, p, 6) complex ndarray
        ``-T / omega^2``: output (m, rad) per m/s^2 or rad/s^2 of the base.
    """
    f = response.frequencies_hz
    if np.any(f <= 0):
        raise InputError("frequencies_hz", float(f.min()), "frequencies > 0 Hz")
    return np.asarray(-response.values / ((2 * np.pi * f) ** 2)[:, None, None])


def bus_state_space(
    model: CoupledModel, bus: RigidBus, output: BusOutput = "acceleration"
) -> StateSpaceModel:
    """State space of an isolated model on a rigid bus: 6 source wrenches at O_B in.

    The state space of the carried structure (:func:`hexiso.response.state_space`,
    states ``[y, y', w]`` relative to the rigid transport, base acceleration in) is
    closed by the bus: ``a_B = M_b^-1 (W + J_B^T f)``, ``f`` the strut forces
    (tension positive) of the states, ``J_B^T f`` their wrench on the base at O_B.

    Parameters
    ----------
    model : CoupledModel
        Isolated (on struts with a state-space force law).
    bus : RigidBus
    output : {"acceleration", "displacement"}
        ``acceleration``: the absolute accelerations ``R x''`` of the model's outputs,
        then ``a_B`` (6); ``displacement``: ``R x``, then the bus twist ``x_B`` at O_B
        (adds ``x_B`` and its rate as 12 states; a free bus drifts under a wrench with a
        non-zero mean).

    Returns
    -------
    StateSpaceModel
        Inputs ``W`` (N, N m), SI outputs.
    """
    if output not in ("acceleration", "displacement"):
        raise InputError("output", output, "acceleration or displacement")
    if model.strut_jacobian is None or model.struts is None:
        raise InputError("model", model.mount, "an isolated model (on struts)")
    carried = state_space(model, "relative-displacement")
    J, law, n = model.strut_jacobian, model.struts.force_law(), model.n_dof
    T0 = model.rigid_transport()
    forces = np.hstack([law.stiffness[:, None] * J, law.damping[:, None] * J, law.output])
    Minv = np.linalg.inv(bus.mass_matrix())
    feedback = Minv @ model.base_jacobian.T @ forces  # a_B = feedback s + Minv W
    A = carried.A + carried.B @ feedback
    B = carried.B @ Minv
    R = model.output_matrix
    labels = carried.state_labels
    if output == "acceleration":
        C = np.vstack([R @ (A[n : 2 * n] + T0 @ feedback), feedback])
        D = np.vstack([R @ (B[n : 2 * n] + T0 @ Minv), Minv])
        names = tuple(f"a_bus_{c}" for c in DOF_NAMES)
    else:
        ns = A.shape[0]
        A2 = np.zeros((ns + 12, ns + 12))
        A2[:ns, :ns] = A
        A2[ns : ns + 6, ns + 6 :] = np.eye(6)
        A2[ns + 6 :, :ns] = feedback
        A, B = A2, np.vstack([B, np.zeros((6, 6)), Minv])
        C = np.zeros((R.shape[0] + 6, ns + 12))
        C[: R.shape[0], :n] = R
        C[: R.shape[0], ns : ns + 6] = R @ T0
        C[R.shape[0] :, ns : ns + 6] = np.eye(6)
        D = np.zeros((C.shape[0], 6))
        names = tuple(f"x_bus_{c}" for c in DOF_NAMES)
        labels = (
            labels + tuple(f"bus_{c}" for c in DOF_NAMES) + tuple(f"dbus_{c}" for c in DOF_NAMES)
        )
    return StateSpaceModel(
        A,
        B,
        C,
        D,
        state_labels=labels,
        input_labels=("Fx", "Fy", "Fz", "Mx", "My", "Mz"),
        output_labels=(*model.output_labels, *names),
        output=output,
    )
