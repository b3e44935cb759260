"""Built models through the model cache: the telescope (model, modes, superelement) and
the design searches.

:func:`telescope_model` meshes and assembles a telescope, or reads it from the cache
(:mod:`hexiso.infra.cache`) when one was built for the same inputs; :func:`telescope_modes`
and :func:`telescope_superelement` do the same for its clamped or free-free modes and its
Craig-Bampton reduction. A cached result is the stored arrays of the one built then, bit
for bit, so a study gives the same numbers from an empty or a filled cache.

The key of each entry holds every input that changes it: the telescope design (every
field, materials included), the element size, the number of modes or the reduction's
cut-off, the factorisation backend, and the versions of hexiso, numpy, scipy,
scikit-fem and gmsh. A design search (:func:`cached_optimize`) is keyed by every field
of its problem (payload, bounds, constraints, objective, samples and seed) and the
search effort, with the versions of hexiso, numpy and scipy.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from hexiso._version import __version__
from hexiso.infra.cache import Arrays, ModelCache

__all__ = [
    "CachedTelescope",
    "cached_optimize",
    "cached_search",
    "telescope_clamped_and_superelement",
    "telescope_key",
    "telescope_model",
    "telescope_modes",
    "telescope_superelement",
]

Progress = Callable[[str], None]


def _versions() -> dict[str, str]:
    """Versions of the libraries a built telescope depends on."""
    from importlib import metadata

    out = {"hexiso": __version__}
    for dist in ("numpy", "scipy", "scikit-fem", "gmsh"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "absent"
    return out


def _backend(solver: str) -> str:
    """The factorisation backend ``solver`` resolves to here."""
    from hexiso.core.eigen import auto_backend

    return auto_backend() if solver == "auto" else solver


def _jsonable(obj: Any) -> Any:
    """A JSON-ready image of a value: dataclasses field by field, arrays as lists (every
    float exactly, by its shortest repr); anything else by its repr."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {
            "type": type(obj).__name__,
            **{f.name: _jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)},
        }
    if isinstance(obj, np.ndarray):
        return {"dtype": str(obj.dtype), "shape": list(obj.shape), "data": obj.ravel().tolist()}
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    return repr(obj)


def telescope_key(design: Any, mesh_size: float | None) -> dict[str, Any]:
    """The cache key of a built telescope (JSON-ready).

    Parameters
    ----------
    design : TelescopeDesign
    mesh_size : float or None
        Element size, m (None: the design's).
    """
    h = design.mesh_size if mesh_size is None else float(mesh_size)
    return {
        "design": _jsonable(design),
        "mesh_size_m": float(h),
        "versions": _versions(),
    }


@dataclass(frozen=True, eq=False)
class CachedTelescope:
    """A telescope model with the key it is cached under.

    Attributes
    ----------
    model : TelescopeModel
    key : dict
        :func:`telescope_key`.
    from_cache : bool
        Whether it was read from the cache.
    seconds : float
        Time to build or read it, s.
    """

    model: Any
    key: dict[str, Any]
    from_cache: bool
    seconds: float


# ----------------------------------------------------------------------------- codecs
def _put_csr(out: Arrays, name: str, A: sp.spmatrix) -> None:
    C = sp.csr_matrix(A)
    out[f"{name}.data"] = C.data
    out[f"{name}.indices"] = C.indices
    out[f"{name}.indptr"] = C.indptr
    out[f"{name}.shape"] = np.asarray(C.shape, dtype=np.int64)


def _get_csr(a: Arrays, name: str) -> sp.csr_matrix:
    shape = tuple(int(n) for n in a[f"{name}.shape"])
    return sp.csr_matrix((a[f"{name}.data"], a[f"{name}.indices"], a[f"{name}.indptr"]), shape)


def _put_dict(out: Arrays, name: str, d: dict[str, NDArray[Any]]) -> None:
    out[f"{name}.names"] = np.asarray(list(d), dtype=str)
    for i, v in enumerate(d.values()):
        out[f"{name}.{i}"] = np.asarray(v)


