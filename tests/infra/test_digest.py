"""Content digests: equal content gives equal digests in any process, any difference of
content another digest, and what cannot be read completely is refused."""

from __future__ import annotations

import enum
import hashlib
import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from hexiso.infra.digest import MAX_DEPTH, UndigestableError, content_digest, package_digest


@dataclass
class _Point:
    x: float
    tags: tuple[str, ...] = ()
    cache: dict[str, float] = field(default_factory=dict, compare=False)


class _Colour(enum.Enum):
    RED = 1
    BLUE = 2


def _sample() -> dict[str, object]:
    """A structure of every kind the digest reads (the same content on every call)."""
    return {
        "a": np.arange(12.0).reshape(3, 4),
        "b": [1, 2.5, "s", None, True, 1 + 2j, b"raw"],
        "c": (_Point(1.5, ("p",)), _Colour.RED, Path("x/y.toml"), range(3)),
        "d": {frozenset({1, 2}), 3},
        "e": sp.csr_matrix(np.eye(3)),
        "f": np.float64(0.1),
        "g": content_digest,
    }


#: A structure of numbers, strings, a set and a dataclass of hexiso, built in a process.
_BUILD = (
    "{'a': np.arange(3.0), 'd': {'x', 'y', 'z'}, 's': 'text', 't': TelescopeDesign(),"
    " 'k': {3: 'three', 'two': 2}}"
)

_SCRIPT = f"""
import numpy as np
from hexiso.infra.digest import content_digest
from hexiso.telescope.design import TelescopeDesign
print(content_digest({_BUILD}))
"""


def _sample_built_otherwise() -> dict[str, object]:
    """The content of :func:`_sample` in distinct objects made another way (other
    constructors, a non-contiguous array, other set insertion orders, a sparse matrix
    from COO entries stored twice)."""
    grid = np.arange(24.0).reshape(3, 8)[:, ::2] / 2.0  # 0 .. 11, not contiguous
    raw = bytes([114, 97, 119])
    return {
        "a": grid,
        "b": list((int("1"), 5 / 2, "".join(["s"]), None, 1 == 1, complex(1, 2), raw)),
        "c": (
            _Point(3.0 / 2, tuple("p"), cache={"ignored": 1.0}),
            _Colour(1),
            Path("x") / "y.toml",
            range(0, 3, 1),
        ),
        "d": {3, frozenset([2, 1])},
        "e": sp.coo_matrix(([1.0, 0.5, 0.5, 1.0], ([2, 1, 1, 0], [2, 1, 1, 0])), shape=(3, 3)),
        "f": np.float64(1.0) / 10.0,
        "g": content_digest,
    }


def _tagged(text: str) -> bytes:
    """The digest's encoding of one token: its UTF-8 length, a colon, its UTF-8 bytes."""
    b = text.encode()
    return b"%d:%s" % (len(b), b)


def test_the_digest_is_the_sha256_of_the_tagged_content() -> None:
    # the encoding computed here independently: tags of type and value, then raw bytes
    a = np.array([1.0, -2.5, 3.0])
    expected = hashlib.sha256(
        _tagged("mapping 3")
        + _tagged("str='name'")
        + _tagged("str='m1'")
        + _tagged("str='a'")
        + _tagged("array <f8 (3,)")
        + a.tobytes()
        + _tagged("str='t'")
        + _tagged("tuple 3")
        + _tagged("NoneType=None")
        + _tagged("int=3")
        + _tagged("float=0.5")
    ).hexdigest()
    assert content_digest({"name": "m1", "a": a, "t": (None, 3, 0.5)}) == expected


