"""The batched analyses of many perturbed designs: modes, kappa, h - h*.

:class:`NominalDesign` holds a design as arrays; :func:`perturbed` applies a chunk of
deviations (:mod:`hexiso.uncertainty.sampling`) to it, giving a :class:`DesignBatch`
(every sample's joints, strut stiffnesses and payload); :func:`batch_modes` solves all
their rigid-payload eigenproblems at once: ``K = J^T diag(k) J`` about O_P with J from
:func:`hexiso.core.geometry.nominal_jacobian`, M from
:func:`hexiso.core.frames.rigid_mass_matrix`, then ``A = L^-1 K L^-T`` (``M = L L^T``) and
``numpy.linalg.eigvalsh`` on the stack (as :func:`hexiso.design.objective.numerical_omega2`
does for equal struts; here every strut has its own stiffness). No Python loop runs per
sample.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from hexiso.core.frames import rigid_mass_matrix
from hexiso.core.geometry import nominal_jacobian, symmetric_joints
from hexiso.errors import InputError
from hexiso.isolator.model import Design
from hexiso.uncertainty.spec import QUANTITIES, TRANSMISSIBILITY_HZ, UncertaintySpec

__all__ = [
    "MODE_QUANTITIES",
    "TRANSMISSIBILITY_HZ",
    "TRANSMISSIBILITY_QUANTITIES",
    "DesignBatch",
    "NominalDesign",
    "batch_modes",
    "batch_transmissibility",
    "compliance_center_heights",
    "perturbed",
    "transmissibility_matrices",
]

Array = NDArray[np.float64]

#: The quantities of :func:`batch_modes`, in order.
MODE_QUANTITIES: tuple[str, ...] = QUANTITIES["modes"]


@dataclass(frozen=True, eq=False)
class NominalDesign:
    """A design's values as arrays, the nominal of every sample.

    Attributes
    ----------
    payload_joints, base_joints : (6, 3) ndarray
        In {P} and {B}, m.
    height : float
        H, m.
    symmetric : (4,) ndarray or None
        R_P, R_B (m), phi, theta (deg) of a symmetric hexapod; None for a general one.
    stiffness : (6,) ndarray
        Static axial stiffness of each strut, N/m.
    mass : float
        kg.
    center_of_mass : (3,) ndarray
        In {P}, m.
    inertia : (3, 3) ndarray
        About the centre of mass, kg m^2.
    """

    payload_joints: Array
    base_joints: Array
    height: float
    symmetric: Array | None
    stiffness: Array
    mass: float
    center_of_mass: Array
    inertia: Array

    @classmethod
    def from_design(cls, design: Design) -> NominalDesign:
        """The arrays of a :class:`~hexiso.isolator.model.Design`."""
        h = design.hexapod
        p = h.parameters
        sym = None
        if p is not None:
            sym = np.array(
                [
                    p.payload_radius,
                    p.base_radius,
                    p.payload_pair_angle_deg,
                    p.base_pair_angle_deg,
                ]
            )
        pl = design.payload
        return cls(
            np.array(h.payload_joints, float),
            np.array(h.base_joints, float),
            float(h.height),
            sym,
            np.broadcast_to(np.asarray(design.stiffness, float), (6,)).copy(),
            float(pl.mass),
            np.array(pl.center_of_mass, float),
            np.array(pl.inertia, float),
        )


@dataclass(frozen=True, eq=False)
class DesignBatch:
    """m perturbed designs.

    Attributes
    ----------
    payload_joints, base_joints : (m, 6, 3) ndarray
        m.
    height : (m,) ndarray
        m.
    stiffness : (m, 6) ndarray
        N/m.
    mass : (m,) ndarray
        kg.
    center_of_mass : (m, 3) ndarray
        m.
    inertia : (m, 3, 3) ndarray
        kg m^2.
    damping_scale : (m, 6) ndarray or None
        Each strut's damping over its nominal one (``struts.damping``; None: 1).
    """

    payload_joints: Array
    base_joints: Array
    height: Array
    stiffness: Array
    mass: Array
    center_of_mass: Array
    inertia: Array
    damping_scale: Array | None = None

    @property
    def size(self) -> int:
        """m."""
        return int(self.height.shape[0])

    def stiffness_scale(self, nominal: NominalDesign) -> Array:
        """(m, 6): each strut's stiffness over its nominal one (scales its impedance)."""
        return np.asarray(self.stiffness / nominal.stiffness[None, :])


def _value(nominal: float | Array, dev: Array, relative: bool) -> Array:
    """nominal + dev, or nominal (1 + dev) for a relative deviation."""
    return np.asarray(nominal * (1.0 + dev) if relative else nominal + dev)


