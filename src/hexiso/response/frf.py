"""Frequency responses with labelled inputs and outputs, their summaries, the peak finder.

A :class:`FrequencyResponse` is a matrix H(f) with named inputs and outputs (like
python-control's ``FrequencyResponseData``); every solve of the package returns one
(:func:`hexiso.response.solve.transmissibility`). The summaries report the resonance
peak, the isolation frequency and the attenuation of each curve (docs/theory.md,
sections 2-3).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.modal import DOF_NAMES
from hexiso.errors import InputError
from hexiso.response.grid import as_frequencies, finite_number

__all__ = [
    "DEFAULT_ATTENUATION_HZ",
    "AxisSummary",
    "FrequencyResponse",
    "ResponseKind",
    "ResponseSummary",
    "local_peaks",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

ResponseKind = Literal["base-motion", "payload-force"]

#: Default frequencies of the attenuation summary, Hz.
DEFAULT_ATTENUATION_HZ = (10.0, 100.0)


def local_peaks(frequencies_hz: ArrayLike, values: ArrayLike, count: int = 3) -> list[int]:
    """Indices of the ``count`` highest local maxima of a sampled curve, in grid order.

    Parameters
    ----------
    frequencies_hz : (N,) array_like
        The grid, Hz (only its length is used).
    values : (N,) array_like
        The curve.
    count : int
        How many peaks at most.

    Returns
    -------
    list of int
        Interior points higher than the left neighbour and not lower than the right one.
    """
    y = np.asarray(values, dtype=float)
    if y.size < 3 or y.size != np.size(frequencies_hz):
        return []
    idx = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
    idx = idx[np.argsort(-y[idx])][:count]
    return [int(i) for i in sorted(idx)]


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
    evaluator: Evaluator | None = field(default=None, repr=False, compare=False)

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
        f = as_frequencies(frequencies_hz)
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
        att = tuple(
            finite_number("attenuation_hz", a, "a frequency > 0, Hz") for a in attenuation_hz
        )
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
        g = curve(self.values)  # (N, c)

        def evaluate(freqs: Array) -> Array:
            return curve(self.at(freqs))

        pf, pm = self._peaks(g, evaluate)
        iso = self._isolation(g, curve, evaluate)
        att_vals = evaluate(np.asarray(att, dtype=float)) if att else np.zeros((0, g.shape[1]))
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
            for j in range(g.shape[1])
        ]

    def _peaks(self, g: Array, evaluate: Callable[[Array], Array]) -> tuple[Array, Array]:
        """Grid maximum of each curve, refined by local re-evaluation (damped systems)."""
        f = self.frequencies_hz
        k = np.argmax(g, axis=0)
        pf = f[k].astype(float)
        pm = g[k, np.arange(g.shape[1])].astype(float)
        if self.evaluator is None or self.undamped or len(f) < 3:
            return pf, pm
        for j in range(g.shape[1]):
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
        return pf, pm

    def _isolation(
        self,
        g: Array,
        curve: Callable[[CArray], Array],
        evaluate: Callable[[Array], Array],
    ) -> list[float | None]:
        """The frequency after the last grid point with |H| >= 1, refined, per curve."""
        f = self.frequencies_hz
        iso: list[float | None] = []
        brackets: list[tuple[int, float, float]] = []
        for j in range(g.shape[1]):
            above = np.nonzero(g[:, j] >= 1.0)[0]
            if above.size == 0:
                iso.append(float(f[0]))
            elif above[-1] == len(f) - 1:
                iso.append(None)
            else:
                i = int(above[-1])
                iso.append(None)
                brackets.append((j, float(f[i]), float(f[i + 1])))
        if not brackets:
            return iso
        js = [b[0] for b in brackets]
        if self.evaluator is not None:
            lo = np.log([b[1] for b in brackets])
            hi = np.log([b[2] for b in brackets])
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
        return iso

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
