"""``hexiso study`` of a new user who brings their own isolator (tests/user_case.py).

Their file gives a reduced telescope (``[telescope] superelement``, modal damping 1 %),
wheels, a cryocooler, a 500 kg bus and their own isolator in ``[hexapod]``/``[struts]``
(R_P = 250 mm, c = 9.5 N s/m). The study is about that isolator: it comes first in every
table under its own label and parameters, the note-di optimum and note Table 4 beside it
as references, the verdict and the Monte Carlo are about it, and every caption states
the values used.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hexiso.cli import main
from hexiso.core.geometry import Hexapod
from hexiso.core.struts import SpringDamper
from hexiso.io.superelement import read_superelement_file
from hexiso.isolator.model import Design, Isolator
from json_nulls import unexplained_nulls
from user_case import USER_HEXAPOD, USER_MODAL_DAMPING, USER_STRUTS, write_user_case

#: The user's study: the telescope file as [telescope], and tolerances on their struts.
EXTRA = """
[telescope]
superelement = "telescope.h5"

[uncertainty]
samples = 256
seed = 5
method = "sobol"

[uncertainty.vary]
"struts.stiffness" = { relative_sigma = 0.02, per_strut = true }
"""


@pytest.fixture(scope="module")
def user_study(tmp_path_factory) -> tuple[Path, dict, Path]:
    folder = tmp_path_factory.mktemp("user")
    case = write_user_case(folder, "study.toml", extra=EXTRA)
    out = folder / "report"
    assert main(["study", str(case.budget), "--quick", "--out", str(out)]) == 0
    return out, json.loads((out / "results.json").read_text()), case.superelement


def _user_design(superelement: Path) -> Design:
    """The user's isolator as their file states it (USER_HEXAPOD, USER_STRUTS), carrying
    the telescope file's boundary mass: built here from the numbers, not by the study."""
    hexapod = Hexapod.symmetric(
        USER_HEXAPOD["payload_radius"],
        USER_HEXAPOD["base_radius"],
        USER_HEXAPOD["payload_pair_angle_deg"],
        USER_HEXAPOD["base_pair_angle_deg"],
        USER_HEXAPOD["height"],
    )
    payload = read_superelement_file(superelement).superelement.to_payload()
    struts = SpringDamper(USER_STRUTS["stiffness"], USER_STRUTS["damping"])
    return Design(hexapod, payload, struts)


def test_the_users_isolator_comes_first_under_its_own_label(user_study) -> None:
    _, res, _ = user_study
    assert unexplained_nulls(res) == []
    conf = res["configurations"]
    assert list(conf) == ["none", "design", "optimal", "cubic", "fsm"]
    assert conf["design"]["label"] == "your design"
    assert conf["design"]["role"] == "yours"
    for key in ("optimal", "cubic"):
        assert conf[key]["role"] == "reference"
        assert conf[key]["label"].endswith("(reference)")
    assert conf["none"]["label"] == "hard-mounted (no isolator)"
    # the parameters as the file gives them (tests/user_case.py), struts never re-damped
    p = conf["design"]["isolator"]
    assert p["payload_radius_m"] == USER_HEXAPOD["payload_radius"]
    assert p["base_radius_m"] == USER_HEXAPOD["base_radius"]
    assert p["height_m"] == USER_HEXAPOD["height"]
    assert p["strut_model"] == "spring-damper"
    assert p["stiffness_n_per_m"] == USER_STRUTS["stiffness"]
    assert p["damping_n_s_per_m"] == USER_STRUTS["damping"]
    # the same order in the budget and the verdict
    budget = res["steps"]["budget"]["numbers"]["configurations"]
    assert list(budget) == list(conf)
    assert budget["design"]["label"] == "your design"
    assert res["verdict"]["verdict_about"] == "design"
    assert list(res["verdict"]["rms_arcsec"])[:2] == ["none", "design"]
    assert res["your_design"]["isolator"]["damping_n_s_per_m"] == USER_STRUTS["damping"]
    assert res["inputs"]["own_design"] is True


