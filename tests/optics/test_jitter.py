"""The integrated line-of-sight analysis (note sections V-VI, Fig. 5)."""

from __future__ import annotations

import numpy as np
import pytest

from hexiso import InputError
from hexiso.errors import ConfigError
from hexiso.isolator.note import note_design
from hexiso.optics.coupled import OpticalSurface, los_table_rows
from hexiso.optics.direct import reduced_and_full
from hexiso.optics.fsm import FastSteeringMirror
from hexiso.optics.jitter import (
    Isolator,
    JitterSettings,
    analysis_from_telescope,
    build_jitter_analysis,
)
from hexiso.optics.sensitivity import CassegrainOptics
from hexiso.optics.surface_fit import rigid_body_basis
from hexiso.reference import NOTE_TABLE5_HZ
from hexiso.response import BasePSD, FrequencyResponse, rigid_model, transmissibility
from hexiso.structure.coupled import CoupledModel
from hexiso.structure.superelement import Superelement
from hexiso.telescope.prescription import DEFAULT_PRESCRIPTION

DAMPING = 0.05  # strut damping ratio of the lowest isolator mode (JitterSettings default)


@pytest.fixture(scope="module")
def isolators():
    cubic = note_design("cubic")
    # The adopted design: a decoupled, rotationally isotropic one (note-di problem).
    from hexiso.isolator.note import reference_payload
    from hexiso.services.design import adopted_design

    optimal, _ = adopted_design(reference_payload())
    return {
        "optimal": optimal.isolator(DAMPING, "optimal"),
        "cubic": cubic.isolator(DAMPING, "cubic"),
    }


@pytest.fixture(scope="module")
def analysis(telescope_model, telescope_superelement, isolators):
    return analysis_from_telescope(
        telescope_model.design, telescope_superelement, isolators, JitterSettings(points=600)
    )


@pytest.fixture(scope="module")
def los(analysis):
    return analysis.run()


def _rigid_surfaces(vertices):
    """Optical surfaces of a rigid payload: three nodes per optic moving rigidly."""
    out = []
    for name, v in vertices.items():
        X = np.asarray(v) + np.array([[0.1, 0, 0], [-0.05, 0.08, 0], [-0.05, -0.08, 0.01]])
        out.append(OpticalSurface(name, X, np.ones(3), np.asarray(v), rigid_body_basis(X)))
    return out


def _rigid_analysis(isolators):
    payload = note_design("cubic").payload
    se = Superelement.from_rigid(payload)
    vertices = {"m1": (0, 0, 0.04), "m2": (0, 0, 0.29), "detector": (0, 0, -0.15)}
    optics = CassegrainOptics.from_prescription(DEFAULT_PRESCRIPTION)
    return build_jitter_analysis(se, _rigid_surfaces(vertices), optics, isolators)


def test_rigid_telescope_reduces_to_rigid_model(isolators):
    # With the telescope rigid (a superelement with no modes) the coupled isolator modes
    # are those of the rigid model of hexiso.isolator.system, to 1e-6.
    a = _rigid_analysis(isolators)
    rigid = note_design("cubic").system().modes().frequencies_hz
    np.testing.assert_allclose(a.isolator_modes_hz("cubic"), rigid, rtol=1e-6)
    # The line of sight of the rigid telescope is the rigid isolator's response (the same
    # model and solve as hexiso frf) seen through the LOS outputs, to 1e-9.
    cubic = isolators["cubic"]
    f = np.geomspace(0.2, 300.0, 25)
    model = a.models["cubic"]
    rigid_frf = rigid_model(cubic.hexapod, note_design("cubic").payload, cubic.struts)
    expected = model.output_matrix @ transmissibility(rigid_frf, f).values
    got = a.transmissibilities(f)["cubic"].values
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9 * np.max(np.abs(expected)))
    # A rigid telescope rotated by theta has LOS = theta exactly (docs/theory.md,
    # sections 2-3): at 0.01 Hz the isolated payload follows the
    # base rotation quasi-statically.
    los = a.run(np.array([0.01]))
    theta = 1e-6 / (2 * np.pi * 0.01) ** 2  # rad, base rotation amplitude
    from hexiso.units import ARCSEC

    assert los.los_arcsec("rx", "none")[0] == pytest.approx(theta / ARCSEC, rel=1e-9)
    assert los.los_arcsec("rx", "cubic")[0] == pytest.approx(theta / ARCSEC, rel=2e-3)
    # A rigid translation moves no image (round-off only).
    assert los.los_arcsec("tx", "none")[0] < 1e-12 * los.los_arcsec("rx", "none")[0]


