"""The telescope on the isolator: coupled model, load cases and line of sight.

The payload is a superelement (a Craig-Bampton reduction of the telescope, or a rigid
body with no modes) whose six boundary DOF are the rigid payload platform at O_P. Two
configurations are analysed:

- **isolated**: six struts from the base joints to the payload-platform joints; the
  base is a rigid body with a prescribed twist at O_B. This is a
  :class:`hexiso.response.IsolatorModel` with the superelement's matrices, the hexapod
  Jacobian acting on the boundary DOF, and the telescope modes' damping.
- **no isolator**: the platform rigidly fixed to the base, which moves as one rigid body
  with it; the fixed-interface modes are driven by the boundary acceleration through
  the Craig-Bampton coupling mass.

The outputs are the image motion on the detector, ``L_img`` (note Eq. 19) applied to
the rigid-body fits (note Eqs. 16-18) of the M1 and M2 reflecting faces and of the
detector, each a linear function of the superelement's coordinates. So the whole
line-of-sight computation is a modal sum: no solve on the full FE model per frequency.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.geometry import Hexapod
from hexiso.core.struts import StrutModel
from hexiso.errors import HexisoError, InputError
from hexiso.optics.loadcases import LoadCase
from hexiso.optics.optics import OPTICS
from hexiso.optics.surface_fit import fit_matrix
from hexiso.response import IsolatorModel, base_jacobian
from hexiso.units import ARCSEC

__all__ = [
    "CONFIGURATIONS",
    "FixedBaseModel",
    "LineOfSight",
    "OpticalSurface",
    "isolated_model",
    "isolated_transmissibility",
    "line_of_sight",
    "los_output_matrix",
    "modal_damping_matrix",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

#: Configuration names: no isolator, the optimal and the cubic isolator (note Fig. 5),
#: and the optimal isolator with a fast steering mirror.
CONFIGURATIONS = ("none", "optimal", "cubic", "fsm")


@dataclass(frozen=True, eq=False)
class OpticalSurface:
    """A node set whose rigid-body motion drives the line of sight.

    Attributes
    ----------
    name : str
        ``m1``, ``m2`` or ``detector``.
    coordinates : (k, 3) ndarray
        Node positions in {P}, m.
    weights : (k,) ndarray
        Tributary areas, m^2.
    vertex : (3,) ndarray
        The optic's vertex in {P}, the point about which its motion is fitted, m.
    recovery : (3k, n) ndarray
        Nodal displacements (node by node, x y z) per superelement coordinate.
    """

    name: str
    coordinates: Array
    weights: Array
    vertex: Array
    recovery: Array

    def fitted_motion_matrix(self) -> Array:
        """(6, n): the rigid-body motion [T, R] of the optic about its vertex per coordinate."""
        return np.asarray(fit_matrix(self.coordinates, self.weights, self.vertex) @ self.recovery)


def los_output_matrix(surfaces: Sequence[OpticalSurface], sensitivity: ArrayLike) -> Array:
    """Image motion per superelement coordinate: ``L_img @ [F_m1 R_m1; F_m2 R_m2; F_d R_d]``.

    Parameters
    ----------
    surfaces : sequence of OpticalSurface
        In the order of :data:`hexiso.optics.optics.OPTICS` (m1, m2, detector).
    sensitivity : (2, 18) array_like
        L_img, m of image motion per m or rad of optic motion.

    Returns
    -------
    (2, n) ndarray
        dx, dy on the detector (m) per unit coordinate.
    """
    names = tuple(s.name for s in surfaces)
    if names != OPTICS:
        raise InputError("surfaces", names, "the surfaces " + ", ".join(OPTICS) + " in order")
    T = np.vstack([s.fitted_motion_matrix() for s in surfaces])
    return np.asarray(np.asarray(sensitivity, float) @ T)


def modal_damping_matrix(
    n_boundary: int, modal_frequencies_hz: ArrayLike, damping_ratio: float
) -> Array:
    """Damping of the fixed-interface modes: ``diag(2 zeta omega_j)`` on the modal block.

    Valid for mass-normalised fixed-interface modes (unit modal mass), as Craig-Bampton
    reductions have them. The boundary block gets no damping of its own (the struts
    damp it).
    """
    if not (np.isfinite(damping_ratio) and 0 <= damping_ratio < 1):
        raise InputError("modal_damping", damping_ratio, "a damping ratio in [0, 1)")
    w = 2 * np.pi * np.asarray(modal_frequencies_hz, float)
    n = n_boundary + w.size
    C = np.zeros((n, n))
    C[n_boundary:, n_boundary:] = np.diag(2 * damping_ratio * w)
    return C


def isolated_model(
    mass: ArrayLike,
    stiffness: ArrayLike,
    damping: ArrayLike,
    hexapod: Hexapod,
    struts: StrutModel,
    output_matrix: ArrayLike,
    output_labels: Sequence[str] = ("dx", "dy"),
) -> IsolatorModel:
    """The superelement on the hexapod, as an :class:`~hexiso.response.IsolatorModel`.

    Parameters
    ----------
    mass, stiffness, damping : (n, n) array_like
        The superelement's matrices, boundary DOF (the platform twist at O_P) first.
    hexapod : Hexapod
        The isolator; its payload joints are on the platform.
    struts : StrutModel
        The strut force law.
    output_matrix : (p, n) array_like
        Outputs per coordinate.
    output_labels : sequence of str
        p names.
    """
    M = np.asarray(mass, float)
    n = M.shape[0]
    J = np.zeros((6, n))
    J[:, :6] = hexapod.jacobian()
    return IsolatorModel(
        M,
        np.asarray(stiffness, float),
        np.asarray(damping, float),
        J,
        base_jacobian(hexapod),
        struts,
        np.asarray(output_matrix, float),
        None,
        tuple(output_labels),
        {"configuration": "isolated", "strut_model": struts.describe()},
    )


def _is_craig_bampton(M: Array, K: Array, C: Array) -> bool:
    """Whether the matrices have the Craig-Bampton structure used by the fast path:
    identity modal mass, diagonal modal stiffness and damping, no boundary-modal
    stiffness or damping coupling."""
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


def isolated_transmissibility(model: IsolatorModel, frequencies_hz: ArrayLike) -> CArray:
    """Outputs per base motion of an isolated superelement, (N, p, 6) complex.

    For a Craig-Bampton superelement (unit modal mass, diagonal modal stiffness and
    damping, coupled to the boundary through the mass only) the modal coordinates are
    eliminated exactly at each frequency (a Schur complement onto the six boundary
    DOF), so the cost is a 6x6 solve per frequency whatever the number of modes. Other
    models fall back to :meth:`IsolatorModel.transmissibility`.
    """
    f = np.asarray(frequencies_hz, float)
    M, K, C = model.mass, model.stiffness, model.damping
    J = model.strut_jacobian
    if not _is_craig_bampton(M, K, C) or np.any(J[:, 6:]):
        return np.asarray(model.transmissibility(f).values)
    w = 2 * np.pi * f
    Z = model.struts.impedance(1j * w)  # (N, 6)
    Jb = J[:, :6]
    JtZ = Jb.T[None, :, :] * Z[:, None, :]  # (N, 6, 6)
    Dbb = JtZ @ Jb - (w**2)[:, None, None] * M[:6, :6] + K[:6, :6]
    if np.any(C[:6, :6]):
        Dbb = Dbb + (1j * w)[:, None, None] * C[:6, :6]
    rhs = JtZ @ model.base_jacobian
    R = model.output_matrix
    if M.shape[0] > 6:
        Mqb = M[6:, :6]
        dq = -(w**2)[:, None] + 1j * w[:, None] * np.diag(C)[None, 6:] + np.diag(K)[None, 6:]
        if np.any(dq == 0):
            raise HexisoError(
                "an undamped telescope mode falls on one of the frequencies; give the "
                "telescope modal damping"
            )
        inv = 1.0 / dq  # (N, n)
        # S = Dbb - w^4 Mbq diag(inv) Mqb
        S = Dbb - (w**4)[:, None, None] * np.einsum("ib,ki,ic->kbc", Mqb, inv, Mqb)
        xb = _solve(S, rhs, f)
        q = (w**2)[:, None, None] * inv[:, :, None] * (Mqb[None] @ xb)
        return np.asarray(R[:, :6] @ xb + R[:, 6:] @ q)
    return np.asarray(R @ _solve(Dbb, rhs, f))


def _solve(A: CArray, B: CArray, f: Array) -> CArray:
    try:
        X = np.linalg.solve(A, B)
    except np.linalg.LinAlgError:
        raise HexisoError(
            "the coupled dynamic stiffness is singular at one of the frequencies (an "
            "undamped isolator at a natural frequency); give the struts damping"
        ) from None
    if not np.all(np.isfinite(X)):
        bad = float(f[np.argmax(~np.all(np.isfinite(X), axis=(1, 2)))])
        raise HexisoError(f"the coupled response is not finite at {bad:.6g} Hz; add damping")
    return np.asarray(X)


@dataclass(frozen=True, eq=False)
class FixedBaseModel:
    """The superelement with its boundary moving with the base ("no isolator").

    The base twist x_B at O_B moves the platform rigidly: ``x_b = G x_B`` with G the
    transport from O_B to O_P (a height ``offset`` above it). The fixed-interface modes
    obey ``M_qq q'' + C_qq q' + K_qq q = -M_qb x_b''``.

    Attributes
    ----------
    mass, stiffness, damping : (n, n) ndarray
        Superelement matrices, the 6 boundary DOF first.
    output_matrix : (p, n) ndarray
    offset : float
        Height of O_P above O_B, m (the isolator's H, so that both configurations see
        the same base motion).
    """

    mass: Array
    stiffness: Array
    damping: Array
    output_matrix: Array
    offset: float = 0.0
    output_labels: tuple[str, ...] = ("dx", "dy")

    def transport(self) -> Array:
        """G (6, 6): base twist at O_B to the platform twist at O_P."""
        G = np.eye(6)
        # v_P = v_B + w x (O_P - O_B), O_P - O_B = (0, 0, offset).
        r = np.array([0.0, 0.0, self.offset])
        G[:3, 3:] = -np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        return G

    def transmissibility(self, frequencies_hz: ArrayLike) -> CArray:
        """Outputs per base displacement/rotation at O_B, (N, p, 6) complex."""
        f = np.asarray(frequencies_hz, float)
        w = 2 * np.pi * f
        G = self.transport()
        M, K, C = self.mass, self.stiffness, self.damping
        R = self.output_matrix
        out = np.broadcast_to(R[:, :6] @ G, (f.size, R.shape[0], 6)).astype(complex)
        if M.shape[0] > 6:
            Mqb = M[6:, :6]
            rhs = (w**2)[:, None, None] * (Mqb @ G)[None, :, :]
            q: CArray
            if _is_craig_bampton(M, K, C):
                dq = (
                    -(w**2)[:, None] + 1j * w[:, None] * np.diag(C)[None, 6:] + np.diag(K)[None, 6:]
                )
                if np.any(dq == 0):
                    raise HexisoError(
                        "an undamped telescope mode falls on one of the frequencies; give "
                        "the telescope modal damping"
                    )
                q = np.asarray(rhs / dq[:, :, None], dtype=complex)
            else:
                D = np.asarray(
                    -(w**2)[:, None, None] * M[6:, 6:]
                    + (1j * w)[:, None, None] * C[6:, 6:]
                    + K[6:, 6:][None, :, :],
                    dtype=complex,
                )
                q = _solve(D, rhs.astype(complex), f)
            out = out + R[:, 6:] @ q
        return np.asarray(out)


@dataclass(frozen=True, eq=False)
class LineOfSight:
    """Line-of-sight response of the load cases for several configurations.

    Attributes
    ----------
    frequencies_hz : (N,) ndarray
    image_motion_m : mapping
        ``{case: {configuration: (2, N) complex}}``: image motion dx, dy on the detector
        per load case at its amplitude, m.
    efl : float
        Effective focal length, m (line of sight = image motion / EFL).
    cases : tuple of LoadCase
    """

    frequencies_hz: Array
    image_motion_m: Mapping[str, Mapping[str, CArray]]
    efl: float
    cases: tuple[LoadCase, ...] = field(default=())

    def image_motion_um(self, case: str, configuration: str) -> Array:
        """|image motion| (N,), micrometres: sqrt(|dx|^2 + |dy|^2)."""
        v = self.image_motion_m[case][configuration]
        return np.asarray(np.sqrt(np.sum(np.abs(v) ** 2, axis=0)) * 1e6)

    def los_arcsec(self, case: str, configuration: str) -> Array:
        """Line-of-sight magnitude in object space (N,), arcsec."""
        return self.image_motion_um(case, configuration) * 1e-6 / self.efl / ARCSEC

    def peaks(self, case: str, configuration: str, count: int = 3) -> list[dict[str, float]]:
        """The highest local maxima of the LOS curve: frequency (Hz) and value (arcsec)."""
        y = self.los_arcsec(case, configuration)
        f = self.frequencies_hz
        if y.size < 3:
            return []
        idx = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
        idx = idx[np.argsort(-y[idx])][:count]
        return [{"frequency_hz": float(f[i]), "los_arcsec": float(y[i])} for i in sorted(idx)]

    @property
    def configurations(self) -> tuple[str, ...]:
        """The configurations present."""
        first = next(iter(self.image_motion_m.values()))
        return tuple(first)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: ``{case: {configuration: [N]}}`` in arcsec and um, with peaks."""
        cases = list(self.image_motion_m)
        confs = self.configurations
        return {
            "frequencies_hz": self.frequencies_hz.tolist(),
            "los_arcsec": {c: {k: self.los_arcsec(c, k).tolist() for k in confs} for c in cases},
            "image_motion_um": {
                c: {k: self.image_motion_um(c, k).tolist() for k in confs} for c in cases
            },
            "peaks": {c: {k: self.peaks(c, k) for k in confs} for c in cases},
            "load_cases": {
                c.name: {"amplitude": c.amplitude, "unit": c.unit, "description": c.description}
                for c in self.cases
            },
            "efl_m": self.efl,
            "units": {"los": "arcsec (object space)", "image_motion": "um on the detector"},
        }


