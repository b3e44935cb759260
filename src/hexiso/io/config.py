"""Design files: TOML reading, validation and writing.

A design file has the sections ``[hexapod]``, ``[struts]`` and ``[payload]`` (see the
user guide); other sections (``[design]``, ``[telescope]``, ...) are read by the modules
they belong to, with the same :class:`SectionReader` so that their errors look alike.
Every error names the key (as ``section.key``), the value and what is accepted.
"""

from __future__ import annotations

import math
import os
import tempfile
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexiso.core.geometry import Hexapod
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import StrutModel, parse_strut_model
from hexiso.errors import ConfigError, HexisoError, InputError
from hexiso.isolator.model import Design

__all__ = [
    "KNOWN_SECTIONS",
    "DesignFile",
    "SectionReader",
    "design_to_dict",
    "dump_toml",
    "load_design",
    "load_toml",
    "parse_design",
    "write_design",
    "write_text_atomic",
]

Array = NDArray[np.float64]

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
)

_SYMMETRIC_KEYS = (
    "payload_radius",
    "base_radius",
    "payload_pair_angle_deg",
    "base_pair_angle_deg",
    "height",
)


class SectionReader:
    """Typed, checked access to one TOML table; reports unknown keys at the end.

    Parameters
    ----------
    name : str
        The section's name (``"hexapod"``), used as the prefix of field names.
    table : mapping
        The parsed table.

    Examples
    --------
    >>> r = SectionReader("struts", {"stiffness": 710.0})
    >>> r.number("stiffness", minimum=0.0, strict=True)
    710.0
    >>> r.finish()
    """

    def __init__(self, name: str, table: Any) -> None:
        if not isinstance(table, Mapping):
            raise ConfigError(name, table, "a TOML table ([" + name + "])")
        self.name = name
        self.table = dict(table)
        self._used: set[str] = set()

    def field(self, key: str) -> str:
        """The full field name ``section.key``."""
        return f"{self.name}.{key}"

    def has(self, key: str) -> bool:
        """Whether the key is present."""
        return key in self.table

    def raw(self, key: str, default: Any = ..., *, required: bool = True) -> Any:
        """The raw value; a missing required key is an error."""
        if key not in self.table:
            if default is not ...:
                return default
            if required:
                raise ConfigError(self.field(key), "missing", "a value (this key is required)")
            return None
        self._used.add(key)
        return self.table[key]

    def number(
        self,
        key: str,
        default: Any = ...,
        *,
        minimum: float | None = None,
        maximum: float | None = None,
        strict: bool = False,
        unit: str = "",
    ) -> float:
        """A finite real number, optionally bounded (``strict``: minimum excluded)."""
        value = self.raw(key, default)
        return check_number(
            self.field(key), value, minimum=minimum, maximum=maximum, strict=strict, unit=unit
        )

    def integer(self, key: str, default: Any = ..., *, minimum: int | None = None) -> int:
        """An integer, optionally bounded below."""
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(self.field(key), value, "an integer")
        if minimum is not None and value < minimum:
            raise ConfigError(self.field(key), value, f"an integer >= {minimum}")
        return value

    def string(self, key: str, default: Any = ..., *, choices: tuple[str, ...] = ()) -> str:
        """A string, optionally one of ``choices``."""
        value = self.raw(key, default)
        if not isinstance(value, str):
            raise ConfigError(self.field(key), value, "a string")
        if choices and value not in choices:
            raise ConfigError(self.field(key), value, "one of " + ", ".join(choices))
        return value

    def boolean(self, key: str, default: Any = ...) -> bool:
        """A boolean (true or false)."""
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise ConfigError(self.field(key), value, "true or false")
        return value

    def array(
        self, key: str, shape: tuple[int, ...], default: Any = ..., *, unit: str = ""
    ) -> Array:
        """A finite numeric array of the given shape."""
        value = self.raw(key, default)
        return check_array(self.field(key), value, shape, unit=unit)

    def table_of(self, key: str, default: Any = ...) -> SectionReader:
        """A sub-table, as a reader of its own."""
        return SectionReader(self.field(key), self.raw(key, default))

    def finish(self) -> None:
        """Raise for keys that were present but never read (unknown keys)."""
        unknown = sorted(set(self.table) - self._used)
        if unknown:
            known = ", ".join(sorted(self._used)) or "(none read)"
            raise ConfigError(
                self.field(unknown[0]),
                self.table[unknown[0]],
                f"a known key (unknown key; known: {known})",
            )


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def check_number(
    name: str,
    value: Any,
    *,
    minimum: float | None = None,
    maximum: float | None = None,
    strict: bool = False,
    unit: str = "",
) -> float:
    """Check that ``value`` is a finite number within bounds; return it as float."""
    u = f" {unit}" if unit else ""
    if not _is_number(value):
        raise ConfigError(name, value, f"a number{u}")
    x = float(value)
    if not math.isfinite(x):
        raise ConfigError(name, value, f"a finite number{u}")
    if minimum is not None and (x < minimum or (strict and x == minimum)):
        op = ">" if strict else ">="
        bound = f"a number {op} {minimum:g}{u}"
        if maximum is not None:
            bound += f" and <= {maximum:g}{u}"
        raise ConfigError(name, value, bound)
    if maximum is not None and x > maximum:
        raise ConfigError(name, value, f"a number <= {maximum:g}{u}")
    return x


