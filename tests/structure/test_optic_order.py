"""The optics' order read from the output rows against a prescription's vertices."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from hexiso.core.frames import point_transport
from hexiso.structure.model_checks import check_reduced_model
from hexiso.structure.optic_order import identify_order, lever_arm, prescription_vertices
from superelement_models import BENCH_PRESCRIPTION, bench_model, bench_reduced_model

#: The bench's vertices (tests/superelement_models.py): M1, M2, detector, m.
VERTICES = np.array([[0.0, 0.0, 0.20], [0.0, 0.0, 0.45], [0.0, 0.0, 0.01]])


def test_lever_arm_of_a_point_transport():
    r = np.array([0.1, -0.2, 0.3])
    np.testing.assert_allclose(lever_arm(point_transport(r)[:3, 3:]), r, atol=1e-15)


def test_prescription_vertices_are_the_bench_positions():
    # f1 = 360 mm, d = 250 mm, m = 4: the focus 4 x 110 mm below M2, 190 mm below M1
    # (tests/superelement_models.py, bench_model)
    np.testing.assert_allclose(
        prescription_vertices(BENCH_PRESCRIPTION), VERTICES - VERTICES[0], atol=1e-15
    )


@pytest.mark.parametrize("perm", list(itertools.permutations(range(3))))
def test_every_order_of_the_rows_is_identified(perm):
    # rows in the order perm (row block i is optic perm[i]); shifted along z and sideways
    # together, as an interface point elsewhere would
    arms = VERTICES[list(perm)] + [0.03, -0.01, 0.5]
    found = identify_order(arms, BENCH_PRESCRIPTION)
    assert found.best_error < 1e-12
    assert found.reordered is (perm != (0, 1, 2))
    names = ("M1", "M2", "detector")
    assert found.indicated(names) == tuple(names[p] for p in perm)


def test_rows_that_fit_no_order_are_left_to_the_other_checks():
    arms = VERTICES * [1.0, 1.0, 2.0]  # lengths doubled: no order fits
    found = identify_order(arms, BENCH_PRESCRIPTION)
    assert not found.reordered and found.best_error > 0.05


def test_a_model_with_swapped_rows_fails_naming_the_order():
    O = bench_model().O
    swapped = np.vstack([O[6:12], O[0:6], O[12:18]])  # M2's rows first
    report = check_reduced_model(bench_reduced_model(outputs=swapped, reference_points=None))
    los = report["line_of_sight_rigid_body"]
    assert los.status == "fail"
    assert los.details["rows_indicate"] == ["M2", "M1", "detector"]
    assert "lever arms fit the prescription's vertices in the order" in los.summary
    assert check_reduced_model(bench_reduced_model())["line_of_sight_rigid_body"].status == "pass"
