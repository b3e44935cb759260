"""The solids of the telescope's parts, built with gmsh/OpenCASCADE in one 120-degree sector.

:func:`build_solids` makes every part of :data:`~hexiso.telescope.design.PARTS` from the
design's dimensions (in {P}, m), keeps the sector from -60 to +60 deg and returns the
volume tags of each part; :func:`set_periodic` makes the mesh of the sector's two cut
planes rotated images of each other, so that three copies of the sector mesh join
node to node (:func:`hexiso.telescope.geometry.replicate_sector`).
"""

from __future__ import annotations

import math
from types import ModuleType
from typing import TYPE_CHECKING

import numpy as np

from hexiso.errors import MeshError
from hexiso.telescope.design import PARTS, TelescopeDesign
from hexiso.telescope.prescription import conic_sag

if TYPE_CHECKING:
    import gmsh

    #: The OpenCASCADE kernel of gmsh's API, ``gmsh.model.occ`` (a class of static methods).
    OCC = type[gmsh.model.occ]

__all__ = ["build_solids", "set_periodic", "strut_endpoints"]

#: The angles of the three joint pairs (and of every part that comes in threes), rad.
ANGLES = (0.0, 2 * math.pi / 3, 4 * math.pi / 3)


def _revolve_profile(occ: OCC, pts_rz: list[tuple[float, float]], spline: list[int]) -> int:
    """Revolve a closed (r, z) polygon about z; edges listed in ``spline`` runs are splines.

    ``pts_rz`` is a list of profile points; ``spline`` lists (start, stop) index pairs of
    point runs joined by an interpolating spline instead of straight segments.
    """
    tags = [occ.addPoint(r, 0.0, z) for r, z in pts_rz]
    n = len(tags)
    curves = []
    i = 0
    starts = {s: e for s, e in zip(spline[::2], spline[1::2], strict=True)}
    while i < n:
        if i in starts:
            e = starts[i]
            curves.append(occ.addSpline(tags[i : e + 1]))
            i = e
        else:
            curves.append(occ.addLine(tags[i], tags[(i + 1) % n]))
            i += 1
    loop = occ.addCurveLoop(curves)
    surf = occ.addPlaneSurface([loop])
    out = occ.revolve([(2, surf)], 0, 0, 0, 0, 0, 1, 2 * math.pi)
    vols = [t for dim, t in out if dim == 3]
    return vols[0]


def _annulus(occ: OCC, r_in: float, r_out: float, z0: float, h: float) -> int:
    outer = occ.addCylinder(0, 0, z0, 0, 0, h, r_out)
    if r_in <= 0:
        return int(outer)
    inner = occ.addCylinder(0, 0, z0 - 1e-3, 0, 0, h + 2e-3, r_in)
    out, _ = occ.cut([(3, outer)], [(3, inner)])
    return int(out[0][1])


def _blade(
    occ: OCC, radius: float, angle: float, width: float, thick: float, z0: float, h: float
) -> int:
    """A rectangular block centred at (radius, angle), tangential width, radial thickness."""
    b = occ.addBox(radius - 0.5 * thick, -0.5 * width, z0, thick, width, h)
    occ.rotate([(3, b)], 0, 0, 0, 0, 0, 1, angle)
    return int(b)


def _vane(occ: OCC, r0: float, r1: float, angle: float, thick: float, z0: float, h: float) -> int:
    b = occ.addBox(r0, -0.5 * thick, z0, r1 - r0, thick, h)
    occ.rotate([(3, b)], 0, 0, 0, 0, 0, 1, angle)
    return int(b)


def _rod(occ: OCC, a: np.ndarray, b: np.ndarray, width: float, extend: float) -> int:
    """A square bar of side ``width`` from a to b (extended by ``extend`` at both ends).

    One pair of its faces is parallel to the z axis (normal in the plane of the bar axis
    and z), so that the bar is symmetric about the plane through the axis and z.
    """
    u = (b - a) / np.linalg.norm(b - a)
    length = float(np.linalg.norm(b - a)) + 2 * extend
    box = occ.addBox(-0.5 * width, -0.5 * width, -extend, width, width, length)
    # rotate z onto u: first tilt about y by the polar angle, then about z by the azimuth
    polar = math.acos(float(np.clip(u[2], -1, 1)))
    azim = math.atan2(float(u[1]), float(u[0]))
    occ.rotate([(3, box)], 0, 0, 0, 0, 1, 0, polar)
    occ.rotate([(3, box)], 0, 0, 0, 0, 0, 1, azim)
    occ.translate([(3, box)], *a)
    return int(box)


def strut_endpoints(design: TelescopeDesign) -> list[tuple[np.ndarray, np.ndarray]]:
    """Base and top centre points of the six support-frame struts in {P}, m."""
    d = design
    out = []
    zb, zt = d.ring_height, d.minor_ring_bottom_z
    for c in (0.0, 2 * math.pi / 3, 4 * math.pi / 3):
        for s in (1.0, -1.0):
            ab = c + s * d.strut_base_half_angle
            at = c + s * d.strut_top_half_angle
            a = np.array(
                [d.strut_base_radius * math.cos(ab), d.strut_base_radius * math.sin(ab), zb]
            )
            b = np.array([d.strut_top_radius * math.cos(at), d.strut_top_radius * math.sin(at), zt])
            out.append((a, b))
    return out


