"""``hexiso superelement convert`` and ``check``: output, JSON, bad input (exit 2)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hexiso.cli import main
from hexiso.core.frames import point_transport
from json_nulls import unexplained_nulls
from superelement_models import BENCH_PRESCRIPTION, bench_model, to_mm_t_s, write_layout

op4 = pytest.importorskip("pyyeti.nastran.op4", reason="the nastran extra (pyyeti)")


def _bench_mats(edit=None):
    b = bench_model()
    K, M, O = (np.array(a) for a in to_mm_t_s(b.K, b.M, b.O))
    mats = {"KAA": K, "MAA": M, "OTM": O}
    if edit is not None:
        edit(mats)
    return mats


def _files(tmp_path, edit=None, **layout):
    op4.write(str(tmp_path / "model.op4"), _bench_mats(edit))
    return write_layout(tmp_path / "layout.toml", **layout), tmp_path / "bench.h5"


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.suffix == ".h5" or ".hexiso-tmp" in p.name)


def test_convert_writes_a_checked_file_and_check_reads_it(tmp_path, capsys):
    layout, out = _files(tmp_path)
    assert main(["superelement", "convert", str(layout), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "ok    KAA: symmetric: largest asymmetry" in text
    assert "ok    KAA: six rigid-body modes with the interface free: 6 modes below" in text
    assert "warn  KAA: Craig-Bampton form: a general reduced model" in text
    assert "info  file: units: stored in SI (m, kg, s, rad); converted from mm-t-s" in text
    assert "mass 10.9 kg" in text  # bench 8 kg + M1 2.5 kg + M2 0.4 kg
    # the rigid-body modes as one bound, not as signed round-off (-3.2e-06 Hz)
    assert "free-free modes (interface free): 6 rigid-body modes (|f| < " in text
    assert f"wrote {out}" in text and out.is_file()
    assert main(["superelement", "check", str(out)]) == 0
    checked = capsys.readouterr().out
    assert "ok    /matrices/stiffness: six rigid-body modes" in checked
    assert main(["superelement", "check", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["passed"] is True and doc["source_units"] == "mm-t-s"
    assert {c["key"] for c in doc["checks"]} >= {"symmetry", "rigid_body_modes", "units"}
    assert unexplained_nulls(doc) == []  # the units information has no value: left out


def test_convert_json_names_the_file_written(tmp_path, capsys):
    layout, out = _files(tmp_path)
    assert main(["superelement", "convert", str(layout), "--out", str(out), "--json"]) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["written"] == str(out) and doc["coordinates"] == 18
    assert unexplained_nulls(doc) == []
    assert captured.err == ""


def _grounded(m):
    m["KAA"][2, 2] += 11.0  # N/mm (1.1e4 N/m): a 5 Hz spring to the ground


def _mechanism(m):
    # remove M2's 1e6 N/m z spring (tests/superelement_models.py): M2 is free along z
    b = bench_model()
    s = np.zeros(18)
    s[:6] = -point_transport(b.vertices["M2"])[2]
    s[14] = 1.0
    K, _, _ = to_mm_t_s(b.K - 1e6 * np.outer(s, s), b.M, b.O)
    m["KAA"] = K


@pytest.mark.parametrize(
    ("edit", "layout", "message"),
    [
        (None, {"extra": 'color = "red"'}, "superelement.color = 'red': a known key"),
        (None, {"units": "cm-g-s"}, "superelement.units = 'cm-g-s': one of SI, m-kg-s, mm-t-s"),
        (None, {"damping": "-0.005"}, "superelement.modal_damping = -0.005: a damping ratio"),
        (lambda m: m.pop("OTM"), {}, "OTM = 'not in the OP4 file'"),
        (lambda m: m.update(KAA=m["KAA"][:-1]), {}, "KAA = (17, 18): a square matrix"),
        (lambda m: m.update(MAA=m["MAA"][1:, 1:]), {}, "MAA = (17, 17): a 18 x 18 matrix"),
        (lambda m: m["KAA"].__setitem__((0, 0), np.nan), {}, "KAA = '1 non-finite entries"),
        (lambda m: m["MAA"].__setitem__((5, 5), np.inf), {}, "MAA = '1 non-finite entries"),
        (lambda m: m.update(OTM=m["OTM"][:13]), {}, "OTM = (13, 18): a 18 x 18 matrix"),
        (_grounded, {}, "KAA: six rigid-body modes with the interface free: 5 modes below"),
        (_mechanism, {}, "KAA: six rigid-body modes with the interface free: 7 modes below"),
    ],
)
def test_bad_input_exits_2_with_one_message_and_writes_nothing(
    tmp_path, capsys, edit, layout, message
):
    layout_path, out = _files(tmp_path, edit, **layout)
    assert main(["superelement", "convert", str(layout_path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hexiso superelement: error: ")
    assert message in err
    assert "Traceback" not in err
    assert _leftovers(tmp_path) == []


def test_a_missing_layout_key_exits_2(tmp_path, capsys):
    layout, out = _files(tmp_path)
    layout.write_text(layout.read_text().replace('output = "OTM"\n', ""))
    assert main(["superelement", "convert", str(layout), "--out", str(out)]) == 2
    assert (
        "superelement.output = 'missing': a value (this key is required)" in capsys.readouterr().err
    )
    assert _leftovers(tmp_path) == []


def test_check_of_a_failing_file_exits_2_naming_the_check(tmp_path, capsys):
    from hexiso.io.superelement import write_superelement_file
    from hexiso.optics.sensitivity import prescription_sensitivity
    from hexiso.structure.reduced import ReducedModel

    b = bench_model()
    M = b.M.copy()
    M[5, 5] += 2.0  # I_zz beyond I_xx + I_yy
    model = ReducedModel(b.K, M, b.O, b.optics, prescription_sensitivity(BENCH_PRESCRIPTION), 0.01)
    path = write_superelement_file(tmp_path / "bad.h5", model)
    assert main(["superelement", "check", str(path), "--json"]) == 2
    captured = capsys.readouterr()
    assert json.loads(captured.out)["passed"] is False
    assert "hexiso superelement: error: /matrices/mass: rigid-body mass matrix:" in captured.err
    assert "I1 + I2 >= I3 off by 0.537" in captured.err


def test_an_existing_output_needs_force(tmp_path, capsys):
    layout, out = _files(tmp_path)
    out.write_bytes(b"keep")
    assert main(["superelement", "convert", str(layout), "--out", str(out)]) == 2
    assert "pass --force to replace it" in capsys.readouterr().err
    assert out.read_bytes() == b"keep"
    assert main(["superelement", "convert", str(layout), "--out", str(out), "--force"]) == 0
    assert out.read_bytes()[:4] == b"\x89HDF"


def test_check_of_a_missing_file_exits_2(tmp_path, capsys):
    assert main(["superelement", "check", str(tmp_path / "none.h5")]) == 2
    assert "an existing superelement file (not found)" in capsys.readouterr().err


def test_telescope_export_writes_a_checked_superelement_file(tmp_path) -> None:
    """``hexiso telescope --export FILE.h5`` writes the built-in telescope's superelement;
    it reads back with the telescope's rigid-body mass and passes every check."""
    import contextlib
    import io as _io

    from hexiso.cli import main as _main
    from hexiso.io.superelement import read_superelement_file

    path = tmp_path / "tel.h5"
    argv = ["telescope", "--mesh-size", "250", "--modes", "3", "--json", "--export", str(path)]
    out = _io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(_io.StringIO()):
        _main(argv)
    tel = json.loads(out.getvalue())
    imported = read_superelement_file(path)
    pl = imported.superelement.to_payload()
    assert pl.mass == pytest.approx(tel["mass"], rel=1e-9)
    assert np.allclose(pl.center_of_mass, tel["center_of_mass"], atol=1e-9)
    # (products of inertia: round-off of the reduction, about 1e-12 kg m^2 with PARDISO,
    # against principal moments of 0.19 kg m^2)
    assert np.allclose(pl.inertia, tel["inertia"], rtol=1e-8, atol=1e-10)
    # an existing file is kept without --force
    err = _io.StringIO()
    with contextlib.redirect_stdout(_io.StringIO()), contextlib.redirect_stderr(err):
        assert _main(argv) == 2
    assert "--export" in err.getvalue()


