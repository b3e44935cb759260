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
    [superelement.sensitivity]
    primary_focal_length = 360.0
    separation = 250.0
    magnification = 4.0

:func:`read_layout` checks it; :func:`model_from_layout` reads the OP4 file (ASCII or
binary, single or double precision, through ``pyyeti.nastran.op4``: the ``nastran``
extra) and converts it to SI (:mod:`hexiso.structure.unit_systems`).
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import ConfigError, InputError
from hexiso.io.reader import SectionReader, check_number, load_toml
from hexiso.optics.sensitivity import prescription_sensitivity
from hexiso.structure.prescription import FIRST_ORDER_FIELDS, CassegrainPrescription
from hexiso.structure.reduced import ReducedModel
from hexiso.structure.unit_systems import (
    UNIT_SYSTEMS,
    matrix_to_si,
    motion_scales,
    rows_to_si,
    unit_system,
)

__all__ = [
    "LAYOUT_KEYS",
    "SENSITIVITY_KEYS",
    "Layout",
    "model_from_layout",
    "read_layout",
    "read_op4",
]

Array = NDArray[np.float64]

#: The keys of ``[superelement]``, every one required.
LAYOUT_KEYS = (
    "op4",
    "stiffness",
    "mass",
    "output",
    "optics",
    "interface_point",
    "units",
    "modal_damping",
    "sensitivity",
)
#: The keys of ``[superelement.sensitivity]``: a prescription, or a matrix name.
SENSITIVITY_KEYS = (*FIRST_ORDER_FIELDS, "matrix")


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


def _name(r: SectionReader, key: str) -> str:
    value = r.string(key)
    if not value.strip():
        raise ConfigError(r.field(key), value, "a matrix name of the OP4 file")
    return value.strip()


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
        raise ConfigError(name, value, "a damping ratio in [0, 1) (fraction of critical)")
    return x


def _sensitivity(r: SectionReader) -> tuple[CassegrainPrescription[None] | None, str | None]:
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
    values = [s.number(k, strict=True, minimum=0.0) for k in FIRST_ORDER_FIELDS]
    return CassegrainPrescription.first_order(*values).validate(s.name), None


def read_layout(path: str | os.PathLike[str]) -> Layout:
    """Read and check a layout file (module docstring).

    Raises
    ------
    ConfigError
        For a missing file, an unknown or missing key, or a value of the wrong kind.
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
    op4 = Path(r.string("op4"))
    optics = r.raw("optics")
    if (
        not isinstance(optics, list)
        or not optics
        or not all(isinstance(o, str) and o for o in optics)
    ):
        raise ConfigError(r.field("optics"), optics, "a list of optic names")
    if len(set(optics)) != len(optics):
        raise ConfigError(r.field("optics"), optics, "distinct optic names")
    units = r.string("units", choices=tuple(UNIT_SYSTEMS))
    prescription, matrix = _sensitivity(r)
    if prescription is not None and len(optics) != 3:
        raise ConfigError(
            r.field("optics"),
            optics,
            "three optics (primary, secondary, focal plane, in that order) with a "
            "prescription; give sensitivity.matrix for other optics",
        )
    return Layout(
        path=p,
        op4=op4 if op4.is_absolute() else p.resolve().parent / op4,
        stiffness=_name(r, "stiffness"),
        mass=_name(r, "mass"),
        output=_name(r, "output"),
        optics=tuple(optics),
        interface_point=r.array("interface_point", (3,)),
        units=units,
        modal_damping=_damping(r),
        prescription=prescription,
        sensitivity_matrix=matrix,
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


def model_from_layout(layout: Layout) -> ReducedModel:
    """The reduced model a layout describes, converted to SI (not checked: see
    :func:`hexiso.structure.model_checks.check_reduced_model`).

    Raises
    ------
    InputError
        For a missing matrix, a non-square or mismatched one, non-finite entries, an
        output with the wrong row count, or a damping list of the wrong length.
    """
    names = [layout.stiffness, layout.mass, layout.output]
    if layout.sensitivity_matrix is not None:
        names.append(layout.sensitivity_matrix)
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
        L = Lf * units.length / y[None, :] if Lf.shape == (2, 6 * k) else Lf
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
        "sensitivity": layout.sensitivity_matrix or "superelement.sensitivity",
        "modal_damping": "superelement.modal_damping",
        "optics": "superelement.optics",
    }
    finite = all(np.all(np.isfinite(A)) for A in (K, M))
    return ReducedModel(
        stiffness=matrix_to_si(units, K) if finite else K,
        mass=matrix_to_si(units, M) if finite else M,
        outputs=rows_to_si(units, O, y) if O.ndim == 2 and O.shape == (6 * k, n) else O,
        optics=layout.optics,
        sensitivity=L,
        modal_damping=np.asarray(damping, float),
        interface_point=layout.interface_point * units.length,
        prescription=prescription,
        source_units=units.name,
        source=f"Nastran OP4 {layout.op4.name}: {', '.join(names)}",
        labels=labels,
    )
