"""Finite-element assembly with scikit-fem: quadratic tetrahedra, linear elasticity.

Plain functions on arrays. The displacement field is a vector quadratic (P2) field on a
linear-geometry tetrahedral mesh; the mass matrix is consistent. Lumped non-structural
masses join the model through an averaging connection to a face (like Nastran's RBE3):
the lumped body's 6-DOF motion is the area-weighted least-squares rigid-body fit of the
face's nodal displacements, so a rigid motion of the face carries it exactly.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from hexiso.core.frames import rigid_body_basis
from hexiso.errors import InputError
from hexiso.telescope.materials import Material, lame_parameters

__all__ = [
    "Assembly",
    "assemble",
    "lumped_mass_matrix",
    "rigid_body_matrix",
    "rigid_body_modes",
    "surface_weights",
]


def rigid_body_matrix(points: ArrayLike, reference: ArrayLike = (0.0, 0.0, 0.0)) -> NDArray:
    """Rigid-body displacement of points for a 6-DOF motion of a reference point.

    Parameters
    ----------
    points : (n, 3) array_like, m
    reference : (3,) array_like, m

    Returns
    -------
    (3n, 6) ndarray
        Rows ``3i..3i+2`` are A_i = [E3, -skew(p_i - reference)] (docs/theory.md,
        sections 2-3),
        columns x, y, z (m), rx, ry, rz (rad).
    """
    r = np.asarray(points, dtype=float) - np.asarray(reference, dtype=float)
    return rigid_body_basis(r)


@dataclass(frozen=True)
class Assembly:
    """The assembled finite-element model.

    Attributes
    ----------
    basis : skfem.Basis
        The vector P2 basis on the mesh.
    K : (ndof, ndof) scipy.sparse.csr_matrix, N/m
        Stiffness.
    M : (ndof, ndof) scipy.sparse.csr_matrix, kg
        Consistent mass, including the lumped non-structural masses.
    K_parts : tuple of (ndof, ndof) csr_matrix
        Stiffness of each part (their sum is K), for strain energies.
    dof_coords : (ndof, 3) ndarray, m
        Location of each DOF.
    dof_component : (ndof,) ndarray of int
        Displacement component (0 x, 1 y, 2 z) of each DOF.
    vertex_dofs : (nverts, 3) ndarray of int
        The x, y, z DOF of each mesh vertex.
    """

    basis: Any
    K: sp.csr_matrix
    M: sp.csr_matrix
    K_parts: tuple[sp.csr_matrix, ...]
    dof_coords: NDArray[np.float64]
    dof_component: NDArray[np.int64]
    vertex_dofs: NDArray[np.int64]

    @property
    def ndof(self) -> int:
        """Number of degrees of freedom."""
        return int(self.K.shape[0])


def assemble(
    nodes: ArrayLike,
    tets: ArrayLike,
    tet_part: ArrayLike,
    materials: Sequence[Material],
) -> Assembly:
    """Assemble stiffness and consistent mass of a P2 tetrahedral model.

    Parameters
    ----------
    nodes, tets, tet_part : array_like
        The linear-geometry tetrahedral mesh, as the attributes of the same names of
        :class:`~hexiso.telescope.geometry.TelescopeMesh` (vertices (N, 3) in m, vertex
        indices (M, 4), part index of each tetrahedron (M,) into ``materials``).
    materials : sequence of Material
        The material of each part.

    Returns
    -------
    Assembly
    """
    from skfem import Basis, BilinearForm, ElementTetP2, ElementVector, MeshTet
    from skfem.helpers import ddot, dot, sym_grad, trace
    from skfem.helpers import eye as skeye

    p = np.asarray(nodes, dtype=float)
    t = np.asarray(tets, dtype=np.int64)
    parts = np.asarray(tet_part, dtype=np.int64)
    if parts.shape[0] != t.shape[0]:
        raise InputError("tet_part", parts.shape, f"one part index per tetrahedron ({t.shape[0]})")
    if parts.size and (parts.min() < 0 or parts.max() >= len(materials)):
        raise InputError(
            "tet_part", (int(parts.min()), int(parts.max())), f"indices in 0..{len(materials) - 1}"
        )
    mesh = MeshTet(p.T.copy(), t.T.copy())
    elem = ElementVector(ElementTetP2())
    full = Basis(mesh, elem, intorder=4)
    ndof = full.N

    @BilinearForm
    def stiffness(u: Any, v: Any, w: Any) -> Any:
        eu, ev = sym_grad(u), sym_grad(v)
        return w.lam * trace(eu) * trace(ev) + 2.0 * w.mu * ddot(eu, ev)

    @BilinearForm
    def mass(u: Any, v: Any, w: Any) -> Any:
        return w.rho * dot(u, v)

    del skeye
    K_parts = []
    M = sp.csr_matrix((ndof, ndof))
    for i, mat in enumerate(materials):
        idx = np.nonzero(parts == i)[0]
        if idx.size == 0:
            K_parts.append(sp.csr_matrix((ndof, ndof)))
            continue
        lam, mu = lame_parameters(mat)
        bk = Basis(mesh, elem, intorder=2, elements=idx, dofs=full.dofs)
        bm = Basis(mesh, elem, intorder=4, elements=idx, dofs=full.dofs)
        Kp = stiffness.assemble(bk, lam=lam, mu=mu).tocsr()
        K_parts.append(Kp)
        M = M + mass.assemble(bm, rho=mat.rho).tocsr()
    K = sp.csr_matrix((ndof, ndof))
    for Kp in K_parts:
        K = K + Kp
    comp = np.empty(ndof, dtype=np.int64)
    for c in range(3):
        comp[full.nodal_dofs[c]] = c
        comp[full.edge_dofs[c]] = c
    return Assembly(
        basis=full,
        K=_symmetrize(K),
        M=_symmetrize(M),
        K_parts=tuple(K_parts),
        dof_coords=np.asarray(full.doflocs.T, dtype=float),
        dof_component=comp,
        vertex_dofs=np.asarray(full.nodal_dofs.T, dtype=np.int64),
    )


def _symmetrize(A: sp.spmatrix) -> sp.csr_matrix:
    return sp.csr_matrix(0.5 * (A + A.T))


def rigid_body_modes(assembly: Assembly, reference: ArrayLike = (0.0, 0.0, 0.0)) -> NDArray:
    """The six rigid-body displacement fields about a reference point, (ndof, 6).

    Columns: unit translation x, y, z (m) and unit small rotation about x, y, z (rad)
    of the reference point.
    """
    A = rigid_body_matrix(assembly.dof_coords, reference).reshape(-1, 3, 6)
    return A[np.arange(assembly.ndof), assembly.dof_component, :]


def surface_weights(
    nodes: ArrayLike, triangles: ArrayLike
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Vertices of a triangulated surface and their tributary areas.

    Parameters
    ----------
    nodes : (N, 3) array_like, m
    triangles : (K, 3) array_like of int

    Returns
    -------
    vertices : (n,) ndarray of int
        The distinct vertex indices, sorted.
    weights : (n,) ndarray, m^2
        One third of the area of every triangle touching the vertex; they sum to the area.
    """
    p = np.asarray(nodes, dtype=float)
    tri = np.asarray(triangles, dtype=np.int64)
    a = 0.5 * np.linalg.norm(
        np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]]), axis=1
    )
    verts, inv = np.unique(tri.ravel(), return_inverse=True)
    w = np.bincount(inv, weights=np.repeat(a / 3.0, 3), minlength=verts.size)
    return np.asarray(verts, dtype=np.int64), np.asarray(w, dtype=float)


