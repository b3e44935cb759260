"""A fast steering mirror (FSM) loop acting on the line of sight.

The note proposes an FSM for the low frequencies, where the isolator amplifies the
line-of-sight motion. hexiso models it as a feedback loop of given bandwidth that
measures the line of sight and steers it back: the residual is ``S(s) LOS(s)`` with the
loop's sensitivity function S.

- order 1: an integrator loop ``L(s) = w_c / s``, ``S(s) = s / (s + w_c)``;
- order 2: a double-integrator loop with a lead, ``S(s) = s^2 / (s^2 + 2 zeta w_c s
  + w_c^2)`` (zeta = 0.7), which rejects low-frequency drift faster (40 dB/decade).

``w_c = 2 pi f_c`` with f_c the bandwidth (the frequency where |S| = 1/sqrt(2) for
order 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.errors import InputError

__all__ = ["FastSteeringMirror"]

CArray = NDArray[np.complex128]


@dataclass(frozen=True)
class FastSteeringMirror:
    """An FSM correction loop.

    Attributes
    ----------
    bandwidth_hz : float
        Loop bandwidth f_c, Hz (> 0; default 5 Hz).
    order : int
        1 or 2 (see the module docstring).
    damping_ratio : float
        zeta of the order-2 loop.
    """

    bandwidth_hz: float = 5.0
    order: int = 1
    damping_ratio: float = 0.7

    def __post_init__(self) -> None:
        if not (np.isfinite(self.bandwidth_hz) and self.bandwidth_hz > 0):
            raise InputError("fsm_bandwidth_hz", self.bandwidth_hz, "a frequency > 0 Hz")
        if self.order not in (1, 2):
            raise InputError("fsm_order", self.order, "1 or 2")
        if not (np.isfinite(self.damping_ratio) and self.damping_ratio > 0):
            raise InputError("fsm_damping_ratio", self.damping_ratio, "a number > 0")

    def sensitivity(self, frequencies_hz: ArrayLike) -> CArray:
        """S(j 2 pi f): residual line of sight per uncorrected line of sight, (N,)."""
        s = 2j * np.pi * np.asarray(frequencies_hz, float)
        wc = 2 * np.pi * self.bandwidth_hz
        if self.order == 1:
            return np.asarray(s / (s + wc))
        return np.asarray(s**2 / (s**2 + 2 * self.damping_ratio * wc * s + wc**2))

    def apply(self, frequencies_hz: ArrayLike, response: ArrayLike) -> CArray:
        """The corrected response: S(f) times ``response`` (..., N), frequency last."""
        return np.asarray(np.asarray(response) * self.sensitivity(frequencies_hz))
