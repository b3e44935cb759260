"""Mesh, assembly and eigen-solution times of the telescope at two mesh sizes.

Prints, for each mesh: the DOF count, mesh and assembly seconds, and the clamped-interface
modes solved (a) with the baseline ``scipy.sparse.linalg.eigsh(K, k, M, sigma=0)`` (its
default SuperLU factorisation) and (b) with hexiso's solver on the same matrices (block
Lanczos; CHOLMOD through the optional ``cholespy`` when installed, else SuperLU in
symmetric mode), for the same number of modes (all modes below 3 kHz), with the speed
ratio, the largest frequency difference and the peak memory so far.

    python benchmarks/fe_modes.py [--sizes 60 20] [--fmax 3000]
"""

from __future__ import annotations

import argparse
import resource
import sys
import time

import numpy as np
import scipy.sparse.linalg as sla

from hexiso.core.eigen import cholmod_available, eigenmodes
from hexiso.telescope import build_telescope


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=float, nargs="+", default=[60.0, 20.0], help="mesh sizes in mm")
    ap.add_argument("--fmax", type=float, default=3000.0, help="modes up to this, Hz")
    args = ap.parse_args(argv)
    print(f"hexiso factorisation: {'cholmod' if cholmod_available() else 'superlu-sym'}")
    print(
        f"{'size mm':>8s}{'DOF':>9s}{'mesh s':>8s}{'asm s':>7s}{'modes':>7s}"
        f"{'baseline s':>12s}{'hexiso s':>10s}{'ratio':>7s}{'max df/f':>10s}{'peak GB':>9s}"
    )
    for h in args.sizes:
        model = build_telescope(mesh_size=h * 1e-3)
        Kc, Mc, _ = model.clamped_matrices()
        t0 = time.perf_counter()
        f_new, _, _ = eigenmodes(Kc, Mc, f_max=args.fmax, sigma=0.0)
        t_new = time.perf_counter() - t0
        k = f_new.size
        t0 = time.perf_counter()
        w, _ = sla.eigsh(Kc, k=k, M=Mc, sigma=0.0)
        t_base = time.perf_counter() - t0
        f_base = np.sort(np.sqrt(np.abs(w))) / (2 * np.pi)
        err = float(np.max(np.abs(f_base - f_new) / f_base))
        print(
            f"{h:8.1f}{model.ndof:9d}{model.seconds['mesh']:8.1f}"
            f"{model.seconds['assembly']:7.1f}{k:7d}{t_base:12.1f}{t_new:10.1f}"
            f"{t_base / t_new:7.2f}{err:10.1e}"
            f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6:9.2f}",
            flush=True,
        )
        del model, Kc, Mc
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6
    print(f"peak memory {peak:.2f} GB", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
