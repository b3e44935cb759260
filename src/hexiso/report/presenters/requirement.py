"""Presenter of the ``requirement`` step: the budget-optimal design beside the study's
designs, its constraints, what the search can claim, the design file."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from hexiso.report.document import Check, ExtraFile, FigureItem, Presentation, Table, figure_spec
from hexiso.report.presenters.common import PresentContext, toml_file
from hexiso.study.steps.requirement import OPTIMUM_KEY, RequirementStepResult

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
    """The budget step's budget with the optimum's as configuration :data:`OPTIMUM_KEY`."""
    study, full = r.budget.budget, r.run.full_budget
    return replace(
        study,
        sources={**study.sources, OPTIMUM_KEY: full.sources["design"]},
        modes_hz={**study.modes_hz, OPTIMUM_KEY: full.modes_hz["design"]},
        grids={
            **study.grids,
            **({OPTIMUM_KEY: full.grids["design"]} if "design" in full.grids else {}),
        },
    )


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
    from hexiso.io.writers import design_to_dict

    best = r.run.result.best
    iso = r.run.setup.evaluator.isolator(best.values)
    payload = next(iter(r.run.setup.references.values())).design.payload
    doc = design_to_dict(iso.hexapod, payload, best.values["stiffness"], best.values["damping"])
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
    checks = (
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
    return Presentation(
        text=text,
        numbers=numbers,
        tables=_tables(r),
        figures=(),
        files=(_file(r),),
        checks=checks,
        highlights=(highlight,),
    )
