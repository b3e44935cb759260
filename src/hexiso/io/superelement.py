"""The superelement file: a reduced model with its optics, in HDF5 (docs/superelement.md).

- :func:`write_superelement_file`: a :class:`~hexiso.structure.reduced.ReducedModel` to
  a file, written atomically (:func:`hexiso.infra.output.write_bytes_atomic`);
- :func:`read_reduced_model`: a file's content, checked for its schema only (shapes,
  finite numbers, names; every object the file's own, reached through no soft or
  external link), for ``hexiso superelement check``;
- :func:`read_superelement_file`: the content checked
  (:func:`~hexiso.structure.model_checks.check_reduced_model`) and put on the
  coordinates the coupled models take (an
  :class:`~hexiso.structure.reduced.ImportedSuperelement`);
- :func:`export_telescope`: the built-in telescope's superelement to a file;

The file is SI (m, kg, s, rad) whatever units the model came in.
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hexiso._version import __version__
from hexiso.errors import InputError
from hexiso.infra.output import write_bytes_atomic
from hexiso.optics.imported import telescope_reduced_model
from hexiso.optics.sensitivity import prescription_sensitivity
from hexiso.structure.modal_form import ModalData
from hexiso.structure.model_checks import check_reduced_model
from hexiso.structure.prescription import FIRST_ORDER_FIELDS, CassegrainPrescription
from hexiso.structure.reduced import (
    ImportedSuperelement,
    ReducedModel,
    SurfaceRows,
    import_reduced_model,
)

if TYPE_CHECKING:
    from hexiso.structure.superelement import Superelement
    from hexiso.telescope.design import TelescopeDesign
    from hexiso.telescope.model import TelescopeModel

__all__ = [
    "FORMAT",
    "MAX_DATASET_SIZE",
    "VERSION",
    "export_telescope",
    "read_reduced_model",
    "read_superelement_file",
    "write_superelement_file",
]

#: The ``format`` attribute of the file's root group.
FORMAT = "hexiso-superelement"
#: The schema version this hexiso writes and reads.
VERSION = 1

_MODAL = ("frequencies_hz", "damping", "interface_shapes", "optic_shapes", "rigid_body_mass")
_PRESCRIPTION = FIRST_ORDER_FIELDS

#: Units and meaning of each dataset, written as its attributes.
_DESCRIPTIONS = {
    "interface_point": ("m", "the rigid interface point in {P}"),
    "matrices/stiffness": ("SI", "K on [x y z rx ry rz of the interface point, q]"),
    "matrices/mass": ("SI", "M on the same coordinates"),
    "matrices/modal_damping": ("1", "damping ratio of each fixed-interface mode"),
    "modal/frequencies_hz": ("Hz", "free-free natural frequencies"),
    "modal/damping": ("1", "damping ratio of each mode"),
    "modal/interface_shapes": ("SI", "mass-normalised shapes at the interface point (6 x N)"),
    "modal/optic_shapes": ("SI", "mass-normalised optic rigid-body motions (6 k x N)"),
    "modal/rigid_body_mass": ("SI", "rigid-body mass about the interface point"),
    "optics/rows": ("m, rad per coordinate", "x y z rx ry rz of each optic (6 k x n)"),
    "optics/reference_points": ("m", "the point each optic's motion is about, in {P}"),
    "sensitivity/matrix": ("m per m, m per rad", "image motion dx dy per optic motion"),
    "surfaces/rows": ("m per coordinate", "x y z of each surface point (3 k x n)"),
    "surfaces/coordinates": ("m", "the surface points in {P} (k x 3)"),
    "surfaces/weights": ("m^2", "each point's tributary area"),
    "surfaces/vertex": ("m", "the surface's vertex in {P}, its axis along z"),
}


def _h5py() -> Any:
    import h5py

    return h5py


def _dataset(f: Any, name: str, data: Any) -> None:
    ds = f.create_dataset(name, data=np.asarray(data, float))
    parts = name.split("/")
    key = f"surfaces/{parts[-1]}" if parts[0] == "surfaces" else name  # one per surface
    unit, text = _DESCRIPTIONS[key]
    ds.attrs["unit"] = unit
    ds.attrs["description"] = text


def write_superelement_file(path: str | os.PathLike[str], model: ReducedModel) -> Path:
    """Write a reduced model to a superelement file (docs/superelement.md), atomically.

    Parameters
    ----------
    path : path-like
        The file (``.h5``); an existing file is replaced (check it with
        :func:`hexiso.infra.output.check_output_file` first).
    model : ReducedModel
        In SI; the modal form is written as its modes.

    Returns
    -------
    Path
    """
    h5py = _h5py()
    buf = io.BytesIO()
    with h5py.File(buf, "w") as f:
        attrs = {
            "format": FORMAT,
            "version": VERSION,
            "form": model.form,
            "units": "SI",
            "length_unit": "m",
            "mass_unit": "kg",
            "time_unit": "s",
            "angle_unit": "rad",
            "source_units": model.source_units,
            "source": model.source,
            "cutoff_hz": float(model.cutoff_hz),
            "written_by": f"hexiso {__version__}",
        }
        f.attrs.update(attrs)
        _dataset(f, "interface_point", model.interface_point)
        if model.modal is None:
            _dataset(f, "matrices/stiffness", model.stiffness)
            _dataset(f, "matrices/mass", model.mass)
            _dataset(f, "matrices/modal_damping", model.modal_damping)
        else:
            for name in _MODAL:
                _dataset(f, f"modal/{name}", getattr(model.modal, name))
        opt = f.require_group("optics")
        opt.attrs["names"] = np.array(model.optics, dtype=h5py.string_dtype())
        if model.modal is None:
            _dataset(f, "optics/rows", model.outputs)
        if model.reference_points is not None:
            _dataset(f, "optics/reference_points", model.reference_points)
        _dataset(f, "sensitivity/matrix", model.sensitivity)
        sens = f["sensitivity"]
        if model.prescription is not None:
            for key in _PRESCRIPTION:
                sens.attrs[key] = float(getattr(model.prescription, key))
        if model.efl is not None:
            sens.attrs["efl"] = float(model.efl)
        _write_surfaces(f, model)
    return write_bytes_atomic(path, buf.getvalue())


#: The attributes of each ``/surfaces/<name>`` group (docs/superelement.md).
_SURFACE_ATTRS = ("radius_of_curvature", "conic", "outer_radius", "pupil_sign")
_SURFACE_DATA = ("rows", "coordinates", "weights", "vertex")


def _write_surfaces(f: Any, model: ReducedModel) -> None:
    """``/surfaces``: each optical surface's grid points (the matrices form only)."""
    if not model.surfaces:
        return
    if model.modal is not None:
        raise InputError("surfaces", model.form, "the matrices form (rows on its coordinates)")
    g = f.require_group("surfaces")
    g.attrs["names"] = np.array([x.name for x in model.surfaces], dtype=_h5py().string_dtype())
    for x in model.surfaces:
        for key in _SURFACE_DATA:
            _dataset(f, f"surfaces/{x.name}/{key}", getattr(x, key))
        for key in _SURFACE_ATTRS:
            f[f"surfaces/{x.name}"].attrs[key] = float(getattr(x, key))


