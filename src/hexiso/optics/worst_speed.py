"""The worst wheel speed of a tonal sweep, found exactly (docs/jitter.md, "The worst wheel speed").

A swept source (reaction wheels) puts its harmonic lines at ``f = h Omega / 60`` (Omega in
rpm). Sampling the speeds reports only the worst of the samples: a line that meets a
lightly damped coupled mode between two samples is missed. The search here takes as
candidates

- every **crossing** of a harmonic line with a coupled mode of the configuration inside
  the speed range, ``Omega = 60 f_mode / h`` for each harmonic h of the source and each
  mode ``f_mode`` inside the analysis band;
- the **range ends**, and each **local maximum of the sampled sweep** between its two
  neighbours;

brackets each one (a crossing: the two points either side of the largest response of
its harmonic on a geometric ladder of relative offsets, :data:`LADDER`, 1e-6 to 5 % of
the crossing speed: for a mode of damping ratio zeta the bracket lies within the peak's
half-power band, ``+-zeta``, where the response is one-peaked) and maximises the source's
RMS line of sight in the bracket with a bounded one-dimensional search
(``scipy.optimize.minimize_scalar``, method ``"bounded"``, speed tolerance
:data:`SPEED_RTOL` of the speed). Screening keeps the work small: the candidates whose RMS
at the bracket's best point is at least :data:`SCREEN` of the best candidate's are
scanned at :data:`PRESCAN` points across their bracket (all in one evaluation), each
bracket narrowed to the scan's best point and its neighbours, and those whose scan reaches
:data:`REFINE` of the best refined value so far are refined (a peak single within its
bracket rises little above its scan's best point).

Every wheel of one source spins at one common speed, unless the source says its wheels
spin at independent speeds (:func:`independent_worst`: each at its own worst speed, their
variances added).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "CROSS_SCREEN",
    "LADDER",
    "MODE_MATCH",
    "PRESCAN",
    "REFINE",
    "SCREEN",
    "SPEED_RTOL",
    "ZOOM",
    "LineLOS",
    "ToneSweepResult",
    "WorstSpeed",
    "crossing_speeds",
    "exact_worst",
    "independent_worst",
    "nearest_mode",
]

Array = NDArray[np.float64]

#: A line within this relative distance of a coupled mode is said to excite it.
MODE_MATCH = 0.05
#: Relative offsets from a crossing speed of the scan that brackets its peak: 0 and
#: +-1e-6 to +-5 %, geometric (24 a side: neighbours 1.6 times apart).
LADDER: Array = np.r_[-np.geomspace(1e-6, 0.05, 24)[::-1], 0.0, np.geomspace(1e-6, 0.05, 24)]
#: The bounded search's speed tolerance, relative to the bracket's upper speed (``xatol``
#: = SPEED_RTOL Omega): at a peak of damping ratio zeta the RMS is then within
#: ``(SPEED_RTOL / zeta)^2`` of its maximum (4e-10 at zeta = 0.005).
SPEED_RTOL = 1e-7
#: A candidate is scanned (:data:`PRESCAN` points across its bracket) when its RMS at
#: the bracket's best point is at least this share of the best candidate's.
SCREEN = 0.5
#: Points of that scan; the bracket is then narrowed to its best point and neighbours.
PRESCAN = 9
#: A scanned candidate is refined by the bounded search when its scan's best RMS is at
#: least this share of the best refined RMS so far.
REFINE = 0.9

#: A crossing is bracketed (:data:`LADDER`) when the RMS at its speed is at least this
#: share of the largest RMS at any crossing speed or sampled speed.
CROSS_SCREEN = 0.25
#: Points across each bracket of the refinement; each pass narrows every bracket to its
#: best point and that point's neighbours, (ZOOM - 1) / 2 times narrower.
ZOOM = 17

#: ``(speeds (m,) rpm, columns (k,) int or None) -> (frequencies (m, k) Hz, line RMS LOS
#: (m, k) arcsec)``: the lines ``columns`` (all with None) of a source at each speed.
LineLOS = Callable[[Array, "NDArray[np.intp] | None"], tuple[Array, Array]]


@dataclass(frozen=True, eq=False)
class WorstSpeed:
    """The worst speed of a swept source found by :func:`exact_worst`.

    Attributes
    ----------
    speed_rpm : float
        The speed of the largest RMS line of sight, rpm.
    rms_arcsec : float
        The RMS LOS of all lines there, arcsec.
    frequencies_hz : (n,) ndarray
        Each line's frequency there, Hz.
    line_rms_arcsec : (n,) ndarray
        Each line's RMS LOS there, arcsec.
    crossings : (k, 3) ndarray
        The crossings inside the speed range and the band: ``[speed rpm, mode Hz, h]``.
    refined : int
        How many candidates were refined.
    wheel_speeds_rpm : dict of str to float or None
        With the wheels at independent speeds (:func:`independent_worst`): each wheel's
        own worst speed, rpm (``speed_rpm`` is then the strongest wheel's, and each
        line's frequency is at its wheel's speed); None with one common speed.
    """

    speed_rpm: float
    rms_arcsec: float
    frequencies_hz: Array
    line_rms_arcsec: Array
    crossings: Array
    refined: int
    wheel_speeds_rpm: dict[str, float] | None = None


@dataclass(frozen=True, eq=False)
class ToneSweepResult:
    """The lines of one tonal source over its speeds, in one configuration.

    Attributes
    ----------
    speeds_rpm : (m,) ndarray
        The sampled speeds, rpm (one entry, nan, for a fixed drive).
    frequencies_hz : (m, n) ndarray
        Each line at each speed, Hz.
    line_rms_arcsec : (m, n) ndarray
        The RMS LOS of each line, arcsec (0 outside the analysis band).
    rms_arcsec : (m,) ndarray
        RMS LOS of all lines at each speed, arcsec.
    labels : tuple of str
        The lines.
    worst : int
        Index of the worst sampled speed.
    mode_hz : float
        The coupled mode nearest the worst speed's strongest line (nan when none is within
        :data:`MODE_MATCH`).
    exact : WorstSpeed or None
        The worst speed over the whole range (:func:`exact_worst`) of a swept source;
        the worst case is the sampled one without it.
    """

    speeds_rpm: Array
    frequencies_hz: Array
    line_rms_arcsec: Array
    rms_arcsec: Array
    labels: tuple[str, ...]
    worst: int
    mode_hz: float
    exact: WorstSpeed | None = None

    @property
    def swept(self) -> bool:
        """Whether the source was swept over speeds (wheels; a cryocooler has one)."""
        return bool(self.speeds_rpm.size >= 2)

    @property
    def worst_speed_rpm(self) -> float:
        """The speed of the largest RMS LOS, rpm."""
        if self.exact is not None:
            return self.exact.speed_rpm
        return float(self.speeds_rpm[self.worst])

    @property
    def worst_los_arcsec(self) -> float:
        """The RMS LOS at the worst speed, arcsec."""
        if self.exact is not None:
            return self.exact.rms_arcsec
        return self.sampled_worst_los_arcsec

    @property
    def sampled_worst_los_arcsec(self) -> float:
        """The largest RMS LOS of the sampled speeds, arcsec."""
        return float(self.rms_arcsec[self.worst])

    @property
    def worst_line(self) -> tuple[str, float]:
        """The strongest line at the worst speed: (label, frequency Hz)."""
        if self.exact is not None:
            f, v = self.exact.frequencies_hz, self.exact.line_rms_arcsec
        else:
            f, v = self.frequencies_hz[self.worst], self.line_rms_arcsec[self.worst]
        j = int(np.argmax(v))
        return self.labels[j], float(f[j])

    def as_dict(self, *, curves: bool = False) -> dict[str, Any]:
        """JSON-ready (``curves``: the RMS against speed too). ``worst_speed_rpm`` only
        for a swept source (wheels), ``mode_hz`` only when a coupled mode is within
        :data:`MODE_MATCH` of the worst line."""
        label, fl = self.worst_line
        out: dict[str, Any] = {}
        if self.swept:
            out["worst_speed_rpm"] = self.worst_speed_rpm
        if self.exact is not None and self.exact.wheel_speeds_rpm is not None:
            out["worst_speeds_rpm"] = dict(self.exact.wheel_speeds_rpm)
        out |= {
            "worst_los_arcsec": self.worst_los_arcsec,
            "worst_line": label,
            "worst_line_hz": fl,
        }
        if np.isfinite(self.mode_hz):
            out["mode_hz"] = self.mode_hz
        if curves:
            out["speeds_rpm"] = self.speeds_rpm.tolist()
            out["rms_arcsec"] = self.rms_arcsec.tolist()
        return out


def nearest_mode(modes_hz: Array, line_hz: float) -> float:
    """The coupled mode nearest ``line_hz`` within :data:`MODE_MATCH` of it, Hz (nan
    when none is)."""
    modes = np.asarray(modes_hz, float)
    if not modes.size or not line_hz > 0:
        return float("nan")
    near = modes[np.abs(modes / line_hz - 1) <= MODE_MATCH]
    return float(near[np.argmin(np.abs(near - line_hz))]) if near.size else float("nan")


def crossing_speeds(
    harmonics: Array, rpm_range: tuple[float, float], modes_hz: Array, band: tuple[float, float]
) -> Array:
    """Where a harmonic line meets a coupled mode inside the speed range.

    Parameters
    ----------
    harmonics : (n,) ndarray
        h of each line (repeats allowed).
    rpm_range : (float, float)
        rpm.
    modes_hz : (p,) ndarray
        The coupled modes, Hz; those outside ``band`` (Hz) are left out.

    Returns
    -------
    (k, 3) ndarray
        ``[Omega = 60 f_mode / h (rpm), f_mode (Hz), h]``, sorted by speed.
    """
    h = np.unique(np.asarray(harmonics, float))
    h = h[h > 0]
    m = np.asarray(modes_hz, float)
    m = m[(m >= band[0]) & (m <= band[1])]
    speed = 60.0 * m[None, :] / h[:, None]
    hh = np.broadcast_to(h[:, None], speed.shape)
    mm = np.broadcast_to(m[None, :], speed.shape)
    inside = (speed >= rpm_range[0]) & (speed <= rpm_range[1])
    out = np.column_stack([speed[inside], mm[inside], hh[inside]])
    return out[np.argsort(out[:, 0], kind="stable")] if out.size else np.zeros((0, 3))


def _rms(line_los: LineLOS, speeds: Array, columns: NDArray[np.intp] | None = None) -> Array:
    """The RMS LOS of the lines ``columns`` at each speed, (m,) arcsec."""
    _, line = line_los(np.asarray(speeds, float), columns)
    return np.asarray(np.sqrt(np.sum(line**2, axis=1)))


def _crossing_brackets(
    line_los: LineLOS, harmonics: Array, crossings: Array, rpm_range: tuple[float, float]
) -> list[tuple[float, float, float]]:
    """(low, high, best) speeds, rpm, around each crossing: the ladder's largest response
    of the crossing harmonic's lines and its two neighbours."""
    out: list[tuple[float, float, float]] = []
    lo, hi = rpm_range
    for h in np.unique(crossings[:, 2]):
        rows = crossings[crossings[:, 2] == h]
        cols = np.flatnonzero(np.abs(harmonics - h) <= 1e-12 * h)
        ladder = np.clip(rows[:, :1] * (1.0 + LADDER[None, :]), lo, hi)  # (k, L)
        v = _rms(line_los, ladder.ravel(), cols).reshape(ladder.shape)
        for s, vals in zip(ladder, v, strict=True):
            j = int(np.argmax(vals))
            a, b = s[max(j - 1, 0)], s[min(j + 1, s.size - 1)]
            out.append((float(a), float(b), float(s[j])))
    return out


