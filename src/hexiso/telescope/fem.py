"""Finite-element assembly with scikit-fem: quadratic tetrahedra, linear elasticity.

Plain functions on arrays. The displacement field is a vector quadratic (P2) field on a
linear-geometry tetrahedral mesh; the mass matrix is consistent. Lumped non-structural
masses join the model through an averaging connection to a face (like Nastran's RBE3):
the lumped body's 6-DOF motion is the area-weighted least-squares rigid-body fit of the
face's nodal displacements, so a rigid motion of the face carries it exactly.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray

from hexiso.core.frames import rigid_body_basis
from hexiso.errors import InputError
from hexiso.infra.arrays import Arrays, pack, unpack
from hexiso.telescope.materials import Material, lame_parameters

if TYPE_CHECKING:
    from skfem import Basis
    from skfem.assembly.form.form import FormExtraParams
    from skfem.element import DiscreteField

__all__ = [
    "Assembly",
    "assemble",
    "assemble_baseline",
    "lumped_mass_matrix",
    "p2_element_matrices",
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
    basis : skfem.Basis or None
        The vector P2 basis on the mesh: its DOF maps, DOF locations and mesh (built
        with one quadrature point by :func:`assemble`, four by :func:`assemble_baseline`);
        None for a model read from the model cache. Not part of the model's content
        (``compare=False``): what it holds is in the mesh and the fields below.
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

    basis: Basis | None = field(compare=False)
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

    def require_basis(self) -> Basis:
        """The basis (:attr:`basis`), which an assembly read from the model cache lacks.

        Raises
        ------
        InputError
            For an assembly without a basis.
        """
        if self.basis is None:
            raise InputError(
                "assembly.basis",
                None,
                "the basis of an assembly built by assemble (one read from the model cache "
                "has none)",
            )
        return self.basis

    def to_arrays(self) -> Arrays:
        """Its fields but the basis as named arrays (:func:`hexiso.infra.arrays.pack`)."""
        return pack(self, skip=("basis",))

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, NDArray[np.generic]]) -> Assembly:
        """The assembly of :meth:`to_arrays`, without a basis (``basis`` None)."""
        return unpack(cls, arrays, basis=None)


def assemble(
    nodes: ArrayLike,
    tets: ArrayLike,
    tet_part: ArrayLike,
    materials: Sequence[Material],
) -> Assembly:
    """Assemble stiffness and consistent mass of a P2 tetrahedral model.

    A direct numpy kernel vectorised over the elements (:func:`p2_element_matrices`):
    the gradients of the ten quadratic shape functions at the quadrature points of every
    tetrahedron, the element matrices by batched products, then one sparse build per
    matrix. The DOF numbering is scikit-fem's (the ``basis`` of the result); the matrices
    equal those of :func:`assemble_baseline` (scikit-fem's form assembly) to round-off.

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
    from skfem import Basis, ElementTetP2, ElementVector, MeshTet
    from skfem.assembly import Dofs

    p, t, parts = _checked_mesh(nodes, tets, tet_part, materials)
    mesh = MeshTet(p.T.copy(), t.T.copy())
    elem = ElementVector(ElementTetP2())
    dofs = Dofs(mesh, elem)
    # the basis is kept for its DOF maps and locations only: one quadrature point suffices
    basis = Basis(mesh, elem, intorder=1, dofs=dofs)
    ndof = basis.N
    lame = np.array([lame_parameters(m) for m in materials], dtype=float).reshape(-1, 2)[parts]
    rho = np.array([m.rho for m in materials], dtype=float)[parts]
    Ke, Me = p2_element_matrices(p, t, lame[:, 0], lame[:, 1])
    edofs = np.ascontiguousarray(dofs.element_dofs.T)  # (M, 30): local DOF 3 i + c
    K_parts = []
    for i in range(len(materials)):
        idx = np.nonzero(parts == i)[0]
        K_parts.append(_sparse_from_elements(Ke[idx], edofs[idx], ndof))
    # the mass couples equal components only: (M, 10, 10) per component
    M = _sparse_from_elements(Me * rho[:, None, None], edofs, ndof, component_blocks=True)
    K = _sum_csr(K_parts, ndof)
    return _assembly(basis, K, M, K_parts)


def assemble_baseline(
    nodes: ArrayLike,
    tets: ArrayLike,
    tet_part: ArrayLike,
    materials: Sequence[Material],
) -> Assembly:
    """The same model as :func:`assemble` through scikit-fem's form assembly.

    The previous code path (two quadrature bases per part, ``BilinearForm.assemble``),
    kept as the reference of the direct kernel in the tests and in
    ``benchmarks/assembly.py``. Parameters and result as :func:`assemble`.
    """
    from skfem import Basis, BilinearForm, ElementTetP2, ElementVector, MeshTet
    from skfem.helpers import ddot, dot, sym_grad, trace

    p, t, parts = _checked_mesh(nodes, tets, tet_part, materials)
    mesh = MeshTet(p.T.copy(), t.T.copy())
    elem = ElementVector(ElementTetP2())
    full = Basis(mesh, elem, intorder=4)
    ndof = full.N

    @BilinearForm
    def stiffness(u: DiscreteField, v: DiscreteField, w: FormExtraParams) -> NDArray[np.float64]:
        eu, ev = sym_grad(u), sym_grad(v)
        return w.lam * trace(eu) * trace(ev) + 2.0 * w.mu * ddot(eu, ev)

    @BilinearForm
    def mass(u: DiscreteField, v: DiscreteField, w: FormExtraParams) -> NDArray[np.float64]:
        return w.rho * dot(u, v)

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
    return _assembly(full, K, M, K_parts)


def _checked_mesh(
    nodes: ArrayLike, tets: ArrayLike, tet_part: ArrayLike, materials: Sequence[Material]
) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """Vertices (N, 3), tetrahedra (M, 4) and part indices (M,) as arrays, checked."""
    p = np.asarray(nodes, dtype=float)
    t = np.asarray(tets, dtype=np.int64)
    parts = np.asarray(tet_part, dtype=np.int64)
    if parts.shape[0] != t.shape[0]:
        raise InputError("tet_part", parts.shape, f"one part index per tetrahedron ({t.shape[0]})")
    if parts.size and (parts.min() < 0 or parts.max() >= len(materials)):
        raise InputError(
            "tet_part", (int(parts.min()), int(parts.max())), f"indices in 0..{len(materials) - 1}"
        )
    return p, t, parts


def _assembly(
    basis: Basis, K: sp.spmatrix, M: sp.spmatrix, K_parts: Sequence[sp.csr_matrix]
) -> Assembly:
    """The :class:`Assembly` of summed matrices on a vector P2 basis (K, M symmetrised)."""
    ndof = basis.N
    comp = np.empty(ndof, dtype=np.int64)
    for c in range(3):
        comp[basis.nodal_dofs[c]] = c
        comp[basis.edge_dofs[c]] = c
    return Assembly(
        basis=basis,
        K=_symmetrize(K),
        M=_symmetrize(M),
        K_parts=tuple(K_parts),
        dof_coords=np.asarray(basis.doflocs.T, dtype=float),
        dof_component=comp,
        vertex_dofs=np.asarray(basis.nodal_dofs.T, dtype=np.int64),
    )


def p2_element_matrices(
    nodes: NDArray[np.float64],
    tets: NDArray[np.int64],
    lam: NDArray[np.float64],
    mu: NDArray[np.float64],
    chunk: int = 4096,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Element stiffness and unit-density mass of P2 tetrahedra, vectorised over elements.

    With the affine map x = p_0 + A xi of each tetrahedron, the gradients of the ten
    quadratic shape functions are A^-T grad_xi N_i at the points of a degree-2 rule
    (exact: the integrand is quadratic); the stiffness of isotropic linear elasticity is

    K_e[(i, c), (j, d)] = lam D[i c j d] + mu (delta_cd sum_k D[i k j k] + D[i d j c]),

    D[i k j l] = int dN_i/dx_k dN_j/dx_l dV, and the consistent mass per unit density is
    |det A| times the reference matrix int N_i N_j (degree-4 rule, exact). Shape
    functions, their order and the rules are scikit-fem's (``ElementTetP2``).

    Parameters
    ----------
    nodes : (N, 3) ndarray, m
    tets : (M, 4) ndarray of int
        Vertex indices of each tetrahedron.
    lam, mu : (M,) ndarray, Pa
        Lamé parameters of each tetrahedron.
    chunk : int
        Elements per batch (bounds the temporaries, about 30 kB per element).

    Returns
    -------
    Ke : (M, 30, 30) ndarray, N/m
        Local DOF ``3 i + c``: component c of shape function i (vertices, then edges).
    Me : (M, 10, 10) ndarray, m^3
        Mass per unit density of one displacement component (the same for x, y and z).
    """
    Wk, _, dref = _reference_p2(2)
    Wm, phim, _ = _reference_p2(4)
    Mref = (phim * Wm) @ phim.T  # (10, 10), reference volume 1/6
    m_el = tets.shape[0]
    Ke = np.empty((m_el, 30, 30))
    Me = np.empty((m_el, 10, 10))
    eye = np.eye(3)[None, None, :, None, :]
    for s in range(0, m_el, chunk):
        X = nodes[tets[s : s + chunk]]  # (m, 4, 3)
        A = np.transpose(X[:, 1:] - X[:, :1], (0, 2, 1))  # columns p_k - p_0
        det = np.abs(np.linalg.det(A))
        G = np.einsum("qis,esk->eqik", dref, np.linalg.inv(A)).reshape(A.shape[0], -1, 30)
        D = np.matmul(np.transpose(G * (det[:, None, None] * Wk[None, :, None]), (0, 2, 1)), G)
        D5 = D.reshape(-1, 10, 3, 10, 3)
        S = np.einsum("eikjk->eij", D5)[:, :, None, :, None]
        l5 = lam[s : s + chunk, None, None, None, None]
        m5 = mu[s : s + chunk, None, None, None, None]
        K5 = l5 * D5 + m5 * (np.transpose(D5, (0, 1, 4, 3, 2)) + S * eye)
        Ke[s : s + chunk] = K5.reshape(-1, 30, 30)
        Me[s : s + chunk] = det[:, None, None] * Mref
    return Ke, Me


def _reference_p2(
    intorder: int,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """scikit-fem's quadrature of the reference tetrahedron and the P2 shape functions.

    Returns
    -------
    W : (Q,) ndarray
        Weights (they sum to the reference volume 1/6).
    phi : (10, Q) ndarray
        Shape function i at point q.
    dphi : (Q, 10, 3) ndarray
        Reference gradients.
    """
    from skfem import ElementTetP2
    from skfem.quadrature import get_quadrature
    from skfem.refdom import RefTet

    X, W = get_quadrature(RefTet, intorder)
    el = ElementTetP2()
    phi = np.empty((10, X.shape[1]))
    dphi = np.empty((X.shape[1], 10, 3))
    for i in range(10):
        f, df = el.lbasis(X, i)
        phi[i] = f
        dphi[:, i, :] = np.asarray(df).T
    return np.asarray(W, dtype=float), phi, dphi


def _sparse_from_elements(
    data: NDArray[np.float64],
    edofs: NDArray[np.integer],
    ndof: int,
    component_blocks: bool = False,
) -> sp.csr_matrix:
    """One COO build of element matrices into a (ndof, ndof) CSR matrix (duplicates summed).

    ``data`` is (m, 30, 30) on the element DOFs ``edofs`` (m, 30), or with
    ``component_blocks`` (m, 10, 10), the same block for each of the three components
    (local DOFs ``3 i + c``, no coupling between components).
    """
    if component_blocks:
        ed = np.transpose(edofs.reshape(-1, 10, 3), (0, 2, 1))  # (m, 3, 10)
        shape = (*ed.shape, 10)
        rows = np.broadcast_to(ed[..., None], shape)
        cols = np.broadcast_to(ed[..., None, :], shape)
        vals = np.broadcast_to(data[:, None], shape)
    else:
        shape = data.shape
        rows = np.broadcast_to(edofs[:, :, None], shape)
        cols = np.broadcast_to(edofs[:, None, :], shape)
        vals = data
    return sp.csr_matrix(
        sp.coo_matrix((vals.ravel(), (rows.ravel(), cols.ravel())), shape=(ndof, ndof))
    )


def _sum_csr(mats: Sequence[sp.csr_matrix], ndof: int) -> sp.csr_matrix:
    """The sum of CSR matrices of one shape, (ndof, ndof)."""
    out = sp.csr_matrix((ndof, ndof))
    for A in mats:
        out = out + A
    return out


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
    xyz = np.asarray(assembly.require_basis().mesh.p.T[v], dtype=float)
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
