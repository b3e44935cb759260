"""hexiso montecarlo's line of sight: the disturbance it is computed for, named; the
budget's with [disturbance] and its requirement; requirements on a line of sight the file
does not give refused."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from hexiso.cli import main
from hexiso.io.superelement import write_superelement_file
from hexiso.services.montecarlo import ILLUSTRATIVE_DISTURBANCE
from json_nulls import unexplained_nulls
from superelement_models import bench_reduced_model

EXAMPLE = Path(__file__).parents[2] / "examples" / "budget"
DESIGN = """
[hexapod]
payload_radius = 0.178
base_radius = 0.178
payload_pair_angle_deg = 0.0
base_pair_angle_deg = 120.0
height = 0.1259

[struts]
stiffness = 710.0

[payload]
superelement = "bench.h5"
"""
UNCERTAINTY = """
[uncertainty]
samples = 4
seed = 3
chunk_size = 2
outputs = ["modes", "los"]
los_points = 100

[uncertainty.vary]
"struts.stiffness" = { relative_sigma = 0.05, per_strut = true }
"payload.mass" = { relative_sigma = 0.02 }
"""
PSD = """
[psd]
frequencies_hz = [0.1, 1000.0]
x = [1e-8, 1e-8]
y = [1e-8, 1e-8]
z = [1e-8, 1e-8]
"""


def _file(folder: Path, *parts: str) -> Path:
    write_superelement_file(folder / "bench.h5", bench_reduced_model())
    path = folder / "mc.toml"
    path.write_text(DESIGN + "".join(parts), encoding="utf-8")
    return path


def _budget_sections(folder: Path) -> str:
    """[jitter] (requirement 0.007 arcsec), [budget], [bus] and [disturbance] of
    examples/budget/budget.toml."""
    shutil.copy(EXAMPLE / "base_acceleration.csv", folder)
    text = (EXAMPLE / "budget.toml").read_text(encoding="utf-8")
    return "\n" + text[text.index("[jitter]") :]


def _run(capsys, path: Path, *argv: str) -> tuple[int, str, str]:
    code = main(["montecarlo", str(path), "--workers", "1", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_the_illustrative_spectrum_is_named(tmp_path, capsys):
    path = _file(tmp_path, UNCERTAINTY)
    code, out, _ = _run(capsys, path, "--json")
    assert code == 0
    doc = json.loads(out)
    los = doc["line_of_sight"]["rms_los_arcsec"]
    assert los["disturbance"] == ILLUSTRATIVE_DISTURBANCE
    assert "no [psd] or [disturbance] in the file" in ILLUSTRATIVE_DISTURBANCE
    assert los["frequencies"] > 100
    assert set(doc["nominal"]) == set(doc["percentiles"])
    assert not unexplained_nulls(doc)
    code, out, _ = _run(capsys, path, "--out", str(tmp_path / "run"))
    assert code == 0 and ILLUSTRATIVE_DISTURBANCE in out
    summary = json.loads((tmp_path / "run" / "summary.json").read_text(encoding="utf-8"))
    assert summary["line_of_sight"] == doc["line_of_sight"]


def test_the_files_psd_is_named(tmp_path, capsys):
    code, out, _ = _run(capsys, _file(tmp_path, PSD, UNCERTAINTY), "--json")
    assert code == 0
    text = json.loads(out)["line_of_sight"]["rms_los_arcsec"]["disturbance"]
    assert "[psd]" in text and "2 points from 0.1 to 1000 Hz" in text


def test_with_disturbance_the_line_of_sight_is_the_budgets(tmp_path, capsys):
    path = _file(tmp_path, _budget_sections(tmp_path), UNCERTAINTY)
    code, out, _ = _run(capsys, path, "--json")
    assert code == 0
    doc = json.loads(out)
    assert "rms_los_arcsec" not in doc["percentiles"]
    assert {"worst_los_arcsec", "spread_los_arcsec"} <= set(doc["percentiles"])
    budget = doc["line_of_sight"]["budget"]
    assert budget["disturbance"].startswith("the [disturbance] budget: the sources wheels")
    assert budget["requirement_arcsec"] == 0.007  # [jitter] requirement_arcsec of the file
    # the budget's requirement bounds the worst case by default
    assert doc["requirement"]["requirements"] == ["worst_los_arcsec <= 0.007"]
    assert doc["nominal"]["worst_los_arcsec"] >= doc["nominal"]["spread_los_arcsec"] > 0
    assert not unexplained_nulls(doc)
    code, out, _ = _run(capsys, path)
    assert code == 0 and "the [disturbance] budget" in out and "P(worst_los_arcsec" in out


def test_the_sections_requirement_on_the_worst_case_is_kept(tmp_path, capsys):
    extra = "\n[uncertainty.requirements]\nworst_los_arcsec = { max = 0.5 }\nkappa = { max = 9 }\n"
    path = _file(tmp_path, _budget_sections(tmp_path), UNCERTAINTY, extra)
    code, out, _ = _run(capsys, path, "--json")
    assert code == 0
    reqs = json.loads(out)["requirement"]["requirements"]
    assert sorted(reqs) == ["kappa <= 9", "worst_los_arcsec <= 0.5"]


@pytest.mark.parametrize(
    ("budget", "quantity"), [(True, "rms_los_arcsec"), (False, "worst_los_arcsec")]
)
def test_a_requirement_on_a_line_of_sight_not_computed_is_refused(
    tmp_path, capsys, budget, quantity
):
    extra = f"\n[uncertainty.requirements]\n{quantity} = {{ max = 0.01 }}\n"
    sections = _budget_sections(tmp_path) if budget else ""
    path = _file(tmp_path, sections, UNCERTAINTY, extra)
    code, out, err = _run(capsys, path, "--out", str(tmp_path / "run"))
    assert code == 2 and out == ""
    assert err.startswith("hexiso montecarlo: error: ") and len(err.splitlines()) == 1
    assert f"uncertainty.requirements.{quantity}" in err
    assert not (tmp_path / "run").exists()


def test_the_nominal_sample_is_hexiso_budgets_value(tmp_path, capsys):
    # the same file through hexiso budget (its own design, beside the references) and
    # through hexiso montecarlo: the nominal sample is the budget of that design
    path = _file(tmp_path, _budget_sections(tmp_path), UNCERTAINTY)
    se = str(tmp_path / "bench.h5")
    assert main(["budget", str(path), "--superelement", se, "--json"]) == 0
    design = json.loads(capsys.readouterr().out)["configurations"]["design"]
    code, out, _ = _run(capsys, path, "--json")
    assert code == 0
    nominal = json.loads(out)["nominal"]
    assert nominal["worst_los_arcsec"] == pytest.approx(design["worst_los_arcsec"], rel=1e-9)
    assert nominal["spread_los_arcsec"] == pytest.approx(design["rms_arcsec"]["total"], rel=1e-9)


def test_a_budget_file_without_an_isolator_varies_the_adopted_design(tmp_path, capsys):
    # no [payload] and no [hexapod]: the built-in telescope is the payload and the
    # isolator is the adopted design, as hexiso budget evaluates them
    sections = _budget_sections(tmp_path)
    path = tmp_path / "budget.toml"
    path.write_text(
        "[telescope]\nmesh_size_mm = 150.0\n"
        + sections
        + """
[uncertainty]
samples = 2
chunk_size = 2
outputs = ["budget"]
[uncertainty.vary]
"struts.damping" = { relative_sigma = 0.05, per_strut = true }
""",
        encoding="utf-8",
    )
    assert main(["budget", str(path), "--json"]) == 0
    adopted = json.loads(capsys.readouterr().out)["configurations"]["optimal"]
    code, out, _ = _run(capsys, path, "--json")
    assert code == 0
    doc = json.loads(out)
    assert (
        doc["isolator"] == adopted["label"] == "adopted design (note-di optimum for this payload)"
    )
    nominal = doc["nominal"]
    assert nominal["worst_los_arcsec"] == pytest.approx(adopted["worst_los_arcsec"], rel=1e-9)
    assert nominal["spread_los_arcsec"] == pytest.approx(adopted["rms_arcsec"]["total"], rel=1e-9)
    code, out, _ = _run(capsys, path)  # the text names the isolator too
    assert code == 0 and "isolator: adopted design" in out