# ---------------------------------------------------------------- layouts the model refutes
def _with_limg(m):
    # the sensitivity as a matrix in mm-t-s (mm per mm, mm per rad): no prescription bounds
    from hexiso.optics.sensitivity import prescription_sensitivity

    m["LIMG"] = prescription_sensitivity(BENCH_PRESCRIPTION) * np.tile([1.0] * 3 + [1e3] * 3, 3)


def _si_file(m):
    # the bench written in SI (tests/superelement_models.py, bench_model)
    from hexiso.optics.sensitivity import prescription_sensitivity

    b = bench_model()
    m.update(KAA=b.K, MAA=b.M, OTM=b.O, LIMG=prescription_sensitivity(BENCH_PRESCRIPTION))


def _rows_swapped(m):
    m["OTM"] = np.vstack([m["OTM"][6:12], m["OTM"][0:6], m["OTM"][12:18]])  # M2's rows first


LIMG = 'matrix = "LIMG"'


@pytest.mark.parametrize(
    ("edit", "layout", "message"),
    [
        # an mm-t-s file declared SI: 0.0109 kg, M2 450 m away, stiffer than diamond
        (_with_limg, {"units": "SI", "sensitivity": LIMG},
         "superelement.units = 'SI': a unit system in which the model is physically "
         "possible: read as SI (mass 0.0109 kg, "),
        # the same with the prescription: 360 m is beyond its bounds, 360 mm is not
        (None, {"units": "SI"},
         "superelement.units = 'SI': the unit system of the file: "
         "superelement.sensitivity.primary_focal_length = 360.0 is 360 m read as SI"),
        # an SI file declared mm-t-s: denser than osmium
        (_si_file, {"sensitivity": LIMG},
         "superelement.units = 'mm-t-s': a unit system in which the model is physically "
         "possible: read as mm-t-s (mass 1.09e+04 kg, "),
        (_rows_swapped, {},
         "superelement.optics = ['M1', 'M2', 'detector']: the optics in the order of the "
         "output rows: the optics ['M1', 'M2', 'detector'] are read as M1 the primary, M2 the "
         "secondary, detector the focal plane, but the output rows' lever arms fit the "
         "prescription's vertices in the order ['M2', 'M1', 'detector']"),
        # the bench's highest fixed-interface mode is M2's 252 Hz (z)
        (None, {"extra": "cutoff_hz = 200.0"},
         "superelement.cutoff_hz = 200.0: a cut-off at or above every fixed-interface mode "
         "of the model (the highest is 251.6"),
    ],
)  # fmt: skip
def test_a_layout_the_model_refutes_exits_2_naming_the_key(tmp_path, capsys, edit, layout, message):
    layout_path, out = _files(tmp_path, edit, **layout)
    assert main(["superelement", "convert", str(layout_path), "--out", str(out)]) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith(f"hexiso superelement: error: {message}"), captured.err
    assert captured.err.count("\n") == 1 and captured.out == ""
    assert _leftovers(tmp_path) == []


