"""The rigid-payload isolator as a coupled model, and the ``[response]`` settings.

A rigid payload is a :class:`~hexiso.structure.superelement.Superelement` with no modes
(:meth:`~hexiso.structure.superelement.Superelement.from_rigid`), mounted on the
isolator by :meth:`~hexiso.structure.coupled.CoupledModel.isolated` like the flexible
telescope: one model, one solve (:mod:`hexiso.response.solve`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from hexiso.core.geometry import Hexapod
from hexiso.core.modal import DOF_NAMES
from hexiso.core.payload import RigidPayload
from hexiso.core.struts import StrutModel
from hexiso.errors import InputError
from hexiso.isolator.model import Design, Isolator
from hexiso.response.frf import DEFAULT_ATTENUATION_HZ
from hexiso.structure.coupled import CoupledModel, point_transform
from hexiso.structure.superelement import Superelement

__all__ = ["ResponseSettings", "model_from_design", "rigid_model"]


def _coordinates(point: ArrayLike | None) -> list[float]:
    return [0.0, 0.0, 0.0] if point is None else list(map(float, np.asarray(point)))


def rigid_model(
    hexapod: Hexapod,
    payload: RigidPayload,
    struts: StrutModel,
    *,
    output_point: ArrayLike | None = None,
    base_point: ArrayLike | None = None,
) -> CoupledModel:
    """The rigid-payload isolator (coordinates: the twist of O_P).

    Parameters
    ----------
    hexapod : Hexapod
    payload : RigidPayload
    struts : StrutModel
        Used unchanged.
    output_point : (3,) array_like, optional
        The payload point whose motion is the output (and where loads act), in {P}, m;
        O_P by default.
    base_point : (3,) array_like, optional
        The base point whose twist is the input (and where the base reaction is
        reduced), in {B}, m; O_B by default.

    Returns
    -------
    CoupledModel
        A :class:`CoupledModel` of the rigid payload's superelement (no modes).

    Examples
    --------
    The note's cubic hexapod on k = 710 N/m springs with the reference payload:

    >>> import numpy as np
    >>> from hexiso import Hexapod, RigidPayload
    >>> from hexiso.core.struts import SpringDamper
    >>> hexapod = Hexapod.symmetric(0.178, 0.178, 0.0, 120.0, 0.1259)
    >>> payload = RigidPayload(14.233, [0, 0, 0.03592], [0.19728, 0.19728, 0.20323])
    >>> model = rigid_model(hexapod, payload, SpringDamper(710.0))
    >>> model.mount, model.n_dof, model.output_labels
    ('isolated', 6, ('x', 'y', 'z', 'rx', 'ry', 'rz'))
    >>> print(np.round(model.natural_frequencies_hz(), 2))  # Hz
    [1.   1.   1.59 2.34 2.34 2.9 ]
    """
    desc = {
        "output_point_in_P_m": _coordinates(output_point),
        "base_point_in_B_m": _coordinates(base_point),
        "strut_model": struts.describe(),
    }
    model = CoupledModel.isolated(
        Superelement.from_rigid(payload),
        Isolator(hexapod, struts),
        point_transform(output_point),
        base_point=base_point,
        output_labels=DOF_NAMES,
    )
    return replace(model, description=desc)


def _keyword(
    name: str, value: ArrayLike | str | None, keywords: dict[str, ArrayLike | None]
) -> ArrayLike | None:
    if isinstance(value, str):
        key = value.strip().lower()
        if key not in keywords:
            raise InputError(
                name, value, "one of " + ", ".join(keywords) + " or three coordinates, m"
            )
        return keywords[key]
    return value


def model_from_design(
    design: Design,
    *,
    output_point: ArrayLike | str | None = "op",
    base_point: ArrayLike | str | None = "ob",
    struts: StrutModel | None = None,
) -> CoupledModel:
    """The rigid-payload model of a design (a design file is one).

    Parameters
    ----------
    design : hexiso.isolator.model.Design
    output_point : {"op", "com"} or (3,) array_like or None
        O_P, the centre of mass or coordinates in {P}, m (text such as ``"x,y,z"`` is
        read by :func:`hexiso.io.response.parse_point`).
    base_point : "ob" or (3,) array_like or None
        O_B or coordinates in {B}, m.
    struts : StrutModel, optional
        Overrides the design's strut model (else that one is used unchanged).
    """
    com = np.array(design.payload.center_of_mass, dtype=float)
    op = _keyword("output_point", output_point, {"op": None, "com": com})
    bp = _keyword("base_point", base_point, {"ob": None})
    model = struts if struts is not None else design.struts
    return rigid_model(design.hexapod, design.payload, model, output_point=op, base_point=bp)


@dataclass(frozen=True)
class ResponseSettings:
    """The ``[response]`` section of a design file (all optional).

    Read by :func:`hexiso.io.response.read_response_settings`.

    Attributes
    ----------
    fmin_hz, fmax_hz : float
        Grid limits, Hz (0.1 and 1000 by default).
    points : int
        Grid size (1000 by default).
    output_point : str or tuple of float
        ``"op"``, ``"com"`` or coordinates in {P}, m.
    base_point : str or tuple of float
        ``"ob"`` or coordinates in {B}, m.
    attenuation_hz : tuple of float
        Frequencies of the attenuation summary, Hz.
    """

    fmin_hz: float = 0.1
    fmax_hz: float = 1000.0
    points: int = 1000
    output_point: str | tuple[float, ...] = "op"
    base_point: str | tuple[float, ...] = "ob"
    attenuation_hz: tuple[float, ...] = DEFAULT_ATTENUATION_HZ
