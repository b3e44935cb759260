"""The targets file of model updating (hexiso.io.tuning) and the [telescope] variants."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from hexiso.errors import ConfigError, InputError
from hexiso.io.document import DesignDocument
from hexiso.io.telescope import design_from_mapping, design_keys, design_to_mapping
from hexiso.io.tuning import load_tune_spec, parse_tune_spec, tuned_design_toml
from hexiso.reference import REFERENCE_PAYLOAD
from hexiso.telescope.design import DEFAULT_VARIANT, VARIANTS, TelescopeDesign

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "tuning" / "note.toml"

#: A small valid targets file (values in the file's units: mm, kg, Hz).
BASIC = {
    "tune": {
        "mesh_size_mm": 150,
        "parameters": {"strut_width_mm": [12, 20], "electronics_box_mass_kg": [1.0, 3.0]},
        "targets": {
            "mass_kg": {"value": 14.2, "tolerance": 0.01, "relative": True},
            "center_of_mass_mm": {"value": [0, 0, 36.0], "tolerance": 0.5},
        },
        "modes": [{"part": "support_frame", "frequency_hz": 250.0, "tolerance": 2.5}],
    }
}


def test_example_targets_file_is_the_note_variant_fit():
    spec = load_tune_spec(EXAMPLE)
    assert spec.design is not None and spec.design.variant == "parametric"
    assert spec.mesh_size == pytest.approx(0.045)  # the study's default mesh
    by = {t.label: t for t in spec.targets}
    # the reference payload (docs/theory.md, section 6) converted to SI
    assert by["mass"].value == pytest.approx(REFERENCE_PAYLOAD["mass"])
    assert by["com_height"].value == pytest.approx(REFERENCE_PAYLOAD["center_of_mass"][2])
    assert by["com_height"].absolute_tolerance == pytest.approx(0.3e-3)
    assert by["inertia_xx"].value == pytest.approx(REFERENCE_PAYLOAD["inertia"][0])
    assert by["f support_frame"].value == 285.0  # note section VI
    assert by["f support_frame lateral"].direction == "lateral"
    # every tuned key is a [telescope] key and its start lies inside its bounds
    for p in spec.parameters:
        assert p.lower <= p.value_of(spec.design) <= p.upper, p.key


def test_targets_are_converted_to_si_per_component():
    spec = parse_tune_spec(BASIC)
    assert spec.mesh_size == pytest.approx(0.150)
    assert [t.quantity for t in spec.targets] == [
        "mass",
        "com_x",
        "com_y",
        "com_z",
        "frequency",
    ]
    com_z = spec.targets[3]
    assert com_z.value == pytest.approx(0.036) and com_z.absolute_tolerance == pytest.approx(5e-4)
    assert spec.targets[0].absolute_tolerance == pytest.approx(0.142)  # 1 % of 14.2 kg
    assert spec.targets[4].part == "support_frame" and spec.targets[4].absolute_tolerance == 2.5
    assert [(p.key, p.lower, p.upper) for p in spec.parameters] == [
        ("strut_width_mm", 12.0, 20.0),
        ("electronics_box_mass_kg", 1.0, 3.0),
    ]
    assert spec.design is None


def _with(path: tuple[str, ...], value: object) -> dict:
    doc = {"tune": {k: (dict(v) if isinstance(v, dict) else v) for k, v in BASIC["tune"].items()}}
    t = doc
    for k in path[:-1]:
        t = t[k]
    t[path[-1]] = value
    return doc


@pytest.mark.parametrize(
    ("path", "value", "field"),
    [
        (("tune", "mesh_size_mm"), -5, "tune.mesh_size_mm"),
        (("tune", "diff_step"), 0.9, "tune.diff_step"),
        (("tune", "max_iterations"), 0, "tune.max_iterations"),
        (("tune", "bogus"), 1, "tune.bogus"),
        (("tune", "parameters", "strut_width_mm"), [20, 12], "tune.parameters.strut_width_mm"),
        (("tune", "parameters", "strut_width_mm"), [12], "tune.parameters.strut_width_mm"),
        (("tune", "parameters", "strut_width_mm"), [12, 1e9], "tune.parameters.strut_width_mm"),
        (("tune", "parameters", "mesh_size_mm"), [40, 60], "tune.parameters.mesh_size_mm"),
        (("tune", "parameters", "strut_colour"), [1, 2], "tune.parameters.strut_colour"),
        (("tune", "targets", "mass_kg"), {"value": 14.0}, "tune.targets.mass_kg.tolerance"),
        (
            ("tune", "targets", "mass_kg"),
            {"value": 14.0, "tolerance": 0},
            "tune.targets.mass_kg.tolerance",
        ),
        (
            ("tune", "targets", "center_of_mass_mm"),
            {"value": [0, 0, 36], "tolerance": 0.01, "relative": True},
            "tune.targets.center_of_mass_mm.relative",
        ),
        (
            ("tune", "targets", "inertia_kgm2"),
            {"value": [0.2, 0.2], "tolerance": 0.01},
            "tune.targets.inertia_kgm2.value",
        ),
        (("tune", "targets", "volume_m3"), {"value": 1, "tolerance": 1}, "tune.targets.volume_m3"),
        (("tune", "modes"), [{"frequency_hz": 250.0, "tolerance": 1.0}], "tune.modes[1]"),
        (
            ("tune", "modes"),
            [{"part": "mirror", "frequency_hz": 250.0, "tolerance": 1.0}],
            "tune.modes[1].part",
        ),
        (
            ("tune", "modes"),
            [{"direction": "sideways", "frequency_hz": 250.0, "tolerance": 1.0}],
            "tune.modes[1].direction",
        ),
        (
            ("tune", "modes"),
            [{"mode": 1, "frequency_hz": -250.0, "tolerance": 1.0}],
            "tune.modes[1].frequency_hz",
        ),
    ],
)
def test_bad_targets_file_names_the_field(path, value, field):
    with pytest.raises(InputError) as err:
        parse_tune_spec(_with(path, value))
    assert err.value.field == field


def test_targets_file_sections(tmp_path):
    with pytest.raises(ConfigError, match=r"^tune = 'missing'"):
        parse_tune_spec({"telescope": {}})
    with pytest.raises(ConfigError, match=r"^hexapod"):
        parse_tune_spec({**BASIC, "hexapod": {}})
    with pytest.raises(ConfigError, match=r"telescope\.variant"):
        parse_tune_spec({**BASIC, "telescope": {"variant": "hubble"}})
    f = tmp_path / "t.toml"
    f.write_text('[tune]\nmesh_size_mm = "fine"\n')
    with pytest.raises(ConfigError, match=r"tune\.mesh_size_mm"):
        load_tune_spec(f)


def test_variant_key_and_default():
    assert DEFAULT_VARIANT == "note"
    assert DesignDocument.load(None).telescope_design().variant == "note"
    note = design_from_mapping({})
    assert note == TelescopeDesign(**VARIANTS["note"])
    par = design_from_mapping({"variant": "parametric", "strut_width_mm": 14})
    assert par.variant == "parametric" and par.strut_width == pytest.approx(0.014)
    assert par == TelescopeDesign(strut_width=par.strut_width)
    # the other keys change the variant's values, the rest stay the variant's
    changed = design_from_mapping({"variant": "note", "mesh_size_mm": 60})
    assert changed.mesh_size == pytest.approx(0.06)
    assert changed.vane_thickness == note.vane_thickness
    with pytest.raises(ConfigError, match=r"telescope\.variant = 3"):
        design_from_mapping({"variant": 3})


def test_lumped_mass_keys_and_their_conflict_with_a_masses_table():
    d = design_from_mapping({"variant": "parametric", "electronics_box_mass_kg": 1.5})
    box = {m.name: m.mass for m in d.nonstructural_masses()}["electronics_box"]
    assert box == 1.5
    with pytest.raises(ConfigError, match=r"telescope\.electronics_box_mass_kg = 1e\+300"):
        design_from_mapping({"electronics_box_mass_kg": 1e300})
    mass = {"mass_kg": 1.0, "face": "main_plate_back", "center_mm": [0, 0, -10]}
    with pytest.raises(ConfigError, match=r"telescope\.electronics_box_mass_kg"):
        design_from_mapping({"electronics_box_mass_kg": 1.5, "masses": {"box": mass}})
    with pytest.raises(InputError, match=r"detector_electronics_mass_kg = -0\.1"):
        TelescopeDesign(detector_electronics_mass=-0.1)


@pytest.mark.parametrize("name", list(VARIANTS))
def test_design_to_mapping_round_trip(name):
    base = design_from_mapping({"variant": name})
    d = base.with_(
        strut_width=0.0161,
        strut_base_half_angle=math.radians(47.5),
        thermal_hardware_mass=0.61,
        materials={**base.materials, "support_frame": "ti6al4v"},
    )
    table = design_to_mapping(d)
    assert table["variant"] == name
    assert table["strut_width_mm"] == pytest.approx(16.1)
    assert table["strut_base_half_angle_deg"] == pytest.approx(47.5)
    assert table["materials"] == {"support_frame": "ti6al4v"}
    assert "m1_thickness_mm" not in table  # unchanged keys are left out
    back = design_from_mapping(table)
    assert back.variant == name and back.materials == d.materials
    for key, field in design_keys().items():
        assert getattr(back, field) == pytest.approx(getattr(d, field), rel=1e-12), key
    assert design_to_mapping(base) == {"variant": name}


def test_tuned_design_toml_is_a_design_file(tmp_path):
    d = design_from_mapping({"variant": "parametric"}).with_(vane_thickness=0.0085)
    f = tmp_path / "tuned.toml"
    f.write_text(tuned_design_toml(d, "a tuned telescope"))
    assert f.read_text().startswith("# a tuned telescope\n")
    back = DesignDocument.load(f).telescope_design()
    assert back.variant == "parametric" and back.vane_thickness == pytest.approx(0.0085)
    assert design_to_mapping(back) == design_to_mapping(d)


def test_study_telescope_is_the_note_variant_by_default(tmp_path):
    from hexiso.study.inputs import load_inputs

    inputs = load_inputs(None)
    assert inputs.telescope_variant == "note" and inputs.telescope_overrides == ()
    assert inputs.telescope_design == design_from_mapping({"variant": "note"})
    assert inputs.as_dict()["telescope_variant"] == "note"
    cubic = (EXAMPLE.parents[1] / "cubic_hexapod.toml").read_text()
    f = tmp_path / "d.toml"
    f.write_text(cubic + '\n[telescope]\nvariant = "parametric"\nstrut_width_mm = 14\n')
    inputs = load_inputs(f)
    assert inputs.telescope_variant == "parametric"
    assert inputs.telescope_overrides == ("strut_width_mm",)
    assert inputs.telescope_design.strut_width == pytest.approx(0.014)
    f.write_text(cubic + "\n[study]\ntelescope = false\n")
    assert load_inputs(f).telescope_variant is None
