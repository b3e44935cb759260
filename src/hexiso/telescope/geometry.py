"""Parametric gmsh (OpenCASCADE) model of the telescope and its tetrahedral mesh.

The solids of every part are built, fragmented together (conformal interfaces; where
two solids overlap the part earlier in :data:`~hexiso.telescope.design.PARTS` keeps the
overlap), tagged with one physical group per part and per named face, and meshed with
linear tetrahedra (the finite-element model puts quadratic fields on them).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import InputError, MeshError
from hexiso.infra.arrays import Arrays, pack, unpack
from hexiso.infra.output import atomic_path
from hexiso.telescope.design import MOUNTING_FACES, PARTS, TelescopeDesign
from hexiso.telescope.prescription import conic_sag
from hexiso.telescope.solids import build_solids, set_periodic, strut_endpoints

__all__ = [
    "MAX_DOFS",
    "SURFACES",
    "TelescopeMesh",
    "estimate_dofs",
    "mesh_telescope",
    "replicate_sector",
    "strut_endpoints",
]

#: Named faces of the mesh: optical surfaces, interface, mounting faces.
SURFACES: tuple[str, ...] = ("m1_surface", "m2_surface", "detector", "interface", *MOUNTING_FACES)

#: Largest model accepted, in degrees of freedom. The shift-invert eigen-solution of a
#: 200k-DOF model needs about 3 GB here (see docs/telescope.md); 600k DOF keeps well
#: inside 16 GB.
MAX_DOFS = 600_000

Progress = Callable[[str], None]

#: Local element size of a part, as a multiple of its smallest section dimension.
SECTION_FACTOR = 2.5


@dataclass(frozen=True)
class TelescopeMesh:
    """A linear-tetrahedron mesh of the telescope, in {P}.

    Attributes
    ----------
    nodes : (N, 3) ndarray, m
        Vertex coordinates.
    tets : (M, 4) ndarray of int
        Vertex indices of each tetrahedron.
    tet_part : (M,) ndarray of int
        Index into ``part_names`` of each tetrahedron.
    part_names : tuple of str
        The part names.
    surfaces : dict of str -> (K, 3) ndarray of int
        Vertex indices of the triangles of each named face (see :data:`SURFACES`).
    """

    nodes: NDArray[np.float64]
    tets: NDArray[np.int64]
    tet_part: NDArray[np.int64]
    part_names: tuple[str, ...]
    surfaces: dict[str, NDArray[np.int64]]

    def to_arrays(self) -> Arrays:
        """Its fields as named arrays (:func:`hexiso.infra.arrays.pack`; the model cache)."""
        return pack(self)

    @classmethod
    def from_arrays(cls, arrays: Mapping[str, NDArray[np.generic]]) -> TelescopeMesh:
        """The mesh of :meth:`to_arrays`."""
        return unpack(cls, arrays)


def _part_feature_sizes(d: TelescopeDesign) -> dict[str, float]:
    """Smallest section dimension of each part, m (drives the local mesh size)."""
    return {
        "primary_mirror": d.m1_thickness,
        "secondary_mirror": d.m2_thickness
        - float(
            conic_sag(
                d.m2_outer_radius, d.prescription.secondary_radius, d.prescription.secondary_conic
            )
        ),
        "support_ring": min(d.ring_height, d.ring_outer_radius - d.ring_inner_radius),
        "main_plate": d.main_plate_thickness,
        "minor_ring": min(
            d.minor_ring_thickness, d.minor_ring_outer_radius - d.minor_ring_inner_radius
        ),
        "main_flexure": d.main_flexure_thickness,
        "minor_flexure": d.minor_flexure_thickness,
        "support_frame": min(d.strut_width, d.vane_thickness * 2.0, d.top_ring_height),
        "detector_assembly": min(d.detector_leg_thickness, d.detector_plate_thickness),
    }


def part_mesh_sizes(design: TelescopeDesign, mesh_size: float) -> dict[str, float]:
    """Target element size of each part, m.

    The global size ``mesh_size`` capped at :data:`SECTION_FACTOR` times the part's
    smallest section dimension, but never below half the global size (so that the
    whole mesh refines with ``mesh_size``).
    """
    return {
        p: min(mesh_size, max(SECTION_FACTOR * f, 0.5 * mesh_size))
        for p, f in _part_feature_sizes(design).items()
    }


def _part_volumes(design: TelescopeDesign) -> dict[str, float]:
    """Rough solid volume of each part, m^3 (for the DOF estimate)."""
    d = design
    p = d.prescription
    r1, rh = d.m1_outer_radius, 0.5 * p.primary_hole_diameter
    L = d.minor_ring_bottom_z - d.ring_height
    return {
        "primary_mirror": math.pi * (r1**2 - rh**2) * (d.m1_thickness + 0.01),
        "secondary_mirror": math.pi * d.m2_outer_radius**2 * d.m2_thickness,
        "support_ring": math.pi * (d.ring_outer_radius**2 - d.ring_inner_radius**2) * d.ring_height,
        "main_plate": math.pi * d.ring_inner_radius**2 * d.main_plate_thickness,
        "minor_ring": math.pi * d.minor_ring_outer_radius**2 * d.minor_ring_thickness,
        "main_flexure": 3 * d.main_flexure_width * d.main_flexure_thickness * d.main_flexure_height,
        "minor_flexure": 3
        * d.minor_flexure_width
        * d.minor_flexure_thickness
        * d.minor_flexure_height,
        "support_frame": 6 * d.strut_width**2 * L
        + math.pi * (d.top_ring_outer_radius**2 - d.top_ring_inner_radius**2) * d.top_ring_height
        + 3 * d.vane_thickness * d.top_ring_height * d.top_ring_inner_radius,
        "detector_assembly": math.pi * d.detector_plate_radius**2 * d.detector_plate_thickness
        + 3 * d.detector_leg_width * d.detector_leg_thickness * 0.15,
    }


def estimate_dofs(design: TelescopeDesign, mesh_size: float) -> int:
    """A-priori estimate of the quadratic-tetrahedron DOF count at a mesh size.

    Uses about 12 tetrahedra per h^3 of solid and 1.45 quadratic nodes per
    tetrahedron (3 DOF each), with a floor of a few elements across each section.
    Calibrated on the default telescope within a factor of about 2.
    """
    sizes = part_mesh_sizes(design, mesh_size)
    vols = _part_volumes(design)
    n_tets = sum(12.0 * vols[p] / sizes[p] ** 3 + 200.0 for p in PARTS)
    return int(3 * 1.45 * n_tets)


def mesh_telescope(
    design: TelescopeDesign,
    mesh_size: float | None = None,
    *,
    max_dofs: int = MAX_DOFS,
    msh_path: str | os.PathLike[str] | None = None,
    progress: Progress | None = None,
    threads: int = 1,
) -> TelescopeMesh:
    """Build the telescope's solids with gmsh/OpenCASCADE and mesh them.

    Parameters
    ----------
    design : TelescopeDesign
        The parameters.
    mesh_size : float, optional
        Global target element size, m (default ``design.mesh_size``). Thin parts are
        meshed finer (their section size).
    max_dofs : int
        Refuse a mesh whose estimated or actual DOF count exceeds this.
    msh_path : path, optional
        Also write the mesh as a gmsh ``.msh`` file (written to a temporary file first and
        moved into place, so a failure leaves no partial file).
    progress : callable, optional
        Called with short status strings.
    threads : int
        Threads gmsh may use.

    Returns
    -------
    TelescopeMesh

    Raises
    ------
    InputError
        If ``mesh_size`` is not positive or the model would exceed ``max_dofs``.
    MeshError
        If gmsh fails to build or mesh the geometry.
    """
    h = design.mesh_size if mesh_size is None else float(mesh_size)
    if not (h > 0 and math.isfinite(h)):
        raise InputError("mesh_size_mm", h * 1e3, "a positive element size in mm")
    est = estimate_dofs(design, h)
    if est > max_dofs:
        raise InputError(
            "mesh_size_mm",
            round(h * 1e3, 6),
            f"a coarser mesh: about {est} DOF estimated, above the limit of {max_dofs} DOF "
            "(memory); use a larger mesh size",
        )
    return _mesh_with_gmsh(design, h, max_dofs, msh_path, progress or (lambda s: None), threads)


def _mesh_with_gmsh(
    design: TelescopeDesign,
    h: float,
    max_dofs: int,
    msh_path: str | os.PathLike[str] | None,
    say: Progress,
    threads: int,
) -> TelescopeMesh:
    """:func:`mesh_telescope` once the input is checked: one gmsh session."""
    import gmsh

    own = not gmsh.isInitialized()
    if own:
        gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.Verbosity", 1)
        gmsh.model.add("hexiso_telescope")
        say("building geometry")
        faces = _build(gmsh, design, h)
        say("meshing")
        _generate(gmsh, h, threads)
        mesh = replicate_sector(_extract(gmsh, faces))
        ndof = 3 * (mesh.nodes.shape[0] + _count_edges(mesh.tets))
        if ndof > max_dofs:
            raise InputError(
                "mesh_size_mm",
                round(h * 1e3, 6),
                f"a coarser mesh: {ndof} DOF, above the limit of {max_dofs} DOF (memory)",
            )
        if msh_path is not None:
            _write_atomic(gmsh, Path(msh_path))
        return mesh
    except (InputError, MeshError):
        raise
    except Exception as exc:  # any gmsh/OCC failure
        raise MeshError(f"gmsh failed to build the telescope geometry: {exc}") from exc
    finally:
        if own:
            gmsh.finalize()
        else:
            gmsh.model.remove()


def _generate(gmsh: ModuleType, h: float, threads: int) -> None:
    """Mesh the model with linear tetrahedra of size at most ``h`` (m).

    The surface algorithms are tried in turn: Frontal-Delaunay, Delaunay, MeshAdapt.
    """
    gmsh.option.setNumber("General.NumThreads", max(1, int(threads)))
    gmsh.option.setNumber("Mesh.Algorithm3D", 1)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 1)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.MeshSizeMax", h)
    gmsh.option.setNumber("Mesh.Optimize", 1)
    errors = []
    for algorithm in (6, 5, 1):  # Frontal-Delaunay, Delaunay, MeshAdapt surfaces
        gmsh.option.setNumber("Mesh.Algorithm", algorithm)
        try:
            gmsh.model.mesh.generate(3)
            return
        except Exception as exc:
            errors.append(f"algorithm {algorithm}: {exc}")
            gmsh.model.mesh.clear()
    raise MeshError(
        f"gmsh could not mesh the telescope at mesh_size_mm = {h * 1e3:g}: " + "; ".join(errors)
    )


def replicate_sector(sector: TelescopeMesh, copies: int = 3, tol: float = 1e-9) -> TelescopeMesh:
    """The full mesh from the mesh of one sector, by rotation about z.

    Copies of the sector's nodes, tetrahedra, part ids and named faces are rotated by
    ``k 2 pi / copies`` (k = 0 .. copies - 1) and the coincident nodes on the cut planes
    and the axis are merged, so that the result maps onto itself under the rotation.

    Parameters
    ----------
    sector : TelescopeMesh
        The mesh of one sector, whose two cut planes are meshed periodically (the mesh
        of one is the rotated image of the other).
    copies : int
        Number of sectors in the full turn.
    tol : float
        Distance below which two nodes are one, m.

    Returns
    -------
    TelescopeMesh
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    n = sector.nodes.shape[0]
    blocks = []
    for k in range(copies):
        a = 2.0 * math.pi * k / copies
        c, s = math.cos(a), math.sin(a)
        R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        blocks.append(sector.nodes @ R.T)
    allp = np.concatenate(blocks)
    pairs = cKDTree(allp).query_pairs(tol, output_type="ndarray")
    N = allp.shape[0]
    g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(N, N))
    ncomp, label = connected_components(g, directed=False)
    # number the merged nodes in order of first appearance
    first = np.full(ncomp, N, dtype=np.int64)
    np.minimum.at(first, label, np.arange(N))
    order = np.argsort(first)
    new_of_comp = np.empty(ncomp, dtype=np.int64)
    new_of_comp[order] = np.arange(ncomp)
    renum = new_of_comp[label]
    nodes = allp[first[order]]
    tets = np.concatenate([renum[sector.tets + k * n] for k in range(copies)])
    merged = N - ncomp
    if copies > 1 and merged == 0:
        raise MeshError("the sector copies share no nodes: the cut planes do not match")
    surfaces = {
        name: np.concatenate([renum[tri + k * n] for k in range(copies)])
        for name, tri in sector.surfaces.items()
    }
    return TelescopeMesh(
        nodes=nodes,
        tets=tets,
        tet_part=np.tile(sector.tet_part, copies),
        part_names=sector.part_names,
        surfaces=surfaces,
    )


