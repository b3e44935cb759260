"""The [disturbance] section and its files."""

from __future__ import annotations

import numpy as np
import pytest

from hexiso.disturbance import ITHACO_E_WHEEL, Cryocooler, MeasuredSpectrum, ReactionWheels
from hexiso.errors import ConfigError
from hexiso.io.disturbance import CROSS_COLUMNS, parse_disturbances

WHEEL = {"name": "RWA1", "model": "ithaco-e", "position": [0.3, 0, 0.1], "spin_axis": [0, 0, 1]}
SPEED = {"rpm": [300.0, 3000.0]}


def test_wheels_pyramid_and_speed(tmp_path):
    mapping = {
        "wheels": [{**WHEEL, "name": "RW0"}],
        "pyramid": {"model": "ithaco-e", "cant_deg": 30.0, "radius": 0.3, "height": 0.1},
        "wheel_speed": SPEED,
    }
    (src,) = parse_disturbances(mapping, tmp_path, reference_point=[0.0, 0.0, 0.5])
    assert isinstance(src, ReactionWheels)
    assert [w.name for w in src.wheels] == ["RW0", "RWA1", "RWA2", "RWA3", "RWA4"]
    assert src.rpm_range == (300.0, 3000.0)
    np.testing.assert_array_equal(src.point, [0.0, 0.0, 0.5])
    assert src.wheels[0].table is ITHACO_E_WHEEL


def test_duplicate_wheel_names_are_refused(tmp_path):
    mapping = {"wheels": [WHEEL], "pyramid": {"model": "ithaco-e", "cant_deg": 30, "radius": 0.3}}
    mapping["wheel_speed"] = SPEED
    with pytest.raises(ConfigError, match=r"unique among the sources.*wheels\[0\]") as err:
        parse_disturbances(mapping, tmp_path)
    assert err.value.field == "disturbance.pyramid.names[0]"


@pytest.mark.parametrize(
    ("change", "field", "match"),
    [
        ({"spin_axis": [0, 0, 0]}, "disturbance.wheels[0].spin_axis", "nonzero"),
        ({"spin_axis": [0, 1]}, "disturbance.wheels[0].spin_axis", "3 array"),
        ({"model": "hubble"}, "disturbance.wheels[0].model", "ithaco-e"),
        ({"colour": "red"}, "disturbance.wheels[0].colour", "unknown key"),
        ({"rotation": np.eye(3).tolist()}, "disturbance.wheels[0].spin_axis", "exactly one"),
    ],
)
def test_wheel_errors_name_the_key(tmp_path, change, field, match):
    mapping = {"wheels": [{**WHEEL, **change}], "wheel_speed": SPEED}
    with pytest.raises(ConfigError, match=match) as err:
        parse_disturbances(mapping, tmp_path)
    assert err.value.field == field


@pytest.mark.parametrize("rpm", [[3000.0, 300.0], [-5.0, 10.0], [100.0]])
def test_speed_range_errors(tmp_path, rpm):
    with pytest.raises(ConfigError) as err:
        parse_disturbances({"wheels": [WHEEL], "wheel_speed": {"rpm": rpm}}, tmp_path)
    assert err.value.field == "disturbance.wheel_speed.rpm"


def test_wheel_table_from_toml_csv_and_inline(tmp_path):
    (tmp_path / "w.toml").write_text(
        'name = "mine"\n[radial_force]\nharmonics = [1.0, 2.0]\ncoefficients = [1e-8, 2e-9]\n'
    )
    (tmp_path / "w.csv").write_text(
        "# my wheel\nkind,harmonic,coefficient\nradial_force,1,1e-8\nradial_force,2,2e-9\n"
        "axial_force,1.5,3e-9\n"
    )
    inline = {"radial_torque": {"harmonics": [1.0], "coefficients": [4e-9]}}
    wheels = [
        {**WHEEL, "name": "A", "model": None, "table": "w.toml"},
        {**WHEEL, "name": "B", "model": None, "table": "w.csv"},
        {**WHEEL, "name": "C", "model": None, "table": inline},
    ]
    for w in wheels:
        del w["model"]
    (src,) = parse_disturbances({"wheels": wheels, "wheel_speed": SPEED}, tmp_path)
    a, b, c = (w.table for w in src.wheels)
    np.testing.assert_array_equal(a.radial_force.coefficients, [1e-8, 2e-9])
    assert a.name == "mine" and a.axial_force.harmonics.size == 0
    np.testing.assert_array_equal(b.axial_force.harmonics, [1.5])
    np.testing.assert_array_equal(c.radial_torque.coefficients, [4e-9])


