"""Free-free modes of the telescope (interface rigid): shift-invert against the deflated solve.

For each mesh size: the DOF count, then the first ``--modes`` free-free modes (six
rigid-body ones included) by

(a) ``shift-invert``: block Lanczos on K_r - sigma M_r of the rigid-interface model,
    sigma = -(2 pi 10 Hz)^2, its own factorisation (the method before the deflated one);
(b) ``deflated``: :meth:`~hexiso.telescope.TelescopeModel.free_modes`'s default, the
    inertia-relief operator on the clamped factorisation (factorised here);
(c) ``deflated, study``: the same from the study's fixed-interface solution (its
    factorisation and its Craig-Bampton start block; the fixed-interface solve is the
    study's Craig-Bampton reduction and is timed once, apart),

each the best of ``--repeat`` runs in this process, the three alternating. Printed: the
seconds, the ratio to (a), and the largest relative difference of the elastic
frequencies to (a) and, with ``--reference``, to shift-invert at sigma = -(2 pi 200 Hz)^2
(a shift close to the elastic modes, the most accurate of the three). The machine's speed
now (benchmarks/study.py) comes first.

    python benchmarks/free_modes.py [--sizes 0 150] [--modes 18] [--repeat 3] [--reference]

A size of 0 is the design's element size (the default study's mesh).
"""

from __future__ import annotations

import argparse
import math
import os
import time
from typing import Any

import numpy as np

from hexiso.core.eigen import auto_backend, eigenmodes, factorize
from hexiso.structure.superelement import fixed_interface_modes
from hexiso.telescope import build_telescope


def _runs(model: Any, n: int, fixed: Any) -> dict[str, Any]:
    """One run of each method: label -> (seconds, frequencies)."""
    out: dict[str, Any] = {}
    calls = {
        "shift-invert": lambda: model.free_modes(n, method="shift-invert"),
        "deflated": lambda: model.free_modes(n),
        "deflated, study": lambda: model.free_modes(n, fixed=fixed),
    }
    for label, call in calls.items():
        t0 = time.perf_counter()
        modes = call()
        out[label] = (time.perf_counter() - t0, modes.frequencies_hz)
    return out


def _factorisations(model: Any) -> str:
    """Seconds of the rigid-interface matrices and of the two factorisations, once."""
    t0 = time.perf_counter()
    Kr, Mr, _ = model.rigid_interface_matrices()
    t1 = time.perf_counter()
    factorize(Kr + (2 * math.pi * 10.0) ** 2 * Mr)
    t2 = time.perf_counter()
    factorize(model.clamped_matrices()[0])
    t3 = time.perf_counter()
    return (
        f"P^T K P, P^T M P {t1 - t0:.2f} s, factorising K_r - sigma M_r {t2 - t1:.2f} s, "
        f"K_ii {t3 - t2:.2f} s"
    )


def bench(size_mm: float, n: int, repeat: int, reference: bool) -> None:
    """Print the comparison at one element size (0: the design's)."""
    model = build_telescope(mesh_size=None if size_mm == 0 else size_mm * 1e-3)
    t0 = time.perf_counter()
    fixed = fixed_interface_modes(model, 3000.0)
    t_fixed = time.perf_counter() - t0
    label = "design's" if size_mm == 0 else f"{size_mm:g} mm"
    print(
        f"\nmesh {label}: {model.ndof} DOF; fixed-interface solve to 3 kHz "
        f"({fixed[0].size} modes) {t_fixed:.2f} s; {_factorisations(model)}"
    )
    best: dict[str, tuple[float, Any]] = {}
    for _ in range(repeat):
        for key, (sec, f) in _runs(model, n, fixed).items():
            if key not in best or sec < best[key][0]:
                best[key] = (sec, f)
    f_ref = None
    if reference:
        Kr, Mr, _ = model.rigid_interface_matrices()
        f_ref, _, _ = eigenmodes(Kr, Mr, n_modes=n, sigma=-((2 * math.pi * 200.0) ** 2))
    base_t, base_f = best["shift-invert"]
    print(f"{'method':18s} {'best, s':>8s} {'ratio':>6s} {'vs (a)':>9s} {'vs ref':>9s}")
    for key, (sec, f) in best.items():
        d_a = float(np.max(np.abs(f[6:] / base_f[6:] - 1.0)))
        d_r = "" if f_ref is None else f"{float(np.max(np.abs(f[6:] / f_ref[6:] - 1.0))):9.1e}"
        print(f"{key:18s} {sec:8.2f} {sec / base_t:6.2f} {d_a:9.1e} {d_r}")


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; returns 0."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", type=float, nargs="+", default=[0.0, 150.0])
    p.add_argument("--modes", type=int, default=18)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--reference", action="store_true")
    a = p.parse_args(argv)
    from study import machine_reference  # benchmarks/study.py, next to this file

    ref = machine_reference()
    print(
        f"machine now: dense Cholesky {ref['cholesky_gflops']:.1f} GF/s, Python loop "
        f"{ref['python_mops']:.1f} Mops/s; load {os.getloadavg()[0]:.2f}; "
        f"factorisation backend {auto_backend()}"
    )
    for size in a.sizes:
        bench(size, a.modes, a.repeat, a.reference)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
