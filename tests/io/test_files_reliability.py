"""Hostile files: each is refused with one line naming the key, nothing else is changed.

- superelement files (HDF5) whose datasets are soft or external links, a loop of links,
  a virtual dataset or data stored in another file: refused by every reader of the
  package (``hexiso superelement check``, ``hexiso jitter --superelement``,
  ``[payload] superelement``), exit 2, one line;
- layout files with keys beyond their physical bounds (a point 1e300 m away, ...), or two
  matrix keys naming the same matrix: refused at reading, one line; OP4 entries that
  leave the float range when converted to SI, one line;
- a model that fails several checks: one error line (the first failure and the count of
  the others);
- targets files of model updating with targets beyond their bounds: refused at reading,
  before any FE work; a fit that does not converge says which targets it missed;
- a model cache folder another user could have written to: not used, one line.

Valid files give what they gave before these checks: the bench layout's ``convert`` and
``check`` (``--json``) against the values this version's predecessor printed.
"""

from __future__ import annotations

import json
import os
import stat
import warnings
from pathlib import Path

import numpy as np
import pytest

from hexiso.cli import main
from hexiso.infra.cache import CACHE_ENV, ModelCache
from superelement_models import bench_model, bench_reduced_model, to_mm_t_s, write_layout

op4 = pytest.importorskip("pyyeti.nastran.op4", reason="the nastran extra (pyyeti)")
h5py = pytest.importorskip("h5py")


def _run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """Run the command with every warning an error; (status, stdout, stderr)."""
    capsys.readouterr()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        status = main(argv)
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _one_error_line(err: str, command: str, start: str) -> None:
    """stderr is exactly one line, ``hexiso COMMAND: error: START...``, no traceback."""
    assert err.count("\n") == 1 and err.endswith("\n"), err
    assert err.startswith(f"hexiso {command}: error: {start}"), err
    assert "Traceback" not in err and "Warning" not in err


def _listing(folder: Path) -> dict[str, float]:
    return {str(p.relative_to(folder)): p.stat().st_mtime for p in folder.rglob("*")}


# ---------------------------------------------------------------------- HDF5 links
def _good_file(path: Path) -> Path:
    from hexiso.io.superelement import write_superelement_file

    return write_superelement_file(path, bench_reduced_model())


def _external_to_a_valid_matrix(f, folder: Path) -> None:
    # the other file holds the right stiffness: followed, the checks would pass
    with h5py.File(folder / "other.h5", "w") as g:
        g["K"] = f["matrices/stiffness"][()]
    del f["matrices/stiffness"]
    f["matrices/stiffness"] = h5py.ExternalLink("other.h5", "/K")


def _external_dangling(f, folder: Path) -> None:
    del f["matrices/stiffness"]
    f["matrices/stiffness"] = h5py.ExternalLink("nowhere.h5", "/K")


def _soft_loop(f, folder: Path) -> None:
    del f["matrices/stiffness"]
    f["matrices/stiffness"] = h5py.SoftLink("/matrices/again")
    f["matrices/again"] = h5py.SoftLink("/matrices/stiffness")


def _soft_to_a_valid_matrix(f, folder: Path) -> None:
    f["elsewhere"] = f["matrices/stiffness"][()]
    del f["matrices/stiffness"]
    f["matrices/stiffness"] = h5py.SoftLink("/elsewhere")


def _external_group(f, folder: Path) -> None:
    # the whole group "matrices" in another file
    with h5py.File(folder / "other.h5", "w") as g:
        f.copy("matrices", g)
    del f["matrices"]
    f["matrices"] = h5py.ExternalLink("other.h5", "/matrices")


def _virtual(f, folder: Path) -> None:
    K = f["matrices/stiffness"][()]
    with h5py.File(folder / "other.h5", "w") as g:
        g["K"] = K
    layout = h5py.VirtualLayout(shape=K.shape, dtype=float)
    layout[:] = h5py.VirtualSource(str(folder / "other.h5"), "K", shape=K.shape)
    del f["matrices/stiffness"]
    f.create_virtual_dataset("matrices/stiffness", layout)


def _external_storage(f, folder: Path) -> None:
    K = f["matrices/stiffness"][()]
    raw = folder / "k.bin"
    K.astype("<f8").tofile(raw)
    del f["matrices/stiffness"]
    f.create_dataset("matrices/stiffness", K.shape, "<f8", external=[(str(raw), 0, K.nbytes)])