def test_the_mm_t_s_message_names_where_the_model_reads(tmp_path, capsys):
    layout_path, out = _files(tmp_path, _with_limg, units="SI", sensitivity=LIMG)
    assert main(["superelement", "convert", str(layout_path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "above the sound speed of diamond" in err and "optic M2 450 m" in err
    assert "the model reads as mm-t-s (mass 10.9 kg, radius of gyration 0.319 m" in err


def test_the_sensitivity_matrix_layout_in_its_units_passes(tmp_path, capsys):
    layout_path, out = _files(tmp_path, _with_limg, sensitivity=LIMG)
    assert main(["superelement", "convert", str(layout_path), "--out", str(out)]) == 0
    layout_path, out = _files(tmp_path, _si_file, units="SI", sensitivity=LIMG)
    assert main(["superelement", "convert", str(layout_path), "--out", str(out), "--force"]) == 0


def test_convert_and_check_give_the_fixed_interface_modes(tmp_path, capsys):
    from hexiso.core.frames import rigid_mass_matrix

    layout, out = _files(tmp_path)
    assert main(["superelement", "convert", str(layout), "--out", str(out), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    modes = doc["fixed_interface_modes"]
    assert modes["directions"] == ["x", "y", "z", "rx", "ry", "rz"]
    em = np.array(modes["effective_mass"])
    assert em.shape == (12, 6)
    # every mode kept: the effective masses add up to the mirrors' rigid-body mass about
    # O_P (the bench body moves with the interface), from tests/superelement_models.py
    mirrors = rigid_mass_matrix(2.5, [0, 0, 0.18], np.diag([0.02, 0.02, 0.035]))
    mirrors += rigid_mass_matrix(0.4, [0, 0, 0.46], np.diag([1e-3, 1e-3, 1.5e-3]))
    np.testing.assert_allclose(em.sum(0), np.diag(mirrors), rtol=1e-9)
    cum = np.array(modes["cumulative_percent"])
    assert cum[-1, 0] == pytest.approx(100 * 2.9 / 10.9, rel=1e-9)
    free = doc["free_free_modes"]
    assert free["rigid_body_modes"] == 6 and 0 <= free["rigid_body_bound_hz"] < 1e-3
    assert len(free["elastic_hz"]) == 12 and min(free["elastic_hz"]) > 70  # 71.0 Hz first
    assert unexplained_nulls(doc) == []
    assert main(["superelement", "check", str(out)]) == 0
    text = capsys.readouterr().out
    assert "fixed-interface modes (interface clamped): 12; modal effective mass" in text
    assert "free-free modes (interface free): 6 rigid-body modes (|f| < " in text
    # the free-free line shows no signed round-off of the rigid-body modes
    free = next(line for line in text.splitlines() if line.startswith("free-free"))
    assert "-" not in free.split("then", 1)[1]
    # M2 alone along z: the last mode, 0.4 kg of 10.9 (3.67 %)
    last = next(line for line in text.splitlines() if line.strip().startswith("12 "))
    assert "0.4" in last.split()[4]


def test_the_cutoff_is_carried_to_the_file_and_to_the_jitter_band(tmp_path, capsys):
    from hexiso.errors import InputError
    from hexiso.io.superelement import read_superelement_file
    from hexiso.isolator.note import note_design
    from hexiso.optics.imported import analysis_from_imported
    from hexiso.optics.jitter import JitterSettings

    layout, out = _files(tmp_path, extra="cutoff_hz = 300.0")
    assert main(["superelement", "convert", str(layout), "--out", str(out)]) == 0
    imported = read_superelement_file(out)
    assert imported.cutoff_hz == 300.0 and imported.superelement.cutoff_hz == 300.0
    iso = {"cubic": note_design("cubic").isolator(label="cubic")}
    # fmax at most half the cut-off (hexiso.optics.jitter.jitter_analysis)
    with pytest.raises(InputError, match=r"jitter.fmax_hz = 1000.0: at most half .*150 Hz"):
        analysis_from_imported(imported, iso, JitterSettings(fmax_hz=1000.0, points=50))
    analysis_from_imported(imported, iso, JitterSettings(fmax_hz=150.0, points=50))
    # a file without the attribute reads as before: no cut-off, no limit
    import h5py

    with h5py.File(out, "r+") as f:
        del f.attrs["cutoff_hz"]
    assert read_superelement_file(out).cutoff_hz == 0.0


def test_an_unlikely_model_passes_with_a_units_warning(tmp_path, capsys):
    import warnings

    def light(m):
        m["MAA"] = m["MAA"] / 200  # 0.0545 kg: unlikely, not impossible

    layout, out = _files(tmp_path, light)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(["superelement", "convert", str(layout), "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "warn  file: units: stored in SI" in captured.out
    assert "the model is unlikely: envelope density 0.529 kg/m^3" in captured.out
    assert captured.err == "" and out.is_file()
