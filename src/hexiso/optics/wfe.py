"""The mirrors' deformation in the pupil and its dynamic budget (docs/wavefront.md).

:func:`mirror_wavefront` turns each mirror's surface nodes (a superelement's recovery
rows of that node set) into the Zernike terms of its deformation per telescope coordinate
(:class:`hexiso.optics.wavefront.SurfaceZernike`: the rigid-body fit removed, the sag
error fitted), then into the **pupil's** wavefront error: each mirror's terms on its own
aperture taken as the pupil's (the secondary's footprint, the beam at near-normal
incidence and before the focus, is the pupil scaled, not inverted), each doubled by the
reflection and signed by the light's direction of travel (a bump toward the incoming
light shortens the path: ``-2 e`` on the primary, which the light meets travelling down,
``+2 e`` on the secondary, met travelling up).

:func:`wavefront_budget` takes the budget's sources through the same coupled models as
the line of sight (:func:`hexiso.optics.budget_bus.transfer_function`, ``output="rows"``)
onto those terms: each tonal source at the speed where the WFE is largest (``speed_points``
speeds over its range; its lines' variances added, a line of amplitude ``A`` having the
RMS ``|A| / sqrt 2``), each broadband source's variance over the grid; the sources'
variances added. Piston and the tilts (Z1-Z3) are left to the line of sight; the RMS WFE
is over Z5 and up, focus (Z4) is reported apart.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError
from hexiso.optics.budget_bus import source_key, transfer_function, wrench_blocks
from hexiso.optics.budget_stroke import output_psd, source_lines
from hexiso.optics.spectra import integral
from hexiso.optics.wavefront import REFLECTION_FACTOR, SurfaceZernike
from hexiso.optics.zernike import supported_terms, zernike_name

if TYPE_CHECKING:
    from hexiso.disturbance.base import Source
    from hexiso.optics.budget_bus import FlexibleBus
    from hexiso.optics.jitter import JitterAnalysis
    from hexiso.response.bus import RigidBus

__all__ = [
    "FIRST_KEPT",
    "FOCUS",
    "ConfigurationWFE",
    "MirrorSurface",
    "MirrorWavefront",
    "WavefrontBudget",
    "builtin_mirrors",
    "imported_mirrors",
    "load_case_wavefront",
    "mirror_wavefront",
    "wavefront_budget",
]

Array = NDArray[np.float64]
#: The first Zernike term of the RMS wavefront error (Noll's Z5: Z1-Z3 are the line of
#: sight's, Z4 focus is reported apart).
FIRST_KEPT = 5
#: Focus, Noll's Z4.
FOCUS = 4


@dataclass(frozen=True)
class MirrorSurface:
    """A mirror's reflecting surface: its node set and prescription.

    Attributes
    ----------
    node_set : str
        The superelement's node set (its recovery rows, coordinates and areas).
    vertex : (3,) tuple of float
        The vertex in the telescope's frame, m (the optical axis along z).
    radius_of_curvature, conic : float
        R (m) and K of the sag ``z - z_v = s(r)``.
    outer_radius : float
        The aperture's outer radius, m (the polynomials' normalising radius).
    pupil_sign : float
        The wavefront error per unit sag error: ``-2`` where the light meets the surface
        travelling down (-z), ``+2`` travelling up.
    """

    node_set: str
    vertex: tuple[float, float, float]
    radius_of_curvature: float
    conic: float
    outer_radius: float
    pupil_sign: float


@dataclass(frozen=True, eq=False)
class MirrorWavefront:
    """The Zernike terms of the mirrors per telescope coordinate (module docstring).

    Attributes
    ----------
    surfaces : dict of str to SurfaceZernike
        Each mirror's fit (as many terms as its nodes determine, up to ``terms``:
        :func:`hexiso.optics.zernike.supported_terms`).
    surface_rows : dict of str to (terms, 6 + n) ndarray
        Each mirror's terms (m of sag error) per superelement coordinate (zero beyond
        those its nodes determine).
    pupil_rows : (terms, 6 + n) ndarray
        The pupil's terms (m of wavefront error) per superelement coordinate.
    terms : int
    """

    surfaces: dict[str, SurfaceZernike]
    surface_rows: dict[str, Array]
    pupil_rows: Array
    terms: int

    def mode_content(self, modes: int | None = None) -> Array:
        """(modes, terms): the pupil's terms per unit modal coordinate of each of the
        first ``modes`` fixed-interface modes (m per unit mass-normalised coordinate)."""
        rows = self.pupil_rows[:, 6:]
        return np.asarray(rows[:, : (rows.shape[1] if modes is None else modes)].T)


def mirror_wavefront(
    superelement: Any, mirrors: Mapping[str, MirrorSurface], terms: int = 36
) -> MirrorWavefront:
    """The :class:`MirrorWavefront` of a superelement's mirror node sets.

    Parameters
    ----------
    superelement : hexiso.structure.superelement.Superelement
        With ``recovery``, ``coordinates`` and ``weights`` of each mirror's node set.
    mirrors : mapping of str to MirrorSurface
    terms : int
        Noll's Z_1 .. Z_terms.

    Returns
    -------
    MirrorWavefront
    """
    surfaces, rows = {}, {}
    pupil = None
    for name, m in mirrors.items():
        for table in ("recovery", "coordinates", "weights"):
            if m.node_set not in getattr(superelement, table):
                raise InputError(f"superelement.{table}", m.node_set, f"the node set of {name}")
        X = np.asarray(superelement.coordinates[m.node_set], float) - np.asarray(m.vertex)
        w = np.asarray(superelement.weights[m.node_set], float)
        k = supported_terms(terms, X[:, 0], X[:, 1], w, m.outer_radius)
        surf = SurfaceZernike(X, w, m.radius_of_curvature, m.conic, m.outer_radius, k)
        surfaces[name] = surf
        R = np.asarray(superelement.recovery[m.node_set])
        rows[name] = np.zeros((terms, R.shape[1]))
        rows[name][:k] = surf.matrix @ R
        part = m.pupil_sign * rows[name]
        pupil = part if pupil is None else pupil + part
    if pupil is None:
        raise InputError("mirrors", {}, "at least one mirror")
    return MirrorWavefront(surfaces, rows, np.asarray(pupil), int(terms))


def builtin_mirrors(design: Any) -> dict[str, MirrorSurface]:
    """The built-in Cassegrain's primary and secondary (:class:`MirrorSurface` each) of a
    :class:`hexiso.telescope.design.TelescopeDesign`."""
    p = design.prescription
    return {
        "primary": MirrorSurface(
            "m1_surface", (0.0, 0.0, float(design.m1_vertex_z)), float(p.primary_radius),
            float(p.primary_conic), float(design.m1_outer_radius), -REFLECTION_FACTOR,
        ),
        "secondary": MirrorSurface(
            "m2_surface", (0.0, 0.0, float(design.m2_vertex_z)), float(p.secondary_radius),
            float(p.secondary_conic), float(design.m2_outer_radius), REFLECTION_FACTOR,
        ),
    }  # fmt: skip


def imported_mirrors(surfaces: Sequence[Any]) -> dict[str, MirrorSurface]:
    """The mirrors of a superelement file's surfaces
    (:class:`hexiso.structure.reduced.SurfaceRows`; the node set of each is its name)."""
    return {
        s.name: MirrorSurface(
            s.name, tuple(float(v) for v in s.vertex), float(s.radius_of_curvature),  # type: ignore[arg-type]
            float(s.conic), float(s.outer_radius), float(s.pupil_sign),
        )
        for s in surfaces
    }  # fmt: skip


@dataclass(frozen=True)
class ConfigurationWFE:
    """One configuration's dynamic wavefront error.

    Attributes
    ----------
    term_variance : (terms,) ndarray
        Each term's variance under all the sources (each tonal source at its worst speed),
        m^2 of wavefront error.
    source_rms_m : dict of str to float
        Each source's RMS WFE over Z5 and up, m.
    worst_speed_rpm : dict of str to float
        Each wheel source's speed of largest WFE, rpm.
    term_peak_hz : (terms,) ndarray
        Where each term's largest single contribution lies (a tonal line, or a broadband
        source's band of the grid), Hz.
    modes_hz : (m,) ndarray
        The configuration's coupled modes (undamped), Hz: the one nearest a term's peak
        is the coupled mode carrying it.
    """

    term_variance: Array
    source_rms_m: dict[str, float] = field(default_factory=dict)
    worst_speed_rpm: dict[str, float] = field(default_factory=dict)
    term_peak_hz: Array = field(default_factory=lambda: np.zeros(0))
    modes_hz: Array = field(default_factory=lambda: np.zeros(0))

    def carrying_mode(self, j: int) -> tuple[float, float] | None:
        """(peak frequency, the nearest coupled mode), Hz, of Noll's term ``j`` (None
        when unknown)."""
        if self.term_peak_hz.size < j or not np.isfinite(self.term_peak_hz[j - 1]):
            return None
        f = float(self.term_peak_hz[j - 1])
        if not self.modes_hz.size:
            return f, float("nan")
        return f, float(self.modes_hz[np.argmin(np.abs(np.log(self.modes_hz / f)))])

    @property
    def rms_m(self) -> float:
        """The RMS WFE over Z5 and up, m."""
        return float(np.sqrt(np.sum(self.term_variance[FIRST_KEPT - 1 :])))

    @property
    def focus_rms_m(self) -> float:
        """Focus's RMS (Z4), m."""
        return float(np.sqrt(self.term_variance[FOCUS - 1]))

    def top_terms(self, count: int = 3) -> list[tuple[int, float]]:
        """The ``count`` terms (Z5 and up) carrying most of the variance: (Noll's j, share)."""
        v = self.term_variance[FIRST_KEPT - 1 :]
        total = float(v.sum())
        order = np.argsort(v)[::-1][:count]
        return [(int(i) + FIRST_KEPT, float(v[i]) / total if total > 0 else 0.0) for i in order]

    def _where(self, j: int) -> dict[str, float]:
        c = self.carrying_mode(j)
        if c is None:
            return {}
        return {"peak_hz": c[0], **({"coupled_mode_hz": c[1]} if np.isfinite(c[1]) else {})}

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready, m: the RMS, focus, the top terms (with where each peaks and the
        coupled mode nearest), per source."""
        return {
            "rms_wfe_m": self.rms_m,
            "focus_rms_m": self.focus_rms_m,
            "top_terms": [
                {"j": j, "name": zernike_name(j), "share": s, **self._where(j)}
                for j, s in self.top_terms()
            ],
            "source_rms_m": dict(self.source_rms_m),
            "worst_speed_rpm": dict(self.worst_speed_rpm),
            "term_rms_m": np.sqrt(self.term_variance).tolist(),
        }


@dataclass(frozen=True)
class WavefrontBudget:
    """The dynamic WFE of each configuration (:func:`wavefront_budget`)."""

    configurations: dict[str, ConfigurationWFE]
    terms: int

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: per configuration :meth:`ConfigurationWFE.as_dict`."""
        return {
            "terms": self.terms,
            "first_kept": FIRST_KEPT,
            "configurations": {k: v.as_dict() for k, v in self.configurations.items()},
        }


