"""Models and file helpers for the superelement tests (imported by name: tests/ is on the path).

- :func:`bench_model`: a rigid optical bench (the interface body, at O_P) carrying two
  mirrors on springs and a detector fixed to it, in SI, written in the tests from the
  rigid-body mass matrix and the springs' energy (independent of hexiso's reduction).
- :func:`bench_reduced_model`: the bench as a :class:`ReducedModel` (a superelement file's
  content).
- :func:`to_mm_t_s`: the values a Nastran run in mm-t-s writes for SI matrices.
- :func:`write_layout`: a layout file.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hexiso.core.frames import point_transport, rigid_mass_matrix
from hexiso.optics.sensitivity import prescription_sensitivity
from hexiso.structure.prescription import CassegrainPrescription
from hexiso.structure.reduced import ReducedModel

#: 1 t mm^2 / s^2 = 1e3 kg x 1e-6 m^2 / s^2 = 1e-3 J: the energy unit of mm-t-s.
MM_T_S_ENERGY = 1e-3


@dataclass
class Bench:
    """A reduced model in SI on [q_b (bench at O_P), w_M1, w_M2] (18 coordinates).

    ``w_Mi`` is mirror i's absolute rigid-body motion about its vertex ``r_i``; the
    springs act on ``w_i - G(r_i) q_b`` (``G`` the transport of the bench twist to r_i),
    so ``K_qb != 0``: a general reduced model, not in Craig-Bampton form.
    """

    K: np.ndarray
    M: np.ndarray
    O: np.ndarray  # (18, 18): rows of M1, M2, detector (x y z rx ry rz each)
    vertices: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    optics: tuple[str, ...] = ("M1", "M2", "detector")


def bench_model() -> Bench:
    """The bench (module docstring): M1 at z = 0.20 m, M2 at 0.45 m, the detector at 0.01 m.

    The positions fit the prescription f1 = 360 mm, d = 250 mm, m = 4 (docs/theory.md,
    section 8): d = z_M2 - z_M1 and the focus q - d = 190 mm below M1.
    """
    vertices = {"M1": (0.0, 0.0, 0.20), "M2": (0.0, 0.0, 0.45), "detector": (0.0, 0.0, 0.01)}
    bench = rigid_mass_matrix(
        8.0, [0.01, -0.02, 0.12], [[0.30, 0.01, 0], [0.01, 0.28, 0], [0, 0, 0.35]]
    )
    mirrors = {
        # mass kg, CoM from the vertex m, inertia about the CoM kg m^2, springs (N/m, N m/rad)
        "M1": (2.5, [0, 0, -0.02], np.diag([0.02, 0.02, 0.035]), [2e6, 2e6, 5e6, 4e3, 4e3, 8e3]),
        "M2": (0.4, [0, 0, 0.01], np.diag([1e-3, 1e-3, 1.5e-3]), [5e5, 5e5, 1e6, 300, 300, 500]),
    }
    n = 18
    K, M = np.zeros((n, n)), np.zeros((n, n))
    M[:6, :6] = bench
    for i, (name, (m, c, I, k)) in enumerate(mirrors.items()):
        s = slice(6 + 6 * i, 12 + 6 * i)
        M[s, s] = rigid_mass_matrix(m, c, I)
        # spring energy 1/2 (w - G q_b)^T k (w - G q_b): B = [-G, E6] on (q_b, w)
        B = np.zeros((6, n))
        B[:, :6] = -point_transport(vertices[name])
        B[:, s] = np.eye(6)
        K += B.T @ (np.asarray(k, float)[:, None] * B)
    O = np.zeros((18, n))
    O[0:6, 6:12] = np.eye(6)
    O[6:12, 12:18] = np.eye(6)
    O[12:18, :6] = point_transport(vertices["detector"])
    return Bench(K, M, O, vertices)


#: The bench's prescription (f1 = 360 mm, d = 250 mm, m = 4), m.
BENCH_PRESCRIPTION = CassegrainPrescription.first_order(0.36, 0.25, 4.0)


def bench_reduced_model(**kwargs: object) -> ReducedModel:
    """The bench as a reduced model (``kwargs`` replace its attributes)."""
    b = bench_model()
    args: dict[str, object] = {
        "stiffness": b.K,
        "mass": b.M,
        "outputs": b.O,
        "optics": b.optics,
        "sensitivity": prescription_sensitivity(BENCH_PRESCRIPTION),
        "modal_damping": np.linspace(0.01, 0.02, 12),
        "prescription": BENCH_PRESCRIPTION,
        "reference_points": np.array([b.vertices[o] for o in b.optics]),
        "source_units": "mm-t-s",
        "source": "a bench",
    }
    args.update(kwargs)
    return ReducedModel(**args)  # type: ignore[arg-type]


def to_mm_t_s(K: np.ndarray, M: np.ndarray, O: np.ndarray) -> tuple[np.ndarray, ...]:
    """SI matrices as a mm-t-s file holds them.

    Coordinates per SI unit: 1e3 mm per m for the boundary translations, 1 for its
    rotations, ``1 / sqrt(1e-3)`` for the other coordinates (so a mass-normalised mode
    keeps unit modal mass); energies 1e3 mJ per J. Output rows: mm per m, rad per rad.
    """
    n = K.shape[0]
    d = np.r_[[1e3] * 3, [1.0] * 3, np.full(n - 6, 1 / np.sqrt(MM_T_S_ENERGY))]
    e = 1 / MM_T_S_ENERGY
    dy = np.tile([1e3] * 3 + [1.0] * 3, O.shape[0] // 6)
    return e * K / np.outer(d, d), e * M / np.outer(d, d), dy[:, None] * O / d[None, :]


LAYOUT = """[superelement]
op4 = "{op4}"
stiffness = "KAA"
mass = "MAA"
output = "OTM"
optics = {optics}
interface_point = [0.0, 0.0, 0.0]
units = "{units}"
modal_damping = {damping}
[superelement.sensitivity]
{sensitivity}
"""

#: The prescription of the built-in telescope and of the bench, mm.
PRESCRIPTION_MM = "primary_focal_length = 360.0\nseparation = 250.0\nmagnification = 4.0"


def write_layout(
    path: Path,
    *,
    op4: str = "model.op4",
    optics: tuple[str, ...] = ("M1", "M2", "detector"),
    units: str = "mm-t-s",
    damping: str = "0.005",
    sensitivity: str = PRESCRIPTION_MM,
    extra: str = "",
) -> Path:
    """Write a layout file (``extra``: lines added to ``[superelement]``)."""
    names = "[" + ", ".join(f'"{o}"' for o in optics) + "]"
    text = LAYOUT.format(
        op4=op4, optics=names, units=units, damping=damping, sensitivity=sensitivity
    )
    if extra:
        text = text.replace("[superelement.sensitivity]", extra + "\n[superelement.sensitivity]")
    path.write_text(text)
    return path