def test_the_report_is_about_the_users_isolator(user_study) -> None:
    out, _, _ = user_study
    text = (out / "report.md").read_text()
    headings = [line for line in text.splitlines() if line.startswith("#")]
    assert not [h for h in headings if "note Table 4" in h]  # not the note's cubic design
    assert "## Your design: its modes with a rigid payload" in headings
    verdict = text[text.index("## Verdict") : text.index("## Summary")]
    assert "The isolator of the design file (your design: R_P 250.0 mm" in verdict
    assert "c = 9.5 N s/m" in verdict
    # the evaluated isolators' table: the user's first, then the references
    table = (out / "tables" / "isolators.csv").read_text().splitlines()
    assert table[1].startswith("your design,yours,")
    assert "c = 9.5 N s/m" in table[1] and "as the design file gives them" in table[1]
    assert "(reference),reference," in table[2] and "(reference),reference," in table[3]
    # the verdict's RMS rows: the user's design before the references
    rows = [r for r in (out / "tables" / "verdict.csv").read_text().splitlines() if "RMS" in r]
    assert "your design" in rows[1] and "(reference)" in rows[2]


def test_captions_state_the_values_used(user_study) -> None:
    _, res, _ = user_study
    jitter = res["steps"]["jitter"]
    caption = jitter["tables"]["los-summary"]["title"]
    # the file's own modal damping (tests/user_case.py), not the [jitter] default 0.005
    assert f"modal damping ratio {USER_MODAL_DAMPING:g} (the superelement file's own)" in caption
    assert "0.005" not in caption and "zeta = 0.05" not in caption
    assert "superelement file `" in caption
    assert jitter["numbers"]["telescope"]["modal_damping"] == USER_MODAL_DAMPING
    tr = res["steps"]["transmissibility"]["tables"]["transmissibility"]["title"]
    assert "your design: spring-damper, k = 1200.0 N/m, c = 9.5 N s/m" in tr
    assert "damping as the design file gives them" in tr
    assert res["steps"]["telescope"]["title"].startswith("The telescope: the superelement file")


def test_the_users_struts_are_coupled_as_given(user_study) -> None:
    """The budget's RMS on the user's isolator is that of an analysis built here with
    c = 9.5 N s/m (the independent path: the isolator from the file's numbers); the same
    isolator re-damped to the study's zeta = 0.05 gives another RMS."""
    from hexiso.io.document import DesignDocument
    from hexiso.optics.imported import analysis_from_imported
    from hexiso.services.budget import run_budget

    out, res, superelement = user_study
    doc = DesignDocument.load(out.parent / "study.toml")
    js = doc.jitter_settings()
    imported = read_superelement_file(superelement)
    design = _user_design(superelement)
    budget_inputs = doc.budget_inputs(js, None)
    rms = {}
    for name, iso in {
        "given": Isolator(design.hexapod, design.struts),
        "re-damped": Design(
            design.hexapod, design.payload, SpringDamper(USER_STRUTS["stiffness"], 0.0)
        ).isolator(0.05),
    }.items():
        analysis = analysis_from_imported(imported, {"design": iso}, js)
        rms[name] = run_budget(analysis, budget_inputs).worst_arcsec("design")
    assert res["verdict"]["rms_arcsec"]["design"] == pytest.approx(rms["given"], rel=1e-6)
    assert abs(rms["re-damped"] / rms["given"] - 1) > 0.05  # the damping shows in the RMS


def test_the_monte_carlo_samples_the_users_design(user_study) -> None:
    out, res, superelement = user_study
    step = res["steps"]["montecarlo"]
    assert step["status"] == "ok"
    assert step["title"].startswith("Monte Carlo: your design")
    # the nominal frequencies of the user's isolator, computed here from its numbers: the
    # median of 2 % strut tolerances stays within 1 % of them (f ~ sqrt(k), first order)
    f = np.asarray(_user_design(superelement).system().modes().frequencies_hz)
    p50 = step["numbers"]["percentiles"]
    assert p50["f1_hz"]["p50"] == pytest.approx(f[0], rel=0.01)
    assert p50["f6_hz"]["p50"] == pytest.approx(f[-1], rel=0.01)
    assert "Monte Carlo of your design" in (out / "report.md").read_text()
    # the file's own [uncertainty] asks for the modes only: no budget per sample, and
    # the verdict has no p99 under tolerances
    assert "worst_los_arcsec" not in p50
    assert "tolerances" not in res["steps"]["verdict"]["numbers"]


def test_without_an_isolator_in_the_file_the_adopted_design_is_evaluated(tmp_path) -> None:
    case = write_user_case(tmp_path, "study.toml", hexapod={}, extra=EXTRA.split("[unc")[0])
    out = tmp_path / "report"
    assert main(["study", str(case.budget), "--quick", "--out", str(out)]) == 0
    res = json.loads((out / "results.json").read_text())
    conf = res["configurations"]
    assert list(conf) == ["none", "optimal", "cubic", "fsm"]
    assert conf["optimal"]["role"] == "adopted"
    assert conf["optimal"]["label"] == "adopted design (note-di optimum for this payload)"
    assert res["verdict"]["verdict_about"] == "optimal"
    assert "your_design" not in res and res["inputs"]["own_design"] is False
    text = (out / "report.md").read_text()
    verdict = text[text.index("## Verdict") : text.index("## Summary")]
    assert "no isolator of your own in the design file" in verdict
    assert "The design file gives no isolator of its own: the adopted design" in verdict