def wavefront_budget(
    analysis: JitterAnalysis,
    rows: ArrayLike,
    sources: Sequence[Source],
    bus: RigidBus | FlexibleBus | None,
    frequencies_hz: ArrayLike,
    *,
    speed_points: int = 121,
    first_kept: int = FIRST_KEPT,
) -> WavefrontBudget:
    """The dynamic wavefront error of every configuration (module docstring).

    Parameters
    ----------
    analysis : JitterAnalysis
        The coupled models (the ``fsm`` configuration, which corrects the line of sight
        only, is left out).
    rows : (terms, 6 + n) array_like
        The outputs per telescope coordinate (:attr:`MirrorWavefront.pupil_rows`), m.
    sources, bus, frequencies_hz, speed_points
        As the budget's (:func:`hexiso.optics.budget.jitter_budget`).
    first_kept : int
        The first term of the RMS (and of each tonal source's worst speed): Z5.

    Returns
    -------
    WavefrontBudget
    """
    R = np.asarray(rows, float)
    f = np.asarray(frequencies_hz, float)
    band = (float(f[0]), float(f[-1]))
    blocks = wrench_blocks(bus, sources)
    out = {}
    for name in (c for c in analysis.models if c != "fsm"):
        tf = transfer_function(analysis, bus, blocks, [name], output="rows", rows=R)
        H = tf(f)[name]
        var = np.zeros(R.shape[0])
        per, speeds = {}, {}
        peak = np.zeros(R.shape[0])  # each term's largest single contribution, and where
        where = np.full(R.shape[0], np.nan)
        for src in sources:
            key = source_key(src, blocks)
            if hasattr(src, "lines"):  # tonal: at its worst speed (fixed lines: as they are)
                v, at, (pk, fk) = _tonal(src, tf, key, band, speed_points, first_kept, R.shape[0])
                if at is not None:
                    speeds[src.name] = at
            else:
                S = output_psd(H[key], src, f, key)
                v = np.array([integral(f, S[:, i]) for i in range(S.shape[1])])
                bins = S * np.gradient(f)[:, None]  # the variance of each grid point's band
                k = np.argmax(bins, axis=0)
                pk, fk = bins[k, np.arange(bins.shape[1])], f[k]
            better = pk > peak
            peak, where = np.where(better, pk, peak), np.where(better, fk, where)
            per[src.name] = float(np.sqrt(np.sum(v[first_kept - 1 :])))
            var += v
        modes = np.asarray(analysis.models[name].natural_frequencies_hz(), float)
        modes = modes[modes > 0]
        out[name] = ConfigurationWFE(var, per, speeds, where, modes)
    return WavefrontBudget(out, int(R.shape[0]))


