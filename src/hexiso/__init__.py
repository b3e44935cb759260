"""hexiso: hexapod vibration isolation design for space telescopes.

The public API is re-exported here; see the user guide for examples.
"""

from ._version import __version__
from .errors import ConfigError, GeometryError, HexisoError, InputError
from .geometry import Hexapod, SymmetricParameters, rotation_matrix
from .modal import DOF_NAMES, Modes, modes
from .payload import RigidPayload
from .system import IsolationSystem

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
