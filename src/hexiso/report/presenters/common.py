"""What the presenters share: the presenting context, number formats, common tables."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from hexiso.isolator.note import is_reference_payload
from hexiso.report.document import ExtraFile, Presentation, Table, format_value, noise_to_zero
from hexiso.study.inputs import StudyInputs
from hexiso.study.steps.transmissibility import DOF

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from hexiso.core.geometry import Hexapod
    from hexiso.core.payload import RigidPayload
    from hexiso.study.configurations import StudyIsolator

__all__ = [
    "DOF",
    "PARAM_LABELS",
    "PresentContext",
    "design_doc",
    "fmt",
    "isolators_table",
    "matrix_table",
    "payload_name",
    "payload_text",
    "pct",
    "toml_file",
]

#: Symbol and unit of each symmetric design parameter (note Table 1).
PARAM_LABELS: Mapping[str, tuple[str, str]] = MappingProxyType(
    {
        "payload_radius": ("R_P", "m"),
        "base_radius": ("R_B", "m"),
        "payload_pair_angle_deg": ("phi", "deg"),
        "base_pair_angle_deg": ("theta", "deg"),
        "height": ("H", "m"),
        "stiffness": ("k", "N/m"),
    }
)


@dataclass(frozen=True, eq=False)
class PresentContext:
    """What a presenter sees besides the step result.

    Attributes
    ----------
    inputs : StudyInputs
    earlier : tuple of (str, Presentation)
        The presentations of the steps that ran before, by step name, in order.
    """

    inputs: StudyInputs
    earlier: tuple[tuple[str, Presentation], ...] = ()

    @property
    def payload_name(self) -> str:
        """How the report names the payload of the study."""
        return payload_name(self.inputs)


def fmt(x: float | None, spec: str = ".4f") -> str:
    """``x`` formatted, or "" for None and non-finite values."""
    return "" if x is None or not math.isfinite(x) else format(x, spec)


def pct(a: float, b: float) -> str:
    """The relative difference of ``a`` from ``b`` in percent, signed."""
    return f"{100.0 * (a / b - 1.0):+.2f} %"


def matrix_table(key: str, title: str, U: ArrayLike, source: str = "", note: str = "") -> Table:
    """A (6, n) mode matrix (m and rad per unit modal coordinate) as a table."""
    A = noise_to_zero(U)
    rows = tuple((DOF[i], *(format_value("{:.3f}", v) for v in A[i])) for i in range(A.shape[0]))
    return Table(
        key,
        title,
        ("DOF", *(f"mode {j + 1}" for j in range(A.shape[1]))),
        rows,
        "m and rad per unit modal coordinate; each column scaled so that its "
        "largest-magnitude component is +1 (note Eq. 15 scaling)",
        source,
        note,
    )


def design_doc(
    hexapod: Hexapod, payload: RigidPayload, stiffness: ArrayLike, damping: ArrayLike = 0.0
) -> dict[str, Any]:
    """A design as a TOML document (``[hexapod]``, ``[struts]``, ``[payload]``)."""
    from hexiso.io.writers import design_to_dict

    return design_to_dict(hexapod, payload, stiffness, damping)


def toml_file(path: str, description: str, doc: Mapping[str, Any], header: str) -> ExtraFile:
    """A design TOML of the report; checked to load back before it is written."""
    from hexiso.io.config import dump_toml, parse_design

    parse_design(doc)
    return ExtraFile(path, description, text=dump_toml(doc, header))


def payload_text(payload: RigidPayload) -> str:
    """Mass (kg), CoM (m, in {P}) and principal inertia (kg m^2) in one line."""
    I = np.diag(payload.inertia)
    c = payload.center_of_mass
    return (
        f"m = {payload.mass:.4g} kg, CoM ({c[0]:.4g}, {c[1]:.4g}, {c[2]:.5g}) m in {{P}}, "
        f"I_xx, I_yy, I_zz = {I[0]:.5g}, {I[1]:.5g}, {I[2]:.5g} kg m^2 about the CoM"
    )


def payload_name(inputs: StudyInputs) -> str:
    """How the report names the payload of the study."""
    if is_reference_payload(inputs.payload):
        return "the reference payload"
    if inputs.payload_from_file:
        return "the payload of the design file"
    if inputs.imported_telescope is not None:
        return "the superelement file's boundary mass"
    return "the payload of the study"


def _geometry_text(p: Mapping[str, Any]) -> str:
    """An isolator's geometry (its parameters, SI) in one cell, mm and deg."""
    if "payload_radius_m" in p:
        return (
            f"R_P {p['payload_radius_m'] * 1e3:.1f} mm, R_B {p['base_radius_m'] * 1e3:.1f} mm, "
            f"phi {p['payload_pair_angle_deg']:.2f} deg, theta "
            f"{p['base_pair_angle_deg']:.2f} deg, H {p['height_m'] * 1e3:.1f} mm"
        )
    return f"general hexapod (joints in results.json), H {p['height_m'] * 1e3:.1f} mm"


def isolators_table(configurations: Mapping[str, StudyIsolator], key: str = "isolators") -> Table:
    """The evaluated isolators, in order: label, role, geometry, strut model as evaluated,
    how the struts are damped."""
    from hexiso.study.configurations import strut_text

    rows = tuple(
        (
            c.label,
            c.role,
            _geometry_text(c.parameters()),
            f"{float(np.max(c.isolator.hexapod.strut_lengths())) * 1e3:.1f}",
            strut_text(c.isolator.struts),
            c.struts_given,
        )
        for c in configurations.values()
    )
    return Table(
        key,
        "The evaluated isolators (first: the one the verdict is about) and their struts as "
        "evaluated",
        ("isolator", "role", "geometry", "strut length (mm)", "struts", "strut damping"),
        rows,
        "mm, deg, N/m, N s/m",
    )
