"""The superelement file (HDF5, docs/superelement.md): schema, round trips, bad files."""

from __future__ import annotations

import h5py
import numpy as np
import pytest
import scipy.linalg as sla

from hexiso.errors import InputError
from hexiso.io.superelement import (
    FORMAT,
    VERSION,
    export_telescope,
    read_reduced_model,
    read_superelement_file,
    write_superelement_file,
)
from hexiso.isolator.note import note_design
from hexiso.optics.imported import telescope_output_rows
from hexiso.optics.jitter import JitterSettings, analysis_from_telescope
from hexiso.optics.sensitivity import prescription_sensitivity
from hexiso.services.telescope import Telescope, jitter_analysis
from hexiso.structure.modal_form import ModalData
from hexiso.structure.prescription import CassegrainPrescription
from hexiso.structure.reduced import ReducedModel
from superelement_models import bench_model, bench_reduced_model

# the bench's (tests/superelement_models.py)
PRESCRIPTION = CassegrainPrescription.first_order(0.36, 0.25, 4.0)


@pytest.fixture(scope="module")
def telescope_file(tmp_path_factory, telescope_model, telescope_superelement):
    path = tmp_path_factory.mktemp("se") / "telescope.h5"
    export_telescope(telescope_model, telescope_superelement, telescope_model.design, path)
    return path


def test_exported_telescope_reads_back_as_the_same_superelement(
    telescope_file, telescope_model, telescope_superelement
):
    imp = read_superelement_file(telescope_file)
    se = telescope_superelement
    np.testing.assert_array_equal(imp.superelement.mass, se.mass)
    np.testing.assert_array_equal(imp.superelement.stiffness, se.stiffness)
    np.testing.assert_array_equal(imp.superelement.modal_frequencies_hz, se.modal_frequencies_hz)
    assert imp.superelement.cutoff_hz == se.cutoff_hz
    rows = telescope_output_rows(se, telescope_model.design)
    np.testing.assert_array_equal(imp.output_rows, rows)
    assert imp.optics == ("m1", "m2", "detector")
    # diag(2 zeta omega) on the modal block, zeta = 0.5 % (docs/superelement.md)
    w = 2 * np.pi * se.modal_frequencies_hz
    np.testing.assert_allclose(np.diag(imp.damping)[6:], 2 * 0.005 * w, rtol=1e-14)


def test_file_holds_the_schema_attributes(telescope_file):
    with h5py.File(telescope_file) as f:
        assert f.attrs["format"] == FORMAT and f.attrs["version"] == VERSION == 1
        assert f.attrs["form"] == "matrices" and f.attrs["units"] == "SI"
        assert list(f["optics"].attrs["names"]) == ["m1", "m2", "detector"]
        n = f["matrices/stiffness"].shape[0]
        assert f["optics/rows"].shape == (18, n)
        assert f["sensitivity/matrix"].shape == (2, 18)
        assert f["sensitivity"].attrs["magnification"] == 4.0
        assert f["optics/reference_points"].attrs["unit"] == "m"
    assert not [p for p in telescope_file.parent.iterdir() if p.name.startswith(".hexiso-tmp")]


def test_file_gives_the_built_in_line_of_sight(
    telescope_file, telescope_model, telescope_superelement
):
    iso = {"cubic": note_design("cubic").isolator(0.05, "cubic")}
    settings = JitterSettings(points=200)
    builtin = analysis_from_telescope(telescope_model.design, telescope_superelement, iso, settings)
    telescope = Telescope.from_file(read_superelement_file(telescope_file), telescope_file)
    imported = jitter_analysis(telescope, iso, settings)
    f = builtin.frequencies()
    a, b = imported.run(f), builtin.run(f)
    for conf in b.configurations:
        # relative to the configuration's largest image motion over the six cases
        scale = max(np.abs(b.image_motion_m[c.name][conf]).max() for c in b.cases)
        for case in b.cases:
            got, want = a.image_motion_m[case.name][conf], b.image_motion_m[case.name][conf]
            assert np.max(np.abs(got - want)) <= 1e-12 * scale, (case.name, conf)
    assert imported.sensitivity_dict()["columns"][0] == "m1.Tx"


def _bench_model(**kwargs) -> ReducedModel:
    return bench_reduced_model(**kwargs)


