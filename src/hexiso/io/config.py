"""Design files: the ``[hexapod]``, ``[struts]`` and ``[payload]`` sections.

A design file has the sections ``[hexapod]``, ``[struts]`` and ``[payload]`` (see the
user guide); the other sections (``[design]``, ``[telescope]``, ...) are read by the other
modules of :mod:`hexiso.io` (``[telescope]``: :mod:`hexiso.io.telescope`), all with the same
:class:`~hexiso.io.reader.SectionReader` so that their errors look alike, and reached
through :class:`hexiso.io.document.DesignDocument`. Every error names the key (as
``section.key``), the value and what is accepted.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hexiso.core.geometry import Hexapod
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import StrutModel
from hexiso.errors import ConfigError, GeometryError, InputError
from hexiso.infra.output import write_text_atomic
from hexiso.io.reader import (
    SectionReader,
    check_array,
    load_toml,
    superelement_path,
)
from hexiso.io.struts import parse_strut_model
from hexiso.io.writers import dump_toml
from hexiso.isolator.model import Design

__all__ = [
    "KNOWN_SECTIONS",
    "DesignFile",
    "check_sections",
    "load_design",
    "parse_design",
    "parse_hexapod",
    "parse_payload",
    "parse_struts",
    "write_design",
]

#: Top-level sections a design file may have. Each is validated by its own reader.
KNOWN_SECTIONS = (
    "hexapod",
    "struts",
    "payload",
    "design",
    "response",
    "psd",
    "telescope",
    "jitter",
    "study",
    "disturbance",
    "bus",
    "budget",
    "uncertainty",
    "attitude",
    "control",
    "optics",
)

#: Largest length of the isolator geometry (radii, height, joint coordinates, CoM), m:
#: twenty times the radius of the largest launcher fairing (about 5 m); far below it,
#: products of lengths stay far from float overflow (no RuntimeWarning reaches the user).
MAX_LENGTH_M = 100.0
_WHY_LENGTH = "at most 100 m: 20 times the largest launcher fairing radius"
#: Payload mass range, kg: from a gram (a sensor) to a thousand tonnes (beyond any
#: spacecraft); outside it the 6x6 mass matrix spans more than the solvers resolve.
MASS_RANGE_KG = (1e-3, 1e6)
#: Largest magnitude of an inertia entry, kg m^2 (1e6 kg at 30 m radius of gyration).
MAX_INERTIA_KGM2 = 1e9
#: Smallest moment of inertia, kg m^2 (1 g at 1 mm radius of gyration).
MIN_INERTIA_KGM2 = 1e-9

HEXAPOD_KEYS = (
    "payload_radius",
    "base_radius",
    "payload_pair_angle_deg",
    "base_pair_angle_deg",
    "height",
    "payload_joints",
    "base_joints",
)
PAYLOAD_KEYS = ("mass", "center_of_mass", "inertia")

_SYMMETRIC_KEYS = (
    "payload_radius",
    "base_radius",
    "payload_pair_angle_deg",
    "base_pair_angle_deg",
    "height",
)


@dataclass(frozen=True, eq=False)
class DesignFile(Design):
    """A parsed and validated design: a :class:`~hexiso.isolator.model.Design` with the
    file it came from (its other sections: :class:`hexiso.io.document.DesignDocument`).

    Attributes
    ----------
    hexapod, payload, struts
        See :class:`~hexiso.isolator.model.Design`.
    path : Path or None
        Where it was read from.
    """

    path: Path | None = None


def load_design(path: str | os.PathLike[str]) -> DesignFile:
    r"""Read and validate the design of a design file (``[hexapod]``, ``[struts]``,
    ``[payload]``; every other section must be a known one).

    Parameters
    ----------
    path : path-like
        The TOML design file.

    Returns
    -------
    DesignFile

    Raises
    ------
    ConfigError
        For a missing, malformed or invalid file; the message names the key.

    Examples
    --------
    >>> _ = Path("cubic.toml").write_text(
    ...     "[hexapod]\npayload_radius = 0.178\nbase_radius = 0.178\n"
    ...     "payload_pair_angle_deg = 0.0\nbase_pair_angle_deg = 120.0\nheight = 0.1259\n"
    ...     "[struts]\nstiffness = 710.0\n"
    ...     "[payload]\nmass = 14.233\ncenter_of_mass = [0.0, 0.0, 0.03592]\n"
    ...     "inertia = [0.19728, 0.19728, 0.20323]\n"
    ... )
    >>> design = load_design("cubic.toml")
    >>> design.payload.mass, float(design.stiffness[0])
    (14.233, 710.0)
    >>> design.system().modes().frequencies_hz.round(2)
    array([1.  , 1.  , 1.59, 2.34, 2.34, 2.9 ])
    """
    doc = load_toml(path)
    return parse_design(doc, Path(path))


def _reraise_as_config(section: str, exc: InputError) -> ConfigError:
    """The error of a core check, renamed to the key (arrays shown on one line)."""
    if exc.field == section or exc.field.startswith(section + "."):
        name = exc.field  # the whole section (a singular geometry) or already a key
    else:
        name = f"{section}.{exc.field}"
    value = exc.value.tolist() if isinstance(exc.value, np.ndarray) else exc.value
    return ConfigError(name, value, exc.accepted)


def check_sections(doc: Any) -> dict[str, Any]:
    """The document as a dict, after checking that every top-level key is a known section."""
    if not isinstance(doc, Mapping):
        raise ConfigError("FILE", doc, "a TOML document")
    for key, value in doc.items():
        if key not in KNOWN_SECTIONS:
            raise ConfigError(key, value, "a known section: " + ", ".join(KNOWN_SECTIONS))
    return dict(doc)


def parse_design(doc: Mapping[str, Any], path: Path | None = None) -> DesignFile:
    """Validate a parsed design document (see :func:`load_design`)."""
    check_sections(doc)

    def section(name: str, known: tuple[str, ...] = ()) -> SectionReader:
        if name not in doc:
            raise ConfigError(name, "missing", f"a [{name}] section")
        return SectionReader(name, doc[name], known)

    hexapod = parse_hexapod(section("hexapod", HEXAPOD_KEYS))
    struts = parse_struts(section("struts"))
    folder = Path.cwd() if path is None else Path(path).parent
    payload = parse_payload(section("payload", (*PAYLOAD_KEYS, "superelement")), folder)
    if "control" in doc:
        struts = controlled_struts(section("control"), struts, hexapod, payload)
    return DesignFile(hexapod, payload, struts, path)


def controlled_struts(
    r: SectionReader, struts: StrutModel, hexapod: Hexapod, payload: RigidPayload | None
) -> StrutModel:
    """``[control]`` on ``struts`` (:func:`hexiso.io.control.read_control`), the gain
    ``"optimal"`` found for ``payload`` (rigid, on ``hexapod``; refused without one)."""
    from hexiso.io.control import read_control

    active, optimal = read_control(r, struts)
    if not optimal:
        return active
    if payload is None:
        raise ConfigError(
            "control.gain", "optimal", "a number without [payload] (the gain is optimised "
            "for the rigid payload the isolator carries)",
        )  # fmt: skip
    from hexiso.response import rigid_model
    from hexiso.response.active import optimal_gain

    choice = optimal_gain(rigid_model(hexapod, payload, active), active)
    return active.with_gain(choice.gain)


def parse_hexapod(r: SectionReader) -> Hexapod:
    """The ``[hexapod]`` section: the symmetric five keys or the general joint form."""
    general = r.has("payload_joints") or r.has("base_joints")
    symmetric = [k for k in _SYMMETRIC_KEYS if k != "height" and r.has(k)]
    if general and symmetric:
        raise ConfigError(
            r.field(symmetric[0]),
            r.table[symmetric[0]],
            "either the symmetric keys or payload_joints/base_joints, not both",
        )
    try:
        if general:
            p = _lengths(r, "payload_joints", (6, 3))
            b = _lengths(r, "base_joints", (6, 3))
            H = r.number("height", minimum=-MAX_LENGTH_M, **_LEN)
            r.finish()
            return Hexapod.from_joints(p, b, H)
        values = {
            "payload_radius": r.number("payload_radius", **_SIZE),
            "base_radius": r.number("base_radius", **_SIZE),
            "payload_pair_angle_deg": r.number(
                "payload_pair_angle_deg", minimum=0.0, maximum=180.0, unit="deg"
            ),
            "base_pair_angle_deg": r.number(
                "base_pair_angle_deg", minimum=0.0, maximum=180.0, unit="deg"
            ),
            "height": r.number("height", **_SIZE),
        }
        r.finish()
        return _symmetric(values)
    except ConfigError:
        raise
    except InputError as exc:
        raise _reraise_as_config("hexapod", exc) from None


_LEN: dict[str, Any] = {"maximum": MAX_LENGTH_M, "unit": "m", "why": _WHY_LENGTH}
#: Radii and height of the symmetric form, m: from 1 mm (joints and struts of a smaller
#: hexapod cannot be built, and below it the joints of a pair merge numerically) to 100 m.
_SIZE: dict[str, Any] = {
    "minimum": 1e-3,
    "maximum": MAX_LENGTH_M,
    "unit": "m",
    "why": "from 1 mm, the smallest buildable hexapod, to " + _WHY_LENGTH.removeprefix("at most "),
}


def _symmetric(values: dict[str, float]) -> Hexapod:
    """The symmetric hexapod of ``values``; a singular one is refused by its own keys.

    The geometry check speaks of joints and struts; a design file of the symmetric form
    has none of those keys, so the message names the keys that made the geometry:
    the two pair angles when two struts would join the same joints, the five keys
    otherwise.
    """
    try:
        return Hexapod.symmetric(**values)
    except GeometryError as exc:
        if exc.field in values:
            raise  # already named by its key
        if "join the same joints" in exc.accepted:
            keys: tuple[str, ...] = ("payload_pair_angle_deg", "base_pair_angle_deg")
        else:
            keys = tuple(values)
        raise ConfigError(
            ", ".join(f"hexapod.{k}" for k in keys),
            {k: values[k] for k in keys},
            exc.accepted,
        ) from None


def _lengths(r: SectionReader, key: str, shape: tuple[int, ...]) -> np.ndarray:
    """An array of coordinates, m, each within +-MAX_LENGTH_M."""
    arr = r.array(key, shape, unit="m")
    if np.any(np.abs(arr) > MAX_LENGTH_M):
        raise ConfigError(r.field(key), r.table[key], f"coordinates within +-{_WHY_LENGTH}")
    return arr


def parse_struts(r: SectionReader) -> StrutModel:
    """The ``[struts]`` section, validated by :func:`hexiso.io.struts.parse_strut_model`.

    The keys depend on ``model``: spring-damper (``stiffness``, ``damping``), d-strut
    (``k_a``, ``k_b``, ``c_a``), hysteretic (``stiffness``, ``loss_factor``). The model's
    static stiffness z(0) and viscous damping fill :attr:`DesignFile.stiffness` and
    :attr:`DesignFile.damping` (for the modes).
    """
    return parse_strut_model(r)


def parse_payload(r: SectionReader, folder: Path | None = None) -> RigidPayload:
    """The ``[payload]`` section: mass (kg), center_of_mass (m, in {P}), inertia (kg m^2).

    ``inertia`` is 3 principal values or a 3x3 list; every entry within
    +-:data:`MAX_INERTIA_KGM2`; the mass within :data:`MASS_RANGE_KG`. Instead of the
    three, ``superelement = "FILE.h5"`` (relative to ``folder``, the design file's folder)
    makes the payload the rigid body of a superelement file: its boundary mass at the
    interface point (docs/superelement.md), after the file's checks.
    """
    if r.has("superelement"):
        return _superelement_payload(r, Path.cwd() if folder is None else folder)
    lo, hi = MASS_RANGE_KG
    mass = r.number(
        "mass", minimum=lo, maximum=hi, strict=True, unit="kg", why="a gram to a thousand tonnes"
    )
    com = _lengths(r, "center_of_mass", (3,))
    inertia_raw = r.raw("inertia")
    accepted = "3 principal values or a 3x3 list of numbers, kg m^2"
    nested = isinstance(inertia_raw, list) and bool(inertia_raw)
    shape = (3, 3) if nested and isinstance(inertia_raw[0], list) else (3,)
    try:
        arr = check_array("payload.inertia", inertia_raw, shape, unit="kg m^2")
    except ConfigError as exc:
        raise ConfigError("payload.inertia", inertia_raw, f"{accepted} ({exc.accepted})") from None
    r.finish()
    try:
        payload = RigidPayload(mass, com, arr)
    except InputError as exc:
        raise _reraise_as_config("payload", exc) from None
    diag = arr if arr.shape == (3,) else np.diag(arr)
    if np.any(np.abs(arr) > MAX_INERTIA_KGM2) or np.any(diag < MIN_INERTIA_KGM2):
        raise ConfigError(
            "payload.inertia",
            inertia_raw,
            f"moments from {MIN_INERTIA_KGM2:g} to {MAX_INERTIA_KGM2:g} kg m^2 "
            "(1 g at 1 mm to 1000 t at 30 m radius of gyration)",
        )
    return payload


def _superelement_payload(r: SectionReader, folder: Path) -> RigidPayload:
    """The rigid payload of ``[payload] superelement = "FILE.h5"`` (its boundary mass)."""
    from hexiso.io.superelement import read_superelement_file

    raw = r.raw("superelement")
    others = [k for k in PAYLOAD_KEYS if r.has(k)]
    if others:
        raise ConfigError(
            "payload." + others[0],
            r.table[others[0]],
            "no mass, center_of_mass or inertia with payload.superelement (the file's "
            "boundary mass is the payload)",
        )
    path = superelement_path("payload.superelement", raw, folder)
    r.finish()
    return read_superelement_file(path).superelement.to_payload()


def write_design(path: str | os.PathLike[str], doc: Mapping[str, Any], header: str = "") -> Path:
    """Write a design document as TOML (atomically) after checking that it loads back."""
    parse_design(doc)
    return write_text_atomic(path, dump_toml(doc, header))