def _get_dict(a: Arrays, name: str) -> dict[str, NDArray[Any]]:
    return {str(k): a[f"{name}.{i}"] for i, k in enumerate(a[f"{name}.names"])}


def _names(a: NDArray[Any]) -> tuple[str, ...]:
    return tuple(str(s) for s in a)


def model_arrays(model: Any) -> Arrays:
    """The arrays of a TelescopeModel (all but its design, the key's)."""
    m, asm = model.mesh, model.assembly
    out: Arrays = {
        "mesh.nodes": m.nodes,
        "mesh.tets": m.tets,
        "mesh.tet_part": m.tet_part,
        "mesh.part_names": np.asarray(m.part_names, dtype=str),
        "dof_coords": asm.dof_coords,
        "dof_component": asm.dof_component,
        "vertex_dofs": asm.vertex_dofs,
        "interface_dofs": model.interface_dofs,
        "interface_map": model.interface_map,
        "n_parts": np.asarray(len(asm.K_parts)),
    }
    _put_dict(out, "surfaces", m.surfaces)
    _put_dict(out, "node_sets", model.node_sets)
    _put_dict(out, "node_weights", model.node_weights)
    _put_csr(out, "K", asm.K)
    _put_csr(out, "M_structure", asm.M)
    _put_csr(out, "M", model.M)
    for i, Kp in enumerate(asm.K_parts):
        _put_csr(out, f"K_part{i}", Kp)
    return out


def model_from_arrays(design: Any, a: Arrays, seconds: float) -> Any:
    """The TelescopeModel of :func:`model_arrays` (its assembly without a basis)."""
    from hexiso.telescope.fem import Assembly
    from hexiso.telescope.geometry import TelescopeMesh
    from hexiso.telescope.model import TelescopeModel

    mesh = TelescopeMesh(
        a["mesh.nodes"],
        a["mesh.tets"],
        a["mesh.tet_part"],
        _names(a["mesh.part_names"]),
        _get_dict(a, "surfaces"),
    )
    parts = tuple(_get_csr(a, f"K_part{i}") for i in range(int(a["n_parts"])))
    asm = Assembly(
        None,
        _get_csr(a, "K"),
        _get_csr(a, "M_structure"),
        parts,
        a["dof_coords"],
        a["dof_component"],
        a["vertex_dofs"],
    )
    return TelescopeModel(
        design,
        mesh,
        asm,
        _get_csr(a, "M"),
        a["interface_dofs"],
        a["interface_map"],
        _get_dict(a, "node_sets"),
        _get_dict(a, "node_weights"),
        {"cache": seconds},
    )


def _modes_arrays(modes: Any) -> Arrays:
    out: Arrays = {
        "frequencies_hz": modes.frequencies_hz,
        "shapes": modes.shapes,
        "energy_fraction": modes.energy_fraction,
        "part_names": np.asarray(modes.part_names, dtype=str),
        "boundary": np.asarray(modes.boundary),
    }
    if modes.effective_mass is not None:
        out["effective_mass"] = modes.effective_mass
    return out


def _modes_from(a: Arrays) -> Any:
    from hexiso.telescope.model import Modes

    return Modes(
        a["frequencies_hz"],
        a["shapes"],
        a["energy_fraction"],
        _names(a["part_names"]),
        a.get("effective_mass"),
        str(a["boundary"]),
    )


def _superelement_arrays(se: Any) -> Arrays:
    out: Arrays = {
        "mass": se.mass,
        "stiffness": se.stiffness,
        "modal_frequencies_hz": se.modal_frequencies_hz,
        "cutoff_hz": np.asarray(se.cutoff_hz),
        "part_of_mode": np.asarray(se.part_of_mode, dtype=str),
    }
    _put_dict(out, "recovery", se.recovery)
    _put_dict(out, "coordinates", se.coordinates)
    _put_dict(out, "weights", se.weights)
    return out


