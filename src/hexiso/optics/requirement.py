"""A value against an upper-bound requirement, in words: the verdict and its margin.

One phrase for the command line and the report: ``"meets with margin 3.2x"`` when the
value is at or below the requirement (the margin is requirement / value) and
``"fails by 12x"`` when it is above (value / requirement). The comparison is the one of
:meth:`hexiso.optics.jitter.RandomJitter.meets` (value <= requirement meets).
"""

from __future__ import annotations

import math

from hexiso.errors import InputError

__all__ = ["format_ratio", "requirement_verdict"]


def format_ratio(ratio: float) -> str:
    """A ratio >= 1 as ``"3.21x"`` (three significant digits), ``"1,234x"`` from 100 on,
    ``"1.23e+08x"`` from a million on, ``"infinite"`` for an infinite one."""
    if math.isinf(ratio):
        return "infinite"
    if ratio >= 1e6:
        return f"{ratio:.2e}x"
    return f"{ratio:,.0f}x" if ratio >= 100.0 else f"{ratio:.3g}x"


def requirement_verdict(value: float, requirement: float) -> str:
    """Whether ``value`` meets the upper bound ``requirement``, and by what factor.

    Parameters
    ----------
    value : float
        The achieved value, >= 0 (an RMS line of sight, arcsec).
    requirement : float
        The upper bound, > 0, in the same unit.

    Returns
    -------
    str
        ``"meets with margin R"``, R = requirement / value (``"infinite"`` for a zero
        value), or ``"fails by R"``, R = value / requirement; R formatted by
        :func:`format_ratio`.

    Raises
    ------
    InputError
        For a negative or non-finite value, or a requirement that is not > 0 and finite.

    Examples
    --------
    >>> requirement_verdict(0.002, 0.007)
    'meets with margin 3.5x'
    >>> requirement_verdict(0.07, 0.007)
    'fails by 10x'
    """
    if not (math.isfinite(requirement) and requirement > 0):
        raise InputError("requirement", requirement, "a finite number > 0")
    if not (math.isfinite(value) and value >= 0):
        raise InputError("value", value, "a finite number >= 0")
    if value <= requirement:
        margin = requirement / value if value > 0 else math.inf
        return f"meets with margin {format_ratio(margin)}"
    return f"fails by {format_ratio(value / requirement)}"
