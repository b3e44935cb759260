"""A layout's model checked, and the layout refused where the model contradicts it.

:func:`convert_layout` reads the model a layout file describes
(:func:`hexiso.io.nastran.model_from_layout`), runs the checks of docs/superelement.md
(:func:`~hexiso.structure.model_checks.check_reduced_model`) and refuses, naming the
layout's key, what the model shows wrong in the layout: units in which the model is
physically impossible (:mod:`hexiso.structure.unit_plausibility`), optics listed in an
order the output rows do not have (:mod:`hexiso.structure.optic_order`), a cut-off
below a fixed-interface mode (:mod:`hexiso.structure.effective_mass`).
"""

from __future__ import annotations

from dataclasses import dataclass

from hexiso.errors import ConfigError
from hexiso.io.nastran import Layout, model_from_layout
from hexiso.structure.effective_mass import FixedInterfaceModes, fixed_interface_modes
from hexiso.structure.model_checks import CheckReport, check_reduced_model
from hexiso.structure.optic_order import optics_order_text
from hexiso.structure.reduced import ReducedModel

__all__ = ["Conversion", "convert_layout"]


@dataclass(frozen=True)
class Conversion:
    """A layout's model, checked (:func:`convert_layout`).

    Attributes
    ----------
    model : ReducedModel
        In SI.
    report : CheckReport
        Every check of docs/superelement.md (it may hold failures: the caller decides).
    modes : FixedInterfaceModes or None
        The fixed-interface modes and their effective masses (None when the model has
        no rigid-body modes: a mechanism away from the interface).
    """

    model: ReducedModel
    report: CheckReport
    modes: FixedInterfaceModes | None


def convert_layout(layout: Layout) -> Conversion:
    """The model a layout describes, checked, and refused where the layout contradicts it.

    Raises
    ------
    ConfigError
        Naming ``superelement.units`` when the model read in those units is physically
        impossible (the message says in which units it reads); ``superelement.optics``
        when the output rows fit the prescription's vertices in another order of the
        optics (the order given and the order the rows indicate);
        ``superelement.cutoff_hz`` when a fixed-interface mode lies above the cut-off.
    InputError
        As :func:`model_from_layout`.
    """
    model = model_from_layout(layout)
    report = check_reduced_model(model)
    units = report["units"]
    if units.status == "fail":
        raise ConfigError(
            "superelement.units",
            layout.units,
            "a unit system in which the model is physically possible: read as "
            f"{layout.units} ({units.details['read_as']}), impossible: "
            f"{'; '.join(units.details['impossible'])}; {units.details['suggestion']}",
        )
    los = report["line_of_sight_rigid_body"]
    if "rows_indicate" in los.details:
        indicated = tuple(los.details["rows_indicate"])
        raise ConfigError(
            "superelement.optics",
            list(layout.optics),
            "the optics in the order of the output rows: "
            f"{optics_order_text(layout.optics, indicated)} "
            "(a prescription takes the rows of the primary, the secondary and the focal "
            "plane in that order: reorder the output rows, or give sensitivity.matrix)",
        )
    modes = (
        fixed_interface_modes(model) if report["mass_positive_definite"].status == "pass" else None
    )
    if modes is not None and layout.cutoff_hz > 0 and modes.frequencies_hz.size:
        top = float(modes.frequencies_hz[-1])
        if top > layout.cutoff_hz:
            raise ConfigError(
                "superelement.cutoff_hz",
                layout.cutoff_hz,
                f"a cut-off at or above every fixed-interface mode of the model (the highest "
                f"is {top:.6g} Hz): the reduction keeps the modes below its cut-off",
            )
    return Conversion(model, report, modes)
