"""Random response: base-acceleration PSDs, output PSD and RMS of a frequency response.

For uncorrelated inputs of PSD ``S_u,j`` the output PSD is
``S_y,i(f) = sum_j |H_ij(f)|^2 S_u,j(f)`` and the RMS its integral (trapezoid rule on
the grid) (docs/theory.md, sections 2-3).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.modal import DOF_NAMES
from hexiso.errors import ConfigError, InputError
from hexiso.response.frf import FrequencyResponse
from hexiso.response.grid import as_frequencies
from hexiso.units import MILLI_G

__all__ = [
    "MICROVIBRATION_FMIN_HZ",
    "BasePSD",
    "RandomResponse",
    "default_base_psd",
    "random_response",
]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class BasePSD:
    """A base-acceleration power spectral density per axis, uncorrelated axes.

    Attributes
    ----------
    frequencies_hz : (K,) ndarray
        Strictly increasing, > 0, Hz (K >= 2).
    values : (K, 6) ndarray
        PSD per axis [x, y, z, rx, ry, rz], (m/s^2)^2/Hz and (rad/s^2)^2/Hz, >= 0.

    Notes
    -----
    Between table points the PSD is interpolated linearly in log-log (straight lines
    on a log-log plot, as PSD specifications are drawn; linearly where a value is 0);
    outside the table it is 0 (see :meth:`covers`).

    Examples
    --------
    A flat 1e-6 (m/s^2)^2/Hz on every axis from 1 to 100 Hz, and the RMS acceleration
    it gives the reference payload on the note's cubic hexapod (k = 710 N/m,
    c = 2 N s/m struts):

    >>> import numpy as np
    >>> from hexiso import Hexapod, RigidPayload
    >>> from hexiso.core.struts import SpringDamper
    >>> from hexiso.response import frequency_grid, random_response, rigid_model
    >>> from hexiso.response import transmissibility
    >>> psd = BasePSD(np.array([1.0, 100.0]), np.full((2, 6), 1e-6))
    >>> print(psd.at([0.5, 10.0, 200.0])[:, 0])  # x; 0 outside the table
    [0.e+00 1.e-06 0.e+00]
    >>> psd.covers(1.0, 100.0), psd.covers(0.1, 100.0)
    (True, False)
    >>> hexapod = Hexapod.symmetric(0.178, 0.178, 0.0, 120.0, 0.1259)
    >>> payload = RigidPayload(14.233, [0, 0, 0.03592], [0.19728, 0.19728, 0.20323])
    >>> model = rigid_model(hexapod, payload, SpringDamper(710.0, 2.0))
    >>> T = transmissibility(model, frequency_grid(1.0, 100.0, 400))
    >>> print(np.round(random_response(T, psd).rms, 4))  # m/s^2, rad/s^2
    [0.0056 0.0056 0.0094 0.0477 0.0477 0.0094]
    """

    frequencies_hz: Array
    values: Array

    def __post_init__(self) -> None:
        f = np.asarray(self.frequencies_hz, dtype=float)
        v = np.asarray(self.values, dtype=float)
        if f.ndim != 1 or f.size < 2:
            raise InputError("psd.frequencies_hz", f.tolist(), "at least 2 frequencies, Hz")
        if not np.all(np.isfinite(f)) or np.any(f <= 0):
            raise InputError("psd.frequencies_hz", f.tolist(), "finite frequencies > 0, Hz")
        if np.any(np.diff(f) <= 0):
            i = int(np.argmax(np.diff(f) <= 0))
            raise InputError(
                "psd.frequencies_hz",
                f.tolist(),
                f"strictly increasing frequencies (entry {i + 2} = {f[i + 1]:g} Hz follows "
                f"{f[i]:g} Hz)",
            )
        if v.shape != (f.size, 6):
            raise InputError("psd.values", v.shape, f"a ({f.size}, 6) array")
        for j, name in enumerate(DOF_NAMES):
            col = v[:, j]
            if not np.all(np.isfinite(col)) or np.any(col < 0):
                raise InputError(
                    f"psd.{name}",
                    col.tolist(),
                    "finite PSD values >= 0, (m/s^2)^2/Hz or (rad/s^2)^2/Hz",
                )
        f.setflags(write=False)
        v.setflags(write=False)
        object.__setattr__(self, "frequencies_hz", f)
        object.__setattr__(self, "values", v)

    @classmethod
    def from_columns(
        cls, frequencies_hz: ArrayLike, columns: Mapping[str, ArrayLike], *, source: str = "psd"
    ) -> BasePSD:
        """From a frequency list and per-axis lists (missing axes are 0)."""
        f = np.asarray(frequencies_hz, dtype=float)
        v = np.zeros((f.size, 6))
        if not columns:
            raise InputError(f"{source}", "no axis", "at least one of " + ", ".join(DOF_NAMES))
        for name, col in columns.items():
            if name not in DOF_NAMES:
                raise InputError(f"{source}.{name}", col, "an axis: " + ", ".join(DOF_NAMES))
            try:
                arr = np.asarray(col, dtype=float)
            except (TypeError, ValueError):
                raise InputError(f"{source}.{name}", col, "a list of numbers") from None
            if arr.shape != f.shape:
                raise InputError(f"{source}.{name}", col, f"{f.size} values, one per frequency")
            v[:, DOF_NAMES.index(name)] = arr
        return cls(f, v)

    def at(self, frequencies_hz: ArrayLike) -> Array:
        """The PSD at other frequencies (log-log interpolation, 0 outside): (N, 6)."""
        f = as_frequencies(frequencies_hz)
        ft = self.frequencies_hz
        out = np.zeros((f.size, 6))
        inside = (f >= ft[0]) & (f <= ft[-1])
        fi = f[inside]
        if fi.size == 0:
            return out
        k = np.clip(np.searchsorted(ft, fi, side="right") - 1, 0, ft.size - 2)
        f0, f1 = ft[k], ft[k + 1]
        t = np.log(fi / f0) / np.log(f1 / f0)
        v0, v1 = self.values[k], self.values[k + 1]
        positive = (v0 > 0) & (v1 > 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            loglog = np.exp(
                np.log(np.where(positive, v0, 1.0)) * (1 - t[:, None])
                + np.log(np.where(positive, v1, 1.0)) * t[:, None]
            )
        lin = v0 + (v1 - v0) * ((fi - f0) / (f1 - f0))[:, None]
        out[inside] = np.where(positive, loglog, lin)
        return out

    def covers(self, fmin: float, fmax: float) -> bool:
        """Whether the table spans [fmin, fmax]."""
        return bool(self.frequencies_hz[0] <= fmin and self.frequencies_hz[-1] >= fmax)

    def require_covers(self, fmin: float, fmax: float, key: str = "psd.frequencies_hz") -> BasePSD:
        """This PSD, after checking that its table spans the analysis band.

        Parameters
        ----------
        fmin, fmax : float
            The analysis band, Hz.
        key : str
            The design-file key named in the error.

        Returns
        -------
        BasePSD
            ``self``.

        Raises
        ------
        ConfigError
            When the table does not cover [fmin, fmax] (outside it the PSD is 0).
        """
        if not self.covers(fmin, fmax):
            raise ConfigError(
                key,
                [float(self.frequencies_hz[0]), float(self.frequencies_hz[-1])],
                f"a table that covers the analysis range {fmin:g} to {fmax:g} Hz",
            )
        return self

    def as_dict(self) -> dict[str, Any]:
        """The ``[psd]`` section."""
        out: dict[str, Any] = {"frequencies_hz": self.frequencies_hz.tolist()}
        for j, name in enumerate(DOF_NAMES):
            if np.any(self.values[:, j]):
                out[name] = self.values[:, j].tolist()
        return out


@dataclass(frozen=True, eq=False)
class RandomResponse:
    """Random response to uncorrelated inputs: output PSD, RMS and cumulative RMS.

    Attributes
    ----------
    frequencies_hz : (N,) ndarray
        Hz.
    input_psd : (N, m) ndarray
        Input PSD on the grid ((m/s^2)^2/Hz, (rad/s^2)^2/Hz for base acceleration).
    output_psd : (N, p) ndarray
        ``sum_j |H_ij|^2 S_j``: output acceleration PSD (same units as the input for a
        motion transmissibility).
    rms : (p,) ndarray
        sqrt of the integral of ``output_psd`` over the grid (trapezoid).
    cumulative_rms : (N, p) ndarray
        The RMS accumulated from the lowest frequency up to each frequency.
    displacement_rms : (p,) ndarray
        RMS of ``output_psd / (2 pi f)^4`` (the displacement, m and rad, when the
        outputs are accelerations).
    input_rms : (m,) ndarray
        RMS of the input over the grid.
    output_labels, input_labels : tuple of str
    """

    frequencies_hz: Array
    input_psd: Array
    output_psd: Array
    rms: Array
    cumulative_rms: Array
    displacement_rms: Array
    input_rms: Array
    output_labels: tuple[str, ...] = DOF_NAMES
    input_labels: tuple[str, ...] = DOF_NAMES

    def as_dict(self, *, curves: bool = True) -> dict[str, Any]:
        """JSON-ready dictionary; ``curves`` adds the PSD and cumulative RMS per output
        as [output][frequency]."""
        out: dict[str, Any] = {
            "rms": dict(zip(self.output_labels, self.rms.tolist(), strict=True)),
            "displacement_rms": dict(
                zip(self.output_labels, self.displacement_rms.tolist(), strict=True)
            ),
            "input_rms": dict(zip(self.input_labels, self.input_rms.tolist(), strict=True)),
        }
        if curves:
            out["output_psd"] = self.output_psd.T.tolist()
            out["cumulative_rms"] = self.cumulative_rms.T.tolist()
        return out


def random_response(response: FrequencyResponse, psd: BasePSD | ArrayLike) -> RandomResponse:
    """Output PSD and RMS for uncorrelated inputs of given PSD.

    Parameters
    ----------
    response : FrequencyResponse
        H(f), (N, p, m).
    psd : BasePSD or (N, m) array_like
        The input PSD (interpolated onto the response's grid when a BasePSD).

    Returns
    -------
    RandomResponse

    Notes
    -----
    ``S_y,i(f) = sum_j |H_ij(f)|^2 S_u,j(f)``; RMS by the trapezoid rule on the grid,
    so the grid must resolve the resonance peaks (use a fine log grid).
    """
    f = response.frequencies_hz
    H = response.values
    if len(f) < 2 or np.any(np.diff(f) <= 0):
        raise InputError("frequencies_hz", "not increasing", "an increasing grid of >= 2 points")
    if isinstance(psd, BasePSD):
        S = psd.at(f)
    else:
        S = np.asarray(psd, dtype=float)
        if S.shape != (len(f), H.shape[2]):
            raise InputError("psd", S.shape, f"an array of shape ({len(f)}, {H.shape[2]})")
        if not np.all(np.isfinite(S)) or np.any(S < 0):
            raise InputError("psd", "negative or non-finite", "finite PSD values >= 0")
    import scipy.integrate  # here: about 0.2 s to import, and most commands never need it

    S_out = np.einsum("kij,kj->ki", np.abs(H) ** 2, S)
    cum = scipy.integrate.cumulative_trapezoid(S_out, f, axis=0, initial=0.0)
    w4 = (2 * np.pi * f) ** 4
    with np.errstate(divide="ignore", invalid="ignore"):
        disp = np.where(w4[:, None] > 0, S_out / w4[:, None], 0.0)
    return RandomResponse(
        frequencies_hz=f,
        input_psd=S,
        output_psd=S_out,
        rms=np.sqrt(cum[-1]),
        cumulative_rms=np.sqrt(cum),
        displacement_rms=np.sqrt(scipy.integrate.trapezoid(disp, f, axis=0)),
        input_rms=np.sqrt(scipy.integrate.trapezoid(S, f, axis=0)),
        output_labels=response.output_labels,
        input_labels=response.input_labels,
    )


#: Lower edge of the illustrative microvibration spectrum, Hz.
MICROVIBRATION_FMIN_HZ = 5.0


def default_base_psd(
    fmin_hz: float = 0.1, fmax_hz: float = 1000.0, *, start_hz: float = MICROVIBRATION_FMIN_HZ
) -> BasePSD:
    """An illustrative microvibration base-acceleration PSD.

    White from ``start_hz`` (:data:`MICROVIBRATION_FMIN_HZ`, 5 Hz, by default) to
    ``fmax_hz`` at 1 mg RMS per translation and 1e-6 rad/s^2 RMS per rotation (the
    amplitudes of note Table 3), and nothing below ``start_hz``: by default that band
    belongs to the attitude control and the fast steering mirror, not to the
    microvibration sources (reaction wheels, cryocoolers) an isolator is for. The note
    gives no spectrum; bring your own with a ``[psd]`` section.

    Parameters
    ----------
    fmin_hz, fmax_hz : float
        The range the table covers, Hz.
    start_hz : float
        Where the white band starts, Hz (clipped to ``fmin_hz``); ``start_hz = fmin_hz``
        spreads the same RMS over the whole range (the what-if of a spectrum that does
        not stop at 5 Hz).
    """
    lo = max(start_hz, fmin_hz)
    band = fmax_hz - lo
    if not lo < fmax_hz:
        raise InputError("start_hz", start_hz, f"a frequency below fmax_hz = {fmax_hz:g} Hz")
    if lo > fmin_hz:
        f = np.array([fmin_hz, lo * (1 - 1e-9), lo, fmax_hz])
        on = np.array([0.0, 0.0, 1.0, 1.0])
    else:
        f = np.array([fmin_hz, fmax_hz])
        on = np.ones(2)
    values = np.column_stack([on * MILLI_G**2 / band] * 3 + [on * (1e-6) ** 2 / band] * 3)
    return BasePSD(f, values)
