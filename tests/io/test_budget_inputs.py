"""The budget's inputs refused at reading: source names and physical bounds.

``[disturbance]``, ``[bus]`` and ``[budget]`` (and ``--fsm-bandwidth``) are read before any
work; a source name that is a reserved word or another source's, and a value outside its
physical bounds, are refused with one line naming the key, without a Python warning. The
valid example (examples/budget/budget.toml) reads as before.
"""

from __future__ import annotations

import copy
import tomllib
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hexiso.cli import main
from hexiso.disturbance import MeasuredSpectrum
from hexiso.errors import InputError
from hexiso.io.budget import read_budget_inputs, read_bus
from hexiso.io.superelement import write_superelement_file
from hexiso.optics.budget import (
    PSD_SOURCE_NAME,
    RESERVED_SOURCE_NAMES,
    TOTAL_KEY,
    TOTAL_LABEL,
    jitter_budget,
)
from hexiso.optics.budget_bus import TRANSFER_KEYS
from hexiso.optics.jitter import JitterSettings
from superelement_models import bench_reduced_model

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "budget"
SECTIONS: dict[str, Any] = tomllib.loads((EXAMPLE / "budget.toml").read_text())
CSV = (EXAMPLE / "base_acceleration.csv").read_text()
PSD = {"frequencies_hz": [0.01, 1e4], "z": [1e-9, 1e-9]}


def _sections(changes: dict[str, Any]) -> dict[str, Any]:
    """The example's sections with ``{"a.b.c": value}`` set (``a.b[0].c`` indexes a list;
    a value of ``...`` deletes the key)."""
    out = copy.deepcopy(SECTIONS)
    for path, value in changes.items():
        node: Any = out
        parts = path.split(".")
        for part in parts[:-1]:
            name, _, index = part.partition("[")
            node = node.setdefault(name, {})
            if index:
                node = node[int(index.rstrip("]"))]
        if value is ...:
            del node[parts[-1]]
        else:
            node[parts[-1]] = value
    return out


def _read(folder: Path, changes: dict[str, Any]) -> Any:
    return read_budget_inputs(_sections(changes), folder, JitterSettings())


def _refused(call: Any, key: str) -> str:
    """``call()`` raises an InputError of one line starting ``key = ``, with no warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError) as exc:
            call()
    msg = str(exc.value)
    assert "\n" not in msg, msg
    assert msg.startswith(key + " = "), msg
    return msg


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    """A copy of the example's folder (its measured spectrum)."""
    (tmp_path / "base_acceleration.csv").write_text(CSV)
    return tmp_path


def _cooler(**changes: Any) -> dict[str, Any]:
    return {**SECTIONS["disturbance"]["cryocooler"][0], **changes}


# ------------------------------------------------------------------ the valid example


