"""VTU files (ParaView): the telescope's mesh, its parts and its mode shapes."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import InputError
from hexiso.infra.output import atomic_path
from hexiso.telescope.model import Modes, TelescopeModel

__all__ = ["write_vtu"]


def write_vtu(
    model: TelescopeModel,
    path: str | os.PathLike[str],
    modes: Modes | None = None,
    n_max: int = 30,
) -> Path:
    """Write a telescope's mesh, part ids and mode shapes to a VTU file (ParaView).

    The file is written atomically (:func:`hexiso.infra.output.atomic_path`): an existing
    file is replaced (the command line checks ``--vtu`` first).

    Parameters
    ----------
    model : TelescopeModel
    path : path-like
        Output ``.vtu`` file (not an existing folder).
    modes : Modes, optional
        Mode shapes to include (vertex displacements, m per sqrt(kg)), at most ``n_max``,
        each named ``<boundary>_mode_<nn>_<f>Hz``.
    n_max : int
        The most modes written.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InputError
        When ``path`` is an existing folder.
    """
    import meshio

    out = Path(path)
    if out.is_dir():
        raise InputError("vtu", str(out), "a file name (a folder of that name exists)")
    point_data: dict[str, NDArray[np.float64]] = {}
    if modes is not None:
        vd = model.assembly.vertex_dofs
        for j in range(min(n_max, modes.frequencies_hz.size)):
            key = f"{modes.boundary}_mode_{j + 1:02d}_{modes.frequencies_hz[j]:.1f}Hz"
            point_data[key] = modes.shapes[vd, j]
    mesh = model.mesh
    m = meshio.Mesh(
        mesh.nodes,
        [("tetra", mesh.tets)],
        point_data=point_data,
        cell_data={"part": [mesh.tet_part.astype(np.int32)]},
    )
    with atomic_path(out, notify=None) as tmp:
        meshio.write(tmp, m, file_format="vtu")
    return out
