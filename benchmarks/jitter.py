"""Benchmark: the line of sight as a modal sum against a direct solve of the full model.

Prints the time of all 6 load cases x 3 configurations x 2000 frequencies on the
reduced (Craig-Bampton) model, and a direct frequency-response solve of the full,
unreduced FE model on the isolator at a few frequencies, with the speed ratio per
frequency and the LOS difference.

    python benchmarks/jitter.py [--mesh-size MM] [--points N]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from hexiso.isolator.note import note_design, reference_payload
from hexiso.optics.direct import reduced_and_full
from hexiso.optics.jitter import JitterSettings, analysis_from_telescope
from hexiso.services.design import adopted_design
from hexiso.structure.superelement import Superelement
from hexiso.telescope import build_telescope


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mesh-size", type=float, default=60.0, help="mm (default 60)")
    ap.add_argument("--points", type=int, default=2000)
    args = ap.parse_args()

    t = time.perf_counter()
    model = build_telescope(mesh_size=args.mesh_size * 1e-3)
    se = Superelement.from_telescope(model)
    print(
        f"telescope: {model.ndof} DOF, {se.n_modes} modes below 3 kHz, built and reduced "
        f"in {time.perf_counter() - t:.1f} s"
    )
    isolators = {
        "optimal": adopted_design(reference_payload())[0].isolator(0.05),
        "cubic": note_design("cubic").isolator(0.05),
    }
    analysis = analysis_from_telescope(
        model.design, se, isolators, JitterSettings(points=args.points, fsm_bandwidth_hz=None)
    )
    f = np.geomspace(0.1, 1000.0, args.points)
    analysis.run(f)  # warm-up
    reps = 5
    t = time.perf_counter()
    for _ in range(reps):
        los = analysis.run(f)
    dt = (time.perf_counter() - t) / reps
    n_curves = len(los.image_motion_m) * len(los.configurations)
    print(
        f"reduced model: {len(los.image_motion_m)} load cases x {len(los.configurations)} "
        f"configurations x {f.size} frequencies in {dt * 1e3:.1f} ms "
        f"({n_curves * f.size / dt:.3g} curve points/s)"
    )

    # Direct solve of the full model, same damping (C = beta K) in both models.
    fd = np.array([2.0, 30.0, float(se.modal_frequencies_hz[0]), 450.0])
    red, full, sec = reduced_and_full(model, se, isolators["optimal"], fd)
    t_full, t_red = sec["full"], sec["reduced"]
    print(
        f"direct full-model solve: {t_full:.2f} s per frequency; reduced: "
        f"{t_red * 1e6:.0f} us per frequency; ratio {t_full / t_red:.3g}"
    )
    print("LOS |dx, dy| per unit base motion, full vs reduced (relative difference):")
    for j, case in ((0, "tx"), (3, "rx")):
        a = np.linalg.norm(full[:, :, j], axis=1)
        b = np.linalg.norm(red[:, :, j], axis=1)
        for fq, x, y in zip(fd, a, b, strict=True):
            print(f"  {case} {fq:8.2f} Hz: full {x:.6e}, reduced {y:.6e}, diff {y / x - 1:+.2e}")


if __name__ == "__main__":
    main()
