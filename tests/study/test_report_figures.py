"""The report's pictures: the adopted hexapod and the maps (optimisation section), the
telescope mesh and mode shapes (telescope section)."""

from __future__ import annotations

from dataclasses import replace

import pytest

from hexiso.report.presenters.common import PresentContext
from hexiso.report.presenters.optimisation import present_optimisation
from hexiso.report.presenters.telescope import FIGURE_MODES, telescope_section_figures
from hexiso.study import default_steps, load_inputs, run_study
from hexiso.study.steps.telescope import TelescopeResult


@pytest.fixture(scope="module")
def inputs():
    return load_inputs(None, quick=True)


@pytest.fixture(scope="module")
def optimisation(inputs):
    steps = tuple(s for s in default_steps() if s.name in ("cubic", "optimisation"))
    study = run_study(inputs, steps)
    (rec,) = [r for r in study.records if r.step.name == "optimisation"]
    return rec.result


def test_optimisation_section_has_the_adopted_hexapod(optimisation, inputs):
    p = present_optimisation(optimisation, PresentContext(inputs))
    figs = {f.key: f for f in p.figures}
    assert list(figs)[:2] == ["adopted-hexapod", "spectra"]
    hexapod = figs["adopted-hexapod"]
    struts = [
        ln for ln in hexapod.drawn.axes[0].get_lines() if (ln.get_gid() or "").startswith("strut")
    ]
    assert len(struts) == 6
    # The adopted design is the note-di optimum: h = h*, so the caption says decoupled.
    assert "the design is decoupled" in hexapod.caption
    # The flat note-di map says so in its caption; the note-ldi map explains its lines.
    assert "shaded green: the feasible region" in figs["map-note-di"].caption.lower()
    assert "Red dashed: kappa = f_hi/f_lo = 3" in figs["map-note-ldi"].caption
    assert "base radius R_B (mm)" in figs["map-note-ldi"].caption


def test_adopted_hexapod_names_the_payload_it_is_optimised_for(optimisation, inputs):
    # With a telescope model the adopted design is the note-di optimum for its mass
    # properties: the picture and the tables say so, and stop calling the optimum for the
    # study's payload "adopted".
    mounted = replace(
        optimisation, mounted_payload=optimisation.payload, mounted=optimisation.adopted
    )
    for r, words, adopted in (
        (optimisation, "for the reference payload", True),
        (mounted, "for the telescope model's mass properties", False),
    ):
        p = present_optimisation(r, PresentContext(inputs))
        (fig,) = [f for f in p.figures if f.key == "adopted-hexapod"]
        assert f"hexiso note-di optimum {words}" in fig.caption
        headers = next(t for t in p.tables if t.key == "optimisation-designs").headers
        assert ("hexiso note-di (adopted)" in headers) is adopted


def test_telescope_section_has_mesh_and_modes(telescope_model, telescope_clamped_modes, inputs):
    cm = telescope_clamped_modes
    # The figures read the model and the clamped modes only (no free-free modes needed).
    r = TelescopeResult(telescope_model, 60.0, None, {}, cm, None, inputs.payload)
    figs = {f.key: f for f in telescope_section_figures(r)}
    assert set(figs) == {"telescope-mesh", "telescope-modes"}
    titles = [ax.get_title() for ax in figs["telescope-modes"].drawn.axes if ax.name == "3d"]
    assert len(titles) == FIGURE_MODES
    assert titles[0] == f"mode 1: {cm.frequencies_hz[0]:.1f} Hz, {cm.dominant_parts[0]}"
    assert f"mode 1 {cm.frequencies_hz[0]:.1f} Hz" in figs["telescope-modes"].caption
    assert f"{telescope_model.ndof} DOF" in figs["telescope-mesh"].caption


def test_every_report_figure_has_a_cache_key(
    telescope_model, telescope_clamped_modes, optimisation, inputs, tmp_path
):
    # A freshly built telescope (its FE basis attached) and the optimisation's results:
    # every figure can be keyed by the content of its arguments, each key its own.
    from hexiso.infra.cache import ModelCache, key_digest
    from hexiso.report.figcache import FigureCache
    from hexiso.report.render import PNG_DPI

    assert telescope_model.assembly.basis is not None
    store = FigureCache.of(ModelCache(tmp_path), PNG_DPI)
    assert store is not None
    r = TelescopeResult(telescope_model, 60.0, None, {}, telescope_clamped_modes, None, None)
    figs = [
        *telescope_section_figures(r),
        *present_optimisation(optimisation, PresentContext(inputs)).figures,
    ]
    keys = [store.key(f) for f in figs]
    assert [f.key for f, k in zip(figs, keys, strict=True) if k is None] == []
    assert len({key_digest(k) for k in keys if k is not None}) == len(figs)
