"""The writers of the report: Markdown, self-contained HTML, CSV, figures, JSON, files.

Layout of the report folder (``hexiso-study/`` by default)::

    report.md            the report (figures linked from figures/)
    report.html          the same, self-contained: figures embedded as base64 PNG
    results.json         every number of the study, the settings and the timings
    figures/<key>.png    each figure, PNG and SVG (PNG only when the study's
    figures/<key>.svg    vector_figures is off, as in a quick run)
    tables/<key>.csv     each table
    designs/*.toml       the designs, loadable by every command
    modes/*.vtu          mode shapes (when the telescope step ran)

Safety (:mod:`hexiso.infra.output`): the report is written into a temporary folder next to
the target and moved into place at the end, under an exclusive lock on the target, so an
interrupted or failed run leaves no half report and never damages an earlier one, and two
runs to one folder never both succeed. An existing folder is replaced only with ``force``;
the temporaries of killed runs are removed by the next run. The figures are rendered by
two processes where the system allows (:mod:`hexiso.report.render`).
"""

from __future__ import annotations

import base64
import csv
import html
import io
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from hexiso.errors import InputError
from hexiso.infra.output import OutputLock, build_dir_atomic, check_output_dir, lock_output_dir
from hexiso.io.writers import to_json
from hexiso.report.document import (
    Block,
    Bullets,
    FigureBlock,
    Heading,
    Paragraph,
    Table,
    TableBlock,
    table_caption,
)
from hexiso.report.layout import report_blocks
from hexiso.report.presenters import Presenter
from hexiso.report.render import PNG_DPI, render_figures, render_processes
from hexiso.report.results import StudyReport, present_study
from hexiso.study.step import StudyResult

if TYPE_CHECKING:
    from hexiso.infra.cache import ModelCache
    from hexiso.report.figcache import FigureCache

__all__ = [
    "PNG_DPI",
    "REPORT_FILES",
    "check_output_dir",
    "render_html",
    "render_markdown",
    "to_json",
    "write_report",
]

#: Files every report holds (besides figures/, tables/, designs/, modes/).
REPORT_FILES = ("report.md", "report.html", "results.json")


# ----------------------------------------------------------------------------- rendering
def _md_cell(v: object) -> str:
    return str(v).replace("|", "\\|").replace("\n", " ")


def render_markdown(blocks: Sequence[Block]) -> str:
    """The blocks as Markdown (figures linked as ``figures/<key>.png``)."""
    out: list[str] = []
    for b in blocks:
        if isinstance(b, Heading):
            out.append("#" * b.level + " " + b.text)
        elif isinstance(b, Paragraph):
            out.append(b.text)
        elif isinstance(b, Bullets):
            out.append("\n".join(f"- {i}" for i in b.items))
        elif isinstance(b, TableBlock):
            t = b.table
            lines = [table_caption(t), ""]
            lines.append("| " + " | ".join(_md_cell(h) for h in t.headers) + " |")
            lines.append("| " + " | ".join("---" for _ in t.headers) + " |")
            lines.extend("| " + " | ".join(_md_cell(c) for c in r) + " |" for r in t.rows)
            tail = f"CSV: [`{b.csv_path}`]({b.csv_path})."
            if t.note:
                tail = f"{t.note} {tail}"
            lines += ["", tail]
            out.append("\n".join(lines))
        elif isinstance(b, FigureBlock):
            svg = "" if b.svg_path is None else f" (SVG: [`{b.svg_path}`]({b.svg_path}))"
            out.append(f"![{b.key}]({b.png_path})\n\n**Figure: {b.caption}**{svg}")
    return "\n\n".join(out) + "\n"


_INLINE = re.compile(r"`([^`]+)`|\*\*(.+?)\*\*|\[([^\]]+)\]\(([^)\s]+)\)")


