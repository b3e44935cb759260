"""The ``[telescope]`` section of a design file (hexiso.io.telescope)."""

from __future__ import annotations

import pytest

from hexiso.errors import ConfigError, InputError
from hexiso.io.document import DesignDocument


def test_toml_section(tmp_path):
    f = tmp_path / "t.toml"
    f.write_text(
        "[telescope]\nstrut_width_mm = 12\nmesh_size_mm = 50\n"
        '[telescope.materials]\nsupport_frame = "ti6al4v"\n'
    )
    d = DesignDocument.load(f).telescope_design()
    assert d.strut_width == pytest.approx(0.012) and d.mesh_size == pytest.approx(0.05)
    assert d.materials["support_frame"] == "ti6al4v"
    f.write_text("[telescope]\nstrut_diameter_mm = 12\n")
    with pytest.raises(ConfigError, match=r"telescope.strut_diameter_mm"):
        DesignDocument.load(f).telescope_design()
    f.write_text('[telescope.materials]\nsupport_frame = "wood"\n')
    with pytest.raises(InputError, match=r"materials.support_frame"):
        DesignDocument.load(f).telescope_design()


def test_telescope_section_number_check(tmp_path):
    f = tmp_path / "t.toml"
    f.write_text('[telescope]\nstrut_width_mm = "12"\n')
    with pytest.raises(ConfigError, match=r"telescope.strut_width_mm.*a number"):
        DesignDocument.load(f).telescope_design()
    with pytest.raises(ConfigError, match="FILE"):
        DesignDocument.load(tmp_path / "missing.toml").telescope_design()
