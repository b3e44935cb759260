"""The design-file schema: physical bounds per key, booleans, known-key lists, messages.

Each case is one of the reliability issue's items 6-9 (the TOML side): the file is
refused at reading, with one line naming the key as the user wrote it, and without a
Python warning.
"""

from __future__ import annotations

import warnings

import pytest

from hexiso import ConfigError
from hexiso.errors import InputError
from hexiso.io.config import load_design
from hexiso.io.document import DesignDocument
from hexiso.io.jitter import read_jitter_settings
from hexiso.io.reader import SectionReader
from hexiso.io.response import read_psd, read_response_settings
from hexiso.io.telescope import design_from_mapping
from hexiso.study.inputs import load_inputs

# The cubic hexapod of note Table 4 with the note's reference payload (Tables 4-5).
GOOD = {
    "hexapod": (
        "payload_radius = 0.178\nbase_radius = 0.178\npayload_pair_angle_deg = 0.0\n"
        "base_pair_angle_deg = 120.0\nheight = 0.1259\n"
    ),
    "struts": "stiffness = 710.0\ndamping = 0.0\n",
    "payload": (
        "mass = 14.233\ncenter_of_mass = [0.0, 0.0, 0.03592]\n"
        "inertia = [0.19728, 0.19728, 0.20323]\n"
    ),
}


def _file(tmp_path, replace=None, extra=""):
    """A design file: GOOD with ``replace = (section, key, line)`` and ``extra`` appended."""
    parts = []
    for name, body in GOOD.items():
        lines = body.splitlines()
        if replace is not None and replace[0] == name:
            lines = [ln for ln in lines if not ln.startswith(replace[1] + " ")] + [replace[2]]
        parts.append(f"[{name}]\n" + "\n".join(lines) + "\n")
    p = tmp_path / "design.toml"
    p.write_text("\n".join(parts) + extra)
    return p