def test_equal_content_equal_digest_in_another_process() -> None:
    # a new interpreter with another string-hash seed: sets and dict keys must not
    # depend on it
    from hexiso.telescope.design import TelescopeDesign

    sample = content_digest(_sample())
    assert content_digest(_sample_built_otherwise()) == sample
    assert content_digest({**_sample_built_otherwise(), "f": np.float64(0.2)}) != sample
    namespace = {"np": np, "TelescopeDesign": TelescopeDesign}
    here = content_digest(eval(_BUILD, namespace))
    assert here != content_digest(eval(_BUILD.replace("'text'", "'texts'"), namespace))
    for seed in ("0", "12345"):
        out = subprocess.run(
            [sys.executable, "-c", _SCRIPT],
            capture_output=True,
            text=True,
            check=True,
            env={**os.environ, "PYTHONHASHSEED": seed},
        ).stdout.strip()
        assert out == here


def _variants() -> list[tuple[str, object]]:
    """Changes of the sample, each of which must change the digest."""
    out: list[tuple[str, object]] = []
    s = _sample()
    a = s["a"].copy()  # type: ignore[union-attr]
    a.view(np.uint64)[1, 2] ^= 1  # one bit of the mantissa
    out.append(("one bit of an array", {**s, "a": a}))
    out.append(("a dtype", {**s, "a": s["a"].astype(np.float32)}))  # type: ignore[union-attr]
    out.append(("a dtype, the same bytes", {**s, "a": s["a"].view(np.int64)}))  # type: ignore[union-attr]
    out.append(("a shape", {**s, "a": s["a"].reshape(4, 3)}))  # type: ignore[union-attr]
    out.append(("the order of a mapping", dict(reversed(list(s.items())))))
    out.append(("a list into a tuple", {**s, "b": tuple(s["b"])}))  # type: ignore[arg-type]
    out.append(("an int into a float", {**s, "b": [1.0, *s["b"][1:]]}))  # type: ignore[index]
    out.append(("a dataclass field", {**s, "c": (_Point(1.5, ("q",)), *s["c"][1:])}))  # type: ignore[index]
    out.append(("an enum member", {**s, "c": (s["c"][0], _Colour.BLUE, *s["c"][2:])}))  # type: ignore[index]
    out.append(("a set member", {**s, "d": {frozenset({1, 2}), 4}}))
    e = sp.lil_matrix(np.eye(3))
    e[0, 1] = 1e-300
    out.append(("a sparse entry", {**s, "e": e.tocsr()}))
    out.append(("a function", {**s, "g": package_digest}))
    return out


@pytest.mark.parametrize("what", [w for w, _ in _variants()])
def test_any_change_of_content_changes_the_digest(what: str) -> None:
    changed = dict(_variants())[what]
    assert content_digest(changed) != content_digest(_sample())


def test_fields_outside_comparisons_and_storage_layout_are_not_content() -> None:
    p, q = _Point(2.0, ("a",)), _Point(2.0, ("a",), cache={"t": 3.0})
    assert content_digest(p) == content_digest(q)
    # the same matrix with its entries stored twice, unsorted, or as COO
    dense = np.array([[1.0, 0.0, 2.0], [0.0, 3.0, 0.0]])
    coo = sp.coo_matrix(([0.5, 2.0, 3.0, 0.5], ([0, 0, 1, 0], [0, 2, 1, 0])), shape=(2, 3))
    assert content_digest(coo) == content_digest(sp.csr_matrix(dense))
    # a non-contiguous view holds the same content as its copy
    big = np.arange(20.0).reshape(4, 5)
    assert content_digest(big[:, ::2]) == content_digest(big[:, ::2].copy())


def test_what_cannot_be_read_completely_is_refused() -> None:
    def local() -> None:
        pass

    class Plain:
        pass

    for value in (local, lambda: 0, Plain(), [1, Plain()], {"k": object()}, np.sin):
        with pytest.raises(UndigestableError):
            content_digest(value)
    deep: list[object] = []
    for _ in range(MAX_DEPTH + 2):
        deep = [deep]
    with pytest.raises(UndigestableError, match="deeper"):
        content_digest(deep)


def test_package_digest_reads_the_source_files() -> None:
    d = package_digest()
    assert len(d) == 64 and int(d, 16) >= 0
    assert package_digest() == d
