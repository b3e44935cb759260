"""The optics of a superelement file: the telescope's output rows, the jitter analysis.

A superelement file (docs/superelement.md) carries each optic's rigid-body motion as
output rows over the superelement's coordinates and the optical sensitivity, so the
line of sight of an imported model needs no surface fit:
``[dx, dy] = L_img @ rows @ x`` (note Eq. 19; docs/theory.md, sections 8 and 11).
For the built-in telescope the rows are the area-weighted rigid-body fits of its
surfaces (note Eqs. 16-18) applied to the Craig-Bampton recovery matrices, as
:func:`hexiso.optics.jitter.analysis_from_telescope` uses them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from hexiso.isolator.model import Isolator
from hexiso.optics.coupled import modal_damping_matrix
from hexiso.optics.jitter import (
    JitterAnalysis,
    JitterSettings,
    jitter_analysis,
    optic_vertices,
    surfaces_from_superelement,
)
from hexiso.optics.sensitivity import OPTICS, CassegrainOptics, first_order_sensitivity
from hexiso.structure.reduced import ImportedSuperelement, ReducedModel
from hexiso.structure.superelement import Superelement

if TYPE_CHECKING:
    from hexiso.structure.reduced import SurfaceRows
    from hexiso.telescope.design import TelescopeDesign

__all__ = [
    "analysis_from_imported",
    "sensitivity_columns",
    "telescope_output_rows",
    "telescope_reduced_model",
]

Array = NDArray[np.float64]

_DOF = ("Tx", "Ty", "Tz", "Rx", "Ry", "Rz")


def sensitivity_columns(optics: Sequence[str]) -> tuple[str, ...]:
    """The column labels ``optic.Tx ... optic.Rz`` of a sensitivity over ``optics``."""
    return tuple(f"{o}.{d}" for o in optics for d in _DOF)


def telescope_output_rows(superelement: Superelement, telescope_design: TelescopeDesign) -> Array:
    """The rigid-body motions of M1, M2 and the detector per superelement coordinate.

    Parameters
    ----------
    superelement : Superelement
        The telescope's Craig-Bampton reduction (node sets ``m1_surface``, ``m2_surface``,
        ``detector``).
    telescope_design : hexiso.telescope.TelescopeDesign
        For the vertices, about which each motion is fitted.

    Returns
    -------
    (18, 6 + n_modes) ndarray
        Rows x y z (m) rx ry rz (rad) of m1, m2, detector: the area-weighted fits of
        :meth:`hexiso.optics.coupled.OpticalSurface.fitted_motion_matrix`.
    """
    surfaces = surfaces_from_superelement(superelement, optic_vertices(telescope_design))
    return np.vstack([s.fitted_motion_matrix() for s in surfaces])


def telescope_reduced_model(
    superelement: Superelement,
    telescope_design: TelescopeDesign,
    *,
    modal_damping: float = 0.005,
    source: str = "hexiso built-in telescope",
) -> ReducedModel:
    """The built-in telescope's superelement as a superelement file holds it.

    Parameters
    ----------
    superelement : Superelement
        Its Craig-Bampton reduction.
    telescope_design : hexiso.telescope.TelescopeDesign
        For the vertices and the prescription.
    modal_damping : float
        Damping ratio of every fixed-interface mode (0.5 %, as the ``[jitter]`` default).
    source : str
        Where the model came from, in words.

    Returns
    -------
    ReducedModel
        Optics ``m1``, ``m2``, ``detector``; the sensitivity from the prescription.
    """
    p = telescope_design.prescription
    vertices = optic_vertices(telescope_design)
    return ReducedModel(
        stiffness=superelement.stiffness,
        mass=superelement.mass,
        outputs=telescope_output_rows(superelement, telescope_design),
        optics=OPTICS,
        sensitivity=first_order_sensitivity(CassegrainOptics.from_prescription(p)),
        modal_damping=np.full(superelement.n_modes, float(modal_damping)),
        prescription=p.without_aperture(),
        reference_points=np.array([vertices[o] for o in OPTICS]),
        cutoff_hz=superelement.cutoff_hz,
        source=source,
        surfaces=_mirror_rows(superelement, telescope_design),
    )


def _mirror_rows(superelement: Superelement, design: TelescopeDesign) -> tuple[SurfaceRows, ...]:
    """The built-in mirrors' surface nodes as a superelement file holds them."""
    from hexiso.optics.wfe import builtin_mirrors
    from hexiso.structure.reduced import SurfaceRows

    out = []
    for name, m in builtin_mirrors(design).items():
        s = m.node_set
        out.append(
            SurfaceRows(
                name, np.asarray(superelement.recovery[s]), np.asarray(superelement.coordinates[s]),
                np.asarray(superelement.weights[s]), np.asarray(m.vertex, float),
                m.radius_of_curvature, m.conic, m.outer_radius, m.pupil_sign,
            )
        )  # fmt: skip
    return tuple(out)


def analysis_from_imported(
    imported: ImportedSuperelement,
    isolators: Mapping[str, Isolator],
    settings: JitterSettings | None = None,
    *,
    modal_damping: float | None = None,
    hard_mount_height_m: float | None = None,
) -> JitterAnalysis:
    """The jitter analysis of an imported superelement on the isolators.

    Parameters
    ----------
    imported : ImportedSuperelement
        What :func:`hexiso.io.superelement.read_superelement_file` returns.
    isolators : mapping
        ``{configuration: Isolator}``.
    settings : JitterSettings, optional
        Its ``modal_damping`` is not used: the file's damping is.
    modal_damping : float, optional
        A damping ratio for every fixed-interface mode instead of the file's damping.
    hard_mount_height_m : float, optional
        The hard mount's height, m (:func:`hexiso.optics.jitter.jitter_analysis`).

    Returns
    -------
    JitterAnalysis
    """
    se = imported.superelement
    C = (
        imported.damping
        if modal_damping is None
        else modal_damping_matrix(6, se.modal_frequencies_hz, modal_damping)
    )
    return jitter_analysis(
        se,
        imported.los_output_matrix(),
        imported.sensitivity,
        imported.efl,
        isolators,
        settings,
        damping=C,
        sensitivity_columns=sensitivity_columns(imported.optics),
        hard_mount_height_m=hard_mount_height_m,
    )
