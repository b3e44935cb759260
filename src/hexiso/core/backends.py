"""Sparse factorisation backends of :func:`hexiso.core.eigen.factorize`.

Each backend factorises a sparse symmetric matrix A (positive definite, or for the
SuperLU ones also indefinite) and returns a :class:`Factor` whose ``solve`` takes one or
many right-hand sides:

``"pardiso"``
    Intel MKL PARDISO through the optional ``pypardiso`` wheel (``hexiso[mkl]``), in its
    real symmetric positive definite mode (``mtype = 2``): a supernodal Cholesky with a
    METIS nested-dissection ordering on MKL's optimised BLAS, parallel over the cores.
    That mode reads **only the upper triangle** of A in CSR form, column indices sorted,
    32-bit and 1-based, the values contiguous float64. Given the full symmetric matrix (or
    its lower triangle, or a CSC matrix, which ``pypardiso`` passes as the transposed CSR
    arrays), MKL takes the entries below the diagonal for entries of the upper triangle
    and writes outside its arrays: the process dies with a segmentation fault (measured
    with ``pypardiso.PyPardisoSolver(mtype=2)`` on the telescope's 67k-DOF clamped
    stiffness, pypardiso 0.4.7, MKL 2026.2; its default ``mtype = 11``, the unsymmetric
    LU, accepts the full matrix but factorises twice as slowly). The backend passes
    ``triu(A)`` with 1-based int32 indices to MKL's ``pardiso`` directly (ctypes) and
    switches on PARDISO's matrix checker (``iparm(27) = 1``), which turns a malformed
    matrix into error -1 instead of a crash, and its conditional numerical
    reproducibility (``iparm(34)``): without it, on two threads, one solve of one
    right-hand side in 25 to 70 differed from a repeated one in its last bits.
``"cholmod"``
    CHOLMOD's Cholesky through ``cholespy`` (a dependency of the default install),
    which sets it up simplicial (no BLAS) with nested-dissection ordering.
``"superlu-sym"``
    SuperLU in symmetric mode: minimum degree on A^T + A, diagonal pivots (counts the
    negative pivots, so it also serves :func:`hexiso.core.eigen.count_below`).
``"superlu"``
    scipy's default SuperLU (COLAMD, partial pivoting), the baseline of the benchmarks.

``"auto"`` takes the first installed of :data:`AUTO_ORDER`, the order measured by
``benchmarks/fe_modes.py`` (docs/performance.md).
"""

from __future__ import annotations

import ctypes
import weakref
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from numpy.typing import NDArray

from hexiso.errors import InputError

__all__ = [
    "AUTO_ORDER",
    "BACKENDS",
    "Factor",
    "available",
    "cholmod_available",
    "factor_cholmod",
    "factor_pardiso",
    "factor_superlu",
    "pardiso_available",
]

#: Every backend name :func:`hexiso.core.eigen.factorize` accepts besides ``"auto"``.
BACKENDS: tuple[str, ...] = ("pardiso", "cholmod", "superlu-sym", "superlu")

#: ``"auto"``'s preference, fastest first (benchmarks/fe_modes.py on the telescope).
AUTO_ORDER: tuple[str, ...] = ("pardiso", "cholmod", "superlu-sym")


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
        Non-zeros of the factors (memory ~ 12 bytes each); -1 when the backend does not
        report it.
    negative_pivots : int
        Negative diagonal pivots (``"superlu-sym"``; 0 for the others).
    flops : float or None
        Floating-point operations of the numerical factorisation as the backend counts
        them (PARDISO's report; SuperLU's from its factors), None when not reported.
    """

    solve: Callable[[NDArray[np.float64]], NDArray[np.float64]]
    n: int
    method: str
    fill: int
    negative_pivots: int = 0
    flops: float | None = None

    def operator(self) -> sla.LinearOperator:
        """The inverse as a LinearOperator, for eigsh's ``OPinv``."""
        return sla.LinearOperator((self.n, self.n), matvec=self.solve, dtype=float)


def cholmod_available() -> bool:
    """Whether the optional sparse Cholesky (CHOLMOD, via the ``cholespy`` wheel) imports."""
    try:
        import cholespy  # noqa: F401
    except ImportError:
        return False
    return True


def pardiso_available() -> bool:
    """Whether MKL PARDISO (``hexiso[mkl]``: ``pypardiso`` and its ``mkl`` wheel) is installed.

    Looks for MKL's runtime library among the ``mkl`` wheel's files without loading it.
    """
    import importlib.util

    return importlib.util.find_spec("pypardiso") is not None and _mkl_rt_path() is not None


def _mkl_rt_path() -> str | None:
    """The path of ``libmkl_rt`` in the installed ``mkl`` wheel, or None."""
    from importlib import metadata

    try:
        files = metadata.files("mkl") or []
    except metadata.PackageNotFoundError:
        return None
    libs = sorted((f for f in files if f.name.startswith("libmkl_rt")), key=lambda f: len(str(f)))
    return str(libs[0].locate()) if libs else None


