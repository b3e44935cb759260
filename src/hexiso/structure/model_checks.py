"""The checks of a reduced model on import: matrices, rigid-body properties, outputs.

:func:`check_reduced_model` runs each check of docs/superelement.md ("Checks") on a
:class:`~hexiso.structure.reduced.ReducedModel` and returns a :class:`CheckReport`.
Each :class:`ModelCheck` names the matrix, the check and its worst value, with what is
accepted; a failed check stops the import (:meth:`CheckReport.raise_on_failure`). The
numbers are unit-free: the stiffness is compared through the generalised eigenvalues
of (K, M) or scaled by the mass diagonal, the rigid-body output errors through a length
of the model (docs/theory.md, section 11).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from hexiso.core.frames import mass_properties_from_matrix
from hexiso.errors import InputError
from hexiso.structure.modal_form import RIGID_TOLERANCE, rigid_mode_count
from hexiso.structure.optic_order import (
    ROLES,
    lever_arm,
    lever_arms,
    optics_order_text,
    rows_order,
)
from hexiso.structure.reduced import (
    CB_TOLERANCE,
    ReducedModel,
    craig_bampton_deviation,
    model_efl,
)
from hexiso.structure.unit_plausibility import assess_units, model_scale
from hexiso.structure.unit_systems import UNIT_SYSTEMS

__all__ = [
    "MASS_TOLERANCE",
    "RIGID_BODY_TOLERANCE",
    "SYMMETRY_TOLERANCE",
    "CheckReport",
    "ModelCheck",
    "check_reduced_model",
]

Array = NDArray[np.float64]
Status = Literal["pass", "fail", "warn", "skip", "info"]

#: Largest accepted asymmetry |A_ij - A_ji| / sqrt(|A_ii A_jj|) of K and M (seven
#: digits: a single-precision file passes).
SYMMETRY_TOLERANCE = 1e-6
#: Smallest accepted eigenvalue of the mass matrix scaled to a unit diagonal.
MASS_TOLERANCE = 1e-12
#: Largest accepted error of the rigid-body motions of the optics and of the image
#: (relative, lengths divided by a length of the model).
RIGID_BODY_TOLERANCE = 1e-6


#: Each check's title, in the order they run.
_TITLES = {
    "symmetry": "symmetric",
    "mass_positive_definite": "mass positive definite",
    "stiffness_positive_semidefinite": "stiffness positive semi-definite",
    "rigid_body_modes": "six rigid-body modes with the interface free",
    "rigid_body_mass": "rigid-body mass matrix",
    "outputs_rigid_body": "optics follow a rigid-body motion of the interface",
    "line_of_sight_rigid_body": "line of sight of a rigid-body motion",
    "modal_rigid_body_mass": "rigid-body mass of the modes",
    "craig_bampton": "Craig-Bampton form",
    "units": "units",
}
#: The matrix (its role in the model) each check reads.
_ROLES = {
    "stiffness_positive_semidefinite": "stiffness",
    "rigid_body_modes": "stiffness",
    "rigid_body_mass": "mass",
    "outputs_rigid_body": "outputs",
    "line_of_sight_rigid_body": "sensitivity",
    "craig_bampton": "stiffness",
}


@dataclass(frozen=True)
class ModelCheck:
    """One check of a reduced model.

    Attributes
    ----------
    key : str
        ``"symmetry"``, ``"mass_positive_definite"``, ... (docs/superelement.md).
    title : str
        The check in words.
    matrix : str
        The matrix checked, as the file or layout names it.
    status : {"pass", "fail", "warn", "skip", "info"}
    value : float or None
        The worst value found (unit-free unless ``summary`` says otherwise).
    summary : str
        What was found, in words, with the worst value.
    accepted : str
        What passes.
    details : mapping
        JSON-ready numbers (frequencies in Hz, mass properties in SI, ...).
    """

    key: str
    title: str
    matrix: str
    status: Status
    value: float | None
    summary: str
    accepted: str
    details: Mapping[str, Any] = field(default_factory=dict)

    @property
    def failed(self) -> bool:
        """Whether the check failed."""
        return self.status == "fail"

    def message(self) -> str:
        """``MATRIX: title: summary (accepted: ...)``, one line."""
        tail = f" (accepted: {self.accepted})" if self.status in ("fail", "warn") else ""
        return f"{self.matrix}: {self.title}: {self.summary}{tail}"

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready (``value`` left out for an information without a number)."""
        out: dict[str, Any] = {
            "key": self.key,
            "title": self.title,
            "matrix": self.matrix,
            "status": self.status,
        }
        if self.value is not None:
            out["value"] = self.value
        return out | {
            "summary": self.summary,
            "accepted": self.accepted,
            "details": dict(self.details),
        }


