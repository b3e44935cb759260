"""``[superelement.surfaces.<name>]`` of a layout: an optical surface's grid points in an
OP4 file (docs/superelement.md, docs/wavefront.md).

    [superelement.surfaces.primary]
    rows = "M1SURF"                  # OP4 matrix: x y z of each point per coordinate (3 p x n)
    points = "m1_points.csv"         # x, y, z, area of each point (the layout's units)
    vertex = [0.0, 0.0, 50.0]        # the surface's vertex in {P}, its axis along z
    radius_of_curvature = -720.0     # R of the sag z - z_v = s(r)
    conic = -1.0                     # K
    outer_radius = 155.0             # the aperture's outer radius
    pupil_sign = -2.0                # WFE per sag error: -2 met travelling down, +2 up

Lengths in the layout's length unit (``units``), areas in its square; the rows are
converted to SI as the optics' rows (:func:`hexiso.structure.unit_systems.rows_to_si`).
The points file is a CSV of four columns, one point per line (``#`` comments allowed), in
the order of the rows' points. On import a rigid-body motion of the interface must move
the points rigidly (:class:`hexiso.structure.reduced.SurfaceRows`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import ConfigError, InputError
from hexiso.io.reader import SectionReader
from hexiso.structure.reduced import SurfaceRows
from hexiso.structure.unit_systems import UnitSystem, rows_to_si

__all__ = ["SURFACE_KEYS", "SurfaceLayout", "read_surfaces", "surfaces_to_si"]

Array = NDArray[np.float64]

#: The keys of ``[superelement.surfaces.<name>]``, every one required.
SURFACE_KEYS = (
    "rows", "points", "vertex", "radius_of_curvature", "conic", "outer_radius", "pupil_sign",
)  # fmt: skip
#: Most points of one surface (each adds three rows of the OP4 matrix).
MAX_POINTS = 100_000


@dataclass(frozen=True)
class SurfaceLayout:
    """One surface of a layout (lengths in the layout's unit).

    Attributes
    ----------
    name : str
    rows : str
        The OP4 matrix of its points' translations.
    points : (p, 4) ndarray
        x, y, z and area of each point.
    vertex : (3,) ndarray
    radius_of_curvature, conic, outer_radius, pupil_sign : float
    """

    name: str
    rows: str
    points: Array
    vertex: Array
    radius_of_curvature: float
    conic: float
    outer_radius: float
    pupil_sign: float


def _points(r: SectionReader, folder: Path) -> Array:
    raw = r.string("points")
    path = Path(raw) if Path(raw).is_absolute() else folder / raw
    try:
        P = np.loadtxt(path, delimiter=",", comments="#", ndmin=2, max_rows=MAX_POINTS + 1)
    except FileNotFoundError:
        raise ConfigError(r.field("points"), raw, "an existing CSV file of points") from None
    except ValueError as exc:
        raise ConfigError(r.field("points"), raw, f"x, y, z, area per line ({exc})") from None
    if P.shape[1] != 4 or not 3 <= P.shape[0] <= MAX_POINTS or not np.all(np.isfinite(P)):
        raise ConfigError(
            r.field("points"), f"{P.shape[0]} x {P.shape[1]}",
            f"3 to {MAX_POINTS} lines of four finite numbers (x, y, z, area)",
        )  # fmt: skip
    if np.any(P[:, 3] < 0) or not P[:, 3].sum() > 0:
        raise ConfigError(r.field("points"), raw, "areas >= 0, not all 0")
    return np.asarray(P, float)


def read_surfaces(section: SectionReader | None, folder: Path) -> tuple[SurfaceLayout, ...]:
    """``[superelement.surfaces]`` (none without it).

    Raises
    ------
    ConfigError
        Naming the key (``superelement.surfaces.primary.conic``), the value and what is
        accepted.
    """
    if section is None:
        return ()
    out = []
    for name in list(section.table):
        r = section.table_of(name, known=SURFACE_KEYS)
        vertex = r.raw("vertex")
        if not (
            isinstance(vertex, list)
            and len(vertex) == 3
            and all(isinstance(v, int | float) and not isinstance(v, bool) for v in vertex)
        ):
            raise ConfigError(r.field("vertex"), vertex, "[x, y, z], three numbers")  # fmt: skip
        out.append(
            SurfaceLayout(
                str(name), r.string("rows"), _points(r, folder), np.asarray(vertex, float),
                r.number("radius_of_curvature"), r.number("conic", minimum=-1e3, maximum=1e3),
                r.number("outer_radius", minimum=0.0, strict=True),
                r.number("pupil_sign", minimum=-2.0, maximum=2.0),
            )
        )  # fmt: skip
        r.finish()
    section.finish()
    return tuple(out)


def surfaces_to_si(
    surfaces: tuple[SurfaceLayout, ...], mats: Mapping[str, Array], units: UnitSystem, n: int
) -> tuple[SurfaceRows, ...]:
    """The surfaces in SI on the model's ``n`` coordinates.

    Raises
    ------
    InputError
        For rows of the wrong shape (three per point, one column per coordinate).
    """
    out = []
    L = units.length
    for s in surfaces:
        A = np.asarray(mats[s.rows], float)
        p = s.points.shape[0]
        if A.shape != (3 * p, n):
            raise InputError(s.rows, A.shape, f"({3 * p}, {n}): x y z of each of the {p} points")
        rows = rows_to_si(units, A, np.full(3 * p, L))
        out.append(
            SurfaceRows(
                s.name, rows, s.points[:, :3] * L, s.points[:, 3] * L**2, s.vertex * L,
                s.radius_of_curvature * L, s.conic, s.outer_radius * L, s.pupil_sign,
            )
        )  # fmt: skip
    return tuple(out)