LINKS = {
    "external link": (_external_to_a_valid_matrix, "'an external link to other.h5:/K'"),
    "dangling external link": (_external_dangling, "'an external link to nowhere.h5:/K'"),
    "soft-link loop": (_soft_loop, "'a soft link to /matrices/again'"),
    "soft link": (_soft_to_a_valid_matrix, "'a soft link to /elsewhere'"),
    "external group": (_external_group, "'an external link to other.h5:/matrices'"),
    "virtual dataset": (_virtual, "'a virtual dataset'"),
    "external storage": (_external_storage, "'a dataset stored in another file'"),
}


@pytest.fixture(params=sorted(LINKS))
def linked(request, tmp_path: Path) -> tuple[Path, str]:
    """A superelement file with one link (or foreign storage) and the expected start of
    its message."""
    edit, shown = LINKS[request.param]
    path = _good_file(tmp_path / "model.h5")
    with h5py.File(path, "a") as f:
        edit(f, tmp_path)
    name = "/matrices" if request.param == "external group" else "/matrices/stiffness"
    return path, f"{name} = {shown}: "


def test_check_refuses_links_with_one_line(linked, capsys) -> None:
    path, start = linked
    before = _listing(path.parent)
    status, out, err = _run(["superelement", "check", str(path)], capsys)
    assert status == 2 and out == ""
    _one_error_line(err, "superelement", start)
    assert "soft and external links are refused" in err
    assert _listing(path.parent) == before


def test_every_reader_refuses_links(linked, tmp_path: Path, capsys) -> None:
    path, start = linked
    design = tmp_path / "design.toml"
    design.write_text(
        Path(__file__).resolve().parents[2].joinpath("examples", "cubic_hexapod.toml")
        .read_text()
        .split("[payload]")[0]
        + f'[payload]\nsuperelement = "{path.name}"\n'
    )  # fmt: skip
    for argv, command in [
        (["modes", str(design)], "modes"),
        (["jitter", "--superelement", str(path), "--json"], "jitter"),
    ]:
        status, out, err = _run(argv, capsys)
        assert status == 2 and out == "", argv
        _one_error_line(err, command, start)


def test_a_valid_file_still_reads(tmp_path: Path, capsys) -> None:
    path = _good_file(tmp_path / "model.h5")
    status, out, err = _run(["superelement", "check", str(path), "--json"], capsys)
    assert status == 0 and err == ""
    assert json.loads(out)["passed"] is True


# ---------------------------------------------------------------------- layout bounds
def _bench_op4(folder: Path, edit=None) -> None:
    b = bench_model()
    K, M, O = (np.array(a) for a in to_mm_t_s(b.K, b.M, b.O))
    mats = {"KAA": K, "MAA": M, "OTM": O}
    if edit is not None:
        edit(mats)
    op4.write(str(folder / "model.op4"), mats)


def _layout(folder: Path, replace: dict[str, str] | None = None, **kw: str) -> Path:
    path = write_layout(folder / "layout.toml", **kw)
    text = path.read_text()
    for old, new in (replace or {}).items():
        assert old in text
        text = text.replace(old, new)
    path.write_text(text)
    return path


POINT = "interface_point = [0.0, 0.0, 0.0]"
F1 = "primary_focal_length = 360.0"

