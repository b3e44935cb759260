"""The factorisation backends behind ``factorize`` and the time split of the Lanczos.

References: dense LAPACK (``numpy.linalg.solve``, ``scipy.linalg.eigh``) on the same
matrices; the flop count of the LU of a tridiagonal matrix by hand (one division and one
multiply-subtract per eliminated column: 3 (n - 1)).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la
import scipy.sparse as sp

from hexiso.core import backends
from hexiso.core.eigen import auto_backend, eigenmodes, factorize
from hexiso.errors import InputError

INSTALLED = [n for n in backends.BACKENDS if backends.available(n)]


def _spd(n=300, seed=0):
    """A sparse SPD matrix with a banded random pattern (full symmetric storage)."""
    rng = np.random.default_rng(seed)
    A = sp.random(n, n, density=0.02, random_state=rng)
    A = A + A.T + sp.diags(rng.uniform(0.5, 1.0, n) + abs(A + A.T).sum(axis=1).A1)
    return sp.csr_matrix(A)


def _mass(n=300):
    return sp.diags(np.linspace(1.0, 2.0, n), format="csr")


@pytest.mark.parametrize("name", INSTALLED)
def test_backend_solves_full_symmetric_input(name):
    # the full matrix is passed: the PARDISO backend must hand MKL its upper triangle
    A = _spd()
    b = np.random.default_rng(1).standard_normal((A.shape[0], 3))
    x = factorize(A, name).solve(b)
    np.testing.assert_allclose(x, np.linalg.solve(A.toarray(), b), rtol=1e-10, atol=1e-12)


@pytest.mark.skipif("pardiso" not in INSTALLED, reason="pypardiso (hexiso[mkl]) not installed")
def test_pardiso_refuses_an_indefinite_matrix():
    A = sp.csr_matrix(_spd() - 3.0 * sp.identity(300) * abs(_spd()).max())
    with pytest.raises(InputError):
        factorize(A, "pardiso").solve(np.ones(300))


def test_backend_frequencies_agree_to_1e_9():
    K, M = _spd(), _mass()
    ref = np.sqrt(la.eigh(K.toarray(), M.toarray(), eigvals_only=True)[:8]) / (2 * np.pi)
    for name in INSTALLED:
        if name == "superlu":
            continue
        f, _, fac = eigenmodes(K, M, n_modes=8, solver=name)
        assert fac.method == name
        np.testing.assert_allclose(f, ref, rtol=1e-9)


def test_auto_is_the_first_installed_of_the_measured_order():
    first = next(n for n in backends.AUTO_ORDER if backends.available(n))
    assert auto_backend() == first
    assert factorize(_spd(50), "auto").method == first


def test_unknown_solver_rejected():
    with pytest.raises(InputError):
        factorize(_spd(50), "umfpack")


def test_superlu_flop_count_of_a_tridiagonal_matrix():
    n = 50
    A = sp.diags([-np.ones(n - 1), 4 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1], format="csc")
    assert factorize(A, "superlu-sym").flops == 3 * (n - 1)


@pytest.mark.skipif("pardiso" not in INSTALLED, reason="pypardiso (hexiso[mkl]) not installed")
def test_pardiso_reports_fill_and_flops():
    fac = factorize(_spd(), "pardiso")
    assert fac.fill >= _spd().nnz // 2
    assert fac.flops is not None and fac.flops > 0


def _elasticity_like(m=12):
    """An SPD matrix like a 3D solid's stiffness: a 7-point Laplacian on an m^3 grid
    coupled to three DOFs per node (n = 3 m^3), large enough for PARDISO's parallel
    substitution on two threads."""
    L1 = sp.diags([-np.ones(m - 1), 2.0 * np.ones(m), -np.ones(m - 1)], [-1, 0, 1])
    eye = sp.identity(m)
    L = (
        sp.kron(sp.kron(L1, eye), eye)
        + sp.kron(sp.kron(eye, L1), eye)
        + sp.kron(sp.kron(eye, eye), L1)
    )
    C = np.array([[2.0, 0.5, 0.2], [0.5, 2.0, 0.5], [0.2, 0.5, 2.0]])
    return sp.csr_matrix(sp.kron(L, C) + 1e-3 * sp.identity(3 * m**3))


@pytest.mark.skipif(not backends.pardiso_available(), reason="hexiso[mkl] not installed")
def test_pardiso_repeats_bit_for_bit():
    # without conditional numerical reproducibility (iparm(34)) about one solve of one
    # right-hand side in 25 differed from the others in its last bits on two
    # threads; a single-threaded MKL repeats either way
    A = _elasticity_like()
    rng = np.random.default_rng(2)
    b, B = rng.standard_normal(A.shape[0]), rng.standard_normal((A.shape[0], 12))
    first = factorize(A, "pardiso")
    x = first.solve(b)
    assert all(np.array_equal(first.solve(b), x) for _ in range(300))
    second = factorize(A, "pardiso")  # a second live handle of the same matrix
    assert np.array_equal(second.solve(b), x)
    assert np.array_equal(second.solve(B), first.solve(B))
    # and as accurate as CHOLMOD (the default install's backend), 1e-15 here
    res = np.linalg.norm(A @ x - b) / np.linalg.norm(b)
    if backends.cholmod_available():
        y = factorize(A, "cholmod").solve(b)
        assert res <= 10.0 * max(np.linalg.norm(A @ y - b) / np.linalg.norm(b), 1e-16)
    assert res < 1e-13


def test_lanczos_time_split_recorded():
    tm: dict[str, float] = {}
    eigenmodes(_spd(), _mass(), n_modes=6, timings=tm)
    assert set(tm) == {"factorise", "solves", "orthogonalisation", "Rayleigh-Ritz"}
    assert all(v >= 0.0 for v in tm.values())


def test_block_lanczos_gives_the_same_bits_at_any_openblas_thread_count():
    """The block Lanczos runs OpenBLAS on one thread: the caller's thread setting does not
    change a bit, not even the basis of a degenerate pair (a square membrane's modes come
    in pairs; with two threads they were another rotation of each pair, by up to 0.03)."""
    from threadpoolctl import threadpool_limits

    n = 90
    T = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
    I = sp.identity(n)
    K = (sp.kron(T, I) + sp.kron(I, T)).tocsr() * 1e6
    M = sp.identity(n * n, format="csr")
    runs = []
    for threads in (1, 2):
        with threadpool_limits(threads, user_api="blas"):
            f, v, _ = eigenmodes(K, M, n_modes=40, solver="superlu-sym")
        runs.append((f, v))
    assert np.array_equal(runs[0][0], runs[1][0])
    assert np.array_equal(runs[0][1], runs[1][1])
