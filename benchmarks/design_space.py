"""Evaluation rates of the design-space objective kappa (designs per second).

Prints, measured in the same run on the same random symmetric designs (the note's
reference payload):

- the closed-form kappa (hexiso.design.closed_form_kappa, vectorised over designs);
- the general-model kappa, batched (hexiso.design.numerical_kappa: Cholesky of M and
  numpy.linalg.eigvalsh on stacked 6x6 matrices), with a fixed payload and with a
  per-design centre of mass (payload_offset varying);
- the baseline: one scipy.linalg.eigh(K, M) per design in a Python loop;

and the ratio of each rate to the baseline. Figures, not pass/fail: run it with

    .venv/bin/python benchmarks/design_space.py [N]
"""

from __future__ import annotations

import sys
import time

import numpy as np
import scipy.linalg

from hexiso.core.closed_form import SymmetricDesign
from hexiso.core.geometry import symmetric_joints
from hexiso.core.payload import rigid_mass_matrix
from hexiso.design import closed_form_kappa, numerical_kappa

M, IXX, IZZ, H0 = 14.233, 0.19728, 0.20323, 0.03592  # docs/theory.md, section 6


def best_rate(fn, n, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return n / best


def main(n: int = 1_000_000) -> None:
    rng = np.random.default_rng(0)
    rp = np.full(n, 0.178)
    rb = rng.uniform(0.2, 0.5, n)
    phi = np.radians(rng.uniform(0.0, 60.0, n))
    theta = np.radians(120.0) - phi
    H = rng.uniform(0.095, 0.6, n)
    h = np.full(n, H0)
    inertia = np.diag([IXX, IXX, IZZ])

    n_loop = 2000
    p, b = symmetric_joints(rp[:n_loop], rb[:n_loop], phi[:n_loop], theta[:n_loop])
    Mref = rigid_mass_matrix(M, [0.0, 0.0, H0], inertia)

    def loop():
        out = np.empty(n_loop)
        for i in range(n_loop):
            s = p[i] - b[i]
            s[:, 2] += H[i]
            u = s / np.linalg.norm(s, axis=1, keepdims=True)
            J = np.hstack([u, np.cross(p[i], u)])
            w = scipy.linalg.eigh(J.T @ J, Mref, eigvals_only=True)
            out[i] = np.sqrt(w[-1] / w[0])
        return out

    base = best_rate(loop, n_loop, repeat=2)

    def on_payload(rp, rb, phi, theta, H, h):
        return SymmetricDesign(
            rp, rb, phi, theta, height=H, mass=M, Ixx=IXX, Iyy=IXX, Izz=IZZ, com_height=h
        )

    def closed():
        return closed_form_kappa(on_payload(rp, rb, phi, theta, H, h))

    cf_rate = best_rate(closed, n)

    n_num = min(n, 200_000)
    pn, bn = symmetric_joints(rp[:n_num], rb[:n_num], phi[:n_num], theta[:n_num])
    com = np.zeros((n_num, 3))
    com[:, 2] = H0 + rng.uniform(-0.05, 0.05, n_num)

    def numerical():
        return numerical_kappa(pn, bn, H[:n_num], M, np.array([0.0, 0.0, H0]), inertia)

    def numerical_offsets():
        return numerical_kappa(pn, bn, H[:n_num], M, com, inertia)

    def numerical_with_joints():
        q, c = symmetric_joints(rp[:n_num], rb[:n_num], phi[:n_num], theta[:n_num])
        return numerical_kappa(q, c, H[:n_num], M, np.array([0.0, 0.0, H0]), inertia)

    num_rate = best_rate(numerical, n_num)
    num_joint_rate = best_rate(numerical_with_joints, n_num)
    num_off_rate = best_rate(numerical_offsets, n_num)
    # agreement of the three on the loop's designs
    k_loop = loop()
    k_cf = closed_form_kappa(
        on_payload(rp[:n_loop], rb[:n_loop], phi[:n_loop], theta[:n_loop], H[:n_loop], H0)
    )
    k_num = numerical_kappa(p, b, H[:n_loop], M, np.array([0.0, 0.0, H0]), inertia)

    print(
        f"design-space kappa evaluation rates (N = {n} closed form, {n_num} batched, {n_loop} loop)"
    )
    rows = [
        ("per-design scipy.linalg.eigh loop (baseline)", base),
        ("closed form, vectorised", cf_rate),
        ("general model, batched (fixed payload)", num_rate),
        ("general model, batched, joints built too", num_joint_rate),
        ("general model, batched, per-design CoM", num_off_rate),
    ]
    for label, rate in rows:
        print(f"  {label:<44s} {rate:14,.0f} designs/s   x{rate / base:9.1f}")
    print(f"  max |kappa_cf / kappa_loop - 1|  = {np.max(np.abs(k_cf / k_loop - 1)):.2e}")
    print(f"  max |kappa_num / kappa_loop - 1| = {np.max(np.abs(k_num / k_loop - 1)):.2e}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1_000_000)
