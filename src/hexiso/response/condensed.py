"""A Craig-Bampton payload condensed on its boundary once, for every isolator it sits on.

The Schur solve of :mod:`hexiso.response.solve` eliminates the payload's modal
coordinates at each frequency: with ``d_q = k_q - omega^2 + i omega c_q`` (the diagonal
modal dynamic stiffness), ``M_qb`` the modal-boundary mass coupling and ``R = [R_b, R_q]``
the output rows,

    S_q(omega) = omega^4 M_qb^T diag(1 / d_q) M_qb          (6, 6)
    G_q(omega) = omega^2 R_q diag(1 / d_q) M_qb             (p, 6)

are the only terms that involve the modes, and no isolator changes them: they depend on
the payload alone. For an isolator with strut Jacobian ``J`` (boundary columns), base
Jacobian ``J_B`` and strut impedances ``z`` (docs/theory.md, sections 2-3),

    S = -omega^2 M_bb + i omega C_bb + K_bb + J^T diag(z) J - S_q,   P = J^T diag(z) J_B
    X = S^-1 P,   y = (R_b + G_q) X,   Z = T0_b^T (M_bb X + S_q X / omega^2)

``y`` the outputs per base motion and ``Z`` the apparent mass (the rows ``T0^T M x`` of
:func:`hexiso.response.bus.with_apparent_mass_outputs`, ``T0_b`` the boundary block of
the rigid transport: its modal block is zero for this structure). That is
``transmissibility(with_apparent_mass_outputs(model), f)`` term for term, with the modal
products done once per frequency instead of once per isolator and per call.
:class:`CondensedPayload` keeps ``S_q`` and ``G_q`` of the frequencies it is told to
remember (the budget's grid and the wheel lines, the same for every design) and computes
them at any other frequency when asked.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError
from hexiso.response.grid import FrequencyMemo, as_frequencies
from hexiso.response.solve import is_craig_bampton, modal_dynamic_stiffness, solve_batched
from hexiso.structure.coupled import CoupledModel

__all__ = ["CondensedPayload"]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


class CondensedPayload:
    """The modal terms of one Craig-Bampton payload at the frequencies it has seen.

    Parameters
    ----------
    model : CoupledModel
        An isolated model of the payload (a Craig-Bampton structure on struts attached
        to its six boundary DOF: :meth:`applies`); its modal blocks (``M_qb``, the modal
        stiffness and damping) and output rows are those kept.

    Examples
    --------
    The reference payload with two modes on the note's cubic isolator: the condensed
    solve gives the Schur solve's outputs and apparent mass.

    >>> import numpy as np
    >>> from hexiso import Hexapod
    >>> from hexiso.core.struts import SpringDamper
    >>> from hexiso.response.bus import with_apparent_mass_outputs
    >>> from hexiso.response.condensed import CondensedPayload
    >>> from hexiso.response.solve import transmissibility
    >>> from hexiso.structure.coupled import CoupledModel, base_jacobian
    >>> hexapod = Hexapod.symmetric(0.178, 0.178, 0.0, 120.0, 0.1259)
    >>> M = np.eye(8); M[:3, :3] *= 14.2; M[6, 0] = M[0, 6] = 0.5; M[7, 4] = M[4, 7] = 0.2
    >>> K = np.diag([0.0] * 6 + [(2 * np.pi * 80) ** 2, (2 * np.pi * 140) ** 2])
    >>> C = 2 * 0.01 * np.sqrt(K)
    >>> J = np.zeros((6, 8)); J[:, :6] = hexapod.jacobian()
    >>> R = np.zeros((2, 8)); R[0, 3] = R[1, 4] = 1.0; R[0, 6] = 0.01
    >>> model = CoupledModel(M, K, C, J, base_jacobian(hexapod), SpringDamper(710.0, 2.0), R)
    >>> payload = CondensedPayload(model)
    >>> f = np.array([0.5, 2.0, 80.0, 300.0])
    >>> ref = transmissibility(with_apparent_mass_outputs(model), f).values
    >>> mine = payload.base_motion(model, f)
    >>> bool(np.max(np.abs(mine - ref)) < 1e-12 * np.max(np.abs(ref)))
    True
    """

    def __init__(self, model: CoupledModel) -> None:
        if not self.applies(model):
            raise InputError(
                "model", model.mount, "a Craig-Bampton payload on struts at its boundary"
            )
        M, K, C = model.mass, model.stiffness, model.damping
        self._Mqb = np.array(M[6:, :6], float)
        self._kq = np.array(np.diag(K)[6:], float)
        self._cq = np.array(np.diag(C)[6:], float)
        self._Rq = np.array(model.output_matrix[:, 6:], float)
        # the models checked (kept alive, so that an id is not reused) and their
        # isolator's terms: the boundary block of T0 and the strut products of J and J_B
        self._matched: dict[int, tuple[CoupledModel, Array, Array]] = {}
        n = self._kq.size
        self._outer = (self._Mqb[:, :, None] * self._Mqb[:, None, :]).reshape(n, 36)
        self._rows = (self._Rq.T[:, :, None] * self._Mqb[:, None, :]).reshape(n, -1)
        self._terms = FrequencyMemo(self._modal_terms)

    @staticmethod
    def applies(model: CoupledModel) -> bool:
        """Whether ``model`` is a Craig-Bampton payload with modes on struts that act on
        its boundary only (the structure of the Schur solve)."""
        J = model.strut_jacobian
        return bool(
            J is not None
            and model.struts is not None
            and model.n_dof > 6
            and not np.any(J[:, 6:])
            and is_craig_bampton(model.mass, model.stiffness, model.damping)
        )

    def matches(self, model: CoupledModel) -> bool:
        """Whether ``model`` carries this payload (the same modal blocks and output rows)."""
        known = self._matched.get(id(model))
        if known is not None and known[0] is model:
            return True
        M, R = model.mass, model.output_matrix
        same = bool(
            self.applies(model)
            and M.shape[0] == 6 + self._kq.size
            and R.shape == (self._Rq.shape[0], M.shape[0])
            and np.array_equal(M[6:, :6], self._Mqb)
            and np.array_equal(np.diag(model.stiffness)[6:], self._kq)
            and np.array_equal(np.diag(model.damping)[6:], self._cq)
            and np.array_equal(R[:, 6:], self._Rq)
        )
        if same:
            if len(self._matched) >= 16:
                self._matched.clear()
            J = model.strut_jacobian[:, :6]  # type: ignore[index]  # applies() holds it
            Jb = model.base_jacobian
            pairs = np.concatenate(
                [np.einsum("ai,aj->aij", J, J), np.einsum("ai,aj->aij", J, Jb)], axis=1
            ).reshape(6, 72)
            self._matched[id(model)] = (model, model.rigid_transport()[:6], pairs)
        return same

    def _modal_terms(self, f: Array) -> tuple[CArray, CArray]:
        w = 2 * np.pi * f
        inv = 1.0 / modal_dynamic_stiffness(self._kq, self._cq, w)  # (N, n_modes)
        # sum over the modes of 1 / d_q times each mode's outer products: one product
        # of (N, n) by (n, 36 + 6 p), on the real and the imaginary part
        p = self._Rq.shape[0]
        Sq = (inv.real @ self._outer + 1j * (inv.imag @ self._outer)) * (w**4)[:, None]
        Gq = (inv.real @ self._rows + 1j * (inv.imag @ self._rows)) * (w**2)[:, None]
        return np.asarray(Sq.reshape(f.size, 6, 6)), np.asarray(Gq.reshape(f.size, p, 6))

    @property
    def remembered(self) -> int:
        """How many frequencies' modal terms are kept."""
        return self._terms.size

    def remember(self, frequencies_hz: ArrayLike) -> None:
        """Keep the modal terms at these frequencies (Hz) for later solves."""
        self._terms.remember(frequencies_hz)

    def terms(self, f: Array) -> tuple[CArray, CArray]:
        """``S_q`` (N, 6, 6) and ``G_q`` (N, p, 6) at ``f`` (Hz): those remembered, the
        others computed."""
        Sq, Gq = self._terms(f)
        return Sq, Gq

    def base_motion(self, model: CoupledModel, frequencies_hz: ArrayLike) -> CArray:
        """The outputs and the apparent mass per base motion of ``model``, (N, p + 6, 6):
        ``transmissibility(with_apparent_mass_outputs(model), f).values`` (the module
        docstring's ``[y; Z]``; ``Z`` in kg, kg m, kg m^2 per base acceleration at the
        base point).

        Parameters
        ----------
        model : CoupledModel
            This payload (:meth:`matches`) on any isolator.
        frequencies_hz : (N,) array_like
            Hz (>= 0).
        """
        if not self.matches(model):
            raise InputError("model", "another payload", "the payload this one was built on")
        _, T0b, pairs = self._matched[id(model)]
        f = as_frequencies(frequencies_hz)
        w = 2 * np.pi * f
        w2 = (w**2)[:, None, None]
        z = model.struts.impedance(1j * w)  # type: ignore[union-attr]  # (N, 6)
        # J^T diag(z) J and J^T diag(z) J_B as real products on the real and imaginary parts
        ZJ = (z.real @ pairs + 1j * (z.imag @ pairs)).reshape(f.size, 12, 6)
        M, K, C = model.mass[:6, :6], model.stiffness[:6, :6], model.damping[:6, :6]
        Sq, Gq = self.terms(f)
        S = ZJ[:, :6] - w2 * M + K - Sq
        if np.any(C):
            S = S + (1j * w)[:, None, None] * C
        X = solve_batched(S, ZJ[:, 6:], f)
        y = (model.output_matrix[None, :, :6] + Gq) @ X
        with np.errstate(divide="ignore", invalid="ignore"):
            Sq_w2 = np.where(w2 > 0, Sq / np.where(w2 > 0, w2, 1.0), 0.0)
        Z = T0b.T[None] @ ((M[None] + Sq_w2) @ X)
        return np.asarray(np.concatenate([y, Z], axis=1))
