"""hexiso: hexapod vibration isolation design for space telescopes.

The public API is re-exported here; see the user guide for examples.
"""

from hexiso._version import __version__
from hexiso.core.geometry import Hexapod, SymmetricParameters, rotation_matrix
from hexiso.core.modal import DOF_NAMES, Modes, modes
from hexiso.core.payload import RigidPayload
from hexiso.errors import ConfigError, GeometryError, HexisoError, InputError
from hexiso.isolator.system import IsolationSystem

__all__ = [
    "DOF_NAMES",
    "ConfigError",
    "GeometryError",
    "Hexapod",
    "HexisoError",
    "InputError",
    "IsolationSystem",
    "Modes",
    "RigidPayload",
    "SymmetricParameters",
    "__version__",
    "modes",
    "rotation_matrix",
]
