"""``hexiso telescope``: build the telescope FE model, print mass properties and modes."""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import TYPE_CHECKING, Any

import numpy as np

from hexiso.cli import args as cmd
from hexiso.errors import InputError
from hexiso.telescope.design import DEFAULT_VARIANT, VARIANTS

if TYPE_CHECKING:
    from collections.abc import Callable

    from hexiso.core.payload import RigidPayload
    from hexiso.infra.cache import ModelCache
    from hexiso.telescope.cached import CachedTelescope
    from hexiso.telescope.design import TelescopeDesign
    from hexiso.telescope.model import MassProperties, Modes, TelescopeModel

__all__ = ["register", "run"]

_HELP = "build the telescope finite-element model; mass properties and modes"
_DESCRIPTION = """
Mesh and assemble the Cassegrain telescope (the `note` variant unless --variant or the
[telescope] section of FILE says otherwise; the section's other keys change it), compare
its mass properties with the reference payload and print its clamped-interface and
free-free modes. With --tune TARGETS.toml, fit the design's parameters to the targets
of that file instead (model updating) and print the residuals, the fitted parameters and
the sensitivities; --out writes the tuned [telescope] section.
"""


def register(subparsers: cmd.Subparsers) -> argparse.ArgumentParser:
    """Add the ``telescope`` subcommand to an argparse subparsers object."""
    p = cmd.add_command(subparsers, "telescope", run, help=_HELP, description=_DESCRIPTION)
    cmd.add_design_file(p, optional=True)
    p.add_argument(
        "--variant",
        choices=list(VARIANTS),
        default=None,
        help=f"the built-in telescope (default: the file's variant, else {DEFAULT_VARIANT})",
    )
    p.add_argument(
        "--tune",
        default=None,
        metavar="TARGETS.toml",
        help="fit the design to the targets of this file (model updating)",
    )
    cmd.add_output(
        p, metavar="OUT.toml", help="with --tune: write the tuned [telescope] section there"
    )
    cmd.add_mesh_size(
        p,
        help="global element size in mm (default: the design's, 45 mm; at most 1000, and "
        "refused when the model's memory estimate exceeds 16 GiB)",
    )
    p.add_argument(
        "--modes",
        type=int,
        default=12,
        metavar="N",
        help="number of elastic modes to print (default 12)",
    )
    cmd.add_json(p, help="print JSON instead of tables")
    cmd.add_no_cache(p)
    p.add_argument(
        "--vtu",
        default=None,
        metavar="OUT.vtu",
        help="write the mesh, part ids and mode shapes to a VTU file",
    )
    p.add_argument(
        "--export",
        default=None,
        metavar="FILE.h5",
        help="write the telescope's Craig-Bampton superelement with its optics as a "
        "superelement file (docs/superelement.md)",
    )
    cmd.add_force(p, help="replace an existing --vtu, --export or --out file")
    return p


