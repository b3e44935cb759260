"""Reaction wheels: the empirical harmonic model, its tones and its broadband spectrum.

Masterson, Miller & Grogan, "Development and validation of reaction wheel disturbance
models: empirical model", J. Sound Vib. 249(3), 575-598 (2002): each disturbance is a sum
of harmonics of the wheel speed with amplitudes proportional to the speed squared,
``u(t) = sum_i C_i Omega^2 sin(2 pi h_i Omega/60 t + phi_i)`` (Omega in rpm, C_i in
N/rpm^2 or N m/rpm^2), for the radial force, the axial force and the radial torque
(docs/disturbances.md, section 1).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.disturbance.base import (
    ToneLines,
    ToneSweep,
    WrenchAtReference,
    as_point,
    as_rotation,
    rotation_from_axis,
    wrench_map,
)
from hexiso.errors import InputError

__all__ = [
    "ITHACO_E_WHEEL",
    "PYRAMID_AZIMUTHS_DEG",
    "WHEELS_NAME",
    "WHEEL_KINDS",
    "WHEEL_MODELS",
    "HarmonicSeries",
    "ReactionWheels",
    "Wheel",
    "WheelTable",
    "pyramid_wheels",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

#: The three disturbances of the model, in the wheel frame (spin axis z).
WHEEL_KINDS: tuple[str, ...] = ("radial_force", "axial_force", "radial_torque")
#: Unit phasor of each kind in the wheel frame, phase 0: the radial loads turn about
#: +z (x = sin(theta), y = sin(theta - pi/2)), the axial force is along z.
_PATTERNS: dict[str, CArray] = {
    "radial_force": np.array([-1j, -1.0, 0, 0, 0, 0], dtype=complex),
    "axial_force": np.array([0, 0, -1j, 0, 0, 0], dtype=complex),
    "radial_torque": np.array([0, 0, 0, -1j, -1.0, 0], dtype=complex),
}
_UNITS = {"radial_force": "N/rpm^2", "axial_force": "N/rpm^2", "radial_torque": "N m/rpm^2"}
#: The name of a set of wheels as one source (:class:`ReactionWheels`), by default.
WHEELS_NAME = "wheels"
#: Azimuths of the four wheels of the classic pyramid, deg from the bus x axis.
PYRAMID_AZIMUTHS_DEG: tuple[float, ...] = (45.0, 135.0, 225.0, 315.0)


@dataclass(frozen=True, eq=False)
class HarmonicSeries:
    """The harmonics of one disturbance of a wheel.

    Attributes
    ----------
    harmonics : (n,) ndarray
        h_i, multiples of the wheel's rotation frequency: > 0, strictly ascending.
    coefficients : (n,) ndarray
        C_i >= 0: N/rpm^2 (forces) or N m/rpm^2 (torque).
    phases_rad : (n,) ndarray
        phi_i, rad (0 when not given; the broadband spectrum does not depend on them).
    field : str
        The name used in error messages (``"<table>.radial_force"``).
    """

    harmonics: Array
    coefficients: Array
    phases_rad: Array = field(default_factory=lambda: np.zeros(0))
    field: str = "harmonics"

    def __post_init__(self) -> None:
        h = np.atleast_1d(np.asarray(self.harmonics, dtype=float))
        c = np.atleast_1d(np.asarray(self.coefficients, dtype=float))
        p = np.atleast_1d(np.asarray(self.phases_rad, dtype=float))
        key = self.field
        if h.ndim != 1 or not np.all(np.isfinite(h)) or np.any(h <= 0):
            raise InputError(f"{key}.harmonics", h.tolist(), "finite harmonic numbers > 0")
        if np.any(np.diff(h) <= 0):
            i = int(np.argmax(np.diff(h) <= 0))
            raise InputError(
                f"{key}.harmonics",
                h.tolist(),
                f"strictly ascending harmonic numbers (entry {i + 2} = {h[i + 1]:g} follows "
                f"{h[i]:g})",
            )
        if c.shape != h.shape:
            raise InputError(f"{key}.coefficients", c.tolist(), f"{h.size} values, one per h")
        if not np.all(np.isfinite(c)) or np.any(c < 0):
            raise InputError(f"{key}.coefficients", c.tolist(), "finite coefficients >= 0")
        if p.size == 0:
            p = np.zeros(h.size)
        if p.shape != h.shape or not np.all(np.isfinite(p)):
            raise InputError(f"{key}.phases_rad", p.tolist(), f"{h.size} finite phases, rad")
        for name, arr in (("harmonics", h), ("coefficients", c), ("phases_rad", p)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)


@dataclass(frozen=True, eq=False)
class WheelTable:
    """A wheel's harmonic table: radial force, axial force, radial torque.

    Attributes
    ----------
    name : str
    radial_force, axial_force : HarmonicSeries
        C_i in N/rpm^2.
    radial_torque : HarmonicSeries
        C_i in N m/rpm^2.
    source : str
        Where the numbers come from.
    """

    name: str
    radial_force: HarmonicSeries
    axial_force: HarmonicSeries
    radial_torque: HarmonicSeries
    source: str = ""

    def series(self, kind: str) -> HarmonicSeries:
        """The series of one kind (one of :data:`WHEEL_KINDS`)."""
        if kind not in WHEEL_KINDS:
            raise InputError("kind", kind, "one of " + ", ".join(WHEEL_KINDS))
        s: HarmonicSeries = getattr(self, kind)
        return s

    @classmethod
    def from_rows(
        cls,
        name: str,
        rows: Iterable[tuple[str, float, float]],
        *,
        source: str = "",
        field: str = "table",
    ) -> WheelTable:
        """From (kind, harmonic, coefficient) rows, in order within each kind.

        A kind with no row has no harmonic (an empty series).
        """
        grouped: dict[str, tuple[list[float], list[float]]] = {k: ([], []) for k in WHEEL_KINDS}
        for i, (kind, h, c) in enumerate(rows):
            if kind not in grouped:
                raise InputError(f"{field}[{i}].kind", kind, "one of " + ", ".join(WHEEL_KINDS))
            grouped[kind][0].append(h)
            grouped[kind][1].append(c)
        series = {
            k: HarmonicSeries(np.array(h), np.array(c), field=f"{field}.{k}")
            for k, (h, c) in grouped.items()
        }
        return cls(name, source=source, **series)


# Ithaco E-type wheel, the empirical model of Masterson, Miller & Grogan (2002).
# Numbers as reproduced in the NEXUS integrated model (de Weck, MIT 2001), MATLAB input
# files "caxi/crad/ctor, haxi/hrad/htor", found in the public repository
# jsstenzel/vv-opt (problems/jwst/nexus_lyapunov/), not checked against the printed
# tables of the paper (docs/disturbances.md, section 1.2, says what was checked).
# - radial force C_1 = U_s (2 pi/60)^2 with U_s = 0.716 g cm: 7.852e-8 N/rpm^2;
# - radial torque C_1 = U_d (2 pi/60)^2 with U_d = 29.536 g cm^2: 3.239e-8 N m/rpm^2
#   (U_s and U_d: the E-wheel test values quoted beside the same tables).
# - the axial entry at h = 3.88 is written ".36e-09" in that source (every other entry
#   has a leading digit): shipped as 3.6e-10, flagged as unconfirmed.
#: (kind, h_i, C_i) rows of the Ithaco E-wheel; C_i in N/rpm^2 (forces), N m/rpm^2 (torque).
_ITHACO_E_ROWS: tuple[tuple[str, float, float], ...] = (
    ("radial_force", 1.0, 7.852e-8),
    ("radial_force", 2.0, 2.984e-8),
    ("radial_force", 3.0, 7.77e-9),
    ("radial_force", 4.0, 1.036e-8),
    ("radial_force", 4.43, 1.28e-8),
    ("radial_force", 5.0, 8.49e-9),
    ("radial_force", 5.38, 9.85e-9),
    ("radial_force", 5.6, 1.849e-8),
    ("radial_force", 6.0, 6.18e-9),
    ("radial_force", 6.39, 4.02e-9),
    ("axial_force", 1.0, 2.95e-8),
    ("axial_force", 2.0, 1.416e-8),
    ("axial_force", 2.9, 7.14e-9),
    ("axial_force", 3.88, 3.6e-10),  # ".36e-09" in the source: unconfirmed
    ("axial_force", 4.29, 2.491e-8),
    ("axial_force", 4.85, 1.087e-8),
    ("axial_force", 5.4, 3.01e-8),
    ("axial_force", 5.81, 1.362e-8),
    ("axial_force", 6.16, 7.05e-9),
    ("radial_torque", 1.0, 3.239e-8),
    ("radial_torque", 2.0, 7.44e-9),
    ("radial_torque", 2.9, 3.09e-9),
    ("radial_torque", 3.88, 4.72e-9),
    ("radial_torque", 4.0, 1.21e-9),
    ("radial_torque", 4.43, 4.12e-9),
    ("radial_torque", 5.2, 9.24e-9),
    ("radial_torque", 5.4, 1.027e-8),
    ("radial_torque", 5.6, 6.3e-9),
    ("radial_torque", 5.81, 8.51e-9),
)
ITHACO_E_WHEEL = WheelTable.from_rows(
    "ithaco-e",
    _ITHACO_E_ROWS,
    source=(
        "Ithaco E-type wheel, Masterson, Miller & Grogan, J. Sound Vib. 249(3) 575-598 "
        "(2002), as reproduced in the NEXUS integrated model (de Weck 2001); "
        "see docs/disturbances.md, section 1.2"
    ),
    field="ithaco-e",
)

#: The built-in wheel tables by model name.
WHEEL_MODELS: dict[str, WheelTable] = {"ithaco-e": ITHACO_E_WHEEL}


@dataclass(frozen=True, eq=False)
class Wheel:
    """One wheel: its table, its position and its orientation in the bus frame.

    Attributes
    ----------
    name : str
    table : WheelTable
    position : (3,) ndarray
        Application point r, m in the bus frame.
    rotation : (3, 3) ndarray
        The wheel frame's axes in the bus frame (columns; the third is the spin axis).
    """

    name: str
    table: WheelTable
    position: Array
    rotation: Array

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", as_point(self.position, f"{self.name}.position"))
        object.__setattr__(self, "rotation", as_rotation(self.rotation, f"{self.name}.rotation"))

    @classmethod
    def with_spin_axis(
        cls, name: str, table: WheelTable, position: ArrayLike, spin_axis: ArrayLike
    ) -> Wheel:
        """A wheel given its spin axis (see :func:`rotation_from_axis`)."""
        rotation = rotation_from_axis(spin_axis, f"{name}.spin_axis")
        return cls(name, table, np.asarray(position, dtype=float), rotation)

    @property
    def spin_axis(self) -> Array:
        """(3,) unit vector in the bus frame."""
        return self.rotation[:, 2].copy()


def pyramid_wheels(
    table: WheelTable,
    cant_deg: float,
    radius: float,
    height: float = 0.0,
    *,
    center: ArrayLike = (0.0, 0.0, 0.0),
    names: tuple[str, ...] = ("RWA1", "RWA2", "RWA3", "RWA4"),
) -> tuple[Wheel, ...]:
    """The classic four-wheel pyramid.

    Wheel k sits at azimuth psi_k = 45, 135, 225, 315 deg from the bus x axis, at
    ``center + (radius cos psi_k, radius sin psi_k, height)``, with its spin axis
    ``(cos b cos psi_k, cos b sin psi_k, sin b)``: b = ``cant_deg`` is the elevation of
    the spin axis above the bus x-y plane (the spin plane of a wheel with b = 0 contains
    the bus z axis; b = 90 deg puts all four axes along +z).

    Parameters
    ----------
    table : WheelTable
    cant_deg : float
        b, deg, in [0, 90].
    radius : float
        Distance from the pyramid's axis, m (>= 0).
    height : float
        Height above ``center`` along bus z, m.
    center : (3,) array_like
        The point on the pyramid's axis, m.
    names : tuple of 4 str

    Returns
    -------
    tuple of 4 Wheel
    """
    if not (np.isfinite(cant_deg) and 0.0 <= cant_deg <= 90.0):
        raise InputError("pyramid.cant_deg", cant_deg, "an angle from 0 to 90 deg")
    if not (np.isfinite(radius) and radius >= 0.0):
        raise InputError("pyramid.radius", radius, "a distance >= 0, m")
    if not np.isfinite(height):
        raise InputError("pyramid.height", height, "a finite height, m")
    if len(names) != 4:
        raise InputError("pyramid.names", names, "4 names, one per wheel")
    c = as_point(center, "pyramid.center")
    b = np.radians(cant_deg)
    out = []
    for name, psi_deg in zip(names, PYRAMID_AZIMUTHS_DEG, strict=True):
        psi = np.radians(psi_deg)
        axis = np.array([np.cos(b) * np.cos(psi), np.cos(b) * np.sin(psi), np.sin(b)])
        pos = c + np.array([radius * np.cos(psi), radius * np.sin(psi), height])
        out.append(Wheel.with_spin_axis(name, table, pos, axis))
    return tuple(out)


def _speed_range(rpm_range: tuple[float, float]) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in rpm_range)
    except (TypeError, ValueError):
        raise InputError("wheel_speed.rpm", rpm_range, "[rpm_min, rpm_max]") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 <= lo < hi):
        raise InputError(
            "wheel_speed.rpm", [lo, hi], "[rpm_min, rpm_max] with 0 <= rpm_min < rpm_max, rpm"
        )
    return lo, hi


@dataclass(frozen=True, eq=False)
class ReactionWheels(WrenchAtReference):
    """A set of wheels spinning at speeds uniformly spread over a range.

    Attributes
    ----------
    wheels : tuple of Wheel
    rpm_range : (float, float)
        [Omega_min, Omega_max], rpm, 0 <= min < max.
    reference_point : (3,) ndarray
        Where the wrench is given, m in the bus frame.
    name : str
    independent_speeds : bool
        Each wheel at its own speed in the range (``[disturbance.wheel_speed]
        independent = true``): the tonal worst case then takes every wheel at its own
        worst speed (:func:`hexiso.optics.worst_speed.independent_worst`); else all the
        wheels at one common speed.

    Notes
    -----
    Tones: ``lines(speed)``, every wheel at the same speed. Broadband: each wheel's
    speed uniform over the range, wheels and harmonics mutually uncorrelated; line i of
    harmonic h and coefficient C has the one-sided PSD
    ``S(f) = (C^2 Omega^4 / 2) 60 / (h (Omega_max - Omega_min))``, Omega = 60 f/h, for
    ``f`` in [h Omega_min/60, h Omega_max/60] and 0 elsewhere (docs/disturbances.md,
    section 1.4).
    """

    wheels: tuple[Wheel, ...]
    rpm_range: tuple[float, float]
    reference_point: Array = field(default_factory=lambda: np.zeros(3))
    name: str = WHEELS_NAME
    independent_speeds: bool = False

    def __post_init__(self) -> None:
        if not self.wheels:
            raise InputError(f"{self.name}.wheels", self.wheels, "at least one wheel")
        names = [w.name for w in self.wheels]
        if len(set(names)) != len(names):
            raise InputError(f"{self.name}.wheels", names, "wheels with distinct names")
        object.__setattr__(self, "wheels", tuple(self.wheels))
        object.__setattr__(self, "rpm_range", _speed_range(self.rpm_range))
        ref = as_point(self.reference_point, f"{self.name}.reference_point")
        object.__setattr__(self, "reference_point", ref)

    @cached_property
    def _table(self) -> tuple[Array, Array, CArray, tuple[str, ...]]:
        """(h, C, unit phasor at the reference point (n, 6), labels) of every line."""
        hs, cs, ps, labels = [], [], [], []
        for w in self.wheels:
            G = wrench_map(w.rotation, w.position, self.reference_point)
            for kind in WHEEL_KINDS:
                s = w.table.series(kind)
                for h, c, phi in zip(s.harmonics, s.coefficients, s.phases_rad, strict=True):
                    hs.append(h)
                    cs.append(c)
                    ps.append(G @ (_PATTERNS[kind] * np.exp(1j * phi)))
                    labels.append(f"{w.name}:{kind}:h={h:g}")
        P = np.array(ps, dtype=complex).reshape(len(ps), 6)
        return np.array(hs), np.array(cs), P, tuple(labels)

    @property
    def wheel_columns(self) -> tuple[tuple[str, NDArray[np.intp]], ...]:
        """Each wheel's name and the indices of its lines (the order of :meth:`sweep`)."""
        # the lines of :attr:`_table` come wheel by wheel, in order
        counts = [sum(len(w.table.series(k).harmonics) for k in WHEEL_KINDS) for w in self.wheels]
        starts = np.cumsum([0, *counts])
        return tuple(
            (w.name, np.arange(starts[i], starts[i + 1])) for i, w in enumerate(self.wheels)
        )

    @property
    def band_hz(self) -> tuple[float, float]:
        """(h_min Omega_min/60, h_max Omega_max/60), Hz."""
        h = self._table[0]
        if h.size == 0:
            return (0.0, 0.0)
        lo, hi = self.rpm_range
        return (float(h.min() * lo / 60.0), float(h.max() * hi / 60.0))

    def lines(self, speed_rpm: float | None = None) -> ToneLines:
        """Every line at one wheel speed (all wheels at the same speed).

        Parameters
        ----------
        speed_rpm : float
            Omega >= 0, rpm (required).

        Returns
        -------
        ToneLines
            Frequencies h Omega/60 (Hz) and phasors at the reference point (N, N m):
            each component of a wheel-frame load has modulus C Omega^2.
        """
        if speed_rpm is None:
            raise InputError("speed_rpm", speed_rpm, "a wheel speed >= 0, rpm")
        sweep = self.sweep([speed_rpm])
        return ToneLines(sweep.frequencies_hz[0], sweep.phasors[0], sweep.labels)

    def sweep(self, speeds_rpm: ArrayLike) -> ToneSweep:
        """The lines at many speeds: (m, n) frequencies and (m, n, 6) phasors."""
        s = np.atleast_1d(np.asarray(speeds_rpm, dtype=float))
        if s.ndim != 1 or not np.all(np.isfinite(s)) or np.any(s < 0):
            raise InputError("speeds_rpm", s.tolist(), "finite wheel speeds >= 0, rpm")
        h, c, P, labels = self._table
        f = s[:, None] * h[None, :] / 60.0
        phasors = (c[None, :] * s[:, None] ** 2)[:, :, None] * P[None, :, :]
        return ToneSweep(s, f, phasors, labels)

    def csd(self, frequencies_hz: ArrayLike) -> CArray:
        """One-sided CSD of the wrench at the reference point.

        Parameters
        ----------
        frequencies_hz : (N,) array_like
            Hz, >= 0.

        Returns
        -------
        (N, 6, 6) complex ndarray
            Hermitian, positive semidefinite: N^2/Hz, N^2 m/Hz, N^2 m^2/Hz;
            ``S_jk = sum_i S_i(f) U_ij conj(U_ik)`` with U_i the line's unit phasor.
        """
        f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
        if f.ndim != 1 or not np.all(np.isfinite(f)) or np.any(f < 0):
            raise InputError("frequencies_hz", f.tolist(), "finite frequencies >= 0, Hz")
        h, c, P, _ = self._table
        lo, hi = self.rpm_range
        omega = 60.0 * f[:, None] / h[None, :]
        inside = (omega >= lo) & (omega <= hi)
        weight = np.where(inside, 0.5 * c**2 * omega**4 * 60.0 / (h * (hi - lo)), 0.0)
        outer = (P[:, :, None] * P.conj()[:, None, :]).reshape(P.shape[0], 36)
        # the weights are real: two real products instead of a complex einsum
        out: CArray = (weight @ outer.real + 1j * (weight @ outer.imag)).reshape(f.size, 6, 6)
        return 0.5 * (out + np.conj(np.swapaxes(out, 1, 2)))

    def _line_variances(self, fmin: float, fmax: float) -> Array:
        """Mean square of each line within [fmin, fmax] Hz (closed form): (n,)."""
        h, c, _, _ = self._table
        lo, hi = self.rpm_range
        a = np.clip(60.0 * fmin / h, lo, hi)
        b = np.clip(60.0 * fmax / h, lo, hi)
        out: Array = 0.5 * c**2 * (b**5 - a**5) / (5.0 * (hi - lo))
        return out

    def variance(self) -> Array:
        """Total mean square per component at the reference point, (6,).

        ``sum_i |U_ij|^2 C_i^2 <Omega^4>/2`` with
        ``<Omega^4> = (Omega_max^5 - Omega_min^5)/(5 (Omega_max - Omega_min))``: N^2, N^2 m^2.
        """
        return self.variance_in_band(0.0, np.inf)

    def variance_in_band(self, fmin: float, fmax: float) -> Array:
        """Mean square per component within [fmin, fmax] Hz (closed form), (6,)."""
        if not (fmin >= 0 and fmax >= fmin):
            raise InputError("band", [fmin, fmax], "0 <= fmin <= fmax, Hz")
        P = self._table[2]
        out: Array = self._line_variances(fmin, fmax) @ np.abs(P) ** 2
        return out
