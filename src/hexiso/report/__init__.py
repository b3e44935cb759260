"""The report of a study: presenters turn step results into a document, writers write it.

- :mod:`hexiso.report.document`: the document model (:class:`Presentation`,
  :class:`Table`, :class:`FigureItem`, :class:`FigureSpec`, :class:`ExtraFile`,
  :class:`Check`, blocks);
- :mod:`hexiso.report.presenters`: one presenter per step result;
- :mod:`hexiso.report.figures`: the figures (matplotlib);
- :mod:`hexiso.report.results`: :func:`present_study`, the :class:`StudyReport` that the
  report, ``results.json`` and the command-line summary read;
- :mod:`hexiso.report.render`: the figures saved as PNG and SVG, shared between forked
  processes; :mod:`hexiso.report.figcache`: rendered figures kept in the model cache;
- :mod:`hexiso.report.layout` and :mod:`hexiso.report.writers`: Markdown, HTML, CSV,
  figures, JSON and the atomic :func:`write_report`.
"""

from __future__ import annotations

from hexiso.report.document import (
    Check,
    ExtraFile,
    FigureItem,
    FigureSpec,
    Presentation,
    Table,
)
from hexiso.report.layout import report_blocks
from hexiso.report.presenters import PresentContext, Presenter, default_presenters
from hexiso.report.results import PresentedStep, StudyReport, present_study
from hexiso.report.writers import (
    REPORT_FILES,
    check_output_dir,
    render_html,
    render_markdown,
    to_json,
    write_report,
)

__all__ = [
    "REPORT_FILES",
    "Check",
    "ExtraFile",
    "FigureItem",
    "FigureSpec",
    "PresentContext",
    "Presentation",
    "PresentedStep",
    "Presenter",
    "StudyReport",
    "Table",
    "check_output_dir",
    "default_presenters",
    "present_study",
    "render_html",
    "render_markdown",
    "report_blocks",
    "to_json",
    "write_report",
]