def _count_edges(tets: NDArray[np.int64]) -> int:
    e = np.concatenate(
        [tets[:, [i, j]] for i, j in ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))]
    )
    e.sort(axis=1)
    return int(np.unique(e, axis=0).shape[0])


def _write_atomic(gmsh: ModuleType, path: Path) -> None:
    """Write gmsh's model to ``path`` atomically (gmsh takes the format from the suffix)."""
    with atomic_path(path, suffix=path.suffix, notify=None) as tmp:
        gmsh.write(str(tmp))


def _build(gmsh: ModuleType, d: TelescopeDesign, h: float) -> dict[str, list[int]]:
    """Create and fragment the solids; define physical groups; set local mesh sizes."""
    occ = gmsh.model.occ
    solids = build_solids(occ, d)
    inputs: list[tuple[str, int]] = [(name, t) for name in PARTS for t in solids[name]]
    dimtags = [(3, t) for _, t in inputs]
    out, out_map = occ.fragment(dimtags[:1], dimtags[1:])
    occ.synchronize()
    owner: dict[int, str] = {}
    for (name, _), children in zip(inputs, out_map, strict=True):
        for dim, t in children:
            if dim == 3 and t not in owner:
                owner[t] = name
    all_vols = {t for dim, t in out if dim == 3}
    if set(owner) != all_vols:
        raise MeshError("geometry: fragmenting the parts left solids without a part")
    part_vols: dict[str, list[int]] = {name: [] for name in PARTS}
    for t, name in owner.items():
        part_vols[name].append(t)
    for i, name in enumerate(PARTS):
        if not part_vols[name]:
            raise MeshError(f"geometry: part {name} vanished when fragmenting")
        gmsh.model.addPhysicalGroup(3, part_vols[name], tag=i + 1, name=name)

    # named faces by their location
    faces = _classify_faces(gmsh, d, part_vols)
    for i, name in enumerate(SURFACES):
        if not faces[name]:
            raise MeshError(f"geometry: found no face for {name}")
        gmsh.model.addPhysicalGroup(2, faces[name], tag=100 + i, name=name)

    # local mesh sizes: smallest section of the parts that share a point
    sizes = part_mesh_sizes(d, h)
    point_size: dict[int, float] = {}
    for name, vols in part_vols.items():
        pts = gmsh.model.getBoundary([(3, v) for v in vols], combined=False, recursive=True)
        for dim, t in pts:
            if dim == 0:
                point_size[t] = min(point_size.get(t, h), sizes[name])
    for t, s in point_size.items():
        gmsh.model.mesh.setSize([(0, t)], s)
    set_periodic(gmsh)
    return faces


