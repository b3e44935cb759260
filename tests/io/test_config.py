"""Design files: loading, every bad input, writing back."""

from __future__ import annotations

import numpy as np
import pytest

from hexiso import ConfigError
from hexiso.io.config import load_design, parse_design, write_design
from hexiso.io.writers import design_to_dict, dump_toml

GOOD = """
[hexapod]
payload_radius = 0.178
base_radius = 0.178
payload_pair_angle_deg = 0.0
base_pair_angle_deg = 120.0
height = 0.1259

[struts]
stiffness = 710.0
damping = 0.0

[payload]
mass = 14.233
center_of_mass = [0.0, 0.0, 0.03592]
inertia = [0.19728, 0.19728, 0.20323]
"""


def _write(tmp_path, text):
    p = tmp_path / "design.toml"
    p.write_text(text)
    return p


def test_example_files_load(examples_dir):
    for name in ("cubic_hexapod.toml", "note_ldi.toml", "note_di.toml"):
        d = load_design(examples_dir / name)
        assert d.payload.mass == pytest.approx(14.233)
        assert d.hexapod.parameters is not None


def test_general_form(tmp_path, cubic_hexapod):
    p = cubic_hexapod.payload_joints.tolist()
    b = cubic_hexapod.base_joints.tolist()
    text = GOOD.split("[struts]")[1]
    doc = f"[hexapod]\npayload_joints = {p}\nbase_joints = {b}\nheight = 0.1259\n[struts]{text}"
    d = load_design(_write(tmp_path, doc))
    assert d.hexapod.parameters is None
    np.testing.assert_allclose(
        d.system().modes().frequencies_hz, [1.00, 1.00, 1.59, 2.34, 2.34, 2.90], atol=0.005
    )


def test_full_inertia_matrix_and_per_strut_values(tmp_path):
    text = GOOD.replace(
        "inertia = [0.19728, 0.19728, 0.20323]",
        "inertia = [[0.19728, 0.0, 0.0], [0.0, 0.19728, 0.0], [0.0, 0.0, 0.20323]]",
    ).replace("stiffness = 710.0", "stiffness = [710.0, 710.0, 710.0, 710.0, 710.0, 710.0]")
    d = load_design(_write(tmp_path, text))
    assert d.stiffness.shape == (6,)


def _mutate(text, old, new):
    assert old in text
    return text.replace(old, new)


BAD = [
    # (old, new, field named in the message, accepted text)
    ("payload_radius = 0.178\n", "", "hexapod.payload_radius", "required"),
    ("[payload]", "[payloads]", "payloads", "known section"),
    ("height = 0.1259", "height = 0.1259\nheigth = 0.1", "hexapod.heigth", "unknown key"),
    ("mass = 14.233", 'mass = "14.233"', "payload.mass", "a number"),
    ("mass = 14.233", "mass = nan", "payload.mass", "finite"),
    ("mass = 14.233", "mass = 0.0", "payload.mass", "> 0"),
    ("mass = 14.233", "mass = -2.0", "payload.mass", "> 0"),
    ("stiffness = 710.0", "stiffness = -710.0", "struts.stiffness", "> 0"),
    ("stiffness = 710.0", "stiffness = 0.0", "struts.stiffness", "> 0"),
    ("stiffness = 710.0", "stiffness = [1.0, 2.0]", "struts.stiffness", "list of 6"),
    ("damping = 0.0", "damping = -1.0", "struts.damping", ">= 0"),
    ("damping = 0.0", "damping = inf", "struts.damping", "finite"),
    ("base_radius = 0.178", "base_radius = 0.0", "hexapod.base_radius", ">= 0.001 m"),
    ("payload_radius = 0.178", "payload_radius = -0.1", "hexapod.payload_radius", ">= 0.001 m"),
    ("height = 0.1259", "height = 0.0", "hexapod.height", ">= 0.001 m"),
    ("height = 0.1259", "height = true", "hexapod.height", "a number"),
    (
        "base_pair_angle_deg = 120.0",
        "base_pair_angle_deg = 0.0",
        "hexapod.base_pair_angle_deg",
        "different from payload_pair_angle_deg",
    ),
    (
        "base_pair_angle_deg = 120.0",
        "base_pair_angle_deg = 190.0",
        "hexapod.base_pair_angle_deg",
        "<= 180",
    ),
    (
        "inertia = [0.19728, 0.19728, 0.20323]",
        "inertia = [0.1, 0.1, 0.5]",
        "payload.inertia",
        "triangle inequality",
    ),
    (
        "inertia = [0.19728, 0.19728, 0.20323]",
        "inertia = [0.1, 0.1, -0.1]",
        "payload.inertia",
        "positive definite",
    ),
    (
        "inertia = [0.19728, 0.19728, 0.20323]",
        "inertia = [[0.2, 0.1, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.2]]",
        "payload.inertia",
        "symmetric",
    ),
    (
        "inertia = [0.19728, 0.19728, 0.20323]",
        "inertia = [0.1, 0.1]",
        "payload.inertia",
        "3 principal values",
    ),
    (
        "center_of_mass = [0.0, 0.0, 0.03592]",
        "center_of_mass = [0.0, 0.03592]",
        "payload.center_of_mass",
        "3 array",
    ),
    (
        "center_of_mass = [0.0, 0.0, 0.03592]",
        'center_of_mass = "up"',
        "payload.center_of_mass",
        "3 array",
    ),
]


