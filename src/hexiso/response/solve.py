"""The one frequency solve of a :class:`~hexiso.structure.coupled.CoupledModel`.

Isolated model, base motion: ``(-omega^2 M + i omega C + K + J^T Z J) x = J^T Z J_B x_B``
and ``y = R x``, so ``T = R D^-1 J^T Z J_B`` (docs/theory.md, sections 2-3). It is the
same ratio for displacement, velocity and acceleration. Two ways to solve it, chosen by
the model's structure:

- **Schur complement** for a Craig-Bampton payload with modes (unit modal mass,
  diagonal modal stiffness and damping, coupled to the boundary through the mass only,
  struts on the boundary DOF): the modal coordinates are eliminated exactly at each
  frequency, a 6x6 solve per frequency whatever the number of modes;
- **direct** otherwise (a rigid payload, any other structure): an (n, n) solve per
  frequency, refused at a natural frequency of an undamped system.

Hard-mounted model: the boundary follows the base, ``x_b = G x_B``, and the modes obey
``(-omega^2 M_qq + i omega C_qq + K_qq) q = omega^2 M_qb x_b``.

Force transmissibility (isolated): from loads ``F = L w`` to the reaction wrench on the
base at the base point, ``T_F = J_B^T Z J D^-1 L``; with ``L = R^T`` it is the transpose
of ``T`` (reciprocity).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.modal import DOF_NAMES
from hexiso.core.struts import StrutModel
from hexiso.errors import HexisoError, InputError
from hexiso.response.frf import FrequencyResponse, ResponseKind
from hexiso.response.grid import as_frequencies
from hexiso.structure.coupled import CoupledModel, axis_labels

__all__ = [
    "RESONANCE_TOLERANCE",
    "force_transmissibility",
    "frequency_response",
    "is_craig_bampton",
    "modal_dynamic_stiffness",
    "solve_batched",
    "strut_elongation",
    "transmissibility",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

Method = Literal["auto", "direct"]

#: Relative distance to an undamped natural frequency under which the response is
#: refused (it is infinite there).
RESONANCE_TOLERANCE = 1e-8


def transmissibility(
    model: CoupledModel, frequencies_hz: ArrayLike, *, method: Method = "auto"
) -> FrequencyResponse:
    """Motion transmissibility from base motion (at the base point) to the outputs.

    Parameters
    ----------
    model : CoupledModel
        Isolated or hard-mounted.
    frequencies_hz : (N,) array_like
        Frequencies, Hz (>= 0).
    method : {"auto", "direct"}
        ``auto``: the Schur complement for a Craig-Bampton payload on struts, the direct
        solve otherwise (module docstring); ``direct``: always the (n, n) solve (for
        verification).

    Returns
    -------
    FrequencyResponse
        ``values[k, i, j]``: output i per unit base motion j at frequency k, (N, p, 6)
        (dimensionless for translation/translation and rotation/rotation, m/rad or
        rad/m across). The same ratio for displacement and acceleration.

    Raises
    ------
    InputError
        For an undamped system evaluated at one of its natural frequencies.

    Examples
    --------
    The note's cubic hexapod on k = 710 N/m, c = 2 N s/m struts with the reference
    payload (a rigid body, :func:`~hexiso.response.model.rigid_model`): |T_ii| is 1 well
    below its modes (1 to 2.9 Hz) and small well above them.

    >>> import numpy as np
    >>> from hexiso import Hexapod, RigidPayload
    >>> from hexiso.core.struts import SpringDamper
    >>> from hexiso.response import rigid_model
    >>> hexapod = Hexapod.symmetric(0.178, 0.178, 0.0, 120.0, 0.1259)
    >>> payload = RigidPayload(14.233, [0, 0, 0.03592], [0.19728, 0.19728, 0.20323])
    >>> model = rigid_model(hexapod, payload, SpringDamper(710.0, 2.0))
    >>> T = transmissibility(model, [0.1, 10.0])
    >>> T.values.shape, T.input_labels
    ((2, 6, 6), ('x', 'y', 'z', 'rx', 'ry', 'rz'))
    >>> print(np.round(np.abs(T.diagonal()), 3))  # rows: 0.1 Hz, 10 Hz
    [[1.006 1.006 1.004 1.01  1.01  1.001]
     [0.034 0.034 0.026 0.011 0.011 0.093]]
    """
    return frequency_response(model, frequencies_hz, "base-motion", method=method)


def strut_elongation(model: CoupledModel, frequencies_hz: ArrayLike) -> FrequencyResponse:
    """Strut elongation per unit base motion: ``delta = J x - J_B x_B``.

    Parameters
    ----------
    model : CoupledModel
        Isolated.
    frequencies_hz : (N,) array_like
        Frequencies, Hz (>= 0).

    Returns
    -------
    FrequencyResponse
        ``values[k, i, j]``: elongation of strut i (m) per unit base motion j at the base
        point (m for translations, rad for rotations) at frequency k, (N, 6, 6). At 0 Hz
        it is 0 (the payload follows the base). Per unit base *acceleration* divide by
        ``-omega^2``. See docs/theory.md, sections 2-3.

    Raises
    ------
    InputError
        For a hard-mounted model (it has no struts).
    """
    if model.strut_jacobian is None:
        raise InputError("model", "hard-mounted", "an isolated model (it has struts)")
    labels = tuple(f"strut {i + 1}" for i in range(6))
    T = transmissibility(model.with_outputs(model.strut_jacobian, labels), frequencies_hz)
    return replace(
        T,
        values=np.asarray(T.values - model.base_jacobian[None, :, :]),
        description={**T.description, "outputs": "strut elongation, m"},
        evaluator=None,
    )


def force_transmissibility(model: CoupledModel, frequencies_hz: ArrayLike) -> FrequencyResponse:
    """Force transmissibility from loads on the structure to the base reaction.

    Parameters
    ----------
    model : CoupledModel
        Isolated.
    frequencies_hz : (N,) array_like
        Frequencies, Hz (>= 0).

    Returns
    -------
    FrequencyResponse
        ``values[k, i, j]``: component i of the reaction wrench on the base at the base
        point (N, N m) per unit load j (for a rigid payload: force/torque at the output
        point, N, N m), with the base held fixed; (N, 6, q).
    """
    return frequency_response(model, frequencies_hz, "payload-force")


def frequency_response(
    model: CoupledModel,
    frequencies_hz: ArrayLike,
    kind: ResponseKind = "base-motion",
    *,
    method: Method = "auto",
) -> FrequencyResponse:
    """The frequency response of a coupled model, with its labels and evaluator.

    Parameters
    ----------
    model : CoupledModel
    frequencies_hz : (N,) array_like
        Hz (>= 0).
    kind : {"base-motion", "payload-force"}
        See :func:`transmissibility` and :func:`force_transmissibility`.
    method : {"auto", "direct"}
        See :func:`transmissibility`.

    Returns
    -------
    FrequencyResponse
    """
    f = as_frequencies(frequencies_hz)
    if method not in ("auto", "direct"):
        raise InputError("method", method, "auto or direct")
    if kind == "base-motion":

        def evaluate(fr: Array) -> CArray:
            return _base_motion(model, fr, schur=method == "auto")

        inputs, outputs = model.input_labels, model.output_labels
    elif kind == "payload-force":

        def evaluate(fr: Array) -> CArray:
            return _force(model, fr)

        inputs, outputs = axis_labels(model.loads.shape[1], "F"), DOF_NAMES
    else:
        raise InputError("kind", kind, "base-motion or payload-force")
    return FrequencyResponse(
        f,
        evaluate(f),
        kind,
        input_labels=inputs,
        output_labels=outputs,
        undamped=model.is_undamped,
        natural_frequencies_hz=model.natural_frequencies_hz(),
        description=dict(model.description),
        evaluator=evaluate,
    )


# ----------------------------------------------------------------------------- kernels
def is_craig_bampton(M: Array, K: Array, C: Array) -> bool:
    """Whether the matrices have the Craig-Bampton structure of the fast paths.

    Identity modal mass, diagonal modal stiffness and damping, no boundary-modal
    stiffness or damping coupling (the six boundary DOF first).
    """
    if M.shape[0] <= 6:
        return True
    scale = max(float(np.max(np.abs(K[6:, 6:]))), 1.0)
    off = ~np.eye(M.shape[0] - 6, dtype=bool)
    return bool(
        np.allclose(M[6:, 6:], np.eye(M.shape[0] - 6), rtol=0, atol=1e-9)
        and np.allclose(K[6:, 6:][off], 0.0, atol=1e-9 * scale)
        and np.allclose(C[6:, 6:][off], 0.0, atol=1e-9 * scale)
        and np.allclose(K[:6, 6:], 0.0, atol=1e-9 * scale)
        and np.allclose(C[:6, 6:], 0.0, atol=1e-9 * scale)
    )


def solve_batched(D: CArray, rhs: CArray, f: Array) -> CArray:
    """``D^-1 rhs`` per frequency, (N, n, m), for ``D`` (N, n, n) at the frequencies ``f``
    (Hz, named in the messages); refuses a singular or non-finite result."""
    try:
        X = np.linalg.solve(D, rhs)
    except np.linalg.LinAlgError:
        raise HexisoError(
            "the dynamic stiffness is singular at one of the frequencies (an undamped "
            "system at a natural frequency, or a structure that is not held by the "
            "struts); add damping or change the frequencies"
        ) from None
    if not np.all(np.isfinite(X)):
        bad = float(f[np.argmax(~np.all(np.isfinite(X), axis=(1, 2)))])
        raise HexisoError(
            f"the frequency response is not finite at {bad:.6g} Hz (an undamped system "
            "at a natural frequency?); add damping or change the frequencies"
        )
    return np.asarray(X)


def modal_dynamic_stiffness(kq: Array, cq: Array, w: Array) -> CArray:
    """``k_q - omega^2 + i omega c_q`` of unit modal masses, (N, n_modes), for the modal
    stiffnesses ``kq`` (n_modes,) (rad/s)^2, dampings ``cq`` (n_modes,) rad/s and
    ``w`` (N,) rad/s; refused where it is zero (an undamped mode on a frequency)."""
    dq = -(w**2)[:, None] + 1j * w[:, None] * cq[None, :] + kq[None, :]
    if np.any(dq == 0):
        raise HexisoError(
            "an undamped telescope mode falls on one of the frequencies; give the "
            "telescope modal damping"
        )
    return np.asarray(dq)


def _modal_dynamic(model: CoupledModel, w: Array) -> CArray:
    """Diagonal modal dynamic stiffness of a Craig-Bampton payload, (N, n_modes)."""
    return modal_dynamic_stiffness(np.diag(model.stiffness)[6:], np.diag(model.damping)[6:], w)


def _check_resonance(model: CoupledModel, f: Array) -> None:
    if not model.is_undamped:
        return
    fn = model.natural_frequencies_hz()
    fn = fn[fn > 0]
    if fn.size == 0:
        return
    rel = np.abs(f[:, None] / fn[None, :] - 1.0)
    hit = np.argwhere(rel < RESONANCE_TOLERANCE)
    if hit.size:
        i, j = hit[0]
        raise InputError(
            "frequencies_hz",
            float(f[i]),
            f"frequencies away from the natural frequencies of the undamped system "
            f"(its response is infinite at {fn[j]:.6g} Hz); add strut damping or move "
            "the frequency",
        )


def _dynamic(model: CoupledModel, J: Array, struts: StrutModel, f: Array) -> tuple[CArray, CArray]:
    """D = -w^2 M + i w C + K + J^T Z J (N, n, n) and J^T Z (N, n, 6) of an isolated model
    (``J`` and ``struts`` its own)."""
    w = 2 * np.pi * f
    Z = struts.impedance(1j * w)  # (N, 6)
    JtZ = J.T[None, :, :] * Z[:, None, :]  # (N, n, 6)
    D = JtZ @ J
    D += -(w**2)[:, None, None] * model.mass
    if np.any(model.damping):
        D += (1j * w)[:, None, None] * model.damping
    if np.any(model.stiffness):
        D += model.stiffness
    return D, JtZ


def _base_motion(model: CoupledModel, f: Array, *, schur: bool = True) -> CArray:
    """Outputs per base motion, (N, p, 6): the Schur, direct or hard-mounted solve."""
    J, struts = model.strut_jacobian, model.struts
    if J is None or struts is None:  # a model has both or neither
        return _hard_mounted(model, f)
    M, K, C = model.mass, model.stiffness, model.damping
    if schur and model.n_dof > 6 and is_craig_bampton(M, K, C) and not np.any(J[:, 6:]):
        return _schur(model, J, struts, f)
    _check_resonance(model, f)
    D, JtZ = _dynamic(model, J, struts, f)
    X = solve_batched(D, JtZ @ model.base_jacobian, f)
    return np.asarray(model.output_matrix @ X)


def _schur(model: CoupledModel, J: Array, struts: StrutModel, f: Array) -> CArray:
    """Base motion to outputs, modal coordinates eliminated exactly (Schur complement)."""
    M, K, C = model.mass, model.stiffness, model.damping
    w = 2 * np.pi * f
    Z = struts.impedance(1j * w)  # (N, 6)
    Jb = J[:, :6]
    JtZ = Jb.T[None, :, :] * Z[:, None, :]  # (N, 6, 6)
    Dbb = JtZ @ Jb - (w**2)[:, None, None] * M[:6, :6] + K[:6, :6]
    if np.any(C[:6, :6]):
        Dbb = Dbb + (1j * w)[:, None, None] * C[:6, :6]
    rhs = JtZ @ model.base_jacobian
    R = model.output_matrix
    Mqb = M[6:, :6]
    inv = 1.0 / _modal_dynamic(model, w)  # (N, n_modes)
    # S = Dbb - w^4 Mbq diag(inv) Mqb, one (6 x n)(n x 6) product per frequency
    S = Dbb - (w**4)[:, None, None] * np.matmul(Mqb.T, inv[:, :, None] * Mqb)
    xb = solve_batched(S, rhs, f)
    q = (w**2)[:, None, None] * inv[:, :, None] * (Mqb[None] @ xb)
    return np.asarray(R[:, :6] @ xb + R[:, 6:] @ q)


def _hard_mounted(model: CoupledModel, f: Array) -> CArray:
    """Base motion to outputs with the boundary moving with the base, (N, p, 6)."""
    w = 2 * np.pi * f
    G = model.base_jacobian
    M, K, C = model.mass, model.stiffness, model.damping
    R = model.output_matrix
    out = np.broadcast_to(R[:, :6] @ G, (f.size, R.shape[0], 6)).astype(complex)
    if M.shape[0] == 6:
        return np.asarray(out)
    rhs = (w**2)[:, None, None] * (M[6:, :6] @ G)[None, :, :]
    q: CArray
    if is_craig_bampton(M, K, C):
        q = np.asarray(rhs / _modal_dynamic(model, w)[:, :, None], dtype=complex)
    else:
        D = np.asarray(
            -(w**2)[:, None, None] * M[6:, 6:]
            + (1j * w)[:, None, None] * C[6:, 6:]
            + K[6:, 6:][None, :, :],
            dtype=complex,
        )
        q = solve_batched(D, rhs.astype(complex), f)
    return np.asarray(out + R[:, 6:] @ q)


def _force(model: CoupledModel, f: Array) -> CArray:
    """Base reaction per load, (N, 6, q), of an isolated model (direct solve)."""
    J, struts = model.strut_jacobian, model.struts
    if J is None or struts is None:
        raise InputError("model", model.mount, "an isolated model (on struts)")
    _check_resonance(model, f)
    D, JtZ = _dynamic(model, J, struts, f)
    L = model.loads
    X = solve_batched(D, np.broadcast_to(L.astype(complex), (len(f), *L.shape)), f)
    # Reaction on the base: J_B^T Z J X = (J^T Z J_B)^T X.
    return np.asarray(np.swapaxes(JtZ @ model.base_jacobian, 1, 2) @ X)
