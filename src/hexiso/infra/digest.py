"""Content digests: the SHA-256 of what a value holds, for keys of derived results.

:func:`content_digest` hashes a value by its content, not its identity: two values that
hold the same numbers, strings and structure give the same digest in any process, and
any difference in them (one bit of an array, a dtype, a shape, a field, the order of a
mapping) gives another. It is the key of results computed from such values, such as the
report's rendered figures (:mod:`hexiso.report.figcache`).

What it reads: None, bool, int, float, complex, str, bytes; numpy arrays (dtype, shape
and bytes) and scalars; enums; ranges; tuples, lists, mappings (in their order), sets; paths;
dataclass instances (their class and every field that takes part in comparisons: a
field declared ``compare=False``, such as a cache or a callback, is not part of the
value); SciPy sparse matrices (their
canonical CSR form); and module-level functions and classes (by qualified name). Any
other value, and a structure nested deeper than :data:`MAX_DEPTH`, raises
:class:`UndigestableError`: the caller then does not cache the result, rather than key
it by an incomplete digest.

:func:`package_digest` hashes the source files of the installed hexiso package, so that
a key holding it changes with any change of the code.
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
from collections.abc import Mapping
from pathlib import Path, PurePath
from typing import TYPE_CHECKING, TypeGuard

import numpy as np

if TYPE_CHECKING:
    from scipy import sparse

__all__ = ["MAX_DEPTH", "UndigestableError", "content_digest", "package_digest"]

#: Deepest nesting of containers and dataclasses that :func:`content_digest` follows.
MAX_DEPTH = 40


class UndigestableError(TypeError):
    """A value whose content :func:`content_digest` cannot read completely."""


def content_digest(value: object) -> str:
    """The SHA-256 (hex) of ``value``'s content.

    Parameters
    ----------
    value : any
        Of the types listed in :mod:`hexiso.infra.digest`, nested.

    Returns
    -------
    str
        64 hexadecimal digits.

    Raises
    ------
    UndigestableError
        For a value (or a part of it) of another type, a local function or class, or
        nesting deeper than :data:`MAX_DEPTH`.
    """
    h = hashlib.sha256()
    _feed(h, value, 0)
    return h.hexdigest()


def package_digest() -> str:
    """The SHA-256 (hex) of every ``.py`` file of the hexiso package (paths and bytes)."""
    root = Path(__file__).resolve().parents[1]  # the hexiso package
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(root).as_posix().encode()
        data = path.read_bytes()
        h.update(b"%d:%s%d:" % (len(rel), rel, len(data)))
        h.update(data)
    return h.hexdigest()


def _tag(h: hashlib._Hash, tag: str) -> None:
    b = tag.encode()
    h.update(b"%d:" % len(b))
    h.update(b)


def _name(obj: object) -> str:
    """``module.qualname`` of a module-level function or class."""
    qual = getattr(obj, "__qualname__", None)
    module = getattr(obj, "__module__", None)
    if not isinstance(qual, str) or not isinstance(module, str) or "<" in qual:
        raise UndigestableError(f"cannot digest {obj!r}: not a module-level name")
    return f"{module}.{qual}"


def _feed(h: hashlib._Hash, v: object, depth: int) -> None:
    if depth > MAX_DEPTH:
        raise UndigestableError(f"cannot digest a value nested deeper than {MAX_DEPTH}")
    if v is None or isinstance(v, bool | int | float | complex | str):
        _tag(h, f"{type(v).__name__}={v!r}")
    elif isinstance(v, bytes | bytearray | memoryview):
        data = bytes(v)
        _tag(h, f"bytes {len(data)}")
        h.update(data)
    elif isinstance(v, np.ndarray | np.generic):
        _feed_array(h, np.asarray(v), depth)
    elif isinstance(v, enum.Enum):
        _tag(h, f"enum {_name(type(v))}.{v.name}")
    elif isinstance(v, range):
        _tag(h, f"range {v.start} {v.stop} {v.step}")
    elif isinstance(v, PurePath):
        _tag(h, f"path {v.as_posix()}")
    elif dataclasses.is_dataclass(v) and not isinstance(v, type):
        fields = [f for f in dataclasses.fields(v) if f.compare]
        _tag(h, f"dataclass {_name(type(v))} {len(fields)}")
        for f in fields:
            _tag(h, f.name)
            _feed(h, getattr(v, f.name), depth + 1)
    elif isinstance(v, Mapping):
        _tag(h, f"mapping {len(v)}")
        for k, x in v.items():
            _feed(h, k, depth + 1)
            _feed(h, x, depth + 1)
    elif isinstance(v, tuple | list):
        _tag(h, f"{type(v).__name__} {len(v)}")
        for x in v:
            _feed(h, x, depth + 1)
    elif isinstance(v, set | frozenset):
        _tag(h, f"set {len(v)}")
        for d in sorted(content_digest(x) for x in v):
            _tag(h, d)
    elif _is_sparse(v):
        m = v if v.format == "csr" and v.has_canonical_format else v.tocsr(copy=True)
        if m is not v:
            m.sum_duplicates()  # canonical: sorted indices, no duplicates
            m.sort_indices()
        _tag(h, f"sparse {m.shape}")
        for a in (m.data, m.indices, m.indptr):
            _feed_array(h, a, depth)
    elif callable(v) and isinstance(v, type | type(_tag)):
        _tag(h, f"callable {_name(v)}")
    else:
        raise UndigestableError(f"cannot digest a {type(v).__module__}.{type(v).__qualname__}")


def _feed_array(h: hashlib._Hash, a: np.ndarray, depth: int) -> None:
    if a.dtype.hasobject:
        _tag(h, f"object array {a.shape}")
        for x in a.ravel(order="C"):
            _feed(h, x, depth + 1)
        return
    _tag(h, f"array {a.dtype.str} {a.shape}")
    h.update(np.ascontiguousarray(a).reshape(-1).view(np.uint8).data)


def _is_sparse(v: object) -> TypeGuard[sparse.spmatrix]:
    try:
        from scipy import sparse
    except ImportError:  # pragma: no cover - scipy is a dependency
        return False
    return bool(sparse.issparse(v))
