"""Step ``cubic``: the first design's rigid-payload modes: note Table 4 by default, the
user's own design when the file gives one."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from hexiso.isolator.analysis import coupling_ratios
from hexiso.isolator.note import is_table4
from hexiso.study.step import StepContext

if TYPE_CHECKING:
    from hexiso.isolator.analysis import ModesReport
    from hexiso.isolator.model import Design

__all__ = ["CubicResult", "cubic_step"]


@dataclass(frozen=True, eq=False)
class CubicResult:
    """The baseline design and its modes.

    Attributes
    ----------
    design : DesignFile
        The baseline design with the payload of the study.
    report : ModesReport
        Modes (general 6-DOF model), closed forms, kappa bound, compliance centre.
    note_setup : bool
        Whether the design is note Table 4 with the reference payload (note Table 5
        applies).
    is_table4 : bool
        Whether the design is note Table 4.
    coupling : (6,) ndarray, m/rad
        Translation/rotation ratio of each mode (:func:`hexiso.isolator.analysis.coupling_ratios`).
    own : bool
        Whether the design is the user's own (:attr:`StudyInputs.own_design`).
    """

    design: Design
    report: ModesReport
    note_setup: bool
    is_table4: bool
    coupling: NDArray[np.float64]
    own: bool = False

    @property
    def frequencies_hz(self) -> NDArray[np.float64]:
        """(6,) ndarray, Hz: the natural frequencies."""
        return np.asarray(self.report.modes.frequencies_hz)


def cubic_step(ctx: StepContext) -> CubicResult:
    """The modes of the baseline design (by default the cubic hexapod of note Table 4)."""
    from hexiso.isolator.analysis import modes_report

    design = ctx.inputs.baseline
    with ctx.timer("modes"):
        rep = modes_report(design.system())
    return CubicResult(
        design,
        rep,
        ctx.inputs.is_note_setup,
        is_table4(design),
        coupling_ratios(rep.modes.shapes_eq15),
        ctx.inputs.own_design,
    )
