"""The default telescope: prescription, mass properties, modes, command, bad input."""

from __future__ import annotations

import argparse
import dataclasses
import json
import math

import numpy as np
import pytest

from hexiso.core.eigen import eigenmodes
from hexiso.errors import GeometryError, HexisoError, InputError
from hexiso.telescope import DEFAULT_PRESCRIPTION, default_design
from hexiso.telescope.geometry import mesh_telescope

# the note's payload (docs/theory.md, section 6) and the required tolerances
REF_MASS, REF_I, REF_H = 14.233, np.array([0.19728, 0.19728, 0.20323]), 0.03592


def test_prescription_derived_values():
    # f1 = 360, m = 4, d = 250 mm: p = f1 - d = 110, q = m p = 440, R2 = 2 p q/(q - p)
    # = 293.33 mm, K2 = -((m+1)/(m-1))^2 = -25/9, BFD = q - d = 190 mm, EFL = 1440 mm
    p = DEFAULT_PRESCRIPTION
    assert p.efl == pytest.approx(1.440)
    assert p.secondary_radius == pytest.approx(2 * 0.110 * 0.440 / 0.330)
    assert p.secondary_conic == pytest.approx(-25 / 9)
    assert p.back_focal_distance == pytest.approx(0.190)
    assert p.primary_radius == pytest.approx(0.720)
    # the secondary images the primary focus at the final focus: 1/p' + 1/q = 2/R2
    assert pytest.approx(2 / p.secondary_radius) == 1 / 0.110 - 1 / 0.440


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"separation": 0.37}, "separation_mm"),  # beyond the primary focus
        ({"separation": 0.30}, "separation_mm"),  # focus in front of the primary
        ({"primary_hole_diameter": 0.02}, "primary_hole_diameter_mm"),  # beam cannot pass
        ({"magnification": 0.8}, "magnification"),
    ],
)
def test_prescription_bad_input(kwargs, field):
    with pytest.raises(GeometryError) as e:
        dataclasses.replace(DEFAULT_PRESCRIPTION, **kwargs)
    assert e.value.field == field


def test_design_bad_input():
    d = default_design()
    with pytest.raises(GeometryError, match="m1_thickness_mm"):
        d.with_(m1_thickness=-0.01)
    with pytest.raises(InputError, match=r"materials.main_plate"):
        d.with_(materials={**d.materials, "main_plate": "unobtainium"})
    # the focus would sit inside the main plate
    with pytest.raises(GeometryError, match="separation_mm"):
        d.with_(prescription=dataclasses.replace(DEFAULT_PRESCRIPTION, separation=0.285))


def test_mesh_size_memory_limit():
    with pytest.raises(InputError, match="mesh_size_mm"):
        mesh_telescope(default_design(), 0.001)


def test_default_telescope_mass_properties(coarse_model):
    # the requirement is 3% / 10% / 5 mm; the default design holds 1% / 2% / 1 mm so that
    # the flexible isolator modes stay close to the note's Table 5
    mp = coarse_model.mass_properties()
    assert mp.mass == pytest.approx(REF_MASS, rel=0.01)
    np.testing.assert_allclose(np.diag(mp.inertia), REF_I, rtol=0.02)
    assert abs(mp.center_of_mass[2] - REF_H) <= 0.001
    # exact 3-fold symmetry of the mesh: CoM on the axis, Ixx = Iyy, no products of
    # inertia, to round-off
    assert np.abs(mp.center_of_mass[:2]).max() < 1e-12
    assert mp.inertia[0, 0] == pytest.approx(mp.inertia[1, 1], rel=1e-10)
    assert np.abs(mp.inertia - np.diag(np.diag(mp.inertia))).max() < 1e-10 * mp.inertia[2, 2]
    budget = coarse_model.part_masses()
    assert sum(budget.values()) == pytest.approx(mp.mass, rel=1e-6)