def _tonal(
    source: Any, transfers: Any, key: str, band: tuple[float, float], speed_points: int,
    first_kept: int, p: int,
) -> tuple[Array, float | None, tuple[Array, Array]]:  # fmt: skip
    """Each of the ``p`` outputs' variance at the speed where the kept terms' variance is
    largest (its lines' variances ``|A|^2 / 2`` added), that speed (None for fixed lines)
    and, per output, its strongest line's variance and frequency (Hz) there."""
    speeds, freq, U, inside, fu, inverse = source_lines(source, key, band, speed_points)
    if not fu.size:
        return np.zeros(p), None, (np.zeros(p), np.full(p, np.nan))
    Hs = next(iter(transfers(fu).values()))[key]  # (n_unique, p, 6)
    amp2 = np.zeros((*freq.shape, p))
    amp2[inside] = np.abs(np.einsum("kij,kj->ki", Hs[inverse], U[inside])) ** 2
    per_speed = 0.5 * amp2.sum(axis=1)  # (speeds, p): the lines' variances added
    worst = int(np.argmax(per_speed[:, first_kept - 1 :].sum(axis=1)))
    lines = 0.5 * amp2[worst]  # (lines, p): each line's variance at that speed
    k = np.argmax(lines, axis=0)
    strongest = (lines[k, np.arange(p)], np.asarray(freq[worst], float)[k])
    at = None if speeds is None else float(np.asarray(speeds)[worst])
    return per_speed[worst], at, strongest


