"""Step ``telescope``: the built-in telescope FE model, its mass properties and modes."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from hexiso.study.step import Skipped, StepContext

if TYPE_CHECKING:
    from hexiso.core.payload import RigidPayload
    from hexiso.structure.model_checks import CheckReport
    from hexiso.structure.reduced import ImportedSuperelement
    from hexiso.structure.superelement import Superelement
    from hexiso.study.inputs import StudyInputs, StudySettings
    from hexiso.telescope.cached import CachedTelescope
    from hexiso.telescope.model import MassProperties, Modes, TelescopeModel

__all__ = ["ImportedTelescopeResult", "TelescopeResult", "telescope_step"]


@dataclass(frozen=True, eq=False)
class TelescopeResult:
    """The telescope FE model and its modes.

    Attributes
    ----------
    model : TelescopeModel
        The meshed and assembled model.
    mesh_size_mm : float
        The element size used, mm.
    mass_properties : MassProperties
        Mass (kg), centre of mass (m, in {P}) and inertia about it (kg m^2).
    part_masses : mapping of str to float
        Mass per part, kg.
    clamped : TelescopeModes
        Modes with the interface clamped (the "no isolator" case).
    free : TelescopeModes
        Free-free modes (six rigid-body modes first).
    payload : RigidPayload
        The payload of the study, the model is compared with.
    cached : CachedTelescope
        The model with its cache key (:func:`hexiso.telescope.cached.telescope_model`).
    superelement : Superelement or None
        The Craig-Bampton reduction (fixed-interface modes to 3 kHz), solved with the
        clamped modes (:func:`hexiso.telescope.cached.clamped_modes_and_superelement`).
    """

    model: TelescopeModel
    mesh_size_mm: float
    mass_properties: MassProperties
    part_masses: dict[str, float]
    clamped: Modes
    free: Modes
    payload: RigidPayload
    cached: CachedTelescope | None = None
    superelement: Superelement | None = None


@dataclass(frozen=True, eq=False)
class ImportedTelescopeResult:
    """The telescope of a superelement file (``[telescope] superelement``).

    Attributes
    ----------
    path : Path
        The file.
    imported : ImportedSuperelement
        Its model, checked, as a Craig-Bampton superelement with the boundary at O_P.
    checks : CheckReport
        The file's checks (docs/superelement.md).
    mass_properties : MassProperties
        The boundary's rigid body: mass (kg), CoM (m, in {P}), inertia (kg m^2).
    free_modes_hz : (6 + n_modes,) ndarray
        Free-free frequencies of the reduced model, Hz (six rigid-body modes first).
    payload : RigidPayload
        The payload of the study, the model is compared with.
    """

    path: Path
    imported: ImportedSuperelement
    checks: CheckReport
    mass_properties: MassProperties
    free_modes_hz: NDArray[np.float64]
    payload: RigidPayload

    @property
    def clamped_modes_hz(self) -> NDArray[np.float64]:
        """(n_modes,): the fixed-interface (clamped-interface) frequencies, Hz."""
        return self.imported.superelement.modal_frequencies_hz


def _imported_mass(imported: ImportedSuperelement) -> MassProperties:
    """The rigid body of an imported telescope's boundary: its MassProperties."""
    import numpy as np

    from hexiso.telescope.model import MassProperties

    p = imported.superelement.to_payload()
    return MassProperties(p.mass, np.asarray(p.center_of_mass), np.asarray(p.inertia))


def _mesh_size_m(settings: StudySettings) -> float | None:
    """The study's telescope element size, m (None: the design's)."""
    mesh_mm = settings.telescope_mesh_size_mm
    return None if mesh_mm is None else mesh_mm * 1e-3


def mass_properties_of(inputs: StudyInputs) -> MassProperties | None:
    """The telescope step's mass properties, as it computes them, for work ahead of the
    study (:mod:`hexiso.study.warmup`): an imported telescope's from its file, the
    built-in one's from its model, read from the model cache (waiting for the telescope
    step, which stores it as soon as it is assembled); None when the step is off.

    Parameters
    ----------
    inputs : StudyInputs

    Returns
    -------
    MassProperties or None
    """
    if not inputs.settings.telescope:
        return None
    if inputs.imported_telescope is not None:
        return _imported_mass(inputs.imported_telescope)
    if inputs.telescope_design is None:
        return None
    from hexiso.telescope.cached import telescope_model

    mesh_m = _mesh_size_m(inputs.settings)
    return telescope_model(
        inputs.telescope_design, mesh_m, inputs.model_cache
    ).model.mass_properties()


def _imported_step(
    ctx: StepContext, imported: ImportedSuperelement, path: Path
) -> ImportedTelescopeResult:
    """The telescope step on a superelement file: checks, mass properties, modes."""
    import numpy as np
    import scipy.linalg as sla

    from hexiso.structure.model_checks import check_reduced_model

    se = imported.superelement
    ctx.say(f"superelement {path}: {se.size} coordinates")
    with ctx.timer("superelement checks"):
        checks = check_reduced_model(imported.model)
    mp = _imported_mass(imported)
    with ctx.timer("free modes"):
        lam = sla.eigh(se.stiffness, se.mass, eigvals_only=True)
    free = np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi)
    return ImportedTelescopeResult(path, imported, checks, mp, free, ctx.inputs.payload)


def telescope_step(ctx: StepContext) -> TelescopeResult | ImportedTelescopeResult | Skipped:
    """Mesh and assemble the telescope, then its clamped and free-free modes.

    With ``[telescope] superelement = "FILE.h5"`` the file's model instead
    (:class:`ImportedTelescopeResult`). Skipped when the study's telescope is off
    (``study.telescope = false``).
    """
    s = ctx.settings
    imported, file = ctx.inputs.imported_telescope, ctx.inputs.telescope_file
    if s.telescope and imported is not None and file is not None:
        return _imported_step(ctx, imported, file)
    design = ctx.inputs.telescope_design
    if not s.telescope or design is None:
        return Skipped("The telescope step is off (`study.telescope = false`).")
    from hexiso.telescope.cached import (
        clamped_modes_and_superelement,
        telescope_model,
        telescope_modes,
    )

    mesh_m = _mesh_size_m(s)
    cache = ctx.inputs.model_cache
    with ctx.timer("mesh and assembly"):
        built = telescope_model(design, mesh_m, cache, progress=ctx.say)
    model = built.model
    used_mm = (design.mesh_size if mesh_m is None else mesh_m) * 1e3
    with ctx.timer("mass properties"):
        mp = model.mass_properties()
    n = s.telescope_modes
    cutoff = 3000.0  # the Craig-Bampton reduction's, Hz
    ctx.say(f"clamped-interface modes to 3 kHz ({model.ndof} DOF)")
    with ctx.timer("clamped modes and Craig-Bampton reduction"):
        reduction = clamped_modes_and_superelement(built, n, cache, cutoff, progress=ctx.say)
    cm, se = reduction.modes, reduction.superelement
    ctx.say("free-free modes")
    with ctx.timer("free modes"):
        # through the reduction's factorisation, from its Craig-Bampton approximations
        fm = telescope_modes(
            built,
            "free",
            n + 6,
            cache,
            progress=ctx.say,
            start_cutoff_hz=cutoff,
            fixed=reduction.fixed,
        )
        del reduction  # its factorisation
    return TelescopeResult(
        model, used_mm, mp, dict(model.part_masses()), cm, fm, ctx.inputs.payload, built, se
    )
