"""The telescope of an analysis, and its jitter analysis on isolators.

A :class:`Telescope` is what a line-of-sight analysis couples to the isolators: the
telescope's Craig-Bampton superelement with its rigid-body mass properties, and where it
comes from, the built-in Cassegrain (its design, meshed, assembled and reduced through
the model cache: :meth:`Telescope.built_in`) or a superelement file
(:meth:`Telescope.from_file`). :func:`jitter_analysis` couples it to isolators: the
surface fits of the built-in telescope's optics, or the optic rows and sensitivity the
file carries. ``hexiso jitter``, ``hexiso budget``, ``hexiso montecarlo`` and the study
take this one path.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from hexiso.core.payload import RigidPayload
    from hexiso.infra.cache import ModelCache
    from hexiso.isolator.model import Isolator
    from hexiso.optics.jitter import JitterAnalysis, JitterSettings
    from hexiso.structure.reduced import ImportedSuperelement
    from hexiso.structure.superelement import Superelement
    from hexiso.telescope.design import TelescopeDesign

__all__ = ["Telescope", "jitter_analysis"]

Progress = Callable[[str], None]


@dataclass(frozen=True, eq=False)
class Telescope:
    """A telescope ready to be coupled to isolators.

    Attributes
    ----------
    superelement : Superelement
        Its Craig-Bampton reduction at the interface (O_P).
    payload : RigidPayload
        Its rigid-body mass properties (kg, m in {P}, kg m^2 about the CoM): what the
        isolator carries.
    design : TelescopeDesign or None
        The built-in telescope's design (None for a superelement file).
    imported : ImportedSuperelement or None
        The superelement file's model (None for the built-in telescope).
    path : Path or None
        That file.
    """

    superelement: Superelement
    payload: RigidPayload
    design: TelescopeDesign | None = None
    imported: ImportedSuperelement | None = None
    path: Path | None = None

    def __post_init__(self) -> None:
        if (self.design is None) == (self.imported is None):
            from hexiso.errors import InputError

            raise InputError(
                "telescope", self.source, "a built-in design or a superelement file, one of them"
            )

    @classmethod
    def built_in(
        cls,
        design: TelescopeDesign,
        mesh_size_m: float | None,
        cache: ModelCache,
        *,
        progress: Progress | None = None,
    ) -> Telescope:
        """The built-in telescope of ``design`` at element size ``mesh_size_m`` (m; None:
        the design's), meshed, assembled and reduced through ``cache``."""
        from hexiso.telescope.cached import telescope_model, telescope_superelement

        built = telescope_model(design, mesh_size_m, cache, progress=progress)
        payload = built.model.mass_properties().as_payload()
        if progress is not None:
            progress("Craig-Bampton reduction")
        se = telescope_superelement(built, cache, progress=progress)
        return cls(se, payload, design=design)

    @classmethod
    def from_file(cls, imported: ImportedSuperelement, path: Path | None = None) -> Telescope:
        """The telescope of a superelement file, read and checked
        (:func:`hexiso.io.superelement.read_superelement_file`)."""
        se = imported.superelement
        return cls(se, se.to_payload(), imported=imported, path=path)

    @property
    def source(self) -> str:
        """``"built-in"``, or the superelement file."""
        if self.imported is None:
            return "built-in"
        return "superelement file" if self.path is None else str(self.path)

    def damping_dict(self, settings: JitterSettings) -> dict[str, Any]:
        """The telescope and the modal damping its analysis uses, JSON-ready: ``source``
        (``"built-in"``, with its ``variant``, or the file), ``fixed_interface_modes``, and
        ``modal_damping`` (one
        ratio, or ``[lowest, highest]`` of the file's per-mode ratios; left out for a file
        that gives a damping matrix) with ``modal_damping_from``."""
        out: dict[str, Any] = {
            "source": self.source,
            "fixed_interface_modes": int(self.superelement.n_modes),
        }
        if self.design is not None:
            out["variant"] = self.design.variant
        if self.imported is None:
            out["modal_damping"] = float(settings.modal_damping)
            out["modal_damping_from"] = "[jitter] modal_damping"
            return out
        model = self.imported.model
        if model.damping is not None:
            out["modal_damping_from"] = "the file's damping matrix"
            return out
        zeta = np.asarray(model.modal_damping, float)
        if zeta.size:
            lo, hi = float(zeta.min()), float(zeta.max())
            out["modal_damping"] = lo if lo == hi else [lo, hi]
        out["modal_damping_from"] = "the superelement file"
        return out

    def damping_text(self, settings: JitterSettings) -> str:
        """:meth:`damping_dict` in words, e.g. ``"built-in Cassegrain, 40 fixed-interface
        modes, modal damping 0.005 ([jitter] modal_damping)"``."""
        d = self.damping_dict(settings)
        what = f"imported from {d['source']}"
        if "variant" in d:
            what = f"built-in Cassegrain (variant {d['variant']!r})"
        zeta = d.get("modal_damping")
        if zeta is None:
            damping = "damping: the file's damping matrix"
        elif isinstance(zeta, list):
            damping = f"modal damping {zeta[0]:g} to {zeta[1]:g} ({d['modal_damping_from']})"
        else:
            damping = f"modal damping {zeta:g} ({d['modal_damping_from']})"
        return f"{what}, {d['fixed_interface_modes']} fixed-interface modes, {damping}"

    def check_fit(self, isolators: Mapping[str, Isolator]) -> None:
        """Refuse an isolator whose payload joints miss the built-in telescope's interface
        ring (:func:`hexiso.optics.jitter.check_interface_fit`); a superelement file
        carries no ring geometry to check the joints on."""
        if self.design is not None:
            from hexiso.optics.jitter import check_interface_fit

            check_interface_fit(isolators, self.design)


def jitter_analysis(
    telescope: Telescope,
    isolators: Mapping[str, Isolator],
    settings: JitterSettings,
    *,
    hard_mount_height_m: float | None = None,
) -> JitterAnalysis:
    """The line-of-sight analysis of ``telescope`` on ``isolators`` (and without them).

    Parameters
    ----------
    telescope : Telescope
    isolators : mapping of str to Isolator
        The configurations (``optimal``, ``cubic``, ...), their strut models as given.
    settings : JitterSettings
        The ``[jitter]`` settings (frequencies, damping, load cases, FSM).
    hard_mount_height_m : float, optional
        Height of O_P above O_B of the hard-mounted baseline, m
        (:func:`hexiso.services.isolators.hard_mount`: the bus's mounting point, else the
        file's own design's H, else note Table 4's); None: the first isolator's H.

    Returns
    -------
    JitterAnalysis
        The coupled models of every configuration: the built-in telescope's optics by
        their surface fits, an imported one's by the file's rows and sensitivity (and its
        own modal damping).
    """
    if telescope.imported is not None:
        from hexiso.optics.imported import analysis_from_imported

        return analysis_from_imported(
            telescope.imported, isolators, settings, hard_mount_height_m=hard_mount_height_m
        )
    from hexiso.optics.jitter import analysis_from_telescope

    design = telescope.design
    if design is None:  # excluded by Telescope's own check
        raise ValueError("a built-in telescope without its design")
    return analysis_from_telescope(
        design, telescope.superelement, isolators, settings, hard_mount_height_m=hard_mount_height_m
    )