LAYOUTS = [
    # (layout edits, the key, the start of what is accepted)
    (
        {"replace": {POINT: "interface_point = [1e300, 0.0, 0.0]"}},
        "superelement.interface_point = [1e+300, 0.0, 0.0]",
        "coordinates within +-100000 mm (100 m",
    ),
    (
        {
            "replace": {POINT: "interface_point = [0.0, -101.0, 0.0]"},
            "units": "SI",
            "sensitivity": "primary_focal_length = 0.36\nseparation = 0.25\nmagnification = 4.0",
        },
        "superelement.interface_point = [0.0, -101.0, 0.0]",
        "coordinates within +-100 m (100 m",
    ),
    (
        {"replace": {F1: "primary_focal_length = 1e300"}},
        "superelement.sensitivity.primary_focal_length = 1e+300",
        "a number <= 100000 mm (at least 1 mm, below any telescope's; at most 100 m",
    ),
    (
        {"replace": {F1: "primary_focal_length = 1e-300"}},
        "superelement.sensitivity.primary_focal_length = 1e-300",
        "a number >= 1 mm and <= 100000 mm (at least 1 mm",
    ),
    (
        {"replace": {"separation = 250.0": "separation = 2e5"}},
        "superelement.sensitivity.separation = 200000.0",
        "a number <= 100000 mm",
    ),
    (
        {"replace": {"magnification = 4.0": "magnification = 1e9"}},
        "superelement.sensitivity.magnification = 1000000000.0",
        "a number <= 1000",
    ),
    (
        {"damping": "1.0"},
        "superelement.modal_damping = 1.0",
        "a damping ratio in [0, 1) (fraction of critical: at 1 a mode is critically damped",
    ),
    (
        {"damping": "[0.01, 1.5]"},
        "superelement.modal_damping[2] = 1.5",
        "a damping ratio in [0, 1)",
    ),
    (
        {"replace": {'stiffness = "KAA"': 'stiffness = "KAA_MATRIX"'}},
        "superelement.stiffness = 'KAA_MATRIX'",
        "a matrix name of the OP4 file: 1 to 8 characters",
    ),
    (
        {"optics": tuple(f"S{i}" for i in range(1001)), "sensitivity": 'matrix = "LIMG"'},
        "superelement.optics = '1001 names'",
        "at most 1000 optics",
    ),
    (
        {"op4": " "},
        "superelement.op4 = ' '",
        "the path of an OP4 file",
    ),
    # two keys, one matrix: refused naming both
    (
        {"replace": {'mass = "MAA"': 'mass = "KAA"'}},
        "superelement.mass = 'KAA'",
        "a matrix other than superelement.stiffness = 'KAA'",
    ),
    (
        {"replace": {'output = "OTM"': 'output = "kaa"'}},
        "superelement.output = 'kaa'",
        "a matrix other than superelement.stiffness = 'KAA'",
    ),
    (
        {"sensitivity": 'matrix = "MAA"'},
        "superelement.sensitivity.matrix = 'MAA'",
        "a matrix other than superelement.mass = 'MAA'",
    ),
]


@pytest.mark.parametrize(("layout", "key", "accepted"), LAYOUTS)
def test_layout_bounds_refused_at_reading(tmp_path: Path, capsys, layout, key, accepted) -> None:
    _bench_op4(tmp_path)
    path = _layout(tmp_path, **layout)
    before = _listing(tmp_path)
    out_file = tmp_path / "bench.h5"
    status, out, err = _run(["superelement", "convert", str(path), "--out", str(out_file)], capsys)
    assert status == 2 and out == ""
    _one_error_line(err, "superelement", f"{key}: {accepted}")
    assert _listing(tmp_path) == before and not out_file.exists()


def test_op4_entries_that_overflow_in_si_are_refused(tmp_path: Path, capsys) -> None:
    # 1e307 N/mm is 1e310 N/m: beyond the float range once converted
    _bench_op4(tmp_path, lambda m: m["KAA"].__setitem__((0, 0), 1e307))
    path = _layout(tmp_path)
    out_file = tmp_path / "bench.h5"
    status, out, err = _run(["superelement", "convert", str(path), "--out", str(out_file)], capsys)
    assert status == 2 and out == "" and not out_file.exists()
    _one_error_line(err, "superelement", "KAA = '1 entries beyond the float range in SI")


def test_layout_bounds_name_both_keys_in_python(tmp_path: Path) -> None:
    from hexiso.errors import ConfigError
    from hexiso.io.nastran import read_layout

    path = _layout(tmp_path, replace={'mass = "MAA"': 'mass = "KAA"'})
    with pytest.raises(ConfigError) as err:
        read_layout(path)
    assert err.value.field == "superelement.mass"
    assert "superelement.stiffness" in err.value.accepted


# ---------------------------------------------------------------------- one-line failures
def _rows_off(m: dict) -> None:
    m["OTM"][0:3] *= 2.0  # M1's translation rows doubled: no rigid motion of the interface


def _rows_off_and_grounded(m: dict) -> None:
    _rows_off(m)
    m["KAA"][2, 2] += 11.0  # N/mm: a 5 Hz spring to the ground


#: The sensitivity of a layout with a prescription, named by its keys (before: the table
#: alone, ``superelement.sensitivity``).
SENSITIVITY_LABEL = "superelement.sensitivity (primary_focal_length, separation, magnification)"


