"""The closed loop of active struts: isolator poles, the optimal gain, the root locus
(docs/control.md).

With the same controller in every strut (:class:`hexiso.core.active.ActiveStrut`) the
loop is part of the struts' force law, so the closed loop of a coupled model (rigid
payload or flexible telescope, on a fixed base) is the state space of
:func:`hexiso.response.statespace.state_space`; its poles are the closed-loop poles.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from hexiso.core.active import ActiveStrut
from hexiso.core.struts import StrutModel
from hexiso.errors import InputError
from hexiso.response.grid import refine_maximum
from hexiso.response.statespace import state_space
from hexiso.structure.coupled import CoupledModel

__all__ = [
    "ISOLATOR_MODES",
    "GainChoice",
    "IsolationTrade",
    "LoopDesign",
    "damping_ratios",
    "isolation_trade",
    "isolator_poles",
    "loop_design",
    "max_min_damping",
    "optimal_gain",
    "peak_and_high",
    "root_locus",
    "with_struts",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

#: The isolator's pole pairs (the six rigid-body modes of the payload on the struts).
ISOLATOR_MODES = 6
#: Points of the coarse search of the optimal gain (log-spaced).
_GRID = 61


def damping_ratios(poles: CArray) -> Array:
    """``-Re s / |s|`` of each pole."""
    p = np.asarray(poles)
    return np.asarray(-p.real / np.abs(p))


def with_struts(model: CoupledModel, struts: StrutModel) -> CoupledModel:
    """``model`` on other struts (same geometry)."""
    if model.struts is None:
        raise InputError("model", model.mount, "an isolated model (on struts)")
    return replace(model, struts=struts)


def isolator_poles(
    model: CoupledModel, count: int = ISOLATOR_MODES, *, strict: bool = True
) -> CArray:
    """The ``count`` oscillating closed-loop poles of least modulus (upper half plane),
    rad/s: the isolator's pole pairs (the telescope's modes lie far above them).

    ``strict=False`` returns fewer when fewer oscillate (a mode damped past critical
    leaves the upper half plane), else that raises."""
    p = np.asarray(state_space(model, "relative-displacement").poles())
    osc = p[p.imag > 1e-9 * np.maximum(np.abs(p), 1e-300)]
    if osc.size < count and strict:
        raise InputError("struts", model.struts.describe() if model.struts else None,
                         f"{count} oscillating isolator modes")  # fmt: skip
    return np.asarray(osc[np.argsort(np.abs(osc))][:count])


def max_min_damping(
    damping_of: Callable[[float], float], low: float, high: float
) -> tuple[float, float]:
    """The gain in [low, high] that maximises ``damping_of(g)`` (the smallest damping
    ratio of the modes that matter): a log grid of :data:`_GRID` points, then a bounded
    search between the best point's neighbours. Returns (gain, damping)."""
    if not (0 < low < high and np.isfinite(high)):
        raise InputError("gain bounds", (low, high), "0 < low < high")
    g = np.geomspace(low, high, _GRID)
    d = np.array([damping_of(float(x)) for x in g])
    i = int(np.argmax(d))
    return refine_maximum(damping_of, g, i, float(d[i]))


@dataclass(frozen=True)
class GainChoice:
    """The gain that maximises the smallest damping ratio of the isolator modes.

    Attributes
    ----------
    gain : float
        rad/s (IFF), N s/m (DVF).
    damping_ratio : float
        The smallest damping ratio of the isolator modes there.
    poles : (6,) complex ndarray
        The isolator's closed-loop poles there, rad/s.
    """

    gain: float
    damping_ratio: float
    poles: CArray

    @property
    def frequencies_hz(self) -> Array:
        """``|s| / 2 pi`` of the isolator poles, Hz."""
        return np.asarray(np.abs(self.poles) / (2 * np.pi))

    @property
    def damping_ratios(self) -> Array:
        """``-Re s / |s|`` of the isolator poles."""
        return damping_ratios(self.poles)


def optimal_gain(model: CoupledModel, struts: ActiveStrut) -> GainChoice:
    """The gain of ``struts`` (IFF or DVF) that maximises the smallest damping ratio of
    the isolator modes of ``model`` on them.

    The search spans 1/100 of the lowest to 100 times the highest open-loop isolator
    frequency (rad/s) for IFF; for DVF the damping ``2 zeta k / w`` of the same range
    (N s/m).

    Examples
    --------
    The note's cubic hexapod with its reference payload on struts of 900 + 100 N/m
    (alpha = 0.1): the optimal IFF damps every isolator mode by more than 30 %.

    >>> from hexiso import Hexapod, RigidPayload
    >>> from hexiso.response import rigid_model
    >>> hexapod = Hexapod.symmetric(0.178, 0.178, 0.0, 120.0, 0.1259)
    >>> payload = RigidPayload(14.233, [0, 0, 0.03592], [0.19728, 0.19728, 0.20323])
    >>> struts = ActiveStrut(900.0, 100.0, law="iff")
    >>> choice = optimal_gain(rigid_model(hexapod, payload, struts), struts)
    >>> bool(choice.damping_ratio > 0.3)
    True
    """
    if struts.law == "transfer":
        raise InputError("control.gain", "optimal", "a gain of 'iff' or 'dvf' to optimise")
    passive = replace(struts, gain=0.0, law="dvf")  # the loop open: k_a + k_p, c_p
    w = np.abs(isolator_poles(with_struts(model, passive)))
    if struts.law == "iff":
        low, high = 0.01 * w.min(), 100.0 * w.max()
    else:
        k = float(np.min(struts.stiffness))
        low, high = 2 * 0.001 * k / w.max(), 2 * 2.0 * k / w.min()

    def damping_of(g: float) -> float:
        # a mode damped past critical no longer oscillates: it counts as 1
        p = isolator_poles(with_struts(model, struts.with_gain(g)), strict=False)
        return float(np.min(damping_ratios(p), initial=1.0))

    g, zeta = max_min_damping(damping_of, low, high)
    poles = isolator_poles(with_struts(model, struts.with_gain(g)), strict=False)
    return GainChoice(g, zeta, poles)


