"""Frequency grids and the intervals of a mask on them (hexiso.response.grid)."""

from __future__ import annotations

import numpy as np

from hexiso.response import intervals


def test_intervals_of_a_mask():
    f = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    # hand-read runs of the mask: points 2-3, point 5 alone
    assert intervals(f, [False, True, True, False, True, False]) == [[2.0, 3.0], [5.0, 5.0]]
    # a run touching either end is closed at the grid's end
    assert intervals(f, [True, False, False, False, True, True]) == [[1.0, 1.0], [5.0, 6.0]]
    assert intervals(f, np.ones(6, bool)) == [[1.0, 6.0]]
    assert intervals(f, np.zeros(6, bool)) == []
