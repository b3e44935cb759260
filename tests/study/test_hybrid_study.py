"""The hybrid design in the study: ``[control]`` alone in the file puts the adopted
passive isolator with the loop beside it (docs/control.md). The hybrid's isolator damping
is checked against Preumont's single-mode IFF characteristic equation, mode by mode, and
its budget against the passive design's."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hexiso.cli import main

CONTROL = """[control]
law = "iff"
gain = "optimal"
parallel_fraction = 0.1
"""


@pytest.fixture(scope="module")
def hybrid_study(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    folder = tmp_path_factory.mktemp("hybrid")
    (folder / "hybrid.toml").write_text(CONTROL)
    out = folder / "report"
    assert main(["study", str(folder / "hybrid.toml"), "--quick", "--out", str(out)]) == 0
    return out, json.loads((out / "results.json").read_text())


def test_the_hybrid_is_beside_the_adopted_design(hybrid_study) -> None:
    _, r = hybrid_study
    assert list(r["configurations"]) == ["none", "optimal", "hybrid", "cubic", "fsm"]
    hybrid, passive = r["configurations"]["hybrid"], r["configurations"]["optimal"]
    assert hybrid["label"] == "hybrid: the adopted design with active struts"
    iso, ref = hybrid["isolator"], passive["isolator"]
    assert iso["strut_model"] == "active"
    for key in ("payload_radius_m", "base_radius_m", "height_m"):
        assert iso[key] == ref[key]  # the same geometry
    k = iso["actuator_stiffness_n_per_m"] + iso["parallel_stiffness_n_per_m"]
    assert k == pytest.approx(ref["stiffness_n_per_m"], rel=1e-12)
    assert iso["parallel_stiffness_n_per_m"] / k == pytest.approx(0.1, rel=1e-12)


def test_the_hybrid_damping_is_preumonts_per_mode(hybrid_study) -> None:
    """Each isolator mode i of identical IFF struts on a rigid payload: s^3 + g s^2 +
    w_i^2 s + g alpha w_i^2 = 0 (Preumont, Vibration Control of Active Structures, 3rd
    ed., ch. 13), w_i the passive modes with k_a + k_p."""
    _, r = hybrid_study
    steps = r["steps"]["transmissibility"]["numbers"]
    h = steps["hybrid"]
    # the passive design's modes: the same geometry, payload and k_a + k_p
    w = 2 * np.pi * np.asarray(steps["natural_frequencies_hz"]["adopted"])[:6]
    g = h["gain"]

    def damping(gain: float) -> list[float]:
        out = []
        for wi in w:
            roots = np.roots([1.0, gain, wi**2, gain * 0.1 * wi**2])
            pair = roots[np.argmax(np.abs(roots.imag))]
            out.append(-pair.real / abs(pair))
        return out

    zeta = damping(g)
    # the gain maximises the smallest damping ratio: a little less or more damps less
    assert min(zeta) >= max(min(damping(0.95 * g)), min(damping(1.05 * g)))
    assert h["smallest_damping_ratio"]["hybrid"] == pytest.approx(min(zeta), rel=1e-6)
    np.testing.assert_allclose(np.sort(h["damping_ratios"]), np.sort(zeta), rtol=1e-6)
    assert h["smallest_damping_ratio"]["adopted"] == pytest.approx(0.05, rel=1e-9)
    # the peak falls and the high-frequency isolation does not pay for it
    assert h["peak_fall_db"] == pytest.approx(
        20 * np.log10(h["peak"]["adopted"] / h["peak"]["hybrid"]), rel=1e-12
    )
    assert h["peak_fall_db"] > 10.0
    assert h["high"]["hybrid"] < h["high"]["adopted"]


def test_the_budget_holds_both_and_the_actuators(hybrid_study) -> None:
    out, r = hybrid_study
    b = r["steps"]["budget"]["numbers"]["configurations"]
    assert b["hybrid"]["worst_los_arcsec"] < b["optimal"]["worst_los_arcsec"]
    assert r["verdict"]["rms_arcsec"]["hybrid"] == b["hybrid"]["worst_los_arcsec"]
    demand = b["hybrid"]["actuator_demand"]
    assert {q: d["unit"] for q, d in demand.items()} == {
        "actuator_stroke": "m", "actuator_force": "N", "sensor_force": "N",
    }  # fmt: skip
    assert "actuator_demand" not in b["optimal"]  # no actuator in a passive strut
    # the integrator lets the actuator follow the strut: u never exceeds the elongation
    stroke = b["hybrid"]["stroke_m"]
    assert demand["actuator_stroke"]["max_worst_tonal_m"] <= stroke["max_worst_tonal_m"]
    md = (out / "report.md").read_text()
    assert "The hybrid beside the passive design" in md
    for name in ("isolation-trade", "root-locus"):
        assert (out / "figures" / f"{name}.png").is_file()


@pytest.mark.parametrize(
    ("control", "field"),
    [
        ('law = "iff"\ngain = 10.0\nparallel_stiffness = 71.0\n', "control.parallel_stiffness"),
        ('law = "iff"\ngain = 10.0\nparallel_fraction = 1.5\n', "control.parallel_fraction"),
    ],
)
def test_a_loop_alone_needs_its_fraction(tmp_path, capsys, control, field) -> None:
    path = tmp_path / "bad.toml"
    path.write_text("[control]\n" + control)
    for command in ("study", "budget"):
        assert (
            main([command, str(path), "--quick"] if command == "study" else [command, str(path)])
            == 2
        )
        err = capsys.readouterr().err
        assert field in err and "Traceback" not in err


def test_the_budget_optimal_hybrid_beside_the_passive_one(hybrid_study) -> None:
    """With [control] the design to the requirement also designs the hybrid: the
    budget-optimal passive design's geometry, its struts' stiffness, damping and the
    loop's gain varied under the same constraints (the lowest mode and damping ratio of
    a hybrid are its closed-loop isolator poles')."""
    _, r = hybrid_study
    n = r["steps"]["requirement"]["numbers"]
    h = n["hybrid"]
    assert h["status"] == "optimal" and h["full_budget_check"]["relative_difference"] <= 1e-9
    best = h["best"]
    assert all(c["met"] for c in best["constraints"].values())
    assert set(best["constraints"]) == set(n["best"]["constraints"])
    for key in ("base_radius", "height", "payload_pair_angle_deg"):  # the passive's geometry
        assert best["values"][key] == n["best"]["values"][key]
    assert best["values"]["gain"] > 0
    # the study's own hybrid (the adopted design with the loop at its max-min gain),
    # evaluated by the same constraints: the loop pulls its lowest pole below the bound
    own = h["references"]["hybrid"]
    gain = r["steps"]["transmissibility"]["numbers"]["hybrid"]["gain"]
    assert own["values"]["gain"] == pytest.approx(gain, rel=1e-12)
    assert not own["constraints"]["min_isolator_hz"]["met"]
    v = r["steps"]["verdict"]["numbers"]["rms_arcsec"]
    assert v["budget_optimal_hybrid"] == pytest.approx(best["worst_los_arcsec"], rel=1e-12)
