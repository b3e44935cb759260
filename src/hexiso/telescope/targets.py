"""Targets of model updating: what a fit varies and what it measures on the FE model.

:class:`TuningParameter` is a numeric field of
:class:`~hexiso.telescope.design.TelescopeDesign` with bounds, named by its ``[telescope]``
key in the design file's units; :class:`TuningTarget` a value of the model with the
tolerance that weighs its residual: mass, centre of mass, principal inertia about it
(from :meth:`~hexiso.telescope.model.TelescopeModel.mass_properties`) or a
clamped-interface natural frequency (from
:meth:`~hexiso.telescope.model.TelescopeModel.clamped_modes`). A frequency target names
the n-th clamped mode, or a mode by its shape: the first one whose largest strain-energy
share is in a part and/or whose largest share of effective mass is in a direction group
(:data:`DIRECTIONS`), so that it follows its mode when modes swap order.
:func:`evaluate_targets` measures them on a model. The fit is :mod:`hexiso.telescope.tuning`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import InputError
from hexiso.telescope.design import PARTS, TelescopeDesign, file_key, numeric_fields
from hexiso.telescope.design import file_unit_factor as _factor

if TYPE_CHECKING:
    from hexiso.telescope.model import Modes, TelescopeModel

__all__ = [
    "DIRECTIONS",
    "MAX_TUNING_MODES",
    "QUANTITIES",
    "TuningParameter",
    "TuningTarget",
    "evaluate_targets",
    "mode_directions",
    "tunable_keys",
]

#: The quantities a target can fix, with their SI unit: mass, centre of mass in {P} (x,
#: y, z), CoM height above the interface plane, principal inertia about the CoM (the
#: diagonal in {P}'s axes), a clamped-interface natural frequency.
QUANTITIES: dict[str, str] = {
    "mass": "kg",
    "com_x": "m",
    "com_y": "m",
    "com_z": "m",
    "com_height": "m",
    "inertia_xx": "kg m^2",
    "inertia_yy": "kg m^2",
    "inertia_zz": "kg m^2",
    "frequency": "Hz",
}
#: The direction groups of a mode (by its largest share of effective mass about O_P,
#: each direction's effective mass divided by the rigid-body mass matrix's diagonal):
#: lateral (x, y and the rocking rx, ry), axial (z), torsion (rz).
DIRECTIONS: dict[str, tuple[int, ...]] = {"lateral": (0, 1, 3, 4), "axial": (2,), "torsion": (5,)}
#: Most clamped modes searched for a part's first mode.
MAX_TUNING_MODES = 60
#: Clamped modes computed first (more when a target's mode is not among them).
FIRST_MODES = 6


def tunable_keys() -> dict[str, str]:
    """The ``[telescope]`` keys a fit can vary: key -> field (every numeric field but
    the mesh size)."""
    return {file_key(n): n for n in numeric_fields() if n != "mesh_size"}


@dataclass(frozen=True)
class TuningParameter:
    """A tunable numeric field of the design, with its bounds.

    Parameters
    ----------
    key : str
        Its ``[telescope]`` key (:func:`tunable_keys`), e.g. ``"strut_width_mm"``.
    lower, upper : float
        Bounds in the key's unit (mm, deg or kg), lower < upper.
    """

    key: str
    lower: float
    upper: float

    def __post_init__(self) -> None:
        keys = tunable_keys()
        if self.key not in keys:
            raise InputError(
                "tune.parameters", self.key, "a numeric [telescope] key: " + ", ".join(keys)
            )
        lo, hi = self.lower, self.upper
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise InputError(
                f"tune.parameters.{self.key}", [lo, hi], "[lower, upper], finite, lower < upper"
            )

    @property
    def field(self) -> str:
        """The :class:`TelescopeDesign` field."""
        return tunable_keys()[self.key]

    @property
    def unit(self) -> str:
        """The key's unit: ``mm``, ``deg`` or ``kg``."""
        return self.key.rsplit("_", 1)[1]

    def value_of(self, design: TelescopeDesign) -> float:
        """The parameter's value in a design, in the key's unit."""
        return float(getattr(design, self.field)) / _factor(self.field)