def line_of_sight(
    frequencies_hz: ArrayLike,
    transmissibilities: Mapping[str, CArray],
    cases: Sequence[LoadCase],
    efl: float,
) -> LineOfSight:
    """Image motion per load case from (N, 2, 6) output-per-base-motion transmissibilities.

    Parameters
    ----------
    frequencies_hz : (N,) array_like
        Hz (> 0).
    transmissibilities : mapping
        ``{configuration: (N, 2, 6)}``: image motion (m) per unit base displacement or
        rotation (m, rad) at O_B.
    cases : sequence of LoadCase
        Harmonic base accelerations; the base displacement is ``-a / omega^2``.
    efl : float
        m.
    """
    f = np.asarray(frequencies_hz, float)
    if np.any(f <= 0):
        raise InputError("frequencies_hz", float(f.min()), "frequencies > 0 Hz")
    w2 = (2 * np.pi * f) ** 2
    out: dict[str, dict[str, CArray]] = {}
    for case in cases:
        out[case.name] = {}
        for conf, T in transmissibilities.items():
            disp = -case.amplitude / w2  # base displacement amplitude per frequency
            out[case.name][conf] = np.asarray((T[:, :, case.dof] * disp[:, None]).T)
    return LineOfSight(f, out, efl, tuple(cases))
