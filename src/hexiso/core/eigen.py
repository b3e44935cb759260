"""Sparse generalised symmetric eigen-solutions (K, M) by shift-invert Lanczos.

The expensive part is the factorisation of K - sigma M and the triangular solves with
it. Measured on the telescope's P2 tetrahedral matrices (benchmarks/fe_modes.py), the
default of :func:`scipy.sparse.linalg.eigsh` with ``sigma`` (SuperLU with the COLAMD
column ordering, general unsymmetric mode) makes about three times the fill of SuperLU
in symmetric mode with a minimum-degree ordering of A^T + A and no off-diagonal
pivoting, which is what the ``"superlu-sym"`` solver uses. K - sigma M is symmetric
positive definite for sigma below the lowest eigenvalue (sigma = 0 with a clamped
interface, sigma < 0 free-free), so diagonal pivots are safe. The factorisations are the
backends of :mod:`hexiso.core.backends` (MKL PARDISO with the optional ``hexiso[mkl]``,
CHOLMOD, SuperLU); ``"auto"`` takes the fastest installed one.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Literal, TypedDict, Unpack

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from numpy.typing import NDArray
from threadpoolctl import ThreadpoolController

from hexiso.core.backends import (
    AUTO_ORDER,
    BACKENDS,
    Factor,
    available,
    cholmod_available,
    factor_cholmod,
    factor_pardiso,
    factor_superlu,
)
from hexiso.core.progress import ProgressEvent
from hexiso.errors import InputError

__all__ = [
    "Factor",
    "Solver",
    "auto_backend",
    "cholmod_available",
    "count_below",
    "deflated_modes",
    "eigenmodes",
    "factorize",
]

Solver = Literal["auto", "pardiso", "cholmod", "superlu-sym", "superlu"]
SOLVERS: tuple[str, ...] = ("auto", *BACKENDS)


def auto_backend() -> str:
    """The backend ``"auto"`` stands for here: the first installed of
    :data:`~hexiso.core.backends.AUTO_ORDER` (MKL PARDISO, CHOLMOD, SuperLU symmetric)."""
    return next(name for name in AUTO_ORDER if available(name))


def factorize(A: sp.spmatrix, solver: str = "auto") -> Factor:
    """Factorise a sparse symmetric matrix.

    Parameters
    ----------
    A : (n, n) sparse matrix
        Symmetric; positive definite except for ``"superlu"``.
    solver : {"auto", "pardiso", "cholmod", "superlu-sym", "superlu"}
        A backend of :mod:`hexiso.core.backends`: ``"pardiso"`` (MKL, the optional
        ``hexiso[mkl]``), ``"cholmod"`` (``cholespy``), ``"superlu-sym"`` (SuperLU in
        symmetric mode) or ``"superlu"`` (scipy's default, the baseline); ``"auto"`` the
        fastest installed one (:func:`auto_backend`).

    Returns
    -------
    Factor
    """
    if solver not in SOLVERS:
        raise InputError("solver", solver, f"one of {', '.join(SOLVERS)}")
    name = auto_backend() if solver == "auto" else solver
    if name == "pardiso":
        return factor_pardiso(A)
    if name == "cholmod":
        return factor_cholmod(A)
    return factor_superlu(A, symmetric=name == "superlu-sym")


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
    method: str = "block",
    progress: Callable[[str], None] | None = None,
    timings: dict[str, float] | None = None,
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
        Relative accuracy of the eigenvalues (``"arpack"``; the block method converges
        every returned mode to a relative residual of 1e-8, eigenvalues to about 1e-14).
    method : {"block", "arpack"}
        ``"block"``: block shift-invert Krylov with Rayleigh-Ritz (:func:`_block_shift_invert`,
        many right-hand sides per solve, exact multiplicities); ``"arpack"``:
        :func:`scipy.sparse.linalg.eigsh` with the factorisation as ``OPinv``.
    progress : callable, optional
        Receives status strings: plain ones when a stage starts (``"factorising ..."``)
        and, once per block of the ``"block"`` method, a
        :class:`~hexiso.core.progress.ProgressEvent` (a str) of stage ``"block Lanczos"``
        counting the converged modes (``total``: ``n_modes``, or None for ``f_max`` until
        the last event, whose ``done == total`` is the number of modes returned).
    timings : dict, optional
        Adds seconds per part: factorise, solves, orthogonalisation, Rayleigh-Ritz.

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
    tm: dict[str, float] = {} if timings is None else timings
    if factor is None:
        say(f"factorising {n} DOF ({solver})")
        t0 = time.perf_counter()
        factor = factorize(K - sigma * M if sigma != 0.0 else K, solver)
        _tick(tm, "factorise", t0)
    cap = min(max_modes, n - 2)
    if method == "block":
        f, v = _block_shift_invert(
            K, M, factor, sigma, n_modes=n_modes, f_max=f_max, cap=cap, say=say, tm=tm
        )
    elif method == "arpack":
        f, v = _arpack(K, M, factor, sigma, n_modes=n_modes, f_max=f_max, cap=cap, tol=tol, say=say)
    else:
        raise InputError("method", method, "'block' or 'arpack'")
    # unit modal mass (eigsh returns M-orthonormal vectors, the block method nearly so)
    mm = np.einsum("ij,ij->j", v, M @ v)
    return f, v / np.sqrt(mm), factor


def deflated_modes(
    M: sp.spmatrix,
    factor: Factor,
    R: NDArray[np.float64],
    *,
    n_modes: int | None = None,
    f_max: float | None = None,
    max_modes: int = 400,
    progress: Callable[[str], None] | None = None,
    timings: dict[str, float] | None = None,
    start: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Lowest elastic modes of an unconstrained structure through the flexibility of a
    statically determinate support (inertia relief), no factorisation of its own.

    The n DOFs are ordered [u_f, u_c]: ``factor`` factorises K_ff, the stiffness with the
    last c = n - factor.n DOFs fixed, a support that removes the rigid-body motion and no
    more (K_ff positive definite, c = 6 for one point). The rigid-body modes are R =
    [R_f; R_c] with R_f = -K_ff^-1 K_fc R_c (so K R = 0 by construction). With R
    M-orthonormal, P = I - R R^T M and G = [[K_ff^-1, 0], [0, 0]]: K P G P^T = P^T, and the
    elastic modes of K x = lambda M x (those M-orthogonal to R) are the eigenvectors of
    S = P G P^T M with theta = 1/lambda; the rigid-body modes are S's null space. The
    block method of :func:`eigenmodes` on S (shift 0, blocks projected by P) gives the
    eigenpairs of shift-invert on K - sigma M without factorising K - sigma M (docs/theory.md,
    "Free-free modes of the telescope by inertia relief").

    Parameters
    ----------
    M : (n, n) sparse matrix
        Mass, kg; positive definite.
    factor : Factor
        The factorisation of the supported stiffness K_ff, (n_f, n_f), N/m.
    R : (n, r) ndarray
        The rigid-body modes as above (any basis of them; M-orthonormalised here).
    n_modes, f_max, max_modes, progress, timings
        As for :func:`eigenmodes` (the elastic modes).
    start : (n, b) ndarray, optional
        The first block instead of a random one of 12: approximations of the wanted
        modes converge in fewer blocks to the same modes (b >= 12: multiplicities).

    Returns
    -------
    freqs_hz : (k,) ndarray, Hz
        The elastic modes, ascending.
    shapes : (n, k) ndarray
        Mass-normalised, M-orthogonal to R.
    """
    n, nf = M.shape[0], factor.n
    if (n_modes is None) == (f_max is None):
        raise InputError("n_modes/f_max", (n_modes, f_max), "exactly one of the two")
    if not 0 < nf < n or R.shape[0] != n:
        raise InputError("R", R.shape, f"({n}, r) rigid-body modes, K_ff of {nf} < {n} DOF")
    Rn, MR = _m_orthonormalize(R, M)

    def deflate(X: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(X - Rn @ (MR.T @ X))

    def solve(b: NDArray[np.float64]) -> NDArray[np.float64]:
        y = b - MR @ (Rn.T @ b)  # P^T b
        z = np.zeros_like(y)
        z[:nf] = factor.solve(np.ascontiguousarray(y[:nf]))
        return deflate(z)  # P G P^T b

    op = Factor(solve=solve, n=n, method=f"{factor.method}, deflated", fill=factor.fill)
    tm: dict[str, float] = {} if timings is None else timings
    cap, say = min(max_modes, n - Rn.shape[1] - 2), progress or (lambda s: None)
    kw: _LanczosOptions = {"n_modes": n_modes, "f_max": f_max, "cap": cap, "say": say, "tm": tm}
    f, v = _block_shift_invert(M, M, op, 0.0, deflate=deflate, start=start, **kw)
    mm = np.einsum("ij,ij->j", v, M @ v)
    return f, v / np.sqrt(mm)


def _arpack(
    K: sp.spmatrix,
    M: sp.spmatrix,
    factor: Factor,
    sigma: float,
    *,
    n_modes: int | None,
    f_max: float | None,
    cap: int,
    tol: float,
    say: Callable[[str], None],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The ``"arpack"`` method of :func:`eigenmodes`: frequencies (Hz) and shapes."""
    n = K.shape[0]
    op = factor.operator()
    if n_modes is None:
        if f_max is None:
            raise InputError("n_modes/f_max", (n_modes, f_max), "exactly one of the two")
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
    return f, v


def _m_orthonormalize(
    X: NDArray[np.float64],
    M: sp.spmatrix,
    drop: float = 1e-10,
    MX: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """An M-orthonormal basis of the columns of X (rank-deficient directions dropped).

    ``MX``, if given, is M @ X (saves the product).
    """
    if MX is None:
        MX = np.asarray(M @ X)
    G = X.T @ MX
    G = 0.5 * (G + G.T)
    w, U = np.linalg.eigh(G)
    keep = w > drop * max(float(w.max()), 1e-300)
    T = U[:, keep] / np.sqrt(w[keep])
    return X @ T, MX @ T


class _LanczosOptions(TypedDict):
    """The keywords of :func:`_block_lanczos` every caller gives (see there)."""

    n_modes: int | None
    f_max: float | None
    cap: int
    say: Callable[[str], None]
    tm: dict[str, float]


def _block_shift_invert(
    K: sp.spmatrix,
    M: sp.spmatrix,
    factor: Factor,
    sigma: float,
    *,
    deflate: Callable[[NDArray[np.float64]], NDArray[np.float64]] | None = None,
    start: NDArray[np.float64] | None = None,
    **kwargs: Unpack[_LanczosOptions],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """:func:`_block_lanczos` with OpenBLAS on one thread.

    Its products are GEMMs of a tall basis (up to a few hundred vectors of tens of
    thousands) with blocks of 12 to 48 columns, and the Rayleigh-Ritz eigen-solutions of
    H (a few hundred rows): memory-bound, or too small for two threads to share. On this
    two-core machine a second OpenBLAS thread saved 0.3-0.5 s of the default telescope's
    13 s and kept the other core spinning (building and solving that telescope alone took
    18.9 CPU-s, user and system, against 14.0 on one thread), which the study's other
    processes need (docs/performance.md). One thread also gives the same bits on any
    machine, whatever its number of cores (the modes of a degenerate pair are otherwise
    a rotation of each other from one thread count to another). MKL (PARDISO's solves)
    keeps its threads.
    """
    with ThreadpoolController().select(internal_api="openblas").limit(limits=1):
        return _block_lanczos(K, M, factor, sigma, deflate=deflate, start=start, **kwargs)


def _block_lanczos(
    K: sp.spmatrix,
    M: sp.spmatrix,
    factor: Factor,
    sigma: float,
    *,
    n_modes: int | None,
    f_max: float | None,
    cap: int,
    say: Callable[[str], None],
    tm: dict[str, float],
    res_tol: float = 1e-8,
    seed: int = 0,
    deflate: Callable[[NDArray[np.float64]], NDArray[np.float64]] | None = None,
    start: NDArray[np.float64] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Lowest modes by a block Lanczos method on S = (K - sigma M)^-1 M.

    The basis V = [V_0, V_1, ...] (M-orthonormal, fully reorthogonalised) grows by blocks
    V_{j+1} = orth(S V_j - V V^T M S V_j); after each block the Rayleigh-Ritz problem of S
    in V, H = V^T M S V, gives Ritz pairs (theta, y), lambda = sigma + 1/theta. Since
    S V_j lies in span(V_0 .. V_{j+1}), the residual of a Ritz vector x = V y is
    S x - theta x = Z y_last, Z the next block before its orthonormalisation and y_last
    the last block of y: a pair has converged when ||Z y_last||_M <= res_tol theta (its
    eigenvalue then errs by about res_tol^2 relative). Done when the wanted modes have
    converged and, for ``f_max``, one converged Ritz value lies beyond it (the Krylov
    space of a random block finds the eigenvalues from the shift outwards). A block of b
    vectors resolves multiplicities up to b; a solve of b right-hand sides costs a
    supernodal factor several times less per vector than b single ones.
    ``start`` (the first block if not random), ``deflate``: :func:`deflated_modes`.
    """
    n = K.shape[0]
    rng = np.random.default_rng(seed)
    project = deflate or (lambda X: X)
    lam_max = None if f_max is None else (2.0 * math.pi * f_max) ** 2
    b = int(min(max(12, (n_modes or 36) // 3), 48, max(1, n // 4)))
    X0 = rng.standard_normal((n, b)) if start is None else start
    b, m_cap = X0.shape[1], min(n - 1, max(4 * cap, 200))
    X, MX = _m_orthonormalize(project(X0), M)
    # the basis V and M V as the leading m columns of Fortran-ordered buffers, so that
    # each projection is one GEMM over the whole basis; allocated once for the largest
    # basis: the pages of columns not yet written are never touched (no copies on growth)
    Vbuf = np.empty((n, m_cap + b), order="F")
    MVbuf = np.empty((n, m_cap + b), order="F")
    m, H = 0, np.zeros((0, 0))
    while True:
        t0 = time.perf_counter()
        W = factor.solve(MX)
        t0 = _tick(tm, "solves", t0)
        k0, bj = m, X.shape[1]
        m = k0 + bj
        Vbuf[:, k0:m], MVbuf[:, k0:m] = X, MX
        V, MV = Vbuf[:, :m], MVbuf[:, :m]
        # H = V^T M S V, extended by the new block's row and column (S is M-symmetric)
        Hc = MV.T @ W  # (m, bj): coupling of the whole basis to S X
        t0 = _tick(tm, "Rayleigh-Ritz", t0)
        Z, MZ, G = _next_block(W, V, MV, Hc, M)
        t0 = _tick(tm, "orthogonalisation", t0)
        H = _extended(H, Hc, k0)
        Y, lam, n_conv = _ritz(H, G, k0, sigma, res_tol)
        done, k_out = _converged(lam, n_conv, n_modes, lam_max, cap)
        say(_lanczos_event(m, n_conv, min(n_conv, k_out), k_out if done else n_modes))
        t0 = _tick(tm, "Rayleigh-Ritz", t0)
        if done:
            break
        if m + b > m_cap:
            raise InputError(
                "n_modes/f_max", (n_modes, f_max), f"fewer modes (no convergence in {m} vectors)"
            )
        X, MX = _m_orthonormalize(Z, M, MX=MZ)
        if X.shape[1] == 0:  # an invariant subspace: go on with a random block
            X, MX = _random_block(rng, V, MV, M, b, project)
        _tick(tm, "orthogonalisation", t0)
    x = np.ascontiguousarray(V @ Y[:, :k_out])
    _tick(tm, "Rayleigh-Ritz", t0)
    order = np.argsort(lam[:k_out])
    return np.sqrt(np.clip(lam[:k_out][order], 0.0, None)) / (2.0 * math.pi), x[:, order]


def _tick(tm: dict[str, float], key: str, t0: float) -> float:
    """Add the seconds since ``t0`` to ``tm[key]``; the current time."""
    t = time.perf_counter()
    tm[key] = tm.get(key, 0.0) + (t - t0)
    return t


def _next_block(
    W: NDArray[np.float64],
    V: NDArray[np.float64],
    MV: NDArray[np.float64],
    Hc: NDArray[np.float64],
    M: sp.spmatrix,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The next block Z = S X orthogonalised against the basis, M Z and Z^T M Z.

    Twice classical Gram-Schmidt; the first pass reuses the coefficients Hc = V^T M (S X).
    """
    Z = W - V @ Hc
    Z -= V @ (MV.T @ Z)
    MZ = np.asarray(M @ Z)
    return Z, MZ, Z.T @ MZ


def _lanczos_event(m: int, n_conv: int, done: int, total: int | None) -> ProgressEvent:
    """The progress of one block: ``m`` basis vectors, ``done`` of ``total`` wanted modes
    converged (``n_conv`` converged in all, beyond ``f_max`` included)."""
    return ProgressEvent(
        f"block Lanczos: {m} vectors, {n_conv} modes converged",
        stage="block Lanczos",
        done=done,
        total=total,
        unit="modes",
        detail=f"{m} vectors",
    )


def _ritz(
    H: NDArray[np.float64],
    G: NDArray[np.float64],
    k0: int,
    sigma: float,
    res_tol: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64], int]:
    """Ritz vectors Y (lowest lambda first), eigenvalues lambda and the converged count.

    ``G`` is the M-Gram matrix of the next block Z and ``k0`` the first row of the last
    block of the basis: the residual of the Ritz pair j is ``sqrt(y_l^T G y_l)``.
    """
    theta, Y = np.linalg.eigh(H)
    theta, Y = theta[::-1], Y[:, ::-1]  # largest theta = lowest lambda first
    lam = np.full(theta.shape, np.inf)
    pos = theta > 0
    lam[pos] = sigma + 1.0 / theta[pos]
    Yl = Y[k0:, :]
    res = np.sqrt(np.abs(np.einsum("ij,ij->j", Yl, (0.5 * (G + G.T)) @ Yl)))
    ok = res <= res_tol * np.abs(theta)
    n_conv = int(np.argmin(ok)) if not ok.all() else H.shape[0]  # leading converged run
    return Y, lam, n_conv


def _random_block(
    rng: np.random.Generator,
    V: NDArray[np.float64],
    MV: NDArray[np.float64],
    M: sp.spmatrix,
    b: int,
    project: Callable[[NDArray[np.float64]], NDArray[np.float64]],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A random block of b vectors M-orthogonal to the basis V (projected by ``project``),
    and M times it."""
    Z = project(rng.standard_normal((V.shape[0], b)))
    for _ in range(2):
        Z -= V @ (MV.T @ Z)
    return _m_orthonormalize(Z, M)


def _extended(H: NDArray[np.float64], Hc: NDArray[np.float64], k0: int) -> NDArray[np.float64]:
    """H = V^T M S V extended by the new block's column Hc (and its row: S is M-symmetric)."""
    m = Hc.shape[0]
    Hn = np.zeros((m, m))
    Hn[:k0, :k0] = H
    Hn[:, k0:] = Hc
    Hn[k0:, :k0] = Hc[:k0].T
    return 0.5 * (Hn + Hn.T)


def _converged(
    lam: NDArray[np.float64], n_conv: int, want: int | None, lam_max: float | None, cap: int
) -> tuple[bool, int]:
    """Whether the block method is done, and how many modes it returns.

    ``want`` modes, or (``want`` None) every mode up to ``lam_max``, rad^2/s^2, once a
    converged Ritz value lies beyond it (at most ``cap``).
    """
    if want is not None:
        return n_conv >= want, min(want, lam.shape[0])
    if lam_max is None:
        raise InputError("n_modes/f_max", (want, lam_max), "exactly one of the two")
    below = int(np.count_nonzero(lam[:n_conv] <= lam_max))
    return n_conv > below or below >= cap, min(below, cap)
