"""Bring your own payload: a 40 kg instrument on the cubic hexapod, then an isolator
decoupled for it.

    python examples/custom_payload.py
"""

from __future__ import annotations

import numpy as np

from hexiso import Hexapod, IsolationSystem, RigidPayload
from hexiso.core import closed_form as cf

# A 40 kg instrument, CoM 0.12 m above the payload joint plane, slightly asymmetric.
payload = RigidPayload(
    mass=40.0,  # kg
    center_of_mass=[0.0, 0.0, 0.12],  # m, in {P}
    inertia=[[1.10, 0.02, 0.0], [0.02, 1.25, 0.0], [0.0, 0.0, 0.90]],  # kg m^2 about the CoM
)

cubic = Hexapod.cubic(0.25)  # R_P = R_B = 0.25 m
system = IsolationSystem(cubic, payload, stiffness=2000.0)  # N/m per strut
modes = system.modes()
print("cubic hexapod, 2000 N/m struts:")
for f, dof, c in zip(modes.frequencies_hz, modes.dominant_dof, modes.coupling, strict=True):
    print(f"  {f:7.3f} Hz  {dof:>2}  coupling {c:.2f}")
print(f"  kappa = {modes.kappa:.3f}")

# Decouple: put the compliance centre h* (note Eq. 3, corrected) at the CoM height by
# choosing the height H = -h D^2 / (R_P e) for a chosen angle pair.
rp, rb, phi, theta = 0.25, 0.45, 0.0, 60.0  # h* > 0 needs R_B cos(beta) > R_P
g = cf.geometry_terms(rp, rb, np.radians(phi), np.radians(theta), 0.0)
h = payload.com_height
H = float(-h * g.D2 / (rp * g.e))
decoupled = IsolationSystem(Hexapod.symmetric(rp, rb, phi, theta, H), payload, 2000.0)
hstar = decoupled.compliance_center_height
print(f"decoupled design: H = {H:.4f} m, h* = {hstar:.4f} m (h = {h:.4f} m)")
m2 = decoupled.modes()
print("  modes (Hz):", np.round(m2.frequencies_hz, 3), "coupling:", np.round(m2.coupling, 3))
