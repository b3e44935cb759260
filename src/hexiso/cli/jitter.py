"""``hexiso jitter``: line of sight of the telescope with and without the isolator."""

from __future__ import annotations

import argparse
import sys
import textwrap
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexiso.cli import args as cmd
from hexiso.errors import InputError
from hexiso.io.document import DesignDocument
from hexiso.io.reader import FREQUENCY_RANGE_HZ

if TYPE_CHECKING:
    from hexiso.core.active import ActiveStrut
    from hexiso.isolator.model import Design, Isolator
    from hexiso.optics.coupled import LineOfSight
    from hexiso.optics.jitter import JitterAnalysis, JitterSettings, RandomJitter
    from hexiso.response.random import BasePSD
    from hexiso.services.isolators import EvaluatedIsolator, HardMount
    from hexiso.services.telescope import Telescope
    from hexiso.structure.reduced import ImportedSuperelement
    from hexiso.structure.superelement import Superelement
    from hexiso.telescope.design import TelescopeDesign

__all__ = [
    "AnalysisInputs",
    "JitterRun",
    "add_analysis_options",
    "analysis_inputs",
    "jitter_analysis_of",
    "jitter_settings_of",
    "register",
    "run",
]

#: The files ``--out DIR`` receives.
_OUT_FILES = ("los_panels.png", "jitter.json")

_HELP = "line-of-sight jitter of the telescope on the isolators (note Fig. 5)"
_DESCRIPTION = """
Couple the built-in telescope (Craig-Bampton superelement; [telescope] of FILE overrides it)
with the isolators and compute the line of sight for the note's six base-acceleration load
cases (Table 3), hard-mounted, on each isolator and with a fast steering mirror. The
isolators: FILE's own [hexapod] and [struts] first ("your design", its struts as given),
then the references, the note-di optimum for the telescope's mass properties (--optimal
replaces it) and the cubic design of note Table 4 (--cubic replaces it); without
[hexapod] the note-di optimum is the adopted design. The hard mount fixes the telescope
at [bus] mounting_point, else at your design's base plane, else at note Table 4's
(docs/jitter.md). Image motion in um on the detector, line of sight in arcsec in object
space.
"""


