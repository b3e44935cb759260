"""The isolators an analysis evaluates, in order and labelled, and the hard mount beside them.

The rule (docs/jitter.md, "Which isolators are evaluated"): when the design file has a
``[hexapod]`` section (with its ``[struts]``), that isolator is **your design**: it is
evaluated with the struts exactly as the file gives them (their own damping and strut
model, never re-damped to a ratio), first in every table, and the verdict is about it.
Beside it, two references: the note-di optimum for the carried payload (what hexiso
adopts) and the note's cubic design (note Table 4). Without ``[hexapod]`` the adopted
design is evaluated first, and said to be the adopted one. ``--optimal FILE`` and
``--cubic FILE`` replace those two by the designs of their files, labelled by them.

The note's designs have undamped struts: the references get the ``[jitter]
strut_damping_ratio`` on their lowest mode (:meth:`hexiso.isolator.model.Design.isolator`),
the one damping rule. Your design keeps the damping the file gives it; only spring-damper
struts given without damping (c = 0, whose isolator modes would be undamped and the RMS
under any broadband source unbounded) get the same rule, and the outputs say so.

The hard-mounted baseline (:func:`hard_mount`) depends on the telescope and the bus only:
the telescope's interface fixed to the bus at ``[bus] mounting_point`` when given, else
at the base plane of the file's own isolator (its height H), else at that of note Table 4.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, Protocol

import numpy as np

if TYPE_CHECKING:
    from hexiso.core.active import ActiveStrut
    from hexiso.core.geometry import Hexapod
    from hexiso.core.payload import RigidPayload
    from hexiso.core.struts import StrutModel
    from hexiso.infra.cache import ModelCache
    from hexiso.isolator.model import Design, Isolator
    from hexiso.optics.jitter import JitterSettings

__all__ = [
    "ADOPTED_LABEL",
    "CONFIGURATION_ORDER",
    "CUBIC_REFERENCE_LABEL",
    "HARD_MOUNT_LABEL",
    "OPTIMAL_REFERENCE_LABEL",
    "YOURS_LABEL",
    "EvaluatedIsolator",
    "HardMount",
    "configuration_descriptions",
    "evaluated_isolators",
    "hard_mount",
    "hybrid_isolator",
    "hybrid_label",
    "parameters_text",
]

Role = Literal["yours", "reference", "adopted"]


class DesignDocument(Protocol):
    """What this module reads of a design file
    (:class:`hexiso.io.document.DesignDocument`)."""

    @property
    def name(self) -> str:
        """The file's name."""
        ...

    def isolator(self) -> tuple[Hexapod, StrutModel] | None:
        """``[hexapod]`` with its ``[struts]`` as the file gives them (None without)."""
        ...

    def mounting_point(self) -> float | None:
        """``[bus] mounting_point``, m (None without)."""
        ...


#: The configuration keys of every JSON, in their order (those present).
CONFIGURATION_ORDER = ("none", "design", "optimal", "hybrid", "cubic", "fsm")
#: The label of the hard-mounted configuration ``"none"``.
HARD_MOUNT_LABEL = "hard-mounted (no isolator)"

#: The labels of the evaluated isolators: yours, the note-di optimum as a reference or as
#: the adopted design, note Table 4.
YOURS_LABEL = "your design"
OPTIMAL_REFERENCE_LABEL = "note-di optimum for this payload (reference)"
ADOPTED_LABEL = "adopted design (note-di optimum for this payload)"
CUBIC_REFERENCE_LABEL = "note Table 4 cubic (reference)"


def hybrid_label(passive: str) -> str:
    """The label of the hybrid of the design labelled ``passive``: ``"hybrid: the
    adopted design with active struts"``."""
    return f"hybrid: the {passive.split(' (')[0]} with active struts"


#: The SI suffix of a strut parameter's key by its unit.
_SI_SUFFIX = {"N/m": "_n_per_m", "N s/m": "_n_s_per_m", "-": ""}


def _values(a: np.ndarray) -> float | list[float]:
    """One number when the six struts share it, else the six."""
    a = np.asarray(a, float)
    return float(a[0]) if np.all(a == a[0]) else [float(x) for x in a]