def build_solids(occ: OCC, d: TelescopeDesign) -> dict[str, list[int]]:
    """Create the solids of every part, cut to the -60..+60 deg sector.

    Parameters
    ----------
    occ : gmsh.model.occ
        The OpenCASCADE kernel of the current gmsh model.
    d : TelescopeDesign
        The dimensions.

    Returns
    -------
    dict of str -> list of int
        The volume tags of each part (before fragmenting), in the order of ``PARTS``.
    """
    solids: dict[str, list[int]] = {name: [] for name in PARTS}
    _mirrors(occ, d, solids)
    _rings_and_plates(occ, d, solids)
    _flexures_and_frame(occ, d, solids)
    _keep_sector(occ, solids)
    occ.synchronize()
    return solids


def _mirrors(occ: OCC, d: TelescopeDesign, solids: dict[str, list[int]]) -> None:
    """The primary and the secondary mirror."""
    p = d.prescription
    # primary mirror: flat back, paraboloidal front, central hole
    r_h, r_o = 0.5 * p.primary_hole_diameter, d.m1_outer_radius
    rs = np.linspace(r_o, r_h, 17)
    zs = d.m1_vertex_z + conic_sag(rs, p.primary_radius, p.primary_conic)
    prof = [(r_h, d.m1_back_z), (r_o, d.m1_back_z), *zip(rs, zs, strict=True)]
    solids["primary_mirror"].append(_revolve_profile(occ, prof, [2, len(prof) - 1]))
    # secondary mirror: convex hyperboloid facing -z, flat back, solid centre
    r2 = d.m2_outer_radius
    rs2 = np.linspace(0.0, r2, 13)
    zs2 = d.m2_vertex_z + conic_sag(rs2, p.secondary_radius, p.secondary_conic)
    prof2 = [*zip(rs2, zs2, strict=True), (r2, d.m2_back_z), (0.0, d.m2_back_z)]
    solids["secondary_mirror"].append(_revolve_profile(occ, prof2, [0, len(rs2) - 1]))


def _rings_and_plates(occ: OCC, d: TelescopeDesign, solids: dict[str, list[int]]) -> None:
    """The support ring, the main plate and the minor ring."""
    solids["support_ring"].append(
        _annulus(occ, d.ring_inner_radius, d.ring_outer_radius, 0.0, d.ring_height)
    )
    solids["main_plate"].append(
        _annulus(
            occ,
            0.5 * d.main_plate_hole_diameter,
            d.ring_inner_radius,
            d.main_plate_bottom_z,
            d.main_plate_thickness,
        )
    )
    # minor ring
    solids["minor_ring"].append(
        _annulus(
            occ,
            d.minor_ring_inner_radius,
            d.minor_ring_outer_radius,
            d.minor_ring_bottom_z,
            d.minor_ring_thickness,
        )
    )


def _flexures_and_frame(occ: OCC, d: TelescopeDesign, solids: dict[str, list[int]]) -> None:
    """The flexures, the support frame (vanes, struts, top ring) and the detector."""
    frame, cut_minor = _blades_and_vanes(occ, d, solids)
    _support_frame(occ, d, solids, frame, cut_minor)


def _blades_and_vanes(
    occ: OCC, d: TelescopeDesign, solids: dict[str, list[int]]
) -> tuple[list[tuple[int, int]], int]:
    """The flexure blades and detector legs (into ``solids``) and the spider vanes.

    Returns the vanes (dim, tag) and the cylinder that trims them to the minor ring.
    """
    angles = ANGLES
    frame: list[tuple[int, int]] = []
    cut_minor = occ.addCylinder(
        0,
        0,
        d.minor_ring_bottom_z - 0.01,
        0,
        0,
        d.top_ring_height + 0.02,
        d.minor_ring_outer_radius,
    )
    for a in angles:
        solids["main_flexure"].append(
            _blade(
                occ,
                d.main_flexure_radius,
                a,
                d.main_flexure_width,
                d.main_flexure_thickness,
                d.main_plate_top_z,
                d.main_flexure_height,
            )
        )
        solids["minor_flexure"].append(
            _blade(
                occ,
                d.minor_flexure_radius,
                a,
                d.minor_flexure_width,
                d.minor_flexure_thickness,
                d.m2_back_z,
                d.minor_flexure_height,
            )
        )
        frame.append(
            (
                3,
                _vane(
                    occ,
                    0.5 * d.minor_ring_outer_radius,
                    0.5 * (d.top_ring_inner_radius + d.top_ring_outer_radius),
                    a,
                    d.vane_thickness,
                    d.minor_ring_bottom_z,
                    d.top_ring_height,
                ),
            )
        )
        solids["detector_assembly"].append(
            _blade(
                occ,
                d.detector_leg_radius,
                a,
                d.detector_leg_width,
                d.detector_leg_thickness,
                d.focal_plane_z,
                d.main_plate_bottom_z - d.focal_plane_z,
            )
        )
    return frame, cut_minor