@dataclass(frozen=True)
class TuningTarget:
    """A target value of the model, with the tolerance that weighs its residual.

    Parameters
    ----------
    quantity : str
        One of :data:`QUANTITIES`.
    value : float
        The target, SI (kg, m, kg m^2, Hz).
    tolerance : float
        > 0: the residual is (model - value) / tolerance, with tolerance in the value's
        unit, or a fraction of ``|value|`` when ``relative``.
    relative : bool
        ``tolerance`` is relative.
    part : str, optional
        ``frequency`` only: the first clamped mode whose largest strain-energy share is
        in this part (one of :data:`~hexiso.telescope.design.PARTS`).
    mode : int, optional
        ``frequency`` only: the n-th clamped mode (1-based) instead.
    direction : str, optional
        ``frequency`` with ``part`` or alone: the first such mode whose largest share of
        effective mass is in this group of :data:`DIRECTIONS` (``"lateral"``,
        ``"axial"``, ``"torsion"``).
    """

    quantity: str
    value: float
    tolerance: float
    relative: bool = False
    part: str | None = None
    mode: int | None = None
    direction: str | None = None

    def __post_init__(self) -> None:
        where = f"tune.targets.{self.quantity}"
        if self.quantity not in QUANTITIES:
            raise InputError("tune.targets", self.quantity, "one of " + ", ".join(QUANTITIES))
        if not math.isfinite(self.value):
            raise InputError(where, self.value, "a finite target")
        if not (math.isfinite(self.tolerance) and self.tolerance > 0):
            raise InputError(f"{where}.tolerance", self.tolerance, "a tolerance > 0")
        if self.relative and self.value == 0:
            raise InputError(f"{where}.relative", True, "false for a target of 0")
        freq = self.quantity == "frequency"
        by_shape = self.part is not None or self.direction is not None
        if freq and by_shape == (self.mode is not None):
            raise InputError(
                "tune.modes", (self.part, self.direction, self.mode), "part/direction or mode"
            )
        if not freq and (by_shape or self.mode is not None):
            raise InputError(where, self.part or self.mode, "part or mode for frequencies only")
        if self.direction is not None and self.direction not in DIRECTIONS:
            raise InputError(
                "tune.modes.direction", self.direction, "one of " + ", ".join(DIRECTIONS)
            )
        if self.part is not None and self.part not in PARTS:
            raise InputError("tune.modes.part", self.part, "one of " + ", ".join(PARTS))
        if self.mode is not None and not 1 <= self.mode <= MAX_TUNING_MODES:
            raise InputError("tune.modes.mode", self.mode, f"1 to {MAX_TUNING_MODES}")
        if freq and not self.value > 0:
            raise InputError("tune.modes.frequency_hz", self.value, "a frequency > 0 Hz")

    @property
    def absolute_tolerance(self) -> float:
        """The tolerance in the value's unit (SI)."""
        return self.tolerance * abs(self.value) if self.relative else self.tolerance

    @property
    def unit(self) -> str:
        """The SI unit of the value."""
        return QUANTITIES[self.quantity]

    @property
    def label(self) -> str:
        """A short name: ``mass``, ``com_z``, ``inertia_xx``, ``f support_frame``,
        ``f support_frame lateral``, ``f mode 3``."""
        if self.part is not None or self.direction is not None:
            return " ".join(["f", *(x for x in (self.part, self.direction) if x)])
        if self.mode is not None:
            return f"f mode {self.mode}"
        return self.quantity


def _mode_count(targets: Sequence[TuningTarget]) -> int:
    """The fewest clamped modes the frequency targets need."""
    return max([t.mode for t in targets if t.mode is not None], default=0)