def _read_surfaces(f: Any) -> tuple[SurfaceRows, ...]:
    """``/surfaces`` (none without the group)."""
    attrs = _attrs(f, "surfaces")
    if attrs is None:
        return ()
    if "names" not in attrs:
        raise InputError("/surfaces", "no names", "a group with the attribute names")
    out = []
    for name in (_text(x) for x in np.atleast_1d(attrs["names"])):
        data = {key: _read(f, f"surfaces/{name}/{key}") for key in _SURFACE_DATA}
        a = _attrs(f, f"surfaces/{name}")
        nums = {key: _number(a, key, f"/surfaces/{name}.{key}") for key in _SURFACE_ATTRS}
        out.append(
            SurfaceRows(
                name, data["rows"], data["coordinates"], data["weights"], data["vertex"],
                nums["radius_of_curvature"], nums["conic"], nums["outer_radius"],
                nums["pupil_sign"],
            )
        )  # fmt: skip
    return tuple(out)


# ----------------------------------------------------------------------------- reading
#: What a name of the schema must be: the file's own dataset or group, reached through
#: hard links only (docs/superelement.md, "Links").
_LINKS = (
    "a dataset or group stored in the file itself (soft and external links are refused: "
    "a superelement file holds its whole model, checked as one file)"
)
#: Most numbers of one dataset: 1e8 (800 MB as float64), a 10,000-coordinate matrix;
#: the checks' dense eigen-solutions of a larger model would take hours.
MAX_DATASET_SIZE = 100_000_000


def _open(path: str | os.PathLike[str]) -> Any:
    h5py = _h5py()
    p = Path(path)
    if not p.is_file():
        what = "a folder" if p.is_dir() else "not found"
        raise InputError("FILE", str(p), f"an existing superelement file ({what})")
    try:
        return h5py.File(p, "r")
    except OSError as exc:
        raise InputError("FILE", str(p), f"an HDF5 superelement file ({exc})") from None


