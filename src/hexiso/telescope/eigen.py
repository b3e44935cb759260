"""Sparse generalised symmetric eigen-solutions (K, M) by shift-invert Lanczos.

The expensive part is the factorisation of K - sigma M and the triangular solves with
it. Measured on the telescope's P2 tetrahedral matrices (benchmarks/fe_modes.py), the
default of :func:`scipy.sparse.linalg.eigsh` with ``sigma`` (SuperLU with the COLAMD
column ordering, general unsymmetric mode) makes about three times the fill of SuperLU
in symmetric mode with a minimum-degree ordering of A^T + A and no off-diagonal
pivoting, which is what the ``"superlu-sym"`` solver uses. K - sigma M is symmetric
positive definite for sigma below the lowest eigenvalue (sigma = 0 with a clamped
interface, sigma < 0 free-free), so diagonal pivots are safe.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from numpy.typing import NDArray

from hexiso.errors import InputError

__all__ = ["Factor", "Solver", "count_below", "eigenmodes", "factorize"]

Solver = Literal["auto", "superlu-sym", "superlu"]
SOLVERS: tuple[str, ...] = ("auto", "superlu-sym", "superlu")


@dataclass(frozen=True)
class Factor:
    """A factorisation of a sparse square matrix A with a ``solve`` method.

    Attributes
    ----------
    solve : callable
        x = solve(b) for b of shape (n,) or (n, k).
    n : int
        Size of A.
    method : str
        The solver that made it.
    fill : int
        Non-zeros of the factors (memory ~ 12 bytes each).
    """

    solve: Callable[[NDArray[np.float64]], NDArray[np.float64]]
    n: int
    method: str
    fill: int
    negative_pivots: int = 0

    def operator(self) -> sla.LinearOperator:
        """The inverse as a LinearOperator, for eigsh's ``OPinv``."""
        return sla.LinearOperator((self.n, self.n), matvec=self.solve, dtype=float)


def factorize(A: sp.spmatrix, solver: str = "auto") -> Factor:
    """Factorise a sparse symmetric matrix.

    Parameters
    ----------
    A : (n, n) sparse matrix
        Symmetric; positive definite for ``"superlu-sym"``.
    solver : {"auto", "superlu-sym", "superlu"}
        ``"superlu"`` is scipy's default (COLAMD, partial pivoting), the baseline;
        ``"superlu-sym"`` (and ``"auto"``) the symmetric-mode SuperLU.
    """
    if solver not in SOLVERS:
        raise InputError("solver", solver, f"one of {', '.join(SOLVERS)}")
    Ac = sp.csc_matrix(A)
    if solver == "superlu":
        lu = sla.splu(Ac)
        method = "superlu"
    else:
        lu = sla.splu(
            Ac,
            permc_spec="MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )
        method = "superlu-sym"
    return Factor(
        solve=lu.solve,
        n=Ac.shape[0],
        method=method,
        fill=int(lu.L.nnz + lu.U.nnz),
        negative_pivots=int(np.count_nonzero(lu.U.diagonal() < 0)),
    )


def count_below(K: sp.spmatrix, M: sp.spmatrix, f_hz: float) -> int:
    """Number of eigenvalues of (K, M) below a frequency (Sylvester's law of inertia).

    Factorises K - (2 pi f)^2 M with diagonal pivots (symmetric mode), whose negative
    pivots count the eigenvalues below the shift.
    """
    shift = (2.0 * math.pi * f_hz) ** 2
    return factorize(K - shift * M, "superlu-sym").negative_pivots


def eigenmodes(
    K: sp.spmatrix,
    M: sp.spmatrix,
    *,
    n_modes: int | None = None,
    f_max: float | None = None,
    sigma: float = 0.0,
    solver: str = "auto",
    factor: Factor | None = None,
    max_modes: int = 400,
    tol: float = 1e-10,
    progress: Callable[[str], None] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], Factor]:
    """Lowest modes of K x = omega^2 M x by shift-invert Lanczos.

    Parameters
    ----------
    K, M : (n, n) sparse matrices
        Stiffness (N/m) and mass (kg), symmetric; M positive definite.
    n_modes : int, optional
        Number of modes wanted.
    f_max : float, optional
        Or: all modes up to this frequency, Hz (at most ``max_modes``).
    sigma : float
        Shift, rad^2/s^2: 0 for a constrained model, negative for a free-free one.
    solver : str
        See :func:`factorize`.
    factor : Factor, optional
        A factorisation of K - sigma M to reuse.
    max_modes : int
        Cap on the number of modes.
    tol : float
        Relative accuracy of the eigenvalues.
    progress : callable, optional
        Receives status strings.

    Returns
    -------
    freqs_hz : (k,) ndarray, Hz
        Ascending; negative round-off eigenvalues give 0.
    shapes : (n, k) ndarray
        Mass-normalised: shapes.T @ M @ shapes = E.
    factor : Factor
        The factorisation used.
    """
    n = K.shape[0]
    say = progress or (lambda s: None)
    if (n_modes is None) == (f_max is None):
        raise InputError("n_modes/f_max", (n_modes, f_max), "exactly one of the two")
    if factor is None:
        say(f"factorising {n} DOF ({solver})")
        factor = factorize(K - sigma * M if sigma != 0.0 else K, solver)
    op = factor.operator()
    cap = min(max_modes, n - 2)
    if n_modes is None:
        assert f_max is not None
        say(f"counting modes below {f_max:g} Hz")
        k0 = count_below(K, M, f_max) + 2
        k = min(max(k0, 1), cap)
    else:
        k = min(int(n_modes), cap)
    if k < 1:
        raise InputError("n_modes", n_modes, "at least 1")
    while True:
        say(f"Lanczos: {k} modes")
        # a Lanczos basis of k + max(32, k/2) vectors: fewer restarts than ARPACK's
        # default 2k + 1 would save, at much lower orthogonalisation cost for large k
        ncv = min(n - 1, 2 * k + 1 if k < 32 else k + max(32, k // 2))
        w, v = sla.eigsh(K, k=k, M=M, sigma=sigma, OPinv=op, which="LM", tol=tol, ncv=ncv)
        order = np.argsort(w)
        w, v = w[order], v[:, order]
        f = np.sqrt(np.clip(w, 0.0, None)) / (2.0 * math.pi)
        if f_max is None or f[-1] >= f_max or k >= cap:
            break
        # modal density grows; extrapolate the count to f_max
        k_new = math.ceil(k * (f_max / max(f[-1], 1e-9)) ** 1.5) + 8
        k = min(max(k_new, k + 10), cap)
    if f_max is not None:
        keep = f <= f_max
        f, v = f[keep], v[:, keep]
    # normalise to unit modal mass (eigsh returns M-orthonormal vectors; enforce it)
    mm = np.einsum("ij,ij->j", v, M @ v)
    v = v / np.sqrt(mm)
    return f, v, factor
