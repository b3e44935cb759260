"""The isolators a study evaluates, in order, each with its label and role.

With a design of the user's own in the file (:attr:`StudyInputs.own_design`) the study is
about it: ``design`` first (its struts exactly as the file gives them), then the
references beside it, ``optimal`` (the note-di optimum for the carried payload, what
hexiso adopts) and ``cubic`` (note Table 4). Without one, the adopted design
(``optimal``) is evaluated, with note Table 4 as the reference. The hard-mounted
telescope is ``none``; ``fsm`` is the first isolator with the fast steering mirror.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

if TYPE_CHECKING:
    from hexiso.core.struts import StrutModel
    from hexiso.isolator.model import Design, Isolator
    from hexiso.study.inputs import StudyInputs

__all__ = [
    "HARD_MOUNTED_LABEL",
    "Role",
    "StudyIsolator",
    "configuration_labels",
    "first_key",
    "isolator_keys",
    "isolator_parameters",
    "strut_text",
    "study_isolators",
]

Role = Literal["yours", "reference", "adopted"]

#: The label of the hard-mounted configuration (``none``).
HARD_MOUNTED_LABEL = "hard-mounted (no isolator)"
_YOURS = "your design"
_OPTIMAL_REFERENCE = "note-di optimum for this payload (reference)"
_ADOPTED = "adopted design (note-di optimum for this payload)"
_CUBIC = "note Table 4 cubic (reference)"


@dataclass(frozen=True, eq=False)
class StudyIsolator:
    """One evaluated isolator of the study.

    Attributes
    ----------
    key : str
        Its configuration key: ``design`` (the file's), ``optimal`` (the note-di optimum
        for the carried payload), ``cubic`` (note Table 4).
    label : str
        How every output names it.
    role : {"yours", "reference", "adopted"}
    design : Design
        The design as evaluated (its payload: the one the strut damping rule used).
    isolator : Isolator
        Geometry and strut models as evaluated.
    damping : str
        How its struts got their damping, in words.
    """

    key: str
    label: str
    role: Role
    design: Design
    isolator: Isolator
    damping: str

    def parameters(self) -> dict[str, Any]:
        """JSON-ready parameters, SI (:func:`isolator_parameters`)."""
        return isolator_parameters(self.isolator) | {"damping_rule": self.damping}

    def as_dict(self) -> dict[str, Any]:
        """``label``, ``role`` and ``isolator`` (the parameters)."""
        return {"label": self.label, "role": self.role, "isolator": self.parameters()}


def isolator_parameters(isolator: Isolator) -> dict[str, Any]:
    """An isolator's geometry and strut model, JSON-ready (m, deg, N/m, N s/m).

    The symmetric hexapod by its five parameters (``payload_radius_m``,
    ``base_radius_m``, ``payload_pair_angle_deg``, ``base_pair_angle_deg``,
    ``height_m``), a general one by its joints (``payload_joints_m``,
    ``base_joints_m``, (6, 3) in {P} and {B}); then ``strut_length_m`` and the strut
    model (``[struts]`` keys, their SI values).
    """
    h = isolator.hexapod
    p = h.parameters
    out: dict[str, Any] = {}
    if p is not None:
        out |= {
            "payload_radius_m": p.payload_radius,
            "base_radius_m": p.base_radius,
            "payload_pair_angle_deg": p.payload_pair_angle_deg,
            "base_pair_angle_deg": p.base_pair_angle_deg,
            "height_m": p.height,
        }
    else:
        out |= {
            "payload_joints_m": np.asarray(h.payload_joints).tolist(),
            "base_joints_m": np.asarray(h.base_joints).tolist(),
            "height_m": float(h.height),
        }
    out["strut_length_m"] = float(np.max(h.strut_lengths()))
    return out | {"struts": isolator.struts.as_dict()}


def strut_text(struts: StrutModel) -> str:
    """A strut model in one line, SI, with rounded values."""
    from hexiso.core.struts import SpringDamper

    if isinstance(struts, SpringDamper):
        k = np.asarray(struts.static_stiffness, float)
        c = np.asarray(struts.viscous_damping, float)
        same = np.all(k == k[0]) and np.all(c == c[0])
        each = " (each strut)" if same else f" (strut 1; k up to {k.max():.4g} N/m)"
        return f"spring-damper, k = {k[0]:.4g} N/m, c = {c[0]:.4g} N s/m{each}"
    return str(struts.describe())


def _evaluated(design: Design, zeta: float, given: bool) -> tuple[Isolator, str]:
    """The isolator of ``design`` and how its struts are damped: as given (``given``,
    never re-damped), else the modal rule c = 2 zeta k / omega_1 when they are undamped
    spring-dampers (:func:`hexiso.isolator.model.modal_damping`)."""
    from hexiso.core.struts import SpringDamper

    struts = design.struts
    undamped = isinstance(struts, SpringDamper) and not np.any(struts.viscous_damping)
    if given or zeta == 0 or not undamped:
        iso = design.isolator(0.0)
        return iso, "as given by the design" + (" (undamped)" if undamped else "")
    iso = design.isolator(zeta)
    f1 = float(design.system().modes().frequencies_hz[0])
    return iso, (
        f"c = 2 zeta k / omega_1 with zeta = {zeta:g} at its lowest rigid-payload mode "
        f"({f1:.4g} Hz)"
    )


def first_key(inputs: StudyInputs) -> str:
    """The key of the isolator the study is about: ``design`` or ``optimal``."""
    return "design" if inputs.own_design else "optimal"


def isolator_keys(inputs: StudyInputs) -> tuple[str, ...]:
    """The isolators' keys in the order of every table."""
    return ("design", "optimal", "cubic") if inputs.own_design else ("optimal", "cubic")


def configuration_labels(inputs: StudyInputs, fsm: bool = True) -> dict[str, str]:
    """The label of every configuration: ``none``, the isolators, ``fsm``."""
    own = inputs.own_design
    out = {"none": HARD_MOUNTED_LABEL}
    if own:
        out["design"] = _YOURS
    out["optimal"] = _OPTIMAL_REFERENCE if own else _ADOPTED
    out["cubic"] = _CUBIC
    if fsm:
        out["fsm"] = f"{out[first_key(inputs)]} + FSM"
    return out


def study_isolators(
    inputs: StudyInputs, adopted: Design | None, zeta: float
) -> dict[str, StudyIsolator]:
    """The evaluated isolators in order (:func:`isolator_keys`).

    Parameters
    ----------
    inputs : StudyInputs
    adopted : Design or None
        The note-di optimum for the carried payload (None: left out).
    zeta : float
        Damping ratio of the lowest mode given to the references' undamped struts.

    Returns
    -------
    dict of str to StudyIsolator
    """
    labels = configuration_labels(inputs)
    own = inputs.own_design
    designs: dict[str, tuple[Design, Role, bool]] = {}
    if own:
        designs["design"] = (inputs.baseline, "yours", True)
    if adopted is not None:
        designs["optimal"] = (adopted, "reference" if own else "adopted", False)
    designs["cubic"] = (inputs.cubic_design, "reference", False)
    out: dict[str, StudyIsolator] = {}
    for key, (design, role, given) in designs.items():
        iso, how = _evaluated(design, zeta, given)
        out[key] = StudyIsolator(key, labels[key], role, design, iso, how)
    return out
