"""Frequency response, transmissibility, state space and random response of an isolator.

The model is a structure with ``n`` generalised coordinates ``x`` (mass, stiffness and
damping matrices M, K_s, C_s; for a rigid payload ``n = 6``, ``x`` the twist of O_P and
K_s = C_s = 0) carried by six struts over a rigid base that moves with a prescribed
twist ``x_B`` (6,) at a base point. Everything is expressed in {B} axes at the nominal
pose, DOF order [x, y, z, rx, ry, rz].

Kinematics. The strut elongations are ``delta = J x - J_B x_B`` where ``J`` (6, n) maps
the structure's coordinates to the motion of the payload joints along the struts (the
hexapod Jacobian for a rigid payload) and ``J_B`` (6, 6), with rows
``[u_i^T, ((b_i - b_0) x u_i)^T]``, maps the base twist at the base point ``b_0`` to the
motion of the base joints ``b_i`` along the struts ``u_i``.

Dynamics. With the strut impedances ``Z(s) = diag(z_i(s))``:

    (s^2 M + s C_s + K_s + J^T Z J) x = J^T Z J_B x_B + F,

so the transmissibility from base motion to the outputs ``y = R x`` is
``T(s) = R (s^2 M + s C_s + K_s + J^T Z J)^-1 J^T Z J_B``. It is the same ratio for
displacement, velocity and acceleration (harmonic motion). The force transmissibility
from loads ``F = L w`` (a wrench ``w`` at a payload point) to the reaction wrench on the
base at ``b_0`` is ``T_F(s) = J_B^T Z J (s^2 M + ...)^-1 L``; with ``L = R^T`` it is the
transpose of ``T`` (reciprocity).
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from hexiso.core.frames import point_transport
from hexiso.core.geometry import Hexapod
from hexiso.core.modal import DOF_NAMES
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import SpringDamper, StrutModel
from hexiso.errors import ConfigError, HexisoError, InputError
from hexiso.units import MILLI_G

if TYPE_CHECKING:
    from hexiso.io.config import DesignFile, SectionReader

__all__ = [
    "MICROVIBRATION_FMIN_HZ",
    "AxisSummary",
    "BasePSD",
    "FrequencyResponse",
    "IsolatorModel",
    "RandomResponse",
    "ResponseSettings",
    "ResponseSummary",
    "StateSpaceModel",
    "base_jacobian",
    "default_base_psd",
    "frequency_grid",
    "model_from_design",
    "parse_point",
    "point_transform",
    "random_response",
    "rigid_model",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

ResponseKind = Literal["base-motion", "payload-force"]
StateOutput = Literal["acceleration", "relative-displacement", "displacement"]

#: Relative distance to an undamped natural frequency under which the response is
#: refused (it is infinite there).
RESONANCE_TOLERANCE = 1e-8

#: Default frequencies of the attenuation summary, Hz.
DEFAULT_ATTENUATION_HZ = (10.0, 100.0)


# ----------------------------------------------------------------------------- helpers
def frequency_grid(fmin: float = 0.1, fmax: float = 1000.0, points: int = 1000) -> Array:
    """A logarithmic frequency grid.

    Parameters
    ----------
    fmin, fmax : float
        First and last frequency, Hz (0 < fmin < fmax).
    points : int
        Number of frequencies (>= 2).

    Returns
    -------
    (points,) ndarray, Hz
    """
    lo = _number("fmin", fmin, "a finite frequency > 0, Hz")
    hi = _number("fmax", fmax, "a finite frequency > 0, Hz")
    if not lo > 0:
        raise InputError("fmin", fmin, "a frequency > 0, Hz (the grid is logarithmic)")
    if not hi > lo:
        raise InputError("fmax", fmax, f"a frequency > fmin = {lo:g} Hz")
    if isinstance(points, bool) or not isinstance(points, int | np.integer) or points < 2:
        raise InputError("points", points, "an integer >= 2")
    return np.geomspace(lo, hi, int(points))


def _number(name: str, value: Any, accepted: str) -> float:
    if isinstance(value, bool):
        raise InputError(name, value, accepted)
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(name, value, accepted) from None
    if not math.isfinite(x):
        raise InputError(name, value, accepted)
    return x


def _frequencies(frequencies_hz: ArrayLike) -> Array:
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    if f.ndim != 1 or f.size == 0:
        raise InputError("frequencies_hz", f.shape, "a non-empty 1-D array of frequencies, Hz")
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        raise InputError("frequencies_hz", "negative or non-finite", "finite frequencies >= 0, Hz")
    return f


def point_transform(point: ArrayLike | None) -> Array:
    """The 6x6 map from the twist at O_P to the motion of a payload point.

    Parameters
    ----------
    point : (3,) array_like or None
        The point relative to O_P (in {P} = {B} axes at the nominal pose), m; None for
        O_P itself.

    Returns
    -------
    (6, 6) ndarray
        ``[[E3, -skew(r)], [0, E3]]``: ``v_r = v_P + omega x r``.
    """
    if point is None:
        return np.eye(6)
    r = np.asarray(point, dtype=float)
    if r.shape != (3,) or not np.all(np.isfinite(r)):
        raise InputError("output_point", point, "3 finite coordinates, m")
    return point_transport(r)


def base_jacobian(
    hexapod: Hexapod, base_point: ArrayLike | None = None, pose: ArrayLike | None = None
) -> Array:
    """The base Jacobian J_B: base twist at a base point to base-joint motion along struts.

    Parameters
    ----------
    hexapod : Hexapod
    base_point : (3,) array_like, optional
        b_0 in {B}, m; O_B by default.
    pose : (6,) array_like, optional
        The payload pose (sets the strut directions); nominal by default.

    Returns
    -------
    (6, 6) ndarray
        Row i ``[u_i^T, ((b_i - b_0) x u_i)^T]``; translational columns dimensionless,
        rotational ones m/rad.
    """
    u = hexapod.unit_vectors(pose)
    arm = np.array(hexapod.base_joints, dtype=float)
    if base_point is not None:
        b0 = np.asarray(base_point, dtype=float)
        if b0.shape != (3,) or not np.all(np.isfinite(b0)):
            raise InputError("base_point", base_point, "3 finite coordinates in {B}, m")
        arm = arm - b0
    return np.hstack([u, np.cross(arm, u)])


def parse_point(text: Any, *, name: str, keywords: Mapping[str, Array | None]) -> Array | None:
    """A point from a keyword (``"op"``, ``"com"``, ...) or three coordinates.

    Parameters
    ----------
    text : str or (3,) sequence
        A keyword of ``keywords`` or ``"x,y,z"`` (m) or a list of three numbers.
    name : str
        The field name for errors.
    keywords : mapping
        Keyword to point (None for the frame origin).

    Returns
    -------
    (3,) ndarray or None
    """
    accepted = "one of " + ", ".join(keywords) + " or three coordinates x,y,z in m"
    if isinstance(text, str):
        key = text.strip().lower()
        if key in keywords:
            return keywords[key]
        parts = key.split(",")
    elif isinstance(text, Sequence):
        parts = list(text)
    else:
        raise InputError(name, text, accepted)
    if len(parts) != 3:
        raise InputError(name, text, accepted)
    try:
        xyz = np.array([float(p) for p in parts])
    except (TypeError, ValueError):
        raise InputError(name, text, accepted) from None
    if not np.all(np.isfinite(xyz)):
        raise InputError(name, text, accepted)
    return xyz


def _axis_labels(n: int, prefix: str = "q") -> tuple[str, ...]:
    return DOF_NAMES if n == 6 else tuple(f"{prefix}{i + 1}" for i in range(n))


def _as_matrix(name: str, value: ArrayLike, shape: tuple[int, int]) -> Array:
    arr = np.asarray(value, dtype=float)
    if arr.shape != shape:
        raise InputError(name, arr.shape, f"a matrix of shape {shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(name, "non-finite entries", "finite numbers only")
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


# ----------------------------------------------------------------------------- model
@dataclass(frozen=True, eq=False)
class IsolatorModel:
    """A structure on six struts over a rigid, moving base (see the module docstring).

    Attributes
    ----------
    mass : (n, n) ndarray
        M, symmetric positive definite (kg, kg m, kg m^2 for a rigid payload).
    stiffness : (n, n) ndarray
        K_s, the structure's own stiffness without the struts (zero for a rigid payload).
    damping : (n, n) ndarray
        C_s, the structure's own damping without the struts.
    strut_jacobian : (6, n) ndarray
        J: coordinates to payload-joint motion along the struts.
    base_jacobian : (6, 6) ndarray
        J_B: base twist at the base point to base-joint motion along the struts.
    struts : StrutModel
        The strut force law.
    output_matrix : (p, n) ndarray
        R: coordinates to outputs (for a rigid payload, the motion of a payload point).
    load_matrix : (n, q) ndarray or None
        L: applied loads to generalised forces, for the force transmissibility; R^T when
        None.
    output_labels : tuple of str
        p names.
    description : mapping
        Where the points are (for reports), e.g. ``{"output_point": "O_P"}``.
    """

    mass: Array
    stiffness: Array
    damping: Array
    strut_jacobian: Array
    base_jacobian: Array
    struts: StrutModel
    output_matrix: Array
    load_matrix: Array | None = None
    output_labels: tuple[str, ...] = ()
    description: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        M = np.asarray(self.mass, dtype=float)
        if M.ndim != 2 or M.shape[0] != M.shape[1]:
            raise InputError("mass", M.shape, "a square matrix")
        n = M.shape[0]
        M = _as_matrix("mass", M, (n, n))
        scale = max(float(np.max(np.abs(M))), 1e-300)
        if not np.allclose(M, M.T, rtol=0, atol=1e-10 * scale):
            raise InputError("mass", "not symmetric", "a symmetric matrix")
        try:
            np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            raise InputError(
                "mass", "not positive definite", "a positive definite matrix"
            ) from None
        object.__setattr__(self, "mass", M)
        object.__setattr__(self, "stiffness", _as_matrix("stiffness", self.stiffness, (n, n)))
        object.__setattr__(self, "damping", _as_matrix("damping", self.damping, (n, n)))
        object.__setattr__(
            self, "strut_jacobian", _as_matrix("strut_jacobian", self.strut_jacobian, (6, n))
        )
        object.__setattr__(
            self, "base_jacobian", _as_matrix("base_jacobian", self.base_jacobian, (6, 6))
        )
        if not isinstance(self.struts, StrutModel):
            raise InputError("struts", self.struts, "a StrutModel (SpringDamper, DStrut, ...)")
        R = np.asarray(self.output_matrix, dtype=float)
        if R.ndim != 2 or R.shape[1] != n:
            raise InputError("output_matrix", R.shape, f"a matrix with {n} columns")
        object.__setattr__(self, "output_matrix", _as_matrix("output_matrix", R, R.shape))
        if self.load_matrix is not None:
            L = np.asarray(self.load_matrix, dtype=float)
            if L.ndim != 2 or L.shape[0] != n:
                raise InputError("load_matrix", L.shape, f"a matrix with {n} rows")
            object.__setattr__(self, "load_matrix", _as_matrix("load_matrix", L, L.shape))
        if not self.output_labels:
            object.__setattr__(self, "output_labels", _axis_labels(R.shape[0], "y"))
        elif len(self.output_labels) != R.shape[0]:
            raise InputError("output_labels", self.output_labels, f"{R.shape[0]} names")

    # ---------------------------------------------------------------- properties
    @property
    def n_dof(self) -> int:
        """Number of structural coordinates n."""
        return int(self.mass.shape[0])

    @property
    def loads(self) -> Array:
        """L (n, q): the load matrix (R^T by default)."""
        return self.output_matrix.T if self.load_matrix is None else self.load_matrix

    @property
    def is_undamped(self) -> bool:
        """True when neither the struts nor the structure dissipate energy."""
        return not self.struts.is_dissipative and not np.any(self.damping)

    def static_stiffness_matrix(self) -> Array:
        """K_s + J^T diag(z_i(0)) J: (n, n) ndarray."""
        J = self.strut_jacobian
        return self.stiffness + J.T @ (self.struts.static_stiffness[:, None] * J)

    def natural_frequencies_hz(self) -> Array:
        """Undamped natural frequencies with the static strut stiffness, (n,) ndarray, Hz."""
        lam = scipy.linalg.eigh(self.static_stiffness_matrix(), self.mass, eigvals_only=True)
        return np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi)

    # ---------------------------------------------------------------- frequency domain
    def dynamic_stiffness(self, frequencies_hz: ArrayLike) -> CArray:
        """``-omega^2 M + i omega C_s + K_s + J^T Z J``: (N, n, n) complex ndarray."""
        f = _frequencies(frequencies_hz)
        D, _ = self._dynamic(f)
        return D

    def _dynamic(self, f: Array) -> tuple[CArray, CArray]:
        w = 2 * np.pi * f
        Z = self.struts.impedance(1j * w)  # (N, 6)
        JtZ = self.strut_jacobian.T[None, :, :] * Z[:, None, :]  # (N, n, 6)
        D = JtZ @ self.strut_jacobian
        D += -(w**2)[:, None, None] * self.mass
        if np.any(self.damping):
            D += (1j * w)[:, None, None] * self.damping
        if np.any(self.stiffness):
            D += self.stiffness
        return D, JtZ

    def _check_resonance(self, f: Array) -> None:
        if not self.is_undamped:
            return
        fn = self.natural_frequencies_hz()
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

    def _solve(self, D: CArray, rhs: CArray, f: Array) -> CArray:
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

    def _motion(self, f: Array) -> CArray:
        self._check_resonance(f)
        D, JtZ = self._dynamic(f)
        X = self._solve(D, JtZ @ self.base_jacobian, f)
        return np.asarray(self.output_matrix @ X)

    def _force(self, f: Array) -> CArray:
        self._check_resonance(f)
        D, JtZ = self._dynamic(f)
        X = self._solve(
            D, np.broadcast_to(self.loads.astype(complex), (len(f), *self.loads.shape)), f
        )
        # Reaction on the base: J_B^T Z J X = (J^T Z J_B)^T X.
        return np.asarray(np.swapaxes(JtZ @ self.base_jacobian, 1, 2) @ X)

    def transmissibility(self, frequencies_hz: ArrayLike) -> FrequencyResponse:
        """Motion transmissibility from base motion (at the base point) to the outputs.

        Parameters
        ----------
        frequencies_hz : (N,) array_like
            Frequencies, Hz (>= 0).

        Returns
        -------
        FrequencyResponse
            ``values[k, i, j]``: output i per unit base motion j at frequency k
            (dimensionless for translation/translation and rotation/rotation, m/rad or
            rad/m across). The same ratio for displacement and acceleration.

        Raises
        ------
        InputError
            For an undamped system evaluated at one of its natural frequencies.
        """
        f = _frequencies(frequencies_hz)
        return FrequencyResponse(
            f,
            self._motion(f),
            "base-motion",
            input_labels=DOF_NAMES,
            output_labels=self.output_labels,
            undamped=self.is_undamped,
            natural_frequencies_hz=self.natural_frequencies_hz(),
            description=dict(self.description),
            evaluator=self._motion,
        )

    def force_transmissibility(self, frequencies_hz: ArrayLike) -> FrequencyResponse:
        """Force transmissibility from loads on the structure to the base reaction.

        Parameters
        ----------
        frequencies_hz : (N,) array_like
            Frequencies, Hz (>= 0).

        Returns
        -------
        FrequencyResponse
            ``values[k, i, j]``: component i of the reaction wrench on the base at the
            base point (N, N m) per unit load j (for a rigid payload: force/torque at
            the output point, N, N m), with the base held fixed.
        """
        f = _frequencies(frequencies_hz)
        q = self.loads.shape[1]
        return FrequencyResponse(
            f,
            self._force(f),
            "payload-force",
            input_labels=_axis_labels(q, "F"),
            output_labels=DOF_NAMES,
            undamped=self.is_undamped,
            natural_frequencies_hz=self.natural_frequencies_hz(),
            description=dict(self.description),
            evaluator=self._force,
        )

    # ---------------------------------------------------------------- state space
    def rigid_transport(self) -> Array:
        """T0 (n, 6): the structure's motion when it follows the base rigidly.

        The static solution ``(K_s + J^T K_0 J) T0 = J^T K_0 J_B``; for a rigid payload
        ``T0 = J^-1 J_B``.
        """
        J = self.strut_jacobian
        k0 = self.struts.static_stiffness
        A = self.static_stiffness_matrix()
        # Jacobi scaling: structural and strut stiffness may differ by many decades.
        d = np.sqrt(np.abs(np.diag(A)))
        d[d == 0] = 1.0
        T0 = np.linalg.solve(
            A / np.outer(d, d), (J.T @ (k0[:, None] * self.base_jacobian)) / d[:, None]
        )
        return np.asarray(T0 / d[:, None])

    def state_space(self, output: StateOutput = "acceleration") -> StateSpaceModel:
        """State-space model from base acceleration (6 inputs) to the outputs.

        Parameters
        ----------
        output : {"acceleration", "relative-displacement", "displacement"}
            ``acceleration``: absolute acceleration of the outputs (R x''), whose
            transfer function is the transmissibility T(s);
            ``relative-displacement``: R (x - T0 x_B), the motion relative to the rigid
            transport of the base; ``displacement``: absolute R x (adds the base
            displacement and velocity as 12 states, double integrators).

        Returns
        -------
        StateSpaceModel

        Notes
        -----
        States ``[y, y', w]`` with ``y = x - T0 x_B`` the motion relative to the rigid
        transport of the base (:meth:`rigid_transport`) and ``w`` the strut internal
        states. Since ``J T0 = J_B``, the strut elongation is ``J y`` and

            M y'' + C_s y' + K_s y + J^T f = -M T0 a_B,
            f = K_0 J y + C_0 J y' + C_w w,   w' = A_w w + B_w J y.

        This needs ``K_s T0 = 0`` and ``C_s T0 = 0`` (the structure does not resist
        being carried rigidly), which holds for a rigid payload and for a free-free
        superelement.

        Raises
        ------
        HexisoError
            For a strut model without a state-space form (hysteretic).
        """
        if output not in ("acceleration", "relative-displacement", "displacement"):
            raise InputError(
                "output", output, "one of acceleration, relative-displacement, displacement"
            )
        law = self.struts.force_law()
        n = self.n_dof
        J = self.strut_jacobian
        T0 = self.rigid_transport()
        scale_j = max(float(np.max(np.abs(self.base_jacobian))), 1e-300)
        if not np.allclose(J @ T0, self.base_jacobian, rtol=0, atol=1e-7 * scale_j):
            raise InputError(
                "strut_jacobian",
                "no rigid transport",
                "a structure that can follow a rigid base motion (J T0 = J_B)",
            )
        for name, mat in (("stiffness", self.stiffness), ("damping", self.damping)):
            if np.any(mat):
                ref = max(float(np.max(np.abs(mat))), 1e-300) * max(
                    float(np.max(np.abs(T0))), 1e-300
                )
                if not np.allclose(mat @ T0, 0.0, rtol=0, atol=1e-7 * ref):
                    raise InputError(
                        name,
                        "resists rigid motion",
                        "a structural matrix with the rigid transport T0 in its null space",
                    )
        nw = law.n_states
        Minv = np.linalg.inv(self.mass)
        K_tot = self.stiffness + J.T @ (law.stiffness[:, None] * J)
        C_tot = self.damping + J.T @ (law.damping[:, None] * J)
        A = np.zeros((2 * n + nw, 2 * n + nw))
        A[:n, n : 2 * n] = np.eye(n)
        A[n : 2 * n, :n] = -Minv @ K_tot
        A[n : 2 * n, n : 2 * n] = -Minv @ C_tot
        if nw:
            A[n : 2 * n, 2 * n :] = -Minv @ J.T @ law.output
            A[2 * n :, :n] = law.input @ J
            A[2 * n :, 2 * n :] = law.dynamics
        B = np.zeros((2 * n + nw, 6))
        B[n : 2 * n] = -T0
        R = self.output_matrix
        p = R.shape[0]
        labels = (
            tuple(f"y_{c}" for c in _axis_labels(n))
            + tuple(f"dy_{c}" for c in _axis_labels(n))
            + tuple(law.state_labels or (f"w{i + 1}" for i in range(nw)))
        )
        if output == "acceleration":
            C = R @ A[n : 2 * n]
            D = np.zeros((p, 6))
        elif output == "relative-displacement":
            C = np.zeros((p, A.shape[0]))
            C[:, :n] = R
            D = np.zeros((p, 6))
        else:
            ns = A.shape[0]
            A2 = np.zeros((ns + 12, ns + 12))
            A2[:ns, :ns] = A
            A2[ns : ns + 6, ns + 6 :] = np.eye(6)
            B2 = np.zeros((ns + 12, 6))
            B2[:ns] = B
            B2[ns + 6 :] = np.eye(6)
            C = np.zeros((p, ns + 12))
            C[:, :n] = R
            C[:, ns : ns + 6] = R @ T0
            A, B, D = A2, B2, np.zeros((p, 6))
            labels = (
                labels
                + tuple(f"base_{c}" for c in DOF_NAMES)
                + tuple(f"dbase_{c}" for c in DOF_NAMES)
            )
        return StateSpaceModel(
            A,
            B,
            C,
            D,
            state_labels=labels,
            input_labels=tuple(f"a_base_{c}" for c in DOF_NAMES),
            output_labels=self.output_labels,
            output=output,
        )


def rigid_model(
    hexapod: Hexapod,
    payload: RigidPayload,
    struts: StrutModel,
    *,
    output_point: ArrayLike | None = None,
    base_point: ArrayLike | None = None,
) -> IsolatorModel:
    """The rigid-payload isolator as an :class:`IsolatorModel` (coordinates: twist of O_P).

    Parameters
    ----------
    hexapod : Hexapod
    payload : RigidPayload
    struts : StrutModel
    output_point : (3,) array_like, optional
        The payload point whose motion is the output (and where loads act), in {P}, m;
        O_P by default.
    base_point : (3,) array_like, optional
        The base point whose twist is the input (and where the base reaction is
        reduced), in {B}, m; O_B by default.

    Returns
    -------
    IsolatorModel
    """
    M = payload.mass_matrix()
    J = hexapod.jacobian()
    JB = base_jacobian(hexapod, base_point)
    R = point_transform(output_point)
    desc = {
        "output_point_in_P_m": [0.0, 0.0, 0.0]
        if output_point is None
        else list(map(float, np.asarray(output_point))),
        "base_point_in_B_m": [0.0, 0.0, 0.0]
        if base_point is None
        else list(map(float, np.asarray(base_point))),
        "strut_model": struts.describe(),
    }
    z = np.zeros((6, 6))
    return IsolatorModel(M, z, z, J, JB, struts, R, None, DOF_NAMES, desc)


def model_from_design(
    design: DesignFile,
    *,
    output_point: Any = "op",
    base_point: Any = "ob",
    struts: StrutModel | None = None,
) -> IsolatorModel:
    """The rigid-payload model of a design file.

    Parameters
    ----------
    design : DesignFile
    output_point : str or (3,) array_like
        ``"op"``, ``"com"`` or coordinates in {P}, m.
    base_point : str or (3,) array_like
        ``"ob"`` or coordinates in {B}, m.
    struts : StrutModel, optional
        Overrides the design's strut model.
    """
    op = parse_point(
        output_point,
        name="output_point",
        keywords={"op": None, "com": np.array(design.payload.center_of_mass, dtype=float)},
    )
    bp = parse_point(base_point, name="base_point", keywords={"ob": None})
    model = struts or design.struts or SpringDamper(design.stiffness, design.damping)
    return rigid_model(design.hexapod, design.payload, model, output_point=op, base_point=bp)


# ----------------------------------------------------------------------------- results
@dataclass(frozen=True)
class AxisSummary:
    """Summary of one transmissibility curve.

    Attributes
    ----------
    name : str
        The curve (``"x"`` ... ``"rz"`` for a diagonal term, ``"frobenius"``).
    peak_frequency_hz : float
        Frequency of the largest value, Hz.
    peak_magnitude : float
        The largest value (amplification at resonance).
    isolation_frequency_hz : float or None
        The frequency above which the value stays below 1 up to the end of the grid,
        Hz; None when it is >= 1 at the last frequency.
    attenuation_hz : tuple of float
        Frequencies of the attenuation values, Hz.
    attenuation : tuple of float
        The magnitude at each of them (exact, not interpolated).
    peak_limited_by_grid : bool
        True for an undamped system: the true peak is infinite.
    """

    name: str
    peak_frequency_hz: float
    peak_magnitude: float
    isolation_frequency_hz: float | None
    attenuation_hz: tuple[float, ...]
    attenuation: tuple[float, ...]
    peak_limited_by_grid: bool = False

    @property
    def peak_db(self) -> float:
        """20 log10 of the peak."""
        return 20 * math.log10(self.peak_magnitude)

    def attenuation_db(self) -> tuple[float, ...]:
        """20 log10 of the attenuation magnitudes."""
        return tuple(20 * math.log10(a) if a > 0 else -math.inf for a in self.attenuation)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        return {
            "name": self.name,
            "peak_frequency_hz": self.peak_frequency_hz,
            "peak_magnitude": self.peak_magnitude,
            "peak_db": self.peak_db,
            "peak_limited_by_grid": self.peak_limited_by_grid,
            "isolation_frequency_hz": self.isolation_frequency_hz,
            "attenuation": [
                {"frequency_hz": f, "magnitude": a, "db": d}
                for f, a, d in zip(
                    self.attenuation_hz, self.attenuation, self.attenuation_db(), strict=True
                )
            ],
        }


@dataclass(frozen=True)
class ResponseSummary:
    """Per-axis summaries of a 6x6 transmissibility and of ||T||_F / sqrt(6).

    Attributes
    ----------
    axes : tuple of AxisSummary
        One per diagonal term, DOF order.
    frobenius : AxisSummary
        Of the single-number curve ||T(f)||_F / sqrt(m).
    undamped : bool
        The system has no damping: peaks are limited by the grid.
    """

    axes: tuple[AxisSummary, ...]
    frobenius: AxisSummary
    undamped: bool

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary."""
        out: dict[str, Any] = {
            "axes": {a.name: a.as_dict() for a in self.axes},
            "frobenius": self.frobenius.as_dict(),
            "undamped": self.undamped,
        }
        if self.undamped:
            out["note"] = (
                "undamped system: the response is infinite at the natural frequencies; "
                "the peaks are the largest values on the frequency grid"
            )
        return out


Evaluator = Callable[[Array], CArray]


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """A matrix frequency response H(f) (transmissibility).

    Attributes
    ----------
    frequencies_hz : (N,) ndarray
        Hz.
    values : (N, p, m) complex ndarray
        ``values[k, i, j]``: output i per unit input j at frequency k.
    kind : {"base-motion", "payload-force"}
        Motion transmissibility or force transmissibility.
    input_labels, output_labels : tuple of str
    undamped : bool
        The system has no damping.
    natural_frequencies_hz : (n,) ndarray
        Undamped natural frequencies (static strut stiffness), Hz.
    description : mapping
        Points and strut model, for reports.
    evaluator : callable or None
        ``f -> values`` at other frequencies (exact attenuation and peak refinement).
    """

    frequencies_hz: Array
    values: CArray
    kind: ResponseKind
    input_labels: tuple[str, ...] = DOF_NAMES
    output_labels: tuple[str, ...] = DOF_NAMES
    undamped: bool = False
    natural_frequencies_hz: Array = field(default_factory=lambda: np.zeros(0))
    description: Mapping[str, Any] = field(default_factory=dict)
    evaluator: Evaluator | None = field(default=None, repr=False)

    @property
    def magnitude(self) -> Array:
        """|H|: (N, p, m) ndarray."""
        return np.abs(self.values)

    @property
    def phase_deg(self) -> Array:
        """arg H: (N, p, m) ndarray, deg in (-180, 180]."""
        return np.degrees(np.angle(self.values))

    def diagonal(self) -> CArray:
        """The diagonal terms H_ii: (N, min(p, m)) complex ndarray."""
        return np.diagonal(self.values, axis1=1, axis2=2)

    def frobenius(self) -> Array:
        """||H(f)||_F / sqrt(min(p, m)): (N,) ndarray (1 for an identity)."""
        p, m = self.values.shape[1:]
        return np.asarray(np.linalg.norm(self.values, axis=(1, 2)) / math.sqrt(min(p, m)))

    def at(self, frequencies_hz: ArrayLike) -> CArray:
        """H at other frequencies: exact with the evaluator, else log-log interpolated."""
        f = _frequencies(frequencies_hz)
        if self.evaluator is not None:
            return self.evaluator(f)
        lf, lg = np.log(self.frequencies_hz), np.log(np.maximum(f, 1e-300))
        re = np.stack(
            [np.interp(lg, lf, v) for v in self.values.reshape(len(lf), -1).real.T], axis=1
        )
        im = np.stack(
            [np.interp(lg, lf, v) for v in self.values.reshape(len(lf), -1).imag.T], axis=1
        )
        return (re + 1j * im).reshape(len(f), *self.values.shape[1:])

    def summary(self, attenuation_hz: Sequence[float] = DEFAULT_ATTENUATION_HZ) -> ResponseSummary:
        """Per-axis resonance peak, isolation frequency and attenuation.

        Parameters
        ----------
        attenuation_hz : sequence of float
            Frequencies at which to report |H_ii|, Hz (> 0); 10 and 100 Hz by default.

        Returns
        -------
        ResponseSummary

        Notes
        -----
        The peak is the grid maximum refined by local re-evaluation (damped systems);
        the isolation frequency the last crossing of |H| = 1, refined by bisection.
        """
        att = tuple(_number("attenuation_hz", a, "a frequency > 0, Hz") for a in attenuation_hz)
        if any(a <= 0 for a in att):
            raise InputError("attenuation_hz", list(att), "frequencies > 0, Hz")
        n = min(self.values.shape[1:])

        def diag_curve(v: CArray) -> Array:
            return np.abs(np.diagonal(v, axis1=1, axis2=2)[:, :n])

        def frob_curve(v: CArray) -> Array:
            return np.asarray(np.linalg.norm(v, axis=(1, 2))[:, None] / math.sqrt(n))

        axes = self._summaries(diag_curve, self.input_labels[:n], att)
        frob = self._summaries(frob_curve, ("frobenius",), att)[0]
        return ResponseSummary(tuple(axes), frob, self.undamped)

    def _summaries(
        self, curve: Callable[[CArray], Array], names: Sequence[str], att: tuple[float, ...]
    ) -> list[AxisSummary]:
        f = self.frequencies_hz
        g = curve(self.values)  # (N, c)
        c = g.shape[1]

        def evaluate(freqs: Array) -> Array:
            return curve(self.at(freqs))

        # Peaks.
        k = np.argmax(g, axis=0)
        pf = f[k].astype(float)
        pm = g[k, np.arange(c)].astype(float)
        if self.evaluator is not None and not self.undamped and len(f) >= 3:
            for j in range(c):
                kj = int(k[j])
                if 0 < kj < len(f) - 1:
                    lo, hi = f[kj - 1], f[kj + 1]
                    for _ in range(3):
                        trial = np.geomspace(lo, hi, 41)
                        vals = evaluate(trial)[:, j]
                        i = int(np.argmax(vals))
                        if vals[i] > pm[j]:
                            pm[j], pf[j] = float(vals[i]), float(trial[i])
                        lo, hi = trial[max(i - 1, 0)], trial[min(i + 1, 40)]
        # Isolation frequency: after the last grid point with |H| >= 1.
        iso: list[float | None] = []
        brackets: list[tuple[int, float, float]] = []
        for j in range(c):
            above = np.nonzero(g[:, j] >= 1.0)[0]
            if above.size == 0:
                iso.append(float(f[0]))
            elif above[-1] == len(f) - 1:
                iso.append(None)
            else:
                i = int(above[-1])
                iso.append(None)
                brackets.append((j, float(f[i]), float(f[i + 1])))
        if brackets:
            js = [b[0] for b in brackets]
            lo = np.log([b[1] for b in brackets])
            hi = np.log([b[2] for b in brackets])
            if self.evaluator is not None:
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    vals = evaluate(np.exp(mid))
                    above_mid = vals[np.arange(len(js)), js] >= 1.0
                    lo = np.where(above_mid, mid, lo)
                    hi = np.where(above_mid, hi, mid)
                    if np.all(hi - lo < 1e-14):
                        break
                roots = np.exp(0.5 * (lo + hi))
            else:
                roots = np.empty(len(js))
                for q, (j, a, b) in enumerate(brackets):
                    ga, gb = curve(self.at([a, b]))[:, j]
                    t = math.log(ga) / (math.log(ga) - math.log(gb)) if ga != gb else 0.0
                    roots[q] = math.exp(math.log(a) + t * (math.log(b) - math.log(a)))
            for q, j in enumerate(js):
                iso[j] = float(roots[q])
        # Attenuation at chosen frequencies.
        att_vals = evaluate(np.asarray(att, dtype=float)) if att else np.zeros((0, c))
        return [
            AxisSummary(
                names[j],
                float(pf[j]),
                float(pm[j]),
                iso[j],
                att,
                tuple(float(v) for v in att_vals[:, j]),
                self.undamped,
            )
            for j in range(c)
        ]

    def as_dict(self, *, summary: ResponseSummary | None = None) -> dict[str, Any]:
        """The JSON layout of ``hexiso frf --json``.

        ``transmissibility`` holds ``magnitude`` and ``phase_deg`` indexed
        [output][input][frequency].
        """
        out: dict[str, Any] = {
            "input": self.kind,
            "dof_order": list(DOF_NAMES),
            "input_labels": list(self.input_labels),
            "output_labels": list(self.output_labels),
            "frequencies_hz": self.frequencies_hz.tolist(),
            "transmissibility": {
                "magnitude": np.transpose(self.magnitude, (1, 2, 0)).tolist(),
                "phase_deg": np.transpose(self.phase_deg, (1, 2, 0)).tolist(),
            },
            "natural_frequencies_hz": self.natural_frequencies_hz.tolist(),
            "undamped": self.undamped,
        }
        out.update(dict(self.description))
        if summary is not None:
            out["summary"] = summary.as_dict()
        return out


# ----------------------------------------------------------------------------- state space
@dataclass(frozen=True, eq=False)
class StateSpaceModel:
    """A continuous-time linear system ``x' = A x + B u``, ``y = C x + D u`` (SI).

    Attributes
    ----------
    A : (ns, ns) ndarray
    B : (ns, m) ndarray
    C : (p, ns) ndarray
    D : (p, m) ndarray
    state_labels, input_labels, output_labels : tuple of str
    output : str
        What the outputs are (``acceleration``, ...).
    """

    A: Array
    B: Array
    C: Array
    D: Array
    state_labels: tuple[str, ...] = ()
    input_labels: tuple[str, ...] = ()
    output_labels: tuple[str, ...] = ()
    output: str = "acceleration"

    @property
    def n_states(self) -> int:
        """Number of states."""
        return int(self.A.shape[0])

    def poles(self) -> CArray:
        """Eigenvalues of A, rad/s."""
        return np.asarray(np.linalg.eigvals(self.A))

    def frequency_response(self, frequencies_hz: ArrayLike) -> CArray:
        """``C (i omega - A)^-1 B + D``: (N, p, m) complex ndarray (vectorised)."""
        f = _frequencies(frequencies_hz)
        s = 2j * np.pi * f
        lhs = s[:, None, None] * np.eye(self.n_states) - self.A[None]
        X = np.linalg.solve(lhs, np.broadcast_to(self.B.astype(complex), (len(f), *self.B.shape)))
        return np.asarray(self.C @ X + self.D)

    def to_control(self, name: str | None = None) -> Any:
        """The model as a ``control.StateSpace`` (needs the optional ``control`` package)."""
        try:
            import control
        except ImportError:  # pragma: no cover - optional dependency
            raise HexisoError(
                "to_control() needs the python-control package (pip install 'hexiso[control]')"
            ) from None
        kwargs: dict[str, Any] = {
            "inputs": list(self.input_labels) or None,
            "outputs": list(self.output_labels) or None,
            "states": list(self.state_labels) or None,
        }
        if name is not None:
            kwargs["name"] = name
        return control.ss(self.A, self.B, self.C, self.D, **kwargs)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary of the matrices and labels."""
        return {
            "A": self.A.tolist(),
            "B": self.B.tolist(),
            "C": self.C.tolist(),
            "D": self.D.tolist(),
            "state_labels": list(self.state_labels),
            "input_labels": list(self.input_labels),
            "output_labels": list(self.output_labels),
            "output": self.output,
        }


# ----------------------------------------------------------------------------- PSD
@dataclass(frozen=True, eq=False)
class BasePSD:
    """A base-acceleration power spectral density per axis, uncorrelated axes.

    Attributes
    ----------
    frequencies_hz : (K,) ndarray
        Strictly increasing, > 0, Hz (K >= 2).
    values : (K, 6) ndarray
        PSD per axis [x, y, z, rx, ry, rz], (m/s^2)^2/Hz and (rad/s^2)^2/Hz, >= 0.

    Notes
    -----
    Between table points the PSD is interpolated linearly in log-log (straight lines
    on a log-log plot, as PSD specifications are drawn; linearly where a value is 0);
    outside the table it is 0 (see :meth:`covers`).
    """

    frequencies_hz: Array
    values: Array

    def __post_init__(self) -> None:
        f = np.asarray(self.frequencies_hz, dtype=float)
        v = np.asarray(self.values, dtype=float)
        if f.ndim != 1 or f.size < 2:
            raise InputError("psd.frequencies_hz", f.tolist(), "at least 2 frequencies, Hz")
        if not np.all(np.isfinite(f)) or np.any(f <= 0):
            raise InputError("psd.frequencies_hz", f.tolist(), "finite frequencies > 0, Hz")
        if np.any(np.diff(f) <= 0):
            i = int(np.argmax(np.diff(f) <= 0))
            raise InputError(
                "psd.frequencies_hz",
                f.tolist(),
                f"strictly increasing frequencies (entry {i + 2} = {f[i + 1]:g} Hz follows "
                f"{f[i]:g} Hz)",
            )
        if v.shape != (f.size, 6):
            raise InputError("psd.values", v.shape, f"a ({f.size}, 6) array")
        for j, name in enumerate(DOF_NAMES):
            col = v[:, j]
            if not np.all(np.isfinite(col)) or np.any(col < 0):
                raise InputError(
                    f"psd.{name}",
                    col.tolist(),
                    "finite PSD values >= 0, (m/s^2)^2/Hz or (rad/s^2)^2/Hz",
                )
        f.setflags(write=False)
        v.setflags(write=False)
        object.__setattr__(self, "frequencies_hz", f)
        object.__setattr__(self, "values", v)

    @classmethod
    def from_columns(
        cls, frequencies_hz: ArrayLike, columns: Mapping[str, ArrayLike], *, source: str = "psd"
    ) -> BasePSD:
        """From a frequency list and per-axis lists (missing axes are 0)."""
        f = np.asarray(frequencies_hz, dtype=float)
        v = np.zeros((f.size, 6))
        if not columns:
            raise InputError(f"{source}", "no axis", "at least one of " + ", ".join(DOF_NAMES))
        for name, col in columns.items():
            if name not in DOF_NAMES:
                raise InputError(f"{source}.{name}", col, "an axis: " + ", ".join(DOF_NAMES))
            try:
                arr = np.asarray(col, dtype=float)
            except (TypeError, ValueError):
                raise InputError(f"{source}.{name}", col, "a list of numbers") from None
            if arr.shape != f.shape:
                raise InputError(f"{source}.{name}", col, f"{f.size} values, one per frequency")
            v[:, DOF_NAMES.index(name)] = arr
        return cls(f, v)

    @classmethod
    def from_csv(cls, path: str | os.PathLike[str]) -> BasePSD:
        """From a CSV file: a header ``frequency_hz,x,...`` (any subset of the axes).

        Lines starting with ``#`` are comments.
        """
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise ConfigError("psd.file", str(p), "an existing CSV file (not found)") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise ConfigError("psd.file", str(p), f"a readable UTF-8 CSV file ({exc})") from None
        rows = [
            r
            for r in csv.reader(
                line
                for line in text.splitlines()
                if line.strip() and not line.lstrip().startswith("#")
            )
        ]
        if len(rows) < 3:
            raise ConfigError("psd.file", str(p), "a header and at least 2 rows")
        header = [h.strip().lower() for h in rows[0]]
        if header[0] not in ("frequency_hz", "frequencies_hz", "f_hz"):
            raise ConfigError(
                "psd.file", str(p), "a header whose first column is frequency_hz, then axes"
            )
        try:
            data = np.array([[float(x) for x in r] for r in rows[1:]])
        except ValueError:
            raise ConfigError("psd.file", str(p), "numbers in every row after the header") from None
        if data.ndim != 2 or data.shape[1] != len(header):
            raise ConfigError("psd.file", str(p), f"{len(header)} columns in every row")
        try:
            return cls.from_columns(
                data[:, 0], {h: data[:, i + 1] for i, h in enumerate(header[1:])}
            )
        except ConfigError:
            raise
        except InputError as exc:
            raise ConfigError(exc.field, exc.value, f"{exc.accepted} (in {p})") from None

    @classmethod
    def from_section(cls, r: SectionReader, base_dir: Path | None = None) -> BasePSD:
        """From the ``[psd]`` section: ``frequencies_hz`` and per-axis lists, or ``file``.

        Parameters
        ----------
        r : SectionReader
            The ``[psd]`` reader.
        base_dir : Path, optional
            Folder against which a relative ``file`` is resolved.
        """
        try:
            if r.has("file"):
                name = r.string("file")
                r.finish()
                path = Path(name)
                if not path.is_absolute() and base_dir is not None:
                    path = base_dir / path
                return cls.from_csv(path)
            f = r.raw("frequencies_hz")
            cols = {a: r.raw(a) for a in DOF_NAMES if r.has(a)}
            r.finish()
            return cls.from_columns(f, cols, source=r.name)
        except ConfigError:
            raise
        except InputError as exc:
            raise ConfigError(exc.field, exc.value, exc.accepted) from None

    def at(self, frequencies_hz: ArrayLike) -> Array:
        """The PSD at other frequencies (log-log interpolation, 0 outside): (N, 6)."""
        f = _frequencies(frequencies_hz)
        ft = self.frequencies_hz
        out = np.zeros((f.size, 6))
        inside = (f >= ft[0]) & (f <= ft[-1])
        fi = f[inside]
        if fi.size == 0:
            return out
        k = np.clip(np.searchsorted(ft, fi, side="right") - 1, 0, ft.size - 2)
        f0, f1 = ft[k], ft[k + 1]
        t = np.log(fi / f0) / np.log(f1 / f0)
        v0, v1 = self.values[k], self.values[k + 1]
        positive = (v0 > 0) & (v1 > 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            loglog = np.exp(
                np.log(np.where(positive, v0, 1.0)) * (1 - t[:, None])
                + np.log(np.where(positive, v1, 1.0)) * t[:, None]
            )
        lin = v0 + (v1 - v0) * ((fi - f0) / (f1 - f0))[:, None]
        out[inside] = np.where(positive, loglog, lin)
        return out

    def covers(self, fmin: float, fmax: float) -> bool:
        """Whether the table spans [fmin, fmax]."""
        return bool(self.frequencies_hz[0] <= fmin and self.frequencies_hz[-1] >= fmax)

    def as_dict(self) -> dict[str, Any]:
        """The ``[psd]`` section."""
        out: dict[str, Any] = {"frequencies_hz": self.frequencies_hz.tolist()}
        for j, name in enumerate(DOF_NAMES):
            if np.any(self.values[:, j]):
                out[name] = self.values[:, j].tolist()
        return out


@dataclass(frozen=True, eq=False)
class RandomResponse:
    """Random response to uncorrelated inputs: output PSD, RMS and cumulative RMS.

    Attributes
    ----------
    frequencies_hz : (N,) ndarray
        Hz.
    input_psd : (N, m) ndarray
        Input PSD on the grid ((m/s^2)^2/Hz, (rad/s^2)^2/Hz for base acceleration).
    output_psd : (N, p) ndarray
        ``sum_j |H_ij|^2 S_j``: output acceleration PSD (same units as the input for a
        motion transmissibility).
    rms : (p,) ndarray
        sqrt of the integral of ``output_psd`` over the grid (trapezoid).
    cumulative_rms : (N, p) ndarray
        The RMS accumulated from the lowest frequency up to each frequency.
    displacement_rms : (p,) ndarray
        RMS of ``output_psd / (2 pi f)^4`` (the displacement, m and rad, when the
        outputs are accelerations).
    input_rms : (m,) ndarray
        RMS of the input over the grid.
    output_labels, input_labels : tuple of str
    """

    frequencies_hz: Array
    input_psd: Array
    output_psd: Array
    rms: Array
    cumulative_rms: Array
    displacement_rms: Array
    input_rms: Array
    output_labels: tuple[str, ...] = DOF_NAMES
    input_labels: tuple[str, ...] = DOF_NAMES

    def as_dict(self, *, curves: bool = True) -> dict[str, Any]:
        """JSON-ready dictionary; ``curves`` adds the PSD and cumulative RMS per output
        as [output][frequency]."""
        out: dict[str, Any] = {
            "rms": dict(zip(self.output_labels, self.rms.tolist(), strict=True)),
            "displacement_rms": dict(
                zip(self.output_labels, self.displacement_rms.tolist(), strict=True)
            ),
            "input_rms": dict(zip(self.input_labels, self.input_rms.tolist(), strict=True)),
        }
        if curves:
            out["output_psd"] = self.output_psd.T.tolist()
            out["cumulative_rms"] = self.cumulative_rms.T.tolist()
        return out


def random_response(response: FrequencyResponse, psd: BasePSD | ArrayLike) -> RandomResponse:
    """Output PSD and RMS for uncorrelated inputs of given PSD.

    Parameters
    ----------
    response : FrequencyResponse
        H(f), (N, p, m).
    psd : BasePSD or (N, m) array_like
        The input PSD (interpolated onto the response's grid when a BasePSD).

    Returns
    -------
    RandomResponse

    Notes
    -----
    ``S_y,i(f) = sum_j |H_ij(f)|^2 S_u,j(f)``; RMS by the trapezoid rule on the grid,
    so the grid must resolve the resonance peaks (use a fine log grid).
    """
    f = response.frequencies_hz
    H = response.values
    if len(f) < 2 or np.any(np.diff(f) <= 0):
        raise InputError("frequencies_hz", "not increasing", "an increasing grid of >= 2 points")
    if isinstance(psd, BasePSD):
        S = psd.at(f)
    else:
        S = np.asarray(psd, dtype=float)
        if S.shape != (len(f), H.shape[2]):
            raise InputError("psd", S.shape, f"an array of shape ({len(f)}, {H.shape[2]})")
        if not np.all(np.isfinite(S)) or np.any(S < 0):
            raise InputError("psd", "negative or non-finite", "finite PSD values >= 0")
    import scipy.integrate

    S_out = np.einsum("kij,kj->ki", np.abs(H) ** 2, S)
    cum = scipy.integrate.cumulative_trapezoid(S_out, f, axis=0, initial=0.0)
    w4 = (2 * np.pi * f) ** 4
    with np.errstate(divide="ignore", invalid="ignore"):
        disp = np.where(w4[:, None] > 0, S_out / w4[:, None], 0.0)
    return RandomResponse(
        frequencies_hz=f,
        input_psd=S,
        output_psd=S_out,
        rms=np.sqrt(cum[-1]),
        cumulative_rms=np.sqrt(cum),
        displacement_rms=np.sqrt(scipy.integrate.trapezoid(disp, f, axis=0)),
        input_rms=np.sqrt(scipy.integrate.trapezoid(S, f, axis=0)),
        output_labels=response.output_labels,
        input_labels=response.input_labels,
    )


# ----------------------------------------------------------------------------- settings
@dataclass(frozen=True)
class ResponseSettings:
    """The ``[response]`` section of a design file (all optional).

    Attributes
    ----------
    fmin_hz, fmax_hz : float
        Grid limits, Hz (0.1 and 1000 by default).
    points : int
        Grid size (1000 by default).
    output_point : str or tuple of float
        ``"op"``, ``"com"`` or coordinates in {P}, m.
    base_point : str or tuple of float
        ``"ob"`` or coordinates in {B}, m.
    attenuation_hz : tuple of float
        Frequencies of the attenuation summary, Hz.
    """

    fmin_hz: float = 0.1
    fmax_hz: float = 1000.0
    points: int = 1000
    output_point: str | tuple[float, ...] = "op"
    base_point: str | tuple[float, ...] = "ob"
    attenuation_hz: tuple[float, ...] = DEFAULT_ATTENUATION_HZ

    @classmethod
    def from_section(cls, r: SectionReader | None) -> ResponseSettings:
        """Read ``[response]`` (None: the defaults); unknown keys raise."""
        if r is None:
            return cls()
        d = cls()

        def point(key: str, default: Any) -> str | tuple[float, ...]:
            v = r.raw(key, default)
            if isinstance(v, str):
                return v
            return tuple(float(x) for x in r.array(key, (3,), unit="m"))

        out = cls(
            fmin_hz=r.number("fmin_hz", d.fmin_hz, minimum=0.0, strict=True, unit="Hz"),
            fmax_hz=r.number("fmax_hz", d.fmax_hz, minimum=0.0, strict=True, unit="Hz"),
            points=r.integer("points", d.points, minimum=2),
            output_point=point("output_point", d.output_point),
            base_point=point("base_point", d.base_point),
            attenuation_hz=tuple(
                float(x)
                for x in _positive_list(
                    r.field("attenuation_hz"), r.raw("attenuation_hz", list(d.attenuation_hz))
                )
            ),
        )
        r.finish()
        if not out.fmax_hz > out.fmin_hz:
            raise ConfigError(
                r.field("fmax_hz"), out.fmax_hz, f"a frequency > fmin_hz = {out.fmin_hz:g} Hz"
            )
        return out


def _positive_list(name: str, value: Any) -> list[float]:
    if not isinstance(value, list) or not all(
        isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x) and x > 0
        for x in value
    ):
        raise ConfigError(name, value, "a list of frequencies > 0, Hz")
    return [float(x) for x in value]


#: Lower edge of the illustrative microvibration spectrum, Hz.
MICROVIBRATION_FMIN_HZ = 5.0


def default_base_psd(fmin_hz: float = 0.1, fmax_hz: float = 1000.0) -> Any:
    """An illustrative microvibration base-acceleration PSD.

    White from :data:`MICROVIBRATION_FMIN_HZ` (5 Hz) to ``fmax_hz`` at 1 mg RMS per
    translation and 1e-6 rad/s^2 RMS per rotation (the amplitudes of note Table 3), and
    nothing below 5 Hz: that band belongs to the attitude control and the fast steering
    mirror, not to the microvibration sources (reaction wheels, cryocoolers) an isolator
    is for. The note gives no spectrum; bring your own with a ``[psd]`` section.
    """
    lo = max(MICROVIBRATION_FMIN_HZ, fmin_hz)
    band = fmax_hz - lo
    f = np.array([fmin_hz, lo * (1 - 1e-9), lo, fmax_hz])
    on = np.array([0.0, 0.0, 1.0, 1.0])
    values = np.column_stack([on * MILLI_G**2 / band] * 3 + [on * (1e-6) ** 2 / band] * 3)
    return BasePSD(f, values)
