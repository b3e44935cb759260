"""The stroke the struts need under the sources of a jitter budget.

Per strut and per isolated configuration, through the bus as the line of sight is
(:func:`hexiso.optics.budget_bus.transfer_function` with the struts' elongation
``delta = J x_P - J_B x_B`` as output, docs/theory.md, section 3):

- **tonal**: each source with lines (wheels, cryocoolers) at its worst speed, per strut:
  the sum of its lines' elongation amplitudes (the peak they reach when in phase), the
  largest over the wheel speeds, with that speed;
- **broadband**: the RMS elongation of every source (the wheels spread over their speed
  range as the budget's broadband model, the fixed lines by their RMS), root-sum-square;

beside the note's load cases (:func:`hexiso.optics.stroke.load_case_stroke`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError
from hexiso.optics.budget_bus import (
    Transfers,
    input_map,
    source_key,
    transfer_function,
    wrench_blocks,
)
from hexiso.optics.spectra import integral

if TYPE_CHECKING:
    from hexiso.disturbance.base import Source
    from hexiso.optics.budget_bus import FlexibleBus
    from hexiso.optics.jitter import JitterAnalysis
    from hexiso.response.bus import RigidBus

__all__ = [
    "StrutStroke",
    "actuator_demand",
    "budget_stroke",
    "demand_rows",
    "demand_summary",
    "stroke_rows",
    "stroke_summary",
]

Array = NDArray[np.float64]
#: A factor per frequency (Hz, (n,)) and strut on the elongation: (n, 6) complex.
Weight = Callable[[Array], NDArray[np.complex128]]


@dataclass(frozen=True, eq=False)
class StrutStroke:
    """The stroke of the six struts of one configuration under a budget's sources.

    Attributes
    ----------
    rms_m : (6,) ndarray
        Broadband RMS elongation per strut, every source (root-sum-square), m.
    tonal_m : dict of str to (6,) ndarray
        Per source with lines: its lines' summed amplitude per strut at its worst speed, m.
    tonal_speed_rpm : dict of str to (6,) ndarray
        Per swept source (wheels): that worst speed per strut, rpm.
    load_cases_m : dict of str to float
        The note's load cases (:func:`hexiso.optics.stroke.load_case_stroke`), m, beside.
    """

    rms_m: Array
    tonal_m: dict[str, Array] = field(default_factory=dict)
    tonal_speed_rpm: dict[str, Array] = field(default_factory=dict)
    load_cases_m: dict[str, float] = field(default_factory=dict)

    @property
    def worst_tonal_m(self) -> Array:
        """(6,) m: the tonal sources each at its worst speed, their amplitudes added."""
        return np.sum(list(self.tonal_m.values()), axis=0) if self.tonal_m else np.zeros(6)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready, m and rpm: ``rms_m``, ``worst_tonal_m`` (per strut), ``tonal``
        (per source: ``amplitude_m``, and ``worst_speed_rpm`` for wheels), the largest of
        each over the struts, and ``load_cases_m``."""
        tonal: dict[str, Any] = {}
        for name, a in self.tonal_m.items():
            tonal[name] = {"amplitude_m": a.tolist()}
            if name in self.tonal_speed_rpm:
                tonal[name]["worst_speed_rpm"] = self.tonal_speed_rpm[name].tolist()
        return {
            "rms_m": self.rms_m.tolist(),
            "max_rms_m": float(np.max(self.rms_m)),
            "worst_tonal_m": self.worst_tonal_m.tolist(),
            "max_worst_tonal_m": float(np.max(self.worst_tonal_m)),
            "tonal": tonal,
            "load_cases_m": dict(self.load_cases_m),
        }