def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
    """Add the ``jitter`` subcommand."""
    p = cmd.add_command(sub, "jitter", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(
        p, optional=True, help="TOML file with [telescope], [jitter] and [psd] sections (optional)"
    )
    add_analysis_options(p)
    p.add_argument(
        "--wfe", action="store_true",
        help="also the mirrors' wavefront error under the load cases (Zernike terms Z5 and "
        "up, the largest over the sweep; docs/wavefront.md)",
    )  # fmt: skip
    cmd.add_json(p, help="print one JSON object")
    cmd.add_output(
        p, metavar="DIR", help="write the six-panel figure (PNG) and the results (JSON) to DIR"
    )
    cmd.add_force(p, help="replace los_panels.png and jitter.json in --out")
    return p


def add_analysis_options(p: argparse.ArgumentParser) -> None:
    """The options that choose the coupled models: isolators, FSM, telescope, grid."""
    p.add_argument(
        "--optimal",
        metavar="D.toml",
        default=None,
        help="a reference isolator's design file instead of the note-di optimum for the "
        "telescope model's mass properties (what hexiso adopts)",
    )
    p.add_argument(
        "--cubic",
        metavar="D.toml",
        default=None,
        help="a reference isolator's design file instead of the cubic design of note Table 4",
    )
    p.add_argument(
        "--fsm-bandwidth",
        type=float,
        default=None,
        metavar="HZ",
        help="fast-steering-mirror loop bandwidth, Hz (default 5; 0: no FSM curve)",
    )
    p.add_argument(
        "--superelement",
        metavar="FILE.h5",
        default=None,
        help="an imported telescope (superelement file, docs/superelement.md) instead of "
        "the built-in one; its own modal damping is used",
    )
    cmd.add_mesh_size(p, help="telescope element size, mm (default: the design's; at most 1000)")
    cmd.add_no_cache(p)
    cmd.add_points(
        p,
        metavar="N",
        help="log-spaced frequencies before refinement (default 2000, at most 100000)",
    )


def jitter_settings_of(args: argparse.Namespace, doc: DesignDocument) -> JitterSettings:
    """The [jitter] settings of the file with the command-line overrides."""
    settings = doc.jitter_settings()
    if args.fsm_bandwidth is not None:
        top = FREQUENCY_RANGE_HZ[1]
        if not 0 <= args.fsm_bandwidth <= top:
            raise InputError(
                "--fsm-bandwidth",
                args.fsm_bandwidth,
                f"a frequency from 0 (no FSM curve) to {top:g} Hz (as [jitter] "
                "fsm_bandwidth_hz: at most the highest frequency analysed)",
            )
        settings = replace(settings, fsm_bandwidth_hz=args.fsm_bandwidth or None)
    if args.points is not None:
        if args.points < 2:
            raise InputError("--points", args.points, "an integer >= 2")
        cmd.check_int_range("--points", args.points, 2, cmd.MAX_POINTS)
        settings = replace(settings, points=args.points)
    return settings


@dataclass(frozen=True, eq=False)
class AnalysisInputs:
    """What ``hexiso jitter`` and ``hexiso budget`` analyse, checked before the work.

    Attributes
    ----------
    doc : DesignDocument
        The design file (empty without FILE).
    settings : JitterSettings
        Its ``[jitter]`` with the command-line overrides.
    psd : BasePSD or None
        Its ``[psd]``, covering the analysis band.
    telescope : TelescopeDesign or ImportedSuperelement
        The built-in telescope (``[telescope]``), or ``--superelement``'s model.
    mesh_size_m : float or None
        ``--mesh-size``, m.
    hard_mount : HardMount
        Where the hard-mounted baseline fixes the telescope
        (:func:`hexiso.services.isolators.hard_mount`).
    optimal, cubic : Design or None
        The designs of ``--optimal`` and ``--cubic`` (None: the note-di optimum for the
        telescope, note Table 4).
    hybrid : (ActiveStrut, bool) or None
        ``[control]``'s loop for the hybrid design
        (:meth:`hexiso.io.document.DesignDocument.hybrid_loop`).
    """

    doc: DesignDocument
    settings: JitterSettings
    psd: BasePSD | None
    telescope: TelescopeDesign | ImportedSuperelement
    mesh_size_m: float | None
    hard_mount: HardMount
    optimal: Design | None = None
    cubic: Design | None = None
    hybrid: tuple[ActiveStrut, bool] | None = None


def analysis_inputs(args: argparse.Namespace) -> AnalysisInputs:
    """Settings, PSD, isolators, the hard mount and the telescope, all checked before the
    work (the note-di optimum is searched for in :func:`jitter_analysis_of`)."""
    from hexiso.io.config import load_design
    from hexiso.isolator.model import Isolator
    from hexiso.isolator.note import note_design
    from hexiso.services.isolators import hard_mount

    doc = DesignDocument.load(args.file)
    settings = jitter_settings_of(args, doc)
    cmd.check_mesh_size("--mesh-size", args.mesh_size)
    psd = doc.psd(covering=settings)
    mount = hard_mount(doc)  # reads [hexapod], [struts] and [bus] mounting_point
    own = doc.isolator()
    optimal = load_design(args.optimal) if args.optimal else None
    cubic = load_design(args.cubic) if args.cubic else None
    known: dict[str, Isolator] = {} if own is None else {"design": Isolator(*own)}
    if optimal is not None:
        known["optimal"] = optimal.isolator()
    known["cubic"] = (cubic or note_design("cubic")).isolator()
    if args.superelement:
        from hexiso.io.superelement import read_superelement_file

        if args.mesh_size is not None:
            raise InputError("--mesh-size", args.mesh_size, "no mesh size with --superelement")
        imported = read_superelement_file(args.superelement)
        return AnalysisInputs(
            doc, settings, psd, imported, None, mount, optimal, cubic, doc.hybrid_loop()
        )
    from hexiso.optics.jitter import check_interface_fit
    from hexiso.telescope.resources import check_memory

    telescope = doc.telescope_design()
    mesh_m = None if args.mesh_size is None else args.mesh_size * 1e-3
    check_memory(telescope, mesh_m, name="--mesh-size" if mesh_m else "telescope.mesh_size_mm")
    check_interface_fit(known, telescope)
    return AnalysisInputs(
        doc, settings, psd, telescope, mesh_m, mount, optimal, cubic, doc.hybrid_loop()
    )


@dataclass(frozen=True, eq=False)
class JitterRun:
    """The jitter analysis of ``hexiso jitter`` and ``hexiso budget`` with what it evaluates.

    Attributes
    ----------
    analysis : JitterAnalysis
        The coupled models: ``"none"`` (hard-mounted), then the isolators' keys.
    telescope : Telescope
    isolators : dict of str to EvaluatedIsolator
        In order: your design first when the file has one, then the references.
    hard_mount : HardMount
        Where the hard-mounted baseline fixes the telescope.
    """

    analysis: JitterAnalysis
    telescope: Telescope
    isolators: dict[str, EvaluatedIsolator]
    hard_mount: HardMount

    def configurations(self) -> dict[str, dict[str, Any]]:
        """Each configuration's ``label``, ``role`` and ``isolator`` (or ``mounting``),
        JSON-ready (:func:`hexiso.services.isolators.configuration_descriptions`)."""
        from hexiso.services.isolators import configuration_descriptions

        a = self.analysis
        bandwidth = a.settings.fsm_bandwidth_hz if a.fsm is not None else None
        return configuration_descriptions(self.isolators, self.hard_mount, bandwidth)

    def labels(self) -> dict[str, str]:
        """``{configuration: label}``."""
        return {k: v["label"] for k, v in self.configurations().items()}

    def telescope_dict(self) -> dict[str, Any]:
        """The telescope analysed and its modal damping, JSON-ready
        (:meth:`hexiso.services.telescope.Telescope.damping_dict`)."""
        return self.telescope.damping_dict(self.analysis.settings)

    def description_lines(self) -> list[str]:
        """What was evaluated, for the text outputs: each isolator's parameters, the hard
        mount and the telescope with its modal damping."""
        from hexiso.services.isolators import parameters_text

        lines = ["Isolators evaluated (the first is the one the verdict is about):"]
        lines += [f"  {parameters_text(iso)}" for iso in self.isolators.values()]
        lines.append(f"  hard-mounted (no isolator): {self.hard_mount.description}")
        lines.append(f"Telescope: {self.telescope.damping_text(self.analysis.settings)}.")
        return [textwrap.fill(x, width=100, subsequent_indent="      ") for x in lines]


def telescope_of(
    inputs: AnalysisInputs, args: argparse.Namespace, progress: Callable[[str], None]
) -> Telescope:
    """The built-in telescope of ``inputs`` (through the model cache of ``args``), or
    ``--superelement``'s."""
    from hexiso.services.telescope import Telescope
    from hexiso.telescope.design import TelescopeDesign

    source = inputs.telescope
    if isinstance(source, TelescopeDesign):
        cache = cmd.model_cache(args)
        return Telescope.built_in(source, inputs.mesh_size_m, cache, progress=progress)
    return Telescope.from_file(source, Path(args.superelement))


def jitter_analysis_of(
    inputs: AnalysisInputs, args: argparse.Namespace, progress: Callable[[str], None]
) -> JitterRun:
    """The jitter analysis of the built-in (or the imported) telescope on the isolators of
    the rule (:func:`hexiso.services.isolators.evaluated_isolators`: the file's own design
    first, then the references) and hard-mounted by the rule of
    :func:`hexiso.services.isolators.hard_mount`."""
    from hexiso.services.isolators import evaluated_isolators
    from hexiso.services.telescope import jitter_analysis

    cache = cmd.model_cache(args)
    telescope = telescope_of(inputs, args, progress)
    evaluated = evaluated_isolators(
        inputs.doc,
        telescope.payload,
        inputs.settings,
        cache,
        optimal=inputs.optimal,
        cubic=inputs.cubic,
        progress=progress,
        hybrid=inputs.hybrid,
    )
    isolators = {k: e.isolator for k, e in evaluated.items()}
    telescope.check_fit(isolators)
    mount = inputs.hard_mount
    analysis = jitter_analysis(
        telescope, isolators, inputs.settings, hard_mount_height_m=mount.height_m
    )
    return JitterRun(analysis, telescope, evaluated, mount)


def run(args: argparse.Namespace) -> int:
    """Run ``hexiso jitter``."""
    from hexiso.cli.progress import StageProgress
    from hexiso.cli.textout import to_json
    from hexiso.infra.output import check_output_files

    # stage lines on stderr, and a bar per counted stage when stderr is a terminal
    progress = StageProgress(quiet=bool(args.json))
    # Everything that can be wrong with the input is checked before the work starts.
    if args.out:
        check_output_files(args.out, _OUT_FILES, option="--out", force=args.force)
    inputs = analysis_inputs(args)
    terms = inputs.doc.optics().zernike_terms if args.wfe else 0  # [optics] checked first
    with progress:
        evaluated = jitter_analysis_of(inputs, args, progress)
    analysis, telescope = evaluated.analysis, evaluated.telescope
    settings, psd_file, se = inputs.settings, inputs.psd, telescope.superelement
    isolators = analysis.isolators
    t0 = time.perf_counter()
    f = analysis.frequencies()
    responses = analysis.transmissibilities(f)  # one solve for the LOS and the RMS
    los = analysis.run(f, responses=responses)
    seconds_los = time.perf_counter() - t0
    psd = _psd_used(psd_file, settings, args.file)
    random = analysis.random(psd.psd, f, responses=responses, hard_mount_grid=True)
    result: dict[str, Any] = los.as_dict()
    result["sensitivity"] = analysis.sensitivity_dict()
    result["isolator_modes_hz"] = {k: analysis.isolator_modes_hz(k).tolist() for k in isolators}
    # the payload's coupled modes on each isolator (isolator and flexible modes)
    result["coupled_modes_hz"] = result["isolator_modes_hz"]
    result["configurations"] = evaluated.configurations()
    result["hard_mount"] = evaluated.hard_mount.as_dict()
    result["telescope_source"] = args.superelement or "built-in"
    result["telescope"] = evaluated.telescope_dict()
    result["telescope_modes_hz"] = se.modal_frequencies_hz.tolist()
    result["settings"] = {k: getattr(settings, k) for k in settings.__dataclass_fields__}
    result["random"] = _random_dict(random)
    result["psd"] = {"source": psd.source, "description": psd.description}
    if args.wfe:
        result["wavefront"] = _load_case_wfe(evaluated, f, terms)
    result["seconds"] = {"los": seconds_los, "total": progress.elapsed()}
    if args.out:
        _write(Path(args.out), los, evaluated, result)
    if args.json:
        print(to_json(result))
        return 0
    print(_text(evaluated, los, random, psd, result))
    if args.wfe:
        print(_wfe_text(result["wavefront"], evaluated.labels()))
    return 0


def _load_case_wfe(run: JitterRun, f: Any, terms: int) -> dict[str, Any]:
    """The wavefront error under the load cases (:func:`hexiso.optics.wfe.load_case_wavefront`)
    on the telescope's mirrors (:func:`hexiso.services.wavefront.mirrors_of`)."""
    from hexiso.optics.wfe import load_case_wavefront, mirror_wavefront
    from hexiso.services.wavefront import mirrors_of

    t = run.telescope
    mirrors = mirror_wavefront(t.superelement, mirrors_of(t.design, t.imported), terms)
    cases = load_case_wavefront(run.analysis, mirrors.pupil_rows, f)
    return {"first_kept": 5, "load_cases": cases}


def _wfe_text(wfe: dict[str, Any], names: dict[str, str]) -> str:
    from hexiso.cli.textout import format_table

    cases = wfe["load_cases"]
    keys = list(next(iter(cases.values())))
    rows = [
        [names.get(c, c), *(f"{1e9 * v[k]['peak_rms_wfe_m']:.3g} @ {v[k]['at_hz']:.4g}"
                             for k in keys)]
        for c, v in cases.items()
    ]  # fmt: skip
    title = "Wavefront error under the load cases: the largest RMS (Z5 and up, nm) and where (Hz)"
    return "\n" + format_table(["configuration", *keys], rows, title=title)


@dataclass(frozen=True)
class _PSDUsed:
    """The base-acceleration PSD of the RMS jitter and what it is, in words."""

    psd: BasePSD
    source: str  # "file" (the [psd] section) or "default" (the illustrative spectrum)
    description: str


def _psd_used(psd_file: BasePSD | None, settings: JitterSettings, file: str | None) -> _PSDUsed:
    """The [psd] of FILE, or the illustrative default spectrum over the analysis band."""
    import numpy as np
    import scipy.integrate

    from hexiso.response import default_base_psd
    from hexiso.response.random import MICROVIBRATION_FMIN_HZ
    from hexiso.units import MILLI_G

    if psd_file is not None:
        f = psd_file.frequencies_hz
        return _PSDUsed(
            psd_file,
            "file",
            f"the [psd] section of {file}: {f.size} points from {f[0]:g} to {f[-1]:g} Hz",
        )
    psd = default_base_psd(settings.fmin_hz, settings.fmax_hz)
    rms = np.sqrt(scipy.integrate.trapezoid(psd.values, psd.frequencies_hz, axis=0))
    lo = max(MICROVIBRATION_FMIN_HZ, settings.fmin_hz)
    return _PSDUsed(
        psd,
        "default",
        f"the illustrative default (no [psd] section): white base acceleration from {lo:g} "
        f"to {settings.fmax_hz:g} Hz, {rms[0] / MILLI_G:.3g} mg RMS per translation and "
        f"{rms[3]:.3g} rad/s^2 RMS per rotation, nothing below {lo:g} Hz (that band is "
        "left to the attitude control and the fast steering mirror); give your own "
        "spectrum in a [psd] section",
    )


def _random_dict(random: RandomJitter) -> dict[str, Any]:
    """The RMS jitter, JSON-ready, with the verdict of each configuration in words."""
    from hexiso.optics.requirement import requirement_verdict

    out: dict[str, Any] = random.as_dict()
    out["verdict"] = {
        k: requirement_verdict(v, random.requirement_arcsec) for k, v in random.rms_arcsec.items()
    }
    return out


def _write(out_dir: Path, los: LineOfSight, run: JitterRun, result: dict[str, Any]) -> None:
    """The six-panel figure (PNG) and the results (JSON) in ``out_dir``."""
    from hexiso.cli.textout import to_json
    from hexiso.infra.output import write_figure_atomic, write_text_atomic
    from hexiso.optics.plots import add_caption, plot_los_panels

    se = run.telescope.superelement
    fig = plot_los_panels(los, annotate=_annotations(run.analysis, se), labels=legend_labels(run))
    add_caption(fig, run.description_lines())
    write_figure_atomic(fig, out_dir / _OUT_FILES[0], dpi=110, fmt="png")
    write_text_atomic(out_dir / _OUT_FILES[1], to_json(result))
    for name in _OUT_FILES:
        print(f"wrote {out_dir / name}", file=sys.stderr)


def legend_labels(run: JitterRun) -> dict[str, str]:
    """The figures' legend entries: each configuration's label with its struts (model and
    damping), the hard mount with its height."""
    out = run.labels()
    for key, iso in run.isolators.items():
        d = iso.parameters()
        damping = d.get("damping_n_s_per_m")
        if isinstance(damping, float):
            what = f"c = {damping:.3g} N s/m"
        elif "loss_factor" in d:
            what = "hysteretic"
        else:
            what = iso.isolator.struts.name
        out[key] = f"{out[key]}: {what}"
    out["none"] = f"{out['none']}, O_P {1e3 * run.hard_mount.height_m:.4g} mm above O_B"
    return out


def _rms_lines(random: RandomJitter, psd: _PSDUsed, names: dict[str, str]) -> list[str]:
    """The RMS line of sight of each configuration against the requirement, and the PSD."""
    from hexiso.cli.textout import format_table

    req = random.requirement_arcsec
    verdicts = _random_dict(random)["verdict"]
    return [
        format_table(
            ["configuration", "RMS LOS (arcsec)", f"against {req:g} arcsec"],
            [[names.get(k, k), f"{v:.4g}", verdicts[k]] for k, v in random.rms_arcsec.items()],
            title=f"RMS line of sight against the requirement ({req:g} arcsec RMS)",
        ),
        textwrap.fill(f"PSD: {psd.description}.", width=92, subsequent_indent="  "),
    ]


def _text(
    run: JitterRun,
    los: LineOfSight,
    random: RandomJitter,
    psd: _PSDUsed,
    result: dict[str, Any],
) -> str:
    """The readable terminal form of ``hexiso jitter``."""
    from hexiso.cli.textout import format_matrix, format_table
    from hexiso.optics.coupled import los_table_rows

    analysis = run.analysis
    names = run.labels()
    parts = [
        *run.description_lines(),
        "",
        format_matrix(
            analysis.sensitivity,
            ["dx", "dy"],
            result["sensitivity"]["columns"],
            fmt="{:7.3f}",
            title="Optical sensitivity L_img (note Eq. 19): m/m and m/rad",
        ),
        "",
        format_table(
            ["case", "configuration", "max (arcsec)", "at (Hz)", "10 Hz", "30 Hz", "100 Hz"],
            [
                [case, names[conf], f"{peak:.3e}", f"{fp:.3g}", *(f"{v:.3e}" for v in at)]
                for case, conf, peak, fp, at in los_table_rows(los, (10.0, 30.0, 100.0))
            ],
            title="Line of sight (object space, arcsec) per load case (note Table 3)",
        ),
        "",
        *_rms_lines(random, psd, names),
        f"\n{los.frequencies_hz.size} frequencies; LOS of all cases and configurations in "
        f"{result['seconds']['los']:.2f} s; total {result['seconds']['total']:.1f} s",
    ]
    return "\n".join(parts)


def _annotations(analysis: JitterAnalysis, se: Superelement) -> dict[str, float]:
    out = {}
    if se.n_modes:
        part = f" ({se.part_of_mode[0]})" if se.part_of_mode else ""
        out[f"{se.modal_frequencies_hz[0]:.0f} Hz{part}"] = float(se.modal_frequencies_hz[0])
    return out
