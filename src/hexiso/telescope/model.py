"""The telescope finite-element model: build, mass properties, modes, export.

>>> from hexiso.telescope import build_telescope        # doctest: +SKIP
>>> model = build_telescope(mesh_size=0.05)             # doctest: +SKIP
>>> model.mass_properties().mass                         # doctest: +SKIP
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal, overload

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from hexiso.core import frames
from hexiso.core.eigen import Factor, deflated_modes, eigenmodes, factorize
from hexiso.core.frames import rigid_mass_matrix
from hexiso.errors import InputError
from hexiso.infra.arrays import Arrays, nest, pack, part, unpack
from hexiso.reference import REFERENCE_PAYLOAD as _REFERENCE
from hexiso.telescope import fem
from hexiso.telescope.design import TelescopeDesign, default_design
from hexiso.telescope.geometry import TelescopeMesh, mesh_telescope

if TYPE_CHECKING:
    from skfem import Basis

    from hexiso.core.payload import RigidPayload

__all__ = [
    "REFERENCE_PAYLOAD",
    "MassProperties",
    "Modes",
    "TelescopeModel",
    "build_telescope",
]

Progress = Callable[[str], None]

#: The note's reference payload (:data:`hexiso.reference.REFERENCE_PAYLOAD`) in the form
#: the telescope checks use: mass kg, inertia about the CoM kg m^2 (Ixx, Iyy, Izz), CoM
#: height above the payload joint plane m.
REFERENCE_PAYLOAD: dict[str, Any] = {
    "mass": _REFERENCE["mass"],
    "inertia": tuple(_REFERENCE["inertia"]),
    "com_height": _REFERENCE["center_of_mass"][2],
}

#: Node sets recovered by the superelement.
NODE_SETS: tuple[str, ...] = ("m1_surface", "m2_surface", "detector")


@dataclass(frozen=True)
class MassProperties:
    """Rigid-body mass properties.

    Attributes
    ----------
    mass : float, kg
    center_of_mass : (3,) ndarray, m, in {P}
    inertia : (3, 3) ndarray, kg m^2, about the CoM, axes of {P}
    """

    mass: float
    center_of_mass: NDArray[np.float64]
    inertia: NDArray[np.float64]

    def as_payload(self) -> RigidPayload:
        """The same properties as a :class:`hexiso.core.payload.RigidPayload`."""
        from hexiso.core.payload import RigidPayload

        return RigidPayload(
            mass=self.mass, center_of_mass=self.center_of_mass, inertia=self.inertia
        )

    def mass_matrix(self) -> NDArray[np.float64]:
        """(6, 6) rigid-body mass matrix about O_P, kg, kg m, kg m^2.

        See docs/theory.md, sections 2-3.
        """
        return rigid_mass_matrix(self.mass, self.center_of_mass, self.inertia)


@dataclass(frozen=True)
class Modes:
    """Normal modes of the telescope.

    Attributes
    ----------
    frequencies_hz : (n,) ndarray, Hz
    shapes : (ndof, n) ndarray
        Mass-normalised mode shapes (m per sqrt(kg)).
    energy_fraction : (n, nparts) ndarray
        Share of each part in each mode's strain energy (rows sum to 1).
    part_names : tuple of str
    effective_mass : (n, 6) ndarray or None
        Effective mass per direction x, y, z (kg) and rx, ry, rz (kg m^2) about O_P,
        for modes with the interface clamped.
    boundary : str
        ``"clamped"`` or ``"free"``.
    """

    frequencies_hz: NDArray[np.float64]
    shapes: NDArray[np.float64]
    energy_fraction: NDArray[np.float64]
    part_names: tuple[str, ...]
    effective_mass: NDArray[np.float64] | None
    boundary: str

    @property
    def dominant_parts(self) -> list[str]:
        """For each mode the part with the largest strain energy."""
        return [self.part_names[int(i)] for i in np.argmax(self.energy_fraction, axis=1)]

    def to_arrays(self) -> Arrays:
        """Its fields as named arrays (:func:`hexiso.infra.arrays.pack`; the model cache)."""
        return pack(self)

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, NDArray[np.generic]]) -> Modes:
        """The modes of :meth:`to_arrays`."""
        return unpack(cls, arrays)


@dataclass(frozen=True)
class TelescopeModel:
    """The assembled finite-element model of a telescope, in {P}.

    Attributes
    ----------
    design : TelescopeDesign
    mesh : TelescopeMesh
    assembly : fem.Assembly
        K (N/m), M (kg) of the structure.
    M : (ndof, ndof) csr_matrix, kg
        Mass including the lumped non-structural masses.
    interface_dofs : (ns,) ndarray of int
        DOFs of the interface face (all of them, vertex and mid-edge).
    interface_map : (ns, 6) ndarray
        Rigid (RBE2-like) connection: u[interface_dofs] = interface_map @ q_b, q_b the
        6-DOF motion of O_P.
    node_sets : dict of str -> (n,) ndarray of int
        Mesh vertices of the M1 and M2 reflecting faces and the detector face.
    node_weights : dict of str -> (n,) ndarray, m^2
        Tributary areas of those vertices.
    seconds : dict of str -> float
        Wall time per stage (not part of the model: no comparison or content digest
        reads it).
    """

    design: TelescopeDesign
    mesh: TelescopeMesh
    assembly: fem.Assembly
    M: sp.csr_matrix
    interface_dofs: NDArray[np.int64]
    interface_map: NDArray[np.float64]
    node_sets: dict[str, NDArray[np.int64]]
    node_weights: dict[str, NDArray[np.float64]]
    seconds: dict[str, float] = field(default_factory=dict, compare=False)

    def to_arrays(self) -> Arrays:
        """The model as named arrays, all but its design (the cache key holds it) and its
        timings (the model cache; :func:`hexiso.infra.arrays.pack`)."""
        return {
            **nest("mesh", self.mesh.to_arrays()),
            **nest("assembly", self.assembly.to_arrays()),
            **pack(self, skip=("design", "mesh", "assembly", "seconds")),
        }

    @classmethod
    def from_arrays(
        cls, arrays: Mapping[str, NDArray[np.generic]], design: TelescopeDesign, seconds: float
    ) -> TelescopeModel:
        """The model of :meth:`to_arrays` for ``design``, read in ``seconds`` (its
        assembly without a basis)."""
        return unpack(
            cls,
            arrays,
            design=design,
            mesh=TelescopeMesh.from_arrays(part("mesh", arrays)),
            assembly=fem.Assembly.from_arrays(part("assembly", arrays)),
            seconds={"cache": seconds},
        )

    @property
    def K(self) -> sp.csr_matrix:
        """Stiffness, (ndof, ndof) N/m."""
        return self.assembly.K

    @property
    def ndof(self) -> int:
        """Number of DOFs of the unconstrained structure."""
        return self.assembly.ndof

    @property
    def interior_dofs(self) -> NDArray[np.int64]:
        """DOFs not on the interface face."""
        mask = np.ones(self.ndof, dtype=bool)
        mask[self.interface_dofs] = False
        return np.nonzero(mask)[0]

    def rigid_body_mass_matrix(self) -> NDArray[np.float64]:
        """(6, 6) rigid-body mass matrix about O_P from the FE mass matrix, SI."""
        Phi = fem.rigid_body_modes(self.assembly)
        M6 = Phi.T @ (self.M @ Phi)
        return np.asarray(0.5 * (M6 + M6.T))

    @property
    def interface_height(self) -> float:
        """z of the interface plane in the model frame {P}, m (the mean z of its vertices).

        The interface plane (the bottom face of the support ring) is the frame's origin
        plane by construction, so this is 0 up to round-off; it is measured on the mesh.
        """
        tri = self.mesh.surfaces["interface"]
        return float(np.mean(self.mesh.nodes[np.unique(tri), 2]))

    def mass_properties(self) -> MassProperties:
        """Mass, CoM (in {P}) and inertia about the CoM from the FE model."""
        m, c, I = frames.mass_properties_from_matrix(self.rigid_body_mass_matrix())
        return MassProperties(m, c, I)

    def part_masses(self) -> dict[str, float]:
        """Structural mass of each part and each lumped mass, kg."""
        out: dict[str, float] = {}
        p, t = self.mesh.nodes, self.mesh.tets
        X = p[t]
        vol = (
            np.abs(
                np.einsum(
                    "ij,ij->i", X[:, 1] - X[:, 0], np.cross(X[:, 2] - X[:, 0], X[:, 3] - X[:, 0])
                )
            )
            / 6.0
        )
        for i, name in enumerate(self.mesh.part_names):
            rho = self.design.material_of(name).rho
            out[name] = float(vol[self.mesh.tet_part == i].sum() * rho)
        for nsm in self.design.nonstructural_masses():
            out[nsm.name] = nsm.mass
        return out

    def mass_budget_markdown(self) -> str:
        """The mass budget and the mass properties against the reference, as Markdown.

        Returns
        -------
        str
            Two tables: the mass of each part and lumped mass (kg), and mass, inertia
            about the CoM and CoM height against :data:`REFERENCE_PAYLOAD`.
        """
        budget = self.part_masses()
        lines = ["| item | kg |", "| --- | --- |"]
        lines += [f"| {name.replace('_', ' ')} | {m:.3f} |" for name, m in budget.items()]
        mp = self.mass_properties()
        lines.append(f"| **total (FE)** | **{mp.mass:.3f}** |")
        ref = REFERENCE_PAYLOAD
        I = np.diag(mp.inertia)
        rows = [
            ("mass, kg", mp.mass, ref["mass"]),
            ("I_xx about CoM, kg m^2", I[0], ref["inertia"][0]),
            ("I_yy about CoM, kg m^2", I[1], ref["inertia"][1]),
            ("I_zz about CoM, kg m^2", I[2], ref["inertia"][2]),
        ]
        lines += ["", "| property | hexiso | reference | difference |", "| --- | --- | --- | --- |"]
        lines += [f"| {k} | {v:.5g} | {r:.5g} | {100 * (v / r - 1):+.2f}% |" for k, v, r in rows]
        h = float(mp.center_of_mass[2])
        lines.append(
            f"| CoM height above the interface, mm | {1e3 * h:.2f} | "
            f"{1e3 * ref['com_height']:.2f} | {1e3 * (h - ref['com_height']):+.2f} mm |"
        )
        return "\n".join(lines)

    # modes -------------------------------------------------------------------------
    def clamped_matrices(self) -> tuple[sp.csr_matrix, sp.csr_matrix, NDArray[np.int64]]:
        """K and M with the interface face fixed (interior DOFs only) and those DOFs."""
        i = self.interior_dofs
        K = self.K[i][:, i].tocsr()
        M = self.M[i][:, i].tocsr()
        return K, M, i

    def rigid_interface_matrices(self) -> tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix]:
        """K, M with the interface face tied rigidly to O_P (RBE2-like).

        Returns
        -------
        K, M : (ni + 6, ni + 6) csr_matrix
            DOFs: the interior DOFs, then x, y, z, rx, ry, rz of O_P.
        P : (ndof, ni + 6) csr_matrix
            u = P @ [u_i, q_b].
        """
        i, s = self.interior_dofs, self.interface_dofs
        ni = i.size
        P = sp.lil_matrix((self.ndof, ni + 6))
        P = sp.csr_matrix(
            (np.ones(ni), (i, np.arange(ni))), shape=(self.ndof, ni + 6)
        ) + sp.csr_matrix(
            (self.interface_map.ravel(), (np.repeat(s, 6), np.tile(np.arange(ni, ni + 6), s.size))),
            shape=(self.ndof, ni + 6),
        )
        P = sp.csr_matrix(P)
        K = (P.T @ self.K @ P).tocsr()
        M = (P.T @ self.M @ P).tocsr()
        return sp.csr_matrix(0.5 * (K + K.T)), sp.csr_matrix(0.5 * (M + M.T)), P

    @overload
    def clamped_modes(
        self,
        n_modes: int | None = None,
        *,
        f_max: float | None = None,
        solver: str = "auto",
        progress: Progress | None = None,
        return_factor: Literal[False] = False,
    ) -> Modes: ...

    @overload
    def clamped_modes(
        self,
        n_modes: int | None = None,
        *,
        f_max: float | None = None,
        solver: str = "auto",
        progress: Progress | None = None,
        return_factor: Literal[True],
    ) -> tuple[Modes, Factor]: ...

    def clamped_modes(
        self,
        n_modes: int | None = None,
        *,
        f_max: float | None = None,
        solver: str = "auto",
        progress: Progress | None = None,
        return_factor: bool = False,
    ) -> Modes | tuple[Modes, Factor]:
        """Modes with the interface face clamped (the "no isolator" case).

        Parameters
        ----------
        n_modes : int, optional
            Number of modes (default 12 when ``f_max`` is not given).
        f_max : float, optional
            Or all modes up to this frequency, Hz.
        solver : str
            See :func:`hexiso.core.eigen.factorize`.
        return_factor : bool
            Also return the factorisation of the clamped K (for static solves).

        Returns
        -------
        Modes, or (Modes, Factor) with ``return_factor``
        """
        if n_modes is None and f_max is None:
            n_modes = 12
        Kc, Mc, _ = self.clamped_matrices()
        f, v, factor = eigenmodes(
            Kc, Mc, n_modes=n_modes, f_max=f_max, sigma=0.0, solver=solver, progress=progress
        )
        modes = self.clamped_modes_from(f, v)
        return (modes, factor) if return_factor else modes

    def clamped_modes_from(self, f: NDArray[np.float64], v: NDArray[np.float64]) -> Modes:
        """The clamped-interface :class:`Modes` of solved eigenpairs.

        Parameters
        ----------
        f : (n,) ndarray, Hz
        v : (ni, n) ndarray
            Mass-normalised shapes on :attr:`interior_dofs`.
        """
        shapes = np.zeros((self.ndof, f.size))
        shapes[self.interior_dofs] = v
        Phi_rb = fem.rigid_body_modes(self.assembly)
        gamma = shapes.T @ (self.M @ Phi_rb)  # participation, (n, 6)
        return Modes(
            f, shapes, self.energy_fractions(shapes), self.mesh.part_names, gamma**2, "clamped"
        )

    def free_modes(
        self,
        n_modes: int | None = None,
        *,
        f_max: float | None = None,
        rigid_interface: bool = True,
        solver: str = "auto",
        progress: Progress | None = None,
        method: str = "deflated",
        clamped_factor: Factor | None = None,
        fixed: tuple[NDArray[np.float64], NDArray[np.float64], Factor] | None = None,
    ) -> Modes:
        """Free-free modes (six rigid-body modes near 0 Hz first).

        Parameters
        ----------
        n_modes : int, optional
            Number of modes including the six rigid ones (default 18).
        f_max : float, optional
            Or all modes up to this frequency, Hz.
        rigid_interface : bool
            Tie the interface face rigidly (RBE2) as the payload platform does.
        method : {"deflated", "shift-invert"}
            With the rigid interface, ``"deflated"``: the elastic modes through the
            flexibility of the clamped interior (:func:`hexiso.core.eigen.deflated_modes`:
            the clamped factorisation, the six constraint modes, no factorisation of the
            rigid-interface model), the rigid-body modes from the constraint modes;
            ``"shift-invert"``: shift-invert of K - sigma M of the rigid-interface model,
            sigma = -(2 pi 10 Hz)^2, the general solve (always so for the free interface).
        clamped_factor : Factor, optional
            The factorisation of the clamped stiffness (:meth:`clamped_factor`) to reuse
            (``"deflated"`` only).
        fixed : tuple, optional
            Or the clamped-interface modes with it, (f, Phi_i, factor) of
            :func:`hexiso.structure.superelement.fixed_interface_modes`: the Lanczos starts
            from the Craig-Bampton approximations of the modes (the same modes to
            round-off, in half the blocks of a random start; ``n_modes`` only).

        Returns
        -------
        Modes
            Shapes (ndof, n) on every DOF, mass-normalised; ``boundary`` ``"free"``.
        """
        if n_modes is None and f_max is None:
            n_modes = 18
        if method not in ("deflated", "shift-invert"):
            raise InputError("method", method, "'deflated' or 'shift-invert'")
        if rigid_interface and method == "deflated":
            if fixed is not None:
                return self._free_modes_deflated(n_modes, f_max, fixed[2], progress, fixed[:2])
            factor = clamped_factor if clamped_factor is not None else self.clamped_factor(solver)
            return self._free_modes_deflated(n_modes, f_max, factor, progress, None)
        if rigid_interface:
            K, M, P = self.rigid_interface_matrices()
        else:
            K, M, P = self.K, self.M, sp.identity(self.ndof, format="csr")
        # shift below zero: K - sigma M is positive definite
        f_ref = 1.0
        sigma = -((2 * math.pi * f_ref) ** 2) * 100.0
        f, v, _ = eigenmodes(
            K,
            M,
            n_modes=n_modes,
            f_max=f_max,
            sigma=sigma,
            solver=solver,
            progress=progress,
            tol=1e-12,
        )
        shapes = np.asarray(P @ v)
        return Modes(f, shapes, self.energy_fractions(shapes), self.mesh.part_names, None, "free")

    def _free_modes_deflated(
        self,
        n_modes: int | None,
        f_max: float | None,
        factor: Factor,
        progress: Progress | None,
        fixed: tuple[NDArray[np.float64], NDArray[np.float64]] | None,
    ) -> Modes:
        """:meth:`free_modes` with the rigid interface by the ``"deflated"`` method.

        The DOFs of the rigid-interface model are [u_i, q_b] (interior, then O_P); its mass
        M_r = P^T M P is assembled by blocks, its rigid-body modes are [Psi_i; I_6], Psi_i
        the constraint modes -K_ii^-1 K_is T (six solves with ``factor``, of K_ii). Those
        six are returned M-orthonormal, rotated to the Ritz pairs of K in their span (the
        eigenvalues round-off, about 1e-3 Hz), then the elastic modes (started from
        :func:`~hexiso.structure.superelement.free_start` of ``fixed``, (f, Phi_i), if
        given).
        """
        from hexiso.structure.superelement import free_start

        i, s, T = self.interior_dofs, self.interface_dofs, self.interface_map
        ni = i.size
        K, M = self.K, self.M
        MisT = sp.csr_matrix(M[i][:, s] @ T)
        Mbb = sp.csr_matrix(T.T @ (M[s][:, s] @ T))
        Mr = sp.csr_matrix(sp.bmat([[M[i][:, i], MisT], [MisT.T, Mbb]], format="csr"))
        Mr = sp.csr_matrix(0.5 * (Mr + Mr.T))
        Psi_i = -np.asarray(factor.solve(np.ascontiguousarray(K[i][:, s] @ T))).reshape(ni, 6)
        R = np.vstack([Psi_i, np.eye(6)])

        def full(v: NDArray[np.float64]) -> NDArray[np.float64]:
            u = np.zeros((self.ndof, v.shape[1]))
            u[i], u[s] = v[:ni], T @ v[ni:]
            return u

        G = R.T @ (Mr @ R)
        L = np.linalg.cholesky(0.5 * (G + G.T))
        U_rb = full(np.asarray(np.linalg.solve(L, R.T).T, dtype=float))  # M-orthonormal
        K6 = U_rb.T @ (K @ U_rb)
        w, Q = np.linalg.eigh(0.5 * (K6 + K6.T))
        f = np.sqrt(np.clip(w, 0.0, None)) / (2 * math.pi)
        shapes = U_rb @ Q
        n_el = None if n_modes is None else n_modes - 6
        if n_el is not None and n_el <= 0:
            f, shapes = f[: max(n_modes or 0, 0)], shapes[:, : max(n_modes or 0, 0)]
        else:
            start = None if fixed is None or n_el is None else free_start(Mr, R, *fixed, n_el)
            f_el, v_el = deflated_modes(
                Mr, factor, R, n_modes=n_el, f_max=f_max, progress=progress, start=start
            )
            f, shapes = np.concatenate([f, f_el]), np.hstack([shapes, full(v_el)])
        return Modes(f, shapes, self.energy_fractions(shapes), self.mesh.part_names, None, "free")

    def energy_fractions(self, shapes: NDArray[np.float64]) -> NDArray[np.float64]:
        """Share of each part in each mode's strain energy, (n, nparts)."""
        E = np.stack(
            [np.einsum("ij,ij->j", shapes, Kp @ shapes) for Kp in self.assembly.K_parts],
            axis=1,
        )
        E = np.clip(E, 0.0, None)
        tot = E.sum(axis=1, keepdims=True)
        tot[tot == 0] = 1.0
        return np.asarray(E / tot)

    def clamped_factor(self, solver: str = "auto") -> Factor:
        """Factorisation of the clamped stiffness (interior DOFs)."""
        Kc, _, _ = self.clamped_matrices()
        return factorize(Kc, solver)


