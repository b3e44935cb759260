"""Presenter of the ``requirement`` step: the budget-optimal design beside the study's
designs, its constraints, what the search can claim, the design file."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from hexiso.report.document import Check, ExtraFile, FigureItem, Presentation, Table, figure_spec
from hexiso.report.presenters.common import PresentContext, toml_file
from hexiso.study.steps.requirement import HYBRID_OPTIMUM_KEY, OPTIMUM_KEY, RequirementStepResult

__all__ = ["present_requirement", "requirement_figures"]


def _problem_text(r: RequirementStepResult) -> str:
    p = r.run.setup.evaluator.problem
    variables = ", ".join(f"{b.name} {b.lower:g}-{b.upper:g}" for b in p.bounds)
    asked = ", ".join(p.constraint_names) or "none"
    where = "the default problem" if r.defaulted else "the design file's [design]"
    return (
        f"The isolator that minimises the budget's worst case (its sources through its bus, "
        f"each tonal source at its exact worst speed) over {variables} (SI: m, deg, N/m, "
        f"N s/m; {where}), the others from {r.run.setup.fixed_from}; constraints: {asked}"
        + (f" (lowest isolator mode >= {p.min_isolator_hz:.4g} Hz)" if p.min_isolator_hz else "")
        + f". A Sobol sample of {len(r.run.result.sample)} designs, then COBYLA "
        f"({p.max_evaluations} evaluations at most)."
    )


def _tables(r: RequirementStepResult) -> tuple[Table, ...]:
    from hexiso.services.requirement import (
        CONSTRAINT_HEADER,
        DESIGN_HEADER,
        constraint_rows,
        design_rows,
    )

    run = r.run
    rows = design_rows(run, r.labels[OPTIMUM_KEY] + f" ({run.result.status})")
    if r.hybrid is not None:
        h = r.hybrid
        mine = design_rows(h, r.labels[HYBRID_OPTIMUM_KEY] + f" ({h.result.status})")
        # its row after the passive optimum's, and the study's own hybrid (on the adopted
        # design) evaluated by the same constraints
        rows = [rows[0], mine[0], *rows[1:]]
        keys = list(h.references)
        if "hybrid" in keys:
            rows.append(mine[1 + keys.index("hybrid")])
    out = [
        Table(
            "requirement-designs",
            "Design to the requirement: the budget-optimal design beside the study's, each "
            "evaluated by the same budget and constraints",
            DESIGN_HEADER,
            tuple(tuple(x) for x in rows),
            "mm, deg, N/m, N s/m, Hz, arcsec (object space)",
        )
    ]
    if run.result.best.constraints:
        out.append(
            Table(
                "requirement-constraints",
                "Constraints of the budget-optimal design (margin: relative to the limit)",
                CONSTRAINT_HEADER,
                tuple(tuple(x) for x in constraint_rows(run.result.best)),
                "as stated per row",
            )
        )
    return tuple(out)


def merged_budget(r: RequirementStepResult) -> Any:
    """The budget step's budget with the optimum's as configuration :data:`OPTIMUM_KEY`
    (and the hybrid optimum's as :data:`HYBRID_OPTIMUM_KEY`)."""
    study = r.budget.budget
    runs = {OPTIMUM_KEY: r.run} | ({HYBRID_OPTIMUM_KEY: r.hybrid} if r.hybrid else {})
    sources, modes, grids = dict(study.sources), dict(study.modes_hz), dict(study.grids)
    for key, run in runs.items():
        full = run.full_budget
        sources[key] = full.sources["design"]
        modes[key] = full.modes_hz["design"]
        if "design" in full.grids:
            grids[key] = full.grids["design"]
    return replace(study, sources=sources, modes_hz=modes, grids=grids)


def requirement_figures(r: RequirementStepResult) -> tuple[FigureItem, ...]:
    """The worst case against wheel speed of each design with the requirement, and the
    worst case against the lowest isolator mode (the sampled front, the designs marked)."""
    from hexiso.optics.budget_plots import plot_rms_against_speed
    from hexiso.requirement.plots import plot_front

    run = r.run
    out = []
    worst = run.full_budget.worst_sweep("design")
    keys = [
        OPTIMUM_KEY,
        *([HYBRID_OPTIMUM_KEY] if r.hybrid is not None else []),
        *(k for k in r.labels if k in r.budget.budget.sources and k not in ("none", "fsm")),
    ]
    if worst is not None and worst[1].speeds_rpm.size > 1:
        out.append(
            FigureItem(
                "requirement-speed",
                figure_spec(
                    plot_rms_against_speed, merged_budget(r), worst[0], keys, labels=r.labels
                ),
                f"RMS line of sight of {worst[0]} against wheel speed (arcsec, log; rpm), each "
                "design, the worst speed marked, the requirement drawn: the budget-optimal "
                "design beside the study's.",
            )
        )
    labels = {k: e.label for k, e in run.setup.references.items()}
    marks = {
        r.labels[OPTIMUM_KEY]: run.result.best,
        **({r.labels[HYBRID_OPTIMUM_KEY]: r.hybrid.result.best} if r.hybrid else {}),
        **{labels[k]: e for k, e in run.references.items()},
    }
    out.append(
        FigureItem(
            "requirement-front",
            figure_spec(
                plot_front,
                [fp.best for fp in run.front],
                marks,
                run.setup.evaluator.budget.requirement_arcsec,
                others=r.sampled_front,
                others_label="the evaluated designs none beats on both",
            ),
            "Worst-case RMS line of sight against the lowest isolator mode (arcsec, Hz; log-log): "
            + (
                f"the front (the optimum for {len(run.front)} lower bounds of the lowest mode, "
                "from the problem's up), "
                if run.front
                else "(the front is left out of the quick study) "
            )
            + "grey the designs the search evaluated that none beats on both (those meeting "
            "the other constraints), the budget-optimal and the study's designs marked, the "
            "requirement drawn.",
        )
    )
    return tuple(out)


def _file(r: RequirementStepResult) -> ExtraFile:
    from hexiso.io.writers import isolator_to_dict

    best = r.run.result.best
    iso = r.run.setup.evaluator.isolator(best.values)
    payload = next(iter(r.run.setup.references.values())).design.payload
    doc = isolator_to_dict(iso, payload)
    return toml_file(
        "designs/budget-optimal.toml",
        f"the budget-optimal design ({best.worst_los_arcsec:.3g} arcsec worst case)",
        doc,
        f"the design to the requirement, written by hexiso study: worst case "
        f"{best.worst_los_arcsec:.6e} arcsec, lowest isolator mode "
        f"{best.lowest_isolator_hz:.6g} Hz\n[payload]: the telescope's rigid mass properties",
    )


def present_requirement(r: RequirementStepResult, ctx: PresentContext) -> Presentation:
    """The design to the requirement section."""
    run = r.run
    res = run.result
    best = res.best
    first = next(iter(run.references), None)
    text = (
        _problem_text(r),
        f"{res.statement[0].upper() + res.statement[1:]}. {res.evaluations} designs in "
        f"{res.seconds:.1f} s ({res.rate_per_s:.3g} per s, on {res.executor}).",
    )
    checks: tuple[Check, ...] = (
        Check(
            "the optimum's worst case by the general budget within 1e-9 of the search's",
            run.full_check_error <= 1e-9,
            f"{run.full_check_arcsec:.9e} vs {best.worst_los_arcsec:.9e} arcsec",
        ),
        Check(
            "the budget-optimal design meets every constraint",
            res.status == "optimal",
            ", ".join(
                f"{k} {v:.4g} (limit {lim:.4g})" for k, (v, lim, _) in best.constraints.items()
            ),
        ),
    )
    highlight = (
        f"Designed to the requirement: {best.worst_los_arcsec:.3g} arcsec worst case ({res.status})"
        + (
            f", against {run.references[first].worst_los_arcsec:.3g} for "
            f"{run.setup.references[first].label}"
            if first is not None
            else ""
        )
        + "."
    )
    numbers = {**run.as_dict(), "sampled_front": [e.as_dict() for e in r.sampled_front]}
    if r.hybrid is not None:
        h = r.hybrid
        numbers["hybrid"] = {k: v for k, v in h.as_dict().items() if k != "front"}
        checks += (
            Check(
                "the hybrid optimum's worst case by the general budget within 1e-9",
                h.full_check_error <= 1e-9,
                f"{h.full_check_arcsec:.9e} vs {h.result.best.worst_los_arcsec:.9e} arcsec",
            ),
        )
        highlight += (
            f" The budget-optimal hybrid: {h.result.best.worst_los_arcsec:.3g} arcsec "
            f"({h.result.status}, gain {h.result.best.values['gain']:.4g})."
        )
    return Presentation(
        text=text,
        numbers=numbers,
        tables=_tables(r),
        figures=(),
        files=(_file(r),),
        checks=checks,
        highlights=(highlight,),
    )
