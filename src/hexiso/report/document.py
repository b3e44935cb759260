"""The document model of the report: what a presenter makes of a step result.

A :class:`Presentation` holds what the report shows of one step: paragraphs, tables
(:class:`Table`), figures (:class:`FigureItem`), extra files (:class:`ExtraFile`),
checks (:class:`Check`), highlights for the summary and the numbers of ``results.json``.
The writers lay presentations out as blocks (:class:`Heading`, :class:`Paragraph`,
:class:`Bullets`, :class:`TableBlock`, :class:`FigureBlock`) and render them.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from hexiso.infra.text import format_value, noise_to_zero, unsigned_zero

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "Block",
    "Bullets",
    "Check",
    "ExtraFile",
    "FigureBlock",
    "FigureItem",
    "FigureSpec",
    "Heading",
    "Paragraph",
    "Presentation",
    "Table",
    "TableBlock",
    "figure_spec",
    "format_value",
    "noise_to_zero",
    "paragraph_blocks",
    "slug",
    "table_caption",
    "unsigned_zero",
]


@dataclass(frozen=True)
class Table:
    """A table of the report (also written as CSV).

    Attributes
    ----------
    key : str
        File stem of the CSV (``tables/<key>.csv``); unique within the study.
    title : str
        States the configuration (design, payload, model).
    headers : tuple of str
        Column headers.
    rows : tuple of tuple
        Cells, formatted for display (str) or plain numbers.
    units : str
        The units of the table's numbers.
    source : str
        The published table or figure it is compared with (``"note Table 5"``), or "".
    note : str
        A remark printed under the table.
    """

    key: str
    title: str
    headers: tuple[str, ...]
    rows: tuple[tuple[object, ...], ...]
    units: str
    source: str = ""
    note: str = ""

    def __post_init__(self) -> None:
        # A displayed value that rounds to zero has no sign (no "-0.000" in any table).
        rows = tuple(
            tuple(unsigned_zero(c) if isinstance(c, str) else c for c in row) for row in self.rows
        )
        object.__setattr__(self, "rows", rows)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "title": self.title,
            "headers": list(self.headers),
            "rows": [list(r) for r in self.rows],
            "units": self.units,
            "source": self.source,
            "note": self.note,
        }


@dataclass(frozen=True, eq=False)
class FigureSpec:
    """A figure not drawn yet: ``build(*args, **kwargs)`` draws it.

    The report draws a figure given this way only when its files are not already in the
    model cache (:mod:`hexiso.report.figcache`, keyed by ``build``'s name and the content
    of its arguments), so ``build`` must be a module-level function whose figure depends
    on its arguments alone (and on matplotlib's settings).

    Attributes
    ----------
    build : callable
        Returns a pyplot-free ``matplotlib.figure.Figure``.
    args : tuple
    kwargs : mapping of str to any
    """

    build: Callable[..., Figure]
    args: tuple[object, ...] = ()
    kwargs: Mapping[str, object] = field(default_factory=dict)

    def draw(self) -> Figure:
        """The figure (``matplotlib.figure.Figure``), drawn now."""
        return self.build(*self.args, **self.kwargs)


def figure_spec(build: Callable[..., Figure], *args: object, **kwargs: object) -> FigureSpec:
    """``FigureSpec(build, args, kwargs)``: the figure ``build(*args, **kwargs)``, drawn
    when needed."""
    return FigureSpec(build, args, kwargs)


@dataclass(frozen=True, eq=False)
class FigureItem:
    """A figure of the report (PNG and SVG).

    Attributes
    ----------
    key : str
        File stem (``figures/<key>.png`` and ``.svg``).
    figure : matplotlib.figure.Figure or FigureSpec
        A pyplot-free figure, or how to draw one (drawn on first use of :attr:`drawn`;
        the only form whose rendered files the report can take from the model cache).
    caption : str
        States the configuration and the units; names the note's figure when compared.
    source : str
        The published figure it is compared with, or "".
    """

    key: str
    figure: FigureSpec | Figure
    caption: str
    source: str = ""

    @cached_property
    def drawn(self) -> Figure:
        """The ``matplotlib.figure.Figure`` (a :class:`FigureSpec` is drawn once, here)."""
        return self.figure.draw() if isinstance(self.figure, FigureSpec) else self.figure


@dataclass(frozen=True, eq=False)
class ExtraFile:
    """A file the report carries besides tables and figures.

    Attributes
    ----------
    path : str
        Relative path in the report folder (``designs/cubic.toml``).
    description : str
    text : str or None
        The file's text, or
    writer : callable or None
        ``writer(path)`` that writes the file (the folder exists).
    """

    path: str
    description: str
    text: str | None = None
    writer: Callable[[Path], object] | None = None

    def __post_init__(self) -> None:
        if (self.text is None) == (self.writer is None):
            raise ValueError("an ExtraFile needs exactly one of text and writer")


@dataclass(frozen=True)
class Check:
    """A check the study makes; one not met is stated in the report.

    Attributes
    ----------
    name : str
        What is checked, with the limit (``"mass within 3 % of the payload"``).
    passed : bool
    detail : str
        The values compared.
    """

    name: str
    passed: bool
    detail: str = ""

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"name": self.name, "passed": self.passed, "detail": self.detail}


StepStatus = Literal["ok", "skipped"]


@dataclass(frozen=True, eq=False)
class Presentation:
    """What the report shows of one step.

    Attributes
    ----------
    status : {"ok", "skipped"}
        ``skipped`` when the step did not apply (``text`` says why).
    text : tuple of str
        Paragraphs of the report (inline ``code`` and ``**bold**`` allowed); consecutive
        paragraphs that start with ``"- "`` form a bullet list.
    numbers : mapping
        JSON-ready results (SI units, Hz), the step's entry in ``results.json``.
    tables, figures, files : tuples
    checks : tuple of Check
    highlights : tuple of str
        One-line findings collected by the summary.
    title : str
        The section's heading when it depends on the inputs ("": the step's title).
    """

    status: StepStatus = "ok"
    text: tuple[str, ...] = ()
    numbers: Mapping[str, Any] = field(default_factory=dict)
    tables: tuple[Table, ...] = ()
    figures: tuple[FigureItem, ...] = ()
    files: tuple[ExtraFile, ...] = ()
    checks: tuple[Check, ...] = ()
    highlights: tuple[str, ...] = ()
    title: str = ""


@dataclass(frozen=True)
class Heading:
    """A section heading."""

    level: int
    text: str
    anchor: str = ""


@dataclass(frozen=True)
class Paragraph:
    """A paragraph (inline ``code``, ``**bold**`` and ``[text](link)``)."""

    text: str


@dataclass(frozen=True)
class Bullets:
    """A bullet list."""

    items: tuple[str, ...]


@dataclass(frozen=True)
class TableBlock:
    """A table with its caption and CSV file."""

    table: Table
    csv_path: str


@dataclass(frozen=True)
class FigureBlock:
    """A figure: PNG (embedded in HTML), SVG link (None: PNG only), caption."""

    key: str
    caption: str
    png_path: str
    svg_path: str | None
    png: bytes


Block = Heading | Paragraph | Bullets | TableBlock | FigureBlock


def slug(text: str) -> str:
    """The anchor of a heading."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


def table_caption(t: Table) -> str:
    """The caption above a table: title, units, the published table compared."""
    parts = [f"**Table: {t.title}.** Units: {t.units}."]
    if t.source:
        parts.append(f"Compared with {t.source}.")
    return " ".join(parts)


def paragraph_blocks(texts: Sequence[str]) -> list[Block]:
    """Paragraphs, with runs of ``"- "`` paragraphs as bullet lists."""
    out: list[Block] = []
    items: list[str] = []
    for t in texts:
        if t.startswith("- "):
            items.append(t[2:])
            continue
        if items:
            out.append(Bullets(tuple(items)))
            items = []
        out.append(Paragraph(t))
    if items:
        out.append(Bullets(tuple(items)))
    return out
