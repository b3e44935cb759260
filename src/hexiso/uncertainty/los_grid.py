"""The frequency grid of the line of sight per sample, converged on the nominal system.

The RMS line of sight is the trapezoid rule of its PSD over a grid (as
:meth:`hexiso.optics.jitter.JitterAnalysis.random`). Three things decide how fine that
grid must be:

- the coupled modes of the isolated telescope (the isolator modes, damped by the struts,
  and the telescope's flexible modes on it): a resonance of damping ratio zeta is a
  Lorentzian in ``t = (f / f_r - 1) / zeta``, uniform in ``arctan t``, so
  :data:`MODE_POINTS` points evenly spaced in ``arctan t`` over ``|t| <= MODE_SPAN``
  resolve it (the half-power bandwidth ``2 zeta f_r`` gets about a third of them);
- the corners of the base PSD (the illustrative one steps from nothing to 1 mg at 5 Hz):
  each table frequency is a grid point, so no interval straddles a step;
- the steep roll-off between them (the image motion per base acceleration falls as
  ``f^-4`` or faster): the log grid of ``points`` frequencies, then refined where it
  needs it.

:func:`los_grid` builds the first grid from the three, then bisects (geometric
midpoints) every interval whose trapezoid changes by more than its share of the
tolerance when it is halved, until the nominal RMS changes by less than ``rtol``
(relative, Richardson estimate) on halving every interval.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from hexiso.core.struts import StrutModel
from hexiso.optics.loadcases import frequency_grid

__all__ = ["MODE_POINTS", "MODE_SPAN", "RTOL", "coupled_modes", "los_grid"]

Array = NDArray[np.float64]

#: Points per coupled mode, evenly spaced in arctan((f / f_r - 1) / zeta) (odd: one on f_r).
MODE_POINTS = 21
#: How far the points of a mode reach, in units of zeta f_r on either side.
MODE_SPAN = 20.0
#: The smallest damping ratio a mode's points are spaced for.
MIN_ZETA = 1e-4
#: The relative error of the nominal RMS the grid is refined to.
RTOL = 1e-4
#: At most this many frequencies (the refinement stops there).
MAX_POINTS = 40_000


class CoupledModel(Protocol):
    """What :func:`coupled_modes` reads of a
    :class:`hexiso.structure.coupled.CoupledModel`."""

    @property
    def mass(self) -> Array:
        """M, (n, n)."""
        ...

    @property
    def damping(self) -> Array:
        """C, (n, n), the structure's own."""
        ...

    @property
    def strut_jacobian(self) -> Array | None:
        """J, (6, n)."""
        ...

    @property
    def struts(self) -> StrutModel | None:
        """The strut force law."""
        ...

    def static_stiffness_matrix(self) -> Array:
        """K + J^T diag(z(0)) J, (n, n)."""
        ...


def coupled_modes(model: CoupledModel) -> tuple[Array, Array]:
    """The coupled modes of an isolated model and estimates of their damping ratios.

    The undamped modes of ``M`` and ``K + J^T diag(z(0)) J`` (static strut stiffness);
    per mass-normalised mode ``phi`` at ``w``, the frequency corrected to first order by
    the strut stiffness at ``w`` (``w'^2 = w^2 + phi^T J^T diag(Re z(i w) - z(0)) J phi``)
    and ``zeta = phi^T (C + J^T diag(Im z(i w') / w') J) phi / (2 w')``.

    Returns
    -------
    frequencies_hz : (n,) ndarray
        Hz (the rigid modes of a model without stiffness left out).
    zeta : (n,) ndarray
        Damping ratios.
    """
    J, struts = model.strut_jacobian, model.struts
    if J is None or struts is None:
        return np.zeros(0), np.zeros(0)
    lam, phi = scipy.linalg.eigh(model.static_stiffness_matrix(), model.mass)
    keep = lam > 0
    w0 = np.sqrt(lam[keep])
    phi = phi[:, keep]
    Jp = J @ phi  # (6, n) strut elongation per mode
    k0 = struts.static_stiffness
    z = struts.impedance(1j * w0)  # (n, 6)
    w2 = w0**2 + np.einsum("in,ni->n", Jp**2, z.real - k0[None, :])
    w = np.sqrt(np.clip(w2, (0.1 * w0) ** 2, None))
    z = struts.impedance(1j * w)
    c = np.einsum("in,ij,jn->n", phi, model.damping, phi) + np.einsum(
        "in,ni->n", Jp**2, z.imag / w[:, None]
    )
    return np.asarray(w / (2 * np.pi)), np.asarray(np.abs(c) / (2 * w))