@pytest.mark.parametrize(
    ("rows", "match"),
    [
        ("radial_force,2,1e-8\nradial_force,1,1e-8\n", "strictly ascending"),
        ("radial_force,1,-1e-8\n", ">= 0"),
        ("radial_force,0,1e-8\n", "> 0"),
        ("radial_force,1,nan\n", ">= 0"),
        ("spin,1,1e-8\n", "radial_force, axial_force, radial_torque"),
        ("radial_force,1\n", "3 columns"),
    ],
)
def test_wheel_csv_errors(tmp_path, rows, match):
    (tmp_path / "w.csv").write_text("kind,harmonic,coefficient\n" + rows)
    w = {k: v for k, v in WHEEL.items() if k != "model"} | {"table": "w.csv"}
    with pytest.raises(ConfigError, match=match) as err:
        parse_disturbances({"wheels": [w], "wheel_speed": SPEED}, tmp_path)
    assert "w.csv" in str(err.value)


def test_cryocooler_section(tmp_path):
    mapping = {
        "cryocooler": [
            {
                "name": "cooler",
                "drive_hz": 40.0,
                "harmonics": [1, 2],
                "axial_n": [0.2, 0.05],
                "lateral_n": [0.01, 0.0],
                "position": [0.0, 0.5, 0.0],
                "axis": [1.0, 0.0, 0.0],
                "damping_ratio": 0.02,
            }
        ]
    }
    (c,) = parse_disturbances(mapping, tmp_path)
    assert isinstance(c, Cryocooler)
    np.testing.assert_allclose(np.abs(c.lines().phasors[:, 0]), [0.2, 0.05])
    bad = {"cryocooler": [{**mapping["cryocooler"][0], "damping_ratio": 1.5}]}
    with pytest.raises(ConfigError) as err:
        parse_disturbances(bad, tmp_path)
    assert err.value.field == "disturbance.cryocooler[0].damping_ratio"


def _write_spectrum(path, cross=None, rows=((1.0, 1e-6), (100.0, 1e-8))):
    header = ["frequency_hz", "x", "y", "z", "rx", "ry", "rz"]
    if cross is not None:
        header += list(CROSS_COLUMNS)
    lines = [",".join(header)]
    for f, v in rows:
        vals = [f] + [v] * 6 + ([cross] * 30 if cross is not None else [])
        lines.append(",".join(str(x) for x in vals))
    path.write_text("\n".join(lines) + "\n")


def test_measured_section(tmp_path):
    _write_spectrum(tmp_path / "s.csv")
    mapping = {"measured": [{"file": "s.csv", "point": [0, 0, 0], "kind": "acceleration"}]}
    (m,) = parse_disturbances(mapping, tmp_path)
    assert isinstance(m, MeasuredSpectrum)
    assert m.location == "base" and m.band_hz == (1.0, 100.0)
    _write_spectrum(tmp_path / "full.csv", cross=0.0)
    full = {"measured": [{"file": "full.csv", "point": [0, 0, 0], "kind": "wrench"}]}
    (m,) = parse_disturbances(full, tmp_path)
    assert m.kind == "wrench"


@pytest.mark.parametrize(
    ("writer", "match"),
    [
        (lambda p: _write_spectrum(p, rows=((10.0, 1e-6), (1.0, 1e-6))), "strictly increasing"),
        (lambda p: _write_spectrum(p, rows=((1.0, -1e-6), (10.0, 1e-6))), "auto-spectra >= 0"),
        (lambda p: _write_spectrum(p, rows=((1.0, float("nan")), (10.0, 1e-6))), "finite"),
        (lambda p: _write_spectrum(p, cross=5e-6), "eigenvalue"),
        (lambda p: p.write_text("frequency_hz,x,y\n1,1,1\n2,1,1\n"), "7 or 37 columns"),
        (lambda p: p.write_text("f,x,y,z,rx,ry,rz\n1,1,1,1,1,1,1\n"), "header"),
    ],
)
def test_measured_file_errors(tmp_path, writer, match):
    writer(tmp_path / "s.csv")
    mapping = {"measured": [{"file": "s.csv", "point": [0, 0, 0], "kind": "acceleration"}]}
    with pytest.raises(ConfigError, match=match) as err:
        parse_disturbances(mapping, tmp_path)
    assert "s.csv" in str(err.value)


def test_missing_file_and_unknown_section_key(tmp_path):
    mapping = {"measured": [{"file": "none.csv", "point": [0, 0, 0], "kind": "wrench"}]}
    with pytest.raises(ConfigError, match="not found") as err:
        parse_disturbances(mapping, tmp_path)
    assert err.value.field == "disturbance.measured[0].file"
    with pytest.raises(ConfigError, match="unknown key") as err:
        parse_disturbances({"wheel": []}, tmp_path)
    assert err.value.field == "disturbance.wheel"
    with pytest.raises(ConfigError, match="wheels to spin"):
        parse_disturbances({"wheel_speed": SPEED}, tmp_path)


def test_wheel_csv_header_is_checked(tmp_path):
    (tmp_path / "w.csv").write_text("h,c,kind\n1,1e-8,radial_force\n")
    w = {k: v for k, v in WHEEL.items() if k != "model"} | {"table": "w.csv"}
    with pytest.raises(ConfigError, match="kind,harmonic,coefficient") as err:
        parse_disturbances({"wheels": [w], "wheel_speed": SPEED}, tmp_path)
    assert err.value.field == "disturbance.wheels[0].table"