def test_the_example_reads_as_before_without_a_warning(folder: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        inputs = _read(folder, {})
    assert [s.name for s in inputs.sources] == ["wheels", "cooler", "base"]
    assert [w.name for w in inputs.sources[0].wheels] == ["RWA1", "RWA2", "RWA3", "RWA4"]
    assert inputs.bus.mass == 300.0
    assert inputs.settings.integration_time_s == 0.1 and inputs.settings.speed_points == 121
    with_psd = read_budget_inputs({**SECTIONS, "psd": PSD}, folder, JitterSettings())
    assert with_psd.sources[-1].name == PSD_SOURCE_NAME


# ------------------------------------------------------------------ defect 1: names


def test_every_key_beside_the_source_names_is_reserved() -> None:
    # the summary's total, the text table's total row, the transfer entries
    assert TOTAL_KEY in RESERVED_SOURCE_NAMES and TOTAL_LABEL in RESERVED_SOURCE_NAMES
    assert set(TRANSFER_KEYS) <= set(RESERVED_SOURCE_NAMES)


@pytest.mark.parametrize("word", RESERVED_SOURCE_NAMES)
def test_a_reserved_word_is_no_cryocooler_name(folder: Path, word: str) -> None:
    changes = {"disturbance.cryocooler[0].name": word}
    msg = _refused(lambda: _read(folder, changes), "disturbance.cryocooler[0].name")
    assert msg.startswith(f"disturbance.cryocooler[0].name = {word!r}: a name other than total")
    assert "(reserved), unique among the sources" in msg


@pytest.mark.parametrize(
    ("changes", "key", "holder"),
    [
        # a wheel and a cryocooler of the same name
        (
            {
                "disturbance.wheels": [
                    {
                        "name": "cooler",
                        "model": "ithaco-e",
                        "position": [0.3, 0, 0.1],
                        "spin_axis": [0, 0, 1],
                    }
                ]
            },
            "disturbance.cryocooler[0].name",
            "disturbance.wheels[0].name",
        ),
        # a measured spectrum named as the cryocooler
        (
            {"disturbance.measured[0].name": "cooler"},
            "disturbance.measured[0].name",
            "disturbance.cryocooler[0].name",
        ),
        # a cryocooler named as a pyramid wheel, or as the set of wheels
        (
            {"disturbance.cryocooler[0].name": "RWA3"},
            "disturbance.cryocooler[0].name",
            "disturbance.pyramid.names[2]",
        ),
        (
            {"disturbance.cryocooler[0].name": "wheels"},
            "disturbance.cryocooler[0].name",
            "the set of wheels",
        ),
        # two pyramid wheels of one name
        (
            {"disturbance.pyramid.names": ["A", "B", "A", "D"]},
            "disturbance.pyramid.names[2]",
            "disturbance.pyramid.names[0]",
        ),
        # two cryocoolers of one name
        (
            {"disturbance.cryocooler": [_cooler(), _cooler()]},
            "disturbance.cryocooler[1].name",
            "disturbance.cryocooler[0].name",
        ),
    ],
)
def test_source_names_are_unique_across_all_sources(
    folder: Path, changes: dict[str, Any], key: str, holder: str
) -> None:
    msg = _refused(lambda: _read(folder, changes), key)
    assert f"({holder} has it)" in msg, msg


def test_the_psd_source_name_is_taken_with_a_psd_section(folder: Path) -> None:
    sections = {**_sections({"disturbance.measured[0].name": PSD_SOURCE_NAME}), "psd": PSD}
    msg = _refused(
        lambda: read_budget_inputs(sections, folder, JitterSettings()),
        "disturbance.measured[0].name",
    )
    assert "(the [psd] section's source has it)" in msg


@pytest.mark.parametrize("name", ["", " cooler", "a\nb", 42, "x" * 65])
def test_a_name_is_a_short_printable_string(folder: Path, name: Any) -> None:
    _refused(
        lambda: _read(folder, {"disturbance.cryocooler[0].name": name}),
        "disturbance.cryocooler[0].name",
    )


def test_a_measured_spectrum_named_by_its_file_stem_is_checked(folder: Path) -> None:
    (folder / "total.csv").write_text(CSV)
    changes = {"disturbance.measured[0].name": ..., "disturbance.measured[0].file": "total.csv"}
    _refused(lambda: _read(folder, changes), "disturbance.measured[0].name")


def test_the_api_refuses_a_reserved_source_name_before_any_work() -> None:
    f = np.array([1.0, 100.0])
    src = MeasuredSpectrum.from_auto_spectra("acceleration", f, np.ones((2, 6)), [0.5, 0, 0])
    with pytest.raises(InputError, match=r"other than total, total \(RSS\), acceleration"):
        jitter_budget(None, [src])  # type: ignore[arg-type]  # refused before the analysis


def _bus_file(folder: Path) -> Path:
    """A rigid bus of 300 kg as a superelement file, with one source point P."""
    from hexiso.core.frames import point_transport
    from hexiso.response.bus import RigidBus
    from hexiso.structure.reduced import ReducedModel

    point = np.array([0.2, 0.1, -0.3])
    model = ReducedModel(
        stiffness=np.zeros((6, 6)),
        mass=RigidBus(300.0, [0.0, 0.0, -0.5], [60.0, 60.0, 45.0]).mass_matrix(),
        outputs=point_transport(point),
        optics=("P",),
        sensitivity=np.zeros((2, 6)),
        modal_damping=0.01,
        reference_points=point[None, :],
        efl=1.0,
    )
    return write_superelement_file(folder / "bus.h5", model)


def test_bus_points_name_wrench_sources_only(tmp_path: Path) -> None:
    path = _bus_file(tmp_path)
    bus = {"superelement": str(path), "points": {"wheels": "P", "cooler": "P", "other": "P"}}
    sections = {**SECTIONS, "bus": bus}
    (tmp_path / "base_acceleration.csv").write_text(CSV)
    _refused(lambda: read_budget_inputs(sections, tmp_path, JitterSettings()), "bus.points.other")
    bus["points"] = {"wheels": "P"}
    msg = _refused(
        lambda: read_budget_inputs(sections, tmp_path, JitterSettings()), "bus.points.cooler"
    )
    assert msg.startswith("bus.points.cooler = 'missing': the bus point")


# ------------------------------------------------------------------ defects 2 and 3: bounds

_TABLE = {"harmonics": [1.0], "coefficients": [1e-8]}


def _listed_wheel(**changes: Any) -> list[dict[str, Any]]:
    wheel = {"name": "W", "model": "ithaco-e", "position": [0.3, 0, 0.1], "spin_axis": [0, 0, 1]}
    return [{**wheel, **changes}]


def _table_wheel(**series: Any) -> list[dict[str, Any]]:
    (wheel,) = _listed_wheel()
    del wheel["model"]
    return [{**wheel, "table": {"radial_force": {**_TABLE, **series}}}]


BOUNDS = [
    # [bus]
    ({"bus.mass": 1e-300}, "bus.mass"),
    ({"bus.mass": 1e300}, "bus.mass"),
    ({"bus.center_of_mass": [0, 0, 1e300]}, "bus.center_of_mass"),
    ({"bus.center_of_mass": [0, 0, 101.0]}, "bus.center_of_mass"),
    ({"bus.inertia": [1e300, 60.0, 60.0]}, "bus.inertia"),
    ({"bus.inertia": [1e-300, 1e-300, 1e-300]}, "bus.inertia"),
    ({"bus.inertia": [[60.0, 1e300, 0], [1e300, 60.0, 0], [0, 0, 45.0]]}, "bus.inertia"),
    # [budget]
    ({"budget.integration_time_s": 1e300}, "budget.integration_time_s"),
    ({"budget.integration_time_s": 1e-300}, "budget.integration_time_s"),
    ({"budget.speed_points": 10**9}, "budget.speed_points"),
    # [disturbance.wheel_speed]
    ({"disturbance.wheel_speed.rpm": [300.0, 1e300]}, "disturbance.wheel_speed.rpm"),
    ({"disturbance.wheel_speed.rpm": [300.0, 20_001.0]}, "disturbance.wheel_speed.rpm"),
    # [disturbance.pyramid]
    ({"disturbance.pyramid.radius": 1e300}, "disturbance.pyramid.radius"),
    ({"disturbance.pyramid.height": 1e300}, "disturbance.pyramid.height"),
    ({"disturbance.pyramid.height": -1e300}, "disturbance.pyramid.height"),
    ({"disturbance.pyramid.cant_deg": 1e300}, "disturbance.pyramid.cant_deg"),
    ({"disturbance.pyramid.center": [0, 0, 1e300]}, "disturbance.pyramid.center"),
    # [[disturbance.wheels]] and their tables
    (
        {"disturbance.wheels": _listed_wheel(position=[1e300, 0, 0])},
        "disturbance.wheels[0].position",
    ),
    (
        {"disturbance.wheels": _listed_wheel(spin_axis=[1e300, 1e300, 0])},
        "disturbance.wheels[0].spin_axis",
    ),
    (
        {"disturbance.wheels": _table_wheel(coefficients=[1e300])},
        "disturbance.wheels[0].table.radial_force.coefficients",
    ),
    (
        {"disturbance.wheels": _table_wheel(harmonics=[1e300])},
        "disturbance.wheels[0].table.radial_force.harmonics",
    ),
    (
        {"disturbance.wheels": _table_wheel(harmonics=[1e-300])},
        "disturbance.wheels[0].table.radial_force.harmonics",
    ),
    (
        {"disturbance.wheels": _table_wheel(phases_rad=[1e300])},
        "disturbance.wheels[0].table.radial_force.phases_rad",
    ),
    # [[disturbance.cryocooler]]
    ({"disturbance.cryocooler[0].drive_hz": 1e300}, "disturbance.cryocooler[0].drive_hz"),
    ({"disturbance.cryocooler[0].harmonics": [1, 2, 1e15]}, "disturbance.cryocooler[0].harmonics"),
    ({"disturbance.cryocooler[0].harmonics": [1, 2, 501]}, "disturbance.cryocooler[0].harmonics"),
    ({"disturbance.cryocooler[0].harmonics": [1, 2, 2.5]}, "disturbance.cryocooler[0].harmonics"),
    (
        {
            "disturbance.cryocooler[0].drive_hz": 1e4,
            "disturbance.cryocooler[0].harmonics": [1, 2, 30],
        },
        "disturbance.cryocooler[0].harmonics",
    ),  # a line at 300 kHz
    (
        {"disturbance.cryocooler[0].axial_n": [0.05, 0.02, 1e300]},
        "disturbance.cryocooler[0].axial_n",
    ),
    ({"disturbance.cryocooler[0].lateral_n": [1e300, 0, 0]}, "disturbance.cryocooler[0].lateral_n"),
    (
        {"disturbance.cryocooler[0].axial_torque_nm": [1e300, 0, 0]},
        "disturbance.cryocooler[0].axial_torque_nm",
    ),
    (
        {"disturbance.cryocooler[0].damping_ratio": 1e-300},
        "disturbance.cryocooler[0].damping_ratio",
    ),
    ({"disturbance.cryocooler[0].damping_ratio": 0.999}, "disturbance.cryocooler[0].damping_ratio"),
    ({"disturbance.cryocooler[0].position": [0, 1e300, 0]}, "disturbance.cryocooler[0].position"),
    ({"disturbance.cryocooler[0].axis": [1e300, 1e300, 0]}, "disturbance.cryocooler[0].axis"),
    # [[disturbance.measured]]
    ({"disturbance.measured[0].point": [0, 0, 1e300]}, "disturbance.measured[0].point"),
]


@pytest.mark.parametrize(("changes", "key"), BOUNDS)
def test_absurd_values_are_refused_naming_their_key(
    folder: Path, changes: dict[str, Any], key: str
) -> None:
    msg = _refused(lambda: _read(folder, changes), key)
    assert "(" in msg and msg.endswith(")"), f"no reason given: {msg}"


def _csv_with(row: int, column: int, value: str) -> str:
    lines = CSV.splitlines()
    data = [i for i, ln in enumerate(lines) if ln and ln[0].isdigit()]
    cells = lines[data[row]].split(",")
    cells[column] = value
    lines[data[row]] = ",".join(cells)
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize(
    ("column", "value", "says"),
    [
        (1, "1e300", "row 3: x = 1e+300"),
        (6, "-1e300", "row 3: rz = -1e+300"),
        (0, "1e300", "row 3: frequency_hz = 1e+300"),
    ],
)
def test_a_measured_spectrum_value_or_frequency_out_of_bounds(
    folder: Path, column: int, value: str, says: str
) -> None:
    (folder / "base_acceleration.csv").write_text(_csv_with(1, column, value))
    msg = _refused(lambda: _read(folder, {}), "disturbance.measured[0].file")
    assert says in msg, msg


def test_the_bounds_include_their_ends(folder: Path) -> None:
    # every bound is a physical one: its end is a valid (if extreme) input
    changes = {
        "bus.mass": 1e6,
        "bus.center_of_mass": [100.0, -100.0, 100.0],
        "bus.inertia": [1e9, 1e9, 1e9],
        "budget.integration_time_s": 1e6,
        "disturbance.wheel_speed.rpm": [0.0, 20_000.0],
        "disturbance.pyramid.radius": 100.0,
        "disturbance.cryocooler[0].harmonics": [1, 2, 500],
        "disturbance.cryocooler[0].drive_hz": 200.0,
        "disturbance.cryocooler[0].axial_n": [1e4, 1e4, 1e4],
        "disturbance.cryocooler[0].damping_ratio": 1e-6,
    }
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        inputs = _read(folder, changes)
    assert inputs.bus.mass == 1e6
    small = read_bus({"mass": 1.0, "center_of_mass": [0, 0, 0], "inertia": [1e-4] * 3})
    assert small.mass == 1.0


# ------------------------------------------------------------------ the command line


@pytest.fixture(scope="module")
def bench(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The bench telescope as a superelement file (no telescope build)."""
    path = tmp_path_factory.mktemp("bench") / "bench.h5"
    return write_superelement_file(path, bench_reduced_model())


def _design(folder: Path, text: str) -> Path:
    path = folder / "budget.toml"
    path.write_text(text)
    return path


EXAMPLE_TEXT = (EXAMPLE / "budget.toml").read_text()


@pytest.mark.parametrize(
    ("old", "new", "options", "key"),
    [
        ('name = "cooler"', 'name = "total"', [], "disturbance.cryocooler[0].name"),
        ("mass = 300.0", "mass = 1e-300", [], "bus.mass"),
        (
            "center_of_mass = [0.0, 0.0, -0.5]",
            "center_of_mass = [0, 0, 1e300]",
            [],
            "bus.center_of_mass",
        ),
        (
            "integration_time_s = 0.1 ",
            "integration_time_s = 1e300",
            [],
            "budget.integration_time_s",
        ),
        ("rpm = [300.0, 3000.0]", "rpm = [300.0, 1e300]", [], "disturbance.wheel_speed.rpm"),
        ("radius = 0.3", "radius = 1e300", [], "disturbance.pyramid.radius"),
        ("drive_hz = 40.0", "drive_hz = 1e300", [], "disturbance.cryocooler[0].drive_hz"),
        (
            "damping_ratio = 0.01",
            "damping_ratio = 1e-300",
            [],
            "disturbance.cryocooler[0].damping_ratio",
        ),
        ("", "", ["--fsm-bandwidth", "1e300"], "--fsm-bandwidth"),
    ],
)
def test_the_budget_command_refuses_in_one_line_and_writes_nothing(
    folder: Path,
    bench: Path,
    capsys: pytest.CaptureFixture[str],
    old: str,
    new: str,
    options: list[str],
    key: str,
) -> None:
    assert old in EXAMPLE_TEXT
    design = _design(folder, EXAMPLE_TEXT.replace(old, new, 1))
    out = folder / "out"
    argv = ["budget", str(design), "--superelement", str(bench), "--out", str(out), *options]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("error")
        code = main(argv)
    assert code == 2
    assert caught == []
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith(f"hexiso budget: error: {key} = "), lines[0]
    assert "Traceback" not in captured.err and "Warning" not in captured.err
    assert captured.out == ""
    assert not out.exists()


@pytest.mark.parametrize(
    ("old", "new", "key"),
    [
        ('name = "cooler"', 'name = "total"', "disturbance.cryocooler[0].name"),
        ("mass = 300.0", "mass = 1e-300", "bus.mass"),
        (
            "center_of_mass = [0.0, 0.0, -0.5]",
            "center_of_mass = [0, 0, 1e300]",
            "bus.center_of_mass",
        ),
    ],
)
def test_the_study_refuses_the_budget_inputs_before_any_step(
    folder: Path, capsys: pytest.CaptureFixture[str], old: str, new: str, key: str
) -> None:
    design = _design(folder, EXAMPLE_TEXT.replace(old, new, 1))
    out = folder / "report"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("error")
        code = main(["study", str(design), "--quick", "--out", str(out)])
    assert code == 2 and caught == []
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"hexiso study: error: {key} = "), lines
    assert not out.exists()
