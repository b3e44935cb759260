"""Modes of any (K, M[, C]) system: frequencies, shapes, damping, classification.

Symmetric hexapods always have degenerate pairs of modes (docs/theory.md,
subsection "Modes and their presentation"): an
eigenvector inside such a pair is only defined up to a rotation within the pair. This
module makes the basis of each degenerate cluster canonical by aligning it with the DOF
axes that dominate the cluster, so that repeated runs and different platforms print the
same shapes; comparisons of shapes should still use invariants (:func:`subspace_angle`).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from hexiso.core.checks import has_non_number
from hexiso.core.numerical_range import range_defect
from hexiso.errors import InputError

__all__ = ["DOF_NAMES", "Modes", "modes", "subspace_angle"]

Array = NDArray[np.float64]

#: DOF names in the order used everywhere.
DOF_NAMES: tuple[str, ...] = ("x", "y", "z", "rx", "ry", "rz")

#: Relative eigenvalue gap under which two modes are treated as one degenerate cluster.
DEGENERACY_TOLERANCE = 1e-6


@dataclass(frozen=True, eq=False)
class Modes:
    """Modes of a 6-DOF (or any n-DOF) system, in ascending frequency.

    Attributes
    ----------
    frequencies_hz : (n,) ndarray
        Undamped natural frequencies, Hz.
    shapes : (n, n) ndarray
        Mass-normalised mode shapes, one per column (``shapes.T @ M @ shapes = I``).
        Units mix m and rad per unit modal coordinate.
    shapes_eq15 : (n, n) ndarray
        The same shapes scaled as in the note's Eq. 15: the largest-magnitude component
        of each column is +1.
    damping_ratios : (n,) ndarray
        Modal damping ratios zeta (zeros when undamped). From the complex eigenvalues
        when C is not zero, matched to the undamped modes.
    damped_frequencies_hz : (n,) ndarray
        Damped natural frequencies |Im(s)| / 2 pi, Hz (equal to ``frequencies_hz`` when
        undamped; 0 for an overdamped mode).
    dominant_dof : tuple of str
        Per mode, the DOF of the largest Eq. 15 component (the note's reading of its
        Eq. 15 and Table 5).
    coupling : (n,) ndarray
        Per mode, the fraction of the diagonal modal kinetic energy
        ``M_jj phi_j^2 / sum_k M_kk phi_k^2`` that lies outside the dominant DOF:
        0 for a pure single-DOF mode, dimensionless.
    energy_shares : (n, n) ndarray
        Column j: the shares ``M_kk phi_kj^2 / sum_i M_ii phi_ij^2`` of mode j's diagonal
        modal kinetic energy in each DOF k (each column sums to 1), dimensionless.
    """

    frequencies_hz: Array
    shapes: Array
    shapes_eq15: Array
    damping_ratios: Array
    damped_frequencies_hz: Array
    dominant_dof: tuple[str, ...]
    coupling: Array
    energy_shares: Array

    #: A mode is called pure when one DOF holds at least this share of its energy.
    PURE_SHARE: ClassVar[float] = 0.9

    @property
    def is_coupled(self) -> NDArray[np.bool_]:
        """Per mode, whether no DOF holds :attr:`PURE_SHARE` (90 %) of its energy."""
        return np.asarray(np.max(self.energy_shares, axis=0) < self.PURE_SHARE)

    def energy_split(self, j: int, count: int = 2) -> list[tuple[str, float]]:
        """The ``count`` DOF holding most of mode j's energy, with their shares (0-1)."""
        names = (
            DOF_NAMES
            if self.energy_shares.shape[0] == 6
            else tuple(f"q{i + 1}" for i in range(self.energy_shares.shape[0]))
        )
        order = np.argsort(self.energy_shares[:, j])[::-1][:count]
        return [(names[k], float(self.energy_shares[k, j])) for k in order]

    @property
    def omega(self) -> Array:
        """Natural circular frequencies, rad/s."""
        return 2.0 * np.pi * self.frequencies_hz

    @property
    def overdamped(self) -> NDArray[np.bool_]:
        """Per mode, whether it is overdamped (zeta > 1: two real poles, no oscillation)."""
        return np.asarray(self.damping_ratios > 1.0)

    @property
    def kappa(self) -> float:
        """The dynamic isotropy index f_max / f_min (note Eq. 4)."""
        return float(self.frequencies_hz[-1] / self.frequencies_hz[0])

    def as_dict(self) -> dict[str, object]:
        """JSON-ready dictionary of the modal results (SI units, Hz)."""
        return {
            "frequencies_hz": self.frequencies_hz.tolist(),
            "mode_shapes": self.shapes_eq15.T.tolist(),
            "dominant_dof": list(self.dominant_dof),
            "damping_ratios": self.damping_ratios.tolist(),
            "damped_frequencies_hz": self.damped_frequencies_hz.tolist(),
            "coupling": self.coupling.tolist(),
            "overdamped": self.overdamped.tolist(),
            "energy_shares": self.energy_shares.T.tolist(),
            "coupled": self.is_coupled.tolist(),
        }


