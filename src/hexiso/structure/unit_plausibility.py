"""Whether a reduced model's numbers fit the unit system it was declared in.

A consistent unit system scales every mass by one factor and every length by another
(mm-t-s against SI: 1e3 and 1e-3) and leaves the frequencies alone, so a model read in
the wrong system is a self-consistent model of another size: an mm-t-s file read as SI
is a thousandth of the mass and a thousand times the size. What betrays it are the
numbers that physics bounds whatever the model (docs/superelement.md, "Units"):

- the mean density of the mass's envelope, ``m / (4/3 pi R^3)`` with ``R = r sqrt(5/6)``
  and ``r = sqrt(trace(I_c) / m)`` the radius of gyration about the centre of mass: a
  uniform ball has the least polar moment of inertia for its mass and density, so this
  density is at most the densest material's (osmium);
- the product of the lowest elastic free-free frequency and the radius of gyration, a
  speed: for a solid ball it is about 0.27 of the material's longitudinal sound speed
  (a free-free bar: 0.20), and no structure is stiffer than a solid body of the stiffest
  material (diamond);
- the model's lengths (radius of gyration, the centre of mass's and the optics' distances
  from the interface point): within 100 m, as every length of the isolator.

:func:`model_scale` takes these numbers from a model in SI, :func:`assess_units` judges
them: ``"impossible"`` findings refuse the model, ``"unlikely"`` ones warn; and the unit
systems in which the model would be possible are named.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from hexiso.core.frames import mass_properties_from_matrix
from hexiso.structure.unit_systems import UNIT_SYSTEMS

__all__ = [
    "DIAMOND_SOUND_SPEED",
    "MAX_MODEL_LENGTH_M",
    "OSMIUM_DENSITY",
    "Finding",
    "ModelScale",
    "UnitsAssessment",
    "assess_units",
    "model_scale",
]

Array = NDArray[np.float64]
Severity = Literal["impossible", "unlikely"]

#: Density of osmium, the densest element, kg/m^3 (CRC Handbook of Chemistry and Physics:
#: 22.59 g/cm^3).
OSMIUM_DENSITY = 22_590.0
#: Longitudinal sound speed in diamond, the fastest of any solid, m/s (about 18 km/s).
DIAMOND_SOUND_SPEED = 18_000.0
#: Longest length of a model, m: as every length of the isolator
#: (:data:`hexiso.io.config.MAX_LENGTH_M`, 20 times the largest launcher fairing radius).
MAX_MODEL_LENGTH_M = 100.0
#: Envelope densities outside this range are unlikely, kg/m^3: below air at sea level
#: (1.2), above steel (7850); a telescope is glass, ceramics, light metals and empty
#: space (the bench of the tests: 106; the built-in telescope: about 500).
LIKELY_DENSITY = (1.0, 8_000.0)
#: Masses outside this range are unlikely, kg: below a tenth of a kilogram no optic needs
#: an isolator; above 100 t beyond any launcher's payload.
LIKELY_MASS = (0.1, 1e5)
#: Above this frequency times radius of gyration, m/s, a structure is as stiff as a solid
#: ball of beryllium or silicon carbide (0.27 c_L, c_L about 12 km/s): unlikely.
LIKELY_SPEED = 3_000.0


@dataclass(frozen=True)
class ModelScale:
    """The unit-bearing numbers of a model (SI).

    Attributes
    ----------
    mass_kg : float
    gyration_m : float
        Radius of gyration about the centre of mass, ``sqrt(trace(I_c) / m)``, m.
    lengths_m : dict of str to float
        Named distances from the interface point (``"centre of mass"``, ``"optic M2"``), m.
    first_elastic_hz : float or None
        The lowest elastic free-free frequency, Hz (None for a rigid model).
    """

    mass_kg: float
    gyration_m: float
    lengths_m: dict[str, float] = field(default_factory=dict)
    first_elastic_hz: float | None = None

    @property
    def density(self) -> float:
        """Mean density of the envelope ball (module docstring), kg/m^3."""
        radius = self.gyration_m * math.sqrt(5.0 / 6.0)
        return self.mass_kg / (4.0 / 3.0 * math.pi * radius**3)

    @property
    def speed(self) -> float | None:
        """Lowest elastic frequency times the radius of gyration, m/s."""
        if self.first_elastic_hz is None:
            return None
        return self.first_elastic_hz * self.gyration_m

    def read_as(self, mass_factor: float, length_factor: float) -> ModelScale:
        """The same file's numbers read with masses and lengths scaled by the factors."""
        return ModelScale(
            self.mass_kg * mass_factor,
            self.gyration_m * length_factor,
            {k: v * length_factor for k, v in self.lengths_m.items()},
            self.first_elastic_hz,
        )

    def text(self) -> str:
        """The numbers in words."""
        longest = max(self.lengths_m.items(), key=lambda kv: kv[1], default=("", 0.0))
        parts = [
            f"mass {self.mass_kg:.3g} kg",
            f"radius of gyration {self.gyration_m:.3g} m",
            f"envelope density {self.density:.3g} kg/m^3",
        ]
        if longest[0]:
            parts.append(f"{longest[0]} {longest[1]:.3g} m from the interface point")
        if self.speed is not None:
            parts.append(f"first elastic mode times radius of gyration {self.speed:.3g} m/s")
        return ", ".join(parts)


@dataclass(frozen=True)
class Finding:
    """One number outside its bounds: ``"impossible"`` or ``"unlikely"``, in words."""

    severity: Severity
    text: str


