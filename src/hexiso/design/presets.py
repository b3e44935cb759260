"""The note's design problems (seed note, section IV.C) and the band rule for the stiffness.

:func:`preset` builds ``note-ldi`` and ``note-di`` for a payload and the fixed values of
a design; :func:`band_stiffness` places a spectrum in a band by choosing the equal strut
stiffness (frequencies scale with sqrt(k)).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.payload import RigidPayload
from hexiso.design.problem import _PHI, _THETA, PARAMETERS, Band, Bound, DesignProblem
from hexiso.errors import InputError
from hexiso.isolator.model import Design

__all__ = [
    "FILE_FIXED",
    "NOTE_FIXED",
    "PRESETS",
    "band_stiffness",
    "band_stiffnesses",
    "design_preset",
    "fixed_values",
    "preset",
]


#: The values the note's problems fix themselves (seed note, section IV.C): R_P = 0.178 m
#: (its LDI constraint list and Table 1) and no adapter (its variables include none).
NOTE_FIXED: Mapping[str, float] = {"payload_radius": 0.178, "payload_offset": 0.0}

#: The fixed values of the presets that a design file gives: by default its value is used,
#: the preset's only with ``override`` (docs/optimization.md, "What a preset fixes").
#: R_P is where the payload's joints sit, a property of the payload the file describes
#: as it describes its mass properties, which the presets take from the file as well.
FILE_FIXED: tuple[str, ...] = ("payload_radius",)


def _note_base(
    fixed: Mapping[str, float], override: bool
) -> tuple[dict[str, float], dict[str, str], dict[str, float]]:
    """The fixed values of a preset, where each comes from, and the file's values the
    preset's replaced (``override``)."""
    out = {k: float(v) for k, v in fixed.items() if k in PARAMETERS}
    source: dict[str, str] = {}
    replaced: dict[str, float] = {}
    for key, note_value in NOTE_FIXED.items():
        if key in FILE_FIXED and key in out:
            if override:
                replaced[key] = out[key]
                out[key] = note_value
                source[key] = "preset"
            else:
                source[key] = "file"
        elif key in out:  # a value the caller gives that files do not (payload_offset)
            source[key] = "file"
        else:
            source[key] = "preset"
            out[key] = note_value
    return out, source, replaced


def preset(
    name: str,
    payload: RigidPayload,
    fixed: Mapping[str, float],
    *,
    decouple: bool = False,
    override: bool = False,
) -> DesignProblem:
    """The note's problems (seed note, section IV.C).

    Parameters
    ----------
    name : {"note-ldi", "note-di"}
        ``note-ldi``: local dynamic isotropy with the note's constraints 0 <= phi <= 60 deg,
        theta + phi = 120 deg, theta != phi, 500 <= k <= 5000 N/m, 0.2 <= R_B <= 0.5 m,
        0.095 <= H <= 0.6 m, R_P fixed (the note's 0.178 m; see ``fixed``); ``decouple``
        adds h = h* (Eq. 3), met through the height (the note's variables include no
        adapter).
        ``note-di``: dynamic isotropy, h = h* and H = H* (Eqs. 3 and 10, corrected) with
        0 <= phi <= 60 deg, theta != phi, 500 <= k <= 5000 N/m; the note bounds neither
        R_B nor H for it, so the LDI ranges 0.2 <= R_B <= 0.5 m and 0.095 <= H <= 0.6 m
        are used; h = h* is met through the pair angles (beta from Eq. 3 with H = H*).
        Both use the band 1 to 3 Hz with the lowest frequency at 1 Hz.
    payload : RigidPayload
        From the design file (for the note: the reference payload).
    fixed : mapping
        Values of the parameters the problem does not vary (the design file's). Its
        ``payload_radius`` (:data:`FILE_FIXED`) is used when given, else the note's
        0.178 m (:data:`NOTE_FIXED`); ``payload_offset`` is 0 unless given.
    decouple : bool
        ``note-ldi`` only: add h = h*.
    override : bool
        Use the note's values (:data:`NOTE_FIXED`) in place of the file's; the problem's
        ``replaced`` keeps the file's values, ``fixed_from`` says ``preset``.

    Returns
    -------
    DesignProblem
    """
    base, source, replaced = _note_base(fixed, override)
    band = Band(1.0, 3.0, "lowest")
    common = [
        Bound(_PHI, 0.0, 60.0),
        Bound(_THETA, 0.0, 180.0),
        Bound("base_radius", 0.2, 0.5),
        Bound("height", 0.095, 0.6),
        Bound("stiffness", 500.0, 5000.0),
    ]
    if name == "note-ldi":
        return DesignProblem(
            name="note-ldi" + (" --decouple" if decouple else ""),
            payload=payload,
            bounds=tuple(common),
            fixed=base,
            fixed_from=source,
            replaced=replaced,
            decouple=decouple,
            angle_sum_deg=120.0,
            band=band,
            description="local dynamic isotropy (note section IV.A, constraints of IV.C)",
        )
    if name == "note-di":
        if decouple:
            raise InputError(
                "--decouple", True, "only with --problem note-ldi (note-di has h = h*)"
            )
        return DesignProblem(
            name="note-di",
            payload=payload,
            bounds=tuple(common),
            fixed=base,
            fixed_from=source,
            replaced=replaced,
            decouple=True,
            rotational_isotropy=True,
            band=band,
            description="dynamic isotropy: h = h*, f_rx = f_ry = f_rz (note section IV.B)",
        )
    raise InputError("--problem", name, "one of " + ", ".join(PRESETS) + " or a design file")