def _sampled_brackets(speeds: Array, rms: Array) -> list[tuple[float, float, float]]:
    """(low, high, best) speeds, rpm: each local maximum of the sampled sweep between its
    neighbours, and each range end with its neighbour."""
    m = speeds.size
    out = [(float(speeds[0]), float(speeds[1]), float(speeds[0]))]
    out.append((float(speeds[-2]), float(speeds[-1]), float(speeds[-1])))
    for i in range(m):
        left = rms[i - 1] if i > 0 else -np.inf
        right = rms[i + 1] if i < m - 1 else -np.inf
        if rms[i] >= left and rms[i] >= right:
            a, b = speeds[max(i - 1, 0)], speeds[min(i + 1, m - 1)]
            out.append((float(a), float(b), float(speeds[i])))
    return out


def _narrowed(
    line_los: LineLOS, cands: list[tuple[float, float, float]]
) -> list[tuple[float, float, float, float]]:
    """Each bracket (low, high, best speed, rpm) scanned at PRESCAN points and narrowed to
    its best point and that point's neighbours: (low, high, best speed, its RMS LOS)."""
    t = np.linspace(0.0, 1.0, PRESCAN)
    pts = np.array([a + (b - a) * t for a, b, _ in cands])  # (k, PRESCAN)
    pts = np.column_stack([pts, [s for *_, s in cands]])  # and the candidate's best point
    v = _rms(line_los, pts.ravel()).reshape(pts.shape)
    out = []
    for (a, b, _), row, vals in zip(cands, pts, v, strict=True):
        j = int(np.argmax(vals))
        if j == PRESCAN:  # the candidate's own point: keep its bracket
            out.append((a, b, float(row[j]), float(vals[j])))
            continue
        lo, hi = row[max(j - 1, 0)], row[min(j + 1, PRESCAN - 1)]
        out.append((float(lo), float(hi), float(row[j]), float(vals[j])))
    return out