def root_locus(
    model: CoupledModel, struts: ActiveStrut, gains: Sequence[float] | NDArray[np.float64]
) -> list[CArray]:
    """The closed-loop poles (rad/s, every state) of ``model`` on ``struts`` at each gain."""
    return [
        np.asarray(state_space(with_struts(model, struts.with_gain(float(g))),
                               "relative-displacement").poles())
        for g in gains
    ]  # fmt: skip


@dataclass(frozen=True)
class IsolationTrade:
    """Peak against high-frequency transmissibility over a swept parameter.

    Attributes
    ----------
    values : (n,) ndarray
        The swept parameter (viscous damping, N s/m; or the loop gain).
    peak : (n,) ndarray
        The largest singular value of the 6x6 transmissibility about the isolator modes.
    high : (n,) ndarray
        Its value at ``factor`` times the first isolator mode.
    factor : float
    """

    values: Array
    peak: Array
    high: Array
    factor: float


def peak_and_high(
    model: CoupledModel, first_mode_hz: float, factor: float = 100.0
) -> tuple[float, float]:
    """(peak, high): the largest singular value of the transmissibility between a tenth
    of the first isolator mode and ``factor / 3`` times it (log grid, 1500 points), and
    at ``factor`` times it."""
    from hexiso.response.solve import transmissibility

    f = np.geomspace(0.1 * first_mode_hz, factor / 3 * first_mode_hz, 1500)
    T = transmissibility(model, np.r_[f, factor * first_mode_hz]).values
    s = np.linalg.svd(T, compute_uv=False)[:, 0]
    return float(np.max(s[:-1])), float(s[-1])


def isolation_trade(
    model: CoupledModel,
    struts: Sequence[StrutModel],
    values: Sequence[float] | NDArray[np.float64],
    first_mode_hz: float,
    factor: float = 100.0,
) -> IsolationTrade:
    """:func:`peak_and_high` of ``model`` on each of ``struts`` (labelled by ``values``),
    about the same ``first_mode_hz`` (the passive isolator's, Hz) for all."""
    pairs = [peak_and_high(with_struts(model, s), first_mode_hz, factor) for s in struts]
    return IsolationTrade(
        np.asarray(values, float), np.array([p for p, _ in pairs]), np.array([h for _, h in pairs]),
        factor,
    )  # fmt: skip


@dataclass(frozen=True, eq=False)
class LoopDesign:
    """The design picture of one active isolator (rigid payload): its root locus and
    the isolation trade against the viscous strut of the same stiffness.

    Attributes
    ----------
    gains : (200,) ndarray
        1/100 to 100 times the gain used (log), rad/s (IFF) or N s/m (DVF).
    loci : list of (n,) complex ndarray
        Every closed-loop pole at each gain, rad/s.
    radius_rad_s : float
        Three times the passive isolator's highest mode, rad/s (the plot's window).
    first_mode_hz : float
        The passive isolator's first mode (``k_a + k_p``, parallel damper), Hz.
    viscous, active : IsolationTrade
        The viscous strut's damping swept (zeta 0.05 % to 100 % of the first mode, 30
        values) and the loop's gain swept (every tenth of ``gains``).
    gain : float
        The gain used.
    """

    gains: Array
    loci: list[CArray]
    radius_rad_s: float
    first_mode_hz: float
    viscous: IsolationTrade
    active: IsolationTrade
    gain: float


def loop_design(model: CoupledModel) -> LoopDesign:
    """:class:`LoopDesign` of a rigid-payload ``model`` on IFF or DVF struts (gain > 0).

    Examples
    --------
    >>> from hexiso.core.geometry import Hexapod
    >>> from hexiso.core.payload import RigidPayload
    >>> from hexiso.response import rigid_model
    >>> hexapod = Hexapod.symmetric(0.178, 0.178, 0.0, 120.0, 0.1259)
    >>> payload = RigidPayload(14.233, (0.0, 0.0, 0.03592), (0.19728, 0.19728, 0.20323))
    >>> d = loop_design(rigid_model(hexapod, payload, ActiveStrut(639.0, 71.0, gain=19.0)))
    >>> round(d.first_mode_hz, 2), len(d.loci), d.viscous.values.size
    (1.0, 200, 30)
    """
    from hexiso.core.struts import SpringDamper

    struts = model.struts
    if not isinstance(struts, ActiveStrut) or struts.law == "transfer" or struts.gain <= 0:
        raise InputError("struts", model.struts, "IFF or DVF struts with a gain > 0")
    passive = with_struts(model, SpringDamper(struts.stiffness, struts.c_p))
    modes = passive.natural_frequencies_hz()
    f1 = float(modes[0])
    gains = np.geomspace(struts.gain / 100, struts.gain * 100, 200)
    loci = root_locus(model, struts, gains)
    k = float(np.min(struts.stiffness))
    c = np.geomspace(1e-3, 2.0, 30) * 2 * k / (2 * np.pi * f1)  # zeta 0.05 % to 100 %
    viscous = isolation_trade(passive, [SpringDamper(struts.stiffness, x) for x in c], c, f1)
    active = isolation_trade(model, [struts.with_gain(x) for x in gains[::10]], gains[::10], f1)
    radius = 3.0 * 2 * np.pi * float(modes[-1])
    return LoopDesign(gains, loci, radius, f1, viscous, active, struts.gain)