def test_matrices_form_round_trip(tmp_path):
    model = _bench_model()
    back = read_reduced_model(write_superelement_file(tmp_path / "bench.h5", model))
    for name in (
        "stiffness",
        "mass",
        "outputs",
        "sensitivity",
        "modal_damping",
        "reference_points",
    ):
        np.testing.assert_array_equal(getattr(back, name), getattr(model, name), err_msg=name)
    assert back.prescription == PRESCRIPTION and back.source_units == "mm-t-s"
    assert back.optics == ("M1", "M2", "detector") and back.form == "matrices"


def test_modal_form_round_trip_gives_the_same_modes(tmp_path):
    b = bench_model()
    lam, Phi = sla.eigh(b.K, b.M)
    lam[:6] = 0.0
    f = np.sqrt(lam) / (2 * np.pi)
    R = np.vstack([np.eye(6), -np.linalg.solve(b.K[6:, 6:], b.K[6:, :6])])  # rigid modes
    modal = ModalData(f, np.full(18, 0.01), Phi[:6], b.O @ Phi, R.T @ b.M @ R)
    model = ReducedModel.from_modal(
        modal, b.optics, prescription_sensitivity(PRESCRIPTION), prescription=PRESCRIPTION
    )
    path = write_superelement_file(tmp_path / "modal.h5", model)
    with h5py.File(path) as h:
        assert h.attrs["form"] == "modal" and "matrices" not in h
        assert h["modal/interface_shapes"].shape == (6, 18)
    back = read_superelement_file(path)
    iso = {"cubic": note_design("cubic").isolator(label="cubic")}
    from hexiso.optics.imported import analysis_from_imported

    got = analysis_from_imported(back, iso).isolator_modes_hz("cubic")
    design = note_design("cubic")
    J = design.hexapod.jacobian()
    Kt = b.K.copy()
    Kt[:6, :6] += J.T @ (design.stiffness[:, None] * J)
    hand = np.sqrt(sla.eigh(Kt, b.M, eigvals_only=True)) / (2 * np.pi)  # docs/theory.md, s. 3
    np.testing.assert_allclose(got, hand, rtol=1e-9)


def test_prescription_alone_gives_the_sensitivity(tmp_path):
    path = write_superelement_file(tmp_path / "bench.h5", _bench_model())
    with h5py.File(path, "a") as f:
        del f["sensitivity/matrix"]
    np.testing.assert_array_equal(
        read_reduced_model(path).sensitivity, prescription_sensitivity(PRESCRIPTION)
    )


def _edit(path, action):
    with h5py.File(path, "a") as f:
        action(f)


def _set_nan(f):
    f["matrices/stiffness"][2, 3] = np.nan


def _set_negative_damping(f):
    f["matrices/modal_damping"][0] = -0.1


@pytest.mark.parametrize(
    ("action", "message"),
    [
        (lambda f: f.attrs.__setitem__("version", 2), r"/version = 2: a schema version"),
        (lambda f: f.attrs.__setitem__("format", "other"), r"/format = 'other'"),
        (lambda f: f.attrs.__setitem__("units", "mm-t-s"), r"/units = 'mm-t-s': \"SI\""),
        (lambda f: f.__delitem__("matrices/mass"), r"/matrices/mass = 'missing'"),
        (_set_nan, r"/matrices/stiffness = .1 non-finite entries"),
        (_set_negative_damping, r"/matrices/modal_damping = -0.1: damping ratios in \[0, 1\)"),
        (
            lambda f: f["optics"].attrs.__setitem__("names", ["a", "b"]),
            r"/optics/rows = \(18, 18\): a 12 x 18 matrix",
        ),
    ],
)
def test_bad_files_are_refused_naming_the_dataset(tmp_path, action, message):
    path = write_superelement_file(tmp_path / "bench.h5", _bench_model())
    _edit(path, action)
    with pytest.raises(InputError, match=message):
        read_reduced_model(path)


def test_a_file_that_is_not_hdf5_is_refused(tmp_path):
    path = tmp_path / "x.h5"
    path.write_text("not hdf5")
    with pytest.raises(InputError, match="an HDF5 superelement file"):
        read_reduced_model(path)
    with pytest.raises(InputError, match="not found"):
        read_reduced_model(tmp_path / "missing.h5")


def test_reading_a_model_that_fails_a_check_is_refused(tmp_path):
    K = bench_model().K.copy()
    K[2, 2] += 1.1e4  # grounded: five rigid-body modes
    path = write_superelement_file(tmp_path / "bench.h5", _bench_model(stiffness=K))
    read_reduced_model(path)  # the schema is fine
    with pytest.raises(InputError, match=r"/matrices/stiffness \(six rigid-body modes"):
        read_superelement_file(path)