def _superelement_from(a: Arrays) -> Any:
    from hexiso.structure.superelement import Superelement

    return Superelement(
        mass=a["mass"],
        stiffness=a["stiffness"],
        modal_frequencies_hz=a["modal_frequencies_hz"],
        recovery=_get_dict(a, "recovery"),
        coordinates=_get_dict(a, "coordinates"),
        weights=_get_dict(a, "weights"),
        cutoff_hz=float(a["cutoff_hz"]),
        part_of_mode=_names(a["part_of_mode"]),
    )


# ----------------------------------------------------------------------------- builders
def telescope_model(
    design: Any,
    mesh_size: float | None,
    cache: ModelCache,
    *,
    progress: Progress | None = None,
) -> CachedTelescope:
    """The meshed and assembled telescope, from the cache when it holds it.

    Parameters
    ----------
    design : TelescopeDesign
    mesh_size : float or None
        Element size, m (None: the design's).
    cache : ModelCache
        Where to look (:meth:`ModelCache.disabled` to always build).
    progress : callable, optional
        Status lines.

    Returns
    -------
    CachedTelescope
    """
    from hexiso.telescope import build_telescope

    key = telescope_key(design, mesh_size)
    t0 = time.perf_counter()
    found = cache.get("telescope", key)
    if found is not None:
        model = model_from_arrays(design, found, time.perf_counter() - t0)
        if progress is not None:
            progress(f"telescope model from the cache ({model.ndof} DOF)")
        return CachedTelescope(model, key, True, time.perf_counter() - t0)
    model = build_telescope(design, mesh_size, progress=progress)
    cache.put("telescope", key, model_arrays(model))
    return CachedTelescope(model, key, False, time.perf_counter() - t0)


def telescope_modes(
    telescope: CachedTelescope,
    boundary: str,
    n_modes: int,
    cache: ModelCache,
    *,
    solver: str = "auto",
    progress: Progress | None = None,
    start_cutoff_hz: float | None = None,
    fixed: Any = None,
) -> Any:
    """The clamped-interface or free-free modes of a telescope, from the cache if there.

    The free-free modes are those of :meth:`~hexiso.telescope.model.TelescopeModel.free_modes`
    (the rigid interface, its ``"deflated"`` method: the key says so).

    Parameters
    ----------
    telescope : CachedTelescope
    boundary : {"clamped", "free"}
    n_modes : int
        Number of modes (the free-free count includes the six rigid-body modes).
    cache : ModelCache
    solver : str
        See :func:`hexiso.core.eigen.factorize`.
    start_cutoff_hz : float, optional
        Free-free modes: start their solve from the Craig-Bampton approximations of the
        fixed-interface modes below this frequency, Hz (the key says so; the same modes
        to round-off as a random start, in fewer Lanczos blocks), through their
        factorisation (none of its own).
    fixed : tuple, optional
        That fixed-interface set, (f, Phi_i, factor) of
        :func:`hexiso.structure.superelement.fixed_interface_modes` at ``start_cutoff_hz``
        and ``solver``, when solved already (solved here otherwise: the same numbers,
        the solve is deterministic).

    Returns
    -------
    Modes
    """
    key: dict[str, Any] = {
        "telescope": telescope.key,
        "boundary": boundary,
        "n_modes": int(n_modes),
        "backend": _backend(solver),
    }
    if boundary != "clamped":
        key["method"] = "deflated"
        key["start_cutoff_hz"] = None if start_cutoff_hz is None else float(start_cutoff_hz)
    found = cache.get("modes", key)
    if found is not None:
        return _modes_from(found)
    model = telescope.model
    if boundary == "clamped":
        modes = model.clamped_modes(n_modes, solver=solver, progress=progress)
    elif start_cutoff_hz is None:
        modes = model.free_modes(n_modes, solver=solver, progress=progress)
    else:
        if fixed is None:
            from hexiso.structure.superelement import fixed_interface_modes

            fixed = fixed_interface_modes(model, start_cutoff_hz, solver=solver, progress=progress)
        modes = model.free_modes(n_modes, solver=solver, progress=progress, fixed=fixed)
    cache.put("modes", key, _modes_arrays(modes))
    return modes