def test_flexible_cubic_modes_near_table5(analysis):
    # Note Table 5 with the FE telescope in place of the reference rigid payload: the
    # isolator modes stay within 3 % (the telescope's mass properties are within 10 %
    # of the reference, its first elastic mode is far above).
    f = analysis.isolator_modes_hz("cubic")[:6]
    np.testing.assert_allclose(f, NOTE_TABLE5_HZ, rtol=0.03)


def test_schur_fast_path_equals_generic_solve(analysis):
    f = np.geomspace(0.3, 900, 40)
    for name in ("optimal", "cubic"):
        model = analysis.models[name]
        fast = transmissibility(model, f).values
        slow = transmissibility(model, f, method="direct").values
        np.testing.assert_allclose(fast, slow, rtol=1e-9, atol=1e-12 * np.max(np.abs(slow)))


def test_hard_mounted_and_isolated_are_one_model_class(analysis, isolators):
    # "No isolator" and the isolators are the same CoupledModel, solved by the same
    # function into the same labelled FrequencyResponse.
    assert {type(m) for m in analysis.models.values()} == {CoupledModel}
    for name in ("optimal", "cubic"):  # the strut model of the design, not a rebuilt one
        assert analysis.models[name].struts is isolators[name].struts
    assert analysis.models["none"].mount == "hard-mounted"
    assert analysis.models["optimal"].mount == analysis.models["cubic"].mount == "isolated"
    f = np.array([1.0, 50.0])
    for name, T in analysis.transmissibilities(f).items():
        assert isinstance(T, FrequencyResponse), name
        assert T.values.shape == (2, 2, 6) and T.output_labels == ("dx", "dy"), name
        assert T.input_labels == ("x", "y", "z", "rx", "ry", "rz"), name


def test_hard_mounted_rigid_payload_moves_with_the_base(isolators):
    # No modes, no isolator: the outputs follow the base exactly, R G at every
    # frequency (G: the transport of the base twist at O_B to O_P).
    a = _rigid_analysis(isolators)
    none = a.models["none"]
    T = transmissibility(none, [0.5, 80.0]).values
    expected = none.output_matrix @ none.base_jacobian
    assert np.any(expected)
    np.testing.assert_allclose(T, np.broadcast_to(expected, T.shape), rtol=0, atol=0)


def test_reduced_los_matches_direct_full_model(telescope_model, telescope_superelement, isolators):
    # Requirement: direct solve of the full model vs the reduced model, LOS within 1 %
    # below 500 Hz (same Rayleigh damping in both, see reduced_and_full).
    se = telescope_superelement
    f = [1.5, 30.0, float(se.modal_frequencies_hz[0]) * 0.97, 420.0]
    red, full, _ = reduced_and_full(telescope_model, se, isolators["optimal"], f)
    for case in (0, 3):  # tx and rx: the load cases with line of sight
        a = np.linalg.norm(full[:, :, case], axis=1)
        b = np.linalg.norm(red[:, :, case], axis=1)
        np.testing.assert_allclose(b, a, rtol=0.01)