PRESETS: tuple[str, ...] = ("note-ldi", "note-di")


def band_stiffness(
    frequencies_hz: ArrayLike, k_ref: float, band: Band, k_bounds: tuple[float, float] | None
) -> float:
    """The strut stiffness that places a spectrum in the band.

    Parameters
    ----------
    frequencies_hz : (6,) array_like
        The spectrum at stiffness ``k_ref``, Hz (frequencies scale with sqrt(k)).
    k_ref : float
        N/m.
    band : Band
    k_bounds : (float, float) or None
        The stiffness range, N/m; the result is clipped to it.

    Returns
    -------
    float
        k, N/m.
    """
    f = np.asarray(frequencies_hz, float)
    return float(band_stiffnesses(np.min(f), np.max(f), k_ref, band, k_bounds))


def band_stiffnesses(
    f_min: ArrayLike,
    f_max: ArrayLike,
    k_ref: float,
    band: Band,
    k_bounds: tuple[float, float] | None,
) -> NDArray[np.float64]:
    """:func:`band_stiffness` of many spectra, given by their extreme frequencies.

    Parameters
    ----------
    f_min, f_max : (...) array_like
        Lowest and highest frequency of each spectrum at stiffness ``k_ref``, Hz.
    k_ref : float
        N/m.
    band : Band
        Rule ``lowest``: f_min goes to f_lo; ``centre``: sqrt(f_min f_max) goes to
        sqrt(f_lo f_hi).
    k_bounds : (float, float) or None
        The stiffness range, N/m; the result is clipped to it.

    Returns
    -------
    (...) ndarray
        k, N/m (inf or nan where f_min is 0).
    """
    lo = np.asarray(f_min, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        if band.rule == "lowest":
            k = k_ref * (band.f_lo / lo) ** 2
        else:
            k = k_ref * (band.f_lo * band.f_hi) / (lo * np.asarray(f_max, float))
    if k_bounds is not None:
        k = np.minimum(np.maximum(k, k_bounds[0]), k_bounds[1])
    return np.asarray(k, float)


def fixed_values(design: Design) -> dict[str, float]:
    """The parameter values of a design file (symmetric geometry, equal struts).

    Parameters
    ----------
    design : Design
        A design (a design file's), symmetric with equal struts.

    Returns
    -------
    dict of str to float
        The five ``[hexapod]`` keys, ``stiffness`` (N/m) and ``payload_offset`` = 0.
    """
    params = design.hexapod.parameters
    if params is None:
        raise InputError(
            "hexapod",
            "payload_joints/base_joints",
            "a symmetric [hexapod] (payload_radius, base_radius, payload_pair_angle_deg, "
            "base_pair_angle_deg, height) to optimise",
        )
    k = np.asarray(design.stiffness, float)
    if not np.all(k == k[0]):
        raise InputError("struts.stiffness", k.tolist(), "one stiffness for all six struts")
    out = {key: float(v) for key, v in params.as_dict().items()}
    out["stiffness"] = float(k[0])
    out["payload_offset"] = 0.0
    return out


def design_preset(
    design: Design, name: str, *, decouple: bool = False, override: bool = False
) -> DesignProblem:
    """A note problem (:func:`preset`) with a design's payload and parameter values.

    Parameters
    ----------
    design : Design
        Symmetric, equal struts (see :func:`fixed_values`).
    name : {"note-ldi", "note-di"}
    decouple : bool
        ``note-ldi`` only: add h = h* (Eq. 3).
    override : bool
        The note's fixed values in place of the design's (see :func:`preset`).

    Returns
    -------
    DesignProblem
    """
    fixed = fixed_values(design)
    del fixed["payload_offset"]  # not a value of the file: the preset's (no adapter)
    return preset(name, design.payload, fixed, decouple=decouple, override=override)
