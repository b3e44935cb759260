"""Each check of an imported reduced model (docs/superelement.md, "Checks"), made to fail."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from hexiso.core.frames import point_transport
from hexiso.errors import InputError
from hexiso.optics.sensitivity import prescription_sensitivity
from hexiso.structure.model_checks import RIGID_BODY_TOLERANCE, check_reduced_model
from hexiso.structure.prescription import CassegrainPrescription
from hexiso.structure.reduced import ReducedModel, import_reduced_model
from superelement_models import bench_model

# the bench's (tests/superelement_models.py)
PRESCRIPTION = CassegrainPrescription.first_order(0.36, 0.25, 4.0)
LABELS = {"stiffness": "KAA", "mass": "MAA", "outputs": "OTM", "sensitivity": "LIMG"}


def _model(K=None, M=None, O=None, **kwargs) -> ReducedModel:
    b = bench_model()
    args = {
        "stiffness": b.K if K is None else K,
        "mass": b.M if M is None else M,
        "outputs": b.O if O is None else O,
        "optics": b.optics,
        "sensitivity": prescription_sensitivity(PRESCRIPTION),
        "modal_damping": 0.01,
        "prescription": PRESCRIPTION,
        "labels": LABELS,
    }
    args.update(kwargs)
    return ReducedModel(**args)


def _m2_z_spring() -> np.ndarray:
    """b with b^T x the M2 z spring's stretch (bench: 1e6 N/m), 18 coordinates."""
    b = np.zeros(18)
    b[:6] = -point_transport(bench_model().vertices["M2"])[2]
    b[12 + 2] = 1.0
    return b


def test_the_bench_passes_every_check_and_is_named_a_general_model():
    report = check_reduced_model(_model())
    assert report.passed, [c.message() for c in report.failures]
    cb = report["craig_bampton"]
    assert cb.status == "warn" and "general reduced model" in cb.summary
    assert "transformed exactly" in cb.summary and "12 fixed-interface modes" in cb.summary
    rigid = report["rigid_body_modes"]
    assert rigid.value == 6
    f = rigid.details["free_frequencies_hz"]
    assert max(f[:6]) < 1e-3 and f[6] > 50  # 0 Hz rigid modes, then the mirrors'
    # the rigid-body mass: the bench and both mirrors, 8 + 2.5 + 0.4 kg
    assert report["rigid_body_mass"].details["mass_kg"] == pytest.approx(10.9, rel=1e-12)
    # the optics' lever arms are their vertices (tests/superelement_models.py)
    arms = report["outputs_rigid_body"].details["lever_arms_m"]
    np.testing.assert_allclose(arms["M2"], [0, 0, 0.45], atol=1e-12)
    # EFL m f1 = 4 x 0.36 m from a rigid rotation (docs/theory.md, section 8)
    assert report["line_of_sight_rigid_body"].details["efl_m"] == pytest.approx(1.44, rel=1e-12)
    assert report["units"].status == "info" and "SI" in report["units"].summary


def test_a_craig_bampton_model_passes_its_structure_check():
    se = import_reduced_model(_model()).superelement
    imp = import_reduced_model(_model())
    cb = _model(K=se.stiffness, M=se.mass, O=imp.output_rows)
    c = check_reduced_model(cb)["craig_bampton"]
    assert c.status == "pass" and "12 fixed-interface modes" in c.summary


def _grounded():
    K = bench_model().K.copy()
    K[2, 2] += 1.1e4  # a 5 Hz spring to the ground on the 10.9 kg structure
    return {"K": K}


def _mechanism():
    b = _m2_z_spring()
    return {"K": bench_model().K - 1e6 * np.outer(b, b)}  # M2 free along z


def _negative_spring():
    b = _m2_z_spring()
    return {"K": bench_model().K - 2e6 * np.outer(b, b)}  # M2's z spring -1e6 N/m


def _asymmetric_k():
    K = bench_model().K.copy()
    K[0, 7] += 1e-3 * np.sqrt(K[0, 0] * K[7, 7])
    return {"K": K}


def _asymmetric_m():
    M = bench_model().M.copy()
    M[1, 8] += 1e-4 * np.sqrt(M[1, 1] * M[8, 8])
    return {"M": M}


def _negative_mass():
    M = bench_model().M.copy()
    M[12:18, 12:18] *= -1  # M2 with a negative mass
    return {"M": M}


def _indefinite_mass():
    M = bench_model().M.copy()
    c = 1.5 * np.sqrt(M[0, 0] * M[6, 6])  # a coupling beyond the diagonal's geometric mean
    M[0, 6] = M[6, 0] = c
    return {"M": M}


def _anisotropic_mass():
    M = bench_model().M.copy()
    M[0, 0] += 0.5  # 0.5 kg more along x only: no rigid body
    return {"M": M}


def _triangle():
    M = bench_model().M.copy()
    M[5, 5] += 2.0  # I_zz far above I_xx + I_yy
    return {"M": M}


def _scaled_output():
    O = bench_model().O.copy()
    O[0] *= 1.01  # M1 moves 1.01 m per m of the interface along x
    return {"O": O}