@dataclass(frozen=True)
class UnitsAssessment:
    """The units of a model judged (:func:`assess_units`).

    Attributes
    ----------
    units : str
        The declared unit system.
    scale : ModelScale
        The model's numbers read in it.
    findings : tuple of Finding
    possible : dict of str to ModelScale
        The other unit systems in which nothing is impossible, and the numbers read so.
    """

    units: str
    scale: ModelScale
    findings: tuple[Finding, ...]
    possible: dict[str, ModelScale]

    @property
    def impossible(self) -> tuple[Finding, ...]:
        return tuple(f for f in self.findings if f.severity == "impossible")

    @property
    def unlikely(self) -> tuple[Finding, ...]:
        return tuple(f for f in self.findings if f.severity == "unlikely")

    def suggestion(self) -> str:
        """``"the model reads as mm-t-s (mass 10.9 kg, ...)"``: the other systems in which
        the model is possible (for an impossible one) or plausible (for an unlikely one)."""
        wanted = self.possible
        if not self.impossible:
            wanted = {k: s for k, s in self.possible.items() if not _findings(s)}
        if not wanted:
            what = "possible" if self.impossible else "plausible"
            return f"no other unit system ({', '.join(UNIT_SYSTEMS)}) makes it {what}"
        return "; ".join(f"the model reads as {k} ({s.text()})" for k, s in wanted.items())


def _findings(s: ModelScale) -> list[Finding]:
    out = []
    rho = s.density
    if rho > OSMIUM_DENSITY:
        out.append(
            Finding(
                "impossible",
                f"envelope density {rho:.3g} kg/m^3, above osmium's {OSMIUM_DENSITY:g} "
                "(the densest material)",
            )
        )
    elif not LIKELY_DENSITY[0] <= rho <= LIKELY_DENSITY[1]:
        out.append(
            Finding(
                "unlikely",
                f"envelope density {rho:.3g} kg/m^3, outside {LIKELY_DENSITY[0]:g} to "
                f"{LIKELY_DENSITY[1]:g} (air to steel)",
            )
        )
    speed = s.speed
    if speed is not None and speed > DIAMOND_SOUND_SPEED:
        out.append(
            Finding(
                "impossible",
                f"first elastic mode {s.first_elastic_hz:.3g} Hz times radius of gyration "
                f"{s.gyration_m:.3g} m = {speed:.3g} m/s, above the sound speed of diamond "
                f"({DIAMOND_SOUND_SPEED:g} m/s; a solid ball gives 0.27 of its material's)",
            )
        )
    elif speed is not None and speed > LIKELY_SPEED:
        out.append(
            Finding(
                "unlikely",
                f"first elastic mode times radius of gyration {speed:.3g} m/s, above "
                f"{LIKELY_SPEED:g} m/s (a solid ball of beryllium)",
            )
        )
    far = {k: v for k, v in {"radius of gyration": s.gyration_m, **s.lengths_m}.items()}
    name, longest = max(far.items(), key=lambda kv: kv[1])
    if longest > MAX_MODEL_LENGTH_M:
        out.append(
            Finding(
                "impossible",
                f"{name} {longest:.3g} m, beyond {MAX_MODEL_LENGTH_M:g} m (20 times the "
                "largest launcher fairing radius)",
            )
        )
    if not LIKELY_MASS[0] <= s.mass_kg <= LIKELY_MASS[1]:
        out.append(
            Finding(
                "unlikely",
                f"mass {s.mass_kg:.3g} kg, outside {LIKELY_MASS[0]:g} to {LIKELY_MASS[1]:g} kg",
            )
        )
    return out


def assess_units(scale: ModelScale, units: str) -> UnitsAssessment:
    """Judge a model's numbers in its declared unit system (module docstring).

    Parameters
    ----------
    scale : ModelScale
        The model's numbers, converted to SI from ``units``.
    units : str
        The declared system, a name of
        :data:`~hexiso.structure.unit_systems.UNIT_SYSTEMS` (another name: no
        alternatives are tried).

    Returns
    -------
    UnitsAssessment
    """
    findings = tuple(_findings(scale))
    declared = UNIT_SYSTEMS.get(units)
    possible: dict[str, ModelScale] = {}
    if declared is not None and findings:
        seen = {(declared.mass, declared.length)}
        for name, u in UNIT_SYSTEMS.items():
            if (u.mass, u.length) in seen:
                continue
            seen.add((u.mass, u.length))
            other = scale.read_as(u.mass / declared.mass, u.length / declared.length)
            if not any(f.severity == "impossible" for f in _findings(other)):
                possible[name] = other
    return UnitsAssessment(units, scale, findings, possible)


def model_scale(
    rigid_mass: Array, arms: dict[str, Array], lam: Array | None = None
) -> ModelScale | None:
    """The numbers :func:`assess_units` judges.

    Parameters
    ----------
    rigid_mass : (6, 6) ndarray
        The rigid-body mass matrix about the interface point, SI.
    arms : dict of str to (3,) ndarray
        Each optic's lever arm from the interface point, m.
    lam : (n,) ndarray, optional
        The eigenvalues of (K, M), ascending, rad^2/s^2: the seventh is the first elastic
        mode's (when there are more than six and the six lowest are the rigid-body modes).

    Returns
    -------
    ModelScale or None
        None when the mass or the inertia about the centre of mass is not positive (the
        mass check fails then).
    """
    m, c, Ic = mass_properties_from_matrix(rigid_mass)
    if not m > 0:
        return None
    gyration = math.sqrt(max(float(np.trace(Ic)) / m, 0.0))
    if not gyration > 0:
        return None
    lengths = {"centre of mass": float(np.linalg.norm(c))}
    lengths |= {f"optic {k}": float(np.linalg.norm(v)) for k, v in arms.items()}
    f1 = None
    if lam is not None and lam.size > 6 and lam[6] > 0:
        f1 = math.sqrt(float(lam[6])) / (2 * math.pi)
    return ModelScale(m, gyration, lengths, f1)
