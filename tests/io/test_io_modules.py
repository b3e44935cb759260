"""The io modules: one reader, the old names of hexiso.io.config, the note's designs."""

from __future__ import annotations

import numpy as np
import pytest

from hexiso.core.struts import DStrut, SpringDamper
from hexiso.errors import ConfigError
from hexiso.io import config, reader, struts, writers
from hexiso.io.reader import SectionReader


@pytest.mark.parametrize(
    ("name", "module"),
    [
        ("SectionReader", reader),
        ("check_number", reader),
        ("check_array", reader),
        ("load_toml", reader),
        ("design_to_dict", writers),
        ("dump_toml", writers),
        ("write_text_atomic", writers),
        ("parse_strut_model", struts),
    ],
)
def test_config_keeps_the_old_names(name, module):
    # other packages import these from hexiso.io.config
    assert getattr(config, name) is getattr(module, name)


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