def _column(spec: UncertaintySpec, D: Array, key: str) -> tuple[Array, bool] | None:
    """The deviations of ``key`` (m, columns) and whether they are relative."""
    for v, s in zip(spec.variations, spec.slices().values(), strict=True):
        if v.key == key:
            return D[:, s], v.distribution.relative
    return None


def _joints(nominal: NominalDesign, spec: UncertaintySpec, D: Array) -> tuple[Array, Array]:
    """(m, 6, 3) payload and base joints: the symmetric form rebuilt, then joint errors."""
    m = D.shape[0]
    sym_keys = ("payload_radius", "base_radius", "payload_pair_angle_deg", "base_pair_angle_deg")
    varied = [_column(spec, D, f"hexapod.{k}") for k in sym_keys]
    if any(c is not None for c in varied):
        if nominal.symmetric is None:
            bad = next(k for k, c in zip(sym_keys, varied, strict=True) if c is not None)
            raise InputError(
                f"uncertainty.vary.hexapod.{bad}",
                "a general hexapod",
                "a [hexapod] of the symmetric form (vary payload_joints/base_joints instead)",
            )
        vals = [
            np.full(m, x) if c is None else _value(x, c[0][:, 0], c[1])
            for x, c in zip(nominal.symmetric, varied, strict=True)
        ]
        p, b = symmetric_joints(vals[0], vals[1], np.radians(vals[2]), np.radians(vals[3]))
    else:
        p = np.broadcast_to(nominal.payload_joints, (m, 6, 3)).copy()
        b = np.broadcast_to(nominal.base_joints, (m, 6, 3)).copy()
    for key, arr in (("hexapod.payload_joints", p), ("hexapod.base_joints", b)):
        c = _column(spec, D, key)
        if c is not None:
            arr += c[0].reshape(m, 6, 3)
    return p, b


def perturbed(nominal: NominalDesign, spec: UncertaintySpec, D: Array) -> DesignBatch:
    """The designs of a chunk of deviations.

    Parameters
    ----------
    nominal : NominalDesign
    spec : UncertaintySpec
    D : (m, d) ndarray
        :func:`hexiso.uncertainty.sampling.chunk_deviations`.

    Returns
    -------
    DesignBatch
    """
    m = D.shape[0]
    p, b = _joints(nominal, spec, D)
    c = _column(spec, D, "hexapod.height")
    H = np.full(m, nominal.height) if c is None else _value(nominal.height, c[0][:, 0], c[1])
    c = _column(spec, D, "struts.stiffness")
    k = np.broadcast_to(nominal.stiffness, (m, 6)).copy()
    if c is not None:
        k = _value(nominal.stiffness[None, :], c[0], c[1])  # (m, 1) or (m, 6) broadcast
    c = _column(spec, D, "payload.mass")
    mass = np.full(m, nominal.mass) if c is None else _value(nominal.mass, c[0][:, 0], c[1])
    c = _column(spec, D, "payload.center_of_mass")
    com = np.broadcast_to(nominal.center_of_mass, (m, 3)).copy()
    if c is not None:
        com = com + c[0]
    c = _column(spec, D, "payload.inertia")
    inertia = np.broadcast_to(nominal.inertia, (m, 3, 3)).copy()
    if c is not None:
        # scale the axes' moments by s_j keeping the tensor positive: S I S, S = diag(sqrt s)
        scale = 1.0 + (c[0] if c[1] else c[0] / _diag(nominal)[None, :])
        s = np.sqrt(np.clip(scale, 0.0, None))
        inertia = s[:, :, None] * inertia * s[:, None, :]
    c = _column(spec, D, "struts.damping")
    damping = None if c is None else np.asarray(np.broadcast_to(1.0 + c[0], (m, 6)), float)
    return DesignBatch(p, b, H, np.asarray(k, float), mass, com, inertia, damping)


def _diag(nominal: NominalDesign) -> Array:
    return np.asarray(np.diag(nominal.inertia))


def _stiffness_matrices(batch: DesignBatch) -> Array:
    """(m, 6, 6) K = J^T diag(k) J about O_P, N/m, N/rad, N m/rad."""
    J = nominal_jacobian(batch.payload_joints, batch.base_joints, batch.height)
    sJ = np.sqrt(batch.stiffness)[:, :, None] * J
    return np.asarray(np.swapaxes(sJ, -1, -2) @ sJ)