def test_symmetry_of_load_cases(los):
    # Note section VI: tx and ty curves agree, as do rx and ry (within 1 %).
    for a, b in (("tx", "ty"), ("rx", "ry")):
        for conf in los.configurations:
            ya, yb = los.los_arcsec(a, conf), los.los_arcsec(b, conf)
            big = ya > 1e-3 * ya.max()
            assert ya.max() > 0 and np.count_nonzero(big) > 10, (a, conf)
            np.testing.assert_allclose(ya[big], yb[big], rtol=0.01)


def test_axial_cases_have_no_line_of_sight(los):
    # Note section VI: the z and rz cases give no line of sight (3-fold symmetry about
    # the axis; the mesh is exactly cyclic-symmetric, so only round-off remains).
    for conf in los.configurations:
        tx_peak = los.los_arcsec("tx", conf).max()
        assert tx_peak > 1e-6, conf  # arcsec: the lateral case does move the image
        for case in ("tz", "rz"):
            assert los.los_arcsec(case, conf).max() < 1e-3 * tx_peak


def test_isolator_reduces_los_above_its_modes(los, analysis):
    # Note Fig. 5: the VIS improves the image above its modes (10, 30, 100 Hz) for every
    # load case with line of sight, and amplifies near its modes.
    f = los.frequencies_hz
    for case in ("tx", "ty", "rx", "ry"):
        none = los.los_arcsec(case, "none")
        opt = los.los_arcsec(case, "optimal")
        for fq in (10.0, 30.0, 100.0):
            i = int(np.argmin(np.abs(f - fq)))
            assert opt[i] < none[i], (case, fq)
        f1 = analysis.isolator_modes_hz("optimal")[0]
        i = int(np.argmin(np.abs(f - f1)))
        assert opt[i] > none[i]


def test_no_isolator_peaks_at_support_frame_mode(los, telescope_superelement):
    se = telescope_superelement
    for case in ("tx", "ty"):
        y = los.los_arcsec(case, "none")
        f_peak = los.frequencies_hz[np.argmax(y)]
        j = int(np.argmin(np.abs(se.modal_frequencies_hz - f_peak)))
        assert abs(se.modal_frequencies_hz[j] / f_peak - 1) < 0.01
        assert se.part_of_mode[j] == "support_frame"


def test_fsm_reduces_low_frequency_los(los):
    f = los.frequencies_hz
    low = f < 1.0
    assert np.all(los.los_arcsec("tx", "fsm")[low] < los.los_arcsec("tx", "optimal")[low])
    s = FastSteeringMirror(5.0).sensitivity(np.array([5.0, 1e4]))
    assert abs(s[0]) == pytest.approx(1 / np.sqrt(2))  # bandwidth: |S| = 1/sqrt(2)
    assert abs(s[1]) == pytest.approx(1.0, abs=1e-3)


def test_random_jitter_and_requirement(analysis, los):
    f = np.array([0.1, 1000.0])
    S = np.array([1e-8] * 3 + [1e-14] * 3)  # (m/s^2)^2/Hz and (rad/s^2)^2/Hz, white
    psd = BasePSD(f, np.tile(S, (2, 1)))
    r = analysis.random(psd)
    assert set(r.rms_arcsec) == {"none", "optimal", "cubic", "fsm"}
    # Independent of random_response: the harmonic LOS of the six unit-direction load
    # cases (analysis.run), per unit acceleration, squared and integrated with the PSD.
    fl = los.frequencies_hz
    np.testing.assert_array_equal(r.frequencies_hz, fl)
    amplitude = {c.name: c.amplitude for c in los.cases}
    for k, c in r.cumulative_rms_arcsec.items():
        assert np.all(np.diff(c) >= -1e-15) and c[-1] == pytest.approx(r.rms_arcsec[k])
        density = sum(
            (los.los_arcsec(case, k) / amplitude[case]) ** 2 * S[j]
            for j, case in enumerate(("tx", "ty", "tz", "rx", "ry", "rz"))
        )
        expected = float(np.sqrt(np.sum(0.5 * (density[1:] + density[:-1]) * np.diff(fl))))
        assert expected > 0
        assert r.rms_arcsec[k] == pytest.approx(expected, rel=1e-9), k
        assert r.meets(k) == (r.rms_arcsec[k] <= 0.007)
    assert r.requirement_arcsec == 0.007  # JitterSettings default (Hubble, note)
    short = BasePSD(np.array([1.0, 100.0]), np.ones((2, 6)))
    with pytest.raises(ConfigError, match="covers") as exc:
        analysis.random(short)
    assert exc.value.field == "psd.frequencies_hz"


