"""Craig-Bampton superelements: the flexible telescope or a rigid payload, one type.

The boundary is the 6-DOF motion q_b = [x, y, z, rx, ry, rz] of the reference point O_P
(the centre of the payload platform), to which the telescope's interface face is tied
rigidly (like Nastran's RBE2). The reduced coordinates are [q_b, eta]: the boundary
motion first, then the amplitudes eta of the fixed-interface (clamped) modes below a
cut-off frequency. Physical displacements follow from the recovery matrices,
u_set = recovery[set] @ [q_b, eta]. A rigid payload is the same thing with no modes.

References
----------
R. R. Craig and M. C. C. Bampton, "Coupling of substructures for dynamic analyses",
AIAA Journal 6(7), 1968, 1313-1319.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal, Protocol

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError
from hexiso.infra.arrays import Arrays, pack, unpack

if TYPE_CHECKING:
    import scipy.sparse as sp

    from hexiso.core.eigen import Factor
    from hexiso.core.payload import RigidPayload

__all__ = [
    "FixedInterfaceModes",
    "InterfaceModel",
    "RigidBody",
    "Superelement",
    "craig_bampton",
    "fixed_interface_modes",
    "free_start",
]

Boundary = Literal["free", "clamped"]

#: The fixed-interface modes of :func:`fixed_interface_modes`: frequencies (n,) Hz, the
#: interior shapes (n_interior, n) and the factorisation of the clamped stiffness they
#: were solved with.
FixedInterfaceModes = tuple[NDArray[np.float64], NDArray[np.float64], "Factor"]


class RigidBody(Protocol):
    """A rigid body as :meth:`Superelement.from_rigid` reads it (a
    :class:`hexiso.core.payload.RigidPayload`, or the mass properties of a telescope)."""

    def mass_matrix(self) -> ArrayLike:
        """(6, 6) rigid-body mass matrix about O_P, kg, kg m, kg m^2."""
        ...


class _Mesh(Protocol):
    """The mesh of an :class:`InterfaceModel`: vertices and part names."""

    @property
    def nodes(self) -> NDArray[np.float64]:
        """Vertex coordinates, (N, 3) m in {P}."""
        ...

    @property
    def part_names(self) -> tuple[str, ...]:
        """The name of each part, in the order of the strain-energy columns."""
        ...


class _Assembly(Protocol):
    """The assembly of an :class:`InterfaceModel`: the DOFs of the mesh vertices."""

    @property
    def vertex_dofs(self) -> NDArray[np.int64]:
        """The x, y, z DOF of each mesh vertex, (N, 3)."""
        ...


class InterfaceModel(Protocol):
    """A finite-element model with its interface face tied rigidly to O_P, as the
    Craig-Bampton reduction reads it (a :class:`hexiso.telescope.TelescopeModel`).

    DOFs: ndof displacement components (m); the interface DOFs move with the 6-DOF
    motion q_b of O_P, u[interface_dofs] = interface_map @ q_b.
    """

    @property
    def K(self) -> sp.csr_matrix:
        """Stiffness, (ndof, ndof) N/m."""
        ...

    @property
    def M(self) -> sp.csr_matrix:
        """Mass, (ndof, ndof) kg."""
        ...

    @property
    def ndof(self) -> int:
        """Number of DOFs of the unconstrained structure."""
        ...

    @property
    def interior_dofs(self) -> NDArray[np.int64]:
        """DOFs not on the interface face, (ni,)."""
        ...

    @property
    def interface_dofs(self) -> NDArray[np.int64]:
        """DOFs of the interface face, (ns,)."""
        ...

    @property
    def interface_map(self) -> NDArray[np.float64]:
        """Rigid connection of the interface DOFs to O_P, (ns, 6) (m per m, m per rad)."""
        ...

    @property
    def node_sets(self) -> Mapping[str, NDArray[np.int64]]:
        """Mesh vertices of each recovered node set, (k,) each."""
        ...

    @property
    def node_weights(self) -> Mapping[str, NDArray[np.float64]]:
        """Tributary areas of those vertices, (k,) m^2 each."""
        ...

    @property
    def mesh(self) -> _Mesh:
        """The mesh (vertex coordinates and part names)."""
        ...

    @property
    def assembly(self) -> _Assembly:
        """The assembly (the DOFs of the mesh vertices)."""
        ...

    def clamped_matrices(self) -> tuple[sp.csr_matrix, sp.csr_matrix, NDArray[np.int64]]:
        """K and M of the interior DOFs (the interface clamped), and those DOFs."""
        ...

    def energy_fractions(self, shapes: NDArray[np.float64]) -> NDArray[np.float64]:
        """Share of each part in the strain energy of each shape (ndof, n): (n, nparts)."""
        ...


@dataclass(frozen=True)
class Superelement:
    """A reduced structural model with a 6-DOF boundary at O_P.

    Attributes
    ----------
    mass : (6 + n, 6 + n) ndarray
        Reduced mass matrix, SI (kg, kg m, kg m^2 in the boundary block; the modal block
        is the identity: modes are mass-normalised).
    stiffness : (6 + n, 6 + n) ndarray
        Reduced stiffness, SI. The boundary block is zero for an unconstrained body; the
        modal block is diag(omega_j^2), rad^2/s^2.
    modal_frequencies_hz : (n,) ndarray, Hz
        Fixed-interface (boundary clamped) natural frequencies.
    recovery : dict of str -> (3 k, 6 + n) ndarray
        Physical displacement (m) of the k nodes of a named set, rows x, y, z per node,
        from the reduced coordinates [q_b (m, rad), eta].
    coordinates : dict of str -> (k, 3) ndarray, m
        Node coordinates of each set in {P}.
    weights : dict of str -> (k,) ndarray, m^2
        Tributary area of each node of a surface set (for area-weighted fits).
    cutoff_hz : float
        Modal cut-off used, Hz (0 for a rigid payload).
    part_of_mode : tuple of str
        For each mode the part with the largest strain energy ("" if unknown).

    Examples
    --------
    A rigid payload is a superelement without modes:

    >>> import numpy as np
    >>> from hexiso.core.payload import RigidPayload
    >>> payload = RigidPayload(14.233, [0.0, 0.0, 0.03592], [0.19728, 0.19728, 0.20323])
    >>> rigid = Superelement.from_rigid(payload)
    >>> rigid.n_modes, rigid.size, round(rigid.to_payload().mass, 3)
    (0, 6, 14.233)

    One fixed-interface mode at 100 Hz, its unit modal mass coupled to the boundary's x
    (1 kg effective mass along x):

    >>> M = np.eye(7)
    >>> M[:6, :6] = payload.mass_matrix()
    >>> M[0, 6] = M[6, 0] = 1.0
    >>> K = np.zeros((7, 7))
    >>> K[6, 6] = (2 * np.pi * 100.0) ** 2
    >>> se = Superelement(M, K, np.array([100.0]))
    >>> se.n_modes, se.effective_masses().round(3)
    (1, array([[1., 0., 0., 0., 0., 0.]]))
    """

    mass: NDArray[np.float64]
    stiffness: NDArray[np.float64]
    modal_frequencies_hz: NDArray[np.float64]
    recovery: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    coordinates: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    weights: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    cutoff_hz: float = 0.0
    part_of_mode: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        n = 6 + self.modal_frequencies_hz.size
        if self.mass.shape != (n, n) or self.stiffness.shape != (n, n):
            raise InputError(
                "mass/stiffness",
                (self.mass.shape, self.stiffness.shape),
                f"square matrices of size 6 + n_modes = {n}",
            )
        for name, R in self.recovery.items():
            if R.ndim != 2 or R.shape[1] != n:
                raise InputError(f"recovery.{name}", R.shape, f"a (3k, {n}) matrix")

    def to_arrays(self) -> Arrays:
        """Its fields as named arrays (:func:`hexiso.infra.arrays.pack`; the model cache)."""
        return pack(self)

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, NDArray[np.generic]]) -> Superelement:
        """The superelement of :meth:`to_arrays`."""
        return unpack(cls, arrays)

    @property
    def n_modes(self) -> int:
        """Number of fixed-interface modes kept."""
        return int(self.modal_frequencies_hz.size)

    @property
    def size(self) -> int:
        """Number of reduced coordinates, 6 + n_modes."""
        return 6 + self.n_modes

    @classmethod
    def from_rigid(cls, payload: RigidBody) -> Superelement:
        """The superelement of a rigid payload (no modes).

        Parameters
        ----------
        payload : RigidBody
            Anything with ``mass_matrix()`` returning its (6, 6) mass matrix about O_P
            (a :class:`hexiso.core.payload.RigidPayload`).
        """
        M = np.asarray(payload.mass_matrix(), dtype=float)
        if M.shape != (6, 6):
            raise InputError("payload.mass_matrix()", M.shape, "a (6, 6) matrix")
        return cls(mass=M, stiffness=np.zeros((6, 6)), modal_frequencies_hz=np.zeros(0))

    @classmethod
    def from_telescope(
        cls,
        model: InterfaceModel,
        cutoff_hz: float = 3000.0,
        *,
        solver: str = "auto",
        progress: Callable[[str], None] | None = None,
    ) -> Superelement:
        """Craig-Bampton reduction of a :class:`hexiso.telescope.TelescopeModel`.

        See :func:`craig_bampton`.
        """
        return craig_bampton(model, cutoff_hz, solver=solver, progress=progress)

    def rigid_body_mass_matrix(self) -> NDArray[np.float64]:
        """(6, 6) rigid-body mass matrix about O_P: the boundary block of ``mass``, SI."""
        return np.array(self.mass[:6, :6])

    def modes(self, boundary: Boundary = "free") -> tuple[NDArray[np.float64], NDArray]:
        """Natural frequencies and shapes of the reduced model.

        Parameters
        ----------
        boundary : {"free", "clamped"}
            ``"free"``: the boundary is free (six rigid-body modes at 0 Hz first);
            ``"clamped"``: q_b = 0 (the fixed-interface modes).

        Returns
        -------
        freqs_hz : (k,) ndarray, Hz
        shapes : (6 + n, k) ndarray
            Reduced coordinates of each mode, mass-normalised.
        """
        if boundary == "clamped":
            K, M, sel = self.stiffness[6:, 6:], self.mass[6:, 6:], slice(6, None)
        elif boundary == "free":
            K, M, sel = self.stiffness, self.mass, slice(None)
        else:
            raise InputError("boundary", boundary, "'free' or 'clamped'")
        if K.shape[0] == 0:
            return np.zeros(0), np.zeros((self.size, 0))
        w, v = sla.eigh(0.5 * (K + K.T), 0.5 * (M + M.T))
        f = np.sqrt(np.clip(w, 0.0, None)) / (2 * math.pi)
        shapes = np.zeros((self.size, f.size))
        shapes[sel] = v
        return f, shapes

    def effective_masses(self) -> NDArray[np.float64]:
        """Effective mass of each fixed-interface mode per boundary direction, (n, 6).

        kg for x, y, z, kg m^2 for rx, ry, rz (about O_P); summed over all modes of the
        full model they give the diagonal of the rigid-body mass matrix.
        """
        return np.asarray(self.mass[6:, :6] ** 2)

    def to_payload(self) -> RigidPayload:
        """The rigid-body properties as a :class:`hexiso.core.payload.RigidPayload`."""
        from hexiso.core.frames import mass_properties_from_matrix
        from hexiso.core.payload import RigidPayload

        m, c, I = mass_properties_from_matrix(self.rigid_body_mass_matrix())
        return RigidPayload(mass=m, center_of_mass=c, inertia=I)


def fixed_interface_modes(
    model: InterfaceModel,
    cutoff_hz: float = 3000.0,
    *,
    solver: str = "auto",
    max_modes: int = 400,
    progress: Callable[[str], None] | None = None,
) -> FixedInterfaceModes:
    """The clamped-interface modes of a telescope model below ``cutoff_hz``.

    Returns
    -------
    f : (n,) ndarray, Hz
    Phi_i : (ni, n) ndarray
        Mass-normalised shapes on the interior DOFs (``model.interior_dofs``).
    factor : Factor
        The factorisation of the clamped stiffness (for the constraint modes).
    """
    if not (cutoff_hz > 0 and math.isfinite(cutoff_hz)):
        raise InputError("cutoff_hz", cutoff_hz, "a positive frequency in Hz")
    from hexiso.core.eigen import eigenmodes

    Kc, Mc, _ = model.clamped_matrices()
    f, Phi_i, factor = eigenmodes(
        Kc, Mc, f_max=cutoff_hz, sigma=0.0, solver=solver, max_modes=max_modes, progress=progress
    )
    return f, Phi_i, factor


def craig_bampton(
    model: InterfaceModel,
    cutoff_hz: float = 3000.0,
    *,
    solver: str = "auto",
    max_modes: int = 400,
    progress: Callable[[str], None] | None = None,
    fixed: FixedInterfaceModes | None = None,
) -> Superelement:
    """Craig-Bampton reduction of the telescope at its rigid interface.

    Constraint modes: the static response Psi of the structure to unit motions of the
    boundary (interface face moving rigidly with O_P); fixed-interface modes Phi: the
    clamped modes below ``cutoff_hz``. With u = Psi q_b + Phi eta:
    M_red = [Psi Phi]^T M [Psi Phi], K_red = [Psi Phi]^T K [Psi Phi].

    Parameters
    ----------
    model : InterfaceModel
    cutoff_hz : float
        Keep the fixed-interface modes up to this frequency, Hz (> 0).
    solver : str
        Sparse factorisation (see :func:`hexiso.core.eigen.factorize`).
    max_modes : int
        Cap on the number of modes kept.
    progress : callable, optional
        Receives status strings.
    fixed : tuple, optional
        The :func:`fixed_interface_modes` of the model at ``cutoff_hz``, when computed
        already (they are not computed again).

    Returns
    -------
    Superelement
    """
    if fixed is None:
        fixed = fixed_interface_modes(
            model, cutoff_hz, solver=solver, max_modes=max_modes, progress=progress
        )
    f, Phi_i, factor = fixed
    i = model.interior_dofs
    s, T = model.interface_dofs, model.interface_map
    K, M = model.K, model.M
    # constraint modes: K_ii Psi_i = -K_is T, six right-hand sides on the eigen-solution's factor
    Kis_T = np.ascontiguousarray(K[i][:, s] @ T)
    Psi_i = -np.asarray(factor.solve(Kis_T)).reshape(-1, 6)
    ndof = model.ndof
    Psi = np.zeros((ndof, 6))
    Psi[i] = Psi_i
    Psi[s] = T
    Phi = np.zeros((ndof, f.size))
    Phi[i] = Phi_i
    B = np.hstack([Psi, Phi])
    Mr = B.T @ (M @ B)
    Kr = B.T @ (K @ B)
    n = f.size
    # exact structure: modal block diagonal, no stiffness coupling
    omega2 = (2 * math.pi * f) ** 2
    Kr[6:, 6:] = np.diag(omega2)
    Kr[6:, :6] = 0.0
    Kr[:6, 6:] = 0.0
    # The interface is statically determinate (six DOF of one point): the constraint modes
    # are rigid-body modes, no strain energy, the boundary block is zero (not round-off).
    Kr[:6, :6] = 0.0
    Mr[6:, 6:] = np.eye(n)
    Mr = 0.5 * (Mr + Mr.T)
    Kr = 0.5 * (Kr + Kr.T)
    recovery, coords, weights = _node_sets(model, B)
    parts = tuple(model.energy_fractions(Phi).argmax(axis=1)) if n else ()
    names = tuple(model.mesh.part_names[int(p)] for p in parts)
    return Superelement(
        mass=Mr,
        stiffness=Kr,
        modal_frequencies_hz=f,
        recovery=recovery,
        coordinates=coords,
        weights=weights,
        cutoff_hz=float(cutoff_hz),
        part_of_mode=names,
    )


def _node_sets(
    model: InterfaceModel, B: NDArray[np.float64]
) -> tuple[
    dict[str, NDArray[np.float64]], dict[str, NDArray[np.float64]], dict[str, NDArray[np.float64]]
]:
    """Recovery matrices (3k, 6 + n), coordinates (k, 3) and weights (k,) per node set."""
    recovery, coords, weights = {}, {}, {}
    vd = model.assembly.vertex_dofs
    for name, verts in model.node_sets.items():
        rows = vd[verts].ravel()
        recovery[name] = B[rows]
        coords[name] = model.mesh.nodes[verts]
        weights[name] = model.node_weights[name]
    return recovery, coords, weights


def free_start(
    Mr: sp.spmatrix,
    R: NDArray[np.float64],
    f: NDArray[np.float64],
    Phi_i: NDArray[np.float64],
    n_el: int,
) -> NDArray[np.float64] | None:
    """Craig-Bampton approximations of the first elastic free-free modes of a telescope
    with its interface rigid: the start block of the exact solve (the ``fixed`` argument of
    :meth:`hexiso.telescope.TelescopeModel.free_modes`).

    The Rayleigh-Ritz solution of the rigid-interface model in the Craig-Bampton basis
    B = [[Psi_i, Phi_i], [I, 0]], whose stiffness is diag(0, omega^2) exactly.

    Parameters
    ----------
    Mr : (ni + 6, ni + 6) sparse matrix, kg
        Mass of the rigid-interface model, DOFs [u_i, q_b] (interior, then O_P).
    R : (ni + 6, 6) ndarray
        The constraint modes [Psi_i; I] (m per m, m per rad).
    f : (k,) ndarray, Hz
        Clamped-interface frequencies.
    Phi_i : (ni, k) ndarray
        Their mass-normalised shapes on the interior DOFs.
    n_el : int
        Elastic modes wanted.

    Returns
    -------
    (ni + 6, b) ndarray or None
        The approximations of the first b = min(max(12, n_el), k) elastic modes, or None
        when k < 12 (too few for a block that resolves the multiplicities).
    """
    ni, k = Phi_i.shape
    b = min(max(12, n_el), k)
    if b < 12:
        return None
    B = np.zeros((ni + 6, 6 + k))
    B[:, :6], B[:ni, 6:] = R, Phi_i
    Mb = B.T @ (Mr @ B)
    Kb = np.diag(np.concatenate([np.zeros(6), (2 * math.pi * f) ** 2]))
    _, Y = sla.eigh(Kb, 0.5 * (Mb + Mb.T))
    return np.asarray(B @ Y[:, 6 : 6 + b])