def _classify_faces(
    gmsh: ModuleType, d: TelescopeDesign, part_vols: dict[str, list[int]]
) -> dict[str, list[int]]:
    p = d.prescription
    tol = 1e-6

    def faces_of(part: str) -> list[int]:
        b = gmsh.model.getBoundary(
            [(3, v) for v in part_vols[part]], combined=False, oriented=False
        )
        return sorted({t for dim, t in b if dim == 2})

    def bbox(t: int) -> tuple[float, ...]:
        return tuple(gmsh.model.getBoundingBox(2, t))

    def flat_at(t: int, z: float) -> bool:
        b = bbox(t)
        return abs(b[2] - z) < tol and abs(b[5] - z) < tol

    res: dict[str, list[int]] = {name: [] for name in SURFACES}
    z1_lo = d.m1_vertex_z + float(
        conic_sag(0.5 * p.primary_hole_diameter, p.primary_radius, p.primary_conic)
    )
    z1_hi = d.m1_vertex_z + float(conic_sag(d.m1_outer_radius, p.primary_radius, p.primary_conic))
    for t in faces_of("primary_mirror"):
        b = bbox(t)
        if b[2] > z1_lo - 1e-4 and b[5] < z1_hi + 1e-4 and b[5] - b[2] > 0.5 * (z1_hi - z1_lo):
            res["m1_surface"].append(t)
    z2_hi = d.m2_vertex_z + float(
        conic_sag(d.m2_outer_radius, p.secondary_radius, p.secondary_conic)
    )
    for t in faces_of("secondary_mirror"):
        b = bbox(t)
        if (
            b[2] > d.m2_vertex_z - 1e-4
            and b[5] < z2_hi + 1e-4
            and b[5] - b[2] > 0.5 * (z2_hi - d.m2_vertex_z)
        ):
            res["m2_surface"].append(t)
    for t in faces_of("detector_assembly"):
        if flat_at(t, d.focal_plane_z):
            b = bbox(t)
            # the exposed face (it reaches the axis), not the legs' footprints
            if b[3] < d.detector_plate_radius + 1e-4 and b[0] < 1e-6:
                res["detector"].append(t)
        if flat_at(t, d.focal_plane_z - d.detector_plate_thickness):
            res["detector_back"].append(t)
    for t in faces_of("support_ring"):
        if flat_at(t, 0.0):
            res["interface"].append(t)
        b = bbox(t)
        if b[5] - b[2] > 0.5 * d.ring_height and b[3] > d.ring_outer_radius - 1e-4:
            res["support_ring_outer"].append(t)
    for t in faces_of("main_plate"):
        if flat_at(t, d.main_plate_bottom_z):
            res["main_plate_back"].append(t)
    for t in faces_of("support_frame"):
        if flat_at(t, d.top_ring_top_z):
            b = bbox(t)
            if b[3] > d.top_ring_inner_radius:
                res["top_ring_front"].append(t)
    return res