def test_state_space_matches_frequency_response(analysis):
    ss = analysis.state_space("optimal")
    f = np.array([0.5, 2.0, 20.0, 300.0])
    H = ss.frequency_response(f)  # displacement outputs per base acceleration
    T = transmissibility(analysis.models["optimal"], f).values  # per base displacement
    w2 = (2 * np.pi * f) ** 2
    np.testing.assert_allclose(
        H[:, :2, :] * (-w2[:, None, None]), T, rtol=1e-6, atol=1e-9 * np.max(np.abs(T))
    )
    assert ss.B.shape[1] == 6 and ss.C.shape[0] == 8


def test_bad_inputs(telescope_model, telescope_superelement, isolators):
    d = telescope_model.design
    bad = note_design("cubic")
    from hexiso.core.geometry import Hexapod

    small = Isolator(Hexapod.symmetric(0.1, 0.178, 0.0, 120.0, 0.1), bad.struts)
    with pytest.raises(InputError, match="interface ring"):
        analysis_from_telescope(d, telescope_superelement, {"optimal": small})
    with pytest.raises(InputError, match="half the superelement"):
        analysis_from_telescope(
            d, telescope_superelement, isolators, JitterSettings(fmax_hz=2000.0)
        )
    with pytest.raises(InputError, match="load cases"):
        JitterSettings(cases=("tw",))
    with pytest.raises(InputError, match="other than"):
        analysis_from_telescope(d, telescope_superelement, {"none": isolators["cubic"]})
    with pytest.raises(InputError, match="fsm_bandwidth"):
        JitterSettings(fsm_bandwidth_hz=-1.0)


def test_los_table_rows(los):
    rows = los_table_rows(los, (10.0, 100.0))
    assert len(rows) == len(los.image_motion_m) * len(los.configurations)
    f = los.frequencies_hz
    for case, conf, peak, f_peak, at in rows:
        y = los.los_arcsec(case, conf)
        assert peak == y.max() and f_peak == f[np.argmax(y)]
        i = int(np.searchsorted(f, 10.0))  # 10 Hz between grid points i - 1 and i
        t = (10.0 - f[i - 1]) / (f[i] - f[i - 1])
        assert at[0] == pytest.approx(y[i - 1] + t * (y[i] - y[i - 1]), rel=1e-12)
    # The peaks of the JSON output are local maxima of the same curves.
    for p in los.peaks("tx", "none"):
        k = int(np.searchsorted(f, p["frequency_hz"]))
        y = los.los_arcsec("tx", "none")
        assert y[k] == p["los_arcsec"] and y[k - 1] < y[k] >= y[k + 1]


def test_line_of_sight_and_rms_from_one_solve(analysis) -> None:
    """Given the transmissibilities already solved, run() and random() give what they
    compute themselves; responses on another grid are refused."""
    from hexiso.response import default_base_psd

    f = np.geomspace(0.5, 400.0, 40)
    T = analysis.transmissibilities(f)
    a, b = analysis.run(f), analysis.run(f, responses=T)
    for case in a.image_motion_m:
        for conf in a.configurations:
            assert np.array_equal(a.los_arcsec(case, conf), b.los_arcsec(case, conf))
    psd = default_base_psd(0.1, 1000.0)
    assert analysis.random(psd, f).rms_arcsec == analysis.random(psd, f, responses=T).rms_arcsec
    with pytest.raises(InputError, match="responses"):
        analysis.run(f[:-1], responses=T)