def _zoomed(
    line_los: LineLOS, brackets: list[tuple[float, float, float, float]]
) -> tuple[float, float]:
    """The best speed (rpm) and RMS (arcsec) of the brackets (low, high, best, its RMS),
    each narrowed by passes of :data:`ZOOM` points (all brackets in one evaluation) to
    :data:`SPEED_RTOL` of its speed: a peak single within its bracket stays inside."""
    lo = np.array([b[0] for b in brackets])
    hi = np.array([b[1] for b in brackets])
    best = np.array([b[2] for b in brackets])
    value = np.array([b[3] for b in brackets])
    t = np.linspace(0.0, 1.0, max(ZOOM, 5))  # >= 5 points: each pass narrows
    while True:
        open_ = (hi - lo) > SPEED_RTOL * hi
        if not np.any(open_):
            break
        pts = lo[open_, None] + (hi - lo)[open_, None] * t[None, :]
        v = _rms(line_los, pts.ravel()).reshape(pts.shape)
        j = np.argmax(v, axis=1)
        rows = np.arange(pts.shape[0])
        better = v[rows, j] > value[open_]
        idx = np.flatnonzero(open_)
        best[idx[better]] = pts[rows, j][better]
        value[idx[better]] = v[rows, j][better]
        lo[idx] = pts[rows, np.maximum(j - 1, 0)]
        hi[idx] = pts[rows, np.minimum(j + 1, ZOOM - 1)]
    k = int(np.argmax(value))
    return float(best[k]), float(value[k])