@pytest.mark.parametrize(
    ("edit", "tail"),
    [
        (_rows_off, f"; 1 more failed check: {SENSITIVITY_LABEL} line_of_sight_rigid_body"),
        (
            _rows_off_and_grounded,
            f"; 2 more failed checks: OTM outputs_rigid_body, {SENSITIVITY_LABEL} "
            "line_of_sight_rigid_body",
        ),
    ],
)
def test_failed_checks_are_one_line(tmp_path: Path, capsys, edit, tail) -> None:
    _bench_op4(tmp_path, edit)
    path = _layout(tmp_path)
    out_file = tmp_path / "bench.h5"
    status, out, err = _run(["superelement", "convert", str(path), "--out", str(out_file)], capsys)
    assert status == 2 and "FAIL" in out  # the report lists every check
    first = "KAA: six rigid-body modes" if edit is _rows_off_and_grounded else "OTM: optics"
    _one_error_line(err, "superelement", first)
    assert err.rstrip("\n").endswith(tail), err
    assert not out_file.exists()
    status, out, err = _run(
        ["superelement", "convert", str(path), "--out", str(out_file), "--json"], capsys
    )
    assert status == 2 and json.loads(out)["passed"] is False
    _one_error_line(err, "superelement", first)


def test_check_of_a_failing_file_is_one_line(tmp_path: Path, capsys) -> None:
    from hexiso.io.superelement import write_superelement_file

    b = bench_model()
    O = b.O.copy()
    O[0:3] *= 2.0
    path = write_superelement_file(tmp_path / "bad.h5", bench_reduced_model(outputs=O))
    status, out, err = _run(["superelement", "check", str(path)], capsys)
    assert status == 2 and "FAIL  /optics/rows" in out
    _one_error_line(err, "superelement", "/optics/rows: optics follow")
    assert "; 1 more failed check: /sensitivity/matrix line_of_sight_rigid_body" in err


# ---------------------------------------------------------------------- valid: as before
#: What ``hexiso superelement convert --json`` printed for the bench layout (damping
#: 0.01 to 0.02) before the bounds and the link policy: the checks, the mass
#: properties, the free-free frequencies above the rigid-body modes, the EFL.
BEFORE = {
    "checks": [
        ("symmetry", "KAA", "pass"),
        ("symmetry", "MAA", "pass"),
        ("mass_positive_definite", "MAA", "pass"),
        ("stiffness_positive_semidefinite", "KAA", "pass"),
        ("rigid_body_modes", "KAA", "pass"),
        ("rigid_body_mass", "MAA", "pass"),
        ("outputs_rigid_body", "OTM", "pass"),
        ("line_of_sight_rigid_body", SENSITIVITY_LABEL, "pass"),
        ("craig_bampton", "KAA", "warn"),
        ("units", "file", "info"),
    ],
    "mass_kg": 10.9,
    "center_of_mass_m": [0.007339449541284403, -0.014678899082568806, 0.14623853211009177],
    "principal_inertias_kg_m2": [0.34409432098410253, 0.37392982852639783, 0.3880758504894999],
    "elastic_hz": [
        70.96288983786505, 71.08436251467727, 79.73435221913303, 85.83903752619507,
        85.91045347804176, 92.13744834538974, 163.39585070786526, 163.52155840794052,
        203.94957877000493, 205.61189816513306, 243.83043512702193, 271.7172300916862,
    ],
    "efl_m": 1.4400000000000008,
    "craig_bampton_modal_mass": 1.5000000000000004,
}  # fmt: skip
FILE_LABELS = {
    "KAA": "/matrices/stiffness",
    "MAA": "/matrices/mass",
    "OTM": "/optics/rows",
    SENSITIVITY_LABEL: "/sensitivity/matrix",
    "file": "file",
}