def _mode_points(frequencies_hz: Array, zeta: Array) -> list[Array]:
    u = np.linspace(-np.arctan(MODE_SPAN), np.arctan(MODE_SPAN), MODE_POINTS)
    t = np.tan(u)
    return [
        fr * (1.0 + max(float(z), MIN_ZETA) * t) for fr, z in zip(frequencies_hz, zeta, strict=True)
    ]


def _unique(f: Array) -> Array:
    f = np.unique(f)
    return f[np.r_[True, np.diff(f) > 1e-10 * f[1:]]]


def los_grid(
    fmin_hz: float,
    fmax_hz: float,
    points: int,
    model: CoupledModel,
    psd_frequencies_hz: Array,
    nominal_psd: Callable[[Array], Array],
    *,
    resonances_hz: Array | None = None,
    modal_damping: float = 0.005,
    rtol: float = RTOL,
) -> Array:
    """The grid of the RMS line of sight, refined until the nominal RMS is converged.

    Parameters
    ----------
    fmin_hz, fmax_hz : float
        The band, Hz.
    points : int
        Log-spaced frequencies of the first grid.
    model : CoupledModel
        The nominal isolated model (its coupled modes: :func:`coupled_modes`).
    psd_frequencies_hz : (T,) ndarray
        The base PSD's table frequencies, Hz (its corners; those in the band are kept).
    nominal_psd : callable
        ``f (N,) -> (N,)``: the nominal line-of-sight PSD at any frequencies (any unit).
    resonances_hz : (r,) ndarray, optional
        More resonances to refine as :func:`hexiso.optics.loadcases.frequency_grid`
        does (``modal_damping``).
    rtol : float
        The relative error of the nominal RMS to reach (module docstring).

    Returns
    -------
    (F,) ndarray
        Ascending, Hz, from ``fmin_hz`` to ``fmax_hz``.
    """
    res = np.zeros(0) if resonances_hz is None else resonances_hz
    fr, zeta = coupled_modes(model)
    tab = np.asarray(psd_frequencies_hz, float)
    f = np.concatenate(
        [
            frequency_grid(fmin_hz, fmax_hz, points, res, modal_damping),
            tab,
            *_mode_points(fr, zeta),
        ]
    )
    f = _unique(f[(f >= fmin_hz) & (f <= fmax_hz)])
    S = nominal_psd(f)
    tol = 2.0 * rtol  # on the variance
    while f.size < MAX_POINTS:
        mid = np.sqrt(f[:-1] * f[1:])
        Sm = nominal_psd(mid)
        df = np.diff(f)
        coarse = 0.5 * (S[:-1] + S[1:]) * df
        fine = 0.5 * (S[:-1] + Sm) * (mid - f[:-1]) + 0.5 * (Sm + S[1:]) * (f[1:] - mid)
        err = np.abs(fine - coarse) * 4.0 / 3.0  # Richardson: the error of the coarse one
        total = float(np.sum(fine))
        if total <= 0 or float(np.sum(err)) <= tol * total:
            break
        split = err > tol * total / err.size
        f = np.concatenate([f, mid[split]])
        S = np.concatenate([S, Sm[split]])
        order = np.argsort(f)
        f, S = f[order], S[order]
    return np.asarray(f)
