"""The built-in Cassegrain telescope: geometry and mesh, FE model, optics prescription.

Heavy dependencies (gmsh, scikit-fem) are imported only by the functions that use them.
The ``[telescope]`` section of a design file is read by :mod:`hexiso.io.telescope`
(``load_design``, ``design_from_mapping``); this package reads no files. The named
variants (``parametric``, ``note``) are :data:`VARIANTS`; model updating is
:mod:`hexiso.telescope.tuning`.
"""

from hexiso.telescope.acceptance import (
    TELESCOPE_LIMITS,
    AcceptanceCheck,
    AcceptanceLimits,
    acceptance_checks,
)
from hexiso.telescope.design import (
    DEFAULT_VARIANT,
    VARIANTS,
    NonStructuralMass,
    TelescopeDesign,
    default_design,
    telescope_variant,
)
from hexiso.telescope.materials import MATERIALS, Material, get_material
from hexiso.telescope.model import (
    REFERENCE_PAYLOAD,
    MassProperties,
    Modes,
    TelescopeModel,
    build_telescope,
)
from hexiso.telescope.prescription import DEFAULT_PRESCRIPTION, CassegrainPrescription, conic_sag

__all__ = [
    "DEFAULT_PRESCRIPTION",
    "DEFAULT_VARIANT",
    "MATERIALS",
    "REFERENCE_PAYLOAD",
    "TELESCOPE_LIMITS",
    "VARIANTS",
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
    "telescope_variant",
]