def exact_worst(
    line_los: LineLOS,
    harmonics: Array,
    rpm_range: tuple[float, float],
    modes_hz: Array,
    band: tuple[float, float],
    speeds_rpm: Array,
    rms_arcsec: Array,
) -> WorstSpeed:
    """The worst speed of a swept source over its whole range (module docstring).

    Parameters
    ----------
    line_los : LineLOS
        The source's lines' RMS LOS at given speeds, in one configuration.
    harmonics : (n,) ndarray
        h of each line (its frequency is ``h Omega / 60``).
    rpm_range : (float, float)
        The speed range, rpm.
    modes_hz : (p,) ndarray
        The configuration's coupled modes, Hz.
    band : (float, float)
        The analysis band, Hz.
    speeds_rpm, rms_arcsec : (m,) ndarray
        The sampled sweep (m >= 2): its speeds (rpm, from one end of the range to the
        other) and RMS LOS (arcsec).

    Returns
    -------
    WorstSpeed
    """
    h = np.asarray(harmonics, float)
    cross = crossing_speeds(h, rpm_range, modes_hz, band)
    sampled = np.asarray(rms_arcsec, float)
    ladders = cross
    if cross.size:  # the crossings whose RMS at the crossing speed is within reach
        at = _rms(line_los, cross[:, 0])
        top = max(float(at.max()), float(sampled.max(initial=0.0)))
        ladders = cross[(at >= CROSS_SCREEN * top) & (at > 0)]
    cands = _crossing_brackets(line_los, h, ladders, rpm_range) if ladders.size else []
    cands += _sampled_brackets(np.asarray(speeds_rpm, float), sampled)
    guess = _rms(line_los, np.array([c[2] for c in cands]))
    # the candidates within SCREEN of the best: each bracket scanned (PRESCAN points, all
    # of them in one evaluation) and narrowed to the scan's best point and its neighbours
    keep = np.flatnonzero((guess >= SCREEN * guess.max()) & (guess > 0))
    if not keep.size:  # no line inside the band at any candidate
        keep = np.array([int(np.argmax(guess))])
    brackets = _narrowed(line_los, [cands[int(i)] for i in keep])
    top_scan = max(v for *_, v in brackets)
    chosen = [b for b in brackets if b[3] >= REFINE * top_scan]
    best_s, _ = _zoomed(line_los, chosen)
    refined = len(chosen)
    f, line = line_los(np.array([best_s]), None)
    return WorstSpeed(best_s, float(np.sqrt(np.sum(line[0] ** 2))), f[0], line[0], cross, refined)


