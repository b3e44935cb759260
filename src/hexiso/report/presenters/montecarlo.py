"""Presenter of the ``montecarlo`` step: percentiles, the requirement's probability,
histograms and scatter plots."""

from __future__ import annotations

from hexiso.report.document import Check, FigureItem, Presentation, Table, figure_spec
from hexiso.report.presenters.common import PresentContext
from hexiso.study.steps.montecarlo import MonteCarloStepResult

__all__ = ["present_montecarlo"]

_PERCENTILES = ("p1", "p5", "p50", "p95", "p99")
#: The quantities drawn for the study's default tolerances.
_DEFAULT_SHOWN = ("worst_los_arcsec", "spread_los_arcsec", "f1_hz", "kappa")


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
        "Hz (f1_hz .. f6_hz), m (h_minus_hstar_m), dB (t_10hz_db, t_100hz_db), arcsec "
        "(worst_los_arcsec, spread_los_arcsec), kappa unitless",
    )


def _figures(r: MonteCarloStepResult) -> tuple[FigureItem, ...]:
    """The histograms and the scatter (the default run: the budget's quantities, f1 and
    kappa only)."""
    from hexiso.uncertainty.plots import plot_histograms, plot_scatter

    s, res = r.summary, r.result
    shown = dict(res.outputs)
    what = "the six frequencies (Hz), kappa and h - h* (m)"
    if r.defaulted:  # the default run: the budget's quantities, kappa and f1 (a few draws)
        shown = {q: v for q, v in res.outputs.items() if q in _DEFAULT_SHOWN}
        what = "the budget's worst case and spread RMS (arcsec), f1 (Hz) and kappa"
    elif "worst_los_arcsec" in shown:
        what += ", the budget's worst case and spread RMS (arcsec)"
    return (
        FigureItem(
            "montecarlo-histograms",
            figure_spec(plot_histograms, shown, s["percentiles"]),
            f"Histograms of {what} over the samples, with the 1st, 50th and 99th percentiles",
        ),
        FigureItem(
            "montecarlo-scatter",
            figure_spec(plot_scatter, res.inputs, shown, s["rank_correlations"]),
            "Each output against the input that drives it most (largest rank correlation)",
        ),
    )


def present_montecarlo(r: MonteCarloStepResult, ctx: PresentContext) -> Presentation:
    """The Monte Carlo section."""

    s = r.summary
    res = r.result
    from hexiso.study.steps.montecarlo import tolerances_text

    tol = tolerances_text(res.spec)
    if r.defaulted:
        where = (
            f"The study's default tolerances ({tol}; the design file has no [uncertainty] "
            "section: give one to state yours, docs/montecarlo.md)"
        )
    else:
        where = f"The tolerances of the design file's [uncertainty] section ({tol})"
    text = [
        f"{where} applied to {r.design_name}: {s['samples']} samples in "
        f"{s['seconds']:.1f} s. Rank correlations name the inputs that drive each output."
    ]
    pct = s["percentiles"].get("worst_los_arcsec")
    if pct is not None:
        text.append(
            "The jitter budget of every sample (the budget section's sources through its "
            f"bus): worst case p50 {pct['p50']:.3g}, p99 {pct['p99']:.3g} arcsec "
            f"(nominal {s.get('nominal', {}).get('worst_los_arcsec', float('nan')):.3g}); "
            f"with {s['samples']} samples the p99 is close to their largest value (state "
            "more samples in [uncertainty] for a tail estimate)."
        )
    checks: list[Check] = []
    req = s.get("requirement")
    if req:
        lo, hi = req["confidence_interval_95"]
        what = " and ".join(req["requirements"])
        text.append(
            f"P({what}) = {req['probability']:.4f} (95 % Wilson interval {lo:.4f} to {hi:.4f})."
        )
        if r.defaulted:  # a handful of samples cannot show 0.99: the verdict shows p99
            text.append(
                f"With {s['samples']} samples the 95 % interval cannot show a probability "
                "of 0.99; an [uncertainty] section with more samples can."
            )
        else:
            checks.append(
                Check(
                    f"the requirements ({what}) met with probability >= 0.99 (lower 95 % bound)",
                    lo >= 0.99,
                    f"P = {req['probability']:.4f}, 95 % interval {lo:.4f} to {hi:.4f}",
                )
            )
    figures = _figures(r)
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
