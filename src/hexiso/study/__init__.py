"""The end-to-end design study of the note, as an ordered list of steps.

A study is a sequence of :class:`Step` objects. Each step is a small function that
takes the shared :class:`StudyContext` and returns a :class:`StepResult`: numbers (for
``results.json``), tables, figures, extra files (design TOML, VTU), checks and
highlights for the summary. :func:`run_study` runs the steps in order, times them and
returns a :class:`StudyResult`; :mod:`hexiso.report` writes it as a report.

The default steps (:func:`default_steps`):

1. ``telescope``: the built-in telescope FE model: mass properties against the payload
   of the study, modes with the interface clamped and free, mode shapes as VTU;
2. ``cubic``: the cubic hexapod of note Table 4, modes against note Table 5;
3. ``optimisation``: the note's two problems (``note-ldi``, ``note-di``) against note
   Tables 1 and 2, the Eq. 15 mode matrices, the kappa bound and the design maps;
4. ``transmissibility``: the isolator transmissibility of the adopted (``note-di``
   optimum) and cubic designs;
5. ``jitter``: the line-of-sight comparison of note Fig. 5 (extension point);
6. ``summary``: what improved, by how much, over which band.

Adding a step is a function and one entry in the list::

    def my_step(ctx: StudyContext) -> StepResult:
        model = ctx.shared["telescope_model"]          # from an earlier step
        ctx.say("computing something")                 # progress (stderr in the CLI)
        with ctx.timer("solve"):                       # a sub-stage in the timing table
            value = ...
        return StepResult(numbers={"value": value}, highlights=(f"value {value:.3g}",))

    steps = (*default_steps(), Step("mine", "My analysis", my_step))
    study = run_study(load_inputs(None), steps)

No output is produced unless a progress callback is given; nothing is written to disk
here (see :func:`hexiso.report.write_report`).
"""

from __future__ import annotations

import contextlib
import math
import os
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from hexiso.errors import ConfigError, InputError
from hexiso.reference import (
    NOTE_EQ15,
    NOTE_TABLE4,
    NOTE_TABLE5_COUPLING,
    NOTE_TABLE5_HZ,
    REFERENCE_PAYLOAD,
)

__all__ = [
    "NOTE_EQ15",
    "NOTE_TABLE4",
    "NOTE_TABLE5_COUPLING",
    "NOTE_TABLE5_HZ",
    "QUICK_MESH_SIZE_MM",
    "REFERENCE_PAYLOAD",
    "Check",
    "ExtraFile",
    "FigureItem",
    "Progress",
    "Step",
    "StepRecord",
    "StepResult",
    "StudyContext",
    "StudyInputs",
    "StudyResult",
    "StudySettings",
    "Table",
    "cubic_step",
    "default_steps",
    "jitter_step",
    "load_inputs",
    "optimisation_step",
    "run_study",
    "summary_step",
    "telescope_step",
    "transmissibility_step",
]

Array = NDArray[np.float64]

#: ``progress(step_name, message)``: called with status messages while a study runs.
Progress = Callable[[str, str], None]

# ------------------------------------------------------------------------ note values
# The note's published values (re-exported from :mod:`hexiso.reference`).
#: Telescope mesh size of ``--quick``, mm.
QUICK_MESH_SIZE_MM = 100.0
#: Smallest difference of two transmissibilities counted as better or worse, dB.
BAND_MARGIN_DB = 1.0
#: Line-of-sight frequencies (before refinement) of ``--quick``.
QUICK_JITTER_POINTS = 400

#: Acceptance limits of the telescope step: mass (relative), principal inertia
#: (relative), CoM height (m), first clamped mode (Hz), rigid-body modes (Hz).
TELESCOPE_LIMITS: Mapping[str, Any] = {
    "mass": 0.03,
    "inertia": 0.10,
    "com_height": 0.005,
    "first_mode_hz": (150.0, 450.0),
    "rigid_mode_hz": 1.0,
}

_DOF = ("x", "y", "z", "rx", "ry", "rz")
_PARAM_LABELS = {
    "payload_radius": ("R_P", "m"),
    "base_radius": ("R_B", "m"),
    "payload_pair_angle_deg": ("phi", "deg"),
    "base_pair_angle_deg": ("theta", "deg"),
    "height": ("H", "m"),
    "stiffness": ("k", "N/m"),
}


# ------------------------------------------------------------------------ result types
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
    rows: tuple[tuple[Any, ...], ...]
    units: str
    source: str = ""
    note: str = ""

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
class FigureItem:
    """A figure of the report (PNG and SVG).

    Attributes
    ----------
    key : str
        File stem (``figures/<key>.png`` and ``.svg``).
    figure : matplotlib.figure.Figure
        A pyplot-free figure.
    caption : str
        States the configuration and the units; names the note's figure when compared.
    source : str
        The published figure it is compared with, or "".
    """

    key: str
    figure: Any
    caption: str
    source: str = ""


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
    writer: Callable[[Path], Any] | None = None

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
class StepResult:
    """What a step returns.

    Attributes
    ----------
    status : {"ok", "skipped"}
        ``skipped`` when the step does not apply (the report says why in ``text``).
    text : tuple of str
        Paragraphs of the report (inline ``code`` and ``**bold**`` allowed); consecutive
        paragraphs that start with ``"- "`` form a bullet list.
    numbers : mapping
        JSON-ready results (SI units, Hz), the step's entry in ``results.json``.
    tables, figures, files : tuples
    checks : tuple of Check
    highlights : tuple of str
        One-line findings collected by the summary step.
    timings : mapping of str to float
        Sub-stage wall times, s (see :meth:`StudyContext.timer`).
    """

    status: StepStatus = "ok"
    text: tuple[str, ...] = ()
    numbers: Mapping[str, Any] = field(default_factory=dict)
    tables: tuple[Table, ...] = ()
    figures: tuple[FigureItem, ...] = ()
    files: tuple[ExtraFile, ...] = ()
    checks: tuple[Check, ...] = ()
    highlights: tuple[str, ...] = ()
    timings: Mapping[str, float] = field(default_factory=dict)


StepFunction = Callable[["StudyContext"], StepResult]


@dataclass(frozen=True)
class Step:
    """One step of a study.

    Attributes
    ----------
    name : str
        Its key in ``results.json`` and in ``StudyContext.results``.
    title : str
        The report section's heading.
    run : callable
        ``run(ctx) -> StepResult``.
    """

    name: str
    title: str
    run: StepFunction


@dataclass(frozen=True, eq=False)
class StepRecord:
    """A finished step: the step, its result and its wall time (s)."""

    step: Step
    result: StepResult
    seconds: float


@dataclass(frozen=True)
class StudySettings:
    """Settings of a study (the ``[study]`` section of a design file).

    Attributes
    ----------
    quick : bool
        Coarse telescope mesh, fewer frequencies and map points (for CI).
    mesh_size_mm : float or None
        Telescope element size, mm; None: the telescope's default (100 mm with quick).
    frequency_points : int
        Log-spaced frequencies of the transmissibility (1000; 300 with quick).
    fmin_hz, fmax_hz : float
        Frequency range, Hz (0.1 to 1000).
    map_resolution : int
        Design-map grid points per axis (101; 41 with quick).
    strut_damping_ratio : float
        Viscous strut damping for the transmissibility, as the damping ratio of the
        lowest isolator mode (c = 2 zeta k / omega_1, stiffness-proportional, so mode i
        gets zeta f_i / f_1). Default 0.05. A baseline design whose struts are already
        dissipative keeps its own strut model.
    attenuation_hz : tuple of float
        Frequencies of the attenuation figures, Hz (3, 10, 30, 100).
    telescope : bool
        Run the telescope step.
    telescope_modes : int
        Elastic modes computed and tabulated (12).
    jitter : bool
        Run the line-of-sight step.
    """

    quick: bool = False
    mesh_size_mm: float | None = None
    frequency_points: int = 1000
    fmin_hz: float = 0.1
    fmax_hz: float = 1000.0
    map_resolution: int = 101
    strut_damping_ratio: float = 0.05
    attenuation_hz: tuple[float, ...] = (3.0, 10.0, 30.0, 100.0)
    telescope: bool = True
    telescope_modes: int = 12
    jitter: bool = True

    @classmethod
    def defaults(cls, quick: bool = False) -> StudySettings:
        """The built-in settings (``quick``: the coarse CI settings)."""
        if quick:
            return cls(quick=True, frequency_points=300, map_resolution=41, telescope_modes=6)
        return cls()

    @property
    def telescope_mesh_size_mm(self) -> float | None:
        """The mesh size actually used, mm (None: the telescope design's own)."""
        if self.mesh_size_mm is not None:
            return self.mesh_size_mm
        return QUICK_MESH_SIZE_MM if self.quick else None

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "quick": self.quick,
            "mesh_size_mm": self.telescope_mesh_size_mm,
            "frequency_points": self.frequency_points,
            "fmin_hz": self.fmin_hz,
            "fmax_hz": self.fmax_hz,
            "map_resolution": self.map_resolution,
            "strut_damping_ratio": self.strut_damping_ratio,
            "attenuation_hz": list(self.attenuation_hz),
            "telescope": self.telescope,
            "telescope_modes": self.telescope_modes,
            "jitter": self.jitter,
        }


_SETTING_KEYS = (
    "quick",
    "mesh_size_mm",
    "frequency_points",
    "fmin_hz",
    "fmax_hz",
    "map_resolution",
    "strut_damping_ratio",
    "attenuation_hz",
    "telescope",
    "telescope_modes",
    "jitter",
)