def _support_frame(
    occ: OCC,
    d: TelescopeDesign,
    solids: dict[str, list[int]],
    frame: list[tuple[int, int]],
    cut_minor: int,
) -> None:
    """The support frame (trimmed vanes, struts, top ring fused) and the detector plate."""
    # vanes end exactly on the minor ring's outer cylinder
    frame, _ = occ.cut(frame, [(3, cut_minor)])
    # struts end exactly on the support ring's top face and the top ring's bottom face
    rods = [(3, _rod(occ, a, b, d.strut_width, 2.0 * d.strut_width)) for a, b in strut_endpoints(d)]
    slab = occ.addBox(-1, -1, d.ring_height, 2, 2, d.minor_ring_bottom_z - d.ring_height)
    rods, _ = occ.intersect(rods, [(3, slab)])
    top_ring = _annulus(
        occ,
        d.top_ring_inner_radius,
        d.top_ring_outer_radius,
        d.minor_ring_bottom_z,
        d.top_ring_height,
    )
    fused, _ = occ.fuse([(3, top_ring)], list(frame) + list(rods))
    solids["support_frame"].extend(t for dim, t in fused if dim == 3)
    solids["detector_assembly"].insert(
        0,
        _annulus(
            occ,
            0.0,
            d.detector_plate_radius,
            d.focal_plane_z - d.detector_plate_thickness,
            d.detector_plate_thickness,
        ),
    )


def _keep_sector(occ: OCC, solids: dict[str, list[int]]) -> None:
    """Cut every part to one 120-degree sector, -60 to +60 deg.

    The detector plate is listed first so that it keeps its overlap with the legs; the
    sector's cut planes pass between the bipods and the vanes, through the rings, plates
    and mirrors only.
    """
    wedge = occ.addCylinder(0, 0, -1.0, 0, 0, 2.0, 1.0, angle=2 * math.pi / 3)
    occ.rotate([(3, wedge)], 0, 0, 0, 0, 0, 1, -math.pi / 3)
    for name in PARTS:
        kept: list[int] = []
        for t in solids[name]:
            res, _ = occ.intersect([(3, t)], [(3, wedge)], removeObject=True, removeTool=False)
            kept.extend(tag for dim, tag in res if dim == 3)
        solids[name] = kept
    occ.remove([(3, wedge)], recursive=True)


def _cut_plane_faces(
    gmsh: ModuleType, angle: float, tol: float = 1e-6
) -> dict[int, tuple[float, ...]]:
    """Faces lying in the half-plane through the z axis at ``angle``, with their key.

    The key (r_min, r_max, z_min, z_max, r_c, z_c) of each face (radial and axial extent
    and centroid in the half-plane) identifies it with its image on the other cut plane.
    """
    c, s = math.cos(angle), math.sin(angle)
    out: dict[int, tuple[float, ...]] = {}
    for _, t in gmsh.model.getEntities(2):
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(2, t)
        # a face in the half-plane has its bounding-box corners on the plane's trace
        on = [abs(x * s - y * c) < tol for x, y in ((x0, y0), (x1, y1), (x0, y1), (x1, y0))]
        if not ((on[0] and on[1]) or (on[2] and on[3])):
            continue
        xc, yc, zc = gmsh.model.occ.getCenterOfMass(2, t)
        if abs(xc * s - yc * c) > tol or xc * c + yc * s < -tol:
            continue
        out[t] = (x0 / c, x1 / c, z0, z1, xc * c + yc * s, zc)
    return out


def set_periodic(gmsh: ModuleType) -> None:
    """Make the mesh of the +60 deg cut plane the 120-degree rotated image of the -60 one."""
    src = _cut_plane_faces(gmsh, -math.pi / 3)
    dst = _cut_plane_faces(gmsh, math.pi / 3)
    if len(src) != len(dst) or not src:
        raise MeshError(
            f"geometry: the sector's cut planes have {len(src)} and {len(dst)} faces; "
            "they must match one to one"
        )
    keys = {t: np.array(k) for t, k in dst.items()}
    pairs_src, pairs_dst = [], []
    for ts, ks in src.items():
        best = min(keys, key=lambda td: float(np.abs(keys[td] - np.array(ks)).max()))
        if np.abs(keys[best] - np.array(ks)).max() > 1e-6:
            raise MeshError(f"geometry: cut-plane face {ts} has no rotated image")
        pairs_src.append(ts)
        pairs_dst.append(best)
        del keys[best]
    c, s = math.cos(2 * math.pi / 3), math.sin(2 * math.pi / 3)
    affine = [c, -s, 0.0, 0.0, s, c, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    gmsh.model.mesh.setPeriodic(2, pairs_dst, pairs_src, affine)