def compliance_center_heights(K: Array) -> Array:
    """h* of many stiffness matrices about O_P, (m,) m.

    The height on the z axis about which the x/ry and y/rx couplings vanish:
    ``K'_x,ry = K_x,ry - z K_xx`` about (0, 0, z) (transport of the stiffness), so
    ``h* = (K_x,ry / K_xx - K_y,rx / K_yy) / 2`` (the two agree for a symmetric hexapod,
    note Eq. 3 in its corrected form, :func:`hexiso.core.closed_form.compliance_center_height`).
    """
    return np.asarray(0.5 * (K[:, 0, 4] / K[:, 0, 0] - K[:, 1, 3] / K[:, 1, 1]))


#: The quantities of the ``transmissibility`` output, dB (at :data:`TRANSMISSIBILITY_HZ`).
TRANSMISSIBILITY_QUANTITIES: tuple[str, ...] = QUANTITIES["transmissibility"]


def _mass_matrices(batch: DesignBatch) -> Array:
    """(m, 6, 6) or (6, 6) when the whole batch has one payload: M about O_P."""
    same = (
        np.all(batch.mass == batch.mass[0])
        and np.all(batch.center_of_mass == batch.center_of_mass[0])
        and np.all(batch.inertia == batch.inertia[0])
    )
    if same:  # one payload for the whole batch: one matrix
        return rigid_mass_matrix(batch.mass[0], batch.center_of_mass[0], batch.inertia[0])
    return rigid_mass_matrix(batch.mass, batch.center_of_mass, batch.inertia)


def batch_transmissibility(batch: DesignBatch) -> dict[str, Array]:
    """The worst axis of the rigid payload's base-motion transmissibility, per design.

    With undamped struts (the note's designs), ``T(w) = (K - w^2 M)^-1 K T0`` from the
    base twist at O_B to the payload twist at O_P (``T0`` the rigid transport over the
    height H: the strut elongation is ``J (x - T0 x_B)``; docs/theory.md, sections 2-3).

    Returns
    -------
    dict of str to (m,) ndarray
        :data:`TRANSMISSIBILITY_QUANTITIES`: ``20 log10 max_i |T_ii|`` at each of
        :data:`TRANSMISSIBILITY_HZ`, dB.
    """
    out = {}
    for f, name in zip(TRANSMISSIBILITY_HZ, TRANSMISSIBILITY_QUANTITIES, strict=True):
        diag = np.abs(np.diagonal(transmissibility_matrices(batch, f), axis1=1, axis2=2))
        out[name] = 20.0 * np.log10(np.max(diag, axis=1))
    return out


def transmissibility_matrices(batch: DesignBatch, frequency_hz: float) -> Array:
    """(m, 6, 6): ``T = (K - w^2 M)^-1 K T0`` of every design (undamped struts), payload
    twist at O_P per base twist at O_B (see :func:`batch_transmissibility`)."""
    K = _stiffness_matrices(batch)
    M = _mass_matrices(batch)
    T0 = np.broadcast_to(np.eye(6), K.shape).copy()
    # x(O_P) = x(O_B) + rot x (O_P - O_B), O_P - O_B = (0, 0, H): translation x gets
    # H ry, translation y gets -H rx
    T0[:, 0, 4] = batch.height
    T0[:, 1, 3] = -batch.height
    w2 = (2.0 * np.pi * frequency_hz) ** 2
    return np.asarray(np.linalg.solve(K - w2 * M, K @ T0))


def batch_modes(batch: DesignBatch) -> dict[str, Array]:
    """The rigid-payload modes of every design of the batch.

    Returns
    -------
    dict of str to (m,) ndarray
        ``f1_hz`` .. ``f6_hz`` (ascending, Hz), ``kappa`` (f6 / f1) and
        ``h_minus_hstar_m`` (the centre-of-mass height above the compliance centre, m).
    """
    K = _stiffness_matrices(batch)
    M = _mass_matrices(batch)  # one factorisation when the payload does not vary
    Linv = np.linalg.inv(np.linalg.cholesky(M))
    A = Linv @ K @ np.swapaxes(Linv, -1, -2)
    w2 = np.linalg.eigvalsh(A)
    f = np.sqrt(np.clip(w2, 0.0, None)) / (2.0 * np.pi)
    out = {f"f{i + 1}_hz": f[:, i] for i in range(6)}
    with np.errstate(divide="ignore", invalid="ignore"):
        out["kappa"] = np.where(f[:, 0] > 0, f[:, 5] / f[:, 0], np.inf)
    out["h_minus_hstar_m"] = batch.center_of_mass[:, 2] - compliance_center_heights(K)
    return out