def _superelement_key(telescope: CachedTelescope, cutoff_hz: float, solver: str) -> dict:
    return {"telescope": telescope.key, "cutoff_hz": float(cutoff_hz), "backend": _backend(solver)}


def telescope_clamped_and_superelement(
    telescope: CachedTelescope,
    n_modes: int,
    cache: ModelCache,
    cutoff_hz: float = 3000.0,
    *,
    solver: str = "auto",
    progress: Progress | None = None,
    return_fixed: bool = False,
) -> tuple[Any, ...]:
    """The first clamped-interface modes and the Craig-Bampton superelement from one
    eigen-solution (the fixed-interface modes below ``cutoff_hz``), from the cache if there.

    The clamped modes are the first ``n_modes`` of the reduction's fixed-interface set
    (one factorisation and one Lanczos run instead of two); they equal the modes of a
    separate ``n_modes`` solve to round-off (5e-16 relative in frequency at the quick
    mesh; the shapes of a degenerate pair may be another basis of their plane). When
    fewer than ``n_modes`` modes lie below the cut-off, the clamped modes are solved apart.

    Parameters
    ----------
    telescope : CachedTelescope
    n_modes : int
        Clamped-interface modes wanted.
    cache : ModelCache
    cutoff_hz : float
        The reduction's cut-off, Hz.
    solver : str
        See :func:`hexiso.core.eigen.factorize`.
    return_fixed : bool
        Also return the fixed-interface solution, (f, Phi_i, factor) of
        :func:`~hexiso.structure.superelement.fixed_interface_modes` (for the ``fixed`` of
        :func:`telescope_modes`), None when both came from the cache.

    Returns
    -------
    Modes, Superelement (and the tuple or None if asked)
    """
    from hexiso.structure.superelement import craig_bampton, fixed_interface_modes

    skey = _superelement_key(telescope, cutoff_hz, solver)
    mkey = {**skey, "boundary": "clamped", "n_modes": int(n_modes), "of": "fixed-interface set"}
    found_m, found_s = cache.get("modes", mkey), cache.get("superelement", skey)
    if found_m is not None and found_s is not None:
        if progress is not None:
            progress("clamped modes and Craig-Bampton superelement from the cache")
        out = (_modes_from(found_m), _superelement_from(found_s))
        return (*out, None) if return_fixed else out
    model = telescope.model
    fixed = fixed_interface_modes(model, cutoff_hz, solver=solver, progress=progress)
    f, v, _ = fixed
    if f.size >= n_modes:
        modes = model.clamped_modes_from(f[:n_modes], v[:, :n_modes])
    else:
        modes = model.clamped_modes(n_modes, solver=solver, progress=progress)
    if progress is not None:
        progress("Craig-Bampton reduction")
    se = craig_bampton(model, cutoff_hz, solver=solver, progress=progress, fixed=fixed)
    cache.put("modes", mkey, _modes_arrays(modes))
    cache.put("superelement", skey, _superelement_arrays(se))
    return (modes, se, fixed) if return_fixed else (modes, se)


