"""The mirrors' deformation in the pupil and its dynamic budget, on the built-in telescope
at the CI mesh under the example budget's sources (examples/budget: the wheels, a
cryocooler, a measured base acceleration) on the cubic isolator of note Table 4.

The machinery that takes the sources onto the Zernike terms is checked against the line
of sight's own budget: given the image-motion rows in place of the terms, it must give
each source's line of sight (the general solve against the budget's condensed one; the
fixed lines and the broadband source exactly, the wheels at their sampled speeds no
higher than at the exact worst speed)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from hexiso.infra.cache import ModelCache
from hexiso.io.document import DesignDocument
from hexiso.isolator.note import note_design
from hexiso.optics.surface_fit import rigid_body_basis
from hexiso.optics.wfe import builtin_mirrors, mirror_wavefront, wavefront_budget
from hexiso.services.budget import run_budget
from hexiso.services.telescope import Telescope, jitter_analysis
from hexiso.units import ARCSEC

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "budget"
#: The CI mesh of the built-in telescope, m (tests/conftest.py's CI_TELESCOPE_MESH).
MESH = 0.06


@pytest.fixture(scope="module")
def case(tmp_path_factory: pytest.TempPathFactory):
    folder = tmp_path_factory.mktemp("wfe")
    shutil.copy(EXAMPLE / "base_acceleration.csv", folder)
    text = (EXAMPLE / "budget.toml").read_text(encoding="utf-8")
    text = text.replace("speed_points = 121", "speed_points = 41")
    (folder / "budget.toml").write_text(text, encoding="utf-8")
    doc = DesignDocument.load(folder / "budget.toml")
    settings = doc.jitter_settings()
    inputs = doc.budget_inputs(settings, doc.psd(covering=settings))
    telescope = Telescope.built_in(doc.telescope_design(), MESH, ModelCache.default())
    iso = {"cubic": note_design("cubic").isolator(0.05)}
    analysis = jitter_analysis(telescope, iso, settings)
    return telescope, analysis, inputs


def test_a_rigid_motion_of_the_telescope_deforms_no_mirror(case) -> None:
    telescope, _, _ = case
    se = telescope.superelement
    w = mirror_wavefront(se, builtin_mirrors(telescope.design), terms=36)
    T = np.array([1e-5, -2e-5, 3e-5, 2e-5, -1e-5, 4e-5])  # the interface's motion, m, rad
    for name, m in builtin_mirrors(telescope.design).items():
        d = np.asarray(se.recovery[m.node_set])[:, :6] @ T
        # the recovery of a rigid interface motion is the rigid motion of the nodes
        X = np.asarray(se.coordinates[m.node_set])
        np.testing.assert_allclose(d, rigid_body_basis(X) @ T, rtol=1e-10, atol=0)
        assert np.abs(w.surface_rows[name][:, :6] @ T).max() < 1e-12 * np.abs(d).max()


def test_the_source_machinery_gives_the_line_of_sight_budget(case) -> None:
    _, analysis, inputs = case
    budget = run_budget(analysis, inputs)
    model = analysis.models["cubic"]
    rows = np.asarray(model.output_matrix, float)  # image motion dx, dy (m)
    got = wavefront_budget(
        analysis, rows, inputs.sources, inputs.bus, budget.frequencies_hz,
        speed_points=inputs.settings.speed_points, first_kept=1,
    ).configurations["cubic"]  # fmt: skip
    for name, s in budget.sources["cubic"].items():
        los = got.source_rms_m[name] / (analysis.efl * ARCSEC)
        if s.sweep is not None and s.sweep.speeds_rpm.size > 1:  # wheels: sampled speeds
            assert los <= s.worst_arcsec * (1 + 1e-9)
            assert los >= 0.98 * s.worst_arcsec
        else:
            assert los == pytest.approx(s.worst_arcsec, rel=1e-9), name


def test_the_dynamic_wfe_and_its_terms(case) -> None:
    telescope, analysis, inputs = case
    w = mirror_wavefront(telescope.superelement, builtin_mirrors(telescope.design))
    budget = run_budget(analysis, inputs)
    wfe = wavefront_budget(
        analysis, w.pupil_rows, inputs.sources, inputs.bus, budget.frequencies_hz,
        speed_points=inputs.settings.speed_points,
    )  # fmt: skip
    assert set(wfe.configurations) == set(analysis.models) - {"fsm"}
    iso, hard = wfe.configurations["cubic"], wfe.configurations["none"]
    assert 0 < iso.rms_m < hard.rms_m  # the isolator cuts the deformation too
    top = iso.top_terms(3)
    assert all(j >= 5 for j, _ in top) and top[0][1] >= top[1][1] >= top[2][1]
    d = iso.as_dict()
    assert d["rms_wfe_m"] == pytest.approx(np.sqrt(np.sum(np.square(d["term_rms_m"][4:]))))
    # where each top term peaks, and the coupled mode nearest (one of the model's)
    modes = analysis.models["cubic"].natural_frequencies_hz()
    f = budget.frequencies_hz
    for t in d["top_terms"]:
        assert f[0] <= t["peak_hz"] <= f[-1]
        assert np.min(np.abs(modes - t["coupled_mode_hz"])) == 0.0
        near = modes[np.argmin(np.abs(np.log(modes[modes > 0] / t["peak_hz"])))]
        assert t["coupled_mode_hz"] == near


def test_an_exported_telescope_with_its_surfaces_gives_the_same_wfe(case, tmp_path) -> None:
    """The built-in telescope written to a superelement file with its mirrors' surface
    points (/surfaces) and read back: the imported path's WFE is the built-in path's."""
    from hexiso.io.superelement import read_superelement_file, write_superelement_file
    from hexiso.optics.image_quality import OpticsSettings
    from hexiso.optics.imported import telescope_reduced_model
    from hexiso.services.wavefront import mirrors_of, run_wavefront

    telescope, analysis, inputs = case
    model = telescope_reduced_model(telescope.superelement, telescope.design)
    path = write_superelement_file(tmp_path / "telescope.h5", model)
    imported = read_superelement_file(path)
    assert [s.name for s in imported.model.surfaces] == ["primary", "secondary"]
    other = Telescope.from_file(imported)
    iso = {"cubic": note_design("cubic").isolator(0.05)}
    analysis2 = jitter_analysis(other, iso, analysis.settings)
    optics = OpticsSettings()

    def wfe(t, a):
        b = run_budget(a, inputs)
        return run_wavefront(t.superelement, mirrors_of(t.design, t.imported), a, inputs, b,
                             optics).as_dict()  # fmt: skip

    built, back = wfe(telescope, analysis), wfe(other, analysis2)
    for c, v in built["configurations"].items():
        assert back["configurations"][c]["rms_wfe_m"] == pytest.approx(v["rms_wfe_m"], rel=1e-9)
        np.testing.assert_allclose(back["configurations"][c]["term_rms_m"], v["term_rms_m"],
                                   rtol=1e-9, atol=1e-9 * v["rms_wfe_m"])  # fmt: skip
    assert back["terms_fitted"] == built["terms_fitted"]


def test_surface_rows_that_do_not_move_rigidly_are_refused(case, tmp_path) -> None:
    from dataclasses import replace

    from hexiso.errors import InputError
    from hexiso.io.superelement import read_superelement_file, write_superelement_file
    from hexiso.optics.imported import telescope_reduced_model

    telescope, _, _ = case
    model = telescope_reduced_model(telescope.superelement, telescope.design)
    s = model.surfaces[0]
    shifted = replace(s, coordinates=s.coordinates + np.array([0.0, 0.0, 0.01]))  # 10 mm off
    path = write_superelement_file(tmp_path / "bad.h5", replace(model, surfaces=(shifted,)))
    with pytest.raises(InputError) as err:
        read_superelement_file(path)
    assert err.value.field == "surfaces/primary/rows"


def test_the_load_cases_through_the_rows_are_the_line_of_sight(case) -> None:
    """The note's load cases onto the image-motion rows give the jitter analysis' own line
    of sight (its transmissibility path), each case's largest value over the sweep."""
    from hexiso.optics.wfe import load_case_wavefront

    _, analysis, _ = case
    f = analysis.frequencies()
    los = analysis.run(f)
    rows = np.asarray(analysis.models["cubic"].output_matrix, float)
    got = load_case_wavefront(analysis, rows, f, first_kept=1)
    for config in ("none", "cubic"):
        for name, v in got[config].items():
            curve = los.los_arcsec(name, config)
            amplitude = v["peak_rms_wfe_m"] * np.sqrt(2.0) / (analysis.efl * ARCSEC)
            assert amplitude == pytest.approx(float(curve.max()), rel=1e-9), (config, name)
            assert v["at_hz"] == f[int(np.argmax(curve))]


