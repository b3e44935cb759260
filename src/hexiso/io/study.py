"""The inputs of a study: the ``[study]`` settings and everything ``load_inputs`` validates.

A study reads a design file once, before any work: its ``[hexapod]``, ``[struts]`` and
``[payload]`` are the baseline design and the payload of the study, ``[study]`` the
settings (:class:`StudySettings`), ``[telescope]`` the telescope, ``[jitter]`` the
line of sight and ``[psd]`` the base-acceleration spectrum. :func:`load_inputs` turns
them into one typed :class:`StudyInputs`; nothing after it reads a raw TOML dict.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from hexiso.errors import ConfigError, InputError
from hexiso.io.reader import (
    FREQUENCY_RANGE_HZ,
    MAX_POINTS,
    SectionReader,
    load_toml,
    superelement_path,
)
from hexiso.io.telescope import MAX_MESH_SIZE_MM
from hexiso.reference import NOTE_TABLE4, REFERENCE_PAYLOAD

__all__ = [
    "MAX_MAP_RESOLUTION",
    "QUICK_JITTER_POINTS",
    "QUICK_MESH_SIZE_MM",
    "StudyInputs",
    "StudySettings",
    "builtin_baseline",
    "is_reference_payload",
    "is_table4",
    "load_inputs",
    "parse_settings",
]

#: Telescope mesh size of ``--quick``, mm.
QUICK_MESH_SIZE_MM = 150.0
#: Line-of-sight frequencies (before refinement) of ``--quick``.
QUICK_JITTER_POINTS = 400
#: Largest design-map grid per axis: 1001^2 = 1e6 evaluations of kappa (one 6x6
#: eigenproblem each, 288 B per matrix), minutes of work and a few hundred MB.
MAX_MAP_RESOLUTION = 1001
_WHY_MAP = "at most 1001 per axis: 1e6 evaluations of kappa"
_WHY_POINTS = "at most 100,000: the response holds points x 6 x 6 complex values"


@dataclass(frozen=True)
class StudySettings:
    """Settings of a study (the ``[study]`` section of a design file).

    Attributes
    ----------
    quick : bool
        Coarse telescope mesh, fewer frequencies and map points (for CI).
    mesh_size_mm : float or None
        Telescope element size, mm; None: the telescope's default (150 mm with quick).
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
    vector_figures : bool
        Write each report figure as SVG beside its PNG (True; False with quick: a smoke
        run's figures are PNG only).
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
    vector_figures: bool = True

    @classmethod
    def defaults(cls, quick: bool = False) -> StudySettings:
        """The built-in settings (``quick``: the coarse CI settings)."""
        if quick:
            return cls(
                quick=True,
                frequency_points=300,
                map_resolution=41,
                telescope_modes=6,
                vector_figures=False,
            )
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
            "vector_figures": self.vector_figures,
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
    "vector_figures",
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
        isinstance(mesh_size_mm, bool)
        or not math.isfinite(mesh_size_mm)
        or not 0 < mesh_size_mm <= MAX_MESH_SIZE_MM
    ):
        raise InputError(
            "--mesh-size", mesh_size_mm, f"an element size > 0 and <= {MAX_MESH_SIZE_MM:g}, mm"
        )
    if section is not None and section.has("quick"):
        quick = quick or section.boolean("quick")
    base = StudySettings.defaults(quick)
    if section is None:
        return replace(base, mesh_size_mm=mesh_size_mm or base.mesh_size_mm)
    r = SectionReader(section.name, section.table, _SETTING_KEYS)
    values: dict[str, Any] = {}
    if r.has("mesh_size_mm"):
        values["mesh_size_mm"] = r.number(
            "mesh_size_mm", minimum=0.0, maximum=MAX_MESH_SIZE_MM, strict=True, unit="mm"
        )
    if r.has("frequency_points"):
        values["frequency_points"] = r.integer(
            "frequency_points", minimum=10, maximum=MAX_POINTS, why=_WHY_POINTS
        )
    lo, hi = FREQUENCY_RANGE_HZ
    for key in ("fmin_hz", "fmax_hz"):
        if r.has(key):
            values[key] = r.number(key, minimum=lo, maximum=hi, strict=True, unit="Hz")
    if r.has("map_resolution"):
        values["map_resolution"] = r.integer(
            "map_resolution", minimum=3, maximum=MAX_MAP_RESOLUTION, why=_WHY_MAP
        )
    if r.has("strut_damping_ratio"):
        values["strut_damping_ratio"] = r.number(
            "strut_damping_ratio", minimum=0.0, maximum=2.0, strict=True
        )
    if r.has("attenuation_hz"):
        values["attenuation_hz"] = _attenuation_hz(r)
    for key in ("telescope", "jitter", "vector_figures"):
        if r.has(key):
            values[key] = r.boolean(key)
    if r.has("telescope_modes"):
        values["telescope_modes"] = _telescope_modes(r)
    r.finish()
    if mesh_size_mm is not None:
        values["mesh_size_mm"] = float(mesh_size_mm)
    settings = replace(base, **values)
    if not settings.fmin_hz < settings.fmax_hz:
        raise ConfigError("study.fmax_hz", settings.fmax_hz, f"> fmin_hz = {settings.fmin_hz:g}")
    return settings