@pytest.mark.parametrize(
    ("example", "own"),
    [
        ("cubic_hexapod.toml", False),  # note Table 4 as the note gives it: the note's study
        ("dstrut_hexapod.toml", True),  # Table 4's geometry on the user's D-struts
        ("note_di.toml", True),  # a design of the user's (the note's Table 1 DI design)
    ],
)
def test_which_files_are_the_users_design(example: str, own: bool) -> None:
    from hexiso.study.configurations import isolator_keys
    from hexiso.study.inputs import load_inputs

    examples = Path(__file__).resolve().parents[2] / "examples"
    inputs = load_inputs(examples / example, quick=True)
    assert inputs.own_design is own
    assert isolator_keys(inputs)[0] == ("design" if own else "optimal")


def test_the_references_take_the_study_damping_ratio_as_stated(tmp_path) -> None:
    """``study.strut_damping_ratio`` (bounded by [study], up to 2) damps the references'
    undamped struts in the transmissibility, and the caption states it."""
    design = tmp_path / "study.toml"
    design.write_text(
        "[study]\nquick = true\ntelescope = false\njitter = false\nstrut_damping_ratio = 1.5\n"
    )
    out = tmp_path / "report"
    assert main(["study", str(design), "--out", str(out)]) == 0
    tr = json.loads((out / "results.json").read_text())["steps"]["transmissibility"]
    given = tr["numbers"]["configurations"]["cubic"]["isolator"]["struts_given"]
    assert "zeta = 1.5" in given
    # note Table 4 on the reference payload: omega_1 = 2 pi 1.00 Hz (note Table 5), so
    # c = 2 zeta k / omega_1 = 2 x 1.5 x 710 / (2 pi 1.00) N s/m, to Table 5's rounding
    c = tr["numbers"]["configurations"]["cubic"]["isolator"]["damping_n_s_per_m"]
    assert c == pytest.approx(2 * 1.5 * 710 / (2 * np.pi * 1.0), rel=5e-3)


def test_an_isolator_that_misses_the_built_in_telescope_is_refused_before_any_work(
    tmp_path, capsys
) -> None:
    from hexiso.errors import ConfigError
    from hexiso.study.inputs import load_inputs

    design = tmp_path / "study.toml"
    hexapod = "\n".join(f"{k} = {v!r}" for k, v in USER_HEXAPOD.items())
    design.write_text(f"[hexapod]\n{hexapod}\n\n[struts]\nstiffness = 1200.0\ndamping = 9.5\n")
    with pytest.raises(ConfigError) as exc:
        load_inputs(design, quick=True)
    # the built-in telescope's interface ring spans 165-190 mm (its design); R_P = 250 mm
    assert exc.value.field == "hexapod.payload_radius"
    assert exc.value.value == pytest.approx(USER_HEXAPOD["payload_radius"])
    assert main(["study", str(design), "--quick", "--out", str(tmp_path / "r")]) == 2
    assert "Traceback" not in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_your_undamped_struts_get_the_study_ratio_and_the_report_says_so() -> None:
    # examples/note_di.toml: a design of the user's with undamped spring-damper struts
    # (k = 596.9 N/m, damping = 0.0): c = 2 zeta k / omega_1 on the lowest mode of the
    # carried payload (docs/jitter.md), and its words name the file giving no damping
    from hexiso.isolator.model import Design
    from hexiso.study.configurations import study_isolators
    from hexiso.study.inputs import load_inputs

    examples = Path(__file__).resolve().parents[2] / "examples"
    inputs = load_inputs(examples / "note_di.toml", quick=True)
    iso = study_isolators(inputs, None, 0.05)["design"]
    base = inputs.baseline
    w1 = (
        2
        * np.pi
        * Design(base.hexapod, inputs.payload, base.struts).system().modes().frequencies_hz[0]
    )
    np.testing.assert_allclose(
        iso.isolator.struts.viscous_damping, 2 * 0.05 * 596.9 / w1, rtol=1e-12
    )
    assert iso.struts_given.startswith("note_di.toml gives no damping: damped to zeta = 0.05")
