"""A custom design problem from Python: minimise kappa of the rotational modes only, with
the CoM at the compliance centre and the modes in a 1.5-4 Hz band.

    python examples/custom_problem.py
"""

from __future__ import annotations

from hexiso.design import Band, Bound, DesignProblem, optimize
from hexiso.isolator.note import reference_payload

problem = DesignProblem(
    name="rotational-isotropy-band",
    payload=reference_payload(),  # the note's payload: 14.233 kg
    bounds=(
        Bound("base_radius", 0.20, 0.50),  # m
        Bound("payload_pair_angle_deg", 0.0, 60.0),
        Bound("base_pair_angle_deg", 0.0, 180.0),
        Bound("height", 0.08, 0.40),  # m
        Bound("stiffness", 300.0, 5000.0),  # N/m
    ),
    fixed={"payload_radius": 0.178, "payload_offset": 0.0},
    decouple=True,  # h = h* (note Eq. 3, corrected)
    objective=("rx", "ry", "rz"),  # kappa over the rotational modes only
    band=Band(1.5, 4.0),  # Hz, lowest mode at 1.5 Hz
    samples=2048,
    certificate_samples=16384,
)
result = optimize(problem)
print(result.design_section())
print("kappa (rotational modes):", round(result.kappa, 6))
print("frequencies (Hz):", [round(float(f), 4) for f in result.frequencies_hz])
print("certificate gap:", result.certificate_gap)
design = result.to_design_file()  # hexapod, payload, undamped struts: a design file's content
print("strut stiffness (N/m):", round(float(design.stiffness[0]), 3))
