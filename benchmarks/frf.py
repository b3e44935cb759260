"""Benchmark: the full 6x6 transmissibility at 2,000 frequencies.

Prints the vectorised time (batched numpy.linalg.solve over a (2000, 6, 6) stack) and
the ratio against a per-frequency numpy.linalg.solve loop measured in the same run, for
the spring-damper and the D-strut versions of the note's cubic design (Table 4 with the
reference payload). The target is under 20 ms for the vectorised evaluation.

Run: .venv/bin/python benchmarks/frf.py
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from hexiso.core.struts import DStrut, SpringDamper
from hexiso.io.config import load_design
from hexiso.response import frequency_grid, model_from_design, transmissibility

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def best_of(fn, repeat: int = 7) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def loop_reference(model, f):
    """The same transmissibility with one numpy.linalg.solve per frequency."""
    out = np.empty((len(f), 6, 6), complex)
    J, JB, M, R = model.strut_jacobian, model.base_jacobian, model.mass, model.output_matrix
    for k, fk in enumerate(f):
        w = 2 * np.pi * fk
        z = model.struts.impedance(1j * w)[0]
        JtZ = J.T * z
        D = JtZ @ J - w**2 * M
        out[k] = R @ np.linalg.solve(D, JtZ @ JB)
    return out


def main() -> None:
    design = load_design(EXAMPLES / "cubic_hexapod.toml")
    f = frequency_grid(0.1, 1000.0, 2000)
    for name, struts in (
        ("spring-damper", SpringDamper(710.0, 20.0)),
        ("d-strut", DStrut.fixed_point(710.0, 2.0, 1.59)),
    ):
        model = model_from_design(design, struts=struts)
        fast = best_of(lambda m=model: transmissibility(m, f))
        slow = best_of(lambda m=model: loop_reference(m, f), repeat=3)
        diff = np.max(np.abs(transmissibility(model, f).values - loop_reference(model, f)))
        print(
            f"{name:14s} 2000 x 6x6: vectorised {fast * 1e3:7.2f} ms, per-frequency loop "
            f"{slow * 1e3:7.1f} ms, ratio {slow / fast:5.1f}x, max difference {diff:.1e}"
        )
    model = model_from_design(design, struts=DStrut.fixed_point(710.0, 2.0, 1.59))
    resp = transmissibility(model, f)
    t = best_of(lambda: resp.summary(), repeat=3)
    print(f"summary (refined peaks, bisected isolation frequencies): {t * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