def source_lines(
    source: Any, key: str, band: tuple[float, float], speed_points: int
) -> tuple[Array | None, Array, NDArray[Any], NDArray[np.bool_], Array, NDArray[np.intp]]:
    """A tonal source's lines over its speeds: the speeds (rpm; None for fixed lines),
    the lines' frequencies (speeds, lines) in Hz, their phasors (speeds, lines, 6) as
    loads at O_B (or at its bus point, ``key`` its name), which lie in ``band``, and the
    distinct frequencies among those with the index of each."""
    if getattr(source, "rpm_range", None) is not None:
        lo, hi = source.rpm_range
        sw = source.sweep(np.linspace(lo, hi, speed_points))
        speeds, freq, U = sw.speeds_rpm, sw.frequencies_hz, sw.phasors
    else:
        lines = source.lines(None)
        speeds, freq, U = None, lines.frequencies_hz[None], lines.phasors[None]
    if key != source.name:
        U = U @ input_map(source).T
    inside = (freq >= band[0]) & (freq <= band[1]) & (freq > 0)
    fu, inverse = np.unique(freq[inside], return_inverse=True)
    return speeds, freq, U, inside, fu, inverse


def _tonal_stroke(
    source: Any,
    transfers: Transfers,
    key: str,
    band: tuple[float, float],
    speed_points: int,
    weights: Mapping[str, Weight | None],
) -> dict[str, tuple[Array, Array, Array | None]]:
    """Per weight (None: the elongation, m; else a factor (n, 6) per strut on it, in its
    unit) and strut: the summed line amplitude at the worst speed, that speed (rpm, or
    None for fixed lines) and the lines' RMS at each strut's worst speed. The transfers
    are computed once for every weight."""
    speeds, freq, U, inside, fu, inverse = source_lines(source, key, band, speed_points)
    Hs = next(iter(transfers(fu).values()))[key] if fu.size else None  # (n_unique, 6, 6)
    out = {}
    for name, weight in weights.items():
        amp = np.zeros((*freq.shape, 6))
        if Hs is not None:
            Hw = Hs if weight is None else Hs * weight(fu)[:, :, None]
            amp[inside] = np.abs(np.einsum("kij,kj->ki", Hw[inverse], U[inside]))
        peak = amp.sum(axis=1)  # (speeds, 6): the lines in phase
        rms = np.sqrt(0.5 * np.sum(amp**2, axis=1))
        worst = np.argmax(peak, axis=0)
        cols = np.arange(6)
        at = None if speeds is None else np.asarray(speeds, float)[worst]
        out[name] = (peak[worst, cols], rms[worst, cols], at)
    return out


def budget_stroke(
    analysis: JitterAnalysis,
    sources: Sequence[Source],
    bus: RigidBus | FlexibleBus | None,
    frequencies_hz: ArrayLike,
    *,
    speed_points: int = 121,
    demand: str | None = None,
) -> dict[str, StrutStroke]:
    """The struts' stroke under a budget's sources, per isolated configuration (or, with
    ``demand``, what the parts of its active struts do).

    Parameters
    ----------
    analysis : JitterAnalysis
        The coupled models (the hard-mounted one has no struts and is left out, as the
        ``fsm`` one: its struts are the first isolator's).
    sources : sequence of Source
        The budget's sources (as :func:`hexiso.optics.budget.jitter_budget`).
    bus : RigidBus or FlexibleBus, optional
        The bus the wrenches act on.
    frequencies_hz : (N,) array_like
        The budget's grid for the broadband RMS, Hz (> 0).
    speed_points : int
        Wheel speeds of the tonal sweep (``[budget] speed_points``).
    demand : str, optional
        A key of :data:`hexiso.core.active.DEMANDS` (``actuator_stroke``, m;
        ``actuator_force``, ``sensor_force``, N): the elongation through
        :meth:`hexiso.core.active.ActiveStrut.demand`, for the configurations with
        active struts only (the others left out); the values are then in that unit.

    Returns
    -------
    dict of str to StrutStroke
    """
    key = "elongation" if demand is None else demand
    every = _strokes(analysis, sources, bus, frequencies_hz, speed_points, (demand,))
    return {c: d[key] for c, d in every.items()}


