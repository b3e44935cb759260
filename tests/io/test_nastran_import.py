"""Nastran import: OP4 files written in mm-t-s by pyyeti, read back through a layout file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

from hexiso.errors import InputError
from hexiso.io.nastran import model_from_layout, read_layout, read_op4
from hexiso.isolator.note import note_design
from hexiso.optics.imported import analysis_from_imported, telescope_reduced_model
from hexiso.optics.jitter import JitterSettings, analysis_from_telescope
from hexiso.optics.sensitivity import prescription_sensitivity
from hexiso.structure.model_checks import check_reduced_model
from hexiso.structure.reduced import import_reduced_model
from superelement_models import BENCH_PRESCRIPTION, bench_model, to_mm_t_s, write_layout

op4 = pytest.importorskip("pyyeti.nastran.op4", reason="the nastran extra (pyyeti)")

SETTINGS = JitterSettings(points=300)


@pytest.fixture(scope="module")
def isolators():
    return {
        "optimal": note_design("note-di").isolator(0.05, "optimal"),
        "cubic": note_design("cubic").isolator(0.05, "cubic"),
    }


@pytest.fixture(scope="module")
def telescope_op4(tmp_path_factory, telescope_model, telescope_superelement):
    """The built-in telescope written as a Nastran run in mm-t-s writes it: binary, ASCII."""
    se = telescope_superelement
    rows = telescope_reduced_model(se, telescope_model.design).outputs
    K, M, O = to_mm_t_s(se.stiffness, se.mass, rows)
    folder = tmp_path_factory.mktemp("telescope_op4")
    layouts = {}
    for kind, binary in (("binary", True), ("ascii", False)):
        op4.write(str(folder / f"{kind}.op4"), {"KAA": K, "MAA": M, "OTM": O}, binary=binary)
        layouts[kind] = write_layout(
            folder / f"{kind}.toml", op4=f"{kind}.op4", optics=("m1", "m2", "detector")
        )
    return layouts


@pytest.mark.parametrize("kind", ["binary", "ascii"])
def test_telescope_round_trip_gives_the_same_superelement_and_rows(
    kind, telescope_op4, telescope_model, telescope_superelement
):
    model = model_from_layout(read_layout(telescope_op4[kind]))
    report = check_reduced_model(model)
    assert report.passed
    # the telescope's numbers fit mm-t-s: no finding, impossible or unlikely
    assert report["units"].status == "info", report["units"].summary
    # unit modal mass survives the conversion: the file is used as it is (no transform)
    assert report["craig_bampton"].status == "pass"
    imp = import_reduced_model(model)
    se = telescope_superelement
    rows = telescope_reduced_model(se, telescope_model.design).outputs
    for got, want in (
        (imp.superelement.mass, se.mass),
        (imp.superelement.stiffness, se.stiffness),
        (imp.output_rows, rows),
    ):
        assert np.max(np.abs(got - want)) <= 1e-9 * np.max(np.abs(want))
    np.testing.assert_allclose(
        imp.superelement.modal_frequencies_hz, se.modal_frequencies_hz, rtol=1e-9
    )
    assert imp.efl == pytest.approx(telescope_model.design.prescription.efl, rel=1e-12)


def test_telescope_round_trip_gives_the_same_modes_and_line_of_sight(
    telescope_op4, telescope_model, telescope_superelement, isolators
):
    design = telescope_model.design
    builtin = analysis_from_telescope(design, telescope_superelement, isolators, SETTINGS)
    imp = import_reduced_model(model_from_layout(read_layout(telescope_op4["binary"])))
    imported = analysis_from_imported(imp, isolators, SETTINGS)
    for name in isolators:
        np.testing.assert_allclose(
            imported.isolator_modes_hz(name), builtin.isolator_modes_hz(name), rtol=1e-9
        )
    # on one grid: the refined grids can differ by a point where a degenerate pair of
    # resonances is equal in one model and 1e-15 apart in the other
    b = builtin.run()
    a = imported.run(b.frequencies_hz)
    for conf in b.configurations:
        # relative to the configuration's largest LOS over the six cases (the z and rz
        # cases give none: docs/theory.md, section 9)
        scale = max(np.max(b.los_arcsec(c.name, conf)) for c in b.cases)
        for case in b.cases:
            err = np.max(np.abs(a.los_arcsec(case.name, conf) - b.los_arcsec(case.name, conf)))
            assert err <= 1e-9 * scale, (case.name, conf, err / scale)


def _hand_modes_hz(K, M):
    """The bench's coupled modes on the cubic isolator from its full matrices
    (K + E^T J^T diag(k) J E; docs/theory.md, section 3)."""
    design = note_design("cubic")
    J = design.hexapod.jacobian()
    Kt = K.copy()
    Kt[:6, :6] += J.T @ (design.stiffness[:, None] * J)
    return np.sqrt(sla.eigh(Kt, M, eigvals_only=True)) / (2 * np.pi)


def test_bench_through_op4_with_a_sensitivity_matrix_gives_the_hand_modes(tmp_path):
    b = bench_model()
    K, M, O = to_mm_t_s(b.K, b.M, b.O)
    # L_img in mm-t-s: mm of image per mm of decenter, mm per rad of tilt
    L = prescription_sensitivity(BENCH_PRESCRIPTION) * np.tile([1.0] * 3 + [1e3] * 3, 3)
    op4.write(str(tmp_path / "model.op4"), {"KAA": K, "MAA": M, "OTM": O, "LIMG": L})
    layout = write_layout(tmp_path / "bench.toml", sensitivity='matrix = "LIMG"')
    model = model_from_layout(read_layout(layout))
    report = check_reduced_model(model)
    assert report.passed, [c.message() for c in report.failures]
    np.testing.assert_allclose(model.sensitivity, prescription_sensitivity(BENCH_PRESCRIPTION))
    imp = import_reduced_model(model)
    assert imp.efl == pytest.approx(1.44, rel=1e-12)  # m f1, from a rigid rotation
    iso = {"cubic": note_design("cubic").isolator(label="cubic")}
    f = analysis_from_imported(imp, iso, SETTINGS).isolator_modes_hz("cubic")
    np.testing.assert_allclose(f, _hand_modes_hz(b.K, b.M), rtol=1e-9)


# pyyeti ships Nastran-written OP4 files of one matrix in every encoding (its tests)
NASTRAN_FILES = Path(op4.__file__).resolve().parents[1] / "tests" / "nastran_op4_data"


@pytest.mark.skipif(not NASTRAN_FILES.is_dir(), reason="pyyeti's Nastran-written OP4 files")
@pytest.mark.parametrize(
    "name",
    ["single_dense_le", "single_dense_be", "single_dense_ascii", "single_bigmat_le",
     "double_dense_be", "double_dense_ascii", "double_bigmat_le"],
)  # fmt: skip
def test_nastran_written_files_of_every_encoding_read_alike(name):
    # the same real matrix written by Nastran in single and double precision, ASCII and
    # binary, either byte order: equal to single precision (6e-8)
    reference = read_op4(NASTRAN_FILES / "double_dense_le.op4", ("RMAT",))["RMAT"]
    key = "RMATS" if name.startswith("single") else "RMAT"
    got = read_op4(NASTRAN_FILES / f"{name}.op4", (key,))[key]
    assert got.shape == reference.shape == (25, 31)
    assert np.max(np.abs(got - reference)) <= 1e-7 * np.max(np.abs(reference))


# -------------------------------------------------------------------------- bad input
@pytest.fixture
def bench_files(tmp_path):
    b = bench_model()
    K, M, O = to_mm_t_s(b.K, b.M, b.O)
    return tmp_path, {"KAA": K, "MAA": M, "OTM": O}


def _convert(folder, mats, **layout):
    op4.write(str(folder / "model.op4"), mats)
    return model_from_layout(read_layout(write_layout(folder / "layout.toml", **layout)))


def test_a_missing_matrix_names_those_in_the_file(bench_files):
    folder, mats = bench_files
    del mats["MAA"]
    with pytest.raises(InputError, match=r"MAA = 'not in the OP4 file'.*it holds: KAA, OTM"):
        _convert(folder, mats)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda m: m.update(KAA=m["KAA"][:, :-1]), r"KAA = \(18, 17\): a square matrix"),
        (lambda m: m.update(MAA=m["MAA"][:-1, :-1]), r"MAA = \(17, 17\): a 18 x 18 matrix"),
        (lambda m: m.update(OTM=m["OTM"][:-6]), r"OTM = \(12, 18\): a 18 x 18 matrix: 6 rows per"),
        (lambda m: m["KAA"].__setitem__((3, 4), np.nan), r"KAA = .1 non-finite entries.*\(4, 5\)"),
        (lambda m: m["MAA"].__setitem__((0, 0), np.inf), r"MAA = .1 non-finite entries.*inf"),
        (lambda m: m.update(KAA=m["KAA"] * (1 + 0j)), r"KAA = 'a complex matrix': a real matrix"),
    ],
)
def test_bad_matrices_are_refused_naming_them(bench_files, edit, message):
    folder, mats = bench_files
    edit(mats)
    with pytest.raises(InputError, match=message):
        _convert(folder, mats)


@pytest.mark.parametrize(
    ("layout", "message"),
    [
        ({"units": "in-lbf-s"}, r"superelement.units = 'in-lbf-s': one of SI, m-kg-s, mm-t-s"),
        ({"damping": "-0.01"}, r"superelement.modal_damping = -0.01: a damping ratio in \[0, 1\)"),
        ({"damping": "[0.01, 0.02]"}, r"modal_damping = '2 values': one number, or 12"),
        ({"extra": "cutoff_hz = 0.0"}, r"superelement.cutoff_hz = 0.0: a number > 0 Hz"),
        ({"extra": "cutoff_hz = 2e5"}, r"superelement.cutoff_hz = 200000.0: a number <= 100000 Hz"),
        ({"extra": 'cutoff_hz = "high"'}, r"superelement.cutoff_hz = 'high': a number"),
        ({"sensitivity": "matrix = 'L'\nmagnification = 4.0"}, r"either a prescription or"),
        ({"sensitivity": "separation = 250.0"}, r"sensitivity.primary_focal_length = 'missing'"),
        ({"sensitivity": "primary_focal_length = 360.0\nseparation = 400.0\nmagnification = 4.0"},
         r"sensitivity.separation = 400.0: less than primary_focal_length"),
        ({"optics": ("M1", "M2")}, r"superelement.optics = \['M1', 'M2'\]: three optics"),
    ],
)  # fmt: skip
def test_bad_layouts_are_refused_naming_the_key(bench_files, layout, message):
    folder, mats = bench_files
    with pytest.raises(InputError, match=message):
        _convert(folder, mats, **layout)


def test_a_missing_layout_key_is_refused(tmp_path):
    path = write_layout(tmp_path / "layout.toml")
    path.write_text(path.read_text().replace('mass = "MAA"\n', ""))
    with pytest.raises(InputError, match=r"superelement.mass = 'missing': a value"):
        read_layout(path)


def test_a_missing_op4_file_is_refused(tmp_path):
    layout = read_layout(write_layout(tmp_path / "layout.toml", op4="nowhere.op4"))
    with pytest.raises(InputError, match=r"superelement.op4 = .*nowhere.op4.: an existing OP4"):
        model_from_layout(layout)


def test_surfaces_through_op4_give_the_built_in_wavefront(
    tmp_path, telescope_model, telescope_superelement, isolators
):
    """The built-in telescope's mirror surfaces written as a Nastran run in mm-t-s writes
    them (rows per coordinate, points and areas in mm, the prescription in mm) and read
    through ``[superelement.surfaces]``: the mirrors' WFE under the load cases is the
    built-in path's."""
    from hexiso.optics.wfe import (
        builtin_mirrors,
        imported_mirrors,
        load_case_wavefront,
        mirror_wavefront,
    )

    se, design = telescope_superelement, telescope_model.design
    reduced = telescope_reduced_model(se, design)
    K, M, O = to_mm_t_s(se.stiffness, se.mass, reduced.outputs)
    n = K.shape[0]
    d = np.r_[[1e3] * 3, [1.0] * 3, np.full(n - 6, 1 / np.sqrt(1e-3))]  # as to_mm_t_s
    mats = {"KAA": K, "MAA": M, "OTM": O}
    tables = []
    for i, s in enumerate(reduced.surfaces):
        mats[f"SURF{i}"] = 1e3 * s.rows / d[None, :]  # mm per file coordinate
        np.savetxt(tmp_path / f"{s.name}.csv", np.column_stack([1e3 * s.coordinates,
                   1e6 * s.weights]), delimiter=",")  # fmt: skip
        v = ", ".join(f"{1e3 * x!r}" for x in s.vertex)
        tables.append(
            f'[superelement.surfaces.{s.name}]\nrows = "SURF{i}"\npoints = "{s.name}.csv"\n'
            f"vertex = [{v}]\nradius_of_curvature = {1e3 * s.radius_of_curvature!r}\n"
            f"conic = {s.conic!r}\nouter_radius = {1e3 * s.outer_radius!r}\n"
            f"pupil_sign = {s.pupil_sign!r}\n"
        )
    op4.write(str(tmp_path / "model.op4"), mats)
    layout = write_layout(tmp_path / "layout.toml", optics=("m1", "m2", "detector"))
    layout.write_text(layout.read_text() + "\n" + "\n".join(tables))
    model = model_from_layout(read_layout(layout))
    assert [s.name for s in model.surfaces] == ["primary", "secondary"]
    imp = import_reduced_model(model)
    builtin = analysis_from_telescope(design, se, isolators, SETTINGS)
    imported = analysis_from_imported(imp, isolators, SETTINGS)
    f = builtin.frequencies()
    want = load_case_wavefront(builtin, mirror_wavefront(se, builtin_mirrors(design)).pupil_rows, f)
    rows = mirror_wavefront(imp.superelement, imported_mirrors(model.surfaces)).pupil_rows
    got = load_case_wavefront(imported, rows, f)
    for conf, cases in want.items():
        for case, v in cases.items():
            assert got[conf][case]["peak_rms_wfe_m"] == pytest.approx(v["peak_rms_wfe_m"], rel=1e-8)


def test_a_surface_layout_is_checked_naming_the_key(tmp_path) -> None:
    from hexiso.errors import ConfigError

    (tmp_path / "p.csv").write_text("0,0,0,1\n1,0,0,1\n")  # two points: too few
    bad = '[superelement.surfaces.primary]\nrows = "S"\npoints = "p.csv"\nvertex = [0, 0, 0]\n'
    bad += "radius_of_curvature = 1.0\nconic = 0.0\nouter_radius = 1.0\npupil_sign = -2.0\n"
    layout = write_layout(tmp_path / "layout.toml")
    layout.write_text(layout.read_text() + "\n" + bad)
    with pytest.raises(ConfigError) as err:
        read_layout(layout)
    assert err.value.field == "superelement.surfaces.primary.points"
