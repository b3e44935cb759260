"""Step ``cubic``: the baseline design (note Table 4 by default), its rigid-payload modes."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from hexiso.io.study import is_table4
from hexiso.study.runner import StepContext

__all__ = ["CubicResult", "coupling_ratios", "cubic_step"]


def coupling_ratios(shapes_eq15: Any) -> NDArray[np.float64]:
    """Per mode: |largest translation| / |largest rotation|, m/rad (0 if no rotation).

    Parameters
    ----------
    shapes_eq15 : (6, 6) array_like
        Mode matrix about O_P, columns scaled as note Eq. 15 (m and rad).

    Returns
    -------
    (6,) ndarray, m/rad
    """
    S = np.asarray(shapes_eq15, float)
    t = np.max(np.abs(S[:3]), axis=0)
    r = np.max(np.abs(S[3:]), axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(r > 1e-9, t / np.where(r > 1e-9, r, 1.0), 0.0)
    return np.asarray(np.where(t < 1e-9, 0.0, out))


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
        Translation/rotation ratio of each mode (:func:`coupling_ratios`).
    """

    design: Any
    report: Any
    note_setup: bool
    is_table4: bool
    coupling: NDArray[np.float64]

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
    )