def _inline_html(text: str) -> str:
    """Escape text and convert ``code``, **bold** and [text](link)."""
    out: list[str] = []
    pos = 0
    for m in _INLINE.finditer(text):
        out.append(html.escape(text[pos : m.start()]))
        if m.group(1) is not None:
            out.append(f"<code>{html.escape(m.group(1))}</code>")
        elif m.group(2) is not None:
            out.append(f"<strong>{_inline_html(m.group(2))}</strong>")
        else:
            out.append(
                f'<a href="{html.escape(m.group(4), quote=True)}">{_inline_html(m.group(3))}</a>'
            )
        pos = m.end()
    out.append(html.escape(text[pos:]))
    return "".join(out)


_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 1.2em auto;
       max-width: 1100px; padding: 0 1em; color: #222; line-height: 1.45; }
h1 { border-bottom: 2px solid #444; } h2 { border-bottom: 1px solid #bbb; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.5em 0 0.3em; font-size: 0.88em; line-height: 1.3; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: right; }
th { background: #f0f0f0; } td:first-child, th:first-child { text-align: left; }
.caption { margin-top: 1.2em; } .tail { font-size: 0.85em; color: #555; }
figure { margin: 1em 0; } figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #333; }
code { background: #f4f4f4; padding: 0 0.2em; }
.notmet { color: #b00; font-weight: bold; }
"""


def render_html(blocks: Sequence[Block], title: str = "hexiso design study") -> str:
    """The blocks as one self-contained HTML page (figures embedded as base64 PNG)."""
    body: list[str] = []
    for b in blocks:
        if isinstance(b, Heading):
            anchor = f' id="{b.anchor}"' if b.anchor else ""
            body.append(f"<h{b.level}{anchor}>{_inline_html(b.text)}</h{b.level}>")
        elif isinstance(b, Paragraph):
            body.append(f"<p>{_inline_html(b.text)}</p>")
        elif isinstance(b, Bullets):
            items = "".join(f"<li>{_inline_html(i)}</li>" for i in b.items)
            body.append(f"<ul>{items}</ul>")
        elif isinstance(b, TableBlock):
            t = b.table
            head = "".join(f"<th>{html.escape(str(h))}</th>" for h in t.headers)
            rows = "".join(
                "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>"
                for r in t.rows
            )
            tail = f"CSV: [`{b.csv_path}`]({b.csv_path})."
            if t.note:
                tail = f"{t.note} {tail}"
            body.append(
                f'<p class="caption">{_inline_html(table_caption(t))}</p>'
                f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>"
                f'<p class="tail">{_inline_html(tail)}</p>'
            )
        elif isinstance(b, FigureBlock):
            data = base64.b64encode(b.png).decode("ascii")
            svg = "" if b.svg_path is None else f'<a href="{html.escape(b.svg_path)}">SVG</a>, '
            body.append(
                f'<figure id="fig-{html.escape(b.key)}"><img alt="{html.escape(b.key)}" '
                f'src="data:image/png;base64,{data}">'
                f"<figcaption><strong>Figure:</strong> {_inline_html(b.caption)} "
                f'({svg}<a href="{html.escape(b.png_path)}">PNG</a>)</figcaption></figure>'
            )
    text = "\n".join(body).replace(
        "<strong>NOT MET</strong>", '<span class="notmet">NOT MET</span>'
    )
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{html.escape(title)}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n"
        f"{text}\n</body>\n</html>\n"
    )


def _csv_text(t: Table) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(t.headers)
    w.writerows(t.rows)
    return buf.getvalue()


# ----------------------------------------------------------------------------- writing
def _write(path: Path, data: str | bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(data, bytes):
        path.write_bytes(data)
    else:
        path.write_text(data, encoding="utf-8")


def _fill(
    report: StudyReport,
    root: Path,
    jobs: int | None,
    lock: OutputLock,
    cache: ModelCache | FigureCache | None,
) -> None:
    """Write every file of the report into ``root`` (an empty folder).

    ``jobs`` is the number of processes that render the figures (None: automatic; see
    :func:`hexiso.report.render.render_figures`); the processes forked for them close the
    descriptor of ``lock``, the output folder's lock. ``cache`` is the model cache of
    rendered figures (or None).
    """
    figures = [fig for step in report.steps for fig in step.presentation.figures]
    keys: set[str] = set()
    for fig in figures:
        if fig.key in keys:
            raise InputError("figure", fig.key, "a figure key used once in a study")
        keys.add(fig.key)
    pngs = render_figures(
        figures,
        root,
        jobs=jobs,
        close_in_children=(lock.fd,),
        cache=cache,
        svg=report.study.inputs.settings.vector_figures,
    )
    tables = [t for s in report.steps for t in s.presentation.tables]
    tables.append(report.timing_table())
    tkeys = [t.key for t in tables]
    if len(set(tkeys)) != len(tkeys):
        raise InputError("table", tkeys, "table keys used once in a study")
    for t in tables:
        _write(root / "tables" / f"{t.key}.csv", _csv_text(t))
    for step in report.steps:
        for f in step.presentation.files:
            p = root / f.path
            if root.resolve() not in p.resolve().parents:
                raise InputError("file", f.path, "a relative path inside the report folder")
            if f.text is not None:
                _write(p, f.text)
            elif f.writer is not None:
                p.parent.mkdir(parents=True, exist_ok=True)
                f.writer(p)
            else:
                raise InputError("file", f.path, "a file with a text or a writer")
    _write(root / "results.json", to_json(report.as_dict()) + "\n")
    blocks = report_blocks(report, pngs)
    _write(root / "report.md", render_markdown(blocks))
    _write(root / "report.html", render_html(blocks))


def write_report(
    study: StudyResult | StudyReport,
    out: str | os.PathLike[str],
    *,
    force: bool = False,
    presenters: Mapping[type, Presenter] | None = None,
    lock: OutputLock | None = None,
    jobs: int | None = None,
    cache: ModelCache | FigureCache | None = None,
) -> Path:
    """Write the report of a study into the folder ``out``, atomically.

    Parameters
    ----------
    study : StudyResult or StudyReport
        A study (presented here) or a presented study.
    out : path-like
        The report folder; created with its parents.
    force : bool
        Replace an existing folder (it is kept until the new report is complete).
    presenters : mapping of type to presenter, optional
        Presenters of user step results (see :func:`present_study`).
    lock : OutputLock, optional
        The lock of ``out`` the caller holds (:func:`hexiso.infra.output.lock_output_dir`,
        taken before the study ran); without it the lock is taken here.
    jobs : int, optional
        Processes that render the figures: 1 renders them in this process; None (the
        default) uses the usable CPUs, at most two, on POSIX systems (forked processes,
        :mod:`hexiso.report.render`). The files are the same either way.
    cache : ModelCache or FigureCache, optional
        Where the rendered figures are looked up and stored
        (:mod:`hexiso.report.figcache`); by default the cache the study's inputs were
        loaded with (``load_inputs(..., cache=...)``; none when they were loaded without
        one). The files are the same either way.

    Returns
    -------
    Path
        The report folder.

    Raises
    ------
    InputError
        For an existing folder without ``force`` (also one that appeared while the
        report was written), an unwritable location, a folder another run holds locked,
        or ``jobs`` not a positive integer.

    Notes
    -----
    Everything is written into a temporary folder next to ``out`` and renamed into place
    at the end (:func:`hexiso.infra.output.build_dir_atomic`), under the exclusive lock of
    ``out``. On any failure or interruption the temporary folder is removed and an
    earlier report at ``out`` is left as it was.
    """
    render_processes(jobs, 0)  # a bad ``jobs`` is refused before any work
    report = study if isinstance(study, StudyReport) else present_study(study, presenters)
    if cache is None:
        cache = report.study.inputs.cache
    if lock is None:
        with lock_output_dir(out, force=force) as held:
            return write_report(report, out, force=force, lock=held, jobs=jobs, cache=cache)
    locked = lock
    return build_dir_atomic(
        out, lambda root: _fill(report, root, jobs, locked, cache), force=force, lock=lock
    )