@dataclass(frozen=True, eq=False)
class EvaluatedIsolator:
    """One isolator of an analysis, with what it is.

    Attributes
    ----------
    key : str
        The configuration key: ``"design"`` (the file's own isolator), ``"optimal"``
        (the note-di optimum for the carried payload, or ``--optimal FILE``) or
        ``"cubic"`` (note Table 4, or ``--cubic FILE``).
    label : str
        How the outputs name it (``"your design"``, ``"... (reference)"``, ...).
    role : {"yours", "reference", "adopted"}
        The file's own isolator, a reference beside it, or the design hexiso adopts when
        the file has none.
    design : Design
        The design as evaluated: its geometry, the struts as evaluated and the payload
        they were evaluated with.
    isolator : Isolator
        The isolator coupled to the telescope (the struts of ``design``).
    struts_given : str
        Where the struts' values come from, in words (``"as the file gives them"``, or the
        damping rule that damped them).
    """

    key: str
    label: str
    role: Role
    design: Design
    isolator: Isolator
    struts_given: str = "as given"

    def parameters(self) -> dict[str, Any]:
        """The isolator's parameters, JSON-ready, SI: the geometry (``payload_radius_m``,
        ``base_radius_m``, ``payload_pair_angle_deg``, ``base_pair_angle_deg``,
        ``height_m``; a general hexapod: ``payload_joints_m``, ``base_joints_m`` (6, 3)
        and ``height_m``), the strut model (``strut_model``) with its values
        (``stiffness_n_per_m``, ``damping_n_s_per_m``, ``k_a_n_per_m``, ``k_b_n_per_m``,
        ``c_a_n_s_per_m``, ``loss_factor``: one number, or six when the struts differ)
        and ``struts_given``."""
        hexapod = self.isolator.hexapod
        out: dict[str, Any] = {}
        p = hexapod.parameters
        if p is None:
            out["payload_joints_m"] = np.asarray(hexapod.payload_joints, float).tolist()
            out["base_joints_m"] = np.asarray(hexapod.base_joints, float).tolist()
        else:
            out["payload_radius_m"] = float(p.payload_radius)
            out["base_radius_m"] = float(p.base_radius)
            out["payload_pair_angle_deg"] = float(p.payload_pair_angle_deg)
            out["base_pair_angle_deg"] = float(p.base_pair_angle_deg)
        out["height_m"] = float(hexapod.height)
        struts = self.isolator.struts
        out["strut_model"] = struts.name
        for attr, key, _, unit in struts.parameters:
            out[key + _SI_SUFFIX.get(unit, "")] = _values(getattr(struts, attr))
        out["struts_given"] = self.struts_given
        return out


def parameters_text(iso: EvaluatedIsolator) -> str:
    """One line for the text outputs: the label, the geometry (mm, deg) and the struts.

    Examples: ``your design: R_P = 250 mm, R_B = 300 mm, phi = 20 deg, theta = 100 deg,
    H = 180 mm; spring-damper struts k = 1200 N/m, c = 9.5 N s/m (as the file gives
    them)``.
    """
    d = iso.parameters()
    if "payload_radius_m" in d:
        geometry = (
            f"R_P = {1e3 * d['payload_radius_m']:.4g} mm, R_B = {1e3 * d['base_radius_m']:.4g} "
            f"mm, phi = {d['payload_pair_angle_deg']:.4g} deg, theta = "
            f"{d['base_pair_angle_deg']:.4g} deg, H = {1e3 * d['height_m']:.4g} mm"
        )
    else:
        geometry = f"general joints, H = {1e3 * d['height_m']:.4g} mm"
    struts = iso.isolator.struts
    values = []
    symbols = {"stiffness": "k", "damping": "c", "loss_factor": "eta"}
    for attr, key, _, unit in struts.parameters:
        v = _values(getattr(struts, attr))
        text = f"{v:.4g}" if isinstance(v, float) else "[" + ", ".join(f"{x:.4g}" for x in v) + "]"
        u = "" if unit == "-" else f" {unit}"
        values.append(f"{symbols.get(key, key)} = {text}{u}")
    return f"{iso.label}: {geometry}; {struts.name} struts {', '.join(values)} ({iso.struts_given})"


def _file_label(option: str, design: Design, role: Role) -> str:
    path = getattr(design, "path", None)
    name = f"{option} {path}" if path is not None else option
    return f"{name} (reference)" if role == "reference" else name


def _damped(design: Design, zeta: float, payload_words: str) -> tuple[Isolator, str]:
    """The note's rule for a design given without damping (other struts as they are)."""
    iso = design.isolator(zeta)
    if iso.struts is design.struts:
        return iso, "as the design gives them"
    return iso, f"damped to zeta = {zeta:g} on the lowest isolator mode of {payload_words}"


def _evaluated(
    key: str, label: str, role: Role, iso: Isolator, given: str, payload: RigidPayload
) -> EvaluatedIsolator:
    from hexiso.isolator.model import Design, Isolator

    iso = Isolator(iso.hexapod, iso.struts, key)
    return EvaluatedIsolator(key, label, role, Design(iso.hexapod, payload, iso.struts), iso, given)


