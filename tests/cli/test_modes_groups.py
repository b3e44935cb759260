"""``hexiso modes``: repeated modes reported as one group each."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from hexiso.cli import main
from hexiso.core import closed_form as cf
from json_nulls import unexplained_nulls

TABLE5_HZ = [1.00, 1.00, 1.59, 2.34, 2.34, 2.90]  # note Table 5
REFERENCE_MASS = 14.233  # kg, the note's reference payload (docs/theory.md, section 6)
REFERENCE_INERTIA = (0.19728, 0.19728, 0.20323)  # kg m^2 about the CoM, same source


def _table(text: str) -> str:
    """The frequency table of the ``modes`` text (up to its first blank line)."""
    return text.split("\n\n")[0]


def test_cubic_json_groups(examples_dir, capsys):
    assert main(["modes", str(examples_dir / "cubic_hexapod.toml"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    groups = out["groups"]
    assert [g["modes"] for g in groups] == [[1, 2], [4, 5]]
    np.testing.assert_allclose([g["frequency_hz"] for g in groups], [1.00, 2.34], atol=0.005)
    for g in groups:
        assert len(g["energy"]) == 6 and sum(g["energy"]) == pytest.approx(1.0)
        # the lateral pairs mix x with ry and y with rx in equal parts (mirror symmetry)
        e = g["energy"]
        assert e[0] == pytest.approx(e[1]) and e[3] == pytest.approx(e[4])
        assert g["coupling"] == pytest.approx(1.0 - e[0] - e[1] if e[0] > e[3] else 1 - 2 * e[3])
    assert [g["dominant"] for g in groups] == [["x", "y"], ["rx", "ry"]]
    # the per-mode keys are kept for every mode (six entries) and say what they mean
    np.testing.assert_allclose(out["frequencies_hz"], TABLE5_HZ, atol=0.005)
    assert len(out["coupling"]) == 6 and len(out["dominant_dof"]) == 6
    assert "groups" in out["per_mode_of_groups"] and out["repeated_rtol"] == 1e-4
    assert unexplained_nulls(out) == []


def test_cubic_text_has_one_row_a_group(examples_dir, capsys):
    assert main(["modes", str(examples_dir / "cubic_hexapod.toml"), "--json"]) == 0
    per_mode = json.loads(capsys.readouterr().out)
    assert main(["modes", str(examples_dir / "cubic_hexapod.toml")]) == 0
    text = capsys.readouterr().out
    table = _table(text)
    rows = [line.split() for line in table.splitlines()[3:]]
    assert [r[0] for r in rows] == ["1-2", "3", "4-5", "6"]
    assert re.search(r"^ +1-2 +1\.0000 .* x, y .*2 repeated, coupled", table, re.M)
    assert "2 modes at 1.0000 Hz, 2 modes at 2.3400 Hz" in text
    # the basis-dependent per-mode coupling of a repeated mode is not printed ...
    assert f"{per_mode['coupling'][0]:.3f}" not in table
    # ... while a mode that is not repeated keeps its row as before
    assert re.search(r"^ +3 +1\.5900 +1\.5900 +0\.0000 +z +0\.000 +z 100 % +pure", table, re.M)
    assert "columns 1-2, 4-5: one basis" in text


def _quadruple_file(tmp_path) -> tuple[str, float]:
    """The cubic geometry at h = h* (note Eq. 3) and at the height where the decoupled
    lateral and tilt frequencies agree, H = D^2 sqrt(I/m)/(R_P R_B s) (from
    3 k D^2/(m L^2) = 3 k H^2 R_P^2 R_B^2 s^2/(I D^2 L^2), docs/theory.md, section 4),
    with the stiffness that puts them at 1 Hz (omega_x^2 = 3 k D^2/(m L^2))."""
    rp = rb = 0.178  # m, note Table 4
    phi, theta = 0.0, 120.0  # deg, note Table 4
    g = cf.geometry_terms(rp, rb, math.radians(phi), math.radians(theta), 0.0)
    H = float(g.D2 * math.sqrt(REFERENCE_INERTIA[0] / REFERENCE_MASS) / (rp * rb * g.s))
    d = cf.SymmetricDesign(rp, rb, math.radians(phi), math.radians(theta), height=H)
    hstar = float(cf.compliance_center_height(d))
    k = float((2 * math.pi) ** 2 * REFERENCE_MASS * (g.D2 + H**2) / (3 * g.D2))
    path = tmp_path / "quadruple.toml"
    path.write_text(
        f"[hexapod]\npayload_radius = {rp}\nbase_radius = {rb}\n"
        f"payload_pair_angle_deg = {phi}\nbase_pair_angle_deg = {theta}\nheight = {H!r}\n"
        f"[struts]\nstiffness = {k!r}\n"
        f"[payload]\nmass = {REFERENCE_MASS}\ncenter_of_mass = [0.0, 0.0, {hstar!r}]\n"
        f"inertia = {list(REFERENCE_INERTIA)}\n"
    )
    return str(path), k


def test_four_modes_at_one_hertz(tmp_path, capsys):
    path, _ = _quadruple_file(tmp_path)
    assert main(["modes", path, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    (group,) = out["groups"]
    assert group["modes"] == [1, 2, 3, 4]
    assert group["frequency_hz"] == pytest.approx(1.0, rel=1e-9)  # the stiffness chosen
    assert group["dominant"] == ["x", "y", "rx", "ry"]
    # decoupled (h = h*): the group's four modes lie in x, y, rx, ry only
    assert group["coupling"] == pytest.approx(0.0, abs=1e-9)
    assert main(["modes", path]) == 0
    table = _table(capsys.readouterr().out)
    assert re.search(r"^ +1-4 +1\.0000 .*x, y, rx, ry +0\.000 .*4 repeated, pure", table, re.M)
