"""Writing design files: a design as a TOML document, the TOML text, JSON.

The atomic :func:`write_text_atomic` is :mod:`hexiso.infra.output`'s (re-exported here).

:func:`hexiso.io.config.write_design` checks a document with the parser before it
writes it with these.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.geometry import Hexapod
from hexiso.core.payload import RigidPayload
from hexiso.errors import HexisoError
from hexiso.infra.output import write_text_atomic

if TYPE_CHECKING:
    from hexiso.isolator.model import Isolator

__all__ = ["design_to_dict", "dump_toml", "isolator_to_dict", "to_json", "write_text_atomic"]


def design_to_dict(
    hexapod: Hexapod,
    payload: RigidPayload,
    stiffness: ArrayLike,
    damping: ArrayLike = 0.0,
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


def isolator_to_dict(isolator: Isolator, payload: RigidPayload) -> dict[str, Any]:
    """An isolator of six equal struts carrying ``payload`` as a TOML-ready design file:
    spring-damper ``[struts]``, D-struts (``model = "d-strut"``, ``k_a``, ``k_b``, ``c_a``),
    or active struts as their passive stiffness and parallel damper with the loop in
    ``[control]`` (``law``, ``gain``, ``corner_hz``, ``actuator_stiffness``,
    ``parallel_stiffness``)."""
    from hexiso.core.active import ActiveStrut
    from hexiso.core.struts import DStrut

    s = isolator.struts
    if isinstance(s, ActiveStrut):
        doc = design_to_dict(isolator.hexapod, payload, s.stiffness, s.c_p)
        doc["control"] = {
            "law": s.law, "gain": s.gain, "corner_hz": s.corner_hz,
            "actuator_stiffness": float(s.k_a[0]), "parallel_stiffness": float(s.k_p[0]),
        }  # fmt: skip
        return doc
    if isinstance(s, DStrut):
        doc = design_to_dict(isolator.hexapod, payload, s.k_a)
        doc["struts"] = {
            "model": "d-strut", "k_a": float(s.k_a[0]), "k_b": float(s.k_b[0]),
            "c_a": float(s.c_a[0]),
        }  # fmt: skip
        return doc
    return design_to_dict(isolator.hexapod, payload, s.static_stiffness, s.viscous_damping)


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


def _key(key: Any) -> str:
    """A mapping key as :mod:`json` writes it (str, int, float, bool or None)."""
    if isinstance(key, str):
        return key
    if key is True or key is False or key is None or isinstance(key, int | float):
        return json.dumps(key)
    raise TypeError(f"keys must be str, int, float, bool or None, not {type(key).__name__}")


def _array(a: NDArray[Any]) -> Any:
    """A numpy array as (nested) lists, non-finite numbers as None."""
    if a.dtype.kind in "fc" and not np.isfinite(a).all():
        o = a.astype(object)
        o[~np.isfinite(a)] = None
        return o.tolist()
    if a.dtype.kind == "O":
        return _plain(a.tolist())
    return a.tolist()


def _plain(obj: Any) -> Any:
    """``obj`` as plain JSON values, in one pass: what ``json.loads(json.dumps(obj))``
    gives with numpy arrays and scalars converted, ``as_dict()`` called, and nan and inf
    as None."""
    if obj is None or obj is True or obj is False or type(obj) is str:
        return obj
    if isinstance(obj, str):
        return str.__str__(obj)
    if isinstance(obj, int):
        return int(obj)
    if isinstance(obj, float):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, list | tuple):
        return [_plain(v) for v in obj]
    if isinstance(obj, dict):
        return {_key(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return _array(obj)
    if isinstance(obj, np.generic):
        return _plain(obj.item())
    if hasattr(obj, "as_dict"):
        return _plain(obj.as_dict())
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


#: The types of the values of a list written on one line (after :func:`_plain`).
_SCALARS = frozenset({str, int, float, bool, type(None)})


def _indented(obj: Any, indent: int, level: int) -> str:
    """JSON text of plain ``obj``: objects and nested lists indented, one level per line,
    and a list of scalars on one line (encoded by :mod:`json`'s C encoder)."""
    if isinstance(obj, dict):
        parts = [f"{json.dumps(k)}: {_indented(v, indent, level + 1)}" for k, v in obj.items()]
        brackets = "{}"
    elif isinstance(obj, list) and not _SCALARS.issuperset(map(type, obj)):
        parts = [_indented(v, indent, level + 1) for v in obj]
        brackets = "[]"
    else:
        return json.dumps(obj, allow_nan=False)
    if not parts:
        return brackets
    pad = "\n" + " " * (indent * (level + 1))
    return brackets[0] + pad + ("," + pad).join(parts) + "\n" + " " * (indent * level) + brackets[1]


def to_json(obj: Any, *, indent: int | None = 2) -> str:
    """Strict JSON (numpy arrays as lists, nan/inf as null).

    Parameters
    ----------
    obj : object
        Mappings, sequences, numbers, numpy arrays and scalars, and objects with an
        ``as_dict()`` method.
    indent : int or None
        Spaces per level of objects and of lists that hold objects or lists (a list of
        numbers or strings is written on one line); None writes everything on one line.

    Returns
    -------
    str

    Examples
    --------
    >>> import numpy as np
    >>> print(to_json({"f_hz": np.array([1.0, 2.5]), "rms": np.float64(0.25), "peak": np.nan}))
    {
      "f_hz": [1.0, 2.5],
      "rms": 0.25,
      "peak": null
    }
    """
    plain = _plain(obj)
    if indent is None:
        return json.dumps(plain, allow_nan=False)
    return _indented(plain, int(indent), 0)
