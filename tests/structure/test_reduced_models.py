"""Reduced models from files: units, the Craig-Bampton form, the modal form, the checks."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from hexiso.core.frames import point_transport
from hexiso.errors import InputError
from hexiso.isolator.note import note_design
from hexiso.optics.sensitivity import prescription_sensitivity
from hexiso.structure.coupled import CoupledModel
from hexiso.structure.modal_form import ModalData
from hexiso.structure.model_checks import check_reduced_model
from hexiso.structure.prescription import CassegrainPrescription
from hexiso.structure.reduced import ReducedModel, import_reduced_model
from hexiso.structure.unit_systems import matrix_to_si, motion_scales, rows_to_si, unit_system
from superelement_models import bench_model, to_mm_t_s

# The bench's prescription (tests/superelement_models.py): f1 = 360 mm, d = 250 mm, m = 4.
PRESCRIPTION = CassegrainPrescription.first_order(0.36, 0.25, 4.0)


def _model(bench=None, **kwargs) -> ReducedModel:
    b = bench or bench_model()
    args = {
        "stiffness": b.K,
        "mass": b.M,
        "outputs": b.O,
        "optics": b.optics,
        "sensitivity": prescription_sensitivity(PRESCRIPTION),
        "modal_damping": 0.0,
        "prescription": PRESCRIPTION,
    }
    args.update(kwargs)
    return ReducedModel(**args)


def _hand_modes_hz(K, M) -> np.ndarray:
    """Coupled modes on the cubic isolator (note Table 4) from the full matrices:
    K + E^T J^T diag(k) J E, E the six boundary DOF (docs/theory.md, section 3)."""
    design = note_design("cubic")
    J = design.hexapod.jacobian()
    Kt = np.array(K, float)
    Kt[:6, :6] += J.T @ (design.stiffness[:, None] * J)
    lam = sla.eigh(Kt, M, eigvals_only=True)
    return np.sqrt(lam) / (2 * np.pi)


def _imported_modes_hz(model: ReducedModel) -> np.ndarray:
    imp = import_reduced_model(model)
    iso = note_design("cubic").isolator(label="cubic")
    return CoupledModel.isolated(
        imp.superelement, iso, imp.los_output_matrix()
    ).natural_frequencies_hz()


# ---------------------------------------------------------------------------- units
def test_mm_t_s_to_si_by_the_unit_definitions():
    # 1 N/mm = 1e3 N/m; 1 N mm/rad = 1e-3 N m/rad; a force per rad is N in both systems;
    # 1 t = 1e3 kg; 1 t mm^2 = 1e-3 kg m^2; 1 t mm = 1 kg m; unit modal mass and
    # omega^2 of a mass-normalised mode stay as they are (docs/theory.md, section 11).
    u = unit_system("mm-t-s")
    A = np.ones((7, 7))
    S = matrix_to_si(u, A)
    assert S[0, 0] == pytest.approx(1e3)  # N/mm -> N/m, t -> kg
    assert S[3, 3] == pytest.approx(1e-3)  # N mm/rad -> N m/rad, t mm^2 -> kg m^2
    assert S[0, 4] == pytest.approx(1.0)  # N/rad, t mm -> kg m
    assert S[6, 6] == pytest.approx(1.0)  # modal block
    rows = rows_to_si(u, np.ones((6, 7)), motion_scales(u, 1))
    np.testing.assert_allclose(rows[:3, :3], 1.0)  # mm/mm
    np.testing.assert_allclose(rows[:3, 3:6], 1e-3)  # mm/rad -> m/rad
    np.testing.assert_allclose(rows[3:, :3], 1e3)  # rad/mm -> rad/m
    np.testing.assert_allclose(rows[3:, 3:6], 1.0)  # rad/rad


def test_unknown_unit_system_is_refused():
    with pytest.raises(
        InputError, match=r"units = 'inch-lbf-s': one of \"SI\", \"m-kg-s\", \"mm-t-s\""
    ):
        unit_system("inch-lbf-s")


# ---------------------------------------------------------------- coupled modes by hand
def test_bench_coupled_modes_on_the_cubic_isolator_equal_the_hand_calculation():
    b = bench_model()
    f = _imported_modes_hz(_model(b))
    np.testing.assert_allclose(f, _hand_modes_hz(b.K, b.M), rtol=1e-9)
    assert f.size == 18 and 0.5 < f[0] < 5  # six isolator modes, then the mirrors'


def test_bench_in_mm_t_s_converts_back_to_the_same_modes():
    b = bench_model()
    K, M, O = to_mm_t_s(b.K, b.M, b.O)
    u = unit_system("mm-t-s")
    model = _model(
        stiffness=matrix_to_si(u, K),
        mass=matrix_to_si(u, M),
        outputs=rows_to_si(u, O, motion_scales(u, 3)),
    )
    np.testing.assert_allclose(_imported_modes_hz(model), _hand_modes_hz(b.K, b.M), rtol=1e-9)


def test_general_model_is_transformed_exactly_to_craig_bampton_form():
    b = bench_model()
    model = _model(b)
    imp = import_reduced_model(model)
    se = imp.superelement
    n = se.size
    # the form: K_qq = diag(omega^2), no boundary-modal stiffness, unit modal mass
    np.testing.assert_allclose(se.stiffness[6:, 6:], np.diag(np.diag(se.stiffness[6:, 6:])))
    assert np.all(se.stiffness[:6, 6:] == 0)
    np.testing.assert_allclose(se.mass[6:, 6:], np.eye(n - 6))
    # exact: the same free-free modes, and the boundary mass block is the rigid-body mass
    lam_file = sla.eigh(b.K, b.M, eigvals_only=True)[6:]
    lam_cb = sla.eigh(se.stiffness, se.mass, eigvals_only=True)[6:]
    np.testing.assert_allclose(lam_cb, lam_file, rtol=1e-9)
    R = model.rigid_body_modes()
    np.testing.assert_allclose(se.mass[:6, :6], R.T @ b.M @ R, rtol=1e-12, atol=1e-12)
    # the outputs follow the coordinates: rows_cb = rows_file T
    np.testing.assert_allclose(imp.output_rows, b.O @ imp.transform, atol=1e-15)


def test_a_rigid_payload_without_modes_gives_note_table_5():
    # Six coordinates, no stiffness: the reference payload as a reduced model (its mass
    # matrix about O_P, docs/theory.md, section 3) on the cubic isolator has the rigid
    # model's modes, 1.000 1.000 1.590 2.340 2.340 2.900 Hz (note Table 5).
    from hexiso.reference import NOTE_TABLE5_HZ

    design = note_design("cubic")
    M = design.payload.mass_matrix()
    optics = ("M1", "M2", "detector")
    O = np.vstack([point_transport([0, 0, z]) for z in (0.2, 0.45, 0.01)])
    model = _model(stiffness=np.zeros((6, 6)), mass=M, outputs=O, optics=optics)
    assert check_reduced_model(model).passed
    f = _imported_modes_hz(model)
    np.testing.assert_allclose(f, design.system().modes().frequencies_hz, rtol=1e-9)
    np.testing.assert_allclose(f, NOTE_TABLE5_HZ, atol=6e-3)


def test_interface_point_away_from_op_is_moved_to_op():
    # The same bench written about the interface point r0 (a congruence with the
    # transport of the twist, docs/theory.md, section 2): the import moves it back.
    b = bench_model()
    r0 = np.array([0.02, -0.01, 0.05])
    T = np.eye(18)
    T[:6, :6] = np.linalg.inv(point_transport(r0))  # x_P = T x_r0
    model = _model(stiffness=T.T @ b.K @ T, mass=T.T @ b.M @ T, outputs=b.O @ T, interface_point=r0)
    np.testing.assert_allclose(_imported_modes_hz(model), _hand_modes_hz(b.K, b.M), rtol=1e-9)


# ---------------------------------------------------------------------- modal form
def _free_modes(b):
    lam, Phi = sla.eigh(b.K, b.M)
    lam[:6] = 0.0  # the rigid-body modes (round-off: |lam| ~ 1e-9 of the largest)
    return np.sqrt(lam) / (2 * np.pi), Phi


def _modal(b, keep, damping=0.0, rigid_mass=None):
    f, Phi = _free_modes(b)
    return ModalData(
        frequencies_hz=f[keep],
        damping=np.full(f[keep].size, damping),
        interface_shapes=Phi[:6, keep],
        optic_shapes=(b.O @ Phi)[:, keep],
        rigid_body_mass=b.M[:6, :6] if rigid_mass is None else rigid_mass,
    )


def _rigid_mass(b):
    R = np.vstack([np.eye(6), -np.linalg.solve(b.K[6:, 6:], b.K[6:, :6])])
    return R.T @ b.M @ R


@pytest.mark.parametrize("with_rigid_modes", [True, False])
def test_modal_form_gives_the_hand_coupled_modes(with_rigid_modes):
    # Every free-free mode kept: the modal form is the bench itself, so its coupled modes
    # on the cubic isolator are the hand calculation's. Without the rigid-body modes in
    # the file they are made from the rigid-body mass and the optics' reference points.
    b = bench_model()
    keep = slice(0, 18) if with_rigid_modes else slice(6, 18)
    modal = _modal(b, keep, rigid_mass=_rigid_mass(b))
    ref = np.array([b.vertices[o] for o in b.optics])
    model = ReducedModel.from_modal(
        modal,
        b.optics,
        prescription_sensitivity(PRESCRIPTION),
        prescription=PRESCRIPTION,
        reference_points=ref,
    )
    report = check_reduced_model(model)
    assert report.passed, [c.message() for c in report.failures]
    assert report["craig_bampton"].status == "warn"
    assert report["modal_rigid_body_mass"].status == "pass"
    np.testing.assert_allclose(_imported_modes_hz(model), _hand_modes_hz(b.K, b.M), rtol=1e-9)


def test_modal_form_damping_is_the_modal_damping_of_the_free_modes():
    # C = M Phi diag(2 zeta omega) Phi^T M in the bench's coordinates: the transformed
    # damping gives the same transmissibility as that physical damping matrix.
    b = bench_model()
    zeta = 0.02
    modal = _modal(b, slice(0, 18), damping=zeta, rigid_mass=_rigid_mass(b))
    L = prescription_sensitivity(PRESCRIPTION)
    model = ReducedModel.from_modal(modal, b.optics, L, prescription=PRESCRIPTION)
    imp = import_reduced_model(model)
    f, Phi = _free_modes(b)
    w = 2 * np.pi * f
    C_phys = b.M @ Phi @ np.diag(2 * zeta * w) @ Phi.T @ b.M
    iso = note_design("cubic").isolator(label="cubic")
    design = note_design("cubic")
    J = design.hexapod.jacobian()
    from hexiso.response import transmissibility
    from hexiso.structure.coupled import base_jacobian

    freqs = np.array([1.3, 40.0, 150.0])
    got = transmissibility(
        CoupledModel.isolated(imp.superelement, iso, imp.los_output_matrix(), damping=imp.damping),
        freqs,
    ).values
    JB = base_jacobian(design.hexapod)
    k = design.stiffness
    for i, fr in enumerate(freqs):
        s = 2j * np.pi * fr
        A = s**2 * b.M + s * C_phys + b.K
        A[:6, :6] += J.T @ (k[:, None] * J)
        rhs = np.zeros((18, 6), complex)
        rhs[:6] = J.T @ (k[:, None] * JB)
        expected = L @ b.O @ np.linalg.solve(A, rhs)
        np.testing.assert_allclose(got[i], expected, rtol=1e-8, atol=1e-10 * np.abs(expected).max())


def test_modal_form_with_some_rigid_modes_is_refused():
    b = bench_model()
    modal = _modal(b, slice(3, 18))
    with pytest.raises(InputError, match="3 rigid-body modes"):
        ReducedModel.from_modal(modal, b.optics, prescription_sensitivity(PRESCRIPTION))


def test_modal_form_without_rigid_modes_needs_reference_points():
    b = bench_model()
    modal = _modal(b, slice(6, 18), rigid_mass=_rigid_mass(b))
    with pytest.raises(InputError, match="reference points"):
        ReducedModel.from_modal(modal, b.optics, prescription_sensitivity(PRESCRIPTION))


def test_modal_rigid_body_mass_check_fails_for_another_mass():
    b = bench_model()
    wrong = _rigid_mass(b) * np.r_[[1.1] * 3, [1.0] * 3][:, None] ** 0.5
    wrong = 0.5 * (wrong + wrong.T)
    model = ReducedModel.from_modal(
        _modal(b, slice(0, 18), rigid_mass=wrong),
        b.optics,
        prescription_sensitivity(PRESCRIPTION),
        prescription=PRESCRIPTION,
    )
    c = check_reduced_model(model)["modal_rigid_body_mass"]
    assert c.status == "fail" and c.value > 1e-3