def _rotating_output():
    O = bench_model().O.copy()
    O[3, 0] += 0.05  # M1 rotates 0.05 rad per m of interface translation along x
    return {"O": O}


def _no_lever_arm():
    O = bench_model().O.copy()
    O[0, 3] += 0.05  # M1 moves along x per rotation about x: no lever arm does that
    return {"O": O}


def _wrong_reference_point():
    b = bench_model()
    ref = np.array([b.vertices[o] for o in b.optics])
    ref[1, 2] += 0.01  # M2 1 cm away from where its rows put it
    return {"reference_points": ref}


def _wrong_prescription():
    # the separation the sensitivity is computed from is not the bench's 0.25 m
    p = CassegrainPrescription.first_order(0.36, 0.26, 4.0)
    return {"prescription": p, "sensitivity": prescription_sensitivity(p)}


def _decentering_matrix():
    L = prescription_sensitivity(PRESCRIPTION)
    L[0, 0] += 0.1  # M1 decenter: a rigid translation now moves the image
    return {"sensitivity": L, "prescription": None}


@pytest.mark.parametrize(
    ("mutate", "key", "matrix", "words"),
    [
        (_asymmetric_k, "symmetry", "KAA", "largest asymmetry 0.001 at (1, 8)"),
        (_asymmetric_m, "symmetry", "MAA", "largest asymmetry 0.0001 at (2, 9)"),
        (_negative_mass, "mass_positive_definite", "MAA", "diagonal entry 13 is -0.4"),
        (_indefinite_mass, "mass_positive_definite", "MAA", "of the unit-diagonal mass -0."),
        (_negative_spring, "stiffness_positive_semidefinite", "KAA", "smallest eigenvalue"),
        (_grounded, "rigid_body_modes", "KAA", "5 modes below"),
        (_mechanism, "rigid_body_modes", "KAA", "7 modes below"),
        (_anisotropic_mass, "rigid_body_mass", "MAA", "translational block m E3 off by"),
        (_triangle, "rigid_body_mass", "MAA", "I1 + I2 >= I3 off by"),
        (_scaled_output, "outputs_rigid_body", "OTM", "(M1, translation per translation)"),
        (_rotating_output, "outputs_rigid_body", "OTM", "(M1, rotation per translation)"),
        (_no_lever_arm, "outputs_rigid_body", "OTM", "(M1, translation per rotation (not a"),
        (_wrong_reference_point, "outputs_rigid_body", "OTM", "lever arm against the reference"),
        (_wrong_prescription, "line_of_sight_rigid_body", "LIMG", "EFL against the prescription"),
        (_decentering_matrix, "line_of_sight_rigid_body", "LIMG", "image motion per translation"),
    ],
)
def test_each_check_fails_naming_the_matrix_and_the_worst_value(mutate, key, matrix, words):
    kwargs = mutate()
    report = check_reduced_model(_model(**kwargs))
    failed = [c for c in report.failures if c.key == key and c.matrix == matrix]
    assert failed, [c.message() for c in report.checks]
    c = failed[0]
    assert words in c.summary
    assert c.message().startswith(f"{matrix}: {c.title}: ") and "accepted:" in c.message()
    with pytest.raises(InputError) as err:
        report.raise_on_failure()
    assert matrix in str(err.value)


def test_indefinite_mass_worst_value_is_below_its_two_by_two_bound():
    # Cauchy interlacing: the smallest eigenvalue of the unit-diagonal mass is at most
    # that of its principal 2 x 2 block [[1, 1.5], [1.5, 1]], 1 - 1.5 = -0.5.
    c = check_reduced_model(_model(**_indefinite_mass()))["mass_positive_definite"]
    assert c.status == "fail" and c.value <= -0.5


def test_checks_that_need_the_rigid_body_modes_are_skipped_for_a_mechanism():
    report = check_reduced_model(_model(**_mechanism()))
    for key in ("rigid_body_mass", "outputs_rigid_body", "line_of_sight_rigid_body"):
        assert report[key].status == "skip", key


def test_single_precision_values_pass_the_checks():
    # A single-precision OP4 file carries seven digits: the bench rounded to float32
    # still passes (tolerances 1e-6) and keeps its coupled modes to single precision.
    b = bench_model()
    f32 = {
        k: np.asarray(v, np.float32).astype(float) for k, v in (("K", b.K), ("M", b.M), ("O", b.O))
    }
    L = np.asarray(prescription_sensitivity(PRESCRIPTION), np.float32).astype(float)
    model = _model(**f32, sensitivity=L)
    report = check_reduced_model(model)
    assert report.passed, [c.message() for c in report.failures]
    assert report["outputs_rigid_body"].value < RIGID_BODY_TOLERANCE
    lam = sla.eigh(f32["K"], f32["M"], eigvals_only=True)
    lam_d = sla.eigh(b.K, b.M, eigvals_only=True)
    np.testing.assert_allclose(lam[6:], lam_d[6:], rtol=1e-5)
