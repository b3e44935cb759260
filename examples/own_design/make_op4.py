"""Write ``telescope.op4``: a small reduced telescope as a Nastran run would give it.

A rigid optical bench (the interface body, at O_P) carries the primary and the secondary
mirror on springs and the detector fixed to it: 18 coordinates, the bench's six and each
mirror's six. The matrices are written in mm-t-s (N/mm, t, t mm^2), as the OP4 file of
an MSC Nastran superelement run holds them: ``KAA``, ``MAA`` and the output rows ``OTM``
(each optic's x y z rx ry rz). ``telescope_layout.toml`` tells ``hexiso superelement
convert`` how to read it (docs/superelement.md). Needs pyyeti (``pip install
"hexiso[nastran]"``).

Run from anywhere: ``python make_op4.py [FOLDER]`` writes ``FOLDER/telescope.op4`` (the
folder of this script by default).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from hexiso.core.frames import point_transport, rigid_mass_matrix

#: The optics' vertices in {P}, m (a Cassegrain of f1 = 360 mm, d = 250 mm, m = 4).
VERTICES = {"M1": (0.0, 0.0, 0.20), "M2": (0.0, 0.0, 0.45), "detector": (0.0, 0.0, 0.01)}
#: Each mirror: mass kg, CoM from its vertex m, inertia about its CoM kg m^2, the six
#: springs to the bench (N/m, N m/rad).
MIRRORS = {
    "M1": (2.5, [0, 0, -0.02], np.diag([0.02, 0.02, 0.035]), [2e6, 2e6, 5e6, 4e3, 4e3, 8e3]),
    "M2": (0.4, [0, 0, 0.01], np.diag([1e-3, 1e-3, 1.5e-3]), [5e5, 5e5, 1e6, 300, 300, 500]),
}
#: The bench: 8 kg, its CoM 120 mm above O_P on the axis, inertia about it (kg m^2).
BENCH = (8.0, [0.0, 0.0, 0.12], [[0.30, 0.0, 0.0], [0.0, 0.30, 0.0], [0.0, 0.0, 0.35]])


def model_si() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """K (N/m ...), M (kg ...) and the output rows on [q_b, w_M1, w_M2], SI."""
    n = 18
    K, M = np.zeros((n, n)), np.zeros((n, n))
    M[:6, :6] = rigid_mass_matrix(*BENCH)
    for i, (name, (m, c, inertia, k)) in enumerate(MIRRORS.items()):
        s = slice(6 + 6 * i, 12 + 6 * i)
        M[s, s] = rigid_mass_matrix(m, c, inertia)
        # the springs act on the mirror's motion less the bench's at its vertex
        B = np.zeros((6, n))
        B[:, :6] = -point_transport(VERTICES[name])
        B[:, s] = np.eye(6)
        K += B.T @ (np.asarray(k, float)[:, None] * B)
    O = np.zeros((18, n))
    O[0:6, 6:12] = np.eye(6)
    O[6:12, 12:18] = np.eye(6)
    O[12:18, :6] = point_transport(VERTICES["detector"])
    return K, M, O


def to_mm_t_s(K: np.ndarray, M: np.ndarray, O: np.ndarray) -> tuple[np.ndarray, ...]:
    """The SI matrices in mm-t-s: lengths in mm, energies in mJ (docs/superelement.md)."""
    d = np.r_[[1e3] * 3, [1.0] * 3, [1e3] * 3, [1.0] * 3, [1e3] * 3, [1.0] * 3]
    dy = np.tile([1e3] * 3 + [1.0] * 3, 3)
    return 1e3 * K / np.outer(d, d), 1e3 * M / np.outer(d, d), dy[:, None] * O / d[None, :]


def main(folder: Path) -> Path:
    """Write ``folder/telescope.op4`` and return its path."""
    from pyyeti.nastran import op4

    K, M, O = to_mm_t_s(*model_si())
    path = folder / "telescope.op4"
    op4.write(str(path), {"KAA": K, "MAA": M, "OTM": O})
    return path


if __name__ == "__main__":
    where = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent
    print(f"wrote {main(where)}")
