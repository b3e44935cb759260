"""The built telescope through the model cache: its model, modes and superelement.

:func:`telescope_model` meshes and assembles a telescope, or reads it from the model
cache (:mod:`hexiso.infra.cache`) when one was built for the same inputs;
:func:`telescope_modes` and :func:`telescope_superelement` do the same for its clamped or
free-free modes and its Craig-Bampton reduction, :func:`clamped_modes_and_superelement`
for both from one eigen-solution. A cached result is the stored arrays of the one built
then, bit for bit (each type's ``to_arrays`` and ``from_arrays``), so a study gives the
same numbers from an empty or a filled cache.

The key of each entry holds every input that changes it: the telescope design (every
field, materials included), the element size, the number of modes or the reduction's
cut-off, the factorisation backend, and the versions of hexiso, numpy, scipy,
scikit-fem and gmsh.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

from hexiso.infra.cache import ModelCache, jsonable, library_versions
from hexiso.structure.superelement import FixedInterfaceModes, Superelement
from hexiso.telescope.design import TelescopeDesign
from hexiso.telescope.model import Modes, TelescopeModel

__all__ = [
    "CachedTelescope",
    "ClampedReduction",
    "clamped_modes_and_superelement",
    "telescope_key",
    "telescope_model",
    "telescope_modes",
    "telescope_superelement",
]

Progress = Callable[[str], None]

#: The libraries a built telescope depends on (their versions are part of its key).
LIBRARIES = ("numpy", "scipy", "scikit-fem", "gmsh")


def _backend(solver: str) -> str:
    """The factorisation backend ``solver`` resolves to here."""
    from hexiso.core.eigen import auto_backend

    return auto_backend() if solver == "auto" else solver


def telescope_key(design: TelescopeDesign, mesh_size: float | None) -> dict[str, object]:
    """The cache key of a built telescope (JSON-ready).

    Parameters
    ----------
    design : TelescopeDesign
    mesh_size : float or None
        Element size, m (None: the design's).
    """
    h = design.mesh_size if mesh_size is None else float(mesh_size)
    return {
        "design": jsonable(design),
        "mesh_size_m": float(h),
        "versions": library_versions(*LIBRARIES),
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

    model: TelescopeModel
    key: dict[str, object]
    from_cache: bool
    seconds: float


@dataclass(frozen=True, eq=False)
class ClampedReduction:
    """The first clamped-interface modes and the Craig-Bampton superelement of one
    eigen-solution (:func:`clamped_modes_and_superelement`).

    Attributes
    ----------
    modes : Modes
        The clamped-interface modes.
    superelement : Superelement
    fixed : FixedInterfaceModes or None
        The fixed-interface solution they came from (for the ``fixed`` start of
        :func:`telescope_modes`); None when both were read from the cache.
    """

    modes: Modes
    superelement: Superelement
    fixed: FixedInterfaceModes | None


def telescope_model(
    design: TelescopeDesign,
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
    built = cache.get_or_build(
        "telescope",
        key,
        lambda: build_telescope(design, mesh_size, progress=progress),
        TelescopeModel.to_arrays,
        lambda a: TelescopeModel.from_arrays(a, design, time.perf_counter() - t0),
    )
    if built.from_cache and progress is not None:
        progress(f"telescope model from the cache ({built.value.ndof} DOF)")
    return CachedTelescope(built.value, key, built.from_cache, built.seconds)


def telescope_modes(
    telescope: CachedTelescope,
    boundary: Literal["clamped", "free"],
    n_modes: int,
    cache: ModelCache,
    *,
    solver: str = "auto",
    progress: Progress | None = None,
    start_cutoff_hz: float | None = None,
    fixed: FixedInterfaceModes | None = None,
) -> Modes:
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
    fixed : FixedInterfaceModes, optional
        That fixed-interface set (:func:`hexiso.structure.superelement.fixed_interface_modes`
        at ``start_cutoff_hz`` and ``solver``), when solved already (solved here
        otherwise: the same numbers, the solve is deterministic).

    Returns
    -------
    Modes
    """
    key: dict[str, object] = {
        "telescope": telescope.key,
        "boundary": boundary,
        "n_modes": int(n_modes),
        "backend": _backend(solver),
    }
    if boundary != "clamped":
        key["method"] = "deflated"
        key["start_cutoff_hz"] = None if start_cutoff_hz is None else float(start_cutoff_hz)
    model = telescope.model

    def build() -> Modes:
        if boundary == "clamped":
            return model.clamped_modes(n_modes, solver=solver, progress=progress)
        if start_cutoff_hz is None:
            return model.free_modes(n_modes, solver=solver, progress=progress)
        from hexiso.structure.superelement import fixed_interface_modes

        start = fixed
        if start is None:
            start = fixed_interface_modes(model, start_cutoff_hz, solver=solver, progress=progress)
        return model.free_modes(n_modes, solver=solver, progress=progress, fixed=start)

    return cache.get_or_build("modes", key, build, Modes.to_arrays, Modes.from_arrays).value


def _superelement_key(telescope: CachedTelescope, cutoff_hz: float, solver: str) -> dict:
    return {"telescope": telescope.key, "cutoff_hz": float(cutoff_hz), "backend": _backend(solver)}


def clamped_modes_and_superelement(
    telescope: CachedTelescope,
    n_modes: int,
    cache: ModelCache,
    cutoff_hz: float = 3000.0,
    *,
    solver: str = "auto",
    progress: Progress | None = None,
) -> ClampedReduction:
    """The first clamped-interface modes and the Craig-Bampton superelement from one
    eigen-solution (the fixed-interface modes below ``cutoff_hz``), from the cache if there.

    The clamped modes are the first ``n_modes`` of the reduction's fixed-interface set
    (one factorisation and one Lanczos run instead of two); they equal the modes of a
    separate ``n_modes`` solve to round-off (5e-16 relative in frequency at the quick
    mesh; the shapes of a degenerate pair may be another basis of their plane). When
    fewer than ``n_modes`` modes lie below the cut-off, the clamped modes are solved apart.
    The superelement is the entry :func:`telescope_superelement` reads.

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

    Returns
    -------
    ClampedReduction
    """
    skey = _superelement_key(telescope, cutoff_hz, solver)
    mkey = {**skey, "boundary": "clamped", "n_modes": int(n_modes), "of": "fixed-interface set"}

    def cached(count_miss: bool) -> ClampedReduction | None:
        modes = cache.read("modes", mkey, Modes.from_arrays, count_miss=count_miss)
        se = cache.read("superelement", skey, Superelement.from_arrays, count_miss=count_miss)
        return None if modes is None or se is None else ClampedReduction(modes, se, None)

    found = cached(True)
    if found is None:
        with cache.building("superelement", skey):  # another process may build it too
            found = cached(False)
            if found is None:
                model = telescope.model
                args = (model, n_modes, cache, mkey, skey, solver, progress, cutoff_hz)
                return _reduce_and_store(*args)
    if progress is not None:
        progress("clamped modes and Craig-Bampton superelement from the cache")
    return found


def _reduce_and_store(
    model: TelescopeModel,
    n_modes: int,
    cache: ModelCache,
    mkey: dict[str, object],
    skey: dict[str, object],
    solver: str,
    progress: Progress | None,
    cutoff_hz: float,
) -> ClampedReduction:
    """:func:`clamped_modes_and_superelement` built, and stored in the cache."""
    from hexiso.structure.superelement import craig_bampton, fixed_interface_modes

    fixed = fixed_interface_modes(model, cutoff_hz, solver=solver, progress=progress)
    f, v, _ = fixed
    if f.size >= n_modes:
        modes = model.clamped_modes_from(f[:n_modes], v[:, :n_modes])
    else:
        modes = model.clamped_modes(n_modes, solver=solver, progress=progress)
    if progress is not None:
        progress("Craig-Bampton reduction")
    se = craig_bampton(model, cutoff_hz, solver=solver, progress=progress, fixed=fixed)
    cache.put("modes", mkey, modes.to_arrays())
    cache.put("superelement", skey, se.to_arrays())
    return ClampedReduction(modes, se, fixed)


def telescope_superelement(
    telescope: CachedTelescope | TelescopeModel,
    cache: ModelCache,
    cutoff_hz: float = 3000.0,
    *,
    solver: str = "auto",
    progress: Progress | None = None,
) -> Superelement:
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
    if not isinstance(telescope, CachedTelescope):
        return Superelement.from_telescope(telescope, cutoff_hz, solver=solver, progress=progress)
    model = telescope.model
    built = cache.get_or_build(
        "superelement",
        _superelement_key(telescope, cutoff_hz, solver),
        lambda: Superelement.from_telescope(model, cutoff_hz, solver=solver, progress=progress),
        Superelement.to_arrays,
        Superelement.from_arrays,
    )
    if built.from_cache and progress is not None:
        progress("Craig-Bampton superelement from the cache")
    return built.value