def check_array(name: str, value: Any, shape: tuple[int, ...], *, unit: str = "") -> Array:
    """Check that ``value`` is a finite numeric array of ``shape``."""
    u = f", {unit}" if unit else ""
    what = "x".join(str(s) for s in shape)
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(name, value, f"a {what} array of numbers{u}") from None
    if isinstance(value, str) or arr.shape != shape:
        raise ConfigError(name, value, f"a {what} array of numbers{u} (got shape {arr.shape})")
    if not np.all(np.isfinite(arr)):
        raise ConfigError(name, value, f"finite numbers only{u}")
    return arr


@dataclass(frozen=True, eq=False)
class DesignFile(Design):
    """A parsed and validated design file: a :class:`~hexiso.isolator.model.Design`
    with the document it came from.

    Attributes
    ----------
    hexapod, payload, struts
        See :class:`~hexiso.isolator.model.Design`.
    sections : mapping
        The whole parsed TOML document, for the sections other modules read.
    path : Path or None
        Where it was read from.
    """

    sections: Mapping[str, Any] = field(default_factory=dict)
    path: Path | None = None

    def section(self, name: str) -> SectionReader | None:
        """A reader for an optional section, or None when absent."""
        if name not in self.sections:
            return None
        return SectionReader(name, self.sections[name])