def _attenuation_hz(r: Any) -> tuple[float, ...]:
    """``study.attenuation_hz``: a non-empty list of frequencies > 0, Hz."""
    raw = r.raw("attenuation_hz")
    ok = (
        isinstance(raw, list)
        and raw
        and all(isinstance(v, int | float) and not isinstance(v, bool) and v > 0 for v in raw)
    )
    if not ok:
        raise ConfigError(r.field("attenuation_hz"), raw, "a list of frequencies > 0, Hz")
    return tuple(float(v) for v in raw)


def _telescope_modes(r: Any) -> int:
    """``study.telescope_modes``: an integer from 1 to 100."""
    n = r.integer("telescope_modes", minimum=1)
    if n > 100:
        raise ConfigError(r.field("telescope_modes"), n, "an integer <= 100")
    return int(n)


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
        The ``[telescope]`` section: its ``variant`` (the ``note`` telescope,
        :data:`~hexiso.telescope.design.DEFAULT_VARIANT`, when absent) with the
        section's other keys; None when the telescope step is off.
    path : Path or None
        The design file, or None for the built-in note settings.
    jitter_settings : JitterSettings or None
        The ``[jitter]`` section, validated (defaults when absent; fewer frequencies
        with quick); None when the line-of-sight step is off.
    psd : BasePSD or None
        The ``[psd]`` base-acceleration PSD (a source of the budget too), or None.
    telescope_file : Path or None
        ``[telescope] superelement``: the superelement file that is the telescope (then
        ``telescope_design`` is None).
    imported_telescope : ImportedSuperelement or None
        That file's model, read and checked.
    budget : BudgetInputs or None
        The disturbance sources, the bus and the budget settings (the defaults where the
        file has none); None when the line-of-sight step is off.
    uncertainty : UncertaintySpec or None
        The ``[uncertainty]`` section (checked against the file's design), or None.
    cache : ModelCache or None
        Where the built telescope, its modes and its superelement are kept
        (:mod:`hexiso.infra.cache`); None: built every time.
    """

    settings: StudySettings
    baseline: Any
    telescope_design: Any = None
    path: Path | None = None
    jitter_settings: Any = None
    psd: Any = None
    telescope_file: Path | None = None
    imported_telescope: Any = None
    budget: Any = None
    uncertainty: Any = None
    cache: Any = None

    @property
    def model_cache(self) -> Any:
        """The model cache (:class:`~hexiso.infra.cache.ModelCache`; a disabled one when
        ``cache`` is None)."""
        from hexiso.infra.cache import ModelCache

        return self.cache if self.cache is not None else ModelCache.disabled()

    @property
    def payload(self) -> Any:
        """The payload of the study (RigidPayload)."""
        return self.baseline.payload

    @property
    def telescope_variant(self) -> str | None:
        """The built-in telescope the study's one starts from (``"note"`` or
        ``"parametric"``), or None when the telescope step is off."""
        if self.imported_telescope is not None:
            return "imported"
        if self.telescope_design is None:
            return None
        return str(self.telescope_design.variant)

    @property
    def telescope_overrides(self) -> tuple[str, ...]:
        """The ``[telescope]`` keys that change the variant (``variant`` excluded)."""
        if self.telescope_design is None or self.baseline is None:
            return ()
        sections = getattr(self.baseline, "sections", {}) or {}
        return tuple(k for k in sections.get("telescope", {}) if k != "variant")

    @property
    def is_note_setup(self) -> bool:
        """Whether the baseline is note Table 4 with the reference payload."""
        return is_table4(self.baseline) and is_reference_payload(self.payload)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        from hexiso.io.config import design_to_dict

        b = self.baseline
        return {
            "file": None if self.path is None else str(self.path),
            "baseline_design": design_to_dict(b.hexapod, b.payload, b.stiffness, b.damping),
            "baseline_struts": b.struts.as_dict() if b.struts is not None else None,
            "note_setup": self.is_note_setup,
            "telescope_variant": self.telescope_variant,
            "telescope_overrides": list(self.telescope_overrides),
            "telescope_file": None if self.telescope_file is None else str(self.telescope_file),
        }


def is_table4(design: Any) -> bool:
    """Whether a design is note Table 4 (the cubic hexapod, k = 710 N/m)."""
    p = design.hexapod.parameters
    if p is None:
        return False
    d = p.as_dict()
    k = np.asarray(design.stiffness, float)
    same = all(math.isclose(d[key], NOTE_TABLE4[key], abs_tol=1e-9) for key in d)
    return bool(same and np.allclose(k, NOTE_TABLE4["stiffness"], rtol=1e-9))


def is_reference_payload(payload: Any) -> bool:
    """Whether a payload is the reference payload of the study (from note Table 5)."""
    ref = REFERENCE_PAYLOAD
    return bool(
        math.isclose(payload.mass, ref["mass"], rel_tol=1e-9)
        and np.allclose(payload.center_of_mass, ref["center_of_mass"], atol=1e-9)
        and np.allclose(payload.inertia, np.diag(ref["inertia"]), atol=1e-9)
    )


def builtin_baseline() -> Any:
    """Note Table 4 (cubic hexapod, k = 710 N/m, undamped) with the reference payload."""
    from hexiso.isolator.note import note_design

    return note_design("cubic")


#: The sections of a design file's isolator and payload: a study file without any of them
#: takes note Table 4's isolator (:func:`_default_baseline`).
DESIGN_SECTIONS = ("hexapod", "struts", "payload")


def _default_baseline(sections: dict[str, Any], path: Path, imported: Any) -> Any:
    """A study file without ``[hexapod]``, ``[struts]`` and ``[payload]``: note Table 4's
    isolator (the baseline), carrying the imported telescope's boundary mass when
    ``[telescope] superelement`` is given, else the reference payload."""
    from hexiso.io.config import DesignFile

    table4 = builtin_baseline()
    payload = table4.payload if imported is None else imported[1].superelement.to_payload()
    return DesignFile(table4.hexapod, payload, table4.struts, sections, path)


def load_inputs(
    path: str | os.PathLike[str] | None,
    *,
    quick: bool = False,
    mesh_size_mm: float | None = None,
    cache: Any = None,
) -> StudyInputs:
    """Read and validate everything a study needs, before any work.

    Parameters
    ----------
    path : path-like or None
        A design file: its ``[hexapod]``, ``[struts]``, ``[payload]`` are the baseline
        design and the payload of the study (the optimisations use that payload);
        ``[study]`` the settings; ``[telescope]`` the telescope. None: the note's
        settings (note Table 4 with the reference payload, the `note` telescope).
    quick, mesh_size_mm : bool, float or None
        ``--quick``, ``--mesh-size`` (mm).
    cache : ModelCache, optional
        The model cache of the study's telescope (None: none; docs/performance.md).

    Returns
    -------
    StudyInputs

    Raises
    ------
    ConfigError, InputError
        With the same messages as the other commands.
    """
    from hexiso.io.config import check_sections, parse_design

    p = None if path is None else Path(path)
    sections: dict[str, Any] = {} if p is None else check_sections(load_toml(p))
    study = SectionReader("study", sections["study"]) if "study" in sections else None
    settings = parse_settings(study, quick=quick, mesh_size_mm=mesh_size_mm)
    section = sections.get("telescope")
    imported = _imported_telescope(settings, section, Path.cwd() if p is None else p.parent)
    if p is None:
        baseline = builtin_baseline()
    elif any(k in sections for k in DESIGN_SECTIONS):
        baseline = parse_design(sections, p)
    else:
        baseline = _default_baseline(sections, p, imported)
    size_key = "--mesh-size" if mesh_size_mm is not None else "study.mesh_size_mm"
    telescope_design = (
        None if imported is not None else _telescope_design(settings, section, size_key)
    )
    jitter_settings = _jitter_settings(settings, sections.get("jitter"))
    psd = None
    if p is not None and "psd" in sections:
        psd = _psd(sections["psd"], p.parent, jitter_settings)
    budget = None
    if jitter_settings is not None:
        from hexiso.io.budget import read_budget_inputs

        folder = Path.cwd() if p is None else p.parent
        budget = read_budget_inputs(sections, folder, jitter_settings, psd)
    uncertainty = None
    if "uncertainty" in sections:
        from hexiso.io.uncertainty import read_uncertainty

        uncertainty = read_uncertainty(
            SectionReader("uncertainty", sections["uncertainty"]), baseline
        )
    file, model = imported or (None, None)
    return StudyInputs(
        settings,
        baseline,
        telescope_design,
        p,
        jitter_settings,
        psd,
        telescope_file=file,
        imported_telescope=model,
        budget=budget,
        uncertainty=uncertainty,
        cache=cache,
    )


def _imported_telescope(settings: StudySettings, section: Any, folder: Path) -> Any:
    """``[telescope] superelement = "FILE.h5"``: (path, ImportedSuperelement), read and
    checked now (docs/superelement.md); None without the key or with the telescope off."""
    if not settings.telescope or not isinstance(section, dict) or "superelement" not in section:
        return None
    from hexiso.io.superelement import read_superelement_file

    raw = section["superelement"]
    others = [k for k in section if k != "superelement"]
    if others:
        raise ConfigError(
            "telescope." + others[0],
            section[others[0]],
            "no other [telescope] key with telescope.superelement (the file is the telescope)",
        )
    path = superelement_path("telescope.superelement", raw, folder)
    return path, read_superelement_file(path)


def _telescope_design(settings: StudySettings, section: Any, size_key: str) -> Any:
    """The ``[telescope]`` section (the default variant, ``note``, when absent); None when
    the telescope step is off.

    Its memory estimate is checked here, before any mesh (an error names ``size_key``
    when the study sets the mesh size, ``telescope.mesh_size_mm`` otherwise).
    """
    if not settings.telescope:
        return None
    from hexiso.io.telescope import design_from_mapping
    from hexiso.telescope.resources import check_memory

    design = design_from_mapping({} if section is None else dict(section))
    size_mm = settings.telescope_mesh_size_mm
    check_memory(
        design,
        None if size_mm is None else size_mm * 1e-3,
        name=size_key if size_mm is not None else "telescope.mesh_size_mm",
    )
    return design


def _jitter_settings(settings: StudySettings, section: Any) -> Any:
    """The ``[jitter]`` section, validated (fewer frequencies with quick); None when off."""
    if not settings.jitter:
        return None
    from hexiso.io.jitter import read_jitter_settings

    js = read_jitter_settings(None if section is None else SectionReader("jitter", section))
    if settings.quick and (section is None or "points" not in section):
        js = replace(js, points=QUICK_JITTER_POINTS)
    return js


def _psd(section: Any, folder: Path, jitter_settings: Any) -> Any:
    """The ``[psd]`` section; it must cover the line-of-sight band (when there is one)."""
    from hexiso.io.response import read_psd

    psd = read_psd(SectionReader("psd", section), folder)
    js = jitter_settings
    if js is not None:
        psd.require_covers(js.fmin_hz, js.fmax_hz)
    return psd