def lumped_mass_matrix(
    assembly: Assembly,
    face_vertices: ArrayLike,
    face_weights: ArrayLike,
    mass: float,
    center: ArrayLike,
    inertia: ArrayLike = (0.0, 0.0, 0.0),
) -> sp.csr_matrix:
    """Mass matrix of a lumped body connected to a face by an averaging (RBE3-like) element.

    The body's motion (6 DOF about its centre) is the weighted least-squares rigid-body
    fit of the face vertices' displacements, q = W u_face; its mass matrix enters as
    W^T M_body W. Because W A = E6 for rigid motions, its rigid-body mass properties are
    exact.

    Parameters
    ----------
    assembly : Assembly
    face_vertices : (n,) array_like of int
        Mesh vertex indices of the face (at least three, not collinear).
    face_weights : (n,) array_like, m^2
        Weights (tributary areas).
    mass : float
        kg.
    center : (3,) array_like
        The body's centre of mass, m.
    inertia : (3,) or (3, 3) array_like
        Its inertia about its centre of mass, kg m^2.

    Returns
    -------
    (ndof, ndof) csr_matrix, kg
    """
    v = np.asarray(face_vertices, dtype=np.int64)
    w = np.asarray(face_weights, dtype=float)
    xyz = np.asarray(assembly.basis.mesh.p.T[v], dtype=float)
    A = rigid_body_matrix(xyz, center)  # (3n, 6)
    wr = np.repeat(w, 3)
    N = A.T @ (wr[:, None] * A)
    W = np.linalg.solve(N, (wr[:, None] * A).T)  # (6, 3n)
    I = np.asarray(inertia, dtype=float)
    Mb = np.zeros((6, 6))
    Mb[:3, :3] = mass * np.eye(3)
    Mb[3:, 3:] = np.diag(I) if I.ndim == 1 else I
    Mf = W.T @ Mb @ W
    dofs = assembly.vertex_dofs[v].ravel()
    rows = np.repeat(dofs, dofs.size)
    cols = np.tile(dofs, dofs.size)
    n = assembly.ndof
    return sp.csr_matrix((Mf.ravel(), (rows, cols)), shape=(n, n))