def _compare_with_before(doc: dict, labels: dict[str, str] | None = None) -> None:
    name = labels or {k: k for k in FILE_LABELS}
    assert doc["passed"] is True and doc["coordinates"] == 18
    assert [(c["key"], c["matrix"], c["status"]) for c in doc["checks"]] == [
        (k, name[m], s) for k, m, s in BEFORE["checks"]
    ]
    by = {c["key"]: c for c in doc["checks"]}
    mass = by["rigid_body_mass"]["details"]
    assert mass["mass_kg"] == pytest.approx(BEFORE["mass_kg"], rel=1e-12)
    assert mass["center_of_mass_m"] == pytest.approx(BEFORE["center_of_mass_m"], rel=1e-10)
    assert mass["principal_inertias_kg_m2"] == pytest.approx(
        BEFORE["principal_inertias_kg_m2"], rel=1e-10
    )
    free = by["rigid_body_modes"]["details"]["free_frequencies_hz"]
    assert free[6:] == pytest.approx(BEFORE["elastic_hz"], rel=1e-9)
    assert by["line_of_sight_rigid_body"]["details"]["efl_m"] == pytest.approx(1.44, rel=1e-12)
    assert by["craig_bampton"]["value"] == pytest.approx(1.5, rel=1e-12)


def test_valid_bench_layout_gives_what_it_gave_before(tmp_path: Path, capsys) -> None:
    _bench_op4(tmp_path)
    damping = "[" + ", ".join(f"{x:.4f}" for x in np.linspace(0.01, 0.02, 12)) + "]"
    path = _layout(tmp_path, damping=damping)
    out_file = tmp_path / "bench.h5"
    argv = ["superelement", "convert", str(path), "--out", str(out_file), "--json"]
    status, out, err = _run(argv, capsys)
    assert status == 0 and err == ""
    converted = json.loads(out)
    assert converted["written"] == str(out_file)
    _compare_with_before(converted)
    status, out, err = _run(["superelement", "check", str(out_file), "--json"], capsys)
    assert status == 0 and err == ""
    checked = json.loads(out)
    _compare_with_before(checked, FILE_LABELS)
    # the file's checks are the layout's, value for value
    values = [[c["value"] for c in d["checks"][:-1]] for d in (checked, converted)]
    assert values[0] == pytest.approx(values[1], rel=1e-9, abs=1e-12)


# ---------------------------------------------------------------------- targets bounds
TARGETS = """
[telescope]
variant = "parametric"

[tune]
mesh_size_mm = 150
{tune}
[tune.parameters]
electronics_box_mass_kg = [1.0, 3.0]

[tune.targets]
{targets}
{modes}
"""
MASS = "mass_kg = {value = 14.2, tolerance = 0.01, relative = true}"
FRAME = '[[tune.modes]]\npart = "support_frame"\nfrequency_hz = 285.0\ntolerance = 0.01\n'


def _targets(folder: Path, targets: str = MASS, modes: str = "", tune: str = "") -> Path:
    path = folder / "targets.toml"
    path.write_text(TARGETS.format(targets=targets, modes=modes, tune=tune))
    return path


@pytest.fixture
def no_fe_work(monkeypatch: pytest.MonkeyPatch) -> None:
    """Building a telescope or starting the fit fails the test: bounds are checked first."""

    def refuse(*args: object, **kwargs: object) -> None:
        pytest.fail("FE work started before the targets file was checked")

    import hexiso.telescope.model
    import hexiso.telescope.tuning

    monkeypatch.setattr(hexiso.telescope.model, "build_telescope", refuse)
    monkeypatch.setattr(hexiso.telescope.tuning, "tune", refuse)


