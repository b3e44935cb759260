"""Memory estimate of a telescope model, before any mesh is built.

The peak memory of building the telescope and computing its modes (meshing, assembly,
the sparse factorisation of the shift-invert eigensolver) grows with the number of P2
degrees of freedom. :func:`~hexiso.telescope.geometry.estimate_dofs` gives that number a
priori from the mesh size and the parts' dimensions; :data:`BYTES_PER_DOF` turns it into
bytes. It was measured as the peak resident memory of ``hexiso telescope --mesh-size H
--json`` (12 modes) divided by the estimated DOF count:

=========  ============  ==========  ==========  ==============
H, mm      estimated     actual DOF  peak RSS    bytes per
           DOF                       MB          estimated DOF
=========  ============  ==========  ==========  ==============
100        9,511         20,169      471         49,500
60         12,269        32,742      696         56,700
45         16,788        49,554      961         57,300
=========  ============  ==========  ==========  ==============

:data:`BYTES_PER_DOF` rounds the largest ratio up (the factorisation's fill-in grows
faster than the DOF count). :func:`check_memory` refuses a model whose estimate exceeds
:data:`MEMORY_LIMIT_BYTES` (16 GiB: two thirds of this 24 GiB class of machine, leaving
room for the rest of a study).
"""

from __future__ import annotations

from hexiso.errors import InputError
from hexiso.telescope.design import TelescopeDesign
from hexiso.telescope.geometry import estimate_dofs

__all__ = ["BYTES_PER_DOF", "MEMORY_LIMIT_BYTES", "check_memory", "estimate_memory"]

#: Peak bytes per estimated P2 DOF (measured, see the module docstring), B.
BYTES_PER_DOF = 60_000
#: Largest accepted memory estimate of a telescope model, B (16 GiB).
MEMORY_LIMIT_BYTES = 16 * 2**30

_GIB = 2**30


def estimate_memory(design: TelescopeDesign, mesh_size: float | None = None) -> int:
    """Peak memory of building and solving the telescope model, B (an estimate).

    Parameters
    ----------
    design : TelescopeDesign
        The telescope.
    mesh_size : float, optional
        Global element size, m (default ``design.mesh_size``); must be > 0 and finite.

    Returns
    -------
    int
        Bytes: :func:`~hexiso.telescope.geometry.estimate_dofs` times :data:`BYTES_PER_DOF`.
    """
    h = design.mesh_size if mesh_size is None else float(mesh_size)
    return int(estimate_dofs(design, h)) * BYTES_PER_DOF


def check_memory(
    design: TelescopeDesign,
    mesh_size: float | None = None,
    *,
    limit: int = MEMORY_LIMIT_BYTES,
    name: str = "mesh_size_mm",
) -> int:
    """Refuse a telescope model whose memory estimate exceeds ``limit``.

    Parameters
    ----------
    design : TelescopeDesign
    mesh_size : float, optional
        Global element size, m (default ``design.mesh_size``).
    limit : int
        Bytes (default 16 GiB).
    name : str
        The key or option named by the error (``--mesh-size``, ``study.mesh_size_mm``).

    Returns
    -------
    int
        The estimate, B.

    Raises
    ------
    InputError
        Naming ``name``, the mesh size in mm and the estimate in GiB.
    """
    h = design.mesh_size if mesh_size is None else float(mesh_size)
    need = estimate_memory(design, h)
    if need > limit:
        raise InputError(
            name,
            round(h * 1e3, 6),
            f"a coarser mesh: about {need / _GIB:.1f} GiB estimated at mesh_size_mm = "
            f"{h * 1e3:g} ({estimate_dofs(design, h)} DOF x {BYTES_PER_DOF} B), above the "
            f"limit of {limit / _GIB:g} GiB",
        )
    return need