@pytest.mark.parametrize(("old", "new", "field", "accepted"), BAD)
def test_bad_design_files(tmp_path, old, new, field, accepted):
    with pytest.raises(ConfigError) as exc:
        load_design(_write(tmp_path, _mutate(GOOD, old, new)))
    msg = str(exc.value)
    assert exc.value.field == field, msg
    assert accepted in msg


def test_missing_section(tmp_path):
    text = GOOD.split("[payload]")[0]
    with pytest.raises(ConfigError, match="payload"):
        load_design(_write(tmp_path, text))


def test_general_form_bad_shapes(tmp_path, cubic_hexapod):
    p = cubic_hexapod.payload_joints.tolist()[:5]
    b = cubic_hexapod.base_joints.tolist()
    text = GOOD.split("[struts]")[1]
    doc = f"[hexapod]\npayload_joints = {p}\nbase_joints = {b}\nheight = 0.1\n[struts]{text}"
    with pytest.raises(ConfigError) as exc:
        load_design(_write(tmp_path, doc))
    assert exc.value.field == "hexapod.payload_joints"
    assert "6x3" in str(exc.value)


def test_general_form_singular(tmp_path):
    from hexiso import Hexapod

    p = Hexapod.symmetric(0.178, 0.2, 10.0, 100.0, 0.1).payload_joints.tolist()
    text = GOOD.split("[struts]")[1]
    doc = f"[hexapod]\npayload_joints = {p}\nbase_joints = {p}\nheight = 0.1\n[struts]{text}"
    with pytest.raises(ConfigError, match="singular"):
        load_design(_write(tmp_path, doc))


def test_mixed_forms_rejected(tmp_path, cubic_hexapod):
    p = cubic_hexapod.payload_joints.tolist()
    text = GOOD.replace("height = 0.1259", f"height = 0.1259\npayload_joints = {p}")
    with pytest.raises(ConfigError, match="not both"):
        load_design(_write(tmp_path, text))


def test_file_errors(tmp_path):
    with pytest.raises(ConfigError, match="not found"):
        load_design(tmp_path / "nope.toml")
    with pytest.raises(ConfigError, match="valid TOML"):
        load_design(_write(tmp_path, "[hexapod\n"))
    with pytest.raises(ConfigError, match="directory"):
        load_design(tmp_path)


def test_round_trip(tmp_path, cubic_system):
    doc = design_to_dict(cubic_system.hexapod, cubic_system.payload, cubic_system.stiffness)
    path = write_design(tmp_path / "out" / "d.toml", doc, header="round trip")
    d = load_design(path)
    np.testing.assert_allclose(
        d.system().modes().frequencies_hz, cubic_system.modes().frequencies_hz, rtol=1e-14
    )
    assert dump_toml(doc).startswith("[hexapod]")
    assert not list((tmp_path / "out").glob("*.tmp"))


def test_write_design_refuses_invalid(tmp_path):
    with pytest.raises(ConfigError):
        write_design(tmp_path / "bad.toml", {"hexapod": {}})
    assert not (tmp_path / "bad.toml").exists()


def test_parse_design_requires_mapping():
    with pytest.raises(ConfigError):
        parse_design([])  # type: ignore[arg-type]
