"""A direct frequency-response solve of the full (unreduced) telescope on the isolator.

The reference against which the reduced (Craig-Bampton) line of sight is checked: the
full FE model with its interface tied rigidly to O_P, the struts acting on those six
DOF, stiffness-proportional structural damping ``C = beta K``, and a sparse complex
solve per frequency. It is slow by design (one sparse factorisation per frequency) and
meant for verification and benchmarks.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import ArrayLike, NDArray

from hexiso.core.geometry import Hexapod
from hexiso.core.struts import StrutModel
from hexiso.optics.sensitivity import OPTICS
from hexiso.optics.surface_fit import fit_matrix
from hexiso.response import transmissibility
from hexiso.structure.coupled import base_jacobian

if TYPE_CHECKING:
    from hexiso.isolator.model import Isolator
    from hexiso.structure.superelement import Superelement
    from hexiso.telescope.model import TelescopeModel

__all__ = ["full_isolated_transmissibility", "full_los_output_matrix", "reduced_and_full"]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


def full_los_output_matrix(
    model: TelescopeModel,
    P: sp.csr_matrix,
    vertices: Mapping[str, ArrayLike],
    sensitivity: ArrayLike,
) -> Array:
    """Image motion per DOF of the rigid-interface model, (2, ni + 6).

    Parameters
    ----------
    model : hexiso.telescope.TelescopeModel
    P : (ndof, ni + 6) sparse matrix
        ``u = P @ [u_i, q_b]`` (from ``model.rigid_interface_matrices()``).
    vertices : dict
        Vertex of each optic (m1, m2, detector) in {P}, m.
    sensitivity : (2, 18) array_like
        L_img.
    """
    from hexiso.optics.coupled import SURFACE_SETS

    vd = model.assembly.vertex_dofs
    blocks = []
    for optic in OPTICS:
        name = SURFACE_SETS[optic]
        verts = model.node_sets[name]
        F = fit_matrix(model.mesh.nodes[verts], model.node_weights[name], vertices[optic])
        rows = vd[verts].ravel()
        blocks.append(np.asarray((sp.csr_matrix(F) @ P[rows]).todense()))
    return np.asarray(np.asarray(sensitivity, float) @ np.vstack(blocks))


def full_isolated_transmissibility(
    K: sp.spmatrix,
    M: sp.spmatrix,
    hexapod: Hexapod,
    struts: StrutModel,
    output: ArrayLike,
    frequencies_hz: ArrayLike,
    beta: float,
) -> CArray:
    """Outputs per base motion of the full model on the isolator, (N, p, 6) complex.

    Parameters
    ----------
    K, M : (ni + 6, ni + 6) sparse
        The rigid-interface matrices, the six DOF of O_P last.
    hexapod : Hexapod
    struts : StrutModel
    output : (p, ni + 6) array_like
    frequencies_hz : (N,) array_like
    beta : float
        Stiffness-proportional damping coefficient, s (modal damping beta omega_j / 2).
    """
    n = K.shape[0]
    J = hexapod.jacobian()
    JB = base_jacobian(hexapod)
    R = np.asarray(output, float)
    out = []
    for fq in np.atleast_1d(np.asarray(frequencies_hz, float)):
        w = 2 * np.pi * float(fq)
        z = struts.impedance(np.array([1j * w]))[0]
        S = (J.T * z) @ J
        rhs = np.zeros((n, 6), complex)
        rhs[n - 6 :] = (J.T * z) @ JB
        strut = sp.coo_matrix(S)
        strut = sp.csr_matrix((strut.data, (strut.row + n - 6, strut.col + n - 6)), shape=(n, n))
        D = ((1 + 1j * w * beta) * K - w**2 * M + strut).tocsc()
        # Complex symmetric: SuperLU in symmetric mode with a minimum-degree ordering of
        # A + A^T (tens of times faster than the default column ordering here), then one
        # step of iterative refinement.
        lu = spla.splu(
            D, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}
        )
        x = lu.solve(rhs)
        x += lu.solve(rhs - D @ x)
        out.append(R @ x)
    return np.asarray(out)


def reduced_and_full(
    model: TelescopeModel,
    superelement: Superelement,
    isolator: Isolator,
    frequencies_hz: Sequence[float],
    damping_ratio: float = 0.005,
) -> tuple[CArray, CArray, dict[str, float]]:
    """The same isolated line of sight from the reduced and from the full model.

    Both models get the same damping, ``C = beta K`` with beta chosen for
    ``damping_ratio`` at the first fixed-interface mode: the Craig-Bampton reduction
    carries it exactly as ``beta omega_j^2`` on its modal diagonal, so the two differ
    only by the truncation of the modes.

    Parameters
    ----------
    model : hexiso.telescope.TelescopeModel
    superelement : hexiso.structure.superelement.Superelement
        Its reduction.
    isolator : hexiso.optics.jitter.Isolator
    frequencies_hz : sequence of float
    damping_ratio : float

    Returns
    -------
    reduced, full : (N, 2, 6) complex ndarray
        Image motion dx, dy (m) per unit base motion at O_B.
    seconds : dict
        Wall time per frequency of each (``reduced``, ``full``).
    """
    import dataclasses
    import time

    from hexiso.optics.jitter import JitterSettings, analysis_from_telescope, optic_vertices

    se = superelement
    beta = 2 * damping_ratio / (2 * np.pi * se.modal_frequencies_hz[0])
    analysis = analysis_from_telescope(
        model.design, se, {"optimal": isolator}, JitterSettings(modal_damping=0.0)
    )
    reduced = analysis.models["optimal"]
    C = np.zeros_like(reduced.damping)
    C[6:, 6:] = np.diag(beta * (2 * np.pi * se.modal_frequencies_hz) ** 2)
    reduced = dataclasses.replace(reduced, damping=C)
    K, M, P = model.rigid_interface_matrices()
    R = full_los_output_matrix(model, P, optic_vertices(model.design), analysis.sensitivity)
    f = np.asarray(frequencies_hz, float)
    t = time.perf_counter()
    full = full_isolated_transmissibility(K, M, isolator.hexapod, isolator.struts, R, f, beta)
    t_full = (time.perf_counter() - t) / f.size
    t = time.perf_counter()
    red = transmissibility(reduced, f).values
    t_red = (time.perf_counter() - t) / f.size
    return red, full, {"reduced": t_red, "full": t_full}