def _strokes(
    analysis: JitterAnalysis,
    sources: Sequence[Source],
    bus: RigidBus | FlexibleBus | None,
    frequencies_hz: ArrayLike,
    speed_points: int,
    demands: Sequence[str | None],
) -> dict[str, dict[str, StrutStroke]]:
    """``{configuration: {demand (or "elongation"): StrutStroke}}`` of
    :func:`budget_stroke` for each of ``demands``, the transfers of each configuration
    computed once; a configuration without the struts a demand needs is left out of it."""
    f = np.asarray(frequencies_hz, float)
    if not np.all(f > 0):
        raise InputError("frequencies_hz", float(f.min()), "frequencies > 0 Hz")
    band = (float(f[0]), float(f[-1]))
    blocks = wrench_blocks(bus, sources)
    isolated = [c for c, m in analysis.models.items() if m.mount == "isolated"]
    out: dict[str, dict[str, StrutStroke]] = {}
    for name in isolated:
        weights = {
            "elongation" if d is None else d: _weight(analysis.models[name].struts, d)
            for d in demands
        }
        weights = {k: w for k, w in weights.items() if k == "elongation" or w is not None}
        if not weights:
            continue
        tf = transfer_function(analysis, bus, blocks, [name], output="elongation")
        H = tf(f)[name]
        factors = {k: None if w is None else w(f)[:, :, None] for k, w in weights.items()}
        var = {k: np.zeros(6) for k in weights}
        tonal: dict[str, dict[str, Array]] = {k: {} for k in weights}
        speeds: dict[str, dict[str, Array]] = {k: {} for k in weights}
        for src in sources:
            key = source_key(src, blocks)
            fixed = hasattr(src, "lines") and getattr(src, "rpm_range", None) is None
            if hasattr(src, "lines"):
                each = _tonal_stroke(src, tf, key, band, speed_points, weights)
                for k, (peak, rms, at) in each.items():
                    tonal[k][src.name] = peak
                    if at is not None:
                        speeds[k][src.name] = at
                    if fixed:  # lines at fixed frequencies: their RMS is the lines'
                        var[k] += rms**2
                if fixed:
                    continue
            for k, w in factors.items():
                Hk = H[key] if w is None else H[key] * w
                var[k] += broadband_variance(Hk, src, f, key)
        out[name] = {
            k: StrutStroke(
                np.sqrt(var[k]),
                tonal[k],
                speeds[k],
                analysis.strut_stroke_m(name, f, demand=None if k == "elongation" else k),
            )
            for k in weights
        }
    return out


def _weight(struts: Any, demand: str | None) -> Weight | None:
    """The factor on the elongation of ``demand`` for active ``struts`` (None without a
    demand, or for passive struts)."""
    from hexiso.core.active import ActiveStrut

    if demand is None or not isinstance(struts, ActiveStrut):
        return None
    return lambda f: struts.demand(2j * np.pi * np.asarray(f, float))[demand]


def output_psd(Hs: Any, source: Source, f: Array, key: str) -> Array:
    """(N, p): each output's PSD under a source's CSD at ``f`` (``Hs`` (N, p, 6) per load
    at O_B or at the source's bus point), clipped at 0."""
    Su = np.asarray(source.csd(f))
    G = np.eye(6) if key == source.name else input_map(source)
    Su = G @ Su @ G.conj().T
    return np.clip(np.real(np.einsum("kij,kjl,kil->ki", Hs, Su, Hs.conj())), 0.0, None)


def broadband_variance(Hs: Any, source: Source, f: Array, key: str) -> Array:
    """(p,): each output's variance under a source's CSD over ``f`` (:func:`output_psd`
    integrated; the struts' elongation: m^2)."""
    S = output_psd(Hs, source, f, key)
    return np.array([integral(f, S[:, i]) for i in range(S.shape[1])])


