"""What is uncertain and how: distributions of the design's keys, the run's settings.

A :class:`Variation` gives one dotted key of a design file (``"struts.stiffness"``) a
distribution of its deviation from the nominal value; :class:`UncertaintySpec` holds
all of them with their correlations, the sample count, the seed and the method. The
keys that can vary (:data:`VARIABLE_KEYS`) are those of ``[hexapod]``, ``[struts]`` and
``[payload]`` that the batched kernels of :mod:`hexiso.uncertainty.kernel` take per
sample; each contributes a fixed number of columns to a sample (one number, one per
strut, three per joint).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from hexiso.errors import InputError

__all__ = [
    "DISTRIBUTIONS",
    "METHODS",
    "OUTPUTS",
    "QUANTITIES",
    "TRANSMISSIBILITY_HZ",
    "VARIABLE_KEYS",
    "Distribution",
    "KeyInfo",
    "Requirement",
    "UncertaintySpec",
    "Variation",
    "line_of_sight_outputs",
    "quantities",
    "requirement_quantities",
]

DistributionKind = Literal["normal", "uniform", "truncated-normal"]
#: The distributions of a deviation.
DISTRIBUTIONS: tuple[str, ...] = ("normal", "uniform", "truncated-normal")
#: Sampling methods: plain pseudo-random Monte Carlo, scrambled Sobol.
METHODS: tuple[str, ...] = ("random", "sobol")
#: What can be computed per sample: the rigid-payload modes (f1..f6, kappa, h - h*), the
#: transmissibility, the RMS line of sight through the reduced coupled model of the
#: telescope under a base PSD, and the jitter budget's line of sight (the file's
#: ``[disturbance]`` sources through its bus: the worst case and the broadband RMS).
OUTPUTS: tuple[str, ...] = ("modes", "transmissibility", "los", "budget")
#: Frequencies of the transmissibility summary, Hz (the study's attenuation frequencies).
TRANSMISSIBILITY_HZ: tuple[float, ...] = (10.0, 100.0)
#: The quantities of each output, per sample: the names of a run's output columns, of its
#: summary and of ``[uncertainty.requirements]``. None is a column name of an input
#: (:meth:`Variation.column_names`: dotted design keys) and none starts with the prefix of
#: the input columns in the chunk files (``d:``).
QUANTITIES: dict[str, tuple[str, ...]] = {
    "modes": (*(f"f{i}_hz" for i in range(1, 7)), "kappa", "h_minus_hstar_m"),
    "transmissibility": tuple(f"t_{f:g}hz_db" for f in TRANSMISSIBILITY_HZ),
    "los": ("rms_los_arcsec",),
    "budget": ("worst_los_arcsec", "spread_los_arcsec"),
}


def requirement_quantities(outputs: tuple[str, ...] | list[str]) -> tuple[str, ...]:
    """The quantities a requirement may bound with ``outputs``: those of
    :func:`quantities`, and with ``"los"`` the budget's too (``"los"`` is the budget's
    line of sight in a file with ``[disturbance]``: :func:`line_of_sight_outputs`)."""
    known = quantities(outputs)
    if "los" in outputs and "budget" not in outputs:
        known = known + QUANTITIES["budget"]
    return known


def line_of_sight_outputs(spec: UncertaintySpec, disturbance: bool) -> UncertaintySpec:
    """``spec`` with ``"los"`` resolved: the budget's line of sight (``"budget"``) when the
    file has ``[disturbance]``, the base PSD's (``"los"``) otherwise.

    Raises
    ------
    InputError
        Naming the requirement, for one on a line of sight the file does not give
        (``rms_los_arcsec`` with ``[disturbance]``, the budget's without it).
    """
    from dataclasses import replace

    outputs = spec.outputs
    if "los" in outputs and disturbance:
        outputs = tuple(o for o in outputs if o != "los")
        if "budget" not in outputs:
            outputs = (*outputs, "budget")
    known = quantities(outputs)
    for r in spec.requirements:
        if r.quantity not in known:
            why = (
                "with [disturbance] the line of sight is the budget's"
                if disturbance
                else "the budget's quantities need a [disturbance] section"
            )
            raise InputError(
                f"uncertainty.requirements.{r.quantity}",
                r.describe() or r.quantity,
                f"a quantity of the line of sight computed ({why}): " + ", ".join(known),
            )
    return replace(spec, outputs=outputs)


def quantities(outputs: tuple[str, ...] | list[str]) -> tuple[str, ...]:
    """The quantities a run of ``outputs`` computes, in the order of :data:`OUTPUTS`."""
    return tuple(q for o in OUTPUTS if o in outputs for q in QUANTITIES[o])


@dataclass(frozen=True)
class KeyInfo:
    """How one design key varies.

    Attributes
    ----------
    unit : str
        Of an absolute deviation (``sigma``, ``half_width``).
    columns : int
        Columns a sample of the key has (1, 3, 6 or 18).
    per_strut : bool
        Whether ``per_strut = true`` is accepted (six independent values instead of one).
    relative : bool
        Whether a relative deviation is accepted.
    symmetric_only : bool
        Only for a ``[hexapod]`` of the symmetric form (radii and pair angles).
    general_only : bool
        Only for joint coordinates (a 3-D normal per joint, either form of ``[hexapod]``).
    absolute : bool
        Whether an absolute deviation (in the key's unit) is accepted.
    """

    unit: str
    columns: int = 1
    per_strut: bool = False
    relative: bool = True
    symmetric_only: bool = False
    general_only: bool = False
    absolute: bool = True


#: Every key that may vary, with its columns and units.
VARIABLE_KEYS: dict[str, KeyInfo] = {
    "struts.stiffness": KeyInfo("N/m", 1, per_strut=True),
    "struts.damping": KeyInfo("N s/m", 1, per_strut=True, absolute=False),
    "payload.mass": KeyInfo("kg"),
    "payload.center_of_mass": KeyInfo("m", 3, relative=False),
    "payload.inertia": KeyInfo("kg m^2", 3),
    "hexapod.height": KeyInfo("m"),
    "hexapod.payload_radius": KeyInfo("m", symmetric_only=True),
    "hexapod.base_radius": KeyInfo("m", symmetric_only=True),
    "hexapod.payload_pair_angle_deg": KeyInfo("deg", symmetric_only=True),
    "hexapod.base_pair_angle_deg": KeyInfo("deg", symmetric_only=True),
    "hexapod.payload_joints": KeyInfo("m", 18, relative=False, general_only=True),
    "hexapod.base_joints": KeyInfo("m", 18, relative=False, general_only=True),
}


@dataclass(frozen=True)
class Distribution:
    """The distribution of a deviation from the nominal value.

    Attributes
    ----------
    kind : {"normal", "uniform", "truncated-normal"}
    scale : float
        The standard deviation (normal, truncated normal before truncation) or the half
        width (uniform), > 0 (a zero scale is a key that does not vary: leave it out).
    relative : bool
        ``scale`` relative to the nominal value's magnitude (else in the key's unit).
    truncate_sigmas : float
        Truncated normal: the deviation stays within +- this many sigmas (> 0).
    """

    kind: DistributionKind = "normal"
    scale: float = 0.0
    relative: bool = False
    truncate_sigmas: float = math.inf

    def __post_init__(self) -> None:
        if self.kind not in DISTRIBUTIONS:
            raise InputError("distribution", self.kind, "one of " + ", ".join(DISTRIBUTIONS))
        if not (math.isfinite(self.scale) and self.scale > 0):
            raise InputError("scale", self.scale, "a finite number > 0")
        if self.kind == "truncated-normal" and not (
            math.isfinite(self.truncate_sigmas) and self.truncate_sigmas > 0
        ):
            raise InputError("truncate_sigmas", self.truncate_sigmas, "a finite number > 0")

    @property
    def std(self) -> float:
        """The standard deviation of the deviation, in units of ``scale``."""
        if self.kind == "uniform":
            return self.scale / math.sqrt(3.0)
        if self.kind == "normal":
            return self.scale
        from scipy.stats import truncnorm

        t = self.truncate_sigmas
        return float(self.scale * truncnorm.std(-t, t))


@dataclass(frozen=True)
class Variation:
    """One uncertain key.

    Attributes
    ----------
    key : str
        A key of :data:`VARIABLE_KEYS`.
    distribution : Distribution
    per_strut : bool
        ``struts.stiffness`` and ``struts.damping`` only: six independent deviations
        (else one for all six).
    """

    key: str
    distribution: Distribution
    per_strut: bool = False

    def __post_init__(self) -> None:
        info = VARIABLE_KEYS.get(self.key)
        if info is None:
            raise InputError(
                "key", self.key, "a key that can vary: " + ", ".join(sorted(VARIABLE_KEYS))
            )
        if self.per_strut and not info.per_strut:
            raise InputError(
                f"{self.key}.per_strut", True, "per_strut only for struts.stiffness and damping"
            )
        if not self.distribution.relative and not info.absolute:
            raise InputError(
                f"{self.key}.sigma",
                self.distribution.scale,
                "a relative_sigma or relative_half_width (each strut's damping scaled)",
            )
        if self.distribution.relative and not info.relative:
            raise InputError(
                f"{self.key}.relative_sigma", self.distribution.scale, "an absolute sigma, m"
            )

    @property
    def columns(self) -> int:
        """Columns of a sample of this key."""
        return 6 if self.per_strut else VARIABLE_KEYS[self.key].columns

    def column_names(self) -> tuple[str, ...]:
        """The name of each column (``struts.stiffness[3]``, ``hexapod.base_joints[2].z``)."""
        n = self.columns
        if n == 1:
            return (self.key,)
        if n == 3 and self.key == "payload.inertia":
            return tuple(f"{self.key}.{a}" for a in ("xx", "yy", "zz"))
        if n == 3:
            return tuple(f"{self.key}.{a}" for a in "xyz")
        if n == 18:
            return tuple(f"{self.key}[{j + 1}].{a}" for j in range(6) for a in "xyz")
        return tuple(f"{self.key}[{j + 1}]" for j in range(n))


@dataclass(frozen=True)
class Requirement:
    """A bound a quantity must meet in every sample for the design to pass.

    Attributes
    ----------
    quantity : str
        ``kappa``, ``f1_hz`` ..., ``rms_los_arcsec``.
    maximum, minimum : float or None
        The accepted range (either or both).
    """

    quantity: str
    maximum: float | None = None
    minimum: float | None = None

    def describe(self) -> str:
        """``kappa <= 2`` in words."""
        parts = []
        if self.minimum is not None:
            parts.append(f"{self.quantity} >= {self.minimum:g}")
        if self.maximum is not None:
            parts.append(f"{self.quantity} <= {self.maximum:g}")
        return " and ".join(parts)


@dataclass(frozen=True)
class UncertaintySpec:
    """The whole ``[uncertainty]`` section.

    Attributes
    ----------
    variations : tuple of Variation
    samples : int
        Sample count, >= 2.
    seed : int
        Of :class:`numpy.random.SeedSequence` (random) and of the Sobol scrambling.
    method : {"random", "sobol"}
    correlations : tuple of (str, str, float)
        Correlation coefficients between the deviations of two keys with the same column
        count (column j with column j), through a Gaussian copula.
    chunk_size : int
        Samples per task; fixes the chunks (and so the samples) whatever the workers.
    outputs : tuple of str
        From :data:`OUTPUTS`.
    requirements : tuple of Requirement
        Each on a quantity of ``outputs`` (:func:`quantities`).
    scheduler : str or None
        A Dask scheduler address (``tcp://host:8786``); None for local processes.
    los_points : int
        Log-spaced frequencies of the line-of-sight grid, then refined until the nominal
        RMS is converged (:func:`hexiso.uncertainty.los_grid.los_grid`).
    """

    variations: tuple[Variation, ...]
    samples: int = 1000
    seed: int = 0
    method: str = "random"
    correlations: tuple[tuple[str, str, float], ...] = ()
    chunk_size: int = 4096
    outputs: tuple[str, ...] = ("modes",)
    requirements: tuple[Requirement, ...] = ()
    scheduler: str | None = None
    los_points: int = 300
    names: tuple[str, ...] = field(init=False, default=())

    def __post_init__(self) -> None:
        if not self.variations:
            raise InputError("uncertainty.vary", {}, "at least one key that varies")
        keys = [v.key for v in self.variations]
        if len(set(keys)) != len(keys):
            raise InputError("uncertainty.vary", keys, "each key once")
        if isinstance(self.samples, bool) or not self.samples >= 2:
            raise InputError("uncertainty.samples", self.samples, "an integer >= 2")
        if self.method not in METHODS:
            raise InputError("uncertainty.method", self.method, "one of " + ", ".join(METHODS))
        if not self.chunk_size >= 2:
            raise InputError("uncertainty.chunk_size", self.chunk_size, "an integer >= 2")
        for o in self.outputs:
            if o not in OUTPUTS:
                raise InputError("uncertainty.outputs", o, "from " + ", ".join(OUTPUTS))
        known = requirement_quantities(self.outputs)
        for r in self.requirements:
            if r.quantity not in known:
                raise InputError(
                    f"uncertainty.requirements.{r.quantity}",
                    r.describe() or r.quantity,
                    f"a quantity of outputs = {list(self.outputs)}: " + ", ".join(known),
                )
        names = tuple(n for v in self.variations for n in v.column_names())
        object.__setattr__(self, "names", names)

    @property
    def dimension(self) -> int:
        """Columns of one sample (the dimension of the sampled space)."""
        return len(self.names)

    @property
    def n_chunks(self) -> int:
        """Tasks of the run: ``ceil(samples / chunk_size)``."""
        return -(-self.samples // self.chunk_size)

    def chunk_bounds(self, index: int) -> tuple[int, int]:
        """First and one-past-last sample of chunk ``index``."""
        start = index * self.chunk_size
        return start, min(start + self.chunk_size, self.samples)

    def slices(self) -> dict[str, slice]:
        """The columns of each key in a sample."""
        out, j = {}, 0
        for v in self.variations:
            out[v.key] = slice(j, j + v.columns)
            j += v.columns
        return out
