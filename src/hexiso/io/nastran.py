"""Nastran import: a layout file naming the matrices of an OP4 file (docs/superelement.md).

The layout (TOML) says which matrices of the OP4 file are the stiffness, the mass and
the output transformation, the optics, the interface point, the units, the modal
damping and the optical sensitivity::

    [superelement]
    op4 = "telescope.op4"
    stiffness = "KAA"
    mass = "MAA"
    output = "OTM"
    optics = ["M1", "M2", "detector"]
    interface_point = [0.0, 0.0, 0.0]
    units = "mm-t-s"
    modal_damping = 0.005
    cutoff_hz = 500.0               # optional: the reduction's modal cut-off
    [superelement.sensitivity]
    primary_focal_length = 360.0
    separation = 250.0
    magnification = 4.0

:func:`read_layout` checks it (every key within physical bounds, each matrix key naming
its own matrix); :func:`model_from_layout` reads the OP4 file (ASCII or
binary, single or double precision, through ``pyyeti.nastran.op4``: the ``nastran``
extra) and converts it to SI (:mod:`hexiso.structure.unit_systems`);
:func:`hexiso.io.layout_checks.convert_layout` also checks the model
(:func:`~hexiso.structure.model_checks.check_reduced_model`) and refuses a layout that
contradicts it: units in which the model is impossible, optics listed in an order the
output rows do not have, a cut-off below the model's modes.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import ConfigError, InputError
from hexiso.io.config import MAX_LENGTH_M
from hexiso.io.nastran_surfaces import SurfaceLayout, read_surfaces, surfaces_to_si
from hexiso.io.reader import SectionReader, check_number, load_toml
from hexiso.optics.sensitivity import prescription_sensitivity
from hexiso.structure.prescription import FIRST_ORDER_FIELDS, CassegrainPrescription
from hexiso.structure.reduced import ReducedModel
from hexiso.structure.unit_systems import (
    UNIT_SYSTEMS,
    UnitSystem,
    matrix_to_si,
    motion_scales,
    rows_to_si,
    unit_system,
)

__all__ = [
    "LAYOUT_KEYS",
    "MATRIX_KEYS",
    "MAX_CUTOFF_HZ",
    "MAX_MAGNIFICATION",
    "MAX_NAME_CHARACTERS",
    "MAX_OPTICS",
    "MAX_PRESCRIPTION_M",
    "MIN_PRESCRIPTION_M",
    "SENSITIVITY_KEYS",
    "Layout",
    "model_from_layout",
    "read_layout",
    "read_op4",
]

Array = NDArray[np.float64]

#: The keys of ``[superelement]``, every one required but ``cutoff_hz`` and ``surfaces``
#: (:mod:`hexiso.io.nastran_surfaces`).
LAYOUT_KEYS = (
    "op4",
    "stiffness",
    "mass",
    "output",
    "optics",
    "interface_point",
    "units",
    "modal_damping",
    "cutoff_hz",
    "sensitivity",
    "surfaces",
)
#: Highest modal cut-off of a layout, Hz: as every frequency of the analyses
#: (``jitter.fmax_hz`` at most 1e5 Hz).
MAX_CUTOFF_HZ = 1e5
#: The keys of ``[superelement.sensitivity]``: a prescription, or a matrix name.
SENSITIVITY_KEYS = (*FIRST_ORDER_FIELDS, "matrix")
#: The layout's keys that name a matrix of the OP4 file, each a different one.
MATRIX_KEYS = ("stiffness", "mass", "output", "sensitivity.matrix")
#: Longest matrix name: the OP4 format stores a name in 8 characters.
MAX_NAME_CHARACTERS = 8
#: Most optics: 1000, the ELT's 798 primary segments and its other mirrors; each adds six
#: output rows and six sensitivity columns.
MAX_OPTICS = 1000
#: Longest prescription length (primary focal length, separation), m: as every length of
#: the isolator (:data:`~hexiso.io.config.MAX_LENGTH_M`).
MAX_PRESCRIPTION_M = MAX_LENGTH_M
#: Smallest primary focal length or separation of a layout's prescription, m.
MIN_PRESCRIPTION_M = 1e-3
#: Largest secondary magnification: as the ``[telescope]`` key ``magnification``.
MAX_MAGNIFICATION = 1000.0
_WHY_LENGTH = "100 m: 20 times the largest launcher fairing radius"


@dataclass(frozen=True)
class Layout:
    """A layout file's content (lengths in the file's length unit).

    Attributes
    ----------
    path : Path
        The layout file.
    op4 : Path
        The OP4 file (relative paths are taken from the layout's folder).
    stiffness, mass, output : str
        Matrix names in the OP4 file.
    optics : tuple of str
        The optics, in the order of the output rows (6 rows each).
    interface_point : (3,) ndarray
        In {P}, in the file's length unit.
    units : str
        A name of :data:`~hexiso.structure.unit_systems.UNIT_SYSTEMS`.
    modal_damping : float or tuple of float
        One damping ratio for every mode, or one per mode.
    prescription : CassegrainPrescription or None
        The sensitivity's first-order prescription, lengths in the file's unit.
    sensitivity_matrix : str or None
        The sensitivity's matrix name in the OP4 file (when no prescription).
    cutoff_hz : float
        The reduction's modal cut-off, Hz (0: not given).
    surfaces : tuple of SurfaceLayout
        The optical surfaces' grid points (``[superelement.surfaces]``; none by default).
    """

    path: Path
    op4: Path
    stiffness: str
    mass: str
    output: str
    optics: tuple[str, ...]
    interface_point: Array
    units: str
    modal_damping: float | tuple[float, ...]
    prescription: CassegrainPrescription[None] | None
    sensitivity_matrix: str | None
    cutoff_hz: float = 0.0
    surfaces: tuple[SurfaceLayout, ...] = ()


def _name(r: SectionReader, key: str) -> str:
    value = r.string(key)
    name = value.strip()
    if not 1 <= len(name) <= MAX_NAME_CHARACTERS:
        raise ConfigError(
            r.field(key),
            value,
            f"a matrix name of the OP4 file: 1 to {MAX_NAME_CHARACTERS} characters (the "
            "format's name field)",
        )
    return name


def _distinct(names: dict[str, str | None]) -> None:
    """Each matrix key names its own matrix (OP4 names compared without case)."""
    seen: dict[str, str] = {}
    for key, name in names.items():
        if name is None:
            continue
        if name.lower() in seen:
            first = seen[name.lower()]
            raise ConfigError(
                f"superelement.{key}",
                name,
                f"a matrix other than superelement.{first} = {names[first]!r}: "
                f"{', '.join(MATRIX_KEYS)} each name their own matrix (compared without case)",
            )
        seen[name.lower()] = key


def _damping(r: SectionReader) -> float | tuple[float, ...]:
    value = r.raw("modal_damping")
    if isinstance(value, list):
        out = tuple(_ratio(r.field(f"modal_damping[{i}]"), v) for i, v in enumerate(value, start=1))
        if not out:
            raise ConfigError(r.field("modal_damping"), value, "a damping ratio or a list")
        return out
    return _ratio(r.field("modal_damping"), value)


def _ratio(name: str, value: Any) -> float:
    x = check_number(name, value)
    if not 0 <= x < 1:
        raise ConfigError(
            name,
            value,
            "a damping ratio in [0, 1) (fraction of critical: at 1 a mode is critically "
            "damped and no longer vibrates)",
        )
    return x


def _sensitivity(
    r: SectionReader, units: UnitSystem
) -> tuple[CassegrainPrescription[None] | None, str | None]:
    s = r.table_of("sensitivity", known=SENSITIVITY_KEYS)
    given = [k for k in FIRST_ORDER_FIELDS if s.has(k)]
    if s.has("matrix"):
        if given:
            raise ConfigError(
                s.field(given[0]), s.raw(given[0]), "either a prescription or matrix, not both"
            )
        return None, _name(s, "matrix")
    if not given:
        raise ConfigError(
            s.field("matrix"),
            "missing",
            "a matrix name, or primary_focal_length, separation and magnification",
        )
    values = [_prescription_value(s, k, units) for k in FIRST_ORDER_FIELDS]
    return CassegrainPrescription.first_order(*values).validate(s.name), None


def _length_unit(units: UnitSystem) -> str:
    """The length unit's name (``"mm"``, ``"m"``)."""
    return units.description.split(",", 1)[0]


def _prescription_value(s: SectionReader, key: str, units: UnitSystem) -> float:
    """A prescription number: a length up to 100 m (in the file's unit), or the
    magnification, up to :data:`MAX_MAGNIFICATION`."""
    if key == "magnification":
        return s.number(
            key,
            minimum=0.0,
            maximum=MAX_MAGNIFICATION,
            strict=True,
            why="the bound of the [telescope] key magnification",
        )
    try:
        return s.number(
            key,
            minimum=MIN_PRESCRIPTION_M / units.length,
            maximum=MAX_PRESCRIPTION_M / units.length,
            unit=_length_unit(units),
            why=f"at least 1 mm, below any telescope's; at most {_WHY_LENGTH}",
        )
    except ConfigError:
        _prescription_units(s, key, units)
        raise


def _prescription_units(s: SectionReader, key: str, units: UnitSystem) -> None:
    """Refuse ``superelement.units`` when a prescription length outside its bounds is
    within them read in another unit system (360 mm given with ``units = "SI"``)."""
    value = s.raw(key)
    if isinstance(value, bool) or not isinstance(value, int | float):
        return
    for name, other in UNIT_SYSTEMS.items():
        metres = float(value) * other.length
        if other.length != units.length and MIN_PRESCRIPTION_M <= metres <= MAX_PRESCRIPTION_M:
            raise ConfigError(
                "superelement.units",
                units.name,
                f"the unit system of the file: {s.field(key)} = {value!r} is "
                f"{float(value) * units.length:g} m read as {units.name}, outside 1 mm to "
                f"100 m; the layout reads as {name} ({metres:g} m)",
            )


def _interface_point(r: SectionReader, units: UnitSystem) -> Array:
    """The interface point, in the file's length unit, each coordinate within 100 m."""
    unit = _length_unit(units)
    point = r.array("interface_point", (3,), unit=unit)
    limit = MAX_LENGTH_M / units.length
    if np.any(np.abs(point) > limit):
        raise ConfigError(
            r.field("interface_point"),
            r.raw("interface_point"),
            f"coordinates within +-{limit:g} {unit} ({_WHY_LENGTH})",
        )
    return point


def _optics(r: SectionReader) -> tuple[str, ...]:
    """The optics: 1 to :data:`MAX_OPTICS` distinct, non-empty names."""
    optics = r.raw("optics")
    if (
        not isinstance(optics, list)
        or not optics
        or not all(isinstance(o, str) and o for o in optics)
    ):
        raise ConfigError(r.field("optics"), optics, "a list of optic names")
    if len(optics) > MAX_OPTICS:
        raise ConfigError(
            r.field("optics"),
            f"{len(optics)} names",
            f"at most {MAX_OPTICS} optics (the ELT's 798 primary segments and its mirrors)",
        )
    if len(set(optics)) != len(optics):
        raise ConfigError(r.field("optics"), optics, "distinct optic names")
    return tuple(optics)


def read_layout(path: str | os.PathLike[str]) -> Layout:
    """Read and check a layout file (module docstring).

    Raises
    ------
    ConfigError
        For a missing file, an unknown or missing key, a value of the wrong kind or
        outside its bounds (lengths within 100 m, :data:`MAX_OPTICS` optics, damping
        ratios in [0, 1), matrix names of 1 to 8 characters, a cut-off in (0, 1e5] Hz),
        or two matrix keys that name the same matrix.
    """
    p = Path(path)
    doc = load_toml(p)
    unknown = sorted(set(doc) - {"superelement"})
    if unknown:
        raise ConfigError(
            unknown[0], doc[unknown[0]], "a layout file has one section, [superelement]"
        )
    if "superelement" not in doc:
        raise ConfigError("superelement", "missing", "a [superelement] section")
    r = SectionReader("superelement", doc["superelement"], LAYOUT_KEYS)
    raw_op4 = r.string("op4")
    if not raw_op4.strip():
        raise ConfigError(r.field("op4"), raw_op4, "the path of an OP4 file")
    op4 = Path(raw_op4)
    optics = _optics(r)
    units = r.string("units", choices=tuple(UNIT_SYSTEMS))
    system = UNIT_SYSTEMS[units]
    prescription, matrix = _sensitivity(r, system)
    if prescription is not None and len(optics) != 3:
        raise ConfigError(
            r.field("optics"),
            list(optics),
            "three optics (primary, secondary, focal plane, in that order) with a "
            "prescription; give sensitivity.matrix for other optics",
        )
    names = {key: _name(r, key) for key in ("stiffness", "mass", "output")}
    surfaces = read_surfaces(r.table_of("surfaces") if r.has("surfaces") else None,
                             p.resolve().parent)  # fmt: skip
    rows = {f"surfaces.{x.name}.rows": x.rows for x in surfaces}
    _distinct({**names, "sensitivity.matrix": matrix, **rows})
    return Layout(
        path=p,
        op4=op4 if op4.is_absolute() else p.resolve().parent / op4,
        stiffness=names["stiffness"],
        mass=names["mass"],
        output=names["output"],
        optics=optics,
        interface_point=_interface_point(r, system),
        units=units,
        modal_damping=_damping(r),
        prescription=prescription,
        sensitivity_matrix=matrix,
        cutoff_hz=_cutoff(r),
        surfaces=surfaces,
    )


def _cutoff(r: SectionReader) -> float:
    """The optional modal cut-off, Hz: > 0, at most :data:`MAX_CUTOFF_HZ` (0: not given)."""
    if not r.has("cutoff_hz"):
        return 0.0
    return r.number(
        "cutoff_hz",
        minimum=0.0,
        maximum=MAX_CUTOFF_HZ,
        strict=True,
        unit="Hz",
        why="a frequency above 0 and at most 1e5 Hz, as every frequency of the analyses",
    )


def read_op4(path: str | os.PathLike[str], names: tuple[str, ...]) -> dict[str, Array]:
    """The named matrices of an OP4 file (names compared without case), dense, float.

    Parameters
    ----------
    path : path-like
        An OP4 file: ASCII or binary, single or double precision, either byte order.
    names : tuple of str
        The matrices wanted.

    Returns
    -------
    dict of str to ndarray
        ``{name: matrix}`` under the names as given.

    Raises
    ------
    InputError
        When the reader is not installed, the file cannot be read, or a name is missing
        (the message lists the names in the file).
    """
    try:
        from pyyeti.nastran import op4
    except ImportError:
        raise InputError(
            "superelement.op4",
            str(path),
            "the OP4 reader: install the nastran extra (pip install 'hexiso[nastran]')",
        ) from None
    p = Path(path)
    if not p.is_file():
        raise InputError("superelement.op4", str(p), "an existing OP4 file (not found)")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            found = op4.read(str(p), into="dct", justmatrix=True, sparse=False)
    except Exception as exc:  # the reader's errors are of many kinds on a bad file
        raise InputError(
            "superelement.op4", str(p), f"a readable OP4 file ({type(exc).__name__}: {exc})"
        ) from None
    lower = {k.lower(): v for k, v in found.items()}
    out = {}
    for name in names:
        if name.lower() not in lower:
            have = ", ".join(k.upper() for k in found) or "none"
            raise InputError(
                name, "not in the OP4 file", f"a matrix of {p.name} (it holds: {have})"
            )
        value = np.asarray(lower[name.lower()])
        if np.iscomplexobj(value):
            raise InputError(name, "a complex matrix", "a real matrix")
        out[name] = np.asarray(value, dtype=float)
    return out


def _square(name: str, A: Array, n: int | None = None) -> None:
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise InputError(name, A.shape, "a square matrix")
    if n is not None and A.shape[0] != n:
        raise InputError(name, A.shape, f"a {n} x {n} matrix, the size of the stiffness")


def _to_si(name: str, raw: Array, convert: Callable[[Array], Array]) -> Array:
    """``convert(raw)``, refused for an entry the conversion takes beyond the float range
    (a non-finite entry of the file is left to the model's checks, which name it)."""
    with np.errstate(over="ignore", invalid="ignore"):
        si = np.asarray(convert(raw))
    grown = np.isfinite(raw) & ~np.isfinite(si)
    if grown.any():
        first = tuple(int(i) for i in np.argwhere(grown)[0])
        raise InputError(
            name,
            f"{int(grown.sum())} entries beyond the float range in SI (the first, at "
            f"{first}, is {raw[first]:g})",
            "entries that stay finite when converted to SI",
        )
    return si


def model_from_layout(layout: Layout) -> ReducedModel:
    """The reduced model a layout describes, converted to SI (not checked: see
    :func:`hexiso.structure.model_checks.check_reduced_model`).

    Raises
    ------
    InputError
        For a missing matrix, a non-square or mismatched one, non-finite entries (or
        entries the conversion to SI takes beyond the float range), an output with the
        wrong row count, or a damping list of the wrong length.
    """
    names = [layout.stiffness, layout.mass, layout.output]
    if layout.sensitivity_matrix is not None:
        names.append(layout.sensitivity_matrix)
    names += [x.rows for x in layout.surfaces]
    mats = read_op4(layout.op4, tuple(names))
    K, M, O = mats[layout.stiffness], mats[layout.mass], mats[layout.output]
    _square(layout.stiffness, K)
    n = K.shape[0]
    _square(layout.mass, M, n)
    units = unit_system(layout.units, "superelement.units")
    k = len(layout.optics)
    y = motion_scales(units, k)
    prescription = None
    if layout.prescription is not None:
        p = layout.prescription
        prescription = CassegrainPrescription.first_order(
            p.primary_focal_length * units.length, p.separation * units.length, p.magnification
        )
        L = prescription_sensitivity(prescription)
    else:
        Lf = mats[str(layout.sensitivity_matrix)]
        name = str(layout.sensitivity_matrix)
        scale = units.length / y[None, :]
        L = _to_si(name, Lf, lambda A: A * scale) if Lf.shape == (2, 6 * k) else Lf
    damping = layout.modal_damping
    if isinstance(damping, tuple) and len(damping) != n - 6:
        raise InputError(
            "superelement.modal_damping",
            f"{len(damping)} values",
            f"one number, or {n - 6} (one per mode)",
        )
    labels = {
        "stiffness": layout.stiffness,
        "mass": layout.mass,
        "outputs": layout.output,
        "sensitivity": layout.sensitivity_matrix
        or f"superelement.sensitivity ({', '.join(FIRST_ORDER_FIELDS)})",
        "modal_damping": "superelement.modal_damping",
        "optics": "superelement.optics",
    }
    finite = all(np.all(np.isfinite(A)) for A in (K, M))
    if finite:
        K = _to_si(layout.stiffness, K, lambda A: matrix_to_si(units, A))
        M = _to_si(layout.mass, M, lambda A: matrix_to_si(units, A))
    if O.ndim == 2 and O.shape == (6 * k, n):
        O = _to_si(layout.output, O, lambda A: rows_to_si(units, A, y))
    return ReducedModel(
        stiffness=K,
        mass=M,
        outputs=O,
        optics=layout.optics,
        sensitivity=L,
        modal_damping=np.asarray(damping, float),
        interface_point=layout.interface_point * units.length,
        prescription=prescription,
        cutoff_hz=layout.cutoff_hz,
        source_units=units.name,
        source=f"Nastran OP4 {layout.op4.name}: {', '.join(names)}",
        labels=labels,
        surfaces=surfaces_to_si(layout.surfaces, mats, units, n),
    )