def telescope_superelement(
    telescope: CachedTelescope | Any,
    cache: ModelCache,
    cutoff_hz: float = 3000.0,
    *,
    solver: str = "auto",
    progress: Progress | None = None,
) -> Any:
    """The Craig-Bampton reduction of a telescope, from the cache if there.

    See :meth:`hexiso.structure.superelement.Superelement.from_telescope`.

    Parameters
    ----------
    telescope : CachedTelescope or TelescopeModel
        A bare model is reduced without the cache.
    cache : ModelCache
    cutoff_hz : float
        Highest fixed-interface mode kept, Hz.
    solver : str
        See :func:`hexiso.core.eigen.factorize`.

    Returns
    -------
    Superelement
    """
    from hexiso.structure.superelement import Superelement

    if not isinstance(telescope, CachedTelescope):
        return Superelement.from_telescope(telescope, cutoff_hz, solver=solver, progress=progress)
    key = _superelement_key(telescope, cutoff_hz, solver)
    found = cache.get("superelement", key)
    if found is not None:
        if progress is not None:
            progress("Craig-Bampton superelement from the cache")
        return _superelement_from(found)
    se = Superelement.from_telescope(telescope.model, cutoff_hz, solver=solver, progress=progress)
    cache.put("superelement", key, _superelement_arrays(se))
    return se


# ----------------------------------------------------------------------------- searches
def _search_arrays(o: Any) -> Arrays:
    oset = dataclasses.asdict(o.optimal_set)
    return {
        "x": np.asarray(o.x, dtype=float),
        "kappa": np.asarray(o.kappa),
        "evaluations": np.asarray(o.evaluations, dtype=np.int64),
        "seconds": np.asarray(o.seconds),
        "certificate": np.asarray(o.certificate),
        "optimal_set": np.asarray(json.dumps(oset)),
    }


def _search_from(a: Arrays) -> Any:
    from hexiso.design.optset import OptimalSet
    from hexiso.design.solver import SearchOutcome

    d = json.loads(str(a["optimal_set"]))
    oset = OptimalSet(
        dimension=int(d["dimension"]),
        free=tuple(d["free"]),
        ranges={k: (float(v[0]), float(v[1])) for k, v in d["ranges"].items()},
        members=tuple(dict(m) for m in d["members"]),
        member_kappa=tuple(float(k) for k in d["member_kappa"]),
        points=int(d["points"]),
        tolerance=float(d["tolerance"]),
    )
    ev = tuple(int(n) for n in a["evaluations"])
    return SearchOutcome(
        a["x"],
        float(a["kappa"]),
        (ev[0], ev[1], ev[2]),
        float(a["seconds"]),
        float(a["certificate"]),
        oset,
    )


def cached_search(
    problem: Any, cache: ModelCache, *, refine_starts: int = 6, set_starts: int = 12
) -> Any:
    """:func:`hexiso.design.solver.search`, read from the cache when it holds it (and
    stored there when it ran).

    Parameters
    ----------
    problem : DesignProblem
    cache : ModelCache
    refine_starts, set_starts : int
        The search effort (see :func:`hexiso.design.optimize`).

    Returns
    -------
    SearchOutcome
    """
    from hexiso.design.solver import search

    versions = {k: v for k, v in _versions().items() if k in ("hexiso", "numpy", "scipy")}
    key = {
        "problem": _jsonable(problem),
        "refine_starts": int(refine_starts),
        "set_starts": int(set_starts),
        "versions": versions,
    }
    found = cache.get("search", key)
    if found is not None:
        return _search_from(found)
    outcome = search(problem, refine_starts=refine_starts, set_starts=set_starts)
    cache.put("search", key, _search_arrays(outcome))
    return outcome


def cached_optimize(
    problem: Any, cache: ModelCache, *, refine_starts: int = 6, set_starts: int = 12
) -> Any:
    """:func:`hexiso.design.optimize`, its search read from the cache when it holds it.

    The search (:func:`cached_search`, the costly part) is cached; the result is then
    re-evaluated at the optimum (:func:`hexiso.design.solver.finish`), so a cached and a
    computed result are equal field for field (``seconds`` is the search's own, when it
    ran).

    Parameters
    ----------
    problem : DesignProblem
    cache : ModelCache
    refine_starts, set_starts : int
        The search effort (see :func:`hexiso.design.optimize`).

    Returns
    -------
    DesignResult
    """
    from hexiso.design.solver import finish

    outcome = cached_search(problem, cache, refine_starts=refine_starts, set_starts=set_starts)
    return finish(problem, outcome)