def parse_settings(
    section: Any, *, quick: bool = False, mesh_size_mm: float | None = None
) -> StudySettings:
    """The ``[study]`` section, with the command-line overrides.

    Parameters
    ----------
    section : SectionReader or None
        The section (None: all defaults).
    quick : bool
        ``--quick``: start from the quick defaults (the section may still override).
    mesh_size_mm : float, optional
        ``--mesh-size``, mm; overrides ``study.mesh_size_mm``.

    Raises
    ------
    ConfigError
        Naming the key, its value and what is accepted.
    """
    if mesh_size_mm is not None and (
        isinstance(mesh_size_mm, bool) or not math.isfinite(mesh_size_mm) or mesh_size_mm <= 0
    ):
        raise InputError("--mesh-size", mesh_size_mm, "an element size > 0, mm")
    if section is not None and section.has("quick"):
        quick = quick or section.boolean("quick")
    base = StudySettings.defaults(quick)
    if section is None:
        return _replace_settings(base, mesh_size_mm=mesh_size_mm or base.mesh_size_mm)
    r = section
    values: dict[str, Any] = {}
    if r.has("mesh_size_mm"):
        values["mesh_size_mm"] = r.number("mesh_size_mm", minimum=0.0, strict=True, unit="mm")
    if r.has("frequency_points"):
        values["frequency_points"] = r.integer("frequency_points", minimum=10)
    if r.has("fmin_hz"):
        values["fmin_hz"] = r.number("fmin_hz", minimum=0.0, strict=True, unit="Hz")
    if r.has("fmax_hz"):
        values["fmax_hz"] = r.number("fmax_hz", minimum=0.0, strict=True, unit="Hz")
    if r.has("map_resolution"):
        values["map_resolution"] = r.integer("map_resolution", minimum=3)
    if r.has("strut_damping_ratio"):
        values["strut_damping_ratio"] = r.number(
            "strut_damping_ratio", minimum=0.0, maximum=2.0, strict=True
        )
    if r.has("attenuation_hz"):
        raw = r.raw("attenuation_hz")
        ok = (
            isinstance(raw, list)
            and raw
            and all(isinstance(v, int | float) and not isinstance(v, bool) and v > 0 for v in raw)
        )
        if not ok:
            raise ConfigError(r.field("attenuation_hz"), raw, "a list of frequencies > 0, Hz")
        values["attenuation_hz"] = tuple(float(v) for v in raw)
    for key in ("telescope", "jitter"):
        if r.has(key):
            values[key] = r.boolean(key)
    if r.has("telescope_modes"):
        values["telescope_modes"] = r.integer("telescope_modes", minimum=1)
        if values["telescope_modes"] > 100:
            raise ConfigError(
                r.field("telescope_modes"), values["telescope_modes"], "an integer <= 100"
            )
    r.finish()
    if mesh_size_mm is not None:
        values["mesh_size_mm"] = float(mesh_size_mm)
    settings = _replace_settings(base, **values)
    if not settings.fmin_hz < settings.fmax_hz:
        raise ConfigError("study.fmax_hz", settings.fmax_hz, f"> fmin_hz = {settings.fmin_hz:g}")
    return settings


def _replace_settings(s: StudySettings, **values: Any) -> StudySettings:
    from dataclasses import replace

    return replace(s, **values)


@dataclass(frozen=True, eq=False)
class StudyInputs:
    """The validated inputs of a study.

    Attributes
    ----------
    settings : StudySettings
    baseline : DesignFile
        The comparison design (note Table 4, the cubic hexapod, by default) with the
        payload of the study.
    telescope_design : TelescopeDesign or None
        The ``[telescope]`` section (the built-in telescope when absent); None when the
        telescope step is off.
    path : Path or None
        The design file, or None for the built-in note settings.
    jitter_settings : JitterSettings or None
        The ``[jitter]`` section, validated (defaults when absent; fewer frequencies
        with quick); None when the line-of-sight step is off.
    psd : BasePSD or None
        The ``[psd]`` base-acceleration PSD for the RMS jitter (None: the illustrative
        default of :func:`default_base_psd`).
    """

    settings: StudySettings
    baseline: Any
    telescope_design: Any = None
    path: Path | None = None
    jitter_settings: Any = None
    psd: Any = None

    @property
    def payload(self) -> Any:
        """The payload of the study (RigidPayload)."""
        return self.baseline.payload

    @property
    def is_note_setup(self) -> bool:
        """Whether the baseline is note Table 4 with the reference payload."""
        return _is_table4(self.baseline) and _is_reference_payload(self.payload)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        from hexiso.io.config import design_to_dict

        b = self.baseline
        return {
            "file": None if self.path is None else str(self.path),
            "baseline_design": design_to_dict(b.hexapod, b.payload, b.stiffness, b.damping),
            "baseline_struts": b.struts.as_dict() if b.struts is not None else None,
            "note_setup": self.is_note_setup,
        }


def _is_table4(design: Any) -> bool:
    p = design.hexapod.parameters
    if p is None:
        return False
    d = p.as_dict()
    k = np.asarray(design.stiffness, float)
    same = all(math.isclose(d[key], NOTE_TABLE4[key], abs_tol=1e-9) for key in d)
    return bool(same and np.allclose(k, NOTE_TABLE4["stiffness"], rtol=1e-9))


def _is_reference_payload(payload: Any) -> bool:
    ref = REFERENCE_PAYLOAD
    return bool(
        math.isclose(payload.mass, ref["mass"], rel_tol=1e-9)
        and np.allclose(payload.center_of_mass, ref["center_of_mass"], atol=1e-9)
        and np.allclose(payload.inertia, np.diag(ref["inertia"]), atol=1e-9)
    )


def builtin_baseline() -> Any:
    """Note Table 4 (cubic hexapod, k = 710 N/m, undamped) with the reference payload."""
    from hexiso.reference import note_design

    return note_design("cubic")


def load_inputs(
    path: str | os.PathLike[str] | None,
    *,
    quick: bool = False,
    mesh_size_mm: float | None = None,
) -> StudyInputs:
    """Read and validate everything a study needs, before any work.

    Parameters
    ----------
    path : path-like or None
        A design file: its ``[hexapod]``, ``[struts]``, ``[payload]`` are the baseline
        design and the payload of the study (the optimisations use that payload);
        ``[study]`` the settings; ``[telescope]`` the telescope. None: the note's
        settings (note Table 4 with the reference payload, the built-in telescope).
    quick : bool
        ``--quick``.
    mesh_size_mm : float, optional
        ``--mesh-size``, mm.

    Returns
    -------
    StudyInputs

    Raises
    ------
    ConfigError, InputError
        With the same messages as the other commands.
    """
    from hexiso.io.config import load_design

    if path is None:
        baseline = builtin_baseline()
        settings = parse_settings(None, quick=quick, mesh_size_mm=mesh_size_mm)
        p = None
    else:
        baseline = load_design(path)
        settings = parse_settings(baseline.section("study"), quick=quick, mesh_size_mm=mesh_size_mm)
        p = Path(path)
    telescope_design = None
    if settings.telescope:
        from hexiso.telescope import design_from_mapping
        from hexiso.telescope.design import TelescopeDesign

        section = baseline.sections.get("telescope") if path is not None else None
        telescope_design = (
            TelescopeDesign() if section is None else design_from_mapping(dict(section))
        )
    jitter_settings = None
    if settings.jitter:
        from hexiso.io.config import SectionReader
        from hexiso.optics.jitter import JitterSettings

        section = baseline.sections.get("jitter") if path is not None else None
        jitter_settings = JitterSettings.from_section(
            None if section is None else SectionReader("jitter", section)
        )
        if settings.quick and (section is None or "points" not in section):
            from dataclasses import replace

            jitter_settings = replace(jitter_settings, points=QUICK_JITTER_POINTS)
    psd = None
    if p is not None and "psd" in baseline.sections:
        from hexiso.io.config import SectionReader
        from hexiso.response import BasePSD

        psd = BasePSD.from_section(SectionReader("psd", baseline.sections["psd"]), p.parent)
        js = jitter_settings
        if js is not None and not psd.covers(js.fmin_hz, js.fmax_hz):
            raise InputError(
                "psd.frequencies_hz",
                [float(psd.frequencies_hz[0]), float(psd.frequencies_hz[-1])],
                f"a table that covers the analysis range {js.fmin_hz:g} to {js.fmax_hz:g} Hz",
            )
    return StudyInputs(settings, baseline, telescope_design, p, jitter_settings, psd)


@dataclass(frozen=True, eq=False)
class StudyContext:
    """What every step sees.

    Attributes
    ----------
    inputs : StudyInputs
    results : dict of str to StepResult
        The results of the steps that ran before, by step name.
    shared : dict
        Objects a step hands on to later ones (models, responses); see each step's
        docstring for the keys it sets.
    progress : callable or None
        ``progress(step, message)``.
    step : str
        The name of the running step (set by :func:`run_study`).
    timings : dict of str to float
        Sub-stage times of the running step, s.
    """

    inputs: StudyInputs
    results: dict[str, StepResult] = field(default_factory=dict)
    shared: dict[str, Any] = field(default_factory=dict)
    progress: Progress | None = None
    step: list[str] = field(default_factory=lambda: [""])
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def settings(self) -> StudySettings:
        """The study settings."""
        return self.inputs.settings

    def say(self, message: str) -> None:
        """Report progress of the running step (nothing when no callback)."""
        if self.progress is not None:
            self.progress(self.step[0], message)

    @contextlib.contextmanager
    def timer(self, stage: str) -> Iterator[None]:
        """Time a sub-stage of the running step (added to the timing table)."""
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.timings[stage] = self.timings.get(stage, 0.0) + time.perf_counter() - t0


@dataclass(frozen=True, eq=False)
class StudyResult:
    """A finished study.

    Attributes
    ----------
    inputs : StudyInputs
    records : tuple of StepRecord
        In the order they ran.
    seconds : float
        Wall time of the study (without writing the report), s.
    started : str
        ISO 8601 local time of the start.
    """

    inputs: StudyInputs
    records: tuple[StepRecord, ...]
    seconds: float
    started: str

    def record(self, name: str) -> StepRecord:
        """The record of a step by name (KeyError if it did not run)."""
        for r in self.records:
            if r.step.name == name:
                return r
        raise KeyError(name)

    def checks(self) -> list[tuple[str, Check]]:
        """Every check as (step name, check)."""
        return [(r.step.name, c) for r in self.records for c in r.result.checks]

    def failed_checks(self) -> list[tuple[str, Check]]:
        """The checks not met."""
        return [(s, c) for s, c in self.checks() if not c.passed]

    def timing_rows(self) -> list[tuple[str, str, float]]:
        """(step, stage, seconds): each step, then its sub-stages."""
        rows: list[tuple[str, str, float]] = []
        for r in self.records:
            rows.append((r.step.name, "(step total)", r.seconds))
            rows.extend((r.step.name, k, v) for k, v in r.result.timings.items())
        return rows

    def timing_table(self) -> Table:
        """The per-stage timing table."""
        rows = [(s, st, f"{t:.2f}") for s, st, t in self.timing_rows()]
        rows.append(("study", "(total)", f"{self.seconds:.2f}"))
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
        for r in self.records:
            res = r.result
            steps[r.step.name] = {
                "title": r.step.title,
                "status": res.status,
                "seconds": r.seconds,
                "numbers": dict(res.numbers),
                "checks": [c.as_dict() for c in res.checks],
                "highlights": list(res.highlights),
                "tables": {t.key: t.as_dict() for t in res.tables},
                "figures": {f.key: f.caption for f in res.figures},
                "files": {f.path: f.description for f in res.files},
            }
        return {
            "hexiso_version": __version__,
            "started": self.started,
            "settings": self.inputs.settings.as_dict(),
            "inputs": self.inputs.as_dict(),
            "steps": steps,
            "checks_failed": [{"step": s, **c.as_dict()} for s, c in self.failed_checks()],
            "timings": [{"step": s, "stage": st, "seconds": t} for s, st, t in self.timing_rows()],
            "total_seconds": self.seconds,
        }


