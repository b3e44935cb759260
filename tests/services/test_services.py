"""The services: one function per analysis, on typed inputs, the commands' and the study's.

Each is checked against the lower-level path it wraps, computed here on its own: the
jitter analysis of a superelement file against the imported model's analysis, the adopted
design against the note-di optimum of the design package (and decoupled: h = h*, docs/
theory.md, section 4), the budget against the optics' budget, the Monte Carlo against
the uncertainty package's run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hexiso.design import optimize
from hexiso.errors import InputError
from hexiso.infra.cache import ModelCache
from hexiso.io.superelement import read_superelement_file, write_superelement_file
from hexiso.isolator.note import note_design, reference_payload
from hexiso.optics.budget import BudgetInputs, BudgetSettings, jitter_budget
from hexiso.optics.imported import analysis_from_imported
from hexiso.optics.jitter import JitterSettings
from hexiso.response.bus import RigidBus
from hexiso.services.budget import budget_summary, run_budget
from hexiso.services.design import adopted_design, designable_payload, note_problem
from hexiso.services.montecarlo import run_monte_carlo
from hexiso.services.telescope import Telescope, jitter_analysis
from hexiso.uncertainty.kernel import NominalDesign
from hexiso.uncertainty.run import MonteCarloTask, run_montecarlo
from hexiso.uncertainty.spec import Distribution, UncertaintySpec, Variation
from superelement_models import bench_reduced_model

SETTINGS = JitterSettings(points=300)


@pytest.fixture(scope="module")
def bench(tmp_path_factory: pytest.TempPathFactory) -> Telescope:
    path = tmp_path_factory.mktemp("bench") / "bench.h5"
    write_superelement_file(path, bench_reduced_model())
    return Telescope.from_file(read_superelement_file(path), path)


def test_a_telescope_is_built_in_or_a_file_never_both_or_neither(bench: Telescope) -> None:
    with pytest.raises(InputError, match="one of them"):
        Telescope(bench.superelement, bench.payload)
    assert bench.source.endswith("bench.h5") and bench.design is None


def test_the_jitter_analysis_of_a_file_is_its_imported_models(bench: Telescope) -> None:
    iso = {"cubic": note_design("cubic").isolator(0.05, "cubic")}
    assert bench.imported is not None
    mine = jitter_analysis(bench, iso, SETTINGS).run()
    theirs = analysis_from_imported(bench.imported, iso, SETTINGS).run()
    for case in (c.name for c in theirs.cases):
        for conf in theirs.configurations:
            np.testing.assert_array_equal(
                mine.los_arcsec(case, conf), theirs.los_arcsec(case, conf)
            )


def test_the_adopted_design_is_the_note_di_optimum_through_the_cache(tmp_path: Path) -> None:
    payload = reference_payload()
    cache = ModelCache(tmp_path)
    design, result = adopted_design(payload, cache, quick=True)
    again, _ = adopted_design(payload, cache, quick=True)
    assert any(n.startswith("search/") for n in cache.hits)  # the second one from the cache
    direct = optimize(
        note_problem("note-di", designable_payload(payload)), refine_starts=2, set_starts=4
    )
    assert result.kappa == direct.kappa and result.design == direct.design
    np.testing.assert_array_equal(design.stiffness, np.full(6, direct.stiffness))
    np.testing.assert_array_equal(again.stiffness, design.stiffness)
    rep = design.system().modes()
    assert rep.frequencies_hz[0] == pytest.approx(direct.frequencies_hz[0], rel=1e-12)
    # decoupled (note-di: h = h*)
    assert result.compliance_center_height == pytest.approx(result.center_of_mass_height, abs=1e-9)


def test_the_budget_is_the_optics_budget(bench: Telescope) -> None:
    from hexiso.disturbance import MeasuredSpectrum

    iso = {"cubic": note_design("cubic").isolator(0.05, "cubic")}
    analysis = jitter_analysis(bench, iso, SETTINGS)
    f = np.geomspace(1.0, 500.0, 50)
    base = MeasuredSpectrum.from_auto_spectra(
        "base", f, np.full((f.size, 6), 1e-8), (0.0, 0.0, 0.0)
    )
    bus = RigidBus(300.0, [0.0, 0.0, -0.5], [60.0, 60.0, 45.0])
    inputs = BudgetInputs((base,), False, bus, False, BudgetSettings(), "a test scenario")
    mine = run_budget(analysis, inputs)
    theirs = jitter_budget(analysis, inputs.sources, inputs.bus, inputs.settings)
    for c in theirs.configurations:
        assert mine.summary(c) == theirs.summary(c)
    summary = budget_summary(mine, inputs)
    assert summary["scenario"] == "a test scenario"
    assert set(summary["configurations"]) == set(theirs.configurations)


def test_the_monte_carlo_is_the_uncertainty_run() -> None:
    spec = UncertaintySpec(
        (Variation("struts.stiffness", Distribution("normal", 0.05, True), per_strut=True),),
        samples=600,
        seed=4,
        chunk_size=200,
    )
    design = note_design("cubic")
    mc = run_monte_carlo(design, spec, workers=1, sobol=True)
    direct = run_montecarlo(MonteCarloTask(NominalDesign.from_design(design), spec, None))
    for q in ("kappa", "f1_hz"):
        np.testing.assert_array_equal(mc.result.outputs[q], direct.outputs[q])
    assert mc.sobol is not None and set(mc.sobol["kappa"]) == {"struts.stiffness"}
    assert mc.summary["samples"] == 600 and mc.summary["sobol_first_order"] == mc.sobol
    no_sobol = run_monte_carlo(design, spec, workers=1)
    assert no_sobol.sobol is None


def test_the_telescope_states_the_modal_damping_it_brings(bench: Telescope) -> None:
    # bench_reduced_model: modal damping 0.01 to 0.02 over its 12 modes (its own, not
    # [jitter] modal_damping)
    d = bench.damping_dict(SETTINGS)
    assert d["modal_damping"] == [0.01, 0.02] and d["modal_damping_from"] == "the superelement file"
    assert d["fixed_interface_modes"] == 12 and "variant" not in d
    assert "modal damping 0.01 to 0.02 (the superelement file)" in bench.damping_text(SETTINGS)