def independent_worst(
    line_los: LineLOS,
    harmonics: Array,
    wheel_columns: tuple[tuple[str, NDArray[np.intp]], ...],
    rpm_range: tuple[float, float],
    modes_hz: Array,
    band: tuple[float, float],
    speeds_rpm: Array,
    line_rms_arcsec: Array,
) -> WorstSpeed:
    """The worst case of wheels at independent speeds: each wheel at its own worst speed.

    Wheels at different speeds put their lines at different frequencies, whose
    variances add over time (no two lines of different wheels hold a phase), so the
    total RMS of any set of speeds is ``sqrt(sum_w RMS_w(Omega_w)^2)`` and its largest
    value is each wheel's own worst case (:func:`exact_worst` on its lines alone),
    root-sum-square.

    Parameters
    ----------
    line_los, harmonics, rpm_range, modes_hz, band, speeds_rpm
        As for :func:`exact_worst`.
    wheel_columns : tuple of (str, (k,) int ndarray)
        Each wheel's name and its lines' indices.
    line_rms_arcsec : (m, n) ndarray
        The sampled sweep's RMS of each line at each speed, arcsec.

    Returns
    -------
    WorstSpeed
        ``speed_rpm`` the strongest wheel's, ``wheel_speeds_rpm`` each wheel's,
        ``frequencies_hz`` and ``line_rms_arcsec`` each line at its wheel's speed.
    """
    h = np.asarray(harmonics, float)
    n = h.size
    freq, line = np.zeros(n), np.zeros(n)
    speeds: dict[str, float] = {}
    rms: dict[str, float] = {}
    crossings, refined = [], 0
    for name, cols in wheel_columns:

        def own(s: Array, c: NDArray[np.intp] | None, cols: NDArray[np.intp] = cols) -> Any:
            return line_los(s, cols if c is None else cols[c])

        sampled = np.sqrt(np.sum(np.asarray(line_rms_arcsec)[:, cols] ** 2, axis=1))
        w = exact_worst(own, h[cols], rpm_range, modes_hz, band, speeds_rpm, sampled)
        freq[cols], line[cols] = w.frequencies_hz, w.line_rms_arcsec
        speeds[name], rms[name] = w.speed_rpm, w.rms_arcsec
        crossings.append(w.crossings)
        refined += w.refined
    top = max(rms, key=lambda k: rms[k])
    cross = np.unique(np.concatenate(crossings), axis=0) if crossings else np.zeros((0, 3))
    total = float(np.sqrt(sum(v**2 for v in rms.values())))
    return WorstSpeed(speeds[top], total, freq, line, cross, refined, speeds)
