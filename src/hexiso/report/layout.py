"""The layout of the report: a presented study as a list of document blocks."""

from __future__ import annotations

from hexiso.report.document import (
    Block,
    Bullets,
    FigureBlock,
    Heading,
    Paragraph,
    Presentation,
    TableBlock,
    paragraph_blocks,
    slug,
)
from hexiso.report.results import StudyReport

__all__ = ["report_blocks"]


def _step_blocks(
    res: Presentation, pngs: dict[str, bytes], *, lead_table: bool = False, svg: bool = True
) -> list[Block]:
    """The blocks of one step's section (after its heading).

    Text, checks, tables, figures (with their SVG files when ``svg``), files; with
    ``lead_table`` the first paragraph and the tables come first (the verdict: what must
    fit on the first screen).
    """
    blocks: list[Block] = []
    text = res.text
    if lead_table:
        blocks += paragraph_blocks(text[:1])
        blocks += [TableBlock(t, f"tables/{t.key}.csv") for t in res.tables]
        text = text[1:]
    blocks += paragraph_blocks(text)
    if res.checks:
        blocks.append(
            Bullets(
                tuple(
                    f"{'met' if c.passed else '**NOT MET**'}: {c.name}"
                    + (f" ({c.detail})" if c.detail else "")
                    for c in res.checks
                )
            )
        )
    if not lead_table:
        blocks += [TableBlock(t, f"tables/{t.key}.csv") for t in res.tables]
    for fig in res.figures:
        blocks.append(
            FigureBlock(
                fig.key,
                fig.caption,
                f"figures/{fig.key}.png",
                f"figures/{fig.key}.svg" if svg else None,
                pngs.get(fig.key, b""),
            )
        )
    if res.files:
        blocks.append(Bullets(tuple(f"[`{f.path}`]({f.path}): {f.description}" for f in res.files)))
    return blocks


def _preamble(report: StudyReport) -> Paragraph:
    """Version, time, inputs, units and frames of the study."""
    from hexiso._version import __version__

    study = report.study
    inputs = study.inputs
    s = inputs.settings
    src = "the built-in note settings" if inputs.path is None else f"`{inputs.path}`"
    mesh = s.telescope_mesh_size_mm
    return Paragraph(
        f"hexiso {__version__}, run {study.started}, inputs: {src}"
        f"{' (quick settings)' if s.quick else ''}; telescope mesh "
        f"{'default' if mesh is None else f'{mesh:g} mm'}; steps {study.seconds:.1f} s."
    )


def _conventions(svg: bool) -> Paragraph:
    """Units, frames and where the files are (the figures with their SVG: ``svg``)."""
    formats = "PNG and SVG" if svg else "PNG only: `vector_figures` is off, as in a quick run"
    return Paragraph(
        "SI units; DOF order x, y, z, rx, ry, rz; {B} base frame (origin O_B), "
        "{P} payload frame (origin O_P, centre of the payload joint plane). "
        "Every number is in `results.json`, every table in `tables/`, every figure in "
        f"`figures/` ({formats}), the designs in `designs/`."
    )


def report_blocks(report: StudyReport, pngs: dict[str, bytes]) -> list[Block]:
    """The report as a list of blocks (rendered to Markdown and to HTML).

    Parameters
    ----------
    report : StudyReport
    pngs : dict of str to bytes
        The PNG of each figure, by key.
    """
    blocks: list[Block] = [Heading(1, "hexiso design study"), _preamble(report)]
    svg = report.study.inputs.settings.vector_figures
    # The verdict opens the report; the other steps follow the summary.
    first = [s for s in report.steps if s.name == "verdict"]
    for step in first:
        blocks.append(Heading(2, step.title, slug(step.title)))
        blocks.extend(_step_blocks(step.presentation, pngs, lead_table=True, svg=svg))
    failed = report.failed_checks()
    if failed:
        blocks.append(
            Paragraph(
                f"**{len(failed)} check(s) not met** (see each section and the check list at "
                "the end): " + "; ".join(f"{name}: {c.name}" for name, c in failed) + "."
            )
        )
    # Summary first, then the steps in the order they ran.
    rest = [s for s in report.steps if s.name != "verdict"]
    order = sorted(rest, key=lambda s: 0 if s.name == "summary" else 1)
    titles = [s.title + (" (not run)" if s.presentation.status == "skipped" else "") for s in order]
    extra = ["Checks", "Where the time goes"]
    blocks.append(Bullets(tuple(f"[{t}](#{slug(t)})" for t in [*titles, *extra])))
    blocks.append(_conventions(svg))
    for step, title in zip(order, titles, strict=True):
        blocks.append(Heading(2, title, slug(title)))
        blocks.extend(_step_blocks(step.presentation, pngs, svg=svg))
    blocks.append(Heading(2, "Checks", slug("Checks")))
    checks = report.checks()
    if checks:
        blocks.append(
            Bullets(
                tuple(
                    f"{'met' if c.passed else '**NOT MET**'} ({name}): {c.name}"
                    + (f" ({c.detail})" if c.detail else "")
                    for name, c in checks
                )
            )
        )
    else:
        blocks.append(Paragraph("No checks were made."))
    blocks.append(Heading(2, "Where the time goes", slug("Where the time goes")))
    t = report.timing_table()
    blocks.append(TableBlock(t, f"tables/{t.key}.csv"))
    return blocks