@dataclass(frozen=True)
class CheckReport:
    """Every check of one model, in order.

    Attributes
    ----------
    checks : tuple of ModelCheck
    """

    checks: tuple[ModelCheck, ...]

    @property
    def passed(self) -> bool:
        """True when no check failed (warnings pass)."""
        return not self.failures

    @property
    def failures(self) -> tuple[ModelCheck, ...]:
        """The failed checks."""
        return tuple(c for c in self.checks if c.failed)

    def __getitem__(self, key: str) -> ModelCheck:
        for c in self.checks:
            if c.key == key:
                return c
        raise KeyError(key)

    def raise_on_failure(self) -> None:
        """Raise :class:`InputError` for the first failed check (naming the others)."""
        if not self.failures:
            return
        first = self.failures[0]
        more = self.failures[1:]
        tail = ("; also failed: " + ", ".join(f"{c.matrix} {c.key}" for c in more)) if more else ""
        raise InputError(
            f"{first.matrix} ({first.title})",
            first.value,
            f"{first.summary}; accepted: {first.accepted}{tail}",
        )

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: ``passed`` and the checks."""
        return {"passed": self.passed, "checks": [c.as_dict() for c in self.checks]}


def _fmt(x: float) -> str:
    return f"{x:.3g}"


def _hz(lam: Array) -> Array:
    return np.asarray(np.sign(lam) * np.sqrt(np.abs(lam)) / (2 * math.pi))


# --------------------------------------------------------------------------- matrices
def _symmetry(A: Array, label: str) -> ModelCheck:
    d = np.sqrt(np.abs(np.diag(A)))
    scale = np.outer(d, d)
    # where a diagonal entry is zero, relative to the matrix's largest entry
    largest = max(float(np.max(np.abs(A))), 1e-300)
    rel = np.abs(A - A.T) / np.where(scale > 0, scale, largest)
    i, j = np.unravel_index(int(np.argmax(rel)), rel.shape)
    worst = float(rel[i, j])
    ok = worst <= SYMMETRY_TOLERANCE
    return ModelCheck(
        "symmetry",
        _TITLES["symmetry"],
        label,
        "pass" if ok else "fail",
        worst,
        f"largest asymmetry {_fmt(worst)} at ({i + 1}, {j + 1})",
        f"|A_ij - A_ji| / sqrt(|A_ii A_jj|) <= {SYMMETRY_TOLERANCE:g}",
    )


def _mass_definite(M: Array, label: str) -> tuple[ModelCheck, bool]:
    dm = np.diag(M)
    if np.any(dm <= 0):
        i = int(np.argmin(dm))
        worst = float(dm[i])
        summary = f"diagonal entry {i + 1} is {_fmt(worst)}"
        ok = False
    else:
        d = 1.0 / np.sqrt(dm)
        worst = float(sla.eigvalsh(0.5 * (M + M.T) * np.outer(d, d))[0])
        ok = worst > MASS_TOLERANCE
        summary = f"smallest eigenvalue of the unit-diagonal mass {_fmt(worst)}"
    return (
        ModelCheck(
            "mass_positive_definite",
            _TITLES["mass_positive_definite"],
            label,
            "pass" if ok else "fail",
            worst,
            summary,
            f"eigenvalues of D M D (D = diag(M)^-1/2) > {MASS_TOLERANCE:g}",
        ),
        ok,
    )


def _free_modes(model: ReducedModel, lam: Array) -> list[ModelCheck]:
    """Positive semi-definite stiffness and the count of rigid-body modes."""
    label = model.label("stiffness")
    scale = max(float(np.max(np.abs(lam))), 1e-300)
    low = float(lam[0] / scale)
    f = _hz(lam)
    psd = ModelCheck(
        "stiffness_positive_semidefinite",
        _TITLES["stiffness_positive_semidefinite"],
        label,
        "pass" if low >= -RIGID_TOLERANCE else "fail",
        low,
        f"smallest eigenvalue of (K, M) {_fmt(float(lam[0]))} rad^2/s^2 "
        f"({_fmt(low)} of the largest)",
        f"eigenvalues of (K, M) >= -{RIGID_TOLERANCE:g} of the largest",
    )
    count = rigid_mode_count(lam)
    f_rigid = math.sqrt(RIGID_TOLERANCE * scale) / (2 * math.pi)
    rigid = ModelCheck(
        "rigid_body_modes",
        _TITLES["rigid_body_modes"],
        label,
        "pass" if count == 6 else "fail",
        float(count),
        f"{count} modes below {f_rigid:.3g} Hz; {free_modes_text(f, count)}",
        f"exactly 6 modes below {f_rigid:.3g} Hz (eigenvalue <= {RIGID_TOLERANCE:g} of "
        "the largest)",
        {"free_frequencies_hz": f.tolist(), "rigid_limit_hz": f_rigid},
    )
    return [psd, rigid]


def free_modes_text(f: Array, count: int, shown: int = 3) -> str:
    """``"6 rigid-body modes (|f| < 3.2e-06 Hz), then 71, 71.1, 79.7 Hz"``: the rigid-body
    modes as one bound (their signs and sizes are round-off), then the elastic ones."""
    rigid = f"{count} rigid-body modes (|f| < {float(np.max(np.abs(f[:count]))):.2g} Hz)"
    rest = f[count : count + shown]
    if not count:
        rigid = "no rigid-body modes"
    if not rest.size:
        return rigid
    return f"{rigid}, then {', '.join(f'{x:.3g}' for x in rest)} Hz"


def _rigid_mass(model: ReducedModel, R: Array) -> ModelCheck:
    """The rigid-body mass matrix R^T M R: mass, CoM, inertia, triangle inequality."""
    Mr = R.T @ model.mass @ R
    Mr = 0.5 * (Mr + Mr.T)
    m, c, Ic = mass_properties_from_matrix(Mr)
    label = model.label("mass")
    if not m > 0:
        title = _TITLES["rigid_body_mass"]
        return ModelCheck("rigid_body_mass", title, label, "fail", m, f"mass {_fmt(m)} kg", "> 0")
    gyration = math.sqrt(max(float(np.trace(Mr[3:, 3:])) / m, 1e-300))
    S = Mr[3:, :3]
    errors = {
        "translational block m E3": float(np.max(np.abs(Mr[:3, :3] - m * np.eye(3)))) / m,
        "skew-symmetric coupling m skew(c)": float(np.max(np.abs(S + S.T))) / (2 * m * gyration),
    }
    principal = np.linalg.eigvalsh(Ic)
    total = max(float(np.sum(np.abs(principal))), 1e-300)
    triangle = float(min(principal[0] + principal[1] - principal[2], principal[0])) / total
    errors["principal inertias > 0 with I1 + I2 >= I3"] = max(-triangle, 0.0)
    what, worst = max(errors.items(), key=lambda kv: kv[1])
    ok = worst <= RIGID_BODY_TOLERANCE
    details = {
        "mass_kg": m,
        "center_of_mass_m": c.tolist(),
        "inertia_kg_m2": Ic.tolist(),
        "principal_inertias_kg_m2": principal.tolist(),
        "triangle_margin": triangle,
    }
    pi = ", ".join(f"{x:.5g}" for x in principal)
    cm = ", ".join(f"{x:.5g}" for x in c)
    return ModelCheck(
        "rigid_body_mass",
        _TITLES["rigid_body_mass"],
        label,
        "pass" if ok else "fail",
        worst,
        f"mass {m:.6g} kg, CoM ({cm}) m from the interface point, principal inertias "
        f"{pi} kg m^2; worst: {what} off by {_fmt(worst)}",
        f"a rigid-body mass matrix to {RIGID_BODY_TOLERANCE:g} (relative)",
        details,
    )


def _cb_structure(model: ReducedModel) -> ModelCheck:
    dev = craig_bampton_deviation(model.stiffness, model.mass)
    worst_key, worst = max(dev.items(), key=lambda kv: kv[1])
    n = model.size - 6
    if worst <= CB_TOLERANCE:
        return ModelCheck(
            "craig_bampton",
            _TITLES["craig_bampton"],
            model.label("stiffness"),
            "pass",
            worst,
            f"{n} fixed-interface modes, modal stiffness diagonal, no boundary-modal "
            f"stiffness coupling, unit modal mass (worst {_fmt(worst)})",
            f"couplings <= {CB_TOLERANCE:g}",
            dev,
        )
    what = {
        "coupling": "boundary-modal stiffness coupling",
        "modal_stiffness": "off-diagonal modal stiffness",
        "modal_mass": "modal mass off the identity",
    }[worst_key]
    source = "free-free modes" if model.form == "modal" else "a general reduced model"
    return ModelCheck(
        "craig_bampton",
        _TITLES["craig_bampton"],
        model.label("stiffness"),
        "warn",
        worst,
        f"{source}, not in Craig-Bampton form ({what} {_fmt(worst)}): transformed "
        f"exactly to it, with {n} fixed-interface modes",
        f"couplings <= {CB_TOLERANCE:g} to be used as it is",
        dev,
    )


# --------------------------------------------------------------------------- outputs
def _length(model: ReducedModel, R: Array) -> float:
    """A length of the model: the largest optic arm or the radius of gyration, m."""
    Mr = R.T @ model.mass @ R
    m = float(np.trace(Mr[:3, :3])) / 3
    gyr = math.sqrt(max(float(np.trace(Mr[3:, 3:])) / m, 1e-300)) if m > 0 else 1.0
    arms = [float(np.linalg.norm(r)) for r in lever_arms(model.outputs, R, model.optics).values()]
    return max([gyr, *arms])


def _output_rigid(model: ReducedModel, R: Array) -> ModelCheck:
    ell = _length(model, R)
    worst, where = 0.0, ""
    arms = {}
    for i, name in enumerate(model.optics):
        P = model.outputs[6 * i : 6 * i + 6] @ R
        r = lever_arm(P[:3, 3:])
        arms[name] = r.tolist()
        errors = {
            "translation per translation": float(np.max(np.abs(P[:3, :3] - np.eye(3)))),
            "rotation per rotation": float(np.max(np.abs(P[3:, 3:] - np.eye(3)))),
            "rotation per translation": float(np.max(np.abs(P[3:, :3]))) * ell,
            "translation per rotation (not a lever arm)": float(
                np.max(np.abs(0.5 * (P[:3, 3:] + P[:3, 3:].T)))
            )
            / ell,
        }
        if model.reference_points is not None:
            expected = model.reference_points[i] - model.interface_point
            errors["lever arm against the reference point"] = float(
                np.max(np.abs(r - expected)) / ell
            )
        what, e = max(errors.items(), key=lambda kv: kv[1])
        if e >= worst:
            worst, where = e, f"{name}, {what}"
    ok = worst <= RIGID_BODY_TOLERANCE
    pts = "; ".join(f"{k} ({', '.join(f'{x:.4g}' for x in v)})" for k, v in arms.items())
    return ModelCheck(
        "outputs_rigid_body",
        _TITLES["outputs_rigid_body"],
        model.label("outputs"),
        "pass" if ok else "fail",
        worst,
        f"worst error {_fmt(worst)} ({where}); lever arms from the interface point, m: {pts}",
        f"each optic translated by a translation and rotated by a rotation of the "
        f"interface, to {RIGID_BODY_TOLERANCE:g}",
        {"lever_arms_m": arms, "length_m": ell},
    )


def _los_rigid(model: ReducedModel, R: Array) -> ModelCheck:
    P = model.sensitivity @ model.outputs @ R
    label = model.label("sensitivity")
    efl = 0.5 * (P[0, 4] - P[1, 3])
    given = model_efl(model) if (model.efl or model.prescription) else None
    if not efl > 0:
        return ModelCheck(
            "line_of_sight_rigid_body",
            _TITLES["line_of_sight_rigid_body"],
            label,
            "fail",
            float(efl),
            f"image motion per radian about y {_fmt(float(P[0, 4]))} m",
            "image motion +EFL per radian about y and -EFL about x (EFL > 0)",
        )
    ell = _length(model, R)
    errors = {
        "image motion per translation": float(np.max(np.abs(P[:, :3]))),
        "image motion per rotation": float(
            np.max(np.abs(P[:, 3:] - [[0.0, efl, 0.0], [-efl, 0.0, 0.0]]))
        )
        / efl,
    }
    if given is not None:
        errors["EFL against the prescription"] = abs(efl - given) / given
    what, worst = max(errors.items(), key=lambda kv: kv[1])
    ok = worst <= RIGID_BODY_TOLERANCE
    summary = f"EFL {efl:.6g} m from a rigid rotation; worst: {what} off by {_fmt(worst)}"
    details: dict[str, Any] = {"efl_m": efl, "rigid_image_motion": P.tolist()}
    indicated = rows_order(model, R)
    if indicated is not None:
        ok = False
        summary = f"{optics_order_text(model.optics, indicated)}; {summary}"
        details["rows_indicate"] = list(indicated)
    return ModelCheck(
        "line_of_sight_rigid_body",
        _TITLES["line_of_sight_rigid_body"],
        label,
        "pass" if ok else "fail",
        worst,
        summary,
        f"no image motion for a rigid translation, EFL per radian of a rigid rotation, "
        f"to {RIGID_BODY_TOLERANCE:g} (a length {ell:.3g} m of the model); with a "
        f"prescription, the output rows of the {', '.join(ROLES)} in that order",
        details,
    )


def _modal_mass(model: ReducedModel, R: Array) -> ModelCheck | None:
    if model.modal is None:
        return None
    Mr = R.T @ model.mass @ R
    Mg = model.modal.rigid_body_mass
    worst = float(np.max(np.abs(Mr - Mg)) / np.max(np.abs(Mg)))
    ok = worst <= RIGID_BODY_TOLERANCE
    added = model.modal.rigid_mode_count() == 0
    how = "made from it (the modes hold none)" if added else "of the modes"
    return ModelCheck(
        "modal_rigid_body_mass",
        _TITLES["modal_rigid_body_mass"],
        "modal.rigid_body_mass",
        "pass" if ok else "fail",
        worst,
        f"rigid-body modes {how}; their mass off the given one by {_fmt(worst)}",
        f"the modes' rigid-body mass equal to modal.rigid_body_mass to {RIGID_BODY_TOLERANCE:g}",
    )


def _skipped(model: ReducedModel, key: str, why: str) -> ModelCheck:
    matrix = model.label(_ROLES[key]) if key in _ROLES else "modal.rigid_body_mass"
    return ModelCheck(key, _TITLES[key], matrix, "skip", None, f"not checked: {why}", "")


def _units(model: ReducedModel, R: Array | None = None, lam: Array | None = None) -> ModelCheck:
    """The unit system converted from, and whether the model's numbers fit it
    (:mod:`hexiso.structure.unit_plausibility`; not judged without rigid-body modes)."""
    u = UNIT_SYSTEMS.get(model.source_units)
    src = model.source_units + (f" ({u.description})" if u else "")
    summary = f"stored in SI (m, kg, s, rad); converted from {src}"
    details: dict[str, Any] = {"stored": "SI", "source_units": model.source_units}
    status: Status = "info"
    scale = None
    if R is not None:
        Mr = R.T @ model.mass @ R
        scale = model_scale(0.5 * (Mr + Mr.T), lever_arms(model.outputs, R, model.optics), lam)
    if scale is not None:
        a = assess_units(scale, model.source_units)
        details |= {
            "read_as": scale.text(),
            "impossible": [f.text for f in a.impossible],
            "unlikely": [f.text for f in a.unlikely],
        }
        if a.findings:
            status = "fail" if a.impossible else "warn"
            worst = a.impossible or a.unlikely
            what = "impossible" if a.impossible else "unlikely"
            summary += (
                f"; read so, the model is {what}: {'; '.join(f.text for f in worst)}; "
                f"{a.suggestion()}"
            )
            details["suggestion"] = a.suggestion()
        else:
            summary += f"; read so: {scale.text()}"
    return ModelCheck(
        "units",
        "units",
        "file",
        status,
        None,
        summary,
        "an envelope density at most osmium's, a first elastic mode times radius of "
        "gyration below diamond's sound speed, lengths within 100 m (likely: a density "
        'of air to steel, 0.1 kg to 100 t, below 3 km/s; docs/superelement.md, "Units")',
        details,
    )


def check_reduced_model(model: ReducedModel) -> CheckReport:
    """Run every check of docs/superelement.md on a reduced model.

    Parameters
    ----------
    model : ReducedModel

    Returns
    -------
    CheckReport
        A check that cannot run because an earlier one failed is marked ``skip``.
    """
    K, M = model.stiffness, model.mass
    checks = [_symmetry(K, model.label("stiffness")), _symmetry(M, model.label("mass"))]
    mass_check, mass_ok = _mass_definite(M, model.label("mass"))
    checks.append(mass_check)
    dependents: dict[str, Callable[[ReducedModel, Array], ModelCheck | None]] = {
        "rigid_body_mass": _rigid_mass,
        "outputs_rigid_body": _output_rigid,
        "line_of_sight_rigid_body": _los_rigid,
    }
    if model.modal is not None:
        dependents["modal_rigid_body_mass"] = _modal_mass
    if not mass_ok:
        why = "the mass matrix is not positive definite"
        keys = ["stiffness_positive_semidefinite", "rigid_body_modes", *dependents]
        checks += [_skipped(model, key, why) for key in keys]
        return CheckReport((*checks, _units(model)))
    lam = sla.eigvalsh(0.5 * (K + K.T), 0.5 * (M + M.T))
    checks += _free_modes(model, lam)
    R = model.rigid_body_modes()
    if R is None:
        why = "the coordinates besides the interface have a mechanism (K_qq singular)"
        checks += [_skipped(model, key, why) for key in dependents]
    else:
        for run in dependents.values():
            c = run(model, R)
            if c is not None:
                checks.append(c)
    checks.append(_cb_structure(model))
    elastic = lam if rigid_mode_count(lam) == 6 else None
    checks.append(_units(model, R, elastic))
    return CheckReport(tuple(checks))
