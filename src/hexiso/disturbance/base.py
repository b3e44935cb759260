"""What every disturbance source shares: the protocol, the tone lines, the wrench transport.

A source gives its load as a one-sided cross-spectral density (CSD) of six components
``[Fx, Fy, Fz, Mx, My, Mz]`` (a wrench, N and N m, at a reference point in the bus
frame) or ``[ax, ay, az, alpha_x, alpha_y, alpha_z]`` (an acceleration, m/s^2 and
rad/s^2, at a point). Tonal sources also give their lines as complex phasors with
``u(t) = Re(U exp(i 2 pi f t))`` (docs/disturbances.md, section 1).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.frames import point_transport
from hexiso.errors import InputError

__all__ = [
    "KINDS",
    "Kind",
    "Source",
    "SweptSource",
    "TonalSource",
    "ToneLines",
    "ToneSweep",
    "WrenchAtReference",
    "as_point",
    "as_rotation",
    "rotation_from_axis",
    "wrench_map",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]
Kind = Literal["wrench", "acceleration"]
#: The two kinds of load a source gives.
KINDS: tuple[str, ...] = ("wrench", "acceleration")


@dataclass(frozen=True, eq=False)
class ToneLines:
    """The tonal lines of a source at one operating point.

    Attributes
    ----------
    frequencies_hz : (n,) ndarray
        Frequency of each line, Hz.
    phasors : (n, 6) complex ndarray
        Complex amplitude U of each line, ``u(t) = Re(U exp(i 2 pi f t))``: N and N m
        (a wrench at the source's reference point) or m/s^2 and rad/s^2.
    labels : tuple of str
        One per line: ``"<name>:<kind>:h=<h>"``.
    """

    frequencies_hz: Array
    phasors: CArray
    labels: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class ToneSweep:
    """The tonal lines of a source over several operating speeds.

    Attributes
    ----------
    speeds_rpm : (m,) ndarray
        The speeds, rpm.
    frequencies_hz : (m, n) ndarray
        Frequency of each line at each speed, Hz.
    phasors : (m, n, 6) complex ndarray
        ``u(t) = Re(U exp(i 2 pi f t))``, N and N m at the reference point.
    labels : tuple of str
        One per line (the same lines at every speed).
    """

    speeds_rpm: Array
    frequencies_hz: Array
    phasors: CArray
    labels: tuple[str, ...]


@runtime_checkable
class Source(Protocol):
    """A disturbance source of a jitter budget.

    Attributes
    ----------
    name : str
    kind : {"wrench", "acceleration"}
    point : (3,) ndarray
        Where the load is given, m in the bus frame (the reference point of a wrench).
    band_hz : tuple of float
        (fmin, fmax), Hz: outside it the CSD is 0.
    """

    @property
    def name(self) -> str:
        """The source's name."""
        ...

    @property
    def kind(self) -> str:
        """``"wrench"`` or ``"acceleration"``."""
        ...

    @property
    def point(self) -> Array:
        """(3,) m."""
        ...

    @property
    def band_hz(self) -> tuple[float, float]:
        """(fmin, fmax), Hz."""
        ...

    def csd(self, frequencies_hz: ArrayLike) -> CArray:
        """One-sided CSD at the frequencies: (N, 6, 6) complex Hermitian."""
        ...

    def variance(self) -> Array:
        """Total mean square per component, (6,)."""
        ...

    def variance_in_band(self, fmin: float, fmax: float) -> Array:
        """Mean square per component within [fmin, fmax] Hz, (6,)."""
        ...


@runtime_checkable
class TonalSource(Source, Protocol):
    """A source made of lines: also gives them as phasors."""

    def lines(self, speed_rpm: float | None = None) -> ToneLines:
        """The lines at one operating speed (rpm; ``None`` for a fixed drive)."""
        ...


class SweptSource(TonalSource, Protocol):
    """A tonal source whose lines move with its speed over a range (reaction wheels)."""

    @property
    def rpm_range(self) -> tuple[float, float]:
        """(lowest, highest) operating speed, rpm."""
        ...

    def sweep(self, speeds_rpm: ArrayLike) -> ToneSweep:
        """The lines at each of the speeds (rpm)."""
        ...


class WrenchAtReference:
    """The members of a source that gives a wrench about its ``reference_point``."""

    reference_point: Array

    @property
    def kind(self) -> str:
        """Always ``"wrench"``."""
        return "wrench"

    @property
    def point(self) -> Array:
        """The reference point, (3,) m."""
        return self.reference_point


def as_point(value: ArrayLike, field: str) -> Array:
    """A finite (3,) point, m."""
    p = np.asarray(value, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise InputError(field, value, "a point [x, y, z] of 3 finite numbers, m")
    return p


def rotation_from_axis(axis: ArrayLike, field: str = "spin_axis") -> Array:
    """A rotation whose third column is the unit vector along ``axis``.

    The first column is the bus x axis made normal to ``axis`` (the bus y axis when
    ``axis`` is within 45 deg of x). For a rotating radial load that choice changes a
    phase only: the CSD of a load turning about the axis does not depend on it.

    Parameters
    ----------
    axis : (3,) array_like
        Nonzero direction in the bus frame.

    Returns
    -------
    (3, 3) ndarray
        Columns: the source's x, y, z axes in the bus frame.
    """
    a = np.asarray(axis, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) < 1e-12:
        raise InputError(field, axis, "a nonzero direction [x, y, z] of 3 finite numbers")
    z = a / np.linalg.norm(a)
    seed = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < np.sqrt(0.5) else np.array([0.0, 1.0, 0.0])
    x = seed - z * (seed @ z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def as_rotation(value: ArrayLike, field: str = "rotation") -> Array:
    """A proper 3x3 rotation (orthonormal to 1e-9, determinant +1)."""
    R = np.asarray(value, dtype=float)
    if R.shape != (3, 3) or not np.all(np.isfinite(R)):
        raise InputError(field, value, "a 3x3 rotation matrix of finite numbers")
    err = float(np.max(np.abs(R.T @ R - np.eye(3))))
    if err > 1e-9 or np.linalg.det(R) < 0:
        raise InputError(
            field,
            value,
            f"a proper rotation (R^T R = I to 1e-9, det = +1; off by {err:.1e}, "
            f"det = {np.linalg.det(R):.6g})",
        )
    return R


def wrench_map(rotation: ArrayLike, position: ArrayLike, reference: ArrayLike) -> Array:
    """The 6x6 map from a wrench in a source's own frame to the wrench at the reference.

    Parameters
    ----------
    rotation : (3, 3) array_like
        The source's axes in the bus frame (columns).
    position : (3,) array_like
        The source's application point r, m in the bus frame.
    reference : (3,) array_like
        The reference point r_ref, m in the bus frame.

    Returns
    -------
    (6, 6) ndarray
        ``T(r - r_ref)^T blockdiag(R, R)``: F = R F_s and M_ref = R M_s + (r - r_ref) x F,
        the transpose of the twist transport of :func:`hexiso.core.frames.point_transport`.
    """
    R = np.asarray(rotation, dtype=float)
    block = np.zeros((6, 6))
    block[:3, :3] = R
    block[3:, 3:] = R
    d = np.asarray(position, dtype=float) - np.asarray(reference, dtype=float)
    return point_transport(d).T @ block