def _check_matrix(name: str, A: ArrayLike, n: int | None = None) -> Array:
    shape = f"({n}, {n})" if n else "square"
    if has_non_number(A):
        raise InputError(name, A, f"a {shape} matrix of numbers")
    try:
        arr = np.asarray(A, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InputError(name, A, f"a {shape} matrix of numbers") from None
    if (
        arr.ndim != 2
        or arr.shape[0] != arr.shape[1]
        or arr.shape[0] == 0
        or (n is not None and arr.shape[0] != n)
    ):
        raise InputError(name, arr.shape, f"a non-empty {shape} matrix")
    if not np.all(np.isfinite(arr)):
        raise InputError(name, "non-finite entries", "finite numbers only")
    scale = max(float(np.max(np.abs(arr))), 1e-300)
    if not np.allclose(arr, arr.T, rtol=0, atol=1e-10 * scale):
        raise InputError(name, "not symmetric", "a symmetric matrix")
    return 0.5 * (arr + arr.T)


def _clusters(values: Array, tol: float) -> list[list[int]]:
    groups: list[list[int]] = [[0]]
    for i in range(1, len(values)):
        ref = values[groups[-1][0]]
        if abs(values[i] - ref) <= tol * max(abs(ref), abs(values[i]), 1e-300):
            groups[-1].append(i)
        else:
            groups.append([i])
    return groups


def _canonical_basis(V: Array, M: Array) -> Array:
    """Rotate an M-orthonormal basis of a degenerate cluster to align with DOF axes.

    For a cluster of p modes, the p DOF rows whose p x p block of V is best conditioned
    with the largest determinant are chosen; the basis is transformed so that this
    block becomes the identity (each mode has a unit component in "its" DOF and none in
    the others of the set), then made M-orthonormal again by a symmetric (Loewdin)
    orthogonalisation, which changes it as little as possible.
    """
    n, p = V.shape
    if p == 1:
        return V
    candidates = itertools.combinations(range(n), p)
    # p <= n (p M-orthonormal vectors of n DOFs): there is a first choice of p rows
    first = next(candidates)
    best = (abs(float(np.linalg.det(V[list(first), :]))), first)
    for rows in candidates:
        det = abs(float(np.linalg.det(V[list(rows), :])))
        if det > best[0] * (1 + 1e-9):
            best = (det, rows)
    if best[0] < 1e-12 * float(np.max(np.abs(V))) ** p:
        return V
    W = V @ np.linalg.inv(V[list(best[1]), :])
    G = W.T @ M @ W
    w, Q = np.linalg.eigh(G)
    return np.asarray(W @ (Q @ np.diag(1.0 / np.sqrt(w)) @ Q.T))


def modes(K: ArrayLike, M: ArrayLike, C: ArrayLike | None = None) -> Modes:
    """Natural frequencies, mode shapes and damping of ``M q'' + C q' + K q = 0``.

    Parameters
    ----------
    K : (n, n) array_like
        Stiffness matrix, symmetric positive semi-definite (SI).
    M : (n, n) array_like
        Mass matrix, symmetric positive definite (SI).
    C : (n, n) array_like, optional
        Damping matrix, symmetric (SI). None or zero for undamped modes.

    Returns
    -------
    Modes

    Notes
    -----
    Undamped modes come from the generalised symmetric eigenproblem (K, M) (note
    Eq. 2). With damping, the 2n complex eigenvalues s of the first-order form are
    matched to the undamped modes by the largest M-weighted projection of their
    eigenvectors; ``zeta = -Re(s)/|s|``. Degenerate clusters are given a canonical basis
    (module docstring).

    Examples
    --------
    Two unit masses tied to the ground and to each other by 1000 N/m springs:

    >>> import numpy as np
    >>> from hexiso.core.modal import modes
    >>> K, M = 1000.0 * np.array([[2.0, -1.0], [-1.0, 2.0]]), np.eye(2)  # N/m, kg
    >>> np.round(modes(K, M).frequencies_hz, 3)  # sqrt(k/m), sqrt(3 k/m) over 2 pi
    array([5.033, 8.717])

    The note's cubic hexapod (710 N/m struts) with the reference payload (Table 5):

    >>> from hexiso import Hexapod, IsolationSystem, RigidPayload
    >>> payload = RigidPayload(14.233, [0.0, 0.0, 0.03592], [0.19728, 0.19728, 0.20323])
    >>> system = IsolationSystem(Hexapod.cubic(0.178), payload, 710.0)
    >>> np.round(modes(system.stiffness_matrix(), system.mass_matrix()).frequencies_hz, 2)
    array([1.  , 1.  , 1.59, 2.34, 2.34, 2.9 ])
    """
    Kc = _check_matrix("K", K)
    n = Kc.shape[0]
    Mc = _check_matrix("M", M, n)
    try:
        scipy.linalg.cholesky(Mc)
    except np.linalg.LinAlgError:
        raise InputError("M", "not positive definite", "a positive definite mass matrix") from None
    defect = range_defect(Kc, Mc)
    if defect is not None:
        raise InputError(
            "K, M",
            defect,
            "a system whose modes double precision resolves (docs/theory.md, section 10)",
        )
    lam, V = scipy.linalg.eigh(Kc, Mc)
    if np.any(lam <= 0):
        raise InputError("K", f"eigenvalue {lam.min():.3g}", "a positive definite stiffness")
    for group in _clusters(lam, DEGENERACY_TOLERANCE):
        if len(group) > 1:
            V[:, group] = _canonical_basis(V[:, group], Mc)
    # A deterministic sign: largest component positive.
    idx = np.argmax(np.abs(V), axis=0)
    V = V * np.sign(V[idx, np.arange(n)])
    freq = np.sqrt(lam) / (2.0 * np.pi)
    eq15 = V / V[idx, np.arange(n)]
    energy = np.diag(Mc)[:, None] * V**2
    energy = energy / np.sum(energy, axis=0)
    names = DOF_NAMES if n == 6 else tuple(f"q{i + 1}" for i in range(n))
    dominant = tuple(names[i] for i in idx)
    coupling = 1.0 - energy[idx, np.arange(n)]

    zeta = np.zeros(n)
    fd = freq.copy()
    if C is not None:
        Cc = _check_damping(C, n)
        if np.any(Cc):
            zeta, fd = _damping(Kc, Mc, Cc, V, 2.0 * np.pi * freq)
    return Modes(freq, V, eq15, zeta, fd, dominant, coupling, energy)


def _check_damping(C: ArrayLike, n: int) -> Array:
    """C as a symmetric positive semi-definite (n, n) array, else an InputError."""
    Cc = _check_matrix("C", C, n)
    with np.errstate(all="ignore"):
        ev = np.linalg.eigvalsh(Cc)
    scale = float(np.max(np.abs(ev)))
    if not np.isfinite(scale):
        raise InputError("C", "eigenvalues beyond double precision", "a smaller damping matrix")
    if ev[0] < -1e-10 * scale:
        raise InputError(
            "C", f"eigenvalue {ev[0]:.3g}", "a symmetric positive semi-definite damping matrix"
        )
    return Cc


def _damping(K: Array, M: Array, C: Array, V: Array, omega: Array) -> tuple[Array, Array]:
    """Damping ratios and damped frequencies (Hz) matched to the undamped modes V.

    A classically damped system (``V^T C V`` diagonal, as for C proportional to K) has
    the exact modal ratios ``zeta_j = c_j / (2 sqrt(k_j m_j)) = c_j / (2 omega_j)`` in
    mass-normalised coordinates (docs/theory.md, section 3), for any size of C: an
    overdamped mode (zeta > 1) has two real poles and a damped frequency of 0. Otherwise
    the complex eigenvalues of the first-order form decide (:func:`_damped`).
    """
    with np.errstate(all="ignore"):
        Cm = V.T @ C @ V
    if not np.all(np.isfinite(Cm)):
        raise InputError("C", "modal damping beyond double precision", "a smaller damping matrix")
    d = np.diag(Cm)
    off = Cm - np.diag(d)
    root = np.sqrt(np.abs(d))
    if np.all(np.abs(off) <= 1e-9 * np.outer(root, root) + 1e-300):
        zeta = d / (2.0 * omega)
        under = np.minimum(zeta, 1.0)
        fd = omega * np.sqrt(1.0 - under**2) / (2.0 * np.pi)
        return zeta, fd
    return _damped(K, M, C, V)


def _damped(K: Array, M: Array, C: Array, V: Array) -> tuple[Array, Array]:
    """Damping ratios and damped frequencies matched to the undamped modes V."""
    n = K.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    s, X = np.linalg.eig(A)
    zeta = np.zeros(n)
    fd = np.zeros(n)
    phys = X[:n, :]
    # Overlap of each state eigenvector (displacement part) with each undamped mode.
    overlap = np.abs(V.T @ M @ phys)
    overlap = overlap / np.maximum(np.linalg.norm(overlap, axis=0), 1e-300)
    # Greedy one-to-one assignment: undamped mode j takes the conjugate pair (or the
    # two real roots) with the largest overlap.
    taken = np.zeros(2 * n, bool)
    for j in range(n):
        order = np.argsort(-overlap[j])
        picks = [k for k in order if not taken[k]][:2]
        taken[picks] = True
        sk = s[picks]
        if np.all(np.abs(sk.imag) > 1e-12 * np.abs(sk)):
            root = sk[np.argmax(sk.imag)]
            zeta[j] = -root.real / abs(root)
            fd[j] = abs(root.imag) / (2 * math.pi)
        else:  # overdamped (or critically damped): two real roots
            r = np.sort(sk.real)
            wn = math.sqrt(abs(r[0] * r[1]))
            zeta[j] = -(r[0] + r[1]) / (2 * wn) if wn > 0 else math.inf
            fd[j] = 0.0
    return zeta, fd


def subspace_angle(A: ArrayLike, B: ArrayLike) -> float:
    """Largest principal angle between the column spaces of A and B, rad.

    Use it to compare mode shapes of degenerate clusters, which are defined only up to
    a rotation within the cluster.
    """
    return float(np.max(scipy.linalg.subspace_angles(np.asarray(A, float), np.asarray(B, float))))