def hybrid_isolator(
    design: Design, loop: ActiveStrut, optimal: bool, payload: RigidPayload
) -> tuple[Isolator, str]:
    """The hybrid of a passive ``design``: its geometry and strut stiffness with the loop
    (:meth:`hexiso.core.active.ActiveStrut.scaled_to`: ``alpha`` and the parallel damper
    of ``loop``), the gain that maximises the smallest damping ratio of its isolator modes
    carrying ``payload`` when ``optimal`` (:func:`hexiso.response.active.optimal_gain`),
    else ``loop``'s; with the words that say so.

    Returns
    -------
    isolator : Isolator
    words : str
    """
    from hexiso.core.active import ActiveStrut
    from hexiso.isolator.model import Isolator
    from hexiso.response import rigid_model

    own = design.struts
    # an active design's passive stiffness is k_a + k_p (its static one, IFF's k_p, is not)
    k = np.asarray(own.stiffness if isinstance(own, ActiveStrut) else own.static_stiffness, float)
    if np.ptp(k) > 0:
        raise ValueError("a hybrid needs six identical struts")
    struts = loop.scaled_to(float(k[0]), float(np.asarray(loop.c_p)[0]))
    unit = {"iff": "rad/s", "dvf": "N s/m"}.get(struts.law, "")
    how = "as [control] gives it"
    if optimal and struts.law != "transfer":
        from hexiso.response.active import optimal_gain

        struts = struts.with_gain(
            optimal_gain(rigid_model(design.hexapod, payload, struts), struts).gain
        )
        how = "the optimal one for the carried payload"
    gain = f", gain {struts.gain:.4g} {unit} ({how})" if struts.law != "transfer" else ""
    words = (
        f"its struts' {k[0]:.4g} N/m split {1 - float(struts.alpha[0]):.3g} / "
        f"{float(struts.alpha[0]):.3g} between the actuator and the parallel spring, "
        f"{struts.law.upper()}{gain} ([control])"
    )
    return Isolator(design.hexapod, struts, "hybrid"), words


def evaluated_isolators(
    doc: DesignDocument,
    payload: RigidPayload,
    settings: JitterSettings,
    cache: ModelCache | None = None,
    *,
    optimal: Design | None = None,
    cubic: Design | None = None,
    progress: Callable[[str], None] | None = None,
    hybrid: tuple[ActiveStrut, bool] | None = None,
) -> dict[str, EvaluatedIsolator]:
    """The isolators of an analysis by the rule of the module docstring, in order.

    Parameters
    ----------
    doc : DesignDocument
        The design file: its ``[hexapod]``/``[struts]`` (when it has them) is your design.
    payload : RigidPayload
        What the isolators carry (the telescope's mass properties): the note-di optimum
        is designed for it, and your design is evaluated carrying it.
    settings : JitterSettings
        Its ``strut_damping_ratio`` damps the references' undamped struts.
    cache : ModelCache, optional
        Where the note-di search is kept.
    optimal, cubic : Design, optional
        The designs of ``--optimal FILE`` and ``--cubic FILE`` (labelled by their file),
        instead of the note-di optimum and note Table 4.
    progress : callable, optional
        Status lines.
    hybrid : (ActiveStrut, bool), optional
        ``[control]``'s loop and whether its gain is optimised
        (:meth:`hexiso.io.document.DesignDocument.hybrid_loop`): the ``"hybrid"``
        configuration, the ``"optimal"`` one with that loop (:func:`hybrid_isolator`).

    Returns
    -------
    dict of str to EvaluatedIsolator
        ``"design"`` first when the file has one, then ``"optimal"``, ``"hybrid"`` (with
        ``hybrid``) and ``"cubic"``.
    """
    from hexiso.isolator.note import note_design

    zeta = settings.strut_damping_ratio
    own = doc.isolator()
    out: dict[str, EvaluatedIsolator] = {}
    role: Role = "reference" if own is not None else "adopted"
    if own is not None:
        from hexiso.isolator.model import Design

        hexapod, struts = own
        iso, given = _damped(Design(hexapod, payload, struts), zeta, "the carried payload")
        if iso.struts is struts:
            given = f"as {doc.name} gives them"
        else:  # undamped: every isolator mode would be undamped, its RMS unbounded
            given = f"{doc.name} gives no damping: {given} ([jitter] strut_damping_ratio)"
        out["design"] = _evaluated("design", YOURS_LABEL, "yours", iso, given, payload)
    if optimal is None:
        from hexiso.services.design import adopted_design

        if progress is not None:
            progress("optimising the note-di design for the telescope's mass properties")
        passive, _ = adopted_design(payload, cache)
        iso, given = _damped(passive, zeta, "the carried payload")
        label = OPTIMAL_REFERENCE_LABEL if role == "reference" else ADOPTED_LABEL
    else:
        passive = optimal
        iso, given = _damped(passive, zeta, "its file's payload")
        label = _file_label("--optimal", passive, role)
    out["optimal"] = _evaluated("optimal", label, role, iso, given, payload)
    if hybrid is not None:
        iso, given = hybrid_isolator(passive, *hybrid, payload)
        out["hybrid"] = _evaluated("hybrid", hybrid_label(label), "reference", iso, given, payload)
    if cubic is None:
        iso, given = _damped(note_design("cubic"), zeta, "the note's reference payload")
        label = CUBIC_REFERENCE_LABEL
    else:
        iso, given = _damped(cubic, zeta, "its file's payload")
        label = _file_label("--cubic", cubic, "reference")
    out["cubic"] = _evaluated("cubic", label, "reference", iso, given, payload)
    return out


