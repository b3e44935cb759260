"""Numbers as text: round-off noise printed as 0, no ``-0.000``.

Shared by the report's tables and the command line's output.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["format_value", "noise_to_zero", "unsigned_zero"]


def noise_to_zero(A: ArrayLike, rtol: float = 1e-10) -> np.ndarray:
    """A matrix with the entries below ``rtol`` times its largest magnitude set to 0.

    Parameters
    ----------
    A : array_like
        Any shape; the round-off noise of a computed matrix prints as 0.
    rtol : float
        Relative threshold.

    Returns
    -------
    ndarray
        Same shape, float.
    """
    arr = np.asarray(A, dtype=float)
    scale = float(np.max(np.abs(arr))) if arr.size else 0.0
    return np.where(np.abs(arr) <= rtol * scale, 0.0, arr)


def unsigned_zero(text: str) -> str:
    """A formatted number without the minus sign of a value that rounds to zero.

    ``"-0.000"`` becomes ``"0.000"``; a padded field keeps its width (``"  -0.0"``
    becomes ``"   0.0"``). Any other text is returned as it is.
    """
    core = text.strip()
    if not core.startswith("-"):
        return text
    try:
        if float(core) != 0.0:
            return text
    except ValueError:
        return text
    i = text.index("-")
    return text[:i] + (" " if text != core else "") + text[i + 1 :]


def format_value(fmt: str, value: float) -> str:
    """``fmt.format(value)`` without the sign of a value that rounds to zero (no ``-0.000``)."""
    return unsigned_zero(fmt.format(value))