def _facet_dofs(basis: Basis, triangles: NDArray[np.int64]) -> NDArray[np.int64]:
    """All DOFs (vertex and mid-edge), (n,), on boundary triangles (K, 3) of the mesh."""
    facets = np.sort(np.asarray(basis.mesh.facets), axis=0)  # (3, nf)
    tri = np.sort(triangles, axis=1)
    n = int(basis.mesh.p.shape[1])
    key_f = (facets[0].astype(np.int64) * n + facets[1]) * n + facets[2]
    key_t = (tri[:, 0].astype(np.int64) * n + tri[:, 1]) * n + tri[:, 2]
    order = np.argsort(key_f)
    pos = np.searchsorted(key_f[order], key_t)
    pos = np.clip(pos, 0, key_f.size - 1)
    idx = order[pos]
    if np.any(key_f[idx] != key_t):
        raise InputError("surface", "interface", "triangles that are faces of the mesh")
    return np.unique(np.asarray(basis.get_dofs(facets=idx).flatten(), dtype=np.int64))


def build_telescope(
    design: TelescopeDesign | None = None,
    mesh_size: float | None = None,
    *,
    progress: Progress | None = None,
    mesh: TelescopeMesh | None = None,
) -> TelescopeModel:
    """Mesh and assemble a telescope.

    Parameters
    ----------
    design : TelescopeDesign, optional
        Default: :func:`~hexiso.telescope.design.default_design`.
    mesh_size : float, optional
        Global element size, m (default ``design.mesh_size``).
    progress : callable, optional
        Receives status strings (nothing is printed otherwise).
    mesh : TelescopeMesh, optional
        A mesh to reuse instead of meshing.

    Returns
    -------
    TelescopeModel
    """
    d = design if design is not None else default_design()
    say = progress or (lambda s: None)
    seconds: dict[str, float] = {}
    t0 = time.perf_counter()
    if mesh is None:
        mesh = mesh_telescope(d, mesh_size, progress=progress)
    seconds["mesh"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    say(f"assembling {mesh.tets.shape[0]} quadratic tetrahedra")
    asm = fem.assemble(
        mesh.nodes, mesh.tets, mesh.tet_part, [d.material_of(p) for p in mesh.part_names]
    )
    M = asm.M
    for nsm in d.nonstructural_masses():
        if nsm.mass == 0:
            continue
        v, w = fem.surface_weights(mesh.nodes, mesh.surfaces[nsm.face])
        M = M + fem.lumped_mass_matrix(asm, v, w, nsm.mass, nsm.center, nsm.inertia)
    M = sp.csr_matrix(0.5 * (M + M.T))
    s = _facet_dofs(asm.require_basis(), mesh.surfaces["interface"])
    T = fem.rigid_body_matrix(asm.dof_coords[s], (0.0, 0.0, 0.0)).reshape(-1, 3, 6)
    T = T[np.arange(s.size), asm.dof_component[s], :]
    node_sets, weights = {}, {}
    for name in NODE_SETS:
        v, w = fem.surface_weights(mesh.nodes, mesh.surfaces[name])
        node_sets[name], weights[name] = v, w
    seconds["assembly"] = time.perf_counter() - t0
    return TelescopeModel(d, mesh, asm, M, s, T, node_sets, weights, seconds)