@dataclass(frozen=True)
class HardMount:
    """How the hard-mounted baseline is placed: the telescope's interface fixed to the bus.

    Attributes
    ----------
    height_m : float
        Height of the interface point O_P above O_B, m.
    rule : {"bus.mounting_point", "design", "cubic"}
        Where it comes from: ``[bus] mounting_point``, the base plane of the file's own
        isolator, or that of note Table 4.
    description : str
        The same in words.
    """

    height_m: float
    rule: str
    description: str

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: ``height_m``, ``rule``, ``description``."""
        return {"height_m": self.height_m, "rule": self.rule, "description": self.description}


def hard_mount(doc: DesignDocument) -> HardMount:
    """The hard-mounted baseline of a design file: it depends on the telescope and the bus
    only, never on the isolators compared.

    Parameters
    ----------
    doc : DesignDocument
        Its ``[bus] mounting_point`` (m) when given, else its ``[hexapod]`` height H,
        else note Table 4's H.

    Returns
    -------
    HardMount
    """
    point = doc.mounting_point()
    if point is not None:
        return HardMount(
            point,
            "bus.mounting_point",
            f"the telescope's interface fixed to the bus {1e3 * point:.4g} mm above O_B "
            "([bus] mounting_point)",
        )
    own = doc.isolator()
    if own is not None:
        h = float(own[0].height)
        return HardMount(
            h,
            "design",
            f"the telescope's interface fixed to the bus at the base plane of your design "
            f"(H = {1e3 * h:.4g} mm above O_B; [bus] mounting_point sets another)",
        )
    from hexiso.isolator.note import note_design

    h = float(note_design("cubic").hexapod.height)
    return HardMount(
        h,
        "cubic",
        f"the telescope's interface fixed to the bus at the base plane of note Table 4 "
        f"(H = {1e3 * h:.4g} mm above O_B; [bus] mounting_point sets another)",
    )


def configuration_descriptions(
    isolators: Mapping[str, EvaluatedIsolator],
    mount: HardMount,
    fsm_bandwidth_hz: float | None = None,
) -> dict[str, dict[str, Any]]:
    """What each configuration is, JSON-ready, in the order of :data:`CONFIGURATION_ORDER`.

    Parameters
    ----------
    isolators : mapping of str to EvaluatedIsolator
        :func:`evaluated_isolators`.
    mount : HardMount
        The hard-mounted baseline (:func:`hard_mount`).
    fsm_bandwidth_hz : float, optional
        The FSM loop's bandwidth, Hz (None: no ``"fsm"`` configuration).

    Returns
    -------
    dict of str to dict
        ``"none"``: ``label`` (:data:`HARD_MOUNT_LABEL`), ``role`` (``"baseline"``) and
        ``mounting`` (:meth:`HardMount.as_dict`); each isolator: ``label``, ``role`` and
        ``isolator`` (:meth:`EvaluatedIsolator.parameters`); ``"fsm"``: the first
        isolator's, labelled with the mirror and its ``fsm_bandwidth_hz``.
    """
    out: dict[str, dict[str, Any]] = {
        "none": {"label": HARD_MOUNT_LABEL, "role": "baseline", "mounting": mount.as_dict()}
    }
    for key, iso in isolators.items():
        out[key] = {"label": iso.label, "role": iso.role, "isolator": iso.parameters()}
    first = next(iter(isolators.values()), None)
    if fsm_bandwidth_hz is not None and first is not None:
        out["fsm"] = {
            "label": f"{first.label} + FSM ({fsm_bandwidth_hz:g} Hz)",
            "role": first.role,
            "isolator": first.parameters(),
            "fsm_on": first.key,
            "fsm_bandwidth_hz": float(fsm_bandwidth_hz),
        }
    return out
