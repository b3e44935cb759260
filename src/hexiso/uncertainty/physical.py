"""The draws of a run checked before it starts: no sample has a mass, an inertia or a strut
stiffness that no built isolator has.

A tolerance wide enough to push the payload mass, a moment of inertia or a strut
stiffness to zero or below gives a mass matrix that is not positive definite or a
stiffness matrix with negative eigenvalues: the solvers of the kernels fail on it
(``LinAlgError``), and such a sample means nothing anyway. :func:`check_draws` refuses
such a tolerance before the run, naming its key and the share of the run's draws it
makes non-physical; it does not truncate the distribution (the spread computed stays the
spread asked for; a bounded distribution is ``truncated-normal`` or ``uniform``, stated in
the file).

A draw is physical when its values are ones the design file's readers accept
(:data:`MASS_RANGE_KG`, :data:`STIFFNESS_RANGE_N_PER_M`, :data:`INERTIA_RANGE_KGM2`, an
inertia positive definite whose principal moments obey the triangle inequality, as
:class:`hexiso.core.payload.RigidPayload` requires). The sampler's draws are bounded
(:func:`hexiso.uncertainty.sampling.unit_bound`: 8.22 sigmas, ``truncate_sigmas`` or the
half width), so the check first takes the extreme draws: when every value within them is
physical (every realistic tolerance) no sample needs to be looked at. Otherwise the run's
own draws are computed, chunk by chunk as the run will draw them, and counted.

The extreme inertia is found at a corner of the box of the three axis scales ``t``: the
scaled tensor ``S I S`` (``S = diag(sqrt t)``) has the eigenvalues of
``I^1/2 diag(t) I^1/2``, whose largest is convex in ``t``, so the triangle margin
``tr/2 - max`` is concave and its least value over the box is at a corner.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import ConfigError
from hexiso.uncertainty.kernel import NominalDesign, perturbed
from hexiso.uncertainty.sampling import chunk_deviations, unit_bound
from hexiso.uncertainty.spec import UncertaintySpec, Variation

__all__ = [
    "INERTIA_RANGE_KGM2",
    "MASS_RANGE_KG",
    "PHYSICAL_KEYS",
    "STIFFNESS_RANGE_N_PER_M",
    "check_draws",
    "scale_field",
]

Array = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: The payload masses the design file accepts, kg (``hexiso.io.config.MASS_RANGE_KG``).
MASS_RANGE_KG = (1e-3, 1e6)
#: The strut stiffnesses the design file accepts, N/m (``[struts] stiffness``).
STIFFNESS_RANGE_N_PER_M = (1e-3, 1e10)
#: The least moment and the largest entry of an inertia the design file accepts, kg m^2.
INERTIA_RANGE_KGM2 = (1e-9, 1e9)
#: The keys whose draws are checked, and what their values are called.
PHYSICAL_KEYS: dict[str, str] = {
    "payload.mass": f"a mass from {MASS_RANGE_KG[0]:g} to {MASS_RANGE_KG[1]:g} kg",
    "payload.inertia": (
        f"an inertia with moments from {INERTIA_RANGE_KGM2[0]:g} to {INERTIA_RANGE_KGM2[1]:g}"
        " kg m^2, positive definite, its principal moments obeying the triangle inequality"
    ),
    "struts.stiffness": (
        f"strut stiffnesses from {STIFFNESS_RANGE_N_PER_M[0]:g} to "
        f"{STIFFNESS_RANGE_N_PER_M[1]:g} N/m"
    ),
    "struts.damping": "strut dampings >= 0",
}


def scale_field(v: Variation) -> str:
    """The design-file key of a variation's scale
    (``uncertainty.vary."payload.mass".relative_sigma``)."""
    d = v.distribution
    name = "half_width" if d.kind == "uniform" else "sigma"
    return f'uncertainty.vary."{v.key}".{"relative_" if d.relative else ""}{name}'


def _in(x: Array, lo: float, hi: float) -> BoolArray:
    return np.asarray((x >= lo) & (x <= hi))


def _bad_inertia(inertia: Array) -> BoolArray:
    """(m,) whether each (3, 3) tensor is one the design file refuses."""
    lo, hi = INERTIA_RANGE_KGM2
    diag = np.diagonal(inertia, axis1=1, axis2=2)
    ok = np.all(diag >= lo, axis=1) & np.all(np.abs(inertia) <= hi, axis=(1, 2))
    ev = np.linalg.eigvalsh(0.5 * (inertia + np.swapaxes(inertia, 1, 2)))
    ok &= ev[:, 0] > 0
    ok &= ev[:, 2] <= ev[:, 0] + ev[:, 1] + 1e-9 * np.sum(ev, axis=1)
    return np.asarray(~ok)


def _extremes_physical(nominal: NominalDesign, v: Variation) -> bool:
    """Whether every value within the extreme draws of ``v`` is physical."""
    d = v.distribution
    b = d.scale * unit_bound(d.kind, d.truncate_sigmas)
    if v.key == "payload.mass":
        lo, hi = MASS_RANGE_KG
        ends = (
            nominal.mass * np.array([1 - b, 1 + b])
            if d.relative
            else nominal.mass + b * np.array([-1, 1])
        )
        return bool(np.all(_in(ends, lo, hi)))
    if v.key == "struts.stiffness":
        lo, hi = STIFFNESS_RANGE_N_PER_M
        k = nominal.stiffness
        ends = (
            np.concatenate([k * (1 - b), k * (1 + b)])
            if d.relative
            else np.concatenate([k - b, k + b])
        )
        return bool(np.all(_in(ends, lo, hi)))
    if v.key == "struts.damping":  # relative only: the scale 1 + dev stays >= 0
        return bool(1.0 - b >= 0)
    diag = np.diag(nominal.inertia)
    half = np.full(3, b) if d.relative else b / diag
    if np.any(1.0 - half <= 0):
        return False
    corners = np.array(list(itertools.product(*[(1 - h, 1 + h) for h in half])))  # (8, 3)
    s = np.sqrt(corners)
    tensors = s[:, :, None] * nominal.inertia[None] * s[:, None, :]
    return not bool(np.any(_bad_inertia(tensors)))


def _bad_draws(
    nominal: NominalDesign, spec: UncertaintySpec, D: Array, keys: list[str]
) -> dict[str, int]:
    """Per key, how many rows of the deviations ``D`` give a non-physical value."""
    batch = perturbed(nominal, spec, D)
    out = {}
    for key in keys:
        if key == "payload.mass":
            bad = ~_in(batch.mass, *MASS_RANGE_KG)
        elif key == "struts.stiffness":
            bad = ~np.all(_in(batch.stiffness, *STIFFNESS_RANGE_N_PER_M), axis=1)
        elif key == "struts.damping":
            scale = batch.damping_scale
            bad = np.zeros(batch.size, bool) if scale is None else np.any(scale < 0, axis=1)
        else:
            bad = _bad_inertia(batch.inertia)
        out[key] = int(np.count_nonzero(bad))
    return out


def check_draws(
    nominal: NominalDesign, spec: UncertaintySpec, deviations: Iterable[Array] | None = None
) -> None:
    """Refuse a tolerance that makes a drawn mass, inertia or strut stiffness non-physical.

    Parameters
    ----------
    nominal : NominalDesign
        The design the deviations apply to.
    spec : UncertaintySpec
    deviations : iterable of (m, d) ndarray, optional
        The draws to check (default: every chunk of the run,
        :func:`hexiso.uncertainty.sampling.chunk_deviations`); looked at only when the
        extreme draws of a key are not all physical (module docstring).

    Raises
    ------
    ConfigError
        Naming the key's scale (``uncertainty.vary."payload.mass".relative_sigma``), its
        value, what its draws must be and how many of the draws are not.
    """
    wide = [
        v for v in spec.variations if v.key in PHYSICAL_KEYS and not _extremes_physical(nominal, v)
    ]
    if not wide:
        return
    keys = [v.key for v in wide]
    if deviations is None:
        deviations = (chunk_deviations(spec, i) for i in range(spec.n_chunks))
    counts = dict.fromkeys(keys, 0)
    n = 0
    for D in deviations:
        n += D.shape[0]
        for k, c in _bad_draws(nominal, spec, D, keys).items():
            counts[k] += c
    for v in wide:
        bad = counts[v.key]
        if bad:
            kind = v.distribution.kind
            how = {
                "normal": 'narrow it, or bound the draws with distribution = "truncated-normal"',
                "truncated-normal": "narrow it, or lower truncate_sigmas",
                "uniform": "narrow it",
            }[kind]
            raise ConfigError(
                scale_field(v),
                v.distribution.scale,
                f"a tolerance whose every draw gives {PHYSICAL_KEYS[v.key]}, as the design "
                f"file accepts ({bad} of the {n} draws, {100.0 * bad / n:.3g} %, do not: "
                f"{how})",
            )