def test_mesh_maps_to_itself_under_120_degree_rotation(coarse_model):
    from scipy.spatial import cKDTree

    from hexiso.telescope.design import rotation_z

    mesh = coarse_model.mesh
    for name, tri in mesh.surfaces.items():
        assert tri.shape[0] > 0, name
    R = rotation_z(2 * math.pi / 3)
    dist, image = cKDTree(mesh.nodes).query(mesh.nodes @ R.T)
    assert dist.max() < 1e-12
    assert np.unique(image).size == image.size  # a permutation of the nodes
    # every tetrahedron goes to a tetrahedron of the same part
    key = {tuple(t): p for t, p in zip(np.sort(mesh.tets, axis=1), mesh.tet_part, strict=True)}
    rotated = np.sort(image[mesh.tets], axis=1)
    assert all(key.get(tuple(t)) == p for t, p in zip(rotated, mesh.tet_part, strict=True))
    # and every named face to itself
    for name, tri in mesh.surfaces.items():
        faces = {tuple(t) for t in np.sort(tri, axis=1)}
        assert {tuple(t) for t in np.sort(image[tri], axis=1)} == faces, name


def test_default_telescope_clamped_and_free_modes(coarse_model):
    cm = coarse_model.clamped_modes(6)
    assert 150.0 <= cm.frequencies_hz[0] <= 450.0
    assert cm.dominant_parts[0] == "support_frame"
    # the first mode is a lateral pair, degenerate by the exact 3-fold symmetry
    f = cm.frequencies_hz
    assert f[1] == pytest.approx(f[0], rel=1e-9)
    assert np.allclose(cm.energy_fraction.sum(axis=1), 1.0)
    fm = coarse_model.free_modes(8)
    assert np.all(fm.frequencies_hz[:6] < 1.0)
    assert fm.frequencies_hz[6] > 100.0


def test_vtu_export(coarse_model, tmp_path):
    import meshio

    from hexiso.io.vtu import write_vtu

    cm = coarse_model.clamped_modes(3)
    out = write_vtu(coarse_model, tmp_path / "modes.vtu", cm)
    m = meshio.read(out)
    assert m.points.shape[0] == coarse_model.mesh.nodes.shape[0]
    assert len(m.point_data) == 3
    assert list(tmp_path.iterdir()) == [out]


def _args(**kw):
    base = {"file": None, "mesh_size": 60.0, "modes": 4, "json": True, "vtu": None}
    base.update(kw)
    return argparse.Namespace(**base)


def test_command_json(capsys, tmp_path):
    from hexiso.cli import telescope as cmd

    parser = argparse.ArgumentParser()
    sub = parser.add_subparsers()
    cmd.register(sub)
    args = parser.parse_args(["telescope", "--mesh-size", "60", "--modes", "4", "--json"])
    assert args.handler is cmd.run
    code = cmd.run(args)
    out = json.loads(capsys.readouterr().out)
    for key in (
        "dofs",
        "mass",
        "center_of_mass",
        "inertia",
        "interface_height",
        "com_height_above_interface",
        "clamped_modes_hz",
        "free_modes_hz",
        "mode_parts",
        "seconds",
    ):
        assert key in out
    assert code == 0, out["checks"]
    assert len(out["clamped_modes_hz"]) == 4 and len(out["free_modes_hz"]) == 10
    assert np.asarray(out["inertia"]).shape == (3, 3)
    # The interface plane is the origin plane of {P}: z = 0 on the mesh; the CoM height
    # above it is a key of its own.
    assert abs(out["interface_height"]) < 1e-12
    assert math.isclose(out["com_height_above_interface"], out["center_of_mass"][2])


def test_command_bad_input(tmp_path):
    from hexiso.cli import telescope as cmd

    with pytest.raises(HexisoError, match="--mesh-size"):
        cmd.run(_args(mesh_size=-1.0))
    with pytest.raises(HexisoError, match="mesh_size_mm"):
        cmd.run(_args(mesh_size=1.0))
    f = tmp_path / "bad.toml"
    f.write_text("[telescope]\nm2_thickness_mm = -3\n")
    with pytest.raises(GeometryError, match="m2_thickness_mm"):
        cmd.run(_args(file=str(f)))
    vtu = tmp_path / "out.vtu"
    with pytest.raises(HexisoError):
        cmd.run(_args(file=str(f), vtu=str(vtu)))
    assert not vtu.exists()