def load_case_wavefront(
    analysis: JitterAnalysis,
    rows: ArrayLike,
    frequencies_hz: ArrayLike,
    *,
    first_kept: int = FIRST_KEPT,
) -> dict[str, dict[str, dict[str, float]]]:
    """The wavefront error under the note's load cases (note Table 3: a sinusoidal base
    acceleration along or about one axis, the analysis' amplitudes), swept over
    ``frequencies_hz``: per configuration (``fsm`` left out) and case, the largest RMS WFE
    (Z5 and up; a sinusoid of amplitude ``A`` has the RMS ``|A| / sqrt 2``), m, and its
    frequency, Hz.

    Parameters
    ----------
    analysis : JitterAnalysis
        Its settings give the load cases and their amplitudes.
    rows : (terms, 6 + n) array_like
        The outputs per telescope coordinate (:attr:`MirrorWavefront.pupil_rows`), m.
    frequencies_hz : (N,) array_like
        Hz (> 0).

    Returns
    -------
    dict
        ``{configuration: {case: {"peak_rms_wfe_m", "at_hz"}}}``.
    """
    from hexiso.optics.loadcases import note_load_cases

    R = np.asarray(rows, float)
    f = np.asarray(frequencies_hz, float)
    s = analysis.settings
    cases = note_load_cases(s.translational_acceleration, s.angular_acceleration, s.cases)
    out: dict[str, dict[str, dict[str, float]]] = {}
    for name in (c for c in analysis.models if c != "fsm"):
        tf = transfer_function(analysis, None, {}, [name], output="rows", rows=R)
        Ha = tf(f)[name]["acceleration"]  # (N, terms, 6) per unit base acceleration
        out[name] = {}
        for case in cases:
            A = Ha[:, first_kept - 1 :, case.dof] * case.amplitude
            w = np.sqrt(0.5 * np.sum(np.abs(A) ** 2, axis=1))
            k = int(np.argmax(w))
            out[name][case.name] = {"peak_rms_wfe_m": float(w[k]), "at_hz": float(f[k])}
    return out
