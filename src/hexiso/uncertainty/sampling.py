"""Samples of the deviations, chunk by chunk, independent of who computes them.

Chunk ``i`` of a run (samples ``i * chunk_size`` to the next chunk) is drawn from its own
stream: plain Monte Carlo from ``numpy.random.SeedSequence(seed).spawn(n_chunks)[i]``,
Sobol from the scrambled sequence of ``scipy.stats.qmc.Sobol(d, scramble=True,
seed=seed)`` fast-forwarded to the chunk's first point. The chunks are fixed by the
sample count and ``chunk_size``, so one worker or many draw the same samples.

Uniforms ``u`` in (0, 1) become deviations through the inverse distribution functions
(``sigma * Phi^-1(u)``, the truncated normal's quantile, ``half_width * (2u - 1)``);
correlations act on the normal scores ``Phi^-1(u)`` (a Gaussian copula).
"""

from __future__ import annotations

import warnings

import numpy as np
from numpy.typing import NDArray
from scipy.special import ndtr, ndtri
from scipy.stats import qmc

from hexiso.errors import InputError
from hexiso.uncertainty.spec import UncertaintySpec

__all__ = [
    "EDGE",
    "chunk_deviations",
    "chunk_uniforms",
    "correlation_matrix",
    "deviations_from_uniforms",
    "unit_bound",
]

Array = NDArray[np.float64]

#: Uniforms are kept this far inside (0, 1): Phi^-1 stays finite (about 8.2 sigmas).
EDGE = 1e-16


def unit_bound(kind: str, truncate_sigmas: float = float("inf")) -> float:
    """The largest magnitude of a deviation of unit scale that the sampler draws.

    ``-Phi^-1(EDGE)`` (8.22) for a normal deviation, the smaller of ``truncate_sigmas``
    and 8.22 for a truncated normal one, 1 for a uniform one; with correlations too, as
    the copula's uniforms are kept within [EDGE, 1 - EDGE] as well.
    """
    if kind == "uniform":
        return 1.0
    z = float(-ndtri(EDGE))
    return min(z, truncate_sigmas) if kind == "truncated-normal" else z


def chunk_uniforms(spec: UncertaintySpec, index: int) -> Array:
    """The uniforms of chunk ``index``, (m, d), in (0, 1).

    Parameters
    ----------
    spec : UncertaintySpec
    index : int
        0 <= index < ``spec.n_chunks``.
    """
    if not 0 <= index < spec.n_chunks:
        raise InputError("chunk", index, f"a chunk index from 0 to {spec.n_chunks - 1}")
    start, stop = spec.chunk_bounds(index)
    m, d = stop - start, spec.dimension
    if spec.method == "sobol":
        engine = qmc.Sobol(d, scramble=True, seed=spec.seed)
        with warnings.catch_warnings():
            # balance needs powers of 2: the chunks are, the last one may not be
            warnings.simplefilter("ignore", UserWarning)
            if start:
                engine.fast_forward(start)
            u = engine.random(m)
    else:
        seq = np.random.SeedSequence(spec.seed).spawn(spec.n_chunks)[index]
        u = np.random.default_rng(seq).random((m, d))
    return np.clip(u, EDGE, 1.0 - EDGE)


def correlation_matrix(spec: UncertaintySpec) -> Array | None:
    """The (d, d) correlation of the normal scores, None without correlations.

    Raises
    ------
    InputError
        Naming ``uncertainty.correlations`` when a key is not varied, a pair is given
        twice, the two keys have different column counts, a coefficient is outside
        (-1, 1) or the matrix is not positive definite.
    """
    if not spec.correlations:
        return None
    sl = spec.slices()
    C = np.eye(spec.dimension)
    seen: set[frozenset[str]] = set()
    for a, b, rho in spec.correlations:
        pair = [a, b, rho]
        if frozenset((a, b)) in seen:
            raise InputError("uncertainty.correlations", pair, "each pair of keys once")
        seen.add(frozenset((a, b)))
        for k in (a, b):
            if k not in sl:
                raise InputError("uncertainty.correlations", pair, f"keys that vary ({k} does not)")
        if a == b:
            raise InputError("uncertainty.correlations", pair, "two different keys")
        ia, ib = range(spec.dimension)[sl[a]], range(spec.dimension)[sl[b]]
        if len(ia) != len(ib):
            raise InputError("uncertainty.correlations", pair, "two keys with as many columns each")
        if not -1.0 < rho < 1.0:
            raise InputError("uncertainty.correlations", pair, "a coefficient in (-1, 1)")
        for i, j in zip(ia, ib, strict=True):
            C[i, j] = C[j, i] = rho
    if np.min(np.linalg.eigvalsh(C)) <= 1e-12:
        raise InputError(
            "uncertainty.correlations",
            [list(c) for c in spec.correlations],
            "coefficients that make a positive definite correlation matrix",
        )
    return C


def _standard(kind: str, u: Array, truncate: float) -> Array:
    """Deviations of unit scale from uniforms."""
    if kind == "uniform":
        return 2.0 * u - 1.0
    if kind == "truncated-normal":
        lo = ndtr(-truncate)
        return np.asarray(ndtri(lo + u * (1.0 - 2.0 * lo)))
    return np.asarray(ndtri(u))


def chunk_deviations(spec: UncertaintySpec, index: int) -> Array:
    """The deviations of chunk ``index``, (m, d), in units of each key's scale.

    Column j of key k is ``scale_k * z`` with z the unit deviation of the key's
    distribution (absolute, in the key's unit, or relative for ``relative_sigma``).
    """
    return deviations_from_uniforms(spec, chunk_uniforms(spec, index))


def deviations_from_uniforms(spec: UncertaintySpec, u: Array) -> Array:
    """The deviations (m, d) of uniforms (m, d) in (0, 1), the correlations applied."""
    C = correlation_matrix(spec)
    if C is not None:
        z = ndtri(u) @ np.linalg.cholesky(C).T
        u = np.clip(ndtr(z), EDGE, 1.0 - EDGE)
    out = np.empty_like(u)
    for v, s in zip(spec.variations, spec.slices().values(), strict=True):
        dist = v.distribution
        out[:, s] = dist.scale * _standard(dist.kind, u[:, s], dist.truncate_sigmas)
    return out