def mode_directions(modes: Modes, rigid_mass_diagonal: NDArray[np.float64]) -> list[str]:
    """For each clamped mode the group of :data:`DIRECTIONS` with most effective mass.

    Parameters
    ----------
    modes : Modes
        Clamped-interface modes (with ``effective_mass``, (n, 6), kg and kg m^2 about
        O_P).
    rigid_mass_diagonal : (6,) ndarray
        The diagonal of the rigid-body mass matrix about O_P (kg, kg m^2).
    """
    share = np.asarray(modes.effective_mass) / np.asarray(rigid_mass_diagonal)[None, :]
    names = list(DIRECTIONS)
    score = np.stack([share[:, list(DIRECTIONS[n])].sum(axis=1) for n in names], axis=1)
    return [names[int(i)] for i in np.argmax(score, axis=1)]


def _pick(target: TuningTarget, parts: list[str], dirs: list[str]) -> int | None:
    """The 0-based index of the target's mode among the computed ones, or None."""
    if target.mode is not None:
        return target.mode - 1 if target.mode <= len(parts) else None
    for j, (p, d) in enumerate(zip(parts, dirs, strict=True)):
        if target.part in (None, p) and target.direction in (None, d):
            return j
    return None


def _select_modes(
    model: TelescopeModel, targets: Sequence[TuningTarget], n_modes: int, m6: NDArray[np.float64]
) -> tuple[Modes, dict[int, int]]:
    """Clamped modes enough for every frequency target, and the mode index of each.

    Returns the Modes and {target index: 0-based mode index}; doubles the number of
    modes until each target finds its mode (at most :data:`MAX_TUNING_MODES`).
    """
    n = max(n_modes, _mode_count(targets), 1)
    while True:
        modes = model.clamped_modes(n)
        parts, dirs = modes.dominant_parts, mode_directions(modes, m6)
        chosen: dict[int, int] = {}
        missing = None
        for i, t in enumerate(targets):
            if t.quantity != "frequency":
                continue
            j = _pick(t, parts, dirs)
            if j is None:
                missing = t
            else:
                chosen[i] = j
        if missing is None:
            return modes, chosen
        if n >= MAX_TUNING_MODES:
            raise InputError(
                "tune.modes",
                missing.label,
                f"a mode among the first {MAX_TUNING_MODES} clamped modes (none has that "
                "part's largest strain energy and that direction's largest effective mass)",
            )
        n = min(2 * n, MAX_TUNING_MODES)


def evaluate_targets(
    model: TelescopeModel, targets: Sequence[TuningTarget], *, n_modes: int = FIRST_MODES
) -> tuple[NDArray[np.float64], dict[int, int], int]:
    """The model's value of each target.

    Parameters
    ----------
    model : TelescopeModel
        An assembled model.
    targets : sequence of TuningTarget
    n_modes : int
        Clamped modes to compute first (more when a part's first mode is not among them).

    Returns
    -------
    values : (n_targets,) ndarray
        SI (kg, m, kg m^2, Hz).
    mode_index : dict of int to int
        For each frequency target (by position), the 0-based index of its mode.
    n_modes : int
        The number of clamped modes computed (0 without frequency targets).
    """
    mp = model.mass_properties()
    c = np.asarray(mp.center_of_mass, float)
    inertia = np.diag(np.asarray(mp.inertia, float))
    scalar = {
        "mass": float(mp.mass),
        "com_x": float(c[0]),
        "com_y": float(c[1]),
        "com_z": float(c[2]),
        "com_height": float(c[2]) - float(model.interface_height),
        "inertia_xx": float(inertia[0]),
        "inertia_yy": float(inertia[1]),
        "inertia_zz": float(inertia[2]),
    }
    values = np.array([scalar.get(t.quantity, math.nan) for t in targets])
    if not any(t.quantity == "frequency" for t in targets):
        return values, {}, 0
    m6 = np.diag(np.asarray(mp.mass_matrix(), float))
    modes, chosen = _select_modes(model, targets, n_modes, m6)
    for i, j in chosen.items():
        values[i] = float(modes.frequencies_hz[j])
    return values, chosen, int(modes.frequencies_hz.size)