def _refused(call, key):
    """``call()`` raises an InputError whose one-line message starts with ``key = ``."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError) as exc:
            call()
    msg = str(exc.value)
    assert "\n" not in msg, msg
    assert msg.startswith(key + " = "), msg
    return msg


@pytest.mark.parametrize(
    ("section", "key", "line", "name"),
    [
        # item 9: booleans are never numbers
        ("payload", "inertia", "inertia = [true, true, true]", "payload.inertia"),
        ("payload", "center_of_mass", "center_of_mass = [true, 0, 0]", "payload.center_of_mass"),
        ("struts", "stiffness", "stiffness = [710, 710, 710, 710, 710, true]", "struts.stiffness"),
        # item 7: extreme values refused with their key before any solver
        ("payload", "inertia", "inertia = [1e300, 1e300, 1e300]", "payload.inertia"),
        ("payload", "inertia", "inertia = [1e-300, 1e-300, 1e-300]", "payload.inertia"),
        ("payload", "mass", "mass = 5e-324", "payload.mass"),
        ("payload", "mass", "mass = 9223372036854775807", "payload.mass"),
        ("payload", "center_of_mass", "center_of_mass = [0, 0, 1000.0]", "payload.center_of_mass"),
        ("struts", "stiffness", "stiffness = 1e-300", "struts.stiffness"),
        ("struts", "damping", "damping = 1e300", "struts.damping"),
        # item 8: no RuntimeWarning before the error
        ("hexapod", "payload_radius", "payload_radius = 1e300", "hexapod.payload_radius"),
        ("hexapod", "height", "height = 1e300", "hexapod.height"),
    ],
)
def test_extreme_and_boolean_values_refused_with_their_key(tmp_path, section, key, line, name):
    p = _file(tmp_path, (section, key, line))
    _refused(lambda: load_design(p), name)


def test_bad_inertia_matrix_on_one_line(tmp_path):
    line = "inertia = [[0.2, 0, 0], [0, nan, 0], [0, 0, 0.2]]"
    msg = _refused(
        lambda: load_design(_file(tmp_path, ("payload", "inertia", line))), "payload.inertia"
    )
    assert msg.startswith("payload.inertia = [[0.2, 0, 0], [0, nan, 0], [0, 0, 0.2]]:"), msg


@pytest.mark.parametrize(
    ("section", "known"),
    [
        ("hexapod", "payload_radius, base_radius, payload_pair_angle_deg"),
        ("payload", "mass, center_of_mass, inertia"),
        ("struts", "model, stiffness, damping"),
    ],
)
def test_unknown_key_lists_the_whole_schema(tmp_path, section, known):
    # The unknown key comes first: the list must not be the keys read so far.
    body = GOOD[section]
    p = tmp_path / "d.toml"
    text = "".join(
        f"[{n}]\n" + ("aaa = 1\n" if n == section else "") + b + "\n" for n, b in GOOD.items()
    )
    p.write_text(text)
    msg = _refused(lambda: load_design(p), f"{section}.aaa")
    assert known in msg, msg
    assert body  # the section's own keys follow the unknown one


def test_unknown_response_key_lists_the_schema():
    msg = _refused(
        lambda: read_response_settings(SectionReader("response", {"foo": 1})), "response.foo"
    )
    assert "fmin_hz, fmax_hz, points, output_point, base_point, attenuation_hz" in msg, msg


def test_unknown_psd_key_lists_every_axis():
    table = {"frequencies_hz": [1.0, 100.0], "w": [1e-6, 1e-6]}
    msg = _refused(lambda: read_psd(SectionReader("psd", table)), "psd.w")
    assert "file, frequencies_hz, x, y, z, rx, ry, rz" in msg, msg


@pytest.mark.parametrize("key", ["frequencies_hz", "z"])
def test_psd_given_as_a_table_names_the_key(key):
    table = {"frequencies_hz": [1.0, 100.0], "z": [1e-6, 1e-6]}
    table[key] = {"a": 1.0}
    _refused(lambda: read_psd(SectionReader("psd", table)), f"psd.{key}")


@pytest.mark.parametrize(
    ("table", "name"),
    [
        ({"cases": 5}, "jitter.cases"),
        ({"cases": []}, "jitter.cases"),
        ({"cases": ["tx", "qq"]}, "jitter.cases"),
        ({"fmin_hz": 300.0, "fmax_hz": 200.0}, "jitter.fmin_hz"),
        ({"fmax_hz": 1e300}, "jitter.fmax_hz"),
        ({"points": 10**9}, "jitter.points"),
        ({"foo": 1}, "jitter.foo"),
    ],
)
def test_jitter_section_refused_at_reading(table, name):
    _refused(lambda: read_jitter_settings(SectionReader("jitter", table)), name)


@pytest.mark.parametrize(
    ("table", "name"),
    [
        ({"points": 10**7}, "response.points"),
        ({"fmax_hz": 1e300}, "response.fmax_hz"),
    ],
)
def test_response_section_bounds(table, name):
    _refused(lambda: read_response_settings(SectionReader("response", table)), name)


def test_jitter_cases_refused_by_the_study_before_any_build(tmp_path):
    p = _file(tmp_path, extra="\n[jitter]\ncases = []\n")
    _refused(lambda: load_inputs(p, quick=True), "jitter.cases")


MASS = {"mass_kg": 2.0, "face": "main_plate_back", "center_mm": [0.0, 0.0, -10.0]}


@pytest.mark.parametrize(
    ("section", "name"),
    [
        (
            {"masses": {"box": {**MASS, "center_mm": [0, 0, -1e9]}}},
            "telescope.masses.box.center_mm",
        ),
        (
            {"masses": {"box": {**MASS, "center_mm": [0, 0, 1e300]}}},
            "telescope.masses.box.center_mm",
        ),
        ({"masses": {"box": {**MASS, "mass_kg": 1e300}}}, "telescope.masses.box.mass_kg"),
        ({"mesh_size_mm": 1e300}, "telescope.mesh_size_mm"),
        ({"separation_mm": 1e300}, "telescope.separation_mm"),
    ],
)
def test_telescope_values_refused_at_reading(section, name):
    _refused(lambda: design_from_mapping(section), name)


def test_lumped_mass_far_away_refused_by_the_study_at_reading(tmp_path):
    extra = (
        '\n[telescope.masses.box]\nmass_kg = 2.0\nface = "main_plate_back"\n'
        "center_mm = [0, 0, -1e9]\n"
    )
    _refused(
        lambda: load_inputs(_file(tmp_path, extra=extra), quick=True),
        "telescope.masses.box.center_mm",
    )


def test_telescope_file_with_a_misspelt_section_is_refused(tmp_path):
    p = tmp_path / "t.toml"
    p.write_text("[telescop]\nmesh_size_mm = 100\n")
    msg = _refused(lambda: DesignDocument.load(p).telescope_design(), "telescop")
    assert "telescope" in msg.split(":", 1)[1]


def test_valid_values_keep_their_numbers(tmp_path):
    d = load_design(_file(tmp_path))
    assert d.payload.mass == 14.233  # note Table 5
    assert float(d.stiffness[0]) == 710.0  # note Table 4
    js = read_jitter_settings(SectionReader("jitter", {"cases": ["tz"], "points": 100_000}))
    assert js.cases == ("tz",) and js.points == 100_000
    assert isinstance(ConfigError("a", 1, "b"), InputError)


def test_design_variable_bounds_refused_at_reading(tmp_path, examples_dir):
    text = (examples_dir / "custom_problem.toml").read_text()
    p = tmp_path / "c.toml"
    p.write_text(text.replace("height = [0.05, 0.6]", "height = [0.05, 1e300]"))
    from hexiso.io.document import DesignDocument

    _refused(lambda: DesignDocument.load(p).problem(), "design.variables.height")


def test_singular_geometry_names_the_section_once(tmp_path):
    p = _file(tmp_path, ("hexapod", "height", "height = 1e-9"))
    msg = _refused(lambda: load_design(p), "hexapod.height")  # below the 1 mm bound
    assert "hexapod.hexapod" not in msg


def test_coincident_struts_name_the_pair_angles(tmp_path):
    # phi = theta = 0 with R_P != R_B: the two struts of a pair join the same joints (a
    # singular geometry of the symmetric form is named by the keys that made it).
    p = _file(tmp_path, ("hexapod", "base_radius", "base_radius = 0.2"))
    p.write_text(p.read_text().replace("base_pair_angle_deg = 120.0", "base_pair_angle_deg = 0.0"))
    msg = _refused(
        lambda: load_design(p), "hexapod.payload_pair_angle_deg, hexapod.base_pair_angle_deg"
    )
    assert "join the same joints" in msg


@pytest.mark.parametrize("kind", ["directory", "binary"])
def test_telescope_file_that_is_no_toml_text(tmp_path, capsys, kind):
    from hexiso.cli import main

    p = tmp_path / "t.toml"
    if kind == "directory":
        p.mkdir()
    else:
        p.write_bytes(b"\x00\x01\xff\xfe")
    assert main(["telescope", str(p)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"hexiso telescope: error: FILE = '{p}'")
