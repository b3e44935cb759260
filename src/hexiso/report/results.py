"""A presented study: every step's presentation, the checks, the timings, results.json."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from hexiso.report.document import Check, Presentation, Table
from hexiso.report.presenters import PresentContext, Presenter, default_presenters, present_result
from hexiso.study.step import StepRecord, StudyResult

__all__ = ["PresentedStep", "StudyReport", "present_study"]


@dataclass(frozen=True, eq=False)
class PresentedStep:
    """A finished step with its presentation.

    Attributes
    ----------
    record : StepRecord
        The step, its typed result and its times.
    presentation : Presentation
    """

    record: StepRecord
    presentation: Presentation

    @property
    def name(self) -> str:
        """The step's name."""
        return self.record.step.name

    @property
    def title(self) -> str:
        """The section's heading: the presentation's own, else the step's title."""
        return self.presentation.title or self.record.step.title


@dataclass(frozen=True, eq=False)
class StudyReport:
    """A study and the presentation of each step: what the report, ``results.json`` and
    the command-line summary read.

    Attributes
    ----------
    study : StudyResult
    steps : tuple of PresentedStep
        In the order the steps ran.
    """

    study: StudyResult
    steps: tuple[PresentedStep, ...]

    def step(self, name: str) -> PresentedStep:
        """A step by name (KeyError if it did not run)."""
        for s in self.steps:
            if s.name == name:
                return s
        raise KeyError(name)

    def checks(self) -> list[tuple[str, Check]]:
        """Every check as (step name, check)."""
        return [(s.name, c) for s in self.steps for c in s.presentation.checks]

    def failed_checks(self) -> list[tuple[str, Check]]:
        """The checks not met."""
        return [(n, c) for n, c in self.checks() if not c.passed]

    def timing_table(self) -> Table:
        """The per-stage timing table, s."""
        rows = [(s, st, f"{t:.2f}") for s, st, t in self.study.timing_rows()]
        rows.append(("study", "(total)", f"{self.study.seconds:.2f}"))
        return Table(
            "timings",
            "Where the time goes: wall time per step and sub-stage",
            ("step", "stage", "seconds"),
            tuple(rows),
            "s",
        )

    def as_dict(self) -> dict[str, Any]:
        """All numbers of the study (the content of ``results.json``)."""
        from hexiso._version import __version__

        steps: dict[str, Any] = {}
        for s in self.steps:
            p = s.presentation
            steps[s.name] = {
                "title": s.title,
                "status": p.status,
                "seconds": s.record.seconds,
                "numbers": dict(p.numbers),
                "checks": [c.as_dict() for c in p.checks],
                "highlights": list(p.highlights),
                "tables": {t.key: t.as_dict() for t in p.tables},
                "figures": {f.key: f.caption for f in p.figures},
                "files": {f.path: f.description for f in p.files},
            }
        study = self.study
        verdict = steps.get("verdict", {}).get("numbers", {})
        out: dict[str, Any] = {
            "hexiso_version": __version__,
            "started": study.started,
            "settings": study.inputs.settings.as_dict(),
            "inputs": study.inputs.as_dict(),
        }
        # the designs and the verdict come from the verdict step (left out without), the
        # evaluated configurations from the line of sight
        lifted = ("adopted_design", "your_design")
        for key in lifted:
            if key in verdict:
                out[key] = verdict[key]
        if any(k not in lifted for k in verdict):
            out["verdict"] = {k: v for k, v in verdict.items() if k not in lifted}
        configurations = steps.get("jitter", {}).get("numbers", {}).get("configurations")
        if configurations:
            out["configurations"] = configurations
        return out | {
            "steps": steps,
            "checks_failed": [{"step": s, **c.as_dict()} for s, c in self.failed_checks()],
            "timings": [{"step": s, "stage": st, "seconds": t} for s, st, t in study.timing_rows()],
            "total_seconds": study.seconds,
        }


def present_study(
    study: StudyResult, presenters: Mapping[type, Presenter] | None = None
) -> StudyReport:
    """Present every step of a study, in the order they ran.

    Parameters
    ----------
    study : StudyResult
    presenters : mapping of type to presenter, optional
        Presenters of user result types (added to :func:`default_presenters`).

    Returns
    -------
    StudyReport
    """
    known = {**default_presenters(), **(presenters or {})}
    done: list[PresentedStep] = []
    for rec in study.records:
        ctx = PresentContext(study.inputs, tuple((s.name, s.presentation) for s in done))
        done.append(PresentedStep(rec, present_result(rec.step.name, rec.result, ctx, known)))
    return StudyReport(study, tuple(done))
