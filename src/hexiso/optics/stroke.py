"""The stroke the struts need under the note's harmonic load cases.

A strut's elongation is ``delta = J x_P - J_B x_B`` (docs/theory.md, section 3): J the
strut Jacobian at the payload joints, x_P the platform twist at O_P, J_B x_B the base
joints' motion. :func:`load_case_stroke` gives the largest elongation amplitude each of
the note's harmonic base-acceleration load cases asks (note Table 3 amplitudes); the
stroke under a budget's sources is :func:`hexiso.optics.budget_stroke.budget_stroke`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from hexiso.errors import InputError
from hexiso.response import strut_elongation

if TYPE_CHECKING:
    from hexiso.optics.loadcases import LoadCase
    from hexiso.structure.coupled import CoupledModel

__all__ = ["load_case_stroke"]


def load_case_stroke(
    model: CoupledModel,
    frequencies_hz: ArrayLike,
    cases: Sequence[LoadCase],
    *,
    demand: str | None = None,
) -> dict[str, float]:
    """The stroke each load case asks of the struts: peak elongation amplitude, m.

    For each harmonic base-acceleration load case, the largest strut elongation
    amplitude over the struts and the frequencies (:func:`hexiso.response.strut_elongation`
    of the coupled model, base displacement ``a / omega^2``). With ``demand`` (a key of
    :data:`hexiso.core.active.DEMANDS`) and active struts: the largest amplitude of that
    quantity (:meth:`hexiso.core.active.ActiveStrut.demand`), in its unit.

    Parameters
    ----------
    model : CoupledModel
        An isolated model.
    frequencies_hz : (N,) array_like
        Hz (> 0).
    cases : sequence of LoadCase
        The load cases (:func:`hexiso.optics.loadcases.note_load_cases`).
    demand : str, optional
        ``actuator_stroke`` (m), ``actuator_force`` or ``sensor_force`` (N); refused for
        passive struts.

    Returns
    -------
    dict of str to float
        ``{case: stroke}``, m.
    """
    if model.mount != "isolated":
        raise InputError("configuration", model.mount, "an isolated configuration")
    f = np.asarray(frequencies_hz, float)
    if not np.all(f > 0):
        raise InputError("frequencies_hz", float(f.min()), "frequencies > 0 Hz")
    E = np.abs(strut_elongation(model, f).values) / ((2 * np.pi * f) ** 2)[:, None, None]
    if demand is not None:
        from hexiso.core.active import DEMANDS, ActiveStrut

        if not isinstance(model.struts, ActiveStrut) or demand not in DEMANDS:
            raise InputError("demand", demand, "one of " + ", ".join(DEMANDS) + " of active struts")
        E = E * np.abs(model.struts.demand(2j * np.pi * f)[demand])[:, :, None]
    return {c.name: float(np.max(E[:, :, c.dof]) * c.amplitude) for c in cases}