def available(name: str) -> bool:
    """Whether the backend ``name`` (one of :data:`BACKENDS`) is installed."""
    if name == "pardiso":
        return pardiso_available()
    if name == "cholmod":
        return cholmod_available()
    return name in BACKENDS


def factor_superlu(A: sp.spmatrix, symmetric: bool = True) -> Factor:
    """SuperLU: symmetric mode (``"superlu-sym"``) or scipy's default (``"superlu"``)."""
    Ac = sp.csc_matrix(A)
    if symmetric:
        lu = sla.splu(
            Ac,
            permc_spec="MMD_AT_PLUS_A",
            diag_pivot_thresh=0.0,
            options={"SymmetricMode": True},
        )
    else:
        lu = sla.splu(Ac)
    # LU flops: column k eliminates l_k sub-diagonal entries against u_k entries of row k
    lk = np.diff(lu.L.indptr) - 1
    uk = np.bincount(lu.U.indices, minlength=Ac.shape[0]) - 1  # row counts of U (CSC)
    return Factor(
        solve=lu.solve,
        n=Ac.shape[0],
        method="superlu-sym" if symmetric else "superlu",
        fill=int(lu.L.nnz + lu.U.nnz),
        negative_pivots=int(np.count_nonzero(lu.U.diagonal() < 0)),
        flops=float(np.sum(lk) + 2.0 * np.dot(lk.astype(float), uk)),
    )


def factor_cholmod(A: sp.spmatrix) -> Factor:
    """Sparse Cholesky factorisation (CHOLMOD as ``cholespy`` sets it up: simplicial
    LL', nested-dissection ordering; docs/performance.md, "Telescope modes")."""
    try:
        import cholespy
    except ImportError as exc:
        raise InputError(
            "solver", "cholmod", "an installed cholespy (pip install cholespy)"
        ) from exc
    C = sp.csr_matrix(A, dtype=float)
    C.sum_duplicates()
    C.sort_indices()
    n = C.shape[0]
    ch = cholespy.CholeskySolverD(
        n,
        np.ascontiguousarray(C.indptr, dtype=np.int32),
        np.ascontiguousarray(C.indices, dtype=np.int32),
        np.ascontiguousarray(C.data, dtype=float),
        cholespy.MatrixType.CSR,
    )

    def solve(b: NDArray[np.float64]) -> NDArray[np.float64]:
        bb = np.ascontiguousarray(b, dtype=float)
        x = np.zeros_like(bb)
        ch.solve(bb, x)
        _check_finite(x)
        return x

    return Factor(solve=solve, n=n, method="cholmod", fill=-1)


#: PARDISO's input iparm (1-based, as in MKL's documentation) set by the backend; the
#: others are 0. 1: not the defaults; 2: METIS nested dissection (the sequential one:
#: the parallel ``iparm(2) = 3`` excludes CNR); 18, 19: report the factor's non-zeros and
#: MFLOP (negative on input); 27: check the matrix (sorted upper-triangle CSR, else error
#: -1 instead of a crash). ``iparm(34)``, conditional numerical reproducibility, is set per
#: handle to MKL's thread count (:func:`_cnr_threads`).
_PARDISO_IPARM: dict[int, int] = {1: 1, 2: 2, 18: -1, 19: -1, 27: 1}


def factor_pardiso(A: sp.spmatrix) -> Factor:
    """MKL PARDISO, real symmetric positive definite (``mtype = 2``), upper triangle.

    MKL's ``pardiso`` (32-bit integers) is called through ctypes on the library of the
    ``mkl`` wheel that ``pypardiso`` installs: phase 12 (ordering, symbolic and numerical
    factorisation) here, phase 33 (forward and backward substitution) per ``solve`` with
    all right-hand sides at once, phase -1 (release) when the Factor is collected.

    Parameters
    ----------
    A : (n, n) sparse matrix
        Symmetric positive definite; only its upper triangle is read.

    Raises
    ------
    InputError
        When MKL is missing, or PARDISO reports an error (a matrix that is not positive
        definite: error -4, a zero pivot).
    """
    path = _mkl_rt_path()
    if path is None:
        raise InputError(
            "solver", "pardiso", "an installed pypardiso with MKL (pip install 'hexiso[mkl]')"
        )
    # PARDISO's symmetric modes read the upper triangle only (see the module docstring)
    U = sp.triu(sp.csr_matrix(A, dtype=np.float64), format="csr")
    U.sum_duplicates()
    U.sort_indices()
    try:
        lib = ctypes.CDLL(path)
    except OSError as exc:
        raise InputError("solver", "pardiso", f"a loadable MKL ({path})") from exc
    ps = _Pardiso(lib, U)
    ps.call(12)
    factor = Factor(
        solve=ps.solve,
        n=U.shape[0],
        method="pardiso",
        fill=int(ps.iparm[17]),
        flops=1e6 * float(ps.iparm[18]),
    )
    return factor