def _modes(
    built: CachedTelescope, n_modes: int, cache: ModelCache, progress: Callable[[str], None]
) -> tuple[MassProperties, Modes, Modes, dict[str, float]]:
    """Mass properties, clamped-interface and free-free modes, and the seconds of each, s
    (the modes from the model cache when it holds them)."""
    from hexiso.telescope.cached import telescope_modes

    model = built.model
    seconds = dict(model.seconds)
    t0 = time.perf_counter()
    mp = model.mass_properties()
    seconds["mass_properties"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    progress("clamped-interface modes")
    cm = telescope_modes(built, "clamped", n_modes, cache, progress=progress)
    seconds["clamped_modes"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    progress("free-free modes")
    fm = telescope_modes(built, "free", n_modes + 6, cache, progress=progress)
    seconds["free_modes"] = time.perf_counter() - t0
    return mp, cm, fm, seconds


def _summary(
    model: TelescopeModel,
    design: TelescopeDesign,
    mesh_size: float,
    ref: RigidPayload,
    modes: tuple[MassProperties, Modes, Modes],
) -> dict[str, Any]:
    """The printed and JSON summary of the model (``checks``, ``seconds``: the caller's)."""
    mp, cm, fm = modes
    return {
        "variant": design.variant,
        "dofs": model.ndof,
        "elements": int(model.mesh.tets.shape[0]),
        "mesh_size_mm": mesh_size * 1e3,
        "mass": mp.mass,
        "center_of_mass": mp.center_of_mass.tolist(),
        "inertia": mp.inertia.tolist(),
        "interface_height": model.interface_height,
        "com_height_above_interface": float(mp.center_of_mass[2]) - model.interface_height,
        "reference": {
            "mass": ref.mass,
            "inertia": [float(x) for x in np.diag(ref.inertia)],
            "com_height": ref.com_height,
        },
        "part_masses": model.part_masses(),
        "clamped_modes_hz": cm.frequencies_hz.tolist(),
        "clamped_effective_mass": np.asarray(cm.effective_mass).tolist(),
        "mode_parts": cm.dominant_parts,
        "free_modes_hz": fm.frequencies_hz.tolist(),
        "free_mode_parts": fm.dominant_parts,
        "prescription": design.prescription.summary(),
    }


def run(args: argparse.Namespace) -> int:
    """Run the command; returns the exit status (0: all checks pass, 1: a check fails)."""
    from hexiso.infra.output import check_output_file
    from hexiso.io.document import DesignDocument
    from hexiso.isolator.note import reference_payload
    from hexiso.telescope.acceptance import TELESCOPE_LIMITS, acceptance_checks
    from hexiso.telescope.cached import telescope_model, telescope_superelement
    from hexiso.telescope.resources import check_memory

    cmd.check_int_range("--modes", args.modes, 1, 200)
    cmd.check_mesh_size("--mesh-size", args.mesh_size)
    if getattr(args, "tune", None):
        from hexiso.cli.tune import run_tune

        return run_tune(args)
    if getattr(args, "out", None):
        raise InputError("--out", args.out, "only with --tune (the tuned [telescope] section)")
    if args.vtu:
        # (a Namespace built without --force, as by an API caller, does not replace files)
        check_output_file(args.vtu, option="--vtu", force=getattr(args, "force", False))
    export = getattr(args, "export", None)
    if export:
        check_output_file(export, option="--export", force=getattr(args, "force", False))
    from hexiso.cli.progress import StageProgress

    # stage lines on stderr, and a bar per counted stage when stderr is a terminal
    progress = StageProgress(quiet=bool(args.json))

    design = DesignDocument.load(args.file).telescope_design(getattr(args, "variant", None))
    mesh_size = None if args.mesh_size is None else args.mesh_size * 1e-3
    check_memory(design, mesh_size, name="--mesh-size" if mesh_size else "telescope.mesh_size_mm")
    cache = cmd.model_cache(args)
    with progress:
        built = telescope_model(design, mesh_size, cache, progress=progress)
        model = built.model
        mp, cm, fm, seconds = _modes(built, args.modes, cache, progress)
    if args.vtu:
        t0 = time.perf_counter()
        from hexiso.io.vtu import write_vtu

        write_vtu(model, args.vtu, cm)
        seconds["vtu"] = time.perf_counter() - t0
    if export:
        from hexiso.io.superelement import export_telescope

        t0 = time.perf_counter()
        with progress:
            progress("Craig-Bampton reduction")
            se = telescope_superelement(built, cache, progress=progress)
        export_telescope(model, se, design, export)
        print(f"wrote {export}", file=sys.stderr)
        seconds["export"] = time.perf_counter() - t0
    seconds["total"] = progress.elapsed()

    ref = reference_payload()
    checks = {c.key: c.passed for c in acceptance_checks(mp, cm, fm, ref, TELESCOPE_LIMITS)}
    ok = all(checks.values())
    size = design.mesh_size if mesh_size is None else mesh_size
    out = _summary(model, design, size, ref, (mp, cm, fm))
    out["checks"] = checks
    out["seconds"] = seconds
    if args.json:
        print(json.dumps(out, indent=2))
        return 0 if ok else 1
    _print_report(out, cm, fm)
    return 0 if ok else 1


def _mark(ok: bool) -> str:
    return "ok  " if ok else "FAIL"


def _print_report(out: dict[str, Any], cm: Any, fm: Any) -> None:
    from hexiso.telescope.acceptance import TELESCOPE_LIMITS

    ref = out["reference"]
    I = np.array(out["inertia"])
    c = out["checks"]
    print(
        f"telescope FE model ({out['variant']} variant): {out['elements']} quadratic "
        f"tetrahedra, {out['dofs']} DOF "
        f"(mesh size {out['mesh_size_mm']:g} mm)"
    )
    print("\nmass properties (about the CoM, frame {P}; reference: the note's payload)")
    print(f"  {'':22s}{'hexiso':>12s}{'reference':>12s}{'diff':>9s}")
    print(
        f"  {'mass, kg':22s}{out['mass']:12.3f}{ref['mass']:12.3f}"
        f"{100 * (out['mass'] / ref['mass'] - 1):8.2f}%  {_mark(c['mass'])}"
    )
    for k, name in enumerate(("Ixx", "Iyy", "Izz")):
        print(
            f"  {name + ', kg m^2':22s}{I[k, k]:12.5f}{ref['inertia'][k]:12.5f}"
            f"{100 * (I[k, k] / ref['inertia'][k] - 1):8.2f}%  {_mark(c['inertia'])}"
        )
    com = out["center_of_mass"]
    print(
        f"  {'CoM height, m':22s}{com[2]:12.4f}{ref['com_height']:12.4f}"
        f"{1e3 * (com[2] - ref['com_height']):7.1f}mm  {_mark(c['com_height'])}"
    )
    print(f"  CoM in {{P}}: ({com[0]:.2e}, {com[1]:.2e}, {com[2]:.4f}) m")
    print("\nclamped-interface modes (no isolator)")
    print(
        f"  {'#':>3s}{'f, Hz':>10s}  {'part (max strain energy)':26s}"
        f"{'m_x':>7s}{'m_y':>7s}{'m_z':>7s} kg {'I_rx':>7s}{'I_ry':>7s}{'I_rz':>7s} kg m^2"
    )
    for j, (f, p) in enumerate(zip(cm.frequencies_hz, cm.dominant_parts, strict=True)):
        me = cm.effective_mass[j]
        print(
            f"  {j + 1:3d}{f:10.1f}  {p:26s}{me[0]:7.3f}{me[1]:7.3f}{me[2]:7.3f}    "
            f"{me[3]:7.4f}{me[4]:7.4f}{me[5]:7.4f}"
        )
    lo, hi = TELESCOPE_LIMITS.first_mode_hz
    print(
        f"  first mode in {lo:g}-{hi:g} Hz: "
        f"{_mark(c['first_mode'])}; a support-frame mode: "
        f"{_mark(c['first_mode_support_frame'])}"
    )
    print("\nfree-free modes (interface tied rigidly to O_P)")
    for j, (f, p) in enumerate(zip(fm.frequencies_hz, fm.dominant_parts, strict=True)):
        tag = "rigid" if j < 6 else p
        print(f"  {j + 1:3d}{f:10.2f}  {tag}")
    rigid = TELESCOPE_LIMITS.rigid_mode_hz
    print(f"  six rigid-body modes below {rigid:g} Hz: {_mark(c['six_rigid_modes'])}")
    print("\nseconds: " + ", ".join(f"{k} {v:.1f}" for k, v in out["seconds"].items()))
