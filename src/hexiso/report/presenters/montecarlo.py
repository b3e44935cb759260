"""Presenter of the ``montecarlo`` step: percentiles, the requirement's probability,
histograms and scatter plots."""

from __future__ import annotations

from hexiso.report.document import Check, FigureItem, Presentation, Table, figure_spec
from hexiso.report.presenters.common import PresentContext
from hexiso.study.steps.montecarlo import MonteCarloStepResult

__all__ = ["present_montecarlo"]

_PERCENTILES = ("p1", "p5", "p50", "p95", "p99")


def _table(r: MonteCarloStepResult) -> Table:
    s = r.summary
    rows = tuple(
        (
            q,
            *(f"{s['percentiles'][q][k]:.6g}" for k in _PERCENTILES),
            f"{s['mean'][q]:.6g}",
            f"{s['std'][q]:.3g}",
        )
        for q in s["percentiles"]
    )
    return Table(
        "montecarlo-percentiles",
        f"Monte Carlo of {r.design_name}: {s['samples']} samples ({s['method']}, seed {s['seed']})",
        ("quantity", *_PERCENTILES, "mean", "std"),
        rows,
        "Hz (f1_hz .. f6_hz), m (h_minus_hstar_m), dB (t_10hz_db, t_100hz_db), kappa unitless",
    )


def present_montecarlo(r: MonteCarloStepResult, ctx: PresentContext) -> Presentation:
    """The Monte Carlo section."""
    from hexiso.uncertainty.plots import plot_histograms, plot_scatter

    s = r.summary
    res = r.result
    keys = ", ".join(v.key for v in res.spec.variations)
    text = [
        f"The tolerances of the design file's [uncertainty] section ({keys}) applied to "
        f"{r.design_name}: {s['samples']} samples in {s['seconds']:.1f} s "
        "(docs/montecarlo.md). Rank correlations name the inputs that drive each output."
    ]
    checks: list[Check] = []
    req = s.get("requirement")
    if req:
        lo, hi = req["confidence_interval_95"]
        what = " and ".join(req["requirements"])
        text.append(
            f"P({what}) = {req['probability']:.4f} (95 % Wilson interval {lo:.4f} to {hi:.4f})."
        )
        checks.append(
            Check(
                f"the requirements ({what}) met with probability >= 0.99 (lower 95 % bound)",
                lo >= 0.99,
                f"P = {req['probability']:.4f}, 95 % interval {lo:.4f} to {hi:.4f}",
            )
        )
    figures = (
        FigureItem(
            "montecarlo-histograms",
            figure_spec(plot_histograms, res.outputs, s["percentiles"]),
            "Histograms of the six frequencies (Hz), kappa and h - h* (m) over the samples, "
            "with the 1st, 50th and 99th percentiles",
        ),
        FigureItem(
            "montecarlo-scatter",
            figure_spec(plot_scatter, res.inputs, res.outputs, s["rank_correlations"]),
            "Each output against the input that drives it most (largest rank correlation)",
        ),
    )
    return Presentation(
        text=tuple(text),
        numbers=dict(s),
        tables=(_table(r),),
        figures=figures,
        checks=tuple(checks),
        title=f"Monte Carlo: {r.design_name} under its tolerances",
        highlights=(
            f"Monte Carlo ({s['samples']} samples): kappa p99 "
            f"{s['percentiles']['kappa']['p99']:.4f} (nominal median "
            f"{s['percentiles']['kappa']['p50']:.4f}).",
        ),
    )
