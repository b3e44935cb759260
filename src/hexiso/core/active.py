"""Active and hybrid struts: decentralised feedback in each strut (docs/control.md).

Each strut is an actuator of stiffness ``k_a`` (extension ``u``) in series with a force
sensor, in parallel with a passive spring ``k_p`` and damper ``c_p``; the force in the
active branch is ``F_a = k_a (delta - u)``. The same controller acts in every strut:

- **IFF** (integral force feedback, Preumont's normalisation): ``u = K(s) F_a / k_a``,
  ``K(s) = g / (s + w_i)`` (``w_i = 0``: the pure integrator; g in rad/s), so that
  ``F_a = k_a delta (s + w_i) / (s + w_i + g)`` and the strut's impedance is

      z(s) = k_p + c_p s + k_a (s + w_i) / (s + w_i + g);

  for identical struts each isolator mode i (``w_i^2`` with ``k_a + k_p``) then obeys
  ``s^3 + g s^2 + w_i^2 s + g z_i^2 = 0`` (``w_i = 0``), ``z_i = w_i sqrt(alpha)``,
  ``alpha = k_p / (k_a + k_p)``.
- **transfer**: any SISO ``K(s) = num / den`` on the sensed force, ``u = K F_a / k_a``:
  ``z(s) = k_p + c_p s + k_a den / (den + num)`` (``num / (num + den)`` proper).
- **DVF** (direct velocity feedback on the relative velocity across the strut):
  ``u = -g delta' / k_a`` so that ``F_a = k_a delta + g delta'``:
  ``z(s) = k_a + k_p + (c_p + g) s`` (g in N s/m), each mode's damping
  ``zeta_i = g w_i / (2 k)`` with ``k = k_a + k_p`` for identical struts.

The state of a strut is the actuator's extension (IFF), the controller's states
(transfer) or none (DVF).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.struts import StrutForceLaw, StrutModel, StrutModelName, _laplace
from hexiso.errors import InputError

__all__ = ["CONTROL_LAWS", "DEMANDS", "ActiveStrut", "ControlLaw"]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

ControlLaw = Literal["iff", "dvf", "transfer"]
#: The ``[control] law`` values.
CONTROL_LAWS: tuple[str, ...] = ("iff", "dvf", "transfer")
#: What an active strut asks of its parts, each with its unit: the actuator's free
#: extension ``u`` (its stroke), the force it must block ``k_a u`` and the force sensor's
#: range ``F_a = k_a (delta - u)`` (:meth:`ActiveStrut.demand`).
DEMANDS: dict[str, str] = {
    "actuator_stroke": "m",
    "actuator_force": "N",
    "sensor_force": "N",
}


def _polynomial(name: str, value: object) -> Array:
    try:
        p = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise InputError(name, value, "a list of polynomial coefficients") from None
    if p.ndim != 1 or p.size == 0 or not np.all(np.isfinite(p)) or p[0] == 0:
        raise InputError(name, value, "finite coefficients, descending powers of s, leading != 0")
    return p


@dataclass(frozen=True, eq=False)
class ActiveStrut(StrutModel):
    """Six identical active struts with decentralised feedback (module docstring).

    Parameters
    ----------
    k_a : float or (6,) array_like
        Actuator stiffness, N/m (> 0).
    k_p : float or (6,) array_like
        Parallel stiffness, N/m (>= 0).
    c_p : float or (6,) array_like
        Parallel damping, N s/m (>= 0).
    law : {"iff", "dvf", "transfer"}
    gain : float
        g: rad/s (IFF), N s/m (DVF); the transfer law's gain is in its numerator (1).
    corner_hz : float
        ``w_i / 2 pi`` of IFF, Hz (0: the pure integrator).
    numerator, denominator : sequence of float
        ``K(s)`` of the transfer law, descending powers of s.

    Examples
    --------
    A strut of 1000 N/m (900 in the actuator, 100 in parallel) with IFF at 10 rad/s:
    static stiffness k_p (the integrator lets the actuator branch relax), high-frequency
    stiffness k_a + k_p.

    >>> s = ActiveStrut(900.0, 100.0, law="iff", gain=10.0)
    >>> float(s.static_stiffness[0]), round(float(abs(s.impedance(1e6j)[0, 0])), 3)
    (100.0, 1000.0)
    """

    k_a: Array
    k_p: Array = 0.0  # type: ignore[assignment]  # broadcast to (6,) on construction
    c_p: Array = 0.0  # type: ignore[assignment]
    law: ControlLaw = "iff"
    gain: float = 0.0
    corner_hz: float = 0.0
    numerator: tuple[float, ...] = (1.0,)
    denominator: tuple[float, ...] = (1.0,)

    name: ClassVar[StrutModelName] = "active"
    parameters: ClassVar[tuple[tuple[str, str, bool, str], ...]] = (
        ("k_a", "actuator_stiffness", False, "N/m"),
        ("k_p", "parallel_stiffness", True, "N/m"),
        ("c_p", "parallel_damping", True, "N s/m"),
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.law not in CONTROL_LAWS:
            raise InputError("control.law", self.law, "one of " + ", ".join(CONTROL_LAWS))
        for key in ("gain", "corner_hz"):
            x = getattr(self, key)
            if isinstance(x, bool) or not isinstance(x, int | float) or not np.isfinite(x) or x < 0:
                raise InputError(f"control.{key}", x, "a number >= 0")
            object.__setattr__(self, key, float(x))
        num = _polynomial("control.numerator", self.numerator)
        den = _polynomial("control.denominator", self.denominator)
        if self.law == "transfer" and num.size > den.size:
            raise InputError("control.numerator", list(num), "a proper K(s) (degree <= den's)")
        object.__setattr__(self, "numerator", tuple(float(x) for x in num))
        object.__setattr__(self, "denominator", tuple(float(x) for x in den))

    @property
    def stiffness(self) -> Array:
        """The passive axial stiffness ``k_a + k_p`` (the loop open), N/m."""
        return np.asarray(self.k_a + self.k_p)

    @property
    def alpha(self) -> Array:
        """``k_p / (k_a + k_p)``: (zero / pole)^2 of IFF, dimensionless."""
        return np.asarray(self.k_p / self.stiffness)

    def with_gain(self, gain: float) -> ActiveStrut:
        """The same struts with another gain."""
        from dataclasses import replace

        return replace(self, gain=float(gain))

    def scaled_to(self, stiffness: float, damping: float = 0.0) -> ActiveStrut:
        """The same loop (law, gain, corner, ``alpha``) on struts of another passive
        stiffness ``k_a + k_p`` (N/m) and parallel damper (N s/m)."""
        from dataclasses import replace

        k = float(stiffness)
        c = np.full(6, float(damping))
        return replace(self, k_a=(1 - self.alpha) * k, k_p=self.alpha * k, c_p=c)

    def demand(self, s: ArrayLike) -> dict[str, CArray]:
        """What the strut's parts do per unit elongation ``delta`` at ``s``: (N, 6)
        complex each, keyed by :data:`DEMANDS`: ``actuator_stroke`` ``u / delta`` (m/m),
        ``actuator_force`` ``k_a u / delta`` (N/m), ``sensor_force`` ``F_a / delta``
        (N/m); ``F_a = k_a (delta - u)``, so ``u + F_a / k_a = delta``.

        Examples
        --------
        Pure IFF: ``u / delta = g / (s + g)``, the actuator follows the elongation above
        the gain.

        >>> s = ActiveStrut(900.0, 100.0, law="iff", gain=10.0)
        >>> d = s.demand([10j])
        >>> complex(d["actuator_stroke"][0, 0]) == 10 / (10j + 10)
        True
        """
        sv = _laplace(s)
        ratio = self._active(sv)[:, None] * np.ones((1, 6))  # F_a / (k_a delta)
        if self.law == "dvf":
            ratio = ratio + self.gain * sv[:, None] / self.k_a[None, :]
        u = 1.0 - ratio
        return {
            "actuator_stroke": np.asarray(u, complex),
            "actuator_force": np.asarray(self.k_a[None, :] * u, complex),
            "sensor_force": np.asarray(self.k_a[None, :] * ratio, complex),
        }

    def _active(self, s: CArray) -> CArray:
        """``F_a / (k_a delta)`` at s: (N,) complex."""
        if self.law == "dvf":  # the velocity term is the actuator's: see impedance
            return np.ones(s.shape, complex)
        if self.law == "iff":
            if self.gain == 0:  # the loop open: the actuator branch is a spring
                return np.ones(s.shape, complex)
            wi = 2 * np.pi * self.corner_hz
            return np.asarray((s + wi) / (s + wi + self.gain))
        num, den = np.polyval(self.numerator, s), np.polyval(self.denominator, s)
        return np.asarray(den / (den + num))

    def impedance(self, s: ArrayLike) -> CArray:
        sv = _laplace(s)
        z = self.k_p[None, :] + sv[:, None] * self.c_p[None, :]
        z = z + self.k_a[None, :] * self._active(sv)[:, None]
        if self.law == "dvf":
            z = z + self.gain * sv[:, None]
        return np.asarray(z, complex)

    @property
    def static_stiffness(self) -> Array:
        return np.asarray(self.impedance(np.zeros(1))[0].real)

    @property
    def viscous_damping(self) -> Array:
        extra = self.gain if self.law == "dvf" else 0.0
        return np.asarray(self.c_p + extra)

    @property
    def is_dissipative(self) -> bool:
        return bool(self.gain > 0 or np.any(self.c_p > 0))

    def force_law(self) -> StrutForceLaw:
        """``f = (k_a + k_p) delta + c_p delta' - k_a u``, ``u`` the actuator's extension
        (IFF: ``u' = -(w_i + g) u + g delta``; transfer: ``u = num / (num + den) delta``
        in controllable canonical form, per strut)."""
        k = self.stiffness
        if self.law == "dvf":
            z6 = np.zeros((0, 6))
            return StrutForceLaw(k, self.c_p + self.gain, np.zeros((0, 0)), z6, z6.T.copy())
        if self.law == "iff":
            rate = 2 * np.pi * self.corner_hz + self.gain
            return StrutForceLaw(
                k, np.asarray(self.c_p), np.diag(np.full(6, -rate)), np.diag(np.full(6, self.gain)),
                np.diag(-self.k_a), tuple(f"actuator extension {i + 1}" for i in range(6)),
            )  # fmt: skip
        num = np.asarray(self.numerator, np.float64)
        A, B, C, D = _canonical(num, np.asarray(np.polyadd(num, self.denominator), np.float64))
        n = A.shape[0]
        eye = np.eye(6)
        return StrutForceLaw(
            np.asarray(k - self.k_a * D), np.asarray(self.c_p), np.asarray(np.kron(eye, A)),
            np.asarray(np.kron(eye, B)),
            -self.k_a[:, None] * np.kron(eye, C),
            tuple(f"controller {i + 1}.{j + 1}" for i in range(6) for j in range(n)),
        )  # fmt: skip

    def describe(self) -> str:
        words = {"iff": "integral force feedback", "dvf": "direct velocity feedback",
                 "transfer": "force feedback K(s)"}[self.law]  # fmt: skip
        unit = {"iff": "rad/s", "dvf": "N s/m", "transfer": ""}[self.law]
        gain = f", gain {self.gain:.4g} {unit}" if self.law != "transfer" else ""
        values = ", ".join(
            f"{sym} = {_text(getattr(self, attr))} {u}"
            for sym, attr, u in (
                ("k_a", "k_a", "N/m"),
                ("k_p", "k_p", "N/m"),
                ("c_p", "c_p", "N s/m"),
            )
        )
        return f"active struts ({words}{gain}): {values}"


def _text(a: Array) -> str:
    """One value when the six struts share it, else the six, 4 digits."""
    a = np.asarray(a, float)
    if np.all(a == a[0]):
        return f"{a[0]:.4g}"
    return "[" + ", ".join(f"{x:.4g}" for x in a) + "]"


def _canonical(num: Array, den: Array) -> tuple[Array, Array, Array, float]:
    """A, B (n, 1), C (1, n), D of ``num / den`` (proper, den monic after scaling),
    controllable canonical form."""
    num, den = num / den[0], den / den[0]
    n = den.size - 1
    num = np.r_[np.zeros(den.size - num.size), num]
    D = float(num[0])
    rest = num[1:] - D * den[1:]
    A = np.zeros((n, n))
    if n:
        A[0, :] = -den[1:]
        A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    if n:
        B[0, 0] = 1.0
    return A, B, np.asarray(rest[None, :], float), D
