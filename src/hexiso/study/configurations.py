"""The isolators a study evaluates, in order, each with its label and role.

With a design of the user's own in the file (:attr:`StudyInputs.own_design`) the study is
about it: ``design`` first (its struts exactly as the file gives them), then the
references beside it, ``optimal`` (the note-di optimum for the carried payload, what
hexiso adopts) and ``cubic`` (note Table 4). Without one, the adopted design
(``optimal``) is evaluated, with note Table 4 as the reference. The hard-mounted
telescope is ``none``; ``fsm`` is the first isolator with the fast steering mirror.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from hexiso.services.isolators import (
    ADOPTED_LABEL,
    CUBIC_REFERENCE_LABEL,
    HARD_MOUNT_LABEL,
    OPTIMAL_REFERENCE_LABEL,
    YOURS_LABEL,
    EvaluatedIsolator,
    evaluated_isolators,
    hybrid_label,
)

if TYPE_CHECKING:
    from hexiso.core.geometry import Hexapod
    from hexiso.core.struts import StrutModel
    from hexiso.isolator.model import Design
    from hexiso.optics.jitter import JitterSettings
    from hexiso.study.inputs import StudyInputs

__all__ = [
    "HARD_MOUNTED_LABEL",
    "StudyIsolator",
    "configuration_dict",
    "configuration_labels",
    "first_key",
    "isolator_keys",
    "strut_text",
    "study_isolators",
]

#: An evaluated isolator of the study (:class:`hexiso.services.isolators.EvaluatedIsolator`).
StudyIsolator = EvaluatedIsolator
#: The label of the hard-mounted configuration (``none``).
HARD_MOUNTED_LABEL = HARD_MOUNT_LABEL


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


def _damping_words(design: Design, zeta: float, given: bool) -> str:
    """How the isolator of ``design`` gets its strut damping, in words: as given (the
    user's design, never re-damped), else the modal rule c = 2 zeta k / omega_1 when its
    struts are undamped spring-dampers (:func:`hexiso.isolator.model.modal_damping`)."""
    from hexiso.core.struts import SpringDamper

    struts = design.struts
    undamped = isinstance(struts, SpringDamper) and not np.any(struts.viscous_damping)
    if given or zeta == 0 or not undamped:
        return "as the design file gives them" if given else "as the design gives them"
    f1 = float(design.system().modes().frequencies_hz[0])
    return (
        f"c = 2 zeta k / omega_1 with zeta = {zeta:g} at its lowest rigid-payload mode "
        f"({f1:.4g} Hz)"
    )


@dataclass(frozen=True)
class _Damping:
    """The strut damping ratio the references' undamped struts get."""

    strut_damping_ratio: float


@dataclass(frozen=True)
class _Document:
    """What :func:`hexiso.services.isolators.evaluated_isolators` reads of the design
    file, as the study sees it (its own isolator only when the study is about it)."""

    name: str
    own: tuple[Hexapod, StrutModel] | None

    def isolator(self) -> tuple[Hexapod, StrutModel] | None:
        return self.own

    def mounting_point(self) -> float | None:
        return None


def first_key(inputs: StudyInputs) -> str:
    """The key of the isolator the study is about: ``design`` or ``optimal``."""
    return "design" if inputs.own_design else "optimal"


def isolator_keys(inputs: StudyInputs) -> tuple[str, ...]:
    """The isolators' keys in the order of every table."""
    hybrid = ("hybrid",) if inputs.hybrid is not None else ()
    return ("design",) * inputs.own_design + ("optimal", *hybrid, "cubic")


def configuration_labels(inputs: StudyInputs, fsm: bool = True) -> dict[str, str]:
    """The label of every configuration: ``none``, the isolators, ``fsm``."""
    own = inputs.own_design
    out = {"none": HARD_MOUNTED_LABEL}
    if own:
        out["design"] = YOURS_LABEL
    out["optimal"] = OPTIMAL_REFERENCE_LABEL if own else ADOPTED_LABEL
    if inputs.hybrid is not None:
        out["hybrid"] = hybrid_label(out["optimal"])
    out["cubic"] = CUBIC_REFERENCE_LABEL
    if fsm:
        out["fsm"] = f"{out[first_key(inputs)]} + FSM"
    return out


def study_isolators(
    inputs: StudyInputs, adopted: Design | None, settings: JitterSettings | float
) -> dict[str, StudyIsolator]:
    """The evaluated isolators in order (:func:`isolator_keys`), by the rule of
    :func:`hexiso.services.isolators.evaluated_isolators`.

    Parameters
    ----------
    inputs : StudyInputs
    adopted : Design or None
        The note-di optimum for the carried payload (the optimisation step's; None: left
        out).
    settings : JitterSettings or float
        Its ``strut_damping_ratio`` (or that ratio): the lowest mode's damping given to
        the references' undamped struts.

    Returns
    -------
    dict of str to StudyIsolator
        Each one's ``design`` is the design as evaluated with the payload of the study's
        own (the note-di optimum: the payload it is optimised for).
    """
    from hexiso.isolator.note import note_design
    from hexiso.optics.jitter import JitterSettings

    if isinstance(settings, JitterSettings):
        js, zeta = settings, float(settings.strut_damping_ratio)
    else:
        # all evaluated_isolators reads of the settings (study.strut_damping_ratio has
        # its own bounds, checked when the file was read)
        zeta = float(settings)
        js = cast("JitterSettings", _Damping(zeta))
    base = inputs.baseline
    own = (base.hexapod, base.struts) if inputs.own_design else None
    name = "design" if inputs.path is None else inputs.path.name
    cubic = inputs.cubic_design
    # note Table 4 as every command evaluates it: damped on the note's reference payload
    evaluated = evaluated_isolators(
        _Document(name, own), inputs.payload, js, optimal=adopted or cubic, hybrid=inputs.hybrid
    )
    labels = configuration_labels(inputs, fsm=False)
    # the design as evaluated carries the study's payload; its struts' damping was set on
    # the payload of `damped_on` (the note's reference payload for note Table 4)
    designs = {"design": base, "optimal": adopted, "hybrid": adopted, "cubic": cubic}
    damped_on = {**designs, "cubic": note_design("cubic")}
    out: dict[str, StudyIsolator] = {}
    for key, e in evaluated.items():
        design, damped = designs[key], damped_on[key]
        if design is None or damped is None:
            continue
        # your design as given, unless its file gave no damping (then the services' rule
        # damped it, and their words say so)
        given = key == "design" and e.isolator.struts is base.struts
        own_words = key == "hybrid" or (key == "design" and not given)
        words = e.struts_given if own_words else _damping_words(damped, zeta, given)
        out[key] = replace(
            e,
            label=labels[key],
            design=replace(design, struts=e.isolator.struts),
            struts_given=words
            + (" with the note's reference payload" if key == "cubic" and zeta else ""),
        )
    return out


def configuration_dict(iso: StudyIsolator) -> dict[str, Any]:
    """A configuration's entry of every JSON: ``label``, ``role`` and ``isolator`` (the
    parameters, SI, :meth:`~hexiso.services.isolators.EvaluatedIsolator.parameters`)."""
    return {"label": iso.label, "role": iso.role, "isolator": iso.parameters()}
