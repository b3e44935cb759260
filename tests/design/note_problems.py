"""The note's reference payload and its Table 1 LDI design, shared by the design tests."""

from __future__ import annotations

from hexiso.core.payload import RigidPayload

# The note's reference payload (docs/theory.md, section 6).
M, IXX, IZZ, H0 = 14.233, 0.19728, 0.20323, 0.03592
PAYLOAD = RigidPayload(M, [0.0, 0.0, H0], [IXX, IXX, IZZ])
FIXED = {
    "payload_radius": 0.178,
    "base_radius": 0.2,
    "payload_pair_angle_deg": 0.0,
    "base_pair_angle_deg": 120.0,
    "height": 0.0951,
    "stiffness": 546.4,
    "payload_offset": 0.0,
}  # note Table 1, local dynamic isotropy column