def _link_text(link: Any) -> str:
    """A soft or external link in words (its target, not followed)."""
    h5py = _h5py()
    if isinstance(link, h5py.ExternalLink):
        return f"an external link to {link.filename}:{link.path}"
    if isinstance(link, h5py.SoftLink):
        return f"a soft link to {link.path}"
    return "a link of another kind"


def _node(f: Any, name: str) -> Any:
    """The object at ``name`` (``"matrices/mass"``), or None when absent.

    Every part of the path must be a hard link (the file's own object): a soft or an
    external link is refused before it is followed, so that a dangling link, a loop of
    links or another file never reaches the reader (:data:`_LINKS`).
    """
    h5py = _h5py()
    node, path = f, ""
    for part in name.split("/"):
        if not isinstance(node, h5py.Group):
            raise InputError(path, "a dataset", "a group of the schema (docs/superelement.md)")
        path += "/" + part
        try:
            link = node.get(part, getlink=True)
        except TypeError:  # a user-defined link: h5py knows no class for it
            link = "a user-defined link"
        if link is None:
            return None
        if not isinstance(link, h5py.HardLink):
            shown = link if isinstance(link, str) else _link_text(link)
            raise InputError(path, shown, _LINKS)
        node = node[part]
    return node


def _read(f: Any, name: str, required: bool = True) -> Any:
    ds = _node(f, name)
    if ds is None:
        if not required:
            return None
        raise InputError(f"/{name}", "missing", "a dataset of the schema (docs/superelement.md)")
    if not hasattr(ds, "dtype") or ds.dtype.kind not in "fiu":
        raise InputError(f"/{name}", getattr(ds, "dtype", "a group"), "a dataset of numbers")
    if ds.is_virtual or ds.external:
        what = "a virtual dataset" if ds.is_virtual else "a dataset stored in another file"
        raise InputError(f"/{name}", what, _LINKS)
    if ds.size > MAX_DATASET_SIZE:
        raise InputError(
            f"/{name}",
            f"{ds.size} numbers",
            f"at most {MAX_DATASET_SIZE:.0e} numbers (800 MB: a 10,000-coordinate matrix)",
        )
    try:
        return np.asarray(ds[()], float)
    except OSError as exc:
        raise InputError(f"/{name}", "unreadable", f"a readable dataset ({exc})") from None


def _attrs(f: Any, name: str) -> Any:
    """The attributes of the group at ``name`` (hard links only: :func:`_node`), or None."""
    node = _node(f, name)
    return None if node is None else node.attrs


def _number(attrs: Any, name: str, where: str) -> float:
    """A numeric attribute as float; :class:`InputError` naming it otherwise."""
    value = attrs[name]
    try:
        return float(value)
    except (TypeError, ValueError):
        raise InputError(where, _text(value), "a number") from None


def _text(value: Any) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def _header(f: Any) -> str:
    fmt = _text(f.attrs.get("format", ""))
    if fmt != FORMAT:
        raise InputError("/format", fmt or "missing", f'"{FORMAT}": a hexiso superelement file')
    version = f.attrs.get("version")
    version = version.item() if isinstance(version, np.generic) else version
    if not isinstance(version, int) or not 1 <= version <= VERSION:
        raise InputError(
            "/version", version, f"a schema version this hexiso reads ({VERSION} and earlier)"
        )
    form = _text(f.attrs.get("form", ""))
    if form not in ("matrices", "modal"):
        raise InputError("/form", form or "missing", '"matrices" or "modal"')
    units = _text(f.attrs.get("units", ""))
    if units != "SI":
        raise InputError("/units", units or "missing", '"SI" (the file is stored in SI)')
    return form


def _sensitivity(f: Any, k: int) -> tuple[Any, CassegrainPrescription[None] | None, float | None]:
    attrs = _attrs(f, "sensitivity")
    if attrs is None:
        raise InputError("/sensitivity", "missing", "a group with a matrix or a prescription")
    given = [key for key in _PRESCRIPTION if key in attrs]
    prescription = None
    if given:
        if len(given) != len(_PRESCRIPTION):
            missing = sorted(set(_PRESCRIPTION) - set(given))
            raise InputError("/sensitivity", f"missing {missing}", "all three prescription values")
        prescription = CassegrainPrescription.first_order(
            *(_number(attrs, key, f"/sensitivity {key}") for key in _PRESCRIPTION)
        ).validate("/sensitivity")
    L = _read(f, "sensitivity/matrix", required=prescription is None)
    if L is None and prescription is not None:
        if k != 3:
            raise InputError(
                "/sensitivity/matrix",
                "missing",
                f"a 2 x {6 * k} matrix (a prescription needs 3 optics)",
            )
        L = prescription_sensitivity(prescription)
    efl = _number(attrs, "efl", "/sensitivity efl") if "efl" in attrs else None
    return L, prescription, efl


