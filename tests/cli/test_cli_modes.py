"""The ``hexiso modes`` command."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from hexiso.cli import main

TABLE5_HZ = [1.00, 1.00, 1.59, 2.34, 2.34, 2.90]  # note Table 5


def test_modes_json_cubic(examples_dir, capsys):
    assert main(["modes", str(examples_dir / "cubic_hexapod.toml"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(out["frequencies_hz"], TABLE5_HZ, atol=0.005)
    assert len(out["mode_shapes"]) == 6 and all(len(s) == 6 for s in out["mode_shapes"])
    assert out["dominant_dof"] == ["rx", "ry", "z", "rx", "ry", "rz"]
    assert out["damping_ratios"] == [0.0] * 6
    K = np.array(out["stiffness_matrix"])
    # docs/theory.md, section 6
    assert K[0, 0] == pytest.approx(1419.74, rel=1e-4)
    assert K[5, 5] == pytest.approx(67.474, rel=1e-4)
    assert np.array(out["mass_matrix"])[0, 0] == pytest.approx(14.233)
    np.testing.assert_allclose(out["strut_lengths"], 0.178 * np.sqrt(1.5), rtol=2e-4)
    # h* = -R_P H e / D^2 with e = R_P - R_B cos 60 deg = 0.089, D^2 = R^2 (Eq. 3 corrected)
    assert out["compliance_center_height"] == pytest.approx(-0.178 * 0.1259 * 0.089 / 0.178**2)
    # Eq. 15 scaling: each mode's largest component is +1.
    for shape in out["mode_shapes"]:
        assert max(shape) == pytest.approx(1.0)


def test_modes_table_cubic(examples_dir, capsys):
    assert main(["modes", str(examples_dir / "cubic_hexapod.toml")]) == 0
    out = capsys.readouterr().out
    for f in ("1.0000", "1.5900", "2.3400", "2.9000"):
        assert f in out
    assert "Mode matrix U" in out and "dominant" in out and "zeta" in out


def test_modes_general_geometry_leaves_out_hstar(tmp_path, cubic_hexapod, capsys):
    p = cubic_hexapod.payload_joints.tolist()
    b = cubic_hexapod.base_joints.tolist()
    (tmp_path / "g.toml").write_text(
        f"[hexapod]\npayload_joints = {p}\nbase_joints = {b}\nheight = 0.1259\n"
        "[struts]\nstiffness = 710.0\n"
        "[payload]\nmass = 14.233\ncenter_of_mass = [0, 0, 0.03592]\n"
        "inertia = [0.19728, 0.19728, 0.20323]\n"
    )
    assert main(["modes", str(tmp_path / "g.toml"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    # h* (note Eq. 3), the closed forms (Eqs. 5-8) and their kappa bound are for the
    # symmetric geometry only: left out, never null
    assert not {"compliance_center_height", "closed_form_frequencies_hz", "kappa_bound"} & set(out)
    assert "null" not in json.dumps(out)


def test_bad_file_exits_2_without_traceback(tmp_path, capsys):
    (tmp_path / "bad.toml").write_text("[hexapod]\npayload_radius = -1\n")
    assert main(["modes", str(tmp_path / "bad.toml")]) == 2
    err = capsys.readouterr().err
    assert "hexapod.payload_radius" in err and "Traceback" not in err
    assert main(["modes", str(tmp_path / "missing.toml")]) == 2
    assert main(["modes"]) == 2  # usage error


def test_console_script_runs(examples_dir):
    r = subprocess.run(
        [sys.executable, "-m", "hexiso", "modes", str(examples_dir / "note_di.toml"), "--json"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 0, r.stderr
    assert len(json.loads(r.stdout)["frequencies_hz"]) == 6
    r = subprocess.run(
        [sys.executable, "-m", "hexiso", "modes", "/nonexistent.toml"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr and "not found" in r.stderr


def test_args_helpers_build_the_command_shape(capsys):
    import argparse

    from hexiso.cli.args import add_command, add_design_file, add_json

    sub = argparse.ArgumentParser().add_subparsers()

    def run(args):
        return 7

    p = add_command(sub, "demo", run, help="h", description="d")
    add_design_file(p, optional=True)
    add_json(p)
    args = p.parse_args([])
    assert args.handler is run and args.file is None and args.json is False
    args = p.parse_args(["f.toml", "--json"])
    assert args.file == "f.toml" and args.json is True
    q = add_command(sub, "demo2", run, help="h", description="d")
    add_design_file(q)
    with pytest.raises(SystemExit):
        q.parse_args([])  # FILE is required unless optional=True


@pytest.mark.parametrize("value", [0, 201, None])
def test_args_check_int_range(value):
    from hexiso.cli.args import check_int_range
    from hexiso.errors import InputError

    with pytest.raises(InputError, match=r"--modes.*an integer from 1 to 200"):
        check_int_range("--modes", value, 1, 200)


def test_args_check_positive_and_progress(capsys):
    from hexiso.cli.args import check_int_range, check_positive, progress_printer
    from hexiso.errors import InputError

    assert check_int_range("--modes", 1, 1, 200) == 1
    assert check_positive("--mesh-size", None, "x") is None
    assert check_positive("--mesh-size", 5.0, "x") == 5.0
    with pytest.raises(InputError, match="--mesh-size"):
        check_positive("--mesh-size", 0.0, "a positive element size in mm")
    progress_printer(quiet=True)("hidden")
    progress_printer(quiet=False)("meshing")
    err = capsys.readouterr().err
    assert "hidden" not in err
    assert re.fullmatch(r"  \[ +\d+\.\d s\] meshing\n", err)


def test_modes_json_reports_overdamped_modes(examples_dir, tmp_path, capsys):
    # Proportional damping c = 1e6 N s/m per strut on the cubic design: C = (c/k) K, so
    # zeta_j = c omega_j / (2 k) = 4424.7 for the lowest mode (far above 1: overdamped).
    text = (examples_dir / "cubic_hexapod.toml").read_text()
    p = tmp_path / "damped.toml"
    p.write_text(re.sub(r"(?m)^damping = .*$", "damping = 1e6", text))
    assert main(["modes", str(p), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["overdamped"] == [True] * 6
    assert out["damping_ratios"][0] == pytest.approx(1e6 * 2 * np.pi * 1.0 / (2 * 710.0), rel=2e-3)
    assert main(["modes", str(examples_dir / "cubic_hexapod.toml"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["overdamped"] == [False] * 6


def test_modes_energy_split_and_coupled_modes(examples_dir, capsys):
    # By the symmetry of the note's designs z and rz are uncoupled (docs/theory.md,
    # section 4): pure modes; the two lateral pairs mix a translation and a tilt.
    assert main(["modes", str(examples_dir / "note_ldi.toml"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    shares = np.array(out["energy_shares"])
    np.testing.assert_allclose(shares.sum(axis=1), 1.0, rtol=1e-12)
    assert out["coupled"] == [True, True, False, True, True, False]
    np.testing.assert_allclose(1 - shares.max(axis=1)[[2, 5]], 0.0, atol=1e-12)
    assert main(["modes", str(examples_dir / "note_ldi.toml")]) == 0
    text = capsys.readouterr().out
    assert re.search(r"\bz 100 %\s+pure\b", text) and "coupled" in text