def _extract(gmsh: ModuleType, faces: dict[str, list[int]]) -> TelescopeMesh:
    tags, coords, _ = gmsh.model.mesh.getNodes()
    if len(tags) == 0:
        raise MeshError("gmsh produced an empty mesh")
    nodes_all = np.asarray(coords, dtype=float).reshape(-1, 3)
    index = np.full(int(np.max(tags)) + 1, -1, dtype=np.int64)
    index[np.asarray(tags, dtype=np.int64)] = np.arange(len(tags))
    tet_list, part_list = [], []
    for i, name in enumerate(PARTS):
        for v in gmsh.model.getEntitiesForPhysicalGroup(3, i + 1):
            types, _, enodes = gmsh.model.mesh.getElements(3, int(v))
            for et, en in zip(types, enodes, strict=True):
                if et != 4:
                    raise MeshError(f"unexpected element type {et} in part {name}")
                t = index[np.asarray(en, dtype=np.int64)].reshape(-1, 4)
                tet_list.append(t)
                part_list.append(np.full(t.shape[0], i, dtype=np.int64))
    if not tet_list:
        raise MeshError("gmsh produced no tetrahedra")
    tets = np.concatenate(tet_list)
    tet_part = np.concatenate(part_list)
    used = np.unique(tets)
    renum = np.full(nodes_all.shape[0], -1, dtype=np.int64)
    renum[used] = np.arange(used.size)
    surfaces: dict[str, NDArray[np.int64]] = {}
    for name, fl in faces.items():
        tri = []
        for f in fl:
            types, _, enodes = gmsh.model.mesh.getElements(2, f)
            for et, en in zip(types, enodes, strict=True):
                if et == 2:
                    tri.append(index[np.asarray(en, dtype=np.int64)].reshape(-1, 3))
        arr = renum[np.concatenate(tri)] if tri else np.zeros((0, 3), dtype=np.int64)
        if arr.size and arr.min() < 0:
            raise MeshError(f"surface {name} has nodes outside the solid mesh")
        surfaces[name] = arr
    return TelescopeMesh(
        nodes=nodes_all[used],
        tets=renum[tets],
        tet_part=tet_part,
        part_names=PARTS,
        surfaces=surfaces,
    )
