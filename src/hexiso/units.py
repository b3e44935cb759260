"""Unit constants and conversions. SI inside the code; degrees and arcseconds at the edges."""

from __future__ import annotations

import math

__all__ = ["ARCSEC", "G0", "MILLI_G", "arcsec", "deg"]

#: Standard gravity, m/s^2.
G0 = 9.80665
#: One milli-g, m/s^2.
MILLI_G = 1e-3 * G0
#: One arcsecond, rad.
ARCSEC = math.pi / (180.0 * 3600.0)


def deg(value_deg: float) -> float:
    """Convert degrees to radians."""
    return math.radians(value_deg)


def arcsec(value_arcsec: float) -> float:
    """Convert arcseconds to radians."""
    return value_arcsec * ARCSEC
