"""The io modules: one reader, the strut section, the JSON writer, the note's designs."""

from __future__ import annotations

import numpy as np
import pytest

from hexiso.core.struts import DStrut, SpringDamper
from hexiso.errors import ConfigError
from hexiso.io import struts, writers
from hexiso.io.reader import SectionReader


def test_strut_section_reader():
    m = struts.parse_strut_model(SectionReader("struts", {"stiffness": 710.0}))
    assert isinstance(m, SpringDamper)
    np.testing.assert_array_equal(m.k, np.full(6, 710.0))
    d = struts.parse_strut_model(
        SectionReader("struts", {"model": "d-strut", "k_a": 1.0, "k_b": 2.0, "c_a": 3.0})
    )
    assert isinstance(d, DStrut) and d.as_dict() == {
        "model": "d-strut",
        "k_a": 1.0,
        "k_b": 2.0,
        "c_a": 3.0,
    }
    with pytest.raises(ConfigError, match=r"struts\.k_b"):
        struts.parse_strut_model(
            SectionReader("struts", {"model": "d-strut", "k_a": 1.0, "k_b": -2.0, "c_a": 3.0})
        )
    with pytest.raises(ConfigError, match=r"struts\.stiffnes"):
        struts.parse_strut_model(SectionReader("struts", {"stiffness": 1.0, "stiffnes": 2.0}))


def _json_round_trip(obj):
    """The reference of :func:`writers._plain`: json's own encoding and decoding, numpy
    values through ``tolist``/``item``, nan and inf read back as None."""
    import json

    def default(o):
        if isinstance(o, np.ndarray):
            return o.tolist()
        if isinstance(o, np.generic):
            return o.item()
        return o.as_dict()

    return json.loads(json.dumps(obj, default=default), parse_constant=lambda _c: None)


def test_to_json_plain_values_equal_json_round_trip():
    import enum
    from types import SimpleNamespace

    class Colour(enum.StrEnum):
        RED = "red"

    class Level(enum.IntEnum):
        HIGH = 3

    as_dict = SimpleNamespace(as_dict=lambda: {"grid": np.arange(3.0), "flag": np.bool_(True)})
    doc = {
        "floats": np.array([[0.5, np.nan], [-np.inf, 1e300]]),
        "finite": np.linspace(0.0, 1.0, 7),
        "ints": np.arange(4, dtype=np.int32),
        "bools": np.array([True, False]),
        "text": np.array(["a", "b"]),
        "objects": np.array([1.5, None, np.float64(np.nan)], dtype=object),
        "scalars": [np.float64(2.5), np.int64(7), np.float32(np.inf), float("-inf"), -0.0],
        "tuple": (1, (2.0, "x"), []),
        "enums": [Colour.RED, Level.HIGH],
        "object": as_dict,
        3: "int key",
        2.5: "float key",
        True: "bool key",
        None: "none key",
        "empty": {},
    }
    plain = writers._plain(doc)
    assert plain == _json_round_trip(doc)
    # the same types too (a str or int subclass would change the layout of its list)
    flat = json_leaves(plain)
    assert {type(v) for v in flat} <= {str, int, float, bool, type(None)}
    assert [str(v) for v in flat] == [str(v) for v in json_leaves(_json_round_trip(doc))]
    with pytest.raises(TypeError, match="keys must be"):
        writers._plain({(1, 2): "tuple key"})
    with pytest.raises(TypeError, match="not JSON serialisable"):
        writers._plain({"set": {1, 2}})


def json_leaves(obj):
    """The scalars of a plain JSON value, depth first."""
    if isinstance(obj, dict):
        return [x for v in obj.values() for x in json_leaves(v)]
    if isinstance(obj, list):
        return [x for v in obj for x in json_leaves(v)]
    return [obj]


def test_to_json_is_strict_and_lays_lists_of_numbers_on_one_line():
    import json

    doc = {
        "curve": np.array([0.5, np.nan, np.inf, -np.inf]),
        "nested": {"rows": [[1, 2], [3, 4]], "empty": [], "none": {}},
        "mixed": [1, {"k": np.float64(2.5)}],
        3: "int key",
    }
    text = writers.to_json(doc)
    # nan and inf as null (strict JSON: the parser refuses the bare constants)
    back = json.loads(text, parse_constant=lambda c: pytest.fail(f"non-strict {c}"))
    assert back == {
        "curve": [0.5, None, None, None],
        "nested": {"rows": [[1, 2], [3, 4]], "empty": [], "none": {}},
        "mixed": [1, {"k": 2.5}],
        "3": "int key",
    }
    lines = text.splitlines()
    assert '  "curve": [0.5, null, null, null],' in lines
    assert "      [1, 2]," in lines  # a list of lists: one row per line
    assert '      "k": 2.5' in lines
    assert json.loads(writers.to_json(doc, indent=None)) == back
    assert "\n" not in writers.to_json(doc, indent=None)
