"""Robust design (hexiso.uncertainty.robust, ``hexiso optimize --robust``)."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from design_texts import CUBIC
from hexiso.cli import main
from hexiso.design import PARAMETERS, design_preset, optimize
from hexiso.io.config import load_design
from hexiso.io.document import DesignDocument
from hexiso.isolator.note import note_design
from hexiso.uncertainty.kernel import NominalDesign, batch_modes, perturbed
from hexiso.uncertainty.robust import common_deviations, percentile_kappa, robust_optimize
from hexiso.uncertainty.run import MonteCarloTask, run_montecarlo
from hexiso.uncertainty.spec import Distribution, UncertaintySpec, Variation

#: 1 mm payload-joint errors: absolute joint errors cost less on a larger hexapod, which
#: note-di's flat direction allows at the same nominal kappa
SPEC = UncertaintySpec(
    (Variation("hexapod.payload_joints", Distribution("normal", 1e-3)),),
    samples=4096,
    seed=1,
    chunk_size=1024,
)


@pytest.fixture(scope="module")
def robust():
    problem = design_preset(note_design("cubic"), "note-di")  # the reference payload
    return problem, robust_optimize(problem, SPEC, percentile=99.0, samples=2048)


def test_the_robust_design_is_better_out_of_sample(robust) -> None:
    # sample-average approximation: judged on samples it was not optimised on
    _, r = robust
    other = replace(SPEC, seed=99)
    D = common_deviations(other, 4096)
    nominal = percentile_kappa(r.nominal.to_design_file(), other, D, 99.0)
    assert percentile_kappa(r.design, other, D, 99.0) < nominal - 0.02  # measured 0.031
    assert r.robust_kappa[1] < r.nominal_kappa[1]


def test_the_robust_design_keeps_the_problems_constraints(robust) -> None:
    # note-di: decoupled, rotationally isotropic, so its nominal kappa is the optimum's
    # (the flat direction of note-di, docs/optimization.md)
    _, r = robust
    assert r.robust_kappa[0] == pytest.approx(r.nominal_kappa[0], rel=1e-6)
    zero = np.zeros((1, len(SPEC.names)))
    m = batch_modes(perturbed(NominalDesign.from_design(r.design), SPEC, zero))
    assert abs(m["h_minus_hstar_m"][0]) < 1e-9


def test_common_random_numbers_are_the_runs_first_samples(robust) -> None:
    # the percentile of the approximation is that of the Monte Carlo run's first samples
    _, r = robust
    res = run_montecarlo(MonteCarloTask(NominalDesign.from_design(r.design), SPEC, None))
    kappa = res.outputs["kappa"][: r.samples]
    D = common_deviations(SPEC, r.samples)
    assert percentile_kappa(r.design, SPEC, D, 99.0) == pytest.approx(
        float(np.percentile(kappa, 99.0)), rel=1e-12
    )


def test_optimize_robust_cli(tmp_path, capsys) -> None:
    design = tmp_path / "d.toml"
    design.write_text(
        CUBIC
        + "\n[uncertainty]\nsamples = 1024\nseed = 2\n[uncertainty.vary]\n"
        + '"hexapod.payload_joints" = { sigma = 1e-3 }\n'
    )
    out_dir = tmp_path / "out"
    args = ["optimize", str(design), "--problem", "note-di", "--robust", "--json"]
    assert main([*args, "--robust-samples", "512", "--out", str(out_dir)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert json.loads((out_dir / "optimum.json").read_text()) == out
    assert out["samples"] == 512 and out["percentile"] == 99.0 and out["evaluations"] > 1

    # the nominal design: the plain optimum of the file's problem
    doc = DesignDocument.load(design)
    problem = doc.problem("note-di")
    nominal = optimize(problem)
    assert out["nominal"]["design"] == pytest.approx(
        {k: nominal.design[k] for k in PARAMETERS}, rel=1e-12
    )
    assert out["nominal"]["kappa"] == pytest.approx(nominal.kappa_all, rel=1e-12)

    # the robust design: the one written to optimum.toml, with the nominal's stiffness
    robust = load_design(out_dir / "optimum.toml")
    assert robust.hexapod.parameters is not None
    values = out["robust"]["design"]
    assert set(values) == set(PARAMETERS)
    assert {k: values[k] for k in PARAMETERS[:5]} == pytest.approx(
        robust.hexapod.parameters.as_dict(), rel=1e-12
    )
    assert values["stiffness"] == pytest.approx(nominal.stiffness, rel=1e-12)
    assert np.allclose(robust.stiffness, nominal.stiffness, rtol=1e-12)
    shifted = problem.payload.shifted(values["payload_offset"])
    assert np.allclose(robust.payload.mass_matrix(), shifted.mass_matrix(), rtol=1e-12)

    # kappa and its 99th percentile, evaluated here on the run's first 512 samples
    spec = doc.uncertainty(doc.design())
    assert spec is not None
    D = common_deviations(spec, 512)
    for name, d in (("nominal", nominal.to_design_file()), ("robust", robust)):
        at_nominal = batch_modes(perturbed(NominalDesign.from_design(d), spec, 0 * D[:1]))
        assert out[name]["kappa"] == pytest.approx(float(at_nominal["kappa"][0]), rel=1e-9)
        assert out[name]["kappa_percentile"] == pytest.approx(
            percentile_kappa(d, spec, D, 99.0), rel=1e-9
        ), name
    assert out["robust"]["kappa_percentile"] < out["nominal"]["kappa_percentile"]

    assert main([*args, "--percentile", "0"]) == 2
    design.write_text(CUBIC)
    assert main(args) == 2
    assert "uncertainty" in capsys.readouterr().err
