"""What the wavefront error and the jitter do to the image: Strehl ratios and the jitter MTF.

- The **Strehl ratio of a wavefront error** of RMS ``w`` (its piston removed) at the
  wavelength ``lambda``, by the extended Marechal approximation:
  ``S = exp(-(2 pi w / lambda)^2)`` (good to a few per cent down to S = 0.3).
- The **Strehl loss of jitter**: a Gaussian line-of-sight jitter of RMS ``sigma`` per axis
  (rad, in object space) blurs the diffraction pattern of a circular aperture of diameter
  ``D``; with the Airy core taken as a Gaussian,
  ``S = 1 / (1 + (pi^2 / 2) (sigma D / lambda)^2)``. Against the numerical convolution of
  the Airy pattern with the Gaussian (tests/optics/test_image_quality.py) it is within
  1e-3 for ``sigma <= 0.1 lambda / D`` (4e-4 there) and 0.5 % high at ``0.2 lambda / D``.
- The **jitter MTF**: the same jitter multiplies the optical transfer function by the
  Gaussian's Fourier transform, ``exp(-2 pi^2 sigma^2 nu^2)`` at the angular frequency
  ``nu`` (cycles/rad; exact for Gaussian jitter); at the detector's Nyquist frequency
  ``nu_N = EFL / (2 p)`` for a pixel pitch ``p`` and the effective focal length EFL.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError

__all__ = [
    "OpticsSettings",
    "jitter_mtf",
    "jitter_strehl",
    "marechal_strehl",
    "nyquist_cycles_per_rad",
]

Array = NDArray[np.float64]


def _positive(name: str, v: float) -> float:
    if not (np.isfinite(v) and v > 0):
        raise InputError(name, v, "a number > 0")
    return float(v)


def marechal_strehl(wfe_rms_m: ArrayLike, wavelength_m: float) -> Array:
    """``exp(-(2 pi w / lambda)^2)``: the Strehl ratio of an RMS wavefront error.

    Parameters
    ----------
    wfe_rms_m : array_like
        RMS wavefront error, m.
    wavelength_m : float
        m.

    Examples
    --------
    Marechal's diffraction limit, lambda / 14 RMS (S = 0.8 by ``1 - (2 pi w / lambda)^2``):

    >>> round(float(marechal_strehl(550e-9 / 14, 550e-9)), 4)
    0.8176
    """
    lam = _positive("wavelength_m", wavelength_m)
    return np.asarray(np.exp(-((2 * np.pi * np.asarray(wfe_rms_m, float) / lam) ** 2)))


def jitter_strehl(sigma_rad: ArrayLike, diameter_m: float, wavelength_m: float) -> Array:
    """``1 / (1 + (pi^2 / 2) (sigma D / lambda)^2)``: the peak of the jittered Airy pattern
    over the still one (module docstring).

    Parameters
    ----------
    sigma_rad : array_like
        The jitter's RMS per axis, rad (object space).
    diameter_m : float
        The aperture's diameter D, m.
    wavelength_m : float
        m.

    Examples
    --------
    A jitter of a tenth of lambda / D costs 4.7 %:

    >>> round(float(jitter_strehl(0.1 * 500e-9 / 0.3, 0.3, 500e-9)), 4)
    0.953
    """
    D = _positive("diameter_m", diameter_m)
    lam = _positive("wavelength_m", wavelength_m)
    x = np.asarray(sigma_rad, float) * D / lam
    return np.asarray(1.0 / (1.0 + 0.5 * np.pi**2 * x**2))


def jitter_mtf(sigma_rad: ArrayLike, cycles_per_rad: ArrayLike) -> Array:
    """``exp(-2 pi^2 sigma^2 nu^2)``: the MTF of a Gaussian jitter of RMS ``sigma`` (rad,
    per axis) at the angular frequency ``nu`` (cycles/rad)."""
    s = np.asarray(sigma_rad, float)
    nu = np.asarray(cycles_per_rad, float)
    return np.asarray(np.exp(-2.0 * np.pi**2 * s**2 * nu**2))


def nyquist_cycles_per_rad(pixel_pitch_m: float, efl_m: float) -> float:
    """The detector's Nyquist frequency in object space, ``EFL / (2 p)``, cycles/rad."""
    return _positive("efl_m", efl_m) / (2.0 * _positive("pixel_pitch_m", pixel_pitch_m))


@dataclass(frozen=True)
class OpticsSettings:
    """What the image-quality figures are computed at (``[optics]``).

    Attributes
    ----------
    wavelength_m : float
        The wavelength of the Strehl ratios, m (550 nm).
    pixel_pitch_m : float
        The detector's pixel pitch, m (10 um): its Nyquist frequency is the jitter MTF's.
    zernike_terms : int
        Noll's Z_1 .. Z_terms fitted to each mirror (36).
    wfe_requirement_m : float or None
        The RMS wavefront error required (Z5 and up), m; None: no verdict.
    """

    wavelength_m: float = 550e-9
    pixel_pitch_m: float = 10e-6
    zernike_terms: int = 36
    wfe_requirement_m: float | None = None

    def __post_init__(self) -> None:
        _positive("optics.wavelength_nm", self.wavelength_m)
        _positive("optics.pixel_pitch_um", self.pixel_pitch_m)
        if not 4 <= self.zernike_terms <= 231:
            raise InputError("optics.zernike_terms", self.zernike_terms, "4 to 231 (n <= 20)")
        if self.wfe_requirement_m is not None:
            _positive("optics.wfe_requirement_nm", self.wfe_requirement_m)