def test_each_mirrors_own_wfe_is_the_pupils_when_alone(case) -> None:
    """A mirror's own WFE (its sag error doubled) is the pupil's when it is the only
    mirror; the two mirrors' own add to no more than the pupil's with both in phase."""
    from hexiso.optics.image_quality import OpticsSettings
    from hexiso.services.wavefront import run_wavefront

    telescope, analysis, inputs = case
    budget = run_budget(analysis, inputs)
    mirrors = builtin_mirrors(telescope.design)
    both = run_wavefront(telescope.superelement, mirrors, analysis, inputs, budget,
                         OpticsSettings())  # fmt: skip
    for name in mirrors:
        alone = run_wavefront(telescope.superelement, {name: mirrors[name]}, analysis, inputs,
                              budget, OpticsSettings())  # fmt: skip
        for c, v in alone.as_dict()["configurations"].items():
            assert v[f"{name}_rms_wfe_m"] == pytest.approx(v["rms_wfe_m"], rel=1e-12)
            assert both.image[c][f"{name}_rms_wfe_m"] == pytest.approx(v["rms_wfe_m"], rel=1e-12)
    for v in both.as_dict()["configurations"].values():
        assert v["rms_wfe_m"] <= (v["primary_rms_wfe_m"] + v["secondary_rms_wfe_m"]) * (1 + 1e-9)


def test_the_fit_residual_falls_with_more_terms(case) -> None:
    """What the Zernike fit leaves of each mode's deformation (a share of its RMS, in
    [0, 1]): no more with 36 terms than with 10, and for some modes of the primary less
    than half."""
    from hexiso.optics.image_quality import OpticsSettings
    from hexiso.services.wavefront import run_wavefront

    telescope, analysis, inputs = case
    budget = run_budget(analysis, inputs)
    mirrors = builtin_mirrors(telescope.design)

    def residual(terms: int) -> dict:
        run = run_wavefront(telescope.superelement, mirrors, analysis, inputs, budget,
                            OpticsSettings(zernike_terms=terms))  # fmt: skip
        return run.fit_residual

    few, many = residual(10), residual(36)
    for name in mirrors:
        assert np.all((many[name] >= 0) & (many[name] <= few[name] + 1e-12))
        assert np.all(few[name] <= 1.0 + 1e-12)
    assert np.any(many["primary"] < 0.5 * few["primary"])