TUNE_CASES = [
    # (file parts, the key, the start of what is accepted)
    (
        {"targets": "mass_kg = {value = -14.0, tolerance = 0.01, relative = true}"},
        "tune.targets.mass_kg.value = -14.0",
        "a number >= 0.001 kg and <= 1000 kg (from 1 g to 1000 kg",
    ),
    (
        {"targets": "mass_kg = {value = 1e300, tolerance = 0.01, relative = true}"},
        "tune.targets.mass_kg.value = 1e+300",
        "a number <= 1000 kg",
    ),
    (
        {"targets": "com_height_mm = {value = 1e300, tolerance = 0.3}"},
        "tune.targets.com_height_mm.value = 1e+300",
        "a number <= 10000 mm (within +-10000 mm: the CoM lies within the telescope",
    ),
    (
        {"targets": "center_of_mass_mm = {value = [0, -2e4, 36], tolerance = 0.3}"},
        "tune.targets.center_of_mass_mm.value = -20000.0",
        "a number >= -10000 mm",
    ),
    (
        {"targets": "inertia_xx_kgm2 = {value = -0.2, tolerance = 0.01, relative = true}"},
        "tune.targets.inertia_xx_kgm2.value = -0.2",
        "a number >= 1e-09 kg m^2 and <= 100000 kg m^2",
    ),
    (
        {"targets": "inertia_kgm2 = {value = [0.1, 0.1, 0.3], tolerance = 0.01}"},
        "tune.targets.inertia_kgm2 = 0.3",
        "at most the sum of the other two (0.2 kg m^2)",
    ),
    (
        {"targets": "mass_kg = {value = 14.2, tolerance = 1e-300}"},
        "tune.targets.mass_kg.tolerance = 1e-300",
        "a number >= 1e-06 kg and <= 1000 kg",
    ),
    (
        {"targets": "mass_kg = {value = 14.2, tolerance = 2.0, relative = true}"},
        "tune.targets.mass_kg.tolerance = 2.0",
        "a number <= 1 (a fraction of the value, from 1e-6",
    ),
    (
        {"targets": MASS + "\ncom_height_mm = {value = 36, tolerance = 0.3}\n"
         "center_of_mass_mm = {value = [0, 0, 36], tolerance = 0.3}"},
        "tune.targets.center_of_mass_mm = 'com_z'",
        "a target no other one fixes (tune.targets.com_height_mm fixes the same)",
    ),
    (
        {"targets": "inertia_kgm2 = {value = [0.2, 0.2, 0.2], tolerance = 0.01}\n"
         "inertia_xx_kgm2 = {value = 0.2, tolerance = 0.01}"},
        "tune.targets.inertia_xx_kgm2 = 'inertia_xx'",
        "a target no other one fixes (tune.targets.inertia_kgm2 fixes the same)",
    ),
    (
        {"modes": FRAME.replace("285.0", "1e300")},
        "tune.modes[1].frequency_hz = 1e+300",
        "a number <= 100000 Hz (from 1 uHz to 100 kHz",
    ),
    (
        {"modes": FRAME.replace("285.0", "0.0")},
        "tune.modes[1].frequency_hz = 0.0",
        "a number >= 1e-06 Hz",
    ),
    (
        {"modes": FRAME.replace("tolerance = 0.01", "tolerance = 1e6")},
        "tune.modes[1].tolerance = 1000000.0",
        "a number <= 100000 Hz",
    ),
    (
        {"modes": FRAME + FRAME.replace("285.0", "300.0")},
        "tune.modes[2] = {'part': 'support_frame'}",
        "a target no other one fixes (tune.modes[1] fixes the same)",
    ),
    (
        {"modes": '[[tune.modes]]\nmode = 61\nfrequency_hz = 285.0\ntolerance = 1.0\n'},
        "tune.modes[1].mode = 61",
        "an integer from 1 to 60 (the clamped modes a fit searches)",
    ),
    (
        {"tune": "max_iterations = 5000"},
        "tune.max_iterations = 5000",
        "an integer from 1 to 1000 (each evaluation builds an FE model",
    ),
]  # fmt: skip


@pytest.mark.parametrize(("parts", "key", "accepted"), TUNE_CASES)
def test_targets_bounds_refused_before_fe_work(
    tmp_path: Path, capsys, no_fe_work, parts, key, accepted
) -> None:
    path = _targets(tmp_path, **parts)
    out_file = tmp_path / "tuned.toml"
    before = _listing(tmp_path)
    argv = ["telescope", "--tune", str(path), "--out", str(out_file)]
    status, out, err = _run(argv, capsys)
    assert status == 2 and out == ""
    _one_error_line(err, "telescope", f"{key}: {accepted}")
    assert _listing(tmp_path) == before


def test_the_example_targets_are_within_their_bounds() -> None:
    from hexiso.io.tuning import load_tune_spec

    example = Path(__file__).resolve().parents[2] / "examples" / "tuning" / "note.toml"
    assert len(load_tune_spec(example).targets) == 8


def test_a_fit_that_does_not_converge_names_its_targets(tmp_path: Path, capsys) -> None:
    # 10 kg needs a negative electronics box (the telescope is 14.3 kg at this mesh):
    # within every bound, and out of the parameter's reach
    path = _targets(
        tmp_path,
        targets="mass_kg = {value = 10.0, tolerance = 0.01, relative = true}",
        tune="max_iterations = 2",
    )
    status, out, err = _run(["telescope", "--tune", str(path), "--json"], capsys)
    assert status == 1
    doc = json.loads(out)
    assert doc["all_within"] is False
    assert err.count("\n") == 1, err
    assert err.startswith(
        "hexiso telescope: the fit did not converge: 1 of 1 targets outside their tolerance: mass "
    ), err
    assert "against 10 +- 0.1" in err and "(the solver stopped after" in err


