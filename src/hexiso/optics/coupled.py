"""The line of sight of the telescope on the isolator: outputs, load cases, results.

The payload is a superelement (a Craig-Bampton reduction of the telescope, or a rigid
body with no modes) whose six boundary DOF are the rigid payload platform at O_P. It is
mounted as a :class:`~hexiso.structure.coupled.CoupledModel`, isolated on six struts or
hard-mounted ("no isolator"), and solved by :func:`hexiso.response.transmissibility`.

The outputs are the image motion on the detector, ``L_img`` (note Eq. 19) applied to
the rigid-body fits (note Eqs. 16-18) of the M1 and M2 reflecting faces and of the
detector, each a linear function of the superelement's coordinates (docs/theory.md,
sections 2-3). So the whole line-of-sight computation is a modal
sum: no solve on the full FE model per frequency.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError
from hexiso.optics.loadcases import LoadCase
from hexiso.optics.sensitivity import OPTICS
from hexiso.optics.surface_fit import fit_matrix
from hexiso.response import FrequencyResponse, local_peaks
from hexiso.units import ARCSEC

if TYPE_CHECKING:
    from hexiso.structure.superelement import Superelement
    from hexiso.telescope.design import TelescopeDesign

__all__ = [
    "CONFIGURATIONS",
    "SURFACE_SETS",
    "LineOfSight",
    "OpticalSurface",
    "line_of_sight",
    "los_output_matrix",
    "los_table_rows",
    "modal_damping_matrix",
    "optic_vertices",
    "surfaces_from_superelement",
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
        In the order of :data:`hexiso.optics.sensitivity.OPTICS` (m1, m2, detector).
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
        return [
            {"frequency_hz": float(f[i]), "los_arcsec": float(y[i])}
            for i in local_peaks(f, y, count)
        ]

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
    transmissibilities: Mapping[str, FrequencyResponse | CArray],
    cases: Sequence[LoadCase],
    efl: float,
) -> LineOfSight:
    """Image motion per load case from (N, 2, 6) output-per-base-motion transmissibilities.

    Parameters
    ----------
    frequencies_hz : (N,) array_like
        Hz (> 0).
    transmissibilities : mapping
        ``{configuration: FrequencyResponse or (N, 2, 6) array}``: image motion (m) per
        unit base displacement or rotation (m, rad) at O_B.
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
        for conf, H in transmissibilities.items():
            T = H.values if isinstance(H, FrequencyResponse) else np.asarray(H)
            disp = -case.amplitude / w2  # base displacement amplitude per frequency
            out[case.name][conf] = np.asarray((T[:, :, case.dof] * disp[:, None]).T)
    return LineOfSight(f, out, efl, tuple(cases))


def los_table_rows(
    los: LineOfSight, check_hz: Sequence[float] = (10.0, 30.0, 100.0)
) -> list[tuple[str, str, float, float, tuple[float, ...]]]:
    """The rows of the line-of-sight summary table, one per load case and configuration.

    Parameters
    ----------
    los : LineOfSight
    check_hz : sequence of float
        Frequencies at which the curve is read (linear interpolation on the grid), Hz.

    Returns
    -------
    list of (case, configuration, max LOS (arcsec), its frequency (Hz), LOS at each of
    ``check_hz`` (arcsec))
        The maximum is the largest value on the grid.
    """
    f = los.frequencies_hz
    rows = []
    for case in los.image_motion_m:
        for conf in los.configurations:
            y = los.los_arcsec(case, conf)
            k = int(np.argmax(y))
            at = tuple(float(np.interp(fq, f, y)) for fq in check_hz)
            rows.append((case, conf, float(y[k]), float(f[k]), at))
    return rows


#: Node-set names of the telescope superelement for each optic.
SURFACE_SETS = {"m1": "m1_surface", "m2": "m2_surface", "detector": "detector"}


def surfaces_from_superelement(
    se: Superelement, vertices: Mapping[str, ArrayLike]
) -> list[OpticalSurface]:
    """The optical surfaces of a telescope superelement.

    Parameters
    ----------
    se : hexiso.structure.superelement.Superelement
        With node sets ``m1_surface``, ``m2_surface`` and ``detector``.
    vertices : mapping
        ``{"m1": (3,), "m2": (3,), "detector": (3,)}`` vertex positions in {P}, m.
    """
    out = []
    for optic in OPTICS:
        key = SURFACE_SETS[optic]
        if key not in se.recovery:
            raise InputError("superelement.recovery", sorted(se.recovery), f"a node set {key!r}")
        out.append(
            OpticalSurface(
                optic,
                np.asarray(se.coordinates[key], float),
                np.asarray(se.weights[key], float),
                np.asarray(vertices[optic], float),
                np.asarray(se.recovery[key], float),
            )
        )
    return out


def optic_vertices(telescope_design: TelescopeDesign) -> dict[str, tuple[float, float, float]]:
    """The vertices of M1, M2 and the focal plane on the axis, in {P}, m."""
    d = telescope_design
    return {
        "m1": (0.0, 0.0, float(d.m1_vertex_z)),
        "m2": (0.0, 0.0, float(d.m2_vertex_z)),
        "detector": (0.0, 0.0, float(d.focal_plane_z)),
    }
