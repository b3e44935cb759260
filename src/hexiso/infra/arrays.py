"""A dataclass's fields as named numpy arrays and back: the codec of the model cache.

:func:`pack` turns the fields of a dataclass instance into arrays (one or a few per
field, named after it) and records each field's kind; :func:`unpack` rebuilds the
instance from them by field name. The kinds: numpy arrays (any dtype and shape), SciPy
sparse matrices (stored as CSR), a mapping of names to arrays, a tuple of strings,
numbers or sparse matrices, a number (int, float, bool), a string and None. A field of
any other kind is refused by :func:`pack` (give the type its own codec for it, as a
nested dataclass: :func:`nest` and :func:`part`), so that a new field either travels
through the cache or fails where it is written, never later where it is read.

:func:`unpack` refuses (:class:`CodecError`) arrays that do not hold every field of the
class: an entry written before a field was added is rebuilt, not read wrong.

The arrays are exactly the field values: a value read back is bit for bit the value
packed (the round-trip tests of each cached type check it).
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Collection, Mapping
from typing import TypeVar

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

__all__ = ["Arrays", "CodecError", "nest", "pack", "part", "unpack"]

#: Named arrays: what a model-cache entry holds.
Arrays = dict[str, NDArray[np.generic]]

#: Where :func:`pack` records the kind of each field, as JSON.
KINDS = "__kinds__"

T = TypeVar("T")


class CodecError(ValueError):
    """Arrays that do not make the value asked for (a field missing, another kind)."""


def pack(obj: object, *, skip: Collection[str] = ()) -> Arrays:
    """The fields of the dataclass instance ``obj`` as named arrays.

    Parameters
    ----------
    obj : dataclass instance
    skip : collection of str
        Fields left out (given back to :func:`unpack` by the caller, or packed apart).

    Returns
    -------
    dict of str to ndarray
        ``"<field>"`` (or ``"<field>.<part>"``) arrays, and the kinds under ``__kinds__``.

    Raises
    ------
    TypeError
        For a field of a kind the codec does not know.

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> @dataclass
    ... class Mode:
    ...     frequency_hz: float
    ...     shape: np.ndarray
    ...     parts: tuple[str, ...]
    >>> a = pack(Mode(1.5, np.array([0.0, 1.0]), ("M1", "M2")))
    >>> sorted(a)
    ['__kinds__', 'frequency_hz', 'parts', 'shape']
    >>> unpack(Mode, a)
    Mode(frequency_hz=1.5, shape=array([0., 1.]), parts=('M1', 'M2'))
    """
    if not dataclasses.is_dataclass(obj) or isinstance(obj, type):
        raise TypeError(f"pack needs a dataclass instance, not {type(obj).__name__}")
    out: Arrays = {}
    kinds: dict[str, str] = {}
    for f in dataclasses.fields(obj):
        if f.name in skip:
            continue
        kinds[f.name] = _encode(f.name, getattr(obj, f.name), out, type(obj).__name__)
    out[KINDS] = np.asarray(json.dumps(kinds))
    return out


def unpack(cls: Callable[..., T], arrays: Mapping[str, NDArray[np.generic]], **given: object) -> T:
    """The instance of ``cls`` whose fields :func:`pack` gave as ``arrays``.

    Parameters
    ----------
    cls : dataclass type
    arrays : mapping of str to ndarray
        From :func:`pack`.
    **given
        The fields packed apart or skipped (by name).

    Returns
    -------
    cls instance

    Raises
    ------
    CodecError
        When the arrays lack a field of ``cls`` or hold one it does not have.
    """
    try:
        kinds = json.loads(str(arrays[KINDS]))
        values = {name: _decode(name, kind, arrays) for name, kind in kinds.items()}
    except (KeyError, ValueError, TypeError) as exc:
        raise CodecError(f"arrays of a {getattr(cls, '__name__', cls)}: {exc!r}") from None
    fields = {f.name for f in dataclasses.fields(cls) if f.init}  # type: ignore[arg-type]
    have = set(values) | set(given)
    if have != fields:
        missing, extra = sorted(fields - have), sorted(have - fields)
        raise CodecError(
            f"arrays of a {getattr(cls, '__name__', cls)}: missing {missing}, unknown {extra}"
        )
    return cls(**values, **given)


def nest(prefix: str, arrays: Mapping[str, NDArray[np.generic]]) -> Arrays:
    """``arrays`` with their names under ``prefix.`` (a nested value's own codec)."""
    return {f"{prefix}.{k}": v for k, v in arrays.items()}


def part(prefix: str, arrays: Mapping[str, NDArray[np.generic]]) -> Arrays:
    """The arrays :func:`nest` put under ``prefix.``, with their own names."""
    head = f"{prefix}."
    return {k[len(head) :]: v for k, v in arrays.items() if k.startswith(head)}


def _encode(name: str, v: object, out: Arrays, owner: str) -> str:
    """Store field ``name`` (value ``v``) into ``out``; its kind."""
    if v is None:
        return "none"
    if isinstance(v, np.generic):  # before float: numpy's float64 is a float
        out[name] = np.asarray(v)
        return "scalar"
    for kind, typ in (("bool", bool), ("int", int), ("float", float), ("str", str)):
        if isinstance(v, typ):  # bool first: a bool is an int
            out[name] = np.asarray(typ(v))
            return kind
    if isinstance(v, np.ndarray):
        out[name] = v
        return "array"
    if sp.issparse(v):
        _put_sparse(out, name, v)
        return "sparse"
    if isinstance(v, Mapping) and all(isinstance(x, np.ndarray) for x in v.values()):
        out[f"{name}.names"] = np.asarray(list(v), dtype=str)
        for i, x in enumerate(v.values()):
            out[f"{name}.{i}"] = x
        return "arrays"
    if isinstance(v, tuple):
        if all(isinstance(x, str) for x in v):
            out[name] = np.asarray(v, dtype=str)
            return "strings"
        if all(sp.issparse(x) for x in v):
            out[f"{name}.n"] = np.asarray(len(v))
            for i, x in enumerate(v):
                _put_sparse(out, f"{name}.{i}", x)
            return "sparses"
        if all(isinstance(x, int) and not isinstance(x, bool) for x in v):
            out[name] = np.asarray(v, dtype=np.int64).reshape(len(v))
            return "ints"
        if all(isinstance(x, float) for x in v):
            out[name] = np.asarray(v, dtype=np.float64).reshape(len(v))
            return "floats"
    raise TypeError(f"{owner}.{name}: no array codec for a {type(v).__name__}")


def _decode(name: str, kind: str, a: Mapping[str, NDArray[np.generic]]) -> object:
    """The value of field ``name`` of kind ``kind``."""
    if kind == "none":
        return None
    if kind in ("bool", "int", "float", "str"):
        return {"bool": bool, "int": int, "float": float, "str": str}[kind](a[name][()])
    if kind in ("scalar", "array"):
        return a[name][()] if kind == "scalar" else a[name]
    if kind == "sparse":
        return _get_sparse(a, name)
    if kind == "arrays":
        return {str(k): a[f"{name}.{i}"] for i, k in enumerate(a[f"{name}.names"])}
    if kind == "strings":
        return tuple(str(s) for s in a[name])
    if kind == "sparses":
        return tuple(_get_sparse(a, f"{name}.{i}") for i in range(int(a[f"{name}.n"])))
    if kind == "ints":
        return tuple(int(x) for x in a[name])
    if kind == "floats":
        return tuple(float(x) for x in a[name])
    raise ValueError(f"field {name}: unknown kind {kind!r}")


def _put_sparse(out: Arrays, name: str, A: sp.spmatrix | sp.sparray) -> None:
    C = sp.csr_matrix(A)
    out[f"{name}.data"] = C.data
    out[f"{name}.indices"] = C.indices
    out[f"{name}.indptr"] = C.indptr
    out[f"{name}.shape"] = np.asarray(C.shape, dtype=np.int64)


def _get_sparse(a: Mapping[str, NDArray[np.generic]], name: str) -> sp.csr_matrix:
    shape = tuple(int(n) for n in a[f"{name}.shape"])
    return sp.csr_matrix((a[f"{name}.data"], a[f"{name}.indices"], a[f"{name}.indptr"]), shape)
