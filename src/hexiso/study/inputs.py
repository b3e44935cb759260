"""The inputs of a study: its settings and everything :func:`load_inputs` validates.

A study reads a design file once, before any work (:class:`hexiso.io.document.DesignDocument`):
its ``[hexapod]``, ``[struts]`` and ``[payload]`` are the baseline design and the payload
of the study, ``[study]`` the settings (:class:`StudySettings`), ``[telescope]`` the
telescope, ``[jitter]`` the line of sight, ``[psd]`` the base-acceleration spectrum, the
budget's sections its sources and bus, ``[uncertainty]`` the tolerances. :func:`load_inputs`
turns them into one typed :class:`StudyInputs`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hexiso.errors import ConfigError, InputError
from hexiso.infra.cache import ModelCache
from hexiso.io.telescope import MAX_MESH_SIZE_MM

if TYPE_CHECKING:
    from hexiso.attitude.trade import AttitudeInputs
    from hexiso.core.active import ActiveStrut
    from hexiso.core.payload import RigidPayload
    from hexiso.io.document import DesignDocument
    from hexiso.io.requirement import RequirementSection
    from hexiso.io.study import StudySection
    from hexiso.isolator.model import Design
    from hexiso.optics.budget import BudgetInputs
    from hexiso.optics.image_quality import OpticsSettings
    from hexiso.optics.jitter import JitterSettings
    from hexiso.response.random import BasePSD
    from hexiso.services.isolators import HardMount
    from hexiso.structure.reduced import ImportedSuperelement
    from hexiso.telescope.design import TelescopeDesign
    from hexiso.uncertainty.spec import UncertaintySpec

__all__ = [
    "QUICK_JITTER_POINTS",
    "QUICK_MESH_SIZE_MM",
    "StudyInputs",
    "StudySettings",
    "load_inputs",
]

#: Telescope mesh size of ``--quick``, mm.
QUICK_MESH_SIZE_MM = 150.0
#: Line-of-sight frequencies (before refinement) of ``--quick``.
QUICK_JITTER_POINTS = 400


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

    @classmethod
    def from_section(
        cls,
        section: StudySection | None = None,
        *,
        quick: bool = False,
        mesh_size_mm: float | None = None,
    ) -> StudySettings:
        """The settings of a ``[study]`` section with the command-line overrides.

        Parameters
        ----------
        section : StudySection, optional
            What the section gives (:func:`hexiso.io.study.read_study_section`); None:
            all defaults.
        quick : bool
            ``--quick``: start from the quick defaults (the section's values still
            apply; its ``quick = true`` does the same).
        mesh_size_mm : float, optional
            ``--mesh-size``, mm; overrides ``study.mesh_size_mm``.

        Raises
        ------
        InputError
            For a ``--mesh-size`` out of range.
        ConfigError
            For ``fmax_hz`` not above ``fmin_hz``.
        """
        if mesh_size_mm is not None and (
            isinstance(mesh_size_mm, bool)
            or not math.isfinite(mesh_size_mm)
            or not 0 < mesh_size_mm <= MAX_MESH_SIZE_MM
        ):
            raise InputError(
                "--mesh-size", mesh_size_mm, f"an element size > 0 and <= {MAX_MESH_SIZE_MM:g}, mm"
            )
        given: dict[str, Any] = {}
        if section is not None:
            given = {
                f.name: getattr(section, f.name)
                for f in fields(section)
                if getattr(section, f.name) is not None
            }
        base = cls.defaults(quick or bool(given.pop("quick", False)))
        if mesh_size_mm is not None:
            given["mesh_size_mm"] = float(mesh_size_mm)
        settings = replace(base, **given)
        if not settings.fmin_hz < settings.fmax_hz:
            raise ConfigError(
                "study.fmax_hz", settings.fmax_hz, f"> fmin_hz = {settings.fmin_hz:g}"
            )
        return settings

    @property
    def telescope_mesh_size_mm(self) -> float | None:
        """The mesh size actually used, mm (None: the telescope design's own)."""
        if self.mesh_size_mm is not None:
            return self.mesh_size_mm
        return QUICK_MESH_SIZE_MM if self.quick else None

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form (``mesh_size_mm`` left out when the telescope design's own
        is used: the telescope step's numbers give it)."""
        out: dict[str, Any] = {"quick": self.quick}
        if self.telescope_mesh_size_mm is not None:
            out["mesh_size_mm"] = self.telescope_mesh_size_mm
        return out | {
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


@dataclass(frozen=True, eq=False)
class StudyInputs:
    """The validated inputs of a study.

    Attributes
    ----------
    settings : StudySettings
    baseline : Design
        The comparison design (note Table 4, the cubic hexapod, by default) with the
        payload of the study.
    telescope_design : TelescopeDesign or None
        The ``[telescope]`` section: its ``variant`` (the ``note`` telescope,
        :data:`~hexiso.telescope.design.DEFAULT_VARIANT`, when absent) with the
        section's other keys; None when the telescope step is off or the telescope is a
        superelement file.
    path : Path or None
        The design file, or None for the built-in note settings.
    jitter_settings : JitterSettings or None
        The ``[jitter]`` section, validated (defaults when absent; fewer frequencies
        with quick); None when the line-of-sight step is off.
    psd : BasePSD or None
        The ``[psd]`` base-acceleration PSD (a source of the budget too), or None.
    telescope_file : Path or None
        ``[telescope] superelement``: the superelement file that is the telescope.
    imported_telescope : ImportedSuperelement or None
        That file's model, read and checked.
    budget : BudgetInputs or None
        The disturbance sources, the bus and the budget settings (the defaults where the
        file has none); None when the line-of-sight step is off.
    uncertainty : UncertaintySpec or None
        The ``[uncertainty]`` section (checked against the file's design), or None.
    attitude : AttitudeInputs or None
        The ``[attitude]`` section (the attitude loop and the trade's grids), or None.
    cache : ModelCache or None
        Where the built telescope, its modes and its superelement are kept
        (:mod:`hexiso.infra.cache`); None: built every time.
    telescope_overrides : tuple of str
        The ``[telescope]`` keys that change the variant (``variant`` excluded).
    design_from_file : bool
        Whether ``baseline`` is the design file's own ``[hexapod]`` and ``[struts]``
        (see :attr:`own_design`).
    payload_from_file : bool
        Whether the payload is the design file's ``[payload]`` (else the imported
        telescope's boundary mass, or the reference payload).
    requirement : RequirementSection or None
        The design to the requirement: ``[design]`` with ``objective = "budget"``, else
        the default problem (:data:`hexiso.io.requirement.DEFAULT_REQUIREMENT`; the quick
        study's sample and evaluations fewer); None when the file's ``[design]`` is an
        isotropy problem.
    hybrid : (ActiveStrut, bool) or None
        ``[control]``'s loop for the hybrid design beside the adopted passive one, and
        whether its gain is optimised (:meth:`hexiso.io.document.DesignDocument.hybrid_loop`);
        None without ``[control]``.
    optics : OpticsSettings or None
        ``[optics]``: the image quality's wavelength, detector and wavefront requirement
        (None: the defaults).
    hard_mount : HardMount or None
        Where the hard-mounted telescope is fixed to the bus
        (:func:`hexiso.services.isolators.hard_mount`: ``[bus] mounting_point``, else the
        file's own design's base plane, else note Table 4's); None: the first isolator's.
    """

    settings: StudySettings
    baseline: Design
    telescope_design: TelescopeDesign | None = None
    path: Path | None = None
    jitter_settings: JitterSettings | None = None
    psd: BasePSD | None = None
    telescope_file: Path | None = None
    imported_telescope: ImportedSuperelement | None = None
    budget: BudgetInputs | None = None
    uncertainty: UncertaintySpec | None = None
    attitude: AttitudeInputs | None = None
    cache: ModelCache | None = None
    telescope_overrides: tuple[str, ...] = ()
    design_from_file: bool = False
    payload_from_file: bool = False
    hard_mount: HardMount | None = None
    hybrid: tuple[ActiveStrut, bool] | None = None
    optics: OpticsSettings | None = None
    requirement: RequirementSection | None = None

    @property
    def own_design(self) -> bool:
        """Whether the study is about the user's own isolator: the file gives a
        ``[hexapod]`` that is not note Table 4 as the note gives it (its geometry and
        stiffness with undamped spring-damper struts: the note's own files keep the
        note's study). The user's design is then evaluated first, its struts as the file
        gives them, and the verdict is about it; the note-di optimum and note Table 4 are
        references beside it."""
        from hexiso.core.struts import SpringDamper
        from hexiso.isolator.note import is_table4

        b = self.baseline
        undamped = isinstance(b.struts, SpringDamper) and not np.any(b.struts.viscous_damping)
        return self.design_from_file and not (is_table4(b) and undamped)

    @property
    def cubic_design(self) -> Design:
        """Note Table 4's isolator with the payload of the study (the reference cubic
        design; the baseline itself unless the study is about the user's design)."""
        if not self.own_design:
            return self.baseline
        from hexiso.isolator.note import note_design

        return replace(note_design("cubic"), payload=self.payload)

    @property
    def model_cache(self) -> ModelCache:
        """The model cache (a disabled one when ``cache`` is None)."""
        return self.cache if self.cache is not None else ModelCache.disabled()

    @property
    def payload(self) -> RigidPayload:
        """The payload of the study."""
        return self.baseline.payload

    @property
    def telescope_variant(self) -> str | None:
        """The built-in telescope the study's one starts from (``"note"`` or
        ``"parametric"``), ``"imported"`` for a superelement file, or None when the
        telescope step is off."""
        if self.imported_telescope is not None:
            return "imported"
        if self.telescope_design is None:
            return None
        return str(self.telescope_design.variant)

    @property
    def is_note_setup(self) -> bool:
        """Whether the baseline is note Table 4 with the reference payload."""
        from hexiso.isolator.note import is_reference_payload, is_table4

        return is_table4(self.baseline) and is_reference_payload(self.payload)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready form: ``file`` left out for the built-in inputs,
        ``baseline_struts`` without a strut model, ``telescope_variant`` without a
        telescope step, ``telescope_file`` without a telescope file."""
        from hexiso.io.writers import design_to_dict

        b = self.baseline
        out: dict[str, Any] = {}
        if self.path is not None:
            out["file"] = str(self.path)
        out["baseline_design"] = design_to_dict(b.hexapod, b.payload, b.stiffness, b.damping)
        if b.struts is not None:
            out["baseline_struts"] = b.struts.as_dict()
        out["note_setup"] = self.is_note_setup
        out["own_design"] = self.own_design
        if self.telescope_variant is not None:
            out["telescope_variant"] = self.telescope_variant
        out["telescope_overrides"] = list(self.telescope_overrides)
        if self.telescope_file is not None:
            out["telescope_file"] = str(self.telescope_file)
        return out


#: The sections of a design file's isolator and payload: a study file without any of them
#: takes note Table 4's isolator.
DESIGN_SECTIONS = ("hexapod", "struts", "payload")


def load_inputs(
    path: str | os.PathLike[str] | None,
    *,
    quick: bool = False,
    mesh_size_mm: float | None = None,
    cache: ModelCache | None = None,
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
    from hexiso.io.document import DesignDocument
    from hexiso.services.isolators import hard_mount

    doc = DesignDocument.load(path)
    settings = StudySettings.from_section(
        doc.study_section(), quick=quick, mesh_size_mm=mesh_size_mm
    )
    file = doc.telescope_file() if settings.telescope else None
    imported = None
    if file is not None:
        from hexiso.io.superelement import read_superelement_file

        imported = read_superelement_file(file)
    baseline = _baseline(doc, imported)
    size_key = "--mesh-size" if mesh_size_mm is not None else "study.mesh_size_mm"
    telescope_design = None if imported is not None else _telescope(doc, settings, size_key)
    jitter = _jitter_settings(doc, settings)
    if jitter is not None and telescope_design is not None and doc.isolator() is not None:
        _check_fit(baseline, telescope_design)
    psd = doc.psd(covering=jitter) if doc.path is not None else None
    return StudyInputs(
        settings,
        baseline,
        telescope_design,
        doc.path,
        jitter,
        psd,
        telescope_file=file,
        imported_telescope=imported,
        budget=None if jitter is None else doc.budget_inputs(jitter, psd),
        uncertainty=doc.uncertainty(baseline),
        attitude=doc.attitude(),
        cache=cache,
        telescope_overrides=tuple(k for k in doc.keys("telescope") if k != "variant")
        if telescope_design is not None
        else (),
        design_from_file=doc.isolator() is not None,
        payload_from_file=doc.has("payload"),
        hard_mount=hard_mount(doc),
        hybrid=doc.hybrid_loop(),
        optics=doc.optics(),
        requirement=_requirement(doc, settings),
    )


#: The quick study's design to the requirement: its sample and local evaluations.
QUICK_REQUIREMENT = {"samples": 8, "max_evaluations": 24}


def _requirement(doc: DesignDocument, settings: StudySettings) -> RequirementSection | None:
    """The design to the requirement of the study (see :attr:`StudyInputs.requirement`)."""
    r = doc.reader("design")
    budget = r is None or (isinstance(r.table, Mapping) and r.table.get("objective") == "budget")
    if not budget:
        return None  # an isotropy problem (the optimisation step's)
    spec = doc.requirement()
    if settings.quick:
        given = set(doc.keys("design"))
        samples = spec.samples if "samples" in given else QUICK_REQUIREMENT["samples"]
        evals = (
            spec.max_evaluations
            if "max_evaluations" in given
            else QUICK_REQUIREMENT["max_evaluations"]
        )
        spec = replace(spec, samples=samples, max_evaluations=evals)
    return spec


def _baseline(doc: DesignDocument, imported: ImportedSuperelement | None) -> Design:
    """The study's baseline: the file's design (``[hexapod]`` and ``[struts]`` as the file
    gives them, with its ``[payload]``), else note Table 4's isolator; without a
    ``[payload]`` either carries the imported telescope's boundary mass (or the
    reference payload)."""
    from hexiso.isolator.model import Design
    from hexiso.isolator.note import note_design

    if doc.has("payload"):
        return doc.design()
    table4 = note_design("cubic")
    payload = table4.payload if imported is None else imported.superelement.to_payload()
    own = doc.isolator()
    if own is not None:
        return Design(own[0], payload, own[1])
    return replace(table4, payload=payload)


def _check_fit(design: Design, telescope: TelescopeDesign) -> None:
    """Refuse, before any work, a file's isolator whose payload joints miss the built-in
    telescope's interface ring (:func:`hexiso.optics.jitter.check_interface_fit`)."""
    from hexiso.optics.jitter import check_interface_fit

    try:
        check_interface_fit({"design": design.isolator()}, telescope)
    except InputError as exc:
        raise ConfigError("hexapod.payload_radius", exc.value, exc.accepted) from None


def _telescope(
    doc: DesignDocument, settings: StudySettings, size_key: str
) -> TelescopeDesign | None:
    """The ``[telescope]`` section (the default variant, ``note``, when absent); None when
    the telescope step is off. Its memory estimate is checked here, before any mesh (an
    error names ``size_key`` when the study sets the mesh size, ``telescope.mesh_size_mm``
    otherwise)."""
    if not settings.telescope:
        return None
    from hexiso.telescope.resources import check_memory

    design = doc.telescope_design()
    size_mm = settings.telescope_mesh_size_mm
    check_memory(
        design,
        None if size_mm is None else size_mm * 1e-3,
        name=size_key if size_mm is not None else "telescope.mesh_size_mm",
    )
    return design


def _jitter_settings(doc: DesignDocument, settings: StudySettings) -> JitterSettings | None:
    """The ``[jitter]`` section, validated (fewer frequencies with quick); None when off."""
    if not settings.jitter:
        return None
    js = doc.jitter_settings()
    if settings.quick and "points" not in doc.keys("jitter"):
        js = replace(js, points=QUICK_JITTER_POINTS)
    return js
