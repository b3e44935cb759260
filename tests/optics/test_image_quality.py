"""The jitter's Strehl loss and MTF against the numerical convolution of an Airy pattern
with a Gaussian jitter (angles in units of lambda / D, a 0.01 grid over +-12)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.special import j1

from hexiso.errors import InputError
from hexiso.optics.image_quality import (
    jitter_mtf,
    jitter_strehl,
    marechal_strehl,
    nyquist_cycles_per_rad,
)

H, L = 0.01, 12.0  # grid step and half-width, lambda / D


@pytest.fixture(scope="module")
def airy() -> tuple[np.ndarray, np.ndarray]:
    x = np.arange(-L, L + H / 2, H)
    X, Y = np.meshgrid(x, x)
    u = np.pi * np.hypot(X, Y)
    with np.errstate(invalid="ignore", divide="ignore"):
        psf = np.where(u > 0, (2 * j1(u) / u) ** 2, 1.0)
    return x, psf


def _gaussian(sigma: float) -> np.ndarray:
    k = np.arange(-8 * sigma, 8 * sigma + H / 2, H)
    g = np.exp(-(k**2) / (2 * sigma**2))
    return g / g.sum()


@pytest.mark.parametrize("sigma", [0.01, 0.02, 0.05, 0.1])  # lambda / D
def test_the_strehl_loss_is_the_jittered_airy_peak(airy, sigma) -> None:
    x, psf = airy
    g = _gaussian(sigma)
    c, m = x.size // 2, g.size // 2
    peak = float(np.sum(psf[c - m : c + m + 1, c - m : c + m + 1] * np.outer(g, g)))
    lam, D = 500e-9, 0.3
    s = jitter_strehl(sigma * lam / D, D, lam)
    assert float(s) == pytest.approx(peak, rel=1e-3)


def test_the_jitter_mtf_is_the_ratio_of_the_transforms(airy) -> None:
    """The jittered pattern (the Airy pattern convolved, row then column, with the
    Gaussian) over the still one, in the Fourier domain below the cut-off (1 cycle per
    lambda / D)."""
    from scipy.ndimage import convolve1d

    x, psf = airy
    sigma = 0.15
    g = _gaussian(sigma)
    blurred = convolve1d(convolve1d(psf, g, axis=0, mode="constant"), g, axis=1, mode="constant")
    F0, F1 = np.fft.rfft2(psf), np.fft.rfft2(blurred)
    nu = np.fft.rfftfreq(x.size, H)  # cycles per lambda / D, along x (row 0)
    keep = (nu > 0) & (nu < 0.9)
    ratio = np.abs(F1[0, keep]) / np.abs(F0[0, keep])
    np.testing.assert_allclose(ratio, jitter_mtf(sigma, nu[keep]), rtol=1e-3)


def test_the_other_figures() -> None:
    # Marechal: exp(-(2 pi / 14)^2) at lambda / 14
    assert float(marechal_strehl(1.0 / 14.0, 1.0)) == pytest.approx(np.exp(-((np.pi / 7) ** 2)))
    # a 10 um pixel behind a 2 m focal length: Nyquist 1e5 cycles/rad
    assert nyquist_cycles_per_rad(10e-6, 2.0) == pytest.approx(1e5, rel=1e-15)
    with pytest.raises(InputError):
        jitter_strehl(1e-7, 0.0, 500e-9)
