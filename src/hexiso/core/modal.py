"""Modes of any (K, M[, C]) system: frequencies, shapes, damping, classification.

Symmetric hexapods always have degenerate pairs of modes (docs/theory.md,
subsection "Modes and their presentation"): an
eigenvector inside such a pair is only defined up to a rotation within the pair. This
module makes the basis of each degenerate cluster canonical by aligning it with the DOF
axes that dominate the cluster, so that repeated runs and different platforms print the
same shapes; comparisons of shapes should still use invariants (:func:`subspace_angle`)
and reports of repeated modes the quantities of their group (:meth:`Modes.groups`), which
do not depend on the basis chosen inside it.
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

__all__ = ["DOF_NAMES", "REPEATED_RTOL", "ModeGroup", "Modes", "modes", "subspace_angle"]

Array = NDArray[np.float64]

#: DOF names in the order used everywhere.
DOF_NAMES: tuple[str, ...] = ("x", "y", "z", "rx", "ry", "rz")

#: Relative eigenvalue gap under which two modes are treated as one degenerate cluster.
DEGENERACY_TOLERANCE = 1e-6

#: Relative frequency difference under which modes are reported as one group of repeated
#: modes (:meth:`Modes.groups`). Two modes a relative frequency gap delta apart have shapes
#: that a relative change eps of the stiffness or mass turns into each other by an angle
#: of up to about eps / (2 delta) rad (Davis-Kahan). A design file states its values to
#: five or six significant digits (eps ~ 1e-6: 14.233 kg, 0.19728 kg m^2), so below
#: delta = 1e-4 such a change turns the shapes by more than 5e-3 rad and a per-mode
#: energy share or coupling moves in its second decimal: it is no longer the design's.
#: Repeated modes of a symmetric design come out of the solver some 1e-15 apart; modes
#: 1e-4 apart also print as one frequency in the 4-decimal table at 1 Hz.
REPEATED_RTOL = 1e-4


@dataclass(frozen=True, eq=False)
class ModeGroup:
    """Modes whose frequencies agree to a relative tolerance, as one group.

    Attributes
    ----------
    modes : tuple of int
        The modes of the group, 0-based indices into :class:`Modes`, ascending.
    frequency_hz : float
        Mean undamped natural frequency of the group, Hz.
    frequency_range_hz : (float, float)
        Lowest and highest frequency of the group, Hz.
    energy : (n,) ndarray
        Share of the group's diagonal modal kinetic energy in each DOF (sums to 1),
        dimensionless; independent of the basis chosen inside the group.
    dominant : tuple of str
        The p DOFs (p = number of modes of the group) holding most of :attr:`energy`,
        in DOF order.
    coupling : float
        ``1 - (share of the p DOFs of dominant)``: 0 when the group's p modes lie in p
        DOFs, dimensionless.
    names : tuple of str
        The DOF names of :attr:`energy`.

    Notes
    -----
    With the group's mass-normalised shapes Phi (n x p, ``Phi^T M Phi = I``), the DOF k
    holds ``E_k = M_kk sum_j Phi_kj^2 = M_kk (Phi Phi^T)_kk`` of the group's diagonal
    kinetic energy, and ``energy = E / sum(E)``. Any other mass-normalised basis of the
    same subspace is ``Phi Q`` with Q orthogonal (p x p), and ``Phi Q Q^T Phi^T =
    Phi Phi^T``: the energy, its p dominant DOFs and the coupling are the same for every
    basis, where the per-mode shares of :class:`Modes` are not. For a group of one mode,
    ``energy`` is that mode's column of :attr:`Modes.energy_shares`; its ``dominant`` is
    the DOF of most energy, which can differ from :attr:`Modes.dominant_dof` (the note's
    Eq. 15 reading: the largest component, m and rad mixed).
    """

    modes: tuple[int, ...]
    frequency_hz: float
    frequency_range_hz: tuple[float, float]
    energy: Array
    dominant: tuple[str, ...]
    coupling: float
    names: tuple[str, ...]

    @property
    def size(self) -> int:
        """The number of modes of the group."""
        return len(self.modes)

    @property
    def is_coupled(self) -> bool:
        """Whether the p dominant DOFs hold less than :attr:`Modes.PURE_SHARE` of the
        group's energy (the group's form of :attr:`Modes.is_coupled`)."""
        return self.coupling > 1.0 - Modes.PURE_SHARE

    def energy_split(self, count: int) -> list[tuple[str, float]]:
        """The ``count`` DOF holding most of the group's energy, with their shares (0-1)."""
        order = _by_share(self.energy)[:count]
        return [(self.names[k], float(self.energy[k])) for k in order]

    def as_dict(self) -> dict[str, object]:
        """JSON-ready: ``modes`` 1-based, Hz, energy shares in DOF order."""
        return {
            "modes": [i + 1 for i in self.modes],
            "frequency_hz": self.frequency_hz,
            "frequency_range_hz": list(self.frequency_range_hz),
            "energy": self.energy.tolist(),
            "dominant": list(self.dominant),
            "coupling": self.coupling,
        }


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
    mass_diagonal : (n,) ndarray
        The diagonal M_kk of the mass matrix the shapes are normalised with (kg, kg m^2).

    Notes
    -----
    The shapes, dominant DOF, coupling and energy shares of repeated modes (equal
    frequencies) belong to one basis of their subspace, the canonical one of the module
    docstring: any rotation of it is as valid. :meth:`groups` gives the quantities of
    such a group that do not depend on the basis.
    """

    frequencies_hz: Array
    shapes: Array
    shapes_eq15: Array
    damping_ratios: Array
    damped_frequencies_hz: Array
    dominant_dof: tuple[str, ...]
    coupling: Array
    energy_shares: Array
    mass_diagonal: Array

    #: A mode is called pure when one DOF holds at least this share of its energy.
    PURE_SHARE: ClassVar[float] = 0.9

    @property
    def is_coupled(self) -> NDArray[np.bool_]:
        """Per mode, whether no DOF holds :attr:`PURE_SHARE` (90 %) of its energy."""
        return np.asarray(np.max(self.energy_shares, axis=0) < self.PURE_SHARE)

    def energy_split(self, j: int, count: int = 2) -> list[tuple[str, float]]:
        """The ``count`` DOF holding most of mode j's energy, with their shares (0-1)."""
        names = self.names()
        order = np.argsort(self.energy_shares[:, j])[::-1][:count]
        return [(names[k], float(self.energy_shares[k, j])) for k in order]

    def names(self) -> tuple[str, ...]:
        """The DOF names: :data:`DOF_NAMES` for 6 DOF, else q1, q2, ..."""
        n = self.shapes.shape[0]
        return DOF_NAMES if n == 6 else tuple(f"q{i + 1}" for i in range(n))

    def groups(self, rtol: float = REPEATED_RTOL) -> tuple[ModeGroup, ...]:
        """The modes grouped by frequency, each group with its basis-free quantities.

        Parameters
        ----------
        rtol : float
            Modes join a group when their frequency differs from the group's first one
            by at most ``rtol`` times the larger of the two (:data:`REPEATED_RTOL`).

        Returns
        -------
        tuple of ModeGroup
            Every mode in exactly one group, in ascending frequency; a mode that is not
            repeated is a group of one.
        """
        if not 0.0 <= rtol < 1.0:
            raise InputError("rtol", rtol, "a relative tolerance in [0, 1)")
        names = self.names()
        out = []
        for members in _clusters(self.frequencies_hz, rtol):
            phi = self.shapes[:, members]
            e = self.mass_diagonal * np.sum(phi**2, axis=1)
            e = e / np.sum(e)
            p = len(members)
            top = np.sort(_by_share(e)[:p])
            f = self.frequencies_hz[members]
            out.append(
                ModeGroup(
                    modes=tuple(members),
                    frequency_hz=float(np.mean(f)),
                    frequency_range_hz=(float(f[0]), float(f[-1])),
                    energy=e,
                    dominant=tuple(names[k] for k in top),
                    coupling=float(max(1.0 - np.sum(e[top]), 0.0)),
                    names=names,
                )
            )
        return tuple(out)

    def repeated(self, rtol: float = REPEATED_RTOL) -> tuple[ModeGroup, ...]:
        """The groups of :meth:`groups` with more than one mode."""
        return tuple(g for g in self.groups(rtol) if g.size > 1)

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
            "groups": [g.as_dict() for g in self.repeated()],
            "repeated_rtol": REPEATED_RTOL,
            "per_mode_of_groups": (
                "groups lists the repeated modes (frequencies within repeated_rtol, relative), "
                "the others are described by the per-mode keys; the modes of a group can be "
                "any mix of each other, so their mode_shapes, dominant_dof, coupling, "
                "energy_shares and coupled belong to the one basis hexiso chooses (aligned "
                "with the DOF axes), not to the design: read the group's energy (shares in "
                "DOF order x y z rx ry rz), dominant and coupling (1 - share of its "
                "dominant DOFs)"
            ),
        }


def _by_share(e: Array) -> NDArray[np.intp]:
    """DOF indices by decreasing share, shares equal to 1e-9 in DOF order (so that the
    round-off of symmetric designs does not pick the order)."""
    return np.lexsort((np.arange(e.size), -np.round(e, 9)))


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
    return Modes(freq, V, eq15, zeta, fd, dominant, coupling, energy, np.diag(Mc).copy())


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