# ---------------------------------------------------------------------- cache folder
KEY = {"what": "a planted entry", "n": 1}


def _planted(folder: Path) -> None:
    """An entry written while the folder was private: it passes every check of its own."""
    assert ModelCache(folder).put("thing", KEY, {"x": np.arange(3.0)})


def test_a_cache_folder_others_may_write_is_not_used(tmp_path: Path) -> None:
    folder = tmp_path / "shared"
    folder.mkdir(mode=0o700)
    _planted(folder)
    folder.chmod(0o777)
    before = _listing(folder)
    notes: list[str] = []
    cache = ModelCache(folder, notify=notes.append)
    assert cache.get("thing", KEY) is None  # not read, though it would pass
    assert not cache.enabled and cache.entries() == []
    assert not cache.put("thing", {"other": 2}, {"x": np.zeros(2)})
    assert cache.clear() == (0, 0)
    assert len(notes) == 1, notes
    assert notes[0].startswith(f"cache: {folder} is not used: group or others may write to it")
    assert "(mode 0777)" in notes[0] and "\n" not in notes[0]
    assert _listing(folder) == before  # nothing read, removed or written


@pytest.mark.skipif(
    not hasattr(os, "geteuid") or os.geteuid() != 0, reason="chown needs root"
)  # fmt: skip
def test_a_cache_folder_of_another_user_is_not_used(tmp_path: Path) -> None:
    folder = tmp_path / "theirs"
    folder.mkdir(mode=0o700)
    _planted(folder)
    os.chown(folder, 65534, -1)
    notes: list[str] = []
    cache = ModelCache(folder, notify=notes.append)
    assert cache.get("thing", KEY) is None and not cache.enabled
    assert notes == [
        f"cache: {folder} is not used: it belongs to another user (uid 65534), and an entry "
        "in it could be another user's; going on without the cache (it needs a folder of "
        "your own that only you may write to)"
    ]
    # an entry of another user's in a folder of one's own is rejected
    os.chown(folder, 0, -1)
    entry = next((folder / "thing").iterdir())
    os.chown(entry, 65534, -1)
    notes.clear()
    cache = ModelCache(folder, notify=notes.append)
    assert cache.get("thing", KEY) is None
    assert len(notes) == 1 and "written by another user (uid 65534)" in notes[0]


def test_the_default_cache_folder_is_created_private(tmp_path: Path, monkeypatch) -> None:
    root = tmp_path / "home" / "cache" / "hexiso"
    monkeypatch.setenv(CACHE_ENV, str(root))
    old = os.umask(0o002)  # a group-writable umask, common for users with their own group
    try:
        cache = ModelCache.default()
        assert cache.put("thing", KEY, {"x": np.arange(3.0)})
    finally:
        os.umask(old)
    for folder in (root, root / "thing", *(root / "thing").iterdir()):
        assert stat.S_IMODE(folder.stat().st_mode) == 0o700, folder
    assert ModelCache(root).get("thing", KEY) is not None


def test_a_run_goes_on_without_a_shared_cache(tmp_path: Path, monkeypatch, capsys) -> None:
    folder = tmp_path / "shared"
    folder.mkdir()
    folder.chmod(0o777)
    monkeypatch.setenv(CACHE_ENV, str(folder))
    argv = ["telescope", "--mesh-size", "150", "--modes", "2", "--json"]
    status, out, err = _run(argv, capsys)
    assert status in (0, 1)
    assert err.count("\n") == 1 and err.startswith(f"hexiso: cache: {folder} is not used: ")
    assert list(folder.iterdir()) == []
    status, plain, _ = _run([*argv, "--no-cache"], capsys)
    assert json.loads(out)["clamped_modes_hz"] == json.loads(plain)["clamped_modes_hz"]
    status, out, err = _run(["cache", "info"], capsys)
    assert status == 2 and out == ""
    _one_error_line(err, "cache", f"{CACHE_ENV} = '{folder}': a folder of your own")
