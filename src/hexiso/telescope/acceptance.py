"""Acceptance checks of the telescope FE model against the payload it stands for.

The FE telescope replaces the rigid payload of the isolator design, so its mass
properties must match that payload's (docs/theory.md, section 6)
and its structure must be stiff enough to be seen as rigid by the isolator: a first
clamped-interface mode in a band well above the isolator's modes, and six free-free
rigid-body modes near 0 Hz. :func:`acceptance_checks` makes these checks once for the
``hexiso telescope`` command and the study.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hexiso.core.payload import RigidPayload
from hexiso.telescope.model import MassProperties, Modes

__all__ = ["TELESCOPE_LIMITS", "AcceptanceCheck", "AcceptanceLimits", "acceptance_checks"]


@dataclass(frozen=True)
class AcceptanceLimits:
    """The acceptance limits of the telescope model.

    Attributes
    ----------
    mass : float
        Largest relative difference of the mass, dimensionless.
    inertia : float
        Largest relative difference of each principal inertia about the CoM.
    com_height : float
        Largest difference of the CoM height above the interface, m.
    first_mode_hz : (float, float)
        The band of the first clamped-interface mode, Hz.
    rigid_mode_hz : float
        The six free-free rigid-body modes lie below it and the seventh mode above ten
        times it, Hz.
    """

    mass: float = 0.03
    inertia: float = 0.10
    com_height: float = 0.005
    first_mode_hz: tuple[float, float] = (150.0, 450.0)
    rigid_mode_hz: float = 1.0


#: The limits of the ``hexiso telescope`` command and of the study.
TELESCOPE_LIMITS = AcceptanceLimits()


@dataclass(frozen=True)
class AcceptanceCheck:
    """One acceptance check.

    Attributes
    ----------
    key : str
        Short name: ``mass``, ``inertia``, ``com_height``, ``first_mode``,
        ``first_mode_support_frame`` or ``six_rigid_modes``.
    name : str
        What is checked, with the limit.
    passed : bool
    detail : str
        The values compared.
    """

    key: str
    name: str
    passed: bool
    detail: str


def _pct(a: float, b: float) -> str:
    return f"{100.0 * (a / b - 1.0):+.2f} %"


def acceptance_checks(
    mass_properties: MassProperties,
    clamped: Modes,
    free: Modes,
    reference: RigidPayload,
    limits: AcceptanceLimits = TELESCOPE_LIMITS,
) -> tuple[AcceptanceCheck, ...]:
    """The acceptance checks of a telescope model.

    Parameters
    ----------
    mass_properties : MassProperties
        Of the FE model (mass kg, CoM in {P} m, inertia about the CoM kg m^2).
    clamped : Modes
        Clamped-interface modes (at least one).
    free : Modes
        Free-free modes with the interface tied to O_P (at least seven).
    reference : RigidPayload
        The payload the telescope stands for.
    limits : AcceptanceLimits, optional
        :data:`TELESCOPE_LIMITS` by default.

    Returns
    -------
    tuple of AcceptanceCheck
        In the order of :attr:`AcceptanceCheck.key`'s list.
    """
    mp, lim = mass_properties, limits
    m_fe, m_ref = float(mp.mass), float(reference.mass)
    I_fe, I_ref = np.diag(mp.inertia), np.diag(reference.inertia)
    h_fe, h_ref = float(mp.center_of_mass[2]), float(reference.com_height)
    f1 = float(clamped.frequencies_hz[0])
    lo, hi = lim.first_mode_hz
    part = clamped.dominant_parts[0]
    f_free = free.frequencies_hz
    rigid = lim.rigid_mode_hz
    return (
        AcceptanceCheck(
            "mass",
            f"telescope mass within {100 * lim.mass:g} % of the payload mass",
            bool(abs(m_fe / m_ref - 1) <= lim.mass),
            f"{m_fe:.3f} kg against {m_ref:.3f} kg ({_pct(m_fe, m_ref)})",
        ),
        AcceptanceCheck(
            "inertia",
            f"principal inertia within {100 * lim.inertia:g} % of the payload's",
            bool(np.all(np.abs(I_fe / I_ref - 1) <= lim.inertia)),
            ", ".join(_pct(a, b) for a, b in zip(I_fe, I_ref, strict=True)),
        ),
        AcceptanceCheck(
            "com_height",
            f"CoM height within {1e3 * lim.com_height:g} mm of the payload's",
            bool(abs(h_fe - h_ref) <= lim.com_height),
            f"{h_fe:.4f} m against {h_ref:.4f} m",
        ),
        AcceptanceCheck(
            "first_mode",
            f"first clamped mode between {lo:g} and {hi:g} Hz",
            bool(lo <= f1 <= hi),
            f"{f1:.1f} Hz",
        ),
        AcceptanceCheck(
            "first_mode_support_frame",
            "first clamped mode is a support-frame mode",
            part == "support_frame",
            f"largest strain energy in {part}",
        ),
        AcceptanceCheck(
            "six_rigid_modes",
            f"six free-free rigid-body modes below {rigid:g} Hz",
            bool(np.all(f_free[:6] < rigid) and f_free[6] > 10 * rigid),
            "rigid: " + ", ".join(f"{x:.2g}" for x in f_free[:6]) + f" Hz; next {f_free[6]:.1f} Hz",
        ),
    )