class _Pardiso:
    """One PARDISO handle on the upper triangle U (CSR) of an SPD matrix.

    The arrays handed to MKL (values, 1-based int32 row pointers and column indices,
    the handle ``pt`` and ``iparm``) are kept here for the handle's lifetime.
    """

    def __init__(self, lib: ctypes.CDLL, U: sp.csr_matrix) -> None:
        self.fn = lib.pardiso
        self.fn.restype = None
        self.n = int(U.shape[0])
        self.a = np.ascontiguousarray(U.data, dtype=np.float64)
        self.ia = np.ascontiguousarray(U.indptr + 1, dtype=np.int32)
        self.ja = np.ascontiguousarray(U.indices + 1, dtype=np.int32)
        self.pt = np.zeros(64, dtype=np.int64)
        self.iparm = np.zeros(64, dtype=np.int32)
        for i, v in _PARDISO_IPARM.items():
            self.iparm[i - 1] = v
        self.iparm[33] = _cnr_threads(lib)
        self.perm = np.zeros(self.n, dtype=np.int32)
        self._arrays = (self.pt, self.a, self.ia, self.ja, self.perm, self.iparm)
        # MKL holds the factor until phase -1: released when this handle is collected
        # (the Factor's ``solve`` is a bound method of it, so not before the Factor)
        weakref.finalize(self, _pardiso_call, self.fn, self._arrays, self.n, -1, None)

    def call(self, phase: int, b: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Run a phase; b (n, k) Fortran-ordered for phase 33. Returns x (n, k)."""
        x, err = _pardiso_call(self.fn, self._arrays, self.n, phase, b)
        if err != 0:
            raise InputError("K - sigma M", f"PARDISO error {err}", "a positive definite matrix")
        return x

    def solve(self, b: NDArray[np.float64]) -> NDArray[np.float64]:
        """x = A^-1 b for b of shape (n,) or (n, k)."""
        bb = np.asarray(b, dtype=np.float64)
        x = self.call(33, np.asfortranarray(bb.reshape(self.n, -1)))
        _check_finite(x)
        return x.reshape(bb.shape)


def _cnr_threads(lib: ctypes.CDLL) -> int:
    """PARDISO's ``iparm(34)``: the number of OpenMP threads of its CNR mode.

    A positive value switches on conditional numerical reproducibility: the same bits from
    run to run for a given number of threads (not across thread counts). Without it the
    parallel forward and backward substitution of one right-hand side is not
    reproducible: on two threads one solve in 25 to 70 differs from the others by up to
    3e-15 relative (the telescope's clamped stiffness, 20k and 70k DOF; the factorisation
    and blocks of several right-hand sides repeated). With it such a solve takes about
    twice as long (0.044 s instead of 0.021 s at 70k DOF), a block of 6 or 12 the same.

    Parameters
    ----------
    lib : ctypes.CDLL
        MKL's runtime library.

    Returns
    -------
    int
        MKL's maximum number of threads, at least 1.
    """
    try:
        threads = int(lib.MKL_Get_Max_Threads())
    except AttributeError:
        threads = 1
    return max(threads, 1)


def _pardiso_call(
    fn: Callable[..., object],
    arrays: tuple[NDArray[np.generic], ...],
    n: int,
    phase: int,
    b: NDArray[np.float64] | None,
) -> tuple[NDArray[np.float64], int]:
    """One call of MKL's ``pardiso`` (LP64) for ``mtype = 2``: x and the error code.

    ``arrays`` are pt (64 int64), a, ia, ja (1-based int32), perm and iparm (64 int32);
    b is (n, k) Fortran-ordered float64, or None (a dummy right-hand side).
    """
    pt, a, ia, ja, perm, iparm = arrays
    rhs = np.zeros((n, 1), order="F") if b is None else b
    x = np.zeros_like(rhs, order="F")
    err = ctypes.c_int32(0)
    i32 = ctypes.c_int32

    def ptr(v: NDArray[np.generic]) -> ctypes.c_void_p:
        return ctypes.c_void_p(int(v.ctypes.data))

    one = i32(1)
    fn(
        ptr(pt),
        ctypes.byref(one),  # maxfct
        ctypes.byref(one),  # mnum
        ctypes.byref(i32(2)),  # mtype: real symmetric positive definite
        ctypes.byref(i32(phase)),
        ctypes.byref(i32(n)),
        ptr(a),
        ptr(ia),
        ptr(ja),
        ptr(perm),
        ctypes.byref(i32(rhs.shape[1])),
        ptr(iparm),
        ctypes.byref(i32(0)),  # msglvl
        ptr(rhs),
        ptr(x),
        ctypes.byref(err),
    )
    return x, int(err.value)


def _check_finite(x: NDArray[np.float64]) -> None:
    """A solve of an indefinite matrix by a Cholesky backend gives non-finite values."""
    if not np.all(np.isfinite(x)):
        raise InputError("K - sigma M", "not positive definite", "a positive definite matrix")
