"""Modal quantities of hexiso.isolator.analysis."""

from __future__ import annotations

import numpy as np

from hexiso.isolator.analysis import coupling_ratios


def test_coupling_ratios_hand_computed():
    # Columns are modes (m over rad); the ratio is max|translation| / max|rotation|:
    # mode 1: max(|0.3|, |-0.4|, 0) / max(|0.1|, |-0.2|, 0) = 0.4 / 0.2 = 2 m/rad;
    # mode 2: a pure rotation, 0; mode 3: a pure translation (no rotation), 0;
    # mode 4: 0.05 / 0.5 = 0.1 m/rad; modes 5, 6: zero columns, 0.
    S = np.zeros((6, 6))
    S[:, 0] = [0.3, -0.4, 0.0, 0.1, -0.2, 0.0]
    S[:, 1] = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    S[:, 2] = [0.0, 0.0, 2.0, 0.0, 0.0, 0.0]
    S[:, 3] = [0.0, 0.05, 0.0, 0.5, 0.0, 0.0]
    np.testing.assert_allclose(coupling_ratios(S), [2.0, 0.0, 0.0, 0.1, 0.0, 0.0], rtol=1e-15)
    # a rotation below 1e-9 rad counts as none
    S[:, 4] = [1.0, 0.0, 0.0, 1e-12, 0.0, 0.0]
    assert coupling_ratios(S)[4] == 0.0
