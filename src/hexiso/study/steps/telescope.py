"""Step ``telescope``: the built-in telescope FE model, its mass properties and modes."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hexiso.study.runner import Skipped, StepContext

__all__ = ["TelescopeResult", "telescope_step"]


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
    """

    model: Any
    mesh_size_mm: float
    mass_properties: Any
    part_masses: dict[str, float]
    clamped: Any
    free: Any
    payload: Any


def telescope_step(ctx: StepContext) -> TelescopeResult | Skipped:
    """Mesh and assemble the telescope, then its clamped and free-free modes.

    Skipped when the study's telescope is off (``study.telescope = false``).
    """
    s = ctx.settings
    design = ctx.inputs.telescope_design
    if not s.telescope or design is None:
        return Skipped("The telescope step is off (`study.telescope = false`).")
    from hexiso.telescope import build_telescope

    mesh_mm = s.telescope_mesh_size_mm
    mesh_m = None if mesh_mm is None else mesh_mm * 1e-3
    with ctx.timer("mesh and assembly"):
        model = build_telescope(design, mesh_m, progress=ctx.say)
    used_mm = (design.mesh_size if mesh_m is None else mesh_m) * 1e3
    with ctx.timer("mass properties"):
        mp = model.mass_properties()
    n = s.telescope_modes
    ctx.say(f"clamped-interface modes ({model.ndof} DOF)")
    with ctx.timer("clamped modes"):
        cm = model.clamped_modes(n, progress=ctx.say)
    ctx.say("free-free modes")
    with ctx.timer("free modes"):
        fm = model.free_modes(n + 6, progress=ctx.say)
    return TelescopeResult(
        model, used_mm, mp, dict(model.part_masses()), cm, fm, ctx.inputs.payload
    )