def stroke_summary(strokes: Mapping[str, StrutStroke]) -> dict[str, dict[str, Any]]:
    """``{configuration: StrutStroke.as_dict()}``."""
    return {k: v.as_dict() for k, v in strokes.items()}


def stroke_rows(
    strokes: Mapping[str, StrutStroke], names: Mapping[str, str]
) -> list[tuple[str, ...]]:
    """The rows of a stroke table, um: per configuration (``names``: its label) and strut,
    the tonal worst and the broadband RMS; on its first row the largest of the note's
    load cases (with its name)."""
    rows: list[tuple[str, ...]] = []
    for c, s in strokes.items():
        case, worst = max(s.load_cases_m.items(), key=lambda kv: kv[1], default=("", 0.0))
        for i in range(6):
            rows.append(
                (
                    names.get(c, c) if i == 0 else "",
                    f"{i + 1}",
                    f"{1e6 * s.worst_tonal_m[i]:.4g}",
                    f"{1e6 * s.rms_m[i]:.4g}",
                    f"{1e6 * worst:.4g} ({case})" if i == 0 and case else "",
                )
            )
    return rows


def actuator_demand(
    analysis: JitterAnalysis,
    sources: Sequence[Source],
    bus: RigidBus | FlexibleBus | None,
    frequencies_hz: ArrayLike,
    *,
    speed_points: int = 121,
) -> dict[str, dict[str, StrutStroke]]:
    """What the parts of the active struts must do under a budget's sources and the
    note's load cases, per configuration with active struts.

    Parameters
    ----------
    analysis, sources, bus, frequencies_hz, speed_points
        As :func:`budget_stroke`.

    Returns
    -------
    dict of str to dict of str to StrutStroke
        ``{configuration: {quantity: StrutStroke}}``, the quantities of
        :data:`hexiso.core.active.DEMANDS` (``actuator_stroke`` in m, ``actuator_force``
        and ``sensor_force`` in N; the :class:`StrutStroke` fields then in that unit);
        empty without active struts.
    """
    from hexiso.core.active import DEMANDS

    return _strokes(analysis, sources, bus, frequencies_hz, speed_points, tuple(DEMANDS))


def demand_summary(demand: Mapping[str, Mapping[str, StrutStroke]]) -> dict[str, Any]:
    """JSON-ready: per configuration and quantity, its ``unit`` with
    :meth:`StrutStroke.as_dict` (whose ``_m`` keys are then in that unit: read ``unit``)."""
    from hexiso.core.active import DEMANDS

    return {
        c: {q: {"unit": DEMANDS[q], **v.as_dict()} for q, v in d.items()} for c, d in demand.items()
    }


def demand_rows(
    demand: Mapping[str, Mapping[str, StrutStroke]], names: Mapping[str, str]
) -> list[tuple[str, ...]]:
    """The rows of the active struts' table: per configuration (``names``: its label) and
    quantity, the largest over the struts of the tonal worst, of the broadband RMS and
    of the note's load cases (with its name), in um or N."""
    from hexiso.core.active import DEMANDS

    words = {"actuator_stroke": "actuator stroke u", "actuator_force": "actuator force k_a u",
             "sensor_force": "sensed force F_a"}  # fmt: skip
    rows: list[tuple[str, ...]] = []
    for c, d in demand.items():
        for i, (q, s) in enumerate(d.items()):
            scale, unit = (1e6, "um") if DEMANDS[q] == "m" else (1.0, "N")
            case, worst = max(s.load_cases_m.items(), key=lambda kv: kv[1], default=("", 0.0))
            rows.append(
                (
                    names.get(c, c) if i == 0 else "",
                    f"{words[q]} ({unit})",
                    f"{scale * float(np.max(s.worst_tonal_m)):.4g}",
                    f"{scale * float(np.max(s.rms_m)):.4g}",
                    f"{scale * worst:.4g} ({case})" if case else "",
                )
            )
    return rows
