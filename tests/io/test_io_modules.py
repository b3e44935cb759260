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
