"""A design file as one document of typed sections: the commands' and the study's way in.

:class:`DesignDocument` reads a TOML design file once (every top-level key checked to be
a known section) and gives each section as the typed value its reader makes, checked
when asked for: the design (``[hexapod]``, ``[struts]``, ``[payload]``), the telescope
(``[telescope]``), the line-of-sight settings (``[jitter]``), the base PSD (``[psd]``),
the budget's sources, bus and settings (``[disturbance]``, ``[bus]``, ``[budget]``), the
tolerances (``[uncertainty]``), the design problem (``[design]``), the frequency response
settings (``[response]``) and the study's settings (``[study]``). Nothing outside
:mod:`hexiso.io` sees a raw TOML table: the document keeps its tables to itself.

Every error is a :class:`~hexiso.errors.ConfigError` naming the key as
``section.key``, the value and what is accepted.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hexiso.errors import ConfigError
from hexiso.io.reader import SectionReader, load_toml, superelement_path

if TYPE_CHECKING:
    from hexiso.core.active import ActiveStrut
    from hexiso.core.geometry import Hexapod
    from hexiso.core.struts import StrutModel
    from hexiso.design.problem import DesignProblem
    from hexiso.io.attitude import AttitudeInputs
    from hexiso.io.config import DesignFile
    from hexiso.io.requirement import RequirementSection
    from hexiso.io.study import StudySection
    from hexiso.isolator.model import Design
    from hexiso.optics.budget import BudgetInputs
    from hexiso.optics.image_quality import OpticsSettings
    from hexiso.optics.jitter import JitterSettings
    from hexiso.response.model import ResponseSettings
    from hexiso.response.random import BasePSD
    from hexiso.telescope.design import TelescopeDesign
    from hexiso.uncertainty.spec import UncertaintySpec

__all__ = ["DesignDocument"]


@dataclass(frozen=True, eq=False)
class DesignDocument:
    """A parsed design file; each section read, typed and checked on demand.

    Attributes
    ----------
    path : Path or None
        The file (None: an empty document, every section absent).

    Examples
    --------
    >>> _ = Path("d.toml").write_text("[jitter]\\nrequirement_arcsec = 0.005\\n")
    >>> doc = DesignDocument.load("d.toml")
    >>> doc.has("jitter"), doc.has("psd")
    (True, False)
    >>> doc.jitter_settings().requirement_arcsec
    0.005
    """

    path: Path | None = None
    _sections: Mapping[str, Any] = field(default_factory=dict, repr=False)

    @classmethod
    def load(cls, path: str | os.PathLike[str] | None) -> DesignDocument:
        """Read a design file (None: the empty document).

        Raises
        ------
        ConfigError
            For a missing, unreadable or malformed file, or an unknown section.
        """
        if path is None:
            return cls()
        from hexiso.io.config import check_sections

        return cls(Path(path), check_sections(load_toml(path)))

    @property
    def folder(self) -> Path:
        """The folder relative file names in the document are resolved against (the
        file's, else the working folder)."""
        return Path.cwd() if self.path is None else self.path.parent

    @property
    def name(self) -> str:
        """The file's name (``"design"`` for the empty document)."""
        return "design" if self.path is None else self.path.name

    def has(self, section: str) -> bool:
        """Whether the document has the top-level section ``section``."""
        return section in self._sections

    def keys(self, section: str) -> tuple[str, ...]:
        """The keys the document gives in ``section`` (none when it is absent)."""
        table = self._sections.get(section)
        return tuple(table) if isinstance(table, Mapping) else ()

    def reader(self, section: str) -> SectionReader | None:
        """The checked reader of a section (None when absent), for the section readers
        of :mod:`hexiso.io`."""
        return SectionReader(section, self._sections[section]) if self.has(section) else None

    def digest(self) -> str:
        """The SHA-256 of the document's content (its identity, e.g. for a run folder)."""
        from hexiso.infra.digest import content_digest

        return content_digest(dict(self._sections))

    # ---------------------------------------------------------------- the sections
    def design(self) -> DesignFile:
        """``[hexapod]``, ``[struts]`` and ``[payload]`` (all three required)."""
        from hexiso.io.config import parse_design

        return parse_design(self._sections, self.path)

    def has_design(self) -> bool:
        """Whether the document gives a design (any of its three sections)."""
        return any(self.has(s) for s in ("hexapod", "struts", "payload"))

    def isolator(self) -> tuple[Hexapod, StrutModel] | None:
        """``[hexapod]`` with its ``[struts]``: the file's own isolator, the struts as the
        file gives them (None without ``[hexapod]``; ``[payload]`` is not needed: the
        isolator carries the telescope of the analysis).

        Raises
        ------
        ConfigError
            For ``[hexapod]`` without ``[struts]`` (or ``[struts]`` without
            ``[hexapod]``), or an invalid key of either.
        """
        from hexiso.io.config import HEXAPOD_KEYS, parse_hexapod, parse_struts

        if not self.has("hexapod"):
            if self.has("struts"):
                raise ConfigError(
                    "hexapod", "missing", "a [hexapod] section with [struts] (the isolator)"
                )
            return None
        if not self.has("struts"):
            raise ConfigError(
                "struts", "missing", "a [struts] section with [hexapod] (the isolator's struts)"
            )
        hexapod = parse_hexapod(SectionReader("hexapod", self._sections["hexapod"], HEXAPOD_KEYS))
        struts = parse_struts(SectionReader("struts", self._sections["struts"]))
        if self.has("control"):
            from hexiso.io.config import controlled_struts

            payload = self.design().payload if self.has("payload") else None
            struts = controlled_struts(self.reader("control"), struts, hexapod, payload)  # type: ignore[arg-type]
        return hexapod, struts

    def requirement(self) -> RequirementSection:
        """``[design]`` with ``objective = "budget"``: a design to the requirement
        (:func:`hexiso.io.requirement.read_requirement`; without ``[design]``, the default
        problem :data:`hexiso.io.requirement.DEFAULT_REQUIREMENT`)."""
        from hexiso.io.requirement import default_requirement, read_requirement

        r = self.reader("design")
        return default_requirement() if r is None else read_requirement(r)

    def hybrid_loop(self) -> tuple[ActiveStrut, bool] | None:
        """``[control]``'s loop for the hybrid design beside the passive one (None
        without ``[control]``): the loop on the file's ``[struts]`` when it has them,
        else alone (``parallel_fraction``), and whether its gain is to be optimised
        (:func:`hexiso.io.control.read_hybrid`)."""
        if not self.has("control"):
            return None
        from hexiso.io.config import parse_struts
        from hexiso.io.control import read_hybrid

        struts = (
            parse_struts(SectionReader("struts", self._sections["struts"]))
            if self.has("struts")
            else None
        )
        return read_hybrid(self.reader("control"), struts)  # type: ignore[arg-type]

    def mounting_point(self) -> float | None:
        """``[bus] mounting_point``: the height of the telescope's interface above O_B
        when it is fixed to the bus without isolator, m (None when absent)."""
        from hexiso.io.budget import read_mounting_point

        return read_mounting_point(self._sections.get("bus"))

    def telescope_design(self, variant: str | None = None) -> TelescopeDesign:
        """``[telescope]``: its variant (the default one when absent, or ``variant``,
        the command line's) with the section's other keys."""
        from hexiso.io.telescope import design_from_mapping

        section = self._sections.get("telescope", {})
        if not isinstance(section, Mapping):
            raise ConfigError("telescope", section, "a table")
        table = dict(section)
        if variant is not None:
            table["variant"] = variant
        return design_from_mapping(table)

    def telescope_file(self) -> Path | None:
        """``[telescope] superelement = "FILE.h5"``: the superelement file that is the
        telescope (checked to exist), or None; no other key may go with it."""
        return self._superelement_file("telescope", exclusive=True)

    def payload_file(self) -> Path | None:
        """``[payload] superelement = "FILE.h5"``: the superelement file whose boundary
        mass is the payload (checked to exist), or None."""
        return self._superelement_file("payload", exclusive=False)

    def _superelement_file(self, section: str, *, exclusive: bool) -> Path | None:
        table = self._sections.get(section)
        if not isinstance(table, Mapping) or "superelement" not in table:
            return None
        others = [k for k in table if k != "superelement"]
        if exclusive and others:
            raise ConfigError(
                f"{section}.{others[0]}",
                table[others[0]],
                f"no other [{section}] key with {section}.superelement (the file is the {section})",
            )
        return superelement_path(f"{section}.superelement", table["superelement"], self.folder)

    def jitter_settings(self) -> JitterSettings:
        """``[jitter]`` (the defaults when absent)."""
        from hexiso.io.jitter import read_jitter_settings

        return read_jitter_settings(self.reader("jitter"))

    def psd(self, covering: JitterSettings | None = None) -> BasePSD | None:
        """``[psd]``, the base-acceleration PSD (None when absent); with ``covering``, it
        must cover that analysis band."""
        from hexiso.io.response import read_psd

        r = self.reader("psd")
        if r is None:
            return None
        psd = read_psd(r, self.folder)
        if covering is not None:
            psd.require_covers(covering.fmin_hz, covering.fmax_hz)
        return psd

    def budget_inputs(
        self, jitter_settings: JitterSettings, psd: BasePSD | None = None
    ) -> BudgetInputs:
        """``[disturbance]``, ``[psd]``, ``[bus]`` and ``[budget]`` (the defaults where
        absent; ``psd``: the ``[psd]`` already read)."""
        from hexiso.io.budget import read_budget_inputs

        return read_budget_inputs(self._sections, self.folder, jitter_settings, psd)

    def optics(self) -> OpticsSettings:
        """``[optics]``: the image quality's wavelength, detector and wavefront
        requirement (the defaults when absent; :func:`hexiso.io.optics.read_optics`)."""
        from hexiso.io.optics import read_optics

        return read_optics(self.reader("optics"))

    def attitude(self) -> AttitudeInputs | None:
        """``[attitude]``: the attitude loop and the trade's grids (None when absent)."""
        from hexiso.io.attitude import read_attitude

        r = self.reader("attitude")
        return None if r is None else read_attitude(r)

    def uncertainty(self, design: Design | None = None) -> UncertaintySpec | None:
        """``[uncertainty]`` checked against ``design`` (None when absent)."""
        from hexiso.io.uncertainty import read_uncertainty

        r = self.reader("uncertainty")
        return None if r is None else read_uncertainty(r, design)

    def problem(self, problem: str | None = None, *, decouple: bool = False) -> DesignProblem:
        """The design problem: a preset for the file's design, or ``[design]`` (see
        :func:`hexiso.io.design.problem_from_file`)."""
        from hexiso.io.design import problem_from_file

        return problem_from_file(self.design(), self.reader("design"), problem, decouple=decouple)

    def response_settings(self) -> ResponseSettings:
        """``[response]`` (the defaults when absent)."""
        from hexiso.io.response import read_response_settings

        return read_response_settings(self.reader("response"))

    def study_section(self) -> StudySection:
        """``[study]``: the settings it gives (None for each one absent)."""
        from hexiso.io.study import read_study_section

        return read_study_section(self.reader("study"))
