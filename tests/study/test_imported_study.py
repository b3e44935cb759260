"""``hexiso study`` with ``[telescope] superelement = "FILE.h5"``: the whole study on a file.

Two files: the built-in telescope exported (axisymmetric: the adopted isolator must be
decoupled for it, docs/theory.md section 4) and the bench of tests/superelement_models.py
(not axisymmetric: the isolator is designed for its axisymmetric part, and the report
says so).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hexiso.cli import main
from hexiso.errors import ConfigError
from hexiso.io.superelement import export_telescope, write_superelement_file
from hexiso.study.inputs import load_inputs
from json_nulls import unexplained_nulls
from superelement_models import bench_reduced_model

STEPS = ("telescope", "cubic", "optimisation", "transmissibility", "jitter", "summary", "verdict")


def _study(folder: Path, file: str) -> tuple[Path, dict]:
    design = folder / "study.toml"
    design.write_text(f'[telescope]\nsuperelement = "{file}"\n')
    out = folder / "report"
    assert main(["study", str(design), "--quick", "--out", str(out)]) == 0
    return out, json.loads((out / "results.json").read_text())


@pytest.fixture(scope="module")
def exported_study(tmp_path_factory, telescope_model, telescope_superelement):
    folder = tmp_path_factory.mktemp("imported")
    export_telescope(
        telescope_model, telescope_superelement, telescope_model.design, folder / "t.h5"
    )
    return _study(folder, "t.h5")


def test_the_study_of_a_file_writes_the_full_report(exported_study, telescope_model) -> None:
    out, res = exported_study
    assert [s for s in STEPS if res["steps"][s]["status"] != "ok"] == []
    assert res["checks_failed"] == []
    assert unexplained_nulls(res) == []  # the note's Table 5 left out, not null
    tel = res["steps"]["telescope"]["numbers"]
    mp = telescope_model.mass_properties()
    assert tel["mass"] == pytest.approx(mp.mass, rel=1e-10)  # the file's boundary mass
    assert tel["checks"]["passed"] is True
    text = (out / "report.md").read_text()
    for key in ("verdict", "telescope-file-checks", "telescope-clamped-modes", "los-summary"):
        assert (out / "tables" / f"{key}.csv").is_file(), key
    assert "superelement file `t.h5`" in text
    assert text.index("Verdict") < text.index("telescope-file-checks")


def test_the_adopted_isolator_is_designed_for_the_files_payload(
    exported_study, telescope_model
) -> None:
    _, res = exported_study
    adopted = res["adopted_design"]
    assert adopted["payload"] == "telescope model"
    assert adopted["design"]["payload"]["mass"] == pytest.approx(
        telescope_model.mass_properties().mass,
        rel=1e-9,  # on the 10-digit grid
    )
    # decoupled for that payload (h = h*, docs/theory.md section 4) and no static tilt:
    # the low-band tx line of sight within x2 of the hard-mounted one
    assert abs(adopted["h_minus_h_star_m"]) < 1e-6
    low = adopted["los_tx_low_arcsec"]
    assert low["optimal"] < 2 * low["none"]


def test_a_file_that_is_not_axisymmetric_is_designed_for_its_axisymmetric_part(
    tmp_path,
) -> None:
    write_superelement_file(tmp_path / "bench.h5", bench_reduced_model())
    out, res = _study(tmp_path, "bench.h5")
    assert [s for s in STEPS if res["steps"][s]["status"] != "ok"] == []
    tel = res["steps"]["telescope"]["numbers"]
    assert tel["mass"] == pytest.approx(10.9, rel=1e-12)  # 8 + 2.5 + 0.4 kg
    # the bench's CoM: (8 kg x (10, -20) mm) / 10.9 kg off the axis
    assert tel["asymmetry"]["com_offset_m"] == pytest.approx(
        np.hypot(0.01, 0.02) * 8 / 10.9, rel=1e-9
    )
    payload = res["adopted_design"]["design"]["payload"]
    assert payload["mass"] == pytest.approx(10.9, rel=1e-12)
    assert payload["center_of_mass"][:2] == [0.0, 0.0]
    assert payload["inertia"][0] == payload["inertia"][1]
    assert "designed for its axisymmetric part" in (out / "report.md").read_text()


def test_other_telescope_keys_with_a_file_are_refused(tmp_path) -> None:
    write_superelement_file(tmp_path / "bench.h5", bench_reduced_model())
    design = tmp_path / "study.toml"
    design.write_text('[telescope]\nsuperelement = "bench.h5"\nvariant = "note"\n')
    with pytest.raises(ConfigError) as exc:
        load_inputs(design)
    assert exc.value.field == "telescope.variant"
    design.write_text('[telescope]\nsuperelement = "nothere.h5"\n')
    with pytest.raises(ConfigError, match="existing superelement file"):
        load_inputs(design)


def test_a_bad_file_stops_the_study_before_any_work(tmp_path, capsys) -> None:
    K = bench_reduced_model().stiffness.copy()
    K[0, 0] = -K[0, 0]
    write_superelement_file(tmp_path / "bench.h5", bench_reduced_model(stiffness=K))
    design = tmp_path / "study.toml"
    design.write_text('[telescope]\nsuperelement = "bench.h5"\n')
    assert main(["study", str(design), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "stiffness" in err.lower()
    assert not (tmp_path / "r").exists()
