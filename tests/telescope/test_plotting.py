"""Pictures of the telescope mesh and its mode shapes: the triangles and labels they draw."""

from __future__ import annotations

import numpy as np
import pytest

from hexiso.telescope.plotting import (
    DEFORMATION_FRACTION,
    boundary_faces,
    deformed_shape,
    mode_displacements,
    plot_mesh_views,
    plot_mode_shapes,
)


@pytest.fixture(scope="module")
def clamped(telescope_clamped_modes):
    return telescope_clamped_modes


def test_boundary_faces_of_one_and_two_tetrahedra():
    # One tetrahedron: its 4 faces. Two sharing face (1, 2, 3): 4 + 4 - 2 = 6 faces,
    # the shared one left out.
    one, part = boundary_faces(np.array([[0, 1, 2, 3]]), np.array([0]))
    assert one.shape == (4, 3) and part.tolist() == [0] * 4
    two, part = boundary_faces(np.array([[0, 1, 2, 3], [1, 2, 3, 4]]), np.array([0, 1]))
    assert two.shape == (6, 3)
    assert not any(sorted(f) == [1, 2, 3] for f in two.tolist())
    assert sorted(part.tolist()) == [0, 0, 0, 1, 1, 1]


def _triangles(ax) -> int:
    """Triangles drawn: one face colour each (the paths are projected only at draw)."""
    return sum(len(c.get_facecolor()) for c in ax.collections)


def test_mesh_views_draw_the_boundary_and_the_cut_half(coarse_model):
    faces, part = boundary_faces(coarse_model.mesh.tets, coarse_model.mesh.tet_part)
    fig = plot_mesh_views(coarse_model)
    whole, cut = (ax for ax in fig.axes if ax.name == "3d")
    assert _triangles(whole) == faces.shape[0]
    far = coarse_model.mesh.nodes[faces][:, :, 1].mean(axis=1) >= 0.0
    assert _triangles(cut) == int(far.sum()) < faces.shape[0]
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend == [coarse_model.mesh.part_names[i] for i in sorted(set(part.tolist()))]


def test_mode_shapes_titles_and_scale(coarse_model, clamped):
    fig = plot_mode_shapes(coarse_model, clamped, indices=(0, 1, 2, 3, 99))
    axes = [ax for ax in fig.axes if ax.name == "3d"]
    assert len(axes) == 4  # mode 100 was not computed: skipped
    for j, ax in enumerate(axes):
        f, part = clamped.frequencies_hz[j], clamped.dominant_parts[j]
        assert ax.get_title() == f"mode {j + 1}: {f:.1f} Hz, {part}"
        assert len(ax.collections) == 2  # undeformed ghost, deformed surface
    faces, _ = boundary_faces(coarse_model.mesh.tets, coarse_model.mesh.tet_part)
    assert [_triangles(ax) for ax in axes] == [2 * faces.shape[0]] * 4


def test_deformed_shape_scale(coarse_model, clamped):
    # The mesh plus the scaled shape: the largest displacement is DEFORMATION_FRACTION
    # of the model's largest dimension, the magnitude normalised to 1 at it.
    p = coarse_model.mesh.nodes
    size = float(np.max(p.max(axis=0) - p.min(axis=0)))
    q, mag = deformed_shape(coarse_model, 7.0 * clamped.shapes[:, 0])
    d = np.linalg.norm(q - p, axis=1)
    assert float(d.max()) == pytest.approx(DEFORMATION_FRACTION * size, rel=1e-12)
    assert float(mag.max()) == pytest.approx(1.0) and np.allclose(d / d.max(), mag)
    # Along the shape: q - p is parallel to the vertex displacements of the mode.
    u = mode_displacements(coarse_model, clamped.shapes[:, 0])
    assert np.allclose(np.cross(q - p, u), 0.0, atol=1e-12 * size)