def run_study(
    inputs: StudyInputs,
    steps: Sequence[Step] | None = None,
    *,
    progress: Progress | None = None,
) -> StudyResult:
    """Run the steps of a study in order.

    Parameters
    ----------
    inputs : StudyInputs
        From :func:`load_inputs`.
    steps : sequence of Step, optional
        Default: :func:`default_steps`.
    progress : callable, optional
        ``progress(step_name, message)``; called when each step starts and with the
        step's own messages. Nothing is printed without it.

    Returns
    -------
    StudyResult

    Notes
    -----
    An exception in a step (or Ctrl-C) propagates: a study either finishes or leaves
    nothing behind. Step names must be unique.
    """
    steps = tuple(default_steps() if steps is None else steps)
    names = [s.name for s in steps]
    if len(set(names)) != len(names):
        raise InputError("steps", names, "unique step names")
    started = time.strftime("%Y-%m-%dT%H:%M:%S%z")
    ctx = StudyContext(inputs, progress=progress)
    records: list[StepRecord] = []
    t_study = time.perf_counter()
    for step in steps:
        ctx.step[0] = step.name
        ctx.timings.clear()
        ctx.say(step.title)
        t0 = time.perf_counter()
        result = step.run(ctx)
        seconds = time.perf_counter() - t0
        if ctx.timings:
            merged = dict(ctx.timings)
            merged.update(result.timings)
            result = _with_timings(result, merged)
        ctx.results[step.name] = result
        records.append(StepRecord(step, result, seconds))
    return StudyResult(inputs, tuple(records), time.perf_counter() - t_study, started)


def _with_timings(result: StepResult, timings: Mapping[str, float]) -> StepResult:
    from dataclasses import replace

    return replace(result, timings=dict(timings))


def default_steps() -> tuple[Step, ...]:
    """The steps of the note's study, in order (see the module docstring)."""
    return (
        Step("telescope", "The telescope finite-element model", telescope_step),
        Step("cubic", "The cubic hexapod of note Table 4 against note Table 5", cubic_step),
        Step(
            "optimisation",
            "The two optimisations against note Tables 1 and 2",
            optimisation_step,
        ),
        Step(
            "transmissibility",
            "Isolator transmissibility: the adopted and the cubic design",
            transmissibility_step,
        ),
        Step("jitter", "Line of sight with and without the isolator (note Fig. 5)", jitter_step),
        Step("summary", "Summary: what improved, by how much, over which band", summary_step),
    )


# ----------------------------------------------------------------------------- helpers
def _f(x: float, fmt: str = ".4f") -> str:
    return "" if x is None or not math.isfinite(x) else format(x, fmt)


def _pct(a: float, b: float) -> str:
    return f"{100.0 * (a / b - 1.0):+.2f} %"