def _cluster_ends(f, rel=1e-6):
    """End indices of the groups of (nearly) equal frequencies of an ascending f."""
    ends = [j for j in range(1, f.size) if f[j] - f[j - 1] > rel * f[j]]
    return [*ends, f.size]


def test_deflated_free_modes_equal_the_shift_invert_solve(coarse_model):
    """The free-free modes through the clamped factorisation (``"deflated"``) are those of
    shift-invert on the rigid-interface model: elastic frequencies to 1e-9, each shape (or
    the plane of a degenerate pair) the same M-subspace, the rigid-body subspace the same.

    The reference for the frequencies is shift-invert at sigma = -(2 pi 200 Hz)^2; the
    default shift-invert (sigma = -(2 pi 10 Hz)^2) errs by up to 1.4e-9 at this mesh (it
    splits the pairs that the three-fold symmetry makes degenerate by about that much;
    the deflated solve and the one at -(2 pi 200 Hz)^2 agree to 3e-11 and keep them equal).
    """
    Kr, Mr, _ = coarse_model.rigid_interface_matrices()
    f_ref, _, _ = eigenmodes(Kr, Mr, n_modes=18, sigma=-((2 * math.pi * 200.0) ** 2))
    general = coarse_model.free_modes(18, method="shift-invert")
    fm = coarse_model.free_modes(18, clamped_factor=coarse_model.clamped_factor())
    f0, f1 = general.frequencies_hz, fm.frequencies_hz
    assert f1.shape == (18,) and fm.shapes.shape == general.shapes.shape
    assert np.all(f1[:6] < 0.05) and np.all(f0[:6] < 0.05)
    np.testing.assert_allclose(f1[6:], f_ref[6:], rtol=1e-9, atol=0.0)
    np.testing.assert_allclose(f1[6:], f0[6:], rtol=3e-9, atol=0.0)
    M = coarse_model.M
    A, B = general.shapes, fm.shapes
    assert np.allclose(B.T @ (M @ B), np.eye(18), atol=1e-10)
    start = 0
    for end in [6] + [6 + e for e in _cluster_ends(f0[6:])]:
        a, b = A[:, start:end], B[:, start:end]
        off = b - a @ (a.T @ (M @ b))  # the part of b outside span(a)
        # 1e-7: the shift-invert solve's own shape error (about 2e-8, measured)
        assert np.sqrt(np.einsum("ij,ij->j", off, M @ off)).max() < 1e-7, (start, end)
        start = end
    assert fm.dominant_parts[6:] == general.dominant_parts[6:]


def test_free_modes_from_craig_bampton_start(coarse_model):
    """Started from the Craig-Bampton approximations (the study's path), the same modes as
    from a random block, to round-off."""
    from hexiso.structure.superelement import fixed_interface_modes

    fixed = fixed_interface_modes(coarse_model, 3000.0)
    fm = coarse_model.free_modes(18, clamped_factor=fixed[2])
    cb = coarse_model.free_modes(18, fixed=fixed)
    np.testing.assert_allclose(cb.frequencies_hz[6:], fm.frequencies_hz[6:], rtol=1e-11)
    M = coarse_model.M
    C = fm.shapes[:, 6:].T @ (M @ cb.shapes[:, 6:])
    assert np.linalg.svd(C, compute_uv=False).min() > 1 - 1e-10


def test_deflated_free_modes_counts(coarse_model):
    """Fewer than seven modes are rigid-body ones only; ``f_max`` keeps the six."""
    rigid = coarse_model.free_modes(4)
    assert rigid.frequencies_hz.shape == (4,) and np.all(rigid.frequencies_hz < 0.05)
    upto = coarse_model.free_modes(f_max=700.0)
    general = coarse_model.free_modes(f_max=700.0, method="shift-invert")
    assert upto.frequencies_hz.size == general.frequencies_hz.size > 6
    np.testing.assert_allclose(upto.frequencies_hz[6:], general.frequencies_hz[6:], rtol=3e-9)
    with pytest.raises(InputError):
        coarse_model.free_modes(8, method="lanczos")
