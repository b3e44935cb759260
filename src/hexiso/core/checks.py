"""Input checks shared by the core objects: finite numbers, positive numbers, arrays.

Each check returns the value as a float or a float array and raises an
:class:`hexiso.errors.InputError` that names the field, the value and what is accepted.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import InputError

__all__ = ["finite", "finite_array", "has_non_number", "positive"]

_NON_NUMBERS = (str, bytes, bool, np.bool_, np.str_, np.bytes_)


def has_non_number(value: object) -> bool:
    """Whether a value (a number or nested sequences of numbers) holds a bool or a string.

    NumPy converts ``True`` to 1.0 and ``"14"`` to 14.0; neither is a number here.
    """
    if isinstance(value, _NON_NUMBERS):
        return True
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "bUSV":
            return True
        return value.dtype.kind == "O" and any(has_non_number(v) for v in value.flat)
    if isinstance(value, list | tuple):
        return any(has_non_number(v) for v in value)
    return False


def finite(name: str, value: object, *, qualifier: str = "", unit: str = "") -> float:
    """A finite number (not a string or a bool), else an InputError naming it.

    Parameters
    ----------
    name : str
        The field name, for the message.
    value : object
        The value to check (anything: what is not a finite number is refused).
    qualifier : str, optional
        What else is accepted, for the message (e.g. ``" > 0"``).
    unit : str, optional
        The unit, for the message.

    Returns
    -------
    float
    """
    tail = qualifier + (f", {unit}" if unit else "")
    if isinstance(value, _NON_NUMBERS):
        raise InputError(name, value, "a number" + tail)
    try:
        x = float(value)  # type: ignore[arg-type]  # float() is the check: its errors below
    except (TypeError, ValueError, OverflowError):
        raise InputError(name, value, "a number" + tail) from None
    if not math.isfinite(x):
        raise InputError(name, value, "a finite number" + tail)
    return x


def positive(name: str, value: object, *, allow_zero: bool = False, unit: str = "") -> float:
    """A finite number > 0 (>= 0 with ``allow_zero``), else an InputError naming it.

    Parameters
    ----------
    name, value, unit
        As :func:`finite`.
    allow_zero : bool, optional
        Whether 0 is accepted.

    Returns
    -------
    float
    """
    qualifier = " >= 0" if allow_zero else " > 0"
    x = finite(name, value, qualifier=qualifier, unit=unit)
    if x < 0 or (x == 0 and not allow_zero):
        raise InputError(name, value, "a number" + qualifier + (f", {unit}" if unit else ""))
    return x


def finite_array(
    name: str, value: object, shape: tuple[int, ...], *, accepted: str | None = None
) -> NDArray[np.float64]:
    """A float array of the given shape with finite entries, else an InputError naming it.

    Parameters
    ----------
    name, value
        As :func:`finite` (``value`` array_like).
    shape : tuple of int
        The required shape.
    accepted : str, optional
        One message for every failure (default: a message per failure).

    Returns
    -------
    ndarray of the given shape
        A new array where ``value`` is not already a float array.
    """
    if has_non_number(value):
        raise InputError(name, value, accepted or f"an array of numbers of shape {shape}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise InputError(name, value, accepted or f"an array of numbers of shape {shape}") from None
    if arr.shape != shape:
        raise InputError(
            name, value, accepted or f"an array of shape {shape}, got shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise InputError(name, value, accepted or "finite numbers only (no nan or inf)")
    return arr