def _coupling_ratios(shapes_eq15: Array) -> Array:
    """Per mode: |largest translation| / |largest rotation|, m/rad (0 if no rotation)."""
    S = np.asarray(shapes_eq15, float)
    t = np.max(np.abs(S[:3]), axis=0)
    r = np.max(np.abs(S[3:]), axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(r > 1e-9, t / np.where(r > 1e-9, r, 1.0), 0.0)
    return np.asarray(np.where(t < 1e-9, 0.0, out))


def _matrix_table(key: str, title: str, U: Any, source: str = "", note: str = "") -> Table:
    A = np.asarray(U, float)
    scale = float(np.max(np.abs(A))) if A.size else 0.0
    A = np.where(np.abs(A) <= 1e-10 * scale, 0.0, A)
    rows = tuple((_DOF[i], *(f"{v:.3f}" for v in A[i])) for i in range(A.shape[0]))
    return Table(
        key,
        title,
        ("DOF", *(f"mode {j + 1}" for j in range(A.shape[1]))),
        rows,
        "m and rad per unit modal coordinate; each column scaled so that its "
        "largest-magnitude component is +1 (note Eq. 15 scaling)",
        source,
        note,
    )


def _design_doc(hexapod: Any, payload: Any, stiffness: Any, damping: Any = 0.0) -> dict[str, Any]:
    from hexiso.io.config import design_to_dict

    return design_to_dict(hexapod, payload, stiffness, damping)


def _toml_file(path: str, description: str, doc: Mapping[str, Any], header: str) -> ExtraFile:
    from hexiso.io.config import dump_toml, parse_design

    parse_design(doc)  # loads back: checked before it is written
    return ExtraFile(path, description, text=dump_toml(doc, header))


def _payload_text(payload: Any) -> str:
    I = np.diag(payload.inertia)
    c = payload.center_of_mass
    return (
        f"m = {payload.mass:.4g} kg, CoM ({c[0]:.4g}, {c[1]:.4g}, {c[2]:.5g}) m in {{P}}, "
        f"I_xx, I_yy, I_zz = {I[0]:.5g}, {I[1]:.5g}, {I[2]:.5g} kg m^2 about the CoM"
    )


def _payload_name(inputs: StudyInputs) -> str:
    return (
        "the reference payload"
        if _is_reference_payload(inputs.payload)
        else "the payload of the design file"
    )


# ----------------------------------------------------------------------------- telescope
def telescope_step(ctx: StudyContext) -> StepResult:
    """The telescope FE model: mass properties, clamped and free modes, VTU.

    Sets ``ctx.shared["telescope_model"]`` (TelescopeModel),
    ``ctx.shared["telescope_clamped_modes"]`` and ``ctx.shared["telescope_free_modes"]``.
    """
    s = ctx.settings
    if not s.telescope or ctx.inputs.telescope_design is None:
        return StepResult("skipped", ("The telescope step is off (`study.telescope = false`).",))
    from hexiso.telescope import build_telescope

    design = ctx.inputs.telescope_design
    mesh_mm = s.telescope_mesh_size_mm
    mesh_m = None if mesh_mm is None else mesh_mm * 1e-3
    with ctx.timer("mesh and assembly"):
        model = build_telescope(design, mesh_m, progress=ctx.say)
    used_mm = (design.mesh_size if mesh_m is None else mesh_m) * 1e3
    with ctx.timer("mass properties"):
        mp = model.mass_properties()
    n = s.telescope_modes
    ctx.say(f"clamped-interface modes ({model.ndof} DOF)")
    with ctx.timer("clamped modes"):
        cm = model.clamped_modes(n, progress=ctx.say)
    ctx.say("free-free modes")
    with ctx.timer("free modes"):
        fm = model.free_modes(n + 6, progress=ctx.say)
    ctx.shared.update(telescope_model=model, telescope_clamped_modes=cm, telescope_free_modes=fm)

    payload = ctx.inputs.payload
    ref_name = _payload_name(ctx.inputs)
    lim = TELESCOPE_LIMITS
    I_fe = np.diag(mp.inertia)
    I_ref = np.diag(payload.inertia)
    h_fe, h_ref = float(mp.center_of_mass[2]), payload.com_height
    rows = [
        ("mass", f"{mp.mass:.3f}", f"{payload.mass:.3f}", _pct(mp.mass, payload.mass), "kg"),
        *(
            (
                f"I_{a} about the CoM",
                f"{I_fe[i]:.5f}",
                f"{I_ref[i]:.5f}",
                _pct(I_fe[i], I_ref[i]),
                "kg m^2",
            )
            for i, a in enumerate(("xx", "yy", "zz"))
        ),
        (
            "CoM height above the interface",
            f"{h_fe:.4f}",
            f"{h_ref:.4f}",
            f"{1e3 * (h_fe - h_ref):+.1f} mm",
            "m",
        ),
    ]
    mass_table = Table(
        "telescope-mass",
        f"Telescope mass properties (FE model, mesh {used_mm:g} mm, {model.ndof} DOF) "
        f"against {ref_name}",
        ("quantity", "FE model", "payload", "difference", "unit"),
        tuple(rows),
        "kg, kg m^2 (about the CoM, axes of {P}), m",
    )
    f1 = float(cm.frequencies_hz[0])
    lo, hi = lim["first_mode_hz"]
    free_f = fm.frequencies_hz
    checks = (
        Check(
            f"telescope mass within {100 * lim['mass']:g} % of the payload mass",
            abs(mp.mass / payload.mass - 1) <= lim["mass"],
            f"{mp.mass:.3f} kg against {payload.mass:.3f} kg ({_pct(mp.mass, payload.mass)})",
        ),
        Check(
            f"principal inertia within {100 * lim['inertia']:g} % of the payload's",
            bool(np.all(np.abs(I_fe / I_ref - 1) <= lim["inertia"])),
            ", ".join(_pct(a, b) for a, b in zip(I_fe, I_ref, strict=True)),
        ),
        Check(
            f"CoM height within {1e3 * lim['com_height']:g} mm of the payload's",
            abs(h_fe - h_ref) <= lim["com_height"],
            f"{h_fe:.4f} m against {h_ref:.4f} m",
        ),
        Check(
            f"first clamped mode between {lo:g} and {hi:g} Hz",
            lo <= f1 <= hi,
            f"{f1:.1f} Hz",
        ),
        Check(
            "first clamped mode is a support-frame mode",
            cm.dominant_parts[0] == "support_frame",
            f"largest strain energy in {cm.dominant_parts[0]}",
        ),
        Check(
            f"six free-free rigid-body modes below {lim['rigid_mode_hz']:g} Hz",
            bool(
                np.all(free_f[:6] < lim["rigid_mode_hz"]) and free_f[6] > 10 * lim["rigid_mode_hz"]
            ),
            "rigid: " + ", ".join(f"{x:.2g}" for x in free_f[:6]) + f" Hz; next {free_f[6]:.1f} Hz",
        ),
    )
    em = np.asarray(cm.effective_mass) if cm.effective_mass is not None else np.zeros((n, 6))
    clamped = Table(
        "telescope-clamped-modes",
        f"Telescope modes with the interface clamped (no isolator), mesh {used_mm:g} mm",
        ("mode", "f (Hz)", "part (max strain energy)", "m_x", "m_y", "m_z", "I_rx", "I_ry", "I_rz"),
        tuple(
            (
                j + 1,
                f"{f:.1f}",
                p,
                *(f"{v:.3f}" for v in em[j, :3]),
                *(f"{v:.4f}" for v in em[j, 3:]),
            )
            for j, (f, p) in enumerate(zip(cm.frequencies_hz, cm.dominant_parts, strict=True))
        ),
        "Hz; effective mass kg (x, y, z) and kg m^2 (rx, ry, rz, about O_P)",
        note="The note's telescope shows its support-frame resonance at 285 Hz (note Fig. 5c, d).",
    )
    free = Table(
        "telescope-free-modes",
        f"Telescope free-free modes (interface tied rigidly to O_P), mesh {used_mm:g} mm",
        ("mode", "f (Hz)", "kind"),
        tuple(
            (j + 1, f"{f:.2f}", "rigid body" if j < 6 else p)
            for j, (f, p) in enumerate(zip(free_f, fm.dominant_parts, strict=True))
        ),
        "Hz",
    )
    parts = model.part_masses()
    part_table = Table(
        "telescope-part-masses",
        "Telescope mass budget per part (structural parts and lumped masses)",
        ("part", "mass (kg)"),
        (*((k, f"{v:.3f}") for k, v in parts.items()), ("total (FE model)", f"{mp.mass:.3f}")),
        "kg",
    )
    modes_for_vtu = cm

    def write_vtu(path: Path) -> None:
        model.write_vtu(path, modes_for_vtu)

    files = (
        ExtraFile(
            "modes/telescope_clamped_modes.vtu",
            f"mesh, part ids and the {cm.frequencies_hz.size} clamped-interface mode shapes "
            "(ParaView)",
            writer=write_vtu,
        ),
    )
    text = (
        f"The built-in Cassegrain telescope meshed with quadratic tetrahedra at {used_mm:g} mm "
        f"({model.mesh.tets.shape[0]} elements, {model.ndof} DOF), compared with {ref_name} "
        f"({_payload_text(payload)}).",
        f"First clamped-interface mode {f1:.1f} Hz ({cm.dominant_parts[0]}); first free-free "
        f"elastic mode {free_f[6]:.1f} Hz.",
    )
    numbers = {
        "mesh_size_mm": used_mm,
        "dofs": model.ndof,
        "elements": int(model.mesh.tets.shape[0]),
        "mass": mp.mass,
        "center_of_mass": mp.center_of_mass.tolist(),
        "inertia": mp.inertia.tolist(),
        "interface_height": h_fe,
        "reference": payload.to_dict(),
        "part_masses": parts,
        "clamped_modes_hz": cm.frequencies_hz.tolist(),
        "clamped_mode_parts": list(cm.dominant_parts),
        "clamped_effective_mass": em.tolist(),
        "free_modes_hz": free_f.tolist(),
        "free_mode_parts": list(fm.dominant_parts),
        "model_seconds": dict(model.seconds),
    }
    failed = [c for c in checks if not c.passed]
    hl = [
        f"Telescope FE model ({used_mm:g} mm mesh): mass {mp.mass:.3f} kg "
        f"({_pct(mp.mass, payload.mass)} against the payload), first clamped mode {f1:.1f} Hz "
        f"({cm.dominant_parts[0]})."
    ]
    if failed:
        hl.append("Telescope checks not met: " + "; ".join(c.name for c in failed) + ".")
    return StepResult(
        text=text,
        numbers=numbers,
        tables=(mass_table, part_table, clamped, free),
        files=files,
        checks=checks,
        highlights=tuple(hl),
    )


# ----------------------------------------------------------------------------- cubic
def cubic_step(ctx: StudyContext) -> StepResult:
    """The baseline (by default the cubic hexapod of note Table 4) against note Table 5.

    Sets ``ctx.shared["cubic_report"]`` (ModesReport).
    """
    from hexiso.isolator.analysis import modes_report

    inputs = ctx.inputs
    design = inputs.baseline
    with ctx.timer("modes"):
        rep = modes_report(design.system())
    m = rep.modes
    ctx.shared["cubic_report"] = rep
    note = inputs.is_note_setup
    coup = _coupling_ratios(m.shapes_eq15)
    rows = []
    for j in range(6):
        row: list[Any] = [
            j + 1,
            f"{m.frequencies_hz[j]:.4f}",
            f"{NOTE_TABLE5_HZ[j]:.2f}" if note else "",
            f"{m.frequencies_hz[j] - NOTE_TABLE5_HZ[j]:+.4f}" if note else "",
            "" if rep.closed_form_hz is None else f"{rep.closed_form_hz[j]:.4f}",
            m.dominant_dof[j],
            f"{coup[j]:.3f}",
            f"{NOTE_TABLE5_COUPLING[j]:.2f}" if note else "",
        ]
        rows.append(tuple(row))
    name = "cubic hexapod of note Table 4" if _is_table4(design) else "baseline design"
    config = f"{name}, {_payload_name(inputs)}, rigid payload, general 6-DOF model"
    freq_table = Table(
        "cubic-modes",
        f"Natural frequencies and mode shapes: {config}",
        (
            "mode",
            "f hexiso (Hz)",
            "f note Table 5 (Hz)",
            "difference (Hz)",
            "closed form (Hz)",
            "dominant DOF",
            "translation/rotation hexiso (m/rad)",
            "note Table 5 (m/rad)",
        ),
        tuple(rows),
        "Hz; mode-shape ratio m/rad",
        "note Table 5" if note else "",
        note=(
            "Mode shapes are compared through the translation/rotation ratio of each mode: "
            "inside a degenerate pair an eigenvector is defined only up to a rotation."
        ),
    )
    geo_rows = []
    params = design.hexapod.parameters
    if params is not None:
        d = params.as_dict()
        d["stiffness"] = float(np.asarray(design.stiffness)[0])
        for key, (sym, unit) in _PARAM_LABELS.items():
            geo_rows.append((sym, f"{d[key]:.6g}", f"{NOTE_TABLE4[key]:.6g}", unit))
    tables = []
    if geo_rows:
        tables.append(
            Table(
                "cubic-design",
                f"Design of the {name}",
                ("parameter", "this study", "note Table 4", "unit"),
                tuple(geo_rows),
                "m, deg, N/m",
                "note Table 4",
            )
        )
    tables.append(freq_table)
    tables.append(
        _matrix_table(
            "cubic-mode-matrix",
            f"Mode matrix (note Eq. 15 scaling): {config}, about O_P",
            m.shapes_eq15,
            "note Table 5 (mode shapes)" if note else "",
        )
    )
    checks: list[Check] = []
    text = [f"Payload: {_payload_text(inputs.payload)}."]
    if note:
        diff = float(np.max(np.abs(m.frequencies_hz - np.array(NOTE_TABLE5_HZ))))
        cdiff = float(np.max(np.abs(coup - np.array(NOTE_TABLE5_COUPLING))))
        checks.append(
            Check(
                "note Table 5 frequencies reproduced to their printed rounding (0.005 Hz)",
                diff <= 0.005,
                f"largest difference {diff:.4f} Hz",
            )
        )
        checks.append(
            Check(
                "note Table 5 mode-shape couplings reproduced to their rounding (0.005 m/rad)",
                cdiff <= 0.005 + 1e-12,
                f"largest difference {cdiff:.4f} m/rad",
            )
        )
        text.append(
            f"hexiso reproduces note Table 5 from the Table 4 design: largest frequency "
            f"difference {diff:.4f} Hz, largest mode-shape coupling difference {cdiff:.4f} m/rad."
        )
    else:
        text.append(
            "The baseline is not note Table 4 with the reference payload, so note Table 5 "
            "does not apply; its frequencies are listed only for the note's setup."
        )
    if rep.closed_form_hz is not None:
        cf_err = float(np.max(np.abs(rep.closed_form_hz - m.frequencies_hz)))
        checks.append(
            Check(
                "closed forms (note Eqs. 5-8, corrected) equal the general model (1e-9 Hz)",
                cf_err <= 1e-9,
                f"largest difference {cf_err:.2e} Hz",
            )
        )
    k = np.asarray(design.stiffness, float)
    c = np.asarray(design.damping, float)
    files = (
        _toml_file(
            "designs/cubic.toml" if _is_table4(design) else "designs/baseline.toml",
            f"the {name} with {_payload_name(inputs)} (loadable by hexiso modes)",
            _design_doc(design.hexapod, design.payload, k, c),
            f"{name}, written by hexiso study\nmodes (Hz): "
            + " ".join(f"{x:.4f}" for x in m.frequencies_hz),
        ),
    )
    numbers = {
        "design": _design_doc(design.hexapod, design.payload, k, c),
        "note_setup": note,
        "frequencies_hz": m.frequencies_hz.tolist(),
        "note_table5_hz": list(NOTE_TABLE5_HZ) if note else None,
        "closed_form_hz": None if rep.closed_form_hz is None else rep.closed_form_hz.tolist(),
        "dominant_dof": list(m.dominant_dof),
        "mode_matrix_eq15": m.shapes_eq15.tolist(),
        "coupling_m_per_rad": coup.tolist(),
        "note_table5_coupling_m_per_rad": list(NOTE_TABLE5_COUPLING) if note else None,
        "kappa": m.kappa,
        "kappa_bound": rep.kappa_bound,
        "compliance_center_height": rep.compliance_center_height,
        "center_of_mass_height": rep.com_height,
    }
    hl = (
        f"Baseline ({name}): modes {m.frequencies_hz[0]:.2f} to {m.frequencies_hz[-1]:.2f} Hz, "
        f"kappa = {m.kappa:.3f}"
        + (" (note Table 5 reproduced)." if note and checks[0].passed else "."),
    )
    return StepResult(
        text=tuple(text),
        numbers=numbers,
        tables=tuple(tables),
        files=files,
        checks=tuple(checks),
        highlights=hl,
    )


# ----------------------------------------------------------------------------- optimisation
def optimisation_step(ctx: StudyContext) -> StepResult:
    """The note's problems ``note-ldi`` and ``note-di`` against note Tables 1 and 2.

    Sets ``ctx.shared["optima"]`` (dict problem -> DesignResult),
    ``ctx.shared["adopted"]`` (the ``note-di`` DesignResult: the design the note adopts),
    ``ctx.shared["adopted_design"]`` (the same as a DesignFile, undamped struts) and
    ``ctx.shared["note_designs"]`` (dict problem -> ModesReport of the note's
    Table 1 design with the study's payload).
    """
    from hexiso.core.geometry import Hexapod
    from hexiso.design import NOTE_TABLE1, NOTE_TABLE2_HZ, PRESETS, optimize, preset
    from hexiso.design.maps import design_map
    from hexiso.isolator.analysis import modes_report
    from hexiso.isolator.system import IsolationSystem

    payload = ctx.inputs.payload
    s = ctx.settings
    optima: dict[str, Any] = {}
    note_reps: dict[str, Any] = {}
    maps: dict[str, Any] = {}
    for name in PRESETS:
        ctx.say(f"optimising {name} (global search and certificate)")
        t1 = NOTE_TABLE1[name]
        problem = preset(name, payload, {**t1, "payload_offset": 0.0})
        with ctx.timer(f"{name} search"):
            optima[name] = optimize(problem)
        hexapod = Hexapod.symmetric(
            t1["payload_radius"],
            t1["base_radius"],
            t1["payload_pair_angle_deg"],
            t1["base_pair_angle_deg"],
            t1["height"],
        )
        note_reps[name] = modes_report(
            IsolationSystem(hexapod, payload, np.full(6, t1["stiffness"]))
        )
        plan = problem.plan()
        geo = [v for v in plan.reduced if v != "stiffness"]
        if len(geo) >= 2:
            with ctx.timer(f"{name} map"):
                maps[name] = (
                    design_map(problem, geo[0], geo[1], optima[name].design, s.map_resolution),
                    problem,
                )
    ctx.shared.update(
        optima=optima,
        adopted=optima["note-di"],
        adopted_design=_as_design_file(optima["note-di"]),
        note_designs=note_reps,
    )
    ldi, di = optima["note-ldi"], optima["note-di"]

    # Table 1: designs.
    rows: list[tuple[Any, ...]] = []
    for key, (sym, unit) in _PARAM_LABELS.items():
        rows.append(
            (
                sym,
                f"{NOTE_TABLE1['note-ldi'][key]:.6g}",
                f"{ldi.design_section()[key]:.6g}",
                f"{NOTE_TABLE1['note-di'][key]:.6g}",
                f"{di.design_section()[key]:.6g}",
                unit,
            )
        )
    t_design = Table(
        "optimisation-designs",
        f"Designs of the two problems with {_payload_name(ctx.inputs)}: the note's Table 1 and "
        "hexiso's global optima",
        (
            "parameter",
            "note Table 1 LDI",
            "hexiso note-ldi",
            "note Table 1 DI",
            "hexiso note-di (adopted)",
            "unit",
        ),
        tuple(rows),
        "m, deg, N/m",
        "note Table 1",
        note="; ".join(
            f"{n}: flat directions {', '.join(r.flat_directions)}"
            for n, r in optima.items()
            if r.flat_directions
        ),
    )
    # Table 2: frequencies.
    rows = []
    for j in range(6):
        rows.append(
            (
                j + 1,
                f"{NOTE_TABLE2_HZ['note-ldi'][j]:.2f}",
                f"{note_reps['note-ldi'].modes.frequencies_hz[j]:.4f} "
                f"{note_reps['note-ldi'].modes.dominant_dof[j]}",
                f"{ldi.frequencies_hz[j]:.4f} {ldi.dominant_dof[j]}",
                f"{NOTE_TABLE2_HZ['note-di'][j]:.2f}",
                f"{note_reps['note-di'].modes.frequencies_hz[j]:.4f} "
                f"{note_reps['note-di'].modes.dominant_dof[j]}",
                f"{di.frequencies_hz[j]:.4f} {di.dominant_dof[j]}",
            )
        )

    def t2_kappa(name: str) -> float:
        v = NOTE_TABLE2_HZ[name]
        return max(v) / min(v)

    rows.append(
        (
            "kappa",
            f"{t2_kappa('note-ldi'):.3f}",
            f"{note_reps['note-ldi'].modes.kappa:.4f}",
            f"{ldi.kappa_all:.4f}",
            f"{t2_kappa('note-di'):.3f}",
            f"{note_reps['note-di'].modes.kappa:.4f}",
            f"{di.kappa_all:.4f}",
        )
    )

    def hh(rep: Any) -> str:
        if rep.compliance_center_height is None:
            return ""
        return f"{rep.com_height - rep.compliance_center_height:+.5f}"

    rows.append(
        (
            "h - h* (m)",
            "",
            hh(note_reps["note-ldi"]),
            f"{ldi.center_of_mass_height - ldi.compliance_center_height:+.5f}",
            "",
            hh(note_reps["note-di"]),
            f"{di.center_of_mass_height - di.compliance_center_height:+.5f}",
        )
    )
    t_freq = Table(
        "optimisation-frequencies",
        f"Natural frequencies (general 6-DOF model, {_payload_name(ctx.inputs)}; dominant DOF "
        "beside each): the note's Table 2, what its Table 1 designs really give, hexiso's optima",
        (
            "mode",
            "note Table 2 LDI",
            "note Table 1 LDI design",
            "hexiso note-ldi",
            "note Table 2 DI",
            "note Table 1 DI design",
            "hexiso note-di",
        ),
        tuple(rows),
        "Hz; h - h* in m",
        "note Table 2",
    )
    # kappa and its bound.
    rows = []
    for n, r in optima.items():
        rows.append(
            (
                n,
                f"{r.kappa:.6f}",
                f"{r.kappa_all:.6f}",
                f"{r.kappa_bound:.4f}",
                f"{r.certificate_kappa:.6f}",
                f"{r.certificate_gap:+.2e}",
                r.evaluations + r.certificate_evaluations,
                "yes" if r.feasible else "NO",
                {True: "yes", False: "NO", None: ""}[r.band_fits],
            )
        )
    t_kappa = Table(
        "optimisation-kappa",
        "Isotropy index kappa = f_max/f_min of the optima against the lower bound "
        "(4 I/I_zz)^(1/4) for symmetric designs, with the global-search certificate",
        (
            "problem",
            "kappa (objective modes)",
            "kappa (all modes)",
            "bound",
            "best kappa of the certificate sample",
            "certificate gap",
            "evaluations",
            "constraints hold",
            "spectrum in 1-3 Hz",
        ),
        tuple(rows),
        "dimensionless",
        "note Eqs. 4, 14",
    )
    I = np.diag(payload.inertia)
    rot_bound = math.sqrt(4 * min(I[0], I[1]) / I[2])
    tables = [t_design, t_freq, t_kappa]
    tables.append(
        _matrix_table(
            "optimisation-mode-matrix-di",
            "Mode matrix of the adopted design (hexiso note-di optimum, "
            f"{_payload_name(ctx.inputs)}), about O_P",
            di.shapes_eq15,
            "note Eq. 15",
        )
    )
    tables.append(
        _matrix_table(
            "optimisation-mode-matrix-note-eq15",
            "Mode matrix as published for the note's adopted design (note Eq. 15)",
            np.array(NOTE_EQ15),
            "note Eq. 15",
        )
    )
    tables.append(
        _matrix_table(
            "optimisation-mode-matrix-table1-di",
            f"Mode matrix of the note's Table 1 DI design ({_payload_name(ctx.inputs)}), about O_P",
            note_reps["note-di"].modes.shapes_eq15,
            "note Eq. 15",
        )
    )
    tables.append(
        _matrix_table(
            "optimisation-mode-matrix-ldi",
            f"Mode matrix of the hexiso note-ldi optimum ({_payload_name(ctx.inputs)}), about O_P",
            ldi.shapes_eq15,
        )
    )
    # Figures.
    figures = []
    with ctx.timer("figures"):
        figures.append(
            FigureItem(
                "spectra",
                _plot_spectra(
                    {
                        "note Table 2 LDI": np.array(NOTE_TABLE2_HZ["note-ldi"]),
                        "note Table 1 LDI design": note_reps["note-ldi"].modes.frequencies_hz,
                        "hexiso note-ldi": ldi.frequencies_hz,
                        "note Table 2 DI": np.array(NOTE_TABLE2_HZ["note-di"]),
                        "note Table 1 DI design": note_reps["note-di"].modes.frequencies_hz,
                        "hexiso note-di (adopted)": di.frequencies_hz,
                        "cubic (note Table 4)": ctx.shared["cubic_report"].modes.frequencies_hz
                        if "cubic_report" in ctx.shared
                        else np.array(NOTE_TABLE5_HZ),
                    }
                ),
                f"Natural frequencies of each design ({_payload_name(ctx.inputs)}, rigid payload, "
                "general model; Hz); the 1-3 Hz band of the note shaded. Published values "
                "(note Tables 2 and 5) and what the designs really give.",
                "note Tables 2 and 5",
            )
        )
        from hexiso.design import NOTE_TABLE1 as T1
        from hexiso.design.plots import plot_design_map

        for name, (dmap, problem) in maps.items():
            fig, _ = plot_design_map(
                dmap,
                optimum=optima[name].design,
                marks={f"note Table 1 {name}": T1[name]},
                title=f"{name}: kappa over {dmap.x_name} x {dmap.y_name}",
            )
            others = ", ".join(
                f"{k} = {v:.4g}"
                for k, v in optima[name].design.items()
                if k in problem.plan().reduced and k not in (dmap.x_name, dmap.y_name)
            )
            figures.append(
                FigureItem(
                    f"map-{name}",
                    fig,
                    f"Design map of problem {name} ({problem.description}; "
                    f"{_payload_name(ctx.inputs)}): kappa (dimensionless) over {dmap.x_name} "
                    f"({dmap.x.size} points) and {dmap.y_name} ({dmap.y.size} points), "
                    + (f"{others} at the optimum, " if others else "")
                    + "the eliminated variables following their equations; star: optimum, "
                    "square: the note's Table 1 design of this problem projected onto the "
                    "plane (its other parameters differ from the plane's).",
                    "note Table 1",
                )
            )
    files = []
    for name, r in optima.items():
        label = "adopted design, " if name == "note-di" else ""
        files.append(
            _toml_file(
                f"designs/{name}-optimum.toml",
                f"hexiso optimum of {name} ({label}kappa {r.kappa:.4f})",
                _design_doc(r.hexapod, r.payload, r.stiffness),
                f"hexiso optimum of problem {name}, written by hexiso study\nfrequencies (Hz): "
                + " ".join(f"{x:.4f}" for x in r.frequencies_hz),
            )
        )
        rep = note_reps[name]
        files.append(
            _toml_file(
                f"designs/{name}-note-table1.toml",
                f"the note's Table 1 design of {name}",
                _design_doc(rep.system.hexapod, rep.system.payload, rep.system.stiffness),
                f"note Table 1 design of {name}, written by hexiso study\nfrequencies (Hz): "
                + " ".join(f"{x:.4f}" for x in rep.modes.frequencies_hz),
            )
        )
    # Findings.
    text = [f"Payload: {_payload_text(payload)}."]
    disagree = []
    for name in PRESETS:
        d = float(
            np.max(np.abs(note_reps[name].modes.frequencies_hz - np.array(NOTE_TABLE2_HZ[name])))
        )
        disagree.append((name, d))
    text.append(
        "**Where the note disagrees with itself.** Its Table 2 does not follow from its "
        "Table 1 designs: "
        + "; ".join(
            f"for {n} the Table 1 design really gives "
            + ", ".join(f"{x:.3f}" for x in note_reps[n].modes.frequencies_hz)
            + f" Hz (largest difference {d:.3f} Hz from Table 2)"
            for n, d in disagree
        )
        + ". hexiso reports both side by side and tunes nothing to Table 2."
    )
    text.append(
        f"kappa bound for symmetric designs with this payload: (4 I/I_zz)^(1/4) = "
        f"{ldi.kappa_bound:.4f}; with rotational isotropy (H = H*) kappa = sqrt(4 I_yy/I_zz) "
        f"= {rot_bound:.4f} only when the rotational frequency lies between the other two. "
        f"The note-di optimum has kappa = {di.kappa:.4f}: on h = h*, H = H* every feasible "
        "design with R_P fixed has the same kappa (the flat directions say so)."
    )
    c_di = float(np.max(_coupling_ratios(di.shapes_eq15)))
    rep_di = note_reps["note-di"]
    c_t1 = float(np.max(_coupling_ratios(rep_di.modes.shapes_eq15)))
    h_t1 = (
        math.nan
        if rep_di.compliance_center_height is None
        else rep_di.com_height - rep_di.compliance_center_height
    )
    text.append(
        "Mode matrices (note Eq. 15): the published matrix is nearly diagonal (off-diagonal "
        f"terms up to 0.03). hexiso's note-di optimum is decoupled (h = h*): its only "
        f"off-diagonal terms, {c_di:.3f} m/rad, are the rotation about the centre of mass seen "
        f"at O_P. The note's own Table 1 DI design, with this payload, is not decoupled "
        f"(h - h* = {h_t1:+.4f} m) and couples translation and rotation by up to "
        f"{c_t1:.3f} m/rad."
    )
    checks = []
    for n, r in optima.items():
        checks.append(
            Check(
                f"{n}: optimum meets every constraint",
                r.feasible,
                f"{sum(c['kind'] != 'band' for c in r.constraints)} constraints, largest "
                "residual "
                + format(
                    max(
                        (abs(float(c["residual"])) for c in r.constraints if c["kind"] != "band"),
                        default=0.0,
                    ),
                    ".1e",
                ),
            )
        )
        checks.append(
            Check(
                f"{n}: no point of the independent certificate sample beats the optimum",
                r.certificate_gap >= -1e-9,
                f"gap {r.certificate_gap:+.2e}",
            )
        )
    numbers = {
        "payload": payload.to_dict(),
        "optima": {n: r.as_dict() for n, r in optima.items()},
        "note_table1": {n: dict(NOTE_TABLE1[n]) for n in PRESETS},
        "note_table2_hz": {n: list(NOTE_TABLE2_HZ[n]) for n in PRESETS},
        "note_table1_designs": {
            n: {
                "frequencies_hz": r.modes.frequencies_hz.tolist(),
                "dominant_dof": list(r.modes.dominant_dof),
                "kappa": r.modes.kappa,
                "mode_matrix_eq15": r.modes.shapes_eq15.tolist(),
                "h_minus_h_star": None
                if r.compliance_center_height is None
                else r.com_height - r.compliance_center_height,
            }
            for n, r in note_reps.items()
        },
        "table2_vs_table1_max_difference_hz": dict(disagree),
        "note_eq15": [list(r) for r in NOTE_EQ15],
        "kappa_bound": ldi.kappa_bound,
        "kappa_rotational_isotropy": rot_bound,
        "maps": {n: m.as_dict() for n, (m, _) in maps.items()},
    }
    hl = (
        f"Optimisation: note-ldi kappa {ldi.kappa:.4f} (note's Table 1 LDI design: "
        f"{note_reps['note-ldi'].modes.kappa:.4f}); note-di kappa {di.kappa:.4f} (note's "
        f"Table 1 DI design: {note_reps['note-di'].modes.kappa:.4f}); bound {ldi.kappa_bound:.4f}.",
        "The note's Table 2 does not follow from its Table 1 designs (largest differences "
        + ", ".join(f"{n} {d:.3f} Hz" for n, d in disagree)
        + ").",
    )
    return StepResult(
        text=tuple(text),
        numbers=numbers,
        tables=tuple(tables),
        figures=tuple(figures),
        files=tuple(files),
        checks=tuple(checks),
        highlights=hl,
    )


def _as_design_file(result: Any) -> Any:
    """A DesignResult as a DesignFile (undamped spring-damper struts)."""
    from hexiso.io.config import parse_design

    return parse_design(_design_doc(result.hexapod, result.payload, result.stiffness))


def _plot_spectra(spectra: Mapping[str, Array]) -> Any:
    """Natural frequencies of several designs as a strip chart (one row per design)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 0.5 * len(spectra) + 1.4), layout="constrained")
    ax = fig.add_subplot()
    ax.axvspan(1.0, 3.0, color="0.93", zorder=0, label="band 1-3 Hz")
    names = list(spectra)
    for i, name in enumerate(names):
        f = np.asarray(spectra[name], float)
        y = len(names) - 1 - i
        ax.plot([f.min(), f.max()], [y, y], color="0.6", lw=1.0, zorder=1)
        ax.plot(f, np.full_like(f, y), "|", ms=14, mew=2.0, color=f"C{i}", zorder=2)
        ax.text(f.max() + 0.04, y, f"kappa {f.max() / f.min():.3f}", va="center", fontsize=8)
    ax.set_yticks(range(len(names)), list(reversed(names)))
    ax.set_xlabel("natural frequency (Hz)")
    ax.set_xlim(0.5, 3.6)
    ax.set_ylim(-0.7, len(names) - 0.3)
    ax.grid(True, axis="x", alpha=0.3)
    ax.set_title("Natural frequencies of the designs (rigid payload)")
    return fig


# ----------------------------------------------------------------------------- transmissibility
def _describe_struts(struts: Any) -> str:
    """A short description of a strut model with rounded values."""
    from hexiso.core.struts import SpringDamper

    if isinstance(struts, SpringDamper):
        k = np.asarray(struts.static_stiffness, float)
        c = np.asarray(struts.viscous_damping, float)
        return f"spring-damper, k = {k[0]:.1f} N/m, c = {c[0]:.3g} N s/m (per strut)"
    return str(struts.describe())


def transmissibility_step(ctx: StudyContext) -> StepResult:
    """Transmissibility of the adopted (note-di optimum) and the baseline design.

    Base motion at O_B to payload motion at O_P, diagonal terms. Sets
    ``ctx.shared["transmissibility"]`` (dict label -> FrequencyResponse).
    """
    from hexiso.core.struts import SpringDamper
    from hexiso.isolator.analysis import modes_report
    from hexiso.isolator.model import modal_damping
    from hexiso.isolator.system import IsolationSystem
    from hexiso.response import frequency_grid, rigid_model

    s = ctx.settings
    f = frequency_grid(s.fmin_hz, s.fmax_hz, s.frequency_points)
    designs: dict[str, tuple[Any, Any, Any]] = {}
    adopted = ctx.shared.get("adopted")
    if adopted is not None:
        designs["adopted"] = (adopted.hexapod, adopted.payload, adopted.stiffness)
    b = ctx.inputs.baseline
    designs["cubic"] = (b.hexapod, b.payload, b.stiffness)
    zeta = s.strut_damping_ratio
    responses: dict[str, Any] = {}
    summaries: dict[str, Any] = {}
    struts_desc: dict[str, str] = {}
    for label, (hexapod, payload, k) in designs.items():
        ctx.say(f"transmissibility of the {label} design ({f.size} frequencies)")
        fn = modes_report(IsolationSystem(hexapod, payload, k)).modes.frequencies_hz
        own = b.struts if label == "cubic" else None
        struts = modal_damping(
            own if own is not None else SpringDamper(k), 2 * math.pi * float(np.min(fn)), zeta
        )
        struts_desc[label] = _describe_struts(struts)
        with ctx.timer(f"{label} response"):
            T = rigid_model(hexapod, payload, struts).transmissibility(f)
            summaries[label] = T.summary(s.attenuation_hz)
        responses[label] = T
    ctx.shared["transmissibility"] = responses
    labels = list(responses)
    names = {
        "adopted": "adopted (hexiso note-di optimum)",
        "cubic": "cubic (note Table 4)" if _is_table4(b) else "baseline",
    }
    # Table: per axis.
    rows = []
    for j, dof in enumerate(_DOF):
        for lab in labels:
            a = summaries[lab].axes[j]
            rows.append(
                (
                    dof,
                    names[lab],
                    f"{a.peak_frequency_hz:.3f}",
                    f"{a.peak_magnitude:.3f}",
                    _f(a.isolation_frequency_hz, ".3f"),
                    *(f"{20 * math.log10(v):.1f}" if v > 0 else "" for v in a.attenuation),
                )
            )
    att_h = tuple(f"|T| at {x:g} Hz (dB)" for x in s.attenuation_hz)
    config = (
        f"base motion at O_B to payload motion at O_P, {_payload_name(ctx.inputs)}, viscous "
        f"struts with damping ratio {zeta:g} at the lowest mode"
    )
    table = Table(
        "transmissibility",
        f"Transmissibility per axis (diagonal terms): {config}",
        ("axis", "design", "peak f (Hz)", "peak |T|", "isolation from (Hz)", *att_h),
        tuple(rows),
        "Hz; |T| dimensionless (m/m, rad/rad); dB = 20 log10 |T|",
    )
    # Bands where the adopted design transmits at least 1 dB less (more) than the cubic one.
    bands: dict[str, list[list[float]]] = {}
    worse: dict[str, list[list[float]]] = {}
    if "adopted" in responses:
        da = np.abs(responses["adopted"].diagonal())
        dc = np.abs(responses["cubic"].diagonal())
        margin = 10 ** (BAND_MARGIN_DB / 20)
        for j, dof in enumerate(_DOF):
            bands[dof] = _intervals(f, da[:, j] * margin < dc[:, j])
            worse[dof] = _intervals(f, da[:, j] > dc[:, j] * margin)
    with ctx.timer("figures"):
        fig = _plot_transmissibility_pair(responses, names, f)
    figure = FigureItem(
        "transmissibility",
        fig,
        f"Transmissibility |T_ii| per axis (dimensionless; log-log, Hz): {config}. "
        "Solid: adopted design; dotted: cubic design (line styles of note Fig. 5); "
        "grey: |T| = 1.",
    )
    numbers = {
        "frequencies_hz": f.tolist(),
        "struts": struts_desc,
        "strut_damping_ratio": zeta,
        "summaries": {lab: summaries[lab].as_dict() for lab in labels},
        "diagonal_magnitude": {lab: np.abs(responses[lab].diagonal()).T.tolist() for lab in labels},
        "adopted_lower_than_cubic_hz": bands,
        "adopted_higher_than_cubic_hz": worse,
        "band_margin_db": BAND_MARGIN_DB,
        "natural_frequencies_hz": {
            lab: responses[lab].natural_frequencies_hz.tolist() for lab in labels
        },
    }
    text = [
        f"Both designs carry {_payload_name(ctx.inputs)}. Struts: "
        + "; ".join(f"{names[lab]}: {struts_desc[lab]}" for lab in labels)
        + f". Frequencies {s.fmin_hz:g} to {s.fmax_hz:g} Hz, {f.size} points."
    ]
    return StepResult(text=tuple(text), numbers=numbers, tables=(table,), figures=(figure,))


def _intervals(f: Array, mask: NDArray[np.bool_]) -> list[list[float]]:
    """Contiguous runs of ``mask`` as [f_start, f_end] pairs, Hz."""
    out: list[list[float]] = []
    start = None
    for i, v in enumerate(mask):
        if v and start is None:
            start = i
        if not v and start is not None:
            out.append([float(f[start]), float(f[i - 1])])
            start = None
    if start is not None:
        out.append([float(f[start]), float(f[-1])])
    return out


def _plot_transmissibility_pair(
    responses: Mapping[str, Any], names: Mapping[str, str], f: Array
) -> Any:
    from matplotlib.figure import Figure
    from matplotlib.ticker import LogLocator, NullLocator

    fig = Figure(figsize=(10.0, 6.0))
    axes = fig.subplots(2, 3, sharex=True)
    fig.subplots_adjust(left=0.07, right=0.985, bottom=0.09, top=0.9, wspace=0.25, hspace=0.25)
    styles: dict[str, dict[str, Any]] = {
        "adopted": {"ls": "-", "color": "C0"},
        "cubic": {"ls": ":", "color": "C3", "lw": 1.8},
    }
    for j, dof in enumerate(_DOF):
        ax = axes.flat[j]
        for lab, T in responses.items():
            ax.loglog(f, np.abs(T.diagonal()[:, j]), label=names[lab], **styles.get(lab, {}))
        ax.axhline(1.0, color="0.6", lw=0.7)
        ax.yaxis.set_major_locator(LogLocator(numticks=6))
        ax.yaxis.set_minor_locator(NullLocator())
        ax.xaxis.set_major_locator(LogLocator(numticks=6))
        ax.xaxis.set_minor_locator(NullLocator())
        unit = "m/m" if j < 3 else "rad/rad"
        ax.set_title(f"{dof} ({unit})", fontsize=10)
        ax.grid(True, which="both", alpha=0.25)
        if j >= 3:
            ax.set_xlabel("frequency (Hz)")
        if j % 3 == 0:
            ax.set_ylabel("|T_ii|")
    axes.flat[0].legend(fontsize=8)
    fig.suptitle("Transmissibility, base motion at O_B to payload motion at O_P")
    return fig


# ----------------------------------------------------------------------------- jitter
#: The frequencies at which the isolation of the line of sight is checked, Hz.
JITTER_CHECK_HZ = (10.0, 30.0, 100.0)


def jitter_step(ctx: StudyContext) -> StepResult:
    """The line of sight of note Fig. 5 (six panels), the FSM curve and the RMS jitter.

    The telescope's Craig-Bampton superelement (from the telescope step's model) on the
    adopted (``optimal``) and the baseline (``cubic``) isolator, and fixed to the base
    (``none``); the note's six load cases (Table 3).
    """
    if not ctx.settings.jitter:
        return StepResult("skipped", ("The line-of-sight step is off (`study.jitter = false`).",))
    if "telescope_model" not in ctx.shared:
        return StepResult(
            "skipped",
            ("The line-of-sight step needs the telescope step (`study.telescope = true`).",),
        )
    from hexiso.optics.jitter import analysis_from_telescope
    from hexiso.optics.plots import plot_cumulative_jitter, plot_los_panels
    from hexiso.response import default_base_psd
    from hexiso.structure.superelement import Superelement

    js = ctx.inputs.jitter_settings
    model = ctx.shared["telescope_model"]
    with ctx.timer("Craig-Bampton reduction"):
        ctx.say("Craig-Bampton reduction of the telescope")
        se = Superelement.from_telescope(model, progress=ctx.say)
    iso = {
        "optimal": ctx.shared["adopted_design"].isolator(js.strut_damping_ratio),
        "cubic": ctx.inputs.baseline.isolator(js.strut_damping_ratio),
    }
    with ctx.timer("line of sight"):
        ctx.say("line of sight: 6 load cases, 4 configurations")
        analysis = analysis_from_telescope(ctx.inputs.telescope_design, se, iso, js)
        los = analysis.run()
    psd = ctx.inputs.psd if ctx.inputs.psd is not None else default_base_psd(js.fmin_hz, js.fmax_hz)
    with ctx.timer("RMS jitter"):
        rnd = analysis.random(psd, los.frequencies_hz)
    f = los.frequencies_hz
    first = float(se.modal_frequencies_hz[0]) if se.n_modes else float("nan")
    first_part = se.part_of_mode[0] if se.n_modes else ""
    annotate = {f"{first:.0f} Hz: first telescope mode ({first_part})": first} if se.n_modes else {}
    confs = los.configurations

    def at(case: str, conf: str, fq: float) -> float:
        return float(np.interp(fq, f, los.los_arcsec(case, conf)))

    rows = []
    for case in los.image_motion_m:
        for conf in confs:
            y = los.los_arcsec(case, conf)
            i = int(np.argmax(y))
            rows.append(
                (
                    case,
                    conf,
                    f"{y[i]:.3e}",
                    f"{f[i]:.3g}",
                    *(f"{at(case, conf, fq):.3e}" for fq in JITTER_CHECK_HZ),
                )
            )
    table = Table(
        "los-summary",
        "Line of sight per load case and configuration (telescope FE model, "
        f"{se.n_modes} fixed-interface modes; struts damped to zeta = "
        f"{js.strut_damping_ratio:g} at the first isolator mode; telescope modal damping "
        f"{js.modal_damping:g})",
        (
            "load case",
            "configuration",
            "max LOS (arcsec)",
            "at (Hz)",
            *(f"LOS at {fq:g} Hz (arcsec)" for fq in JITTER_CHECK_HZ),
        ),
        tuple(rows),
        "arcsec (object space), Hz",
        "note Fig. 5",
    )
    # Checks of note section VI.
    tx_peak = max(float(los.los_arcsec("tx", c).max()) for c in confs)
    axial = max(float(los.los_arcsec(c, k).max()) for c in ("tz", "rz") for k in confs)
    sym = 0.0
    for a, b in (("tx", "ty"), ("rx", "ry")):
        for k in confs:
            ya, yb = los.los_arcsec(a, k), los.los_arcsec(b, k)
            big = ya > 1e-3 * ya.max()
            sym = max(sym, float(np.max(np.abs(yb[big] / ya[big] - 1))))
    reduces = all(
        at(c, "optimal", fq) < at(c, "none", fq)
        for c in ("tx", "ty", "rx", "ry")
        for fq in JITTER_CHECK_HZ
    )
    reduces_cubic = [
        f"{c} at {fq:g} Hz"
        for c in ("tx", "ty", "rx", "ry")
        for fq in JITTER_CHECK_HZ
        if not at(c, "cubic", fq) < at(c, "none", fq)
    ]
    none_peak_f = float(f[np.argmax(los.los_arcsec("tx", "none"))])
    cubic_modes = analysis.isolator_modes_hz("cubic")[:6]
    from hexiso.reference import NOTE_TABLE5_HZ

    dev = float(np.max(np.abs(cubic_modes / np.array(NOTE_TABLE5_HZ) - 1)))
    checks = (
        Check(
            "z and rz load cases: LOS below 1e-3 of the tx peak (symmetry)",
            axial < 1e-3 * tx_peak,
            f"max {axial:.3e} arcsec against tx peak {tx_peak:.3e}",
        ),
        Check(
            "tx and ty curves agree within 1 %, as do rx and ry",
            sym < 0.01,
            f"largest relative difference {sym:.2e}",
        ),
        Check(
            "the optimal isolator reduces the LOS at 10, 30 and 100 Hz (tx, ty, rx, ry)",
            reduces,
            "",
        ),
        Check(
            "without isolator the LOS peaks at the first telescope mode (note: 285 Hz)",
            bool(abs(none_peak_f / first - 1) < 0.01) if se.n_modes else False,
            f"peak at {none_peak_f:.1f} Hz; first mode {first:.1f} Hz ({first_part})",
        ),
        Check(
            "cubic isolator modes with the flexible telescope within 3 % of note Table 5",
            dev < 0.03,
            "modes "
            + ", ".join(f"{x:.3f}" for x in cubic_modes)
            + f" Hz; largest deviation {dev * 100:.2f} %",
        ),
        Check(
            f"RMS jitter with the optimal isolator <= {js.requirement_arcsec:g} arcsec",
            rnd.meets("optimal"),
            f"{rnd.rms_arcsec['optimal']:.3e} arcsec",
        ),
    )
    fig = plot_los_panels(los, annotate=annotate)
    fig_rms, _ = plot_cumulative_jitter(
        rnd.frequencies_hz, rnd.cumulative_rms_arcsec, requirement=js.requirement_arcsec
    )
    rms_rows = tuple(
        (k, f"{v:.4e}", "yes" if rnd.meets(k) else "no") for k, v in rnd.rms_arcsec.items()
    )
    psd_text = (
        "the `[psd]` table of the design file"
        if ctx.inputs.psd is not None
        else (
            "an illustrative microvibration spectrum: white from 5 Hz to the top of the band, "
            "1 mg RMS per translation and 1e-6 rad/s^2 RMS per rotation, nothing below 5 Hz "
            "(the note gives no spectrum)"
        )
    )
    text: tuple[str, ...] = (
        "The telescope superelement sits on the adopted isolator (`optimal`), on the "
        "baseline isolator (`cubic`), and directly on the base (`none`); `fsm` is the "
        f"optimal isolator with a fast steering mirror of {js.fsm_bandwidth_hz:g} Hz "
        "bandwidth acting on the line of sight. Load cases of note Table 3: "
        f"{js.translational_acceleration:g} m/s^2 along x, y, z and "
        f"{js.angular_acceleration:g} rad/s^2 about x, y, z, from {js.fmin_hz:g} to "
        f"{js.fmax_hz:g} Hz ({f.size} frequencies, refined around every resonance).",
        "The optical sensitivity L_img (note Eq. 19) comes from the prescription and is "
        "checked by ray tracing; the rigid-body motions of M1, M2 and the detector are "
        "area-weighted fits of their FE nodes (note Eqs. 16-18).",
        f"RMS jitter for {psd_text}.",
    )
    if reduces_cubic:
        text = (
            *text,
            "The cubic isolator does not reduce the LOS at: "
            + ", ".join(reduces_cubic)
            + " (its lateral modes rock the telescope).",
        )
    highlights = (
        f"Line of sight (note Fig. 5): without isolator the tx case peaks at "
        f"{float(np.max(los.los_arcsec('tx', 'none'))):.3g} arcsec at {none_peak_f:.0f} Hz "
        f"(first telescope mode {first:.0f} Hz, {first_part}); at 100 Hz the optimal "
        f"isolator cuts the tx LOS from {at('tx', 'none', 100):.2e} to "
        f"{at('tx', 'optimal', 100):.2e} arcsec, the cubic one to "
        f"{at('tx', 'cubic', 100):.2e}.",
        f"RMS jitter ({'[psd]' if ctx.inputs.psd is not None else 'illustrative PSD'}): "
        + ", ".join(f"{k} {v:.3g}" for k, v in rnd.rms_arcsec.items())
        + f" arcsec against {js.requirement_arcsec:g} arcsec.",
    )
    numbers = {
        "line_of_sight": los.as_dict(),
        "random": rnd.as_dict(curves=True),
        "sensitivity": analysis.sensitivity_dict(),
        "isolator_modes_hz": {k: analysis.isolator_modes_hz(k).tolist() for k in iso},
        "telescope_modes_hz": se.modal_frequencies_hz.tolist(),
        "state_space_states": analysis.state_space("optimal").n_states,
    }
    return StepResult(
        text=text,
        numbers=numbers,
        tables=(
            table,
            Table(
                "rms-jitter",
                f"RMS line of sight, {psd_text}",
                ("configuration", "RMS LOS (arcsec)", "meets requirement"),
                rms_rows,
                "arcsec",
                "",
            ),
        ),
        figures=(
            FigureItem(
                "los-panels",
                fig,
                "Line-of-sight magnitude (arcsec, object space) per load case: no "
                "isolator (dashed), optimal isolator (solid), cubic isolator (dotted), "
                "optimal + FSM (dash-dot)",
                "note Fig. 5",
            ),
            FigureItem(
                "rms-jitter",
                fig_rms,
                f"Cumulative RMS line of sight (arcsec), {psd_text}; requirement "
                f"{js.requirement_arcsec:g} arcsec",
                "",
            ),
        ),
        checks=checks,
        highlights=highlights,
    )


# ----------------------------------------------------------------------------- summary
def summary_step(ctx: StudyContext) -> StepResult:
    """What improved, by how much, over which band; every step's highlights and failures."""
    res = ctx.results
    text: list[str] = []
    rows: list[tuple[Any, ...]] = []
    numbers: dict[str, Any] = {}
    cubic = res.get("cubic")
    opt = res.get("optimisation")
    tr = res.get("transmissibility")
    if cubic is not None and opt is not None and cubic.status == "ok" and opt.status == "ok":
        fc = np.asarray(cubic.numbers["frequencies_hz"])
        di = opt.numbers["optima"]["note-di"]
        fa = np.asarray(di["frequencies_hz"])
        spread_c, spread_a = fc[-1] - fc[0], fa[-1] - fa[0]
        rows += [
            (
                "lowest to highest natural frequency",
                f"{fc[0]:.3f} to {fc[-1]:.3f}",
                f"{fa[0]:.3f} to {fa[-1]:.3f}",
                f"{100 * (spread_a / spread_c - 1):+.1f} % width",
                "Hz",
            ),
            (
                "kappa = f_max/f_min",
                f"{fc[-1] / fc[0]:.4f}",
                f"{fa[-1] / fa[0]:.4f}",
                f"{100 * ((fa[-1] / fa[0]) / (fc[-1] / fc[0]) - 1):+.1f} %",
                "-",
            ),
            (
                "largest translation/rotation coupling of a mode",
                f"{max(cubic.numbers['coupling_m_per_rad']):.3f}",
                f"{float(np.max(_coupling_ratios(np.asarray(di['mode_matrix_eq15'])))):.3f}",
                "",
                "m/rad",
            ),
            (
                "h - h* (decoupling, note Eq. 3)",
                _f(
                    cubic.numbers["center_of_mass_height"]
                    - (cubic.numbers["compliance_center_height"] or math.nan),
                    "+.4f",
                ),
                f"{di['h_minus_h_star']:+.1e}",
                "",
                "m",
            ),
        ]
        numbers["resonance_band_hz"] = {"cubic": [fc[0], fc[-1]], "adopted": [fa[0], fa[-1]]}
        text.append(
            f"The adopted design (hexiso note-di optimum) puts its six modes in "
            f"{fa[0]:.2f}-{fa[-1]:.2f} Hz against {fc[0]:.2f}-{fc[-1]:.2f} Hz for the cubic "
            f"design: the resonance band is {100 * (1 - spread_a / spread_c):.0f} % narrower "
            f"(kappa {fa[-1] / fa[0]:.3f} against {fc[-1] / fc[0]:.3f}), and its modes are "
            "decoupled about the centre of mass (h = h*)."
        )
    if tr is not None and tr.status == "ok" and "adopted" in tr.numbers["summaries"]:
        sa = tr.numbers["summaries"]["adopted"]["axes"]
        sc = tr.numbers["summaries"]["cubic"]["axes"]
        att = [a for a in ctx.settings.attenuation_hz if a >= 10.0] or list(
            ctx.settings.attenuation_hz
        )
        for dof in _DOF:
            for fz in att:
                k = list(ctx.settings.attenuation_hz).index(fz)
                a = sa[dof]["attenuation"][k]["db"]
                c = sc[dof]["attenuation"][k]["db"]
                if a is None or c is None:
                    continue
                rows.append(
                    (
                        f"|T_{dof}{dof}| at {fz:g} Hz",
                        f"{c:.1f}",
                        f"{a:.1f}",
                        f"{a - c:+.1f} dB",
                        "dB",
                    )
                )
        bands = tr.numbers["adopted_lower_than_cubic_hz"]
        numbers["adopted_lower_than_cubic_hz"] = bands
        band_text = "; ".join(
            f"{dof}: "
            + (
                ", ".join(f"{lo:.3g}-{hi:.4g} Hz" for lo, hi in bands[dof])
                if bands[dof]
                else "nowhere"
            )
            for dof in _DOF
        )
        worse = tr.numbers["adopted_higher_than_cubic_hz"]
        numbers["adopted_higher_than_cubic_hz"] = worse
        worse_text = "; ".join(
            f"{dof}: " + ", ".join(f"{lo:.3g}-{hi:.4g} Hz" for lo, hi in worse[dof])
            for dof in _DOF
            if worse[dof]
        )
        text.append(
            f"Frequency bands where the adopted design transmits at least {BAND_MARGIN_DB:g} dB "
            f"less base motion than the cubic design (diagonal terms): {band_text}. It "
            f"transmits at least {BAND_MARGIN_DB:g} dB more in: {worse_text or 'no band'}. "
            "Well below the modes both transmit |T| = 1."
        )
    table = Table(
        "summary",
        f"Adopted (hexiso note-di optimum) against cubic design (note Table 4), "
        f"{_payload_name(ctx.inputs)}",
        ("quantity", "cubic", "adopted", "change", "unit"),
        tuple(rows),
        "as stated per row; dB = 20 log10 |T| (negative: less transmitted)",
    )
    highlights = [h for r in res.values() for h in r.highlights]
    failed = [(name, c) for name, r in res.items() for c in r.checks if not c.passed]
    if failed:
        text.append(
            "**Checks not met:** "
            + "; ".join(f"{name}: {c.name} ({c.detail})" for name, c in failed)
            + "."
        )
    else:
        text.append("Every check the study makes is met.")
    skipped = [name for name, r in res.items() if r.status == "skipped"]
    if skipped:
        text.append("Steps not run: " + ", ".join(skipped) + " (see their sections).")
    if highlights:
        text.append("Findings of each step:")
        text.extend(f"- {h}" for h in highlights)
    numbers["highlights"] = highlights
    numbers["checks_failed"] = [{"step": n, **c.as_dict()} for n, c in failed]
    return StepResult(
        text=tuple(text),
        numbers=numbers,
        tables=(table,) if rows else (),
        highlights=(),
    )
