"""The built-in Cassegrain telescope: geometry and mesh, FE model, optics prescription.

Heavy dependencies (gmsh, scikit-fem) are imported only by the functions that use them.
The ``[telescope]`` section of a design file is read by :mod:`hexiso.io.telescope`
(``load_design``, ``design_from_mapping``); this package reads no files.
"""

from hexiso.telescope.acceptance import (
    TELESCOPE_LIMITS,
    AcceptanceCheck,
    AcceptanceLimits,
    acceptance_checks,
)
from hexiso.telescope.design import NonStructuralMass, TelescopeDesign, default_design
from hexiso.telescope.materials import MATERIALS, Material, get_material
from hexiso.telescope.model import (
    REFERENCE_PAYLOAD,
    MassProperties,
    Modes,
    TelescopeModel,
    build_telescope,
)
from hexiso.telescope.prescription import CassegrainPrescription, conic_sag

__all__ = [
    "MATERIALS",
    "REFERENCE_PAYLOAD",
    "TELESCOPE_LIMITS",
    "AcceptanceCheck",
    "AcceptanceLimits",
    "CassegrainPrescription",
    "MassProperties",
    "Material",
    "Modes",
    "NonStructuralMass",
    "TelescopeDesign",
    "TelescopeModel",
    "acceptance_checks",
    "build_telescope",
    "conic_sag",
    "default_design",
    "get_material",
]
