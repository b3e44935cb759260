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
    from hexiso.isolator.model import Design, Isolator
    from hexiso.optics.coupled import LineOfSight
    from hexiso.optics.jitter import JitterAnalysis, JitterSettings, RandomJitter
    from hexiso.response.random import BasePSD
    from hexiso.services.telescope import Telescope
    from hexiso.structure.reduced import ImportedSuperelement
    from hexiso.structure.superelement import Superelement
    from hexiso.telescope.design import TelescopeDesign

__all__ = [
    "AnalysisInputs",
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
with the optimal and the cubic isolator and compute the line of sight for the note's six
base-acceleration load cases (Table 3), without isolator, with each isolator and with a fast
steering mirror. Image motion in um on the detector, line of sight in arcsec in object
space.
"""


def register(sub: cmd.Subparsers) -> argparse.ArgumentParser:
    """Add the ``jitter`` subcommand."""
    p = cmd.add_command(sub, "jitter", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(
        p, optional=True, help="TOML file with [telescope], [jitter] and [psd] sections (optional)"
    )
    add_analysis_options(p)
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
        help="the optimal isolator's design file (default: the note-di optimum "
        "for the telescope model's mass properties, as the study adopts)",
    )
    p.add_argument(
        "--cubic",
        metavar="D.toml",
        default=None,
        help="the cubic isolator's design file (default: note Table 4)",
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
    isolators : dict of str to Isolator
        ``cubic`` (``--cubic`` or note Table 4) and, with ``--optimal``, ``optimal``.
    telescope : TelescopeDesign or ImportedSuperelement
        The built-in telescope (``[telescope]``), or ``--superelement``'s model.
    mesh_size_m : float or None
        ``--mesh-size``, m.
    """

    doc: DesignDocument
    settings: JitterSettings
    psd: BasePSD | None
    isolators: dict[str, Isolator]
    telescope: TelescopeDesign | ImportedSuperelement
    mesh_size_m: float | None


def analysis_inputs(args: argparse.Namespace) -> AnalysisInputs:
    """Settings, PSD, isolators and the telescope, all checked before the work."""
    from hexiso.io.config import load_design
    from hexiso.isolator.note import note_design

    doc = DesignDocument.load(args.file)
    settings = jitter_settings_of(args, doc)
    cmd.check_mesh_size("--mesh-size", args.mesh_size)
    psd = doc.psd(covering=settings)
    zeta = settings.strut_damping_ratio
    cubic: Design = load_design(args.cubic) if args.cubic else note_design("cubic")
    isolators = {"cubic": cubic.isolator(zeta, "cubic")}
    if args.optimal:
        isolators = {"optimal": load_design(args.optimal).isolator(zeta, "optimal"), **isolators}
    if args.superelement:
        from hexiso.io.superelement import read_superelement_file

        if args.mesh_size is not None:
            raise InputError("--mesh-size", args.mesh_size, "no mesh size with --superelement")
        imported = read_superelement_file(args.superelement)
        return AnalysisInputs(doc, settings, psd, isolators, imported, None)
    from hexiso.optics.jitter import check_interface_fit
    from hexiso.telescope.resources import check_memory

    telescope = doc.telescope_design()
    mesh_m = None if args.mesh_size is None else args.mesh_size * 1e-3
    check_memory(telescope, mesh_m, name="--mesh-size" if mesh_m else "telescope.mesh_size_mm")
    check_interface_fit(isolators, telescope)
    return AnalysisInputs(doc, settings, psd, isolators, telescope, mesh_m)


def jitter_analysis_of(
    inputs: AnalysisInputs, args: argparse.Namespace, progress: Callable[[str], None]
) -> tuple[JitterAnalysis, Telescope]:
    """The jitter analysis of the built-in (or the imported) telescope on the isolators;
    without ``--optimal`` the optimal one is the isolator hexiso adopts for the
    telescope's mass properties (:func:`hexiso.services.design.adopted_design`)."""
    from hexiso.services.design import adopted_design
    from hexiso.services.telescope import Telescope, jitter_analysis
    from hexiso.telescope.design import TelescopeDesign

    cache = cmd.model_cache(args)
    source = inputs.telescope
    if isinstance(source, TelescopeDesign):
        telescope = Telescope.built_in(source, inputs.mesh_size_m, cache, progress=progress)
    else:
        telescope = Telescope.from_file(source, Path(args.superelement))
    isolators = dict(inputs.isolators)
    if "optimal" not in isolators:
        progress("optimising the note-di design for the telescope's mass properties")
        design, _ = adopted_design(telescope.payload, cache)
        optimal = design.isolator(inputs.settings.strut_damping_ratio, "optimal")
        isolators = {"optimal": optimal, **isolators}
        telescope.check_fit(isolators)
    return jitter_analysis(telescope, isolators, inputs.settings), telescope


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
    with progress:
        analysis, telescope = jitter_analysis_of(inputs, args, progress)
    settings, psd_file, se = inputs.settings, inputs.psd, telescope.superelement
    isolators = analysis.isolators
    t0 = time.perf_counter()
    f = analysis.frequencies()
    responses = analysis.transmissibilities(f)  # one solve for the LOS and the RMS
    los = analysis.run(f, responses=responses)
    seconds_los = time.perf_counter() - t0
    psd = _psd_used(psd_file, settings, args.file)
    random = analysis.random(psd.psd, f, responses=responses)
    result: dict[str, Any] = los.as_dict()
    result["sensitivity"] = analysis.sensitivity_dict()
    result["isolator_modes_hz"] = {k: analysis.isolator_modes_hz(k).tolist() for k in isolators}
    # the payload's coupled modes on each isolator (isolator and flexible modes)
    result["coupled_modes_hz"] = result["isolator_modes_hz"]
    result["telescope_source"] = args.superelement or "built-in"
    result["telescope_modes_hz"] = se.modal_frequencies_hz.tolist()
    result["settings"] = {k: getattr(settings, k) for k in settings.__dataclass_fields__}
    result["random"] = _random_dict(random)
    result["psd"] = {"source": psd.source, "description": psd.description}
    result["seconds"] = {"los": seconds_los, "total": progress.elapsed()}
    if args.out:
        _write(Path(args.out), los, analysis, se, result)
    if args.json:
        print(to_json(result))
        return 0
    print(_text(analysis, los, random, psd, result))
    return 0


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


def _write(
    out_dir: Path,
    los: LineOfSight,
    analysis: JitterAnalysis,
    se: Superelement,
    result: dict[str, Any],
) -> None:
    """The six-panel figure (PNG) and the results (JSON) in ``out_dir``."""
    from hexiso.cli.textout import to_json
    from hexiso.infra.output import write_figure_atomic, write_text_atomic
    from hexiso.optics.plots import plot_los_panels

    fig = plot_los_panels(los, annotate=_annotations(analysis, se))
    write_figure_atomic(fig, out_dir / _OUT_FILES[0], dpi=110, fmt="png")
    write_text_atomic(out_dir / _OUT_FILES[1], to_json(result))
    for name in _OUT_FILES:
        print(f"wrote {out_dir / name}", file=sys.stderr)


#: How the terminal names each configuration of the line of sight.
_CONFIGURATION_NAMES = {
    "none": "no isolator",
    "optimal": "optimal",
    "cubic": "cubic",
    "fsm": "optimal + FSM",
}


def _rms_lines(random: RandomJitter, psd: _PSDUsed, settings: JitterSettings) -> list[str]:
    """The RMS line of sight of each configuration against the requirement, and the PSD."""
    from hexiso.cli.textout import format_table

    req = random.requirement_arcsec
    names = dict(_CONFIGURATION_NAMES)
    if settings.fsm_bandwidth_hz is not None:
        names["fsm"] = f"optimal + FSM ({settings.fsm_bandwidth_hz:g} Hz)"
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
    analysis: JitterAnalysis,
    los: LineOfSight,
    random: RandomJitter,
    psd: _PSDUsed,
    result: dict[str, Any],
) -> str:
    """The readable terminal form of ``hexiso jitter``."""
    from hexiso.cli.textout import format_matrix, format_table
    from hexiso.optics.coupled import los_table_rows

    parts = [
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
                [case, conf, f"{peak:.3e}", f"{fp:.3g}", *(f"{v:.3e}" for v in at)]
                for case, conf, peak, fp, at in los_table_rows(los, (10.0, 30.0, 100.0))
            ],
            title="Line of sight (object space, arcsec) per load case (note Table 3)",
        ),
        "",
        *_rms_lines(random, psd, analysis.settings),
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
