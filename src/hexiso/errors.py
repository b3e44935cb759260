"""The exception hierarchy of hexiso.

Every error that bad input can cause is a :class:`HexisoError`. Messages name the
offending field, the value received and what is accepted, so that the command line
can print them as they are (without a traceback) and exit with status 2.
"""

from __future__ import annotations

__all__ = [
    "ConfigError",
    "GeometryError",
    "HexisoError",
    "InputError",
    "MeshError",
    "OptimizationError",
]


class HexisoError(Exception):
    """Base class of every error raised by hexiso on bad input or an impossible task."""


class InputError(HexisoError, ValueError):
    """A value given to the API or in a design file is not acceptable.

    Parameters
    ----------
    field : str
        The name of the offending field (a design-file key or an argument name).
    value : object
        The value that was received.
    accepted : str
        What would have been accepted, in words.
    """

    def __init__(self, field: str, value: object, accepted: str) -> None:
        self.field = field
        self.value = value
        self.accepted = accepted
        super().__init__(f"{field} = {_show(value)}: {accepted}")


class ConfigError(InputError):
    """A design file is malformed: a missing or unknown key, a wrong type or value."""


class GeometryError(InputError):
    """A hexapod or telescope geometry is singular or cannot be built."""


class OptimizationError(HexisoError):
    """A design problem is ill-posed or infeasible."""


class MeshError(HexisoError):
    """The finite-element mesh could not be generated."""


def _show(value: object) -> str:
    """Short printable form of a value for an error message."""
    text = repr(value)
    if len(text) > 120:
        text = text[:117] + "..."
    return text