def load_toml(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a TOML file; a missing or malformed file is a :class:`ConfigError`."""
    p = Path(path)
    try:
        with p.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError("FILE", str(p), "an existing design file (not found)") from None
    except IsADirectoryError:
        raise ConfigError("FILE", str(p), "a file, not a directory") from None
    except PermissionError:
        raise ConfigError("FILE", str(p), "a readable file (permission denied)") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError("FILE", str(p), f"valid TOML ({exc})") from None
    except UnicodeDecodeError:
        raise ConfigError("FILE", str(p), "a UTF-8 text file") from None


def load_design(path: str | os.PathLike[str]) -> DesignFile:
    """Read and validate a design file.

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
    """
    doc = load_toml(path)
    return parse_design(doc, Path(path))


def _reraise_as_config(section: str, exc: InputError) -> ConfigError:
    name = exc.field if exc.field.startswith(section + ".") else f"{section}.{exc.field}"
    return ConfigError(name, exc.value, exc.accepted)


def parse_design(doc: Mapping[str, Any], path: Path | None = None) -> DesignFile:
    """Validate a parsed design document (see :func:`load_design`)."""
    if not isinstance(doc, Mapping):
        raise ConfigError("FILE", doc, "a TOML document")
    for key, value in doc.items():
        if key not in KNOWN_SECTIONS:
            raise ConfigError(key, value, "a known section: " + ", ".join(KNOWN_SECTIONS))

    def section(name: str) -> SectionReader:
        if name not in doc:
            raise ConfigError(name, "missing", f"a [{name}] section")
        return SectionReader(name, doc[name])

    hexapod = parse_hexapod(section("hexapod"))
    struts = parse_struts(section("struts"))
    payload = parse_payload(section("payload"))
    return DesignFile(hexapod, payload, struts, dict(doc), path)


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
            p = r.array("payload_joints", (6, 3), unit="m")
            b = r.array("base_joints", (6, 3), unit="m")
            H = r.number("height", unit="m")
            r.finish()
            return Hexapod.from_joints(p, b, H)
        values = {
            "payload_radius": r.number("payload_radius", minimum=0.0, strict=True, unit="m"),
            "base_radius": r.number("base_radius", minimum=0.0, strict=True, unit="m"),
            "payload_pair_angle_deg": r.number(
                "payload_pair_angle_deg", minimum=0.0, maximum=180.0, unit="deg"
            ),
            "base_pair_angle_deg": r.number(
                "base_pair_angle_deg", minimum=0.0, maximum=180.0, unit="deg"
            ),
            "height": r.number("height", minimum=0.0, strict=True, unit="m"),
        }
        r.finish()
        return Hexapod.symmetric(**values)
    except ConfigError:
        raise
    except InputError as exc:
        raise _reraise_as_config("hexapod", exc) from None


def parse_struts(r: SectionReader) -> StrutModel:
    """The ``[struts]`` section, validated by :func:`hexiso.core.struts.parse_strut_model`.

    The keys depend on ``model``: spring-damper (``stiffness``, ``damping``), d-strut
    (``k_a``, ``k_b``, ``c_a``), hysteretic (``stiffness``, ``loss_factor``). The model's
    static stiffness z(0) and viscous damping fill :attr:`DesignFile.stiffness` and
    :attr:`DesignFile.damping` (for the modes).
    """
    return parse_strut_model(r)


def parse_payload(r: SectionReader) -> RigidPayload:
    """The ``[payload]`` section: mass (kg), center_of_mass (m, in {P}), inertia (kg m^2)."""
    mass = r.number("mass", minimum=0.0, strict=True, unit="kg")
    com = r.array("center_of_mass", (3,), unit="m")
    inertia_raw = r.raw("inertia")
    try:
        arr = np.asarray(inertia_raw, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(
            "payload.inertia", inertia_raw, "3 principal values or a 3x3 list, kg m^2"
        ) from None
    if arr.shape not in ((3,), (3, 3)):
        raise ConfigError(
            "payload.inertia", inertia_raw, "3 principal values or a 3x3 list, kg m^2"
        )
    r.finish()
    try:
        return RigidPayload(mass, com, arr)
    except InputError as exc:
        raise _reraise_as_config("payload", exc) from None


# ---------------------------------------------------------------------------- writing
def design_to_dict(
    hexapod: Hexapod,
    payload: RigidPayload,
    stiffness: Any,
    damping: Any = 0.0,
    extra: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """A design as a TOML-ready dictionary that :func:`parse_design` accepts back."""
    if hexapod.parameters is not None:
        hex_section: dict[str, Any] = dict(hexapod.parameters.as_dict())
    else:
        hex_section = {
            "payload_joints": hexapod.payload_joints.tolist(),
            "base_joints": hexapod.base_joints.tolist(),
            "height": hexapod.height,
        }
    k = np.broadcast_to(np.asarray(stiffness, float), (6,))
    c = np.broadcast_to(np.asarray(damping, float), (6,))
    struts: dict[str, Any] = {
        "stiffness": float(k[0]) if np.all(k == k[0]) else k.tolist(),
        "damping": float(c[0]) if np.all(c == c[0]) else c.tolist(),
    }
    doc = {"hexapod": hex_section, "struts": struts, "payload": payload.to_dict()}
    if extra:
        doc.update(extra)
    return doc


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise HexisoError(f"cannot write the non-finite number {value} to TOML")
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, np.generic):
        return _toml_value(value.item())
    if isinstance(value, list | tuple | np.ndarray):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise HexisoError(f"cannot write {type(value).__name__} to TOML")


def dump_toml(doc: Mapping[str, Any], header: str = "") -> str:
    """Serialise a two-level document (tables of scalars, arrays and sub-tables) to TOML."""
    lines = [f"# {line}" for line in header.splitlines()] if header else []

    def table(prefix: str, tbl: Mapping[str, Any]) -> None:
        scalars = {k: v for k, v in tbl.items() if not isinstance(v, Mapping)}
        subs = {k: v for k, v in tbl.items() if isinstance(v, Mapping)}
        if lines:
            lines.append("")
        lines.append(f"[{prefix}]")
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in scalars.items())
        for k, v in subs.items():
            table(f"{prefix}.{k}", v)

    for name, tbl in doc.items():
        if not isinstance(tbl, Mapping):
            raise HexisoError(f"top-level TOML entry {name!r} must be a table")
        table(name, tbl)
    return "\n".join(lines) + "\n"


def write_text_atomic(path: str | os.PathLike[str], text: str) -> Path:
    """Write a text file atomically: a temporary file in the same folder, then a rename."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=p.parent, prefix=f".{p.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return p


def write_design(path: str | os.PathLike[str], doc: Mapping[str, Any], header: str = "") -> Path:
    """Write a design document as TOML (atomically) after checking that it loads back."""
    parse_design(doc)
    return write_text_atomic(path, dump_toml(doc, header))