def _labels(form: str) -> dict[str, str]:
    if form == "modal":
        return {
            "stiffness": "/modal/frequencies_hz",
            "mass": "/modal/interface_shapes",
            "outputs": "/modal/optic_shapes",
            "sensitivity": "/sensitivity/matrix",
            "optics": "/optics names",
        }
    return {
        "stiffness": "/matrices/stiffness",
        "mass": "/matrices/mass",
        "outputs": "/optics/rows",
        "sensitivity": "/sensitivity/matrix",
        "modal_damping": "/matrices/modal_damping",
        "optics": "/optics names",
    }


def read_reduced_model(path: str | os.PathLike[str]) -> ReducedModel:
    """A superelement file's content, its schema checked (not the model: see
    :func:`read_superelement_file`).

    Raises
    ------
    InputError
        For a file that is missing, not HDF5, of another format or a later version, or
        whose datasets are missing, of the wrong shape or not finite; for a name of the
        schema that is a soft or external link (followed by no reader: every object must
        be the file's own), a virtual dataset or one stored in another file, a dataset of
        more than :data:`MAX_DATASET_SIZE` numbers.
    """
    with _open(path) as f:
        form = _header(f)
        names = _attrs(f, "optics")
        if names is None or "names" not in names:
            raise InputError("/optics", "missing", "a group with the attribute names")
        optics = tuple(_text(s) for s in np.atleast_1d(names["names"]))
        L, prescription, efl = _sensitivity(f, len(optics))
        has_cutoff = "cutoff_hz" in f.attrs
        common: dict[str, Any] = {
            "interface_point": _read(f, "interface_point"),
            "prescription": prescription,
            "efl": efl,
            "reference_points": _read(f, "optics/reference_points", required=False),
            "cutoff_hz": _number(f.attrs, "cutoff_hz", "/cutoff_hz") if has_cutoff else 0.0,
            "source_units": _text(f.attrs.get("source_units", "SI")),
            "source": _text(f.attrs.get("source", "")),
            "labels": _labels(form),
        }
        if form == "modal":
            modal = ModalData(*(_read(f, f"modal/{name}") for name in _MODAL))
            return ReducedModel.from_modal(modal, optics, L, **common)
        common["surfaces"] = _read_surfaces(f)
        return ReducedModel(
            stiffness=_read(f, "matrices/stiffness"),
            mass=_read(f, "matrices/mass"),
            outputs=_read(f, "optics/rows"),
            optics=optics,
            sensitivity=L,
            modal_damping=_read(f, "matrices/modal_damping"),
            **common,
        )


def read_superelement_file(path: str | os.PathLike[str]) -> ImportedSuperelement:
    """Read a superelement file, check the model and give its superelement.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    ImportedSuperelement
        The Craig-Bampton superelement (boundary at O_P), its damping, the optics' rows,
        the sensitivity and the EFL.

    Raises
    ------
    InputError
        As :func:`read_reduced_model`, and for the first check of docs/superelement.md
        that fails.
    """
    model = read_reduced_model(path)
    check_reduced_model(model).raise_on_failure()
    return import_reduced_model(model)


def export_telescope(
    model: TelescopeModel,
    superelement: Superelement,
    design: TelescopeDesign,
    path: str | os.PathLike[str],
    *,
    modal_damping: float = 0.005,
) -> Path:
    """Write the built-in telescope's superelement to a superelement file.

    Parameters
    ----------
    model : hexiso.telescope.TelescopeModel
        The FE model (for the file's description: DOF and elements).
    superelement : hexiso.structure.superelement.Superelement
        Its Craig-Bampton reduction (``Superelement.from_telescope``).
    design : hexiso.telescope.TelescopeDesign
        For the optics' vertices and the prescription.
    path : path-like
        The ``.h5`` file (replaced when it exists).
    modal_damping : float
        Damping ratio of every fixed-interface mode.

    Returns
    -------
    Path
    """
    source = (
        f"hexiso built-in telescope: {model.ndof} DOF, {model.mesh.tets.shape[0]} "
        f"tetrahedra; {superelement.n_modes} fixed-interface modes to "
        f"{superelement.cutoff_hz:g} Hz"
    )
    reduced = telescope_reduced_model(
        superelement, design, modal_damping=modal_damping, source=source
    )
    check_reduced_model(reduced).raise_on_failure()
    return write_superelement_file(path, reduced)
