"""Reduced structural models read from files, and their Craig-Bampton form.

A :class:`ReducedModel` is what a superelement file holds (docs/superelement.md), in SI:
the stiffness and mass on the coordinates ``[q_b, q]``, with ``q_b`` the six DOF
x y z rx ry rz of the rigid interface point (in {P} axes) and ``q`` the model's other
coordinates (the fixed-interface modes of a Craig-Bampton reduction, or any others);
the rigid-body motion of each optic as output rows over all coordinates; the optical
sensitivity (image motion per optic motion); the modal damping. The second-order modal
form (free-free modes, :mod:`hexiso.structure.modal_form`) is converted to the same
matrices on reading.

:func:`import_reduced_model` gives the :class:`~hexiso.structure.superelement.Superelement`
that the coupled models take, with the outputs and damping on its coordinates: the
boundary moved from the interface point to O_P, and a model that is not in Craig-Bampton
form transformed to it exactly (docs/theory.md, section 11):
``x = T [q_b, eta]``, ``T = [[E6, 0], [Psi, Phi]]``, ``Psi = -K_qq^-1 K_qb`` (the
constraint modes: here the rigid-body motions of the free structure) and ``Phi`` the
mass-normalised modes of ``(K_qq, M_qq)``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from hexiso.core.frames import point_transport
from hexiso.errors import InputError
from hexiso.structure.modal_form import ModalData, finite_matrix, modal_to_matrices
from hexiso.structure.prescription import CassegrainPrescription
from hexiso.structure.superelement import Superelement

__all__ = [
    "CB_TOLERANCE",
    "ImportedSuperelement",
    "ReducedModel",
    "SurfaceRows",
    "craig_bampton_deviation",
    "import_reduced_model",
]

Array = NDArray[np.float64]
Form = Literal["matrices", "modal"]

#: Couplings of the mass-scaled stiffness (and deviations of the modal mass from the
#: identity) below this fraction: the model is in Craig-Bampton form as it is.
CB_TOLERANCE = 1e-8


def _labels(labels: Mapping[str, str]) -> dict[str, str]:
    roles = ("stiffness", "mass", "outputs", "sensitivity", "modal_damping", "damping")
    return {r: labels.get(r, r) for r in roles} | {"optics": labels.get("optics", "optics")}


@dataclass(frozen=True)
class SurfaceRows:
    """An optical surface's grid points in a reduced model: their translations per
    coordinate, where they are, their areas and the surface's prescription (the mirrors'
    wavefront error, docs/wavefront.md).

    Attributes
    ----------
    name : str
        The surface (``primary``, ``secondary``).
    rows : (3 k, n) ndarray
        x, y, z (m) of each grid point per model coordinate, point by point.
    coordinates : (k, 3) ndarray
        The points in {P}, m.
    weights : (k,) ndarray
        Their tributary areas, m^2.
    vertex : (3,) ndarray
        The surface's vertex in {P}, m (its optical axis along z).
    radius_of_curvature, conic : float
        R (m) and K of the sag ``z - z_v = s(r)``.
    outer_radius : float
        The aperture's outer radius, m.
    pupil_sign : float
        The wavefront error per unit sag error (-2 met travelling down, +2 up).
    """

    name: str
    rows: Array
    coordinates: Array
    weights: Array
    vertex: Array
    radius_of_curvature: float
    conic: float
    outer_radius: float
    pupil_sign: float

    def check(self, n: int) -> None:
        """Refuse shapes, values and radii that are not those of a surface of ``n``
        coordinates, naming the dataset."""
        where = f"surfaces/{self.name}"
        X = finite_matrix(f"{where}/coordinates", self.coordinates, (None, 3), "(k, 3) points, m")
        k = X.shape[0]
        finite_matrix(f"{where}/rows", self.rows, (3 * k, n), f"a ({3 * k}, {n}) matrix")
        w = np.asarray(self.weights, float)
        if w.shape != (k,) or not np.all(np.isfinite(w)) or np.any(w < 0) or not w.sum() > 0:
            raise InputError(f"{where}/weights", w.shape, f"{k} areas >= 0 (m^2), not all 0")
        for key in ("radius_of_curvature", "outer_radius", "pupil_sign"):
            v = float(getattr(self, key))
            if not (math.isfinite(v) and v != 0) or (key == "outer_radius" and v < 0):
                raise InputError(f"{where}.{key}", v, "a finite number != 0 (a radius > 0)")


@dataclass(frozen=True, eq=False)
class ReducedModel:
    """A reduced structural model with optics: a superelement file's content, SI.

    Attributes
    ----------
    stiffness, mass : (n, n) ndarray
        On ``[q_b, q]``: N/m, N/rad, N m/rad in the boundary block (kg, kg m, kg m^2 for
        the mass), and the units the other coordinates give (mass-normalised modes: 1 and
        rad^2/s^2).
    outputs : (6 k, n) ndarray
        Rows x y z (m) rx ry rz (rad) of each optic's rigid-body motion, optic by optic.
    optics : tuple of str
        The k optic names, in the order of the rows.
    sensitivity : (2, 6 k) ndarray
        Image motion dx, dy (m) per optic motion (m or rad), columns as the rows of
        ``outputs``.
    modal_damping : (n - 6,) ndarray
        Damping ratio of each fixed-interface mode (in ascending frequency when the
        model is not in Craig-Bampton form); a number is one ratio for every mode (0 by
        default). Unused for the modal form, whose damping is ``damping``.
    interface_point : (3,) ndarray
        The interface point in {P}, m.
    damping : (n, n) ndarray or None
        The structure's damping on ``[q_b, q]`` (the modal form's), N s/m etc.
    modal : ModalData or None
        The free-free modes the matrices were made from (the modal form).
    prescription : CassegrainPrescription or None
        The first-order prescription ``sensitivity`` was computed from
        (:meth:`CassegrainPrescription.first_order`: no aperture).
    efl : float or None
        The effective focal length, m, when the file gives it.
    reference_points : (k, 3) ndarray or None
        The optics' reference points in {P}, m (the points their motions are about).
    cutoff_hz : float
        The modal cut-off of the reduction, Hz (0: unknown or none).
    source_units : str
        The unit system the model was converted from.
    source : str
        Where the model came from, in words.
    labels : mapping
        The names of the matrices in the file or layout (``{"stiffness": "KAA"}``) for
        the messages.
    surfaces : tuple of SurfaceRows
        The optical surfaces' grid points, when the file gives them.
    """

    stiffness: Array
    mass: Array
    outputs: Array
    optics: tuple[str, ...]
    sensitivity: Array
    modal_damping: Array | float = 0.0
    interface_point: Array = field(default_factory=lambda: np.zeros(3))
    damping: Array | None = None
    modal: ModalData | None = None
    prescription: CassegrainPrescription[None] | None = None
    efl: float | None = None
    reference_points: Array | None = None
    cutoff_hz: float = 0.0
    source_units: str = "SI"
    source: str = ""
    labels: Mapping[str, str] = field(default_factory=dict)
    surfaces: tuple[SurfaceRows, ...] = ()

    def __post_init__(self) -> None:
        lab = _labels(self.labels)
        object.__setattr__(self, "labels", lab)
        K = finite_matrix(lab["stiffness"], self.stiffness, (None, None), "a square matrix")
        n = K.shape[0]
        if K.shape != (n, n) or n < 6:
            raise InputError(lab["stiffness"], K.shape, "a square matrix of size >= 6")
        size = f"a {n} x {n} matrix, the size of {lab['stiffness']}"
        object.__setattr__(self, "stiffness", K)
        object.__setattr__(self, "mass", finite_matrix(lab["mass"], self.mass, (n, n), size))
        self._check_optics(n)
        if self.modal is None:
            zeta = finite_matrix(
                lab["modal_damping"],
                np.broadcast_to(np.asarray(self.modal_damping, float), (n - 6,))
                if np.ndim(self.modal_damping) == 0
                else self.modal_damping,
                (n - 6,),
                f"a damping ratio, or {n - 6} (one per mode)",
            )
            if np.any(zeta < 0) or np.any(zeta >= 1):
                bad = float(zeta[np.argmax(np.maximum(-zeta, zeta - 1))])
                raise InputError(lab["modal_damping"], bad, "damping ratios in [0, 1)")
            object.__setattr__(self, "modal_damping", zeta)
        if self.damping is not None:
            object.__setattr__(
                self, "damping", finite_matrix(lab["damping"], self.damping, (n, n), size)
            )
        self._check_points()
        if self.prescription is not None:
            self.prescription.validate()
        if self.efl is not None and not (math.isfinite(self.efl) and self.efl > 0):
            raise InputError("sensitivity.efl", self.efl, "a focal length > 0, m")
        if not (math.isfinite(self.cutoff_hz) and self.cutoff_hz >= 0):
            raise InputError("cutoff_hz", self.cutoff_hz, "a frequency >= 0 Hz")
        for surface in self.surfaces:
            surface.check(n)

    def _check_optics(self, n: int) -> None:
        lab = self.labels
        names = tuple(self.optics)
        if not names or any(not isinstance(s, str) or not s for s in names):
            raise InputError(lab["optics"], names, "one or more optic names (non-empty strings)")
        if len(set(names)) != len(names):
            raise InputError(lab["optics"], names, "distinct optic names")
        object.__setattr__(self, "optics", names)
        k = len(names)
        what = f"a {6 * k} x {n} matrix: 6 rows per optic ({', '.join(names)}), one column per DOF"
        O = finite_matrix(lab["outputs"], self.outputs, (6 * k, n), what)
        object.__setattr__(self, "outputs", O)
        what = f"a 2 x {6 * k} matrix: rows dx, dy; 6 columns per optic"
        L = finite_matrix(lab["sensitivity"], self.sensitivity, (2, 6 * k), what)
        object.__setattr__(self, "sensitivity", L)

    def _check_points(self) -> None:
        p = finite_matrix("interface_point", self.interface_point, (3,), "3 coordinates, m")
        object.__setattr__(self, "interface_point", p)
        if self.reference_points is not None:
            k = self.n_optics
            r = finite_matrix(
                "optics.reference_points", self.reference_points, (k, 3), f"a {k} x 3 array, m"
            )
            object.__setattr__(self, "reference_points", r)

    @classmethod
    def from_modal(
        cls,
        modal: ModalData,
        optics: tuple[str, ...],
        sensitivity: Array,
        **kwargs: object,
    ) -> ReducedModel:
        """The reduced model of a modal form (:func:`.modal_form.modal_to_matrices`).

        ``kwargs`` are the other attributes (``interface_point``, ``reference_points``,
        ...); ``stiffness``, ``mass``, ``damping`` and ``outputs`` come from the modes.
        """
        point = np.asarray(kwargs.get("interface_point", np.zeros(3)), float)
        ref = kwargs.get("reference_points")
        K, M, C, O = modal_to_matrices(
            modal, None if ref is None else np.asarray(ref, float), point
        )
        return cls(K, M, O, optics, sensitivity, damping=C, modal=modal, **kwargs)  # type: ignore[arg-type]

    @property
    def form(self) -> Form:
        """``"modal"`` for a model made from free-free modes, else ``"matrices"``."""
        return "matrices" if self.modal is None else "modal"

    @property
    def size(self) -> int:
        """n, the number of coordinates."""
        return int(self.stiffness.shape[0])

    @property
    def n_optics(self) -> int:
        """k, the number of optics."""
        return len(self.optics)

    def label(self, role: str) -> str:
        """The name of a matrix (``"stiffness"``, ``"mass"``, ...) in the file or layout."""
        return self.labels.get(role, role)

    def rigid_body_modes(self) -> Array | None:
        """The six rigid-body modes of the free structure, (n, 6): ``[E6; Psi]``.

        Each column is the static motion of the model when the interface point moves by
        a unit x ... rz and the other coordinates are free (``Psi = -K_qq^-1 K_qb``); None
        when ``K_qq`` is not positive definite (the other coordinates alone have a
        mechanism).
        """
        K = 0.5 * (self.stiffness + self.stiffness.T)
        Psi = _static_modes(K)
        if Psi is None:
            return None
        return np.vstack([np.eye(6), Psi])


def _static_modes(K: Array) -> Array | None:
    """``-K_qq^-1 K_qb`` (n - 6, 6), or None when K_qq is not positive definite."""
    Kqq = K[6:, 6:]
    if Kqq.shape[0] == 0:
        return np.zeros((0, 6))
    d = np.sqrt(np.abs(np.diag(Kqq)))
    if np.any(d == 0):
        return None
    try:
        c = sla.cho_factor(Kqq / np.outer(d, d))
    except np.linalg.LinAlgError:
        return None
    return np.asarray(-sla.cho_solve(c, K[6:, :6] / d[:, None]) / d[:, None])


def craig_bampton_deviation(K: Array, M: Array) -> dict[str, float]:
    """How far a reduced model is from Craig-Bampton form with mass-normalised modes.

    With ``D = diag(M)^-1/2`` and ``K~ = D K D`` (1/s^2 everywhere), relative to the
    largest diagonal entry of ``K~_qq``: ``coupling``, the largest ``|K~_bq|``;
    ``modal_stiffness``, the largest off-diagonal ``|K~_qq|``; and ``modal_mass``, the
    largest ``|M_qq - E|`` (dimensionless for mass-normalised modes).

    Returns
    -------
    dict of str to float
        The three numbers (zeros for a model with no coordinates besides the boundary).
    """
    n = K.shape[0]
    if n == 6:
        return {"coupling": 0.0, "modal_stiffness": 0.0, "modal_mass": 0.0}
    dm = np.diag(M)
    d = 1.0 / np.sqrt(np.where(dm > 0, dm, 1.0))
    Ks = K * np.outer(d, d)
    Kqq = Ks[6:, 6:]
    scale = max(float(np.max(np.abs(np.diag(Kqq)))), 1e-300)
    off = Kqq - np.diag(np.diag(Kqq))
    return {
        "coupling": float(np.max(np.abs(Ks[:6, 6:])) / scale),
        "modal_stiffness": float(np.max(np.abs(off)) / scale),
        "modal_mass": float(np.max(np.abs(M[6:, 6:] - np.eye(n - 6)))),
    }


def _craig_bampton_transform(K: Array, M: Array) -> tuple[Array | None, Array]:
    """T (n, n) to Craig-Bampton form (None when already in it) and the modes' omega^2."""
    dev = craig_bampton_deviation(K, M)
    if max(dev.values()) <= CB_TOLERANCE:
        return None, np.diag(K)[6:].copy()
    Psi = _static_modes(K)
    if Psi is None:
        raise InputError(
            "stiffness", "K_qq not positive definite", "a model whose interior is stiff"
        )
    lam, Phi = sla.eigh(K[6:, 6:], M[6:, 6:])
    n = K.shape[0]
    T = np.zeros((n, n))
    T[:6, :6] = np.eye(6)
    T[6:, :6] = Psi
    T[6:, 6:] = Phi
    return T, lam


@dataclass(frozen=True, eq=False)
class ImportedSuperelement:
    """A reduced model from a file on the coordinates the coupled models take.

    Attributes
    ----------
    model : ReducedModel
        The file's content.
    superelement : Superelement
        Craig-Bampton form, boundary at O_P: ``[q_b (m, rad), eta]``, mass-normalised
        fixed-interface modes.
    damping : (6 + n_modes, 6 + n_modes) ndarray
        The structure's own damping on those coordinates (``diag(2 zeta omega)`` on the
        modal block for the matrices form).
    output_rows : (6 k, 6 + n_modes) ndarray
        Each optic's rigid-body motion (m, rad) per coordinate.
    transform : (n, n) ndarray
        ``x_model = transform @ x``: the file's coordinates from the superelement's.
    efl : float
        Effective focal length, m (the file's, the prescription's, or the image motion
        per radian of a rigid rotation of the whole structure).
    """

    model: ReducedModel
    superelement: Superelement
    damping: Array
    output_rows: Array
    transform: Array
    efl: float

    @property
    def optics(self) -> tuple[str, ...]:
        """The optic names, in the order of the output rows."""
        return self.model.optics

    @property
    def sensitivity(self) -> Array:
        """(2, 6 k): image motion (m) per optic motion (m, rad)."""
        return self.model.sensitivity

    @property
    def cutoff_hz(self) -> float:
        """The reduction's modal cut-off, Hz (0: not given): the model is valid below it,
        and the jitter analysis keeps its band to half of it
        (:func:`hexiso.optics.jitter.jitter_analysis`)."""
        return float(self.superelement.cutoff_hz)

    def optic_rows(self, name: str) -> Array:
        """(6, 6 + n_modes): the rigid-body motion of one optic per coordinate."""
        if name not in self.optics:
            raise InputError("optic", name, "one of " + ", ".join(self.optics))
        i = self.optics.index(name)
        return np.asarray(self.output_rows[6 * i : 6 * i + 6])

    def los_output_matrix(self) -> Array:
        """(2, 6 + n_modes): image motion dx, dy on the detector (m) per coordinate."""
        return np.asarray(self.sensitivity @ self.output_rows)


def rigid_image_motion(model: ReducedModel) -> Array | None:
    """(2, 6): image motion (m) per unit rigid-body motion of the whole structure (m, rad)
    at its interface point; None when the rigid-body modes are not defined."""
    R = model.rigid_body_modes()
    return None if R is None else np.asarray(model.sensitivity @ model.outputs @ R)


def model_efl(model: ReducedModel) -> float | None:
    """The effective focal length: the file's, the prescription's, else the image motion
    per radian of a rigid rotation about x and y, m (None when it cannot be had)."""
    if model.efl is not None:
        return float(model.efl)
    if model.prescription is not None:
        return float(model.prescription.efl)
    P = rigid_image_motion(model)
    if P is None:
        return None
    return float(0.5 * (P[0, 4] - P[1, 3]))


def _check_rigid_surface(surface: SurfaceRows, rows: Array) -> None:
    """A rigid-body motion of the interface must move the surface's points rigidly: the
    rows' interface columns (on ``[q_b at O_P, eta]``) are the points' rigid-body basis
    about O_P, to 1e-6 of their largest term."""
    A = point_transport(np.asarray(surface.coordinates, float))[:, :3, :].reshape(-1, 6)
    err = float(np.max(np.abs(rows[:, :6] - A)))
    if err > 1e-6 * max(float(np.max(np.abs(A))), 1.0):
        raise InputError(
            f"surfaces/{surface.name}/rows", f"a rigid motion of the interface off by {err:.3g}",
            "rows that move the points rigidly with the interface (the points' coordinates "
            "and the rows in the same frame and units)",
        )  # fmt: skip


def import_reduced_model(model: ReducedModel) -> ImportedSuperelement:
    """The superelement of a reduced model (module docstring), boundary at O_P.

    Parameters
    ----------
    model : ReducedModel
        Checked (:func:`hexiso.structure.model_checks.check_reduced_model`) first: the
        transformation needs a positive definite mass and a stiff interior.

    Returns
    -------
    ImportedSuperelement
    """
    n = model.size
    T = np.eye(n)
    if np.any(model.interface_point):
        T[:6, :6] = point_transport(model.interface_point)
    K = T.T @ model.stiffness @ T
    M = T.T @ model.mass @ T
    T1, lam = _craig_bampton_transform(0.5 * (K + K.T), 0.5 * (M + M.T))
    if T1 is not None:
        T = T @ T1
        K = T1.T @ K @ T1
        M = T1.T @ M @ T1
        # exact structure of the form: modal block diagonal, no stiffness coupling
        K[6:, 6:] = np.diag(lam)
        K[6:, :6] = 0.0
        K[:6, 6:] = 0.0
        M[6:, 6:] = np.eye(n - 6)
    K, M = 0.5 * (K + K.T), 0.5 * (M + M.T)
    omega = np.sqrt(np.clip(lam, 0.0, None))
    if model.damping is not None:
        C = T.T @ model.damping @ T
        C = 0.5 * (C + C.T)
    else:
        C = np.zeros((n, n))
        C[6:, 6:] = np.diag(2.0 * model.modal_damping * omega)
    se = Superelement(
        mass=M,
        stiffness=K,
        modal_frequencies_hz=omega / (2 * math.pi),
        cutoff_hz=model.cutoff_hz,
        recovery={s.name: np.asarray(s.rows @ T) for s in model.surfaces},
        coordinates={s.name: np.asarray(s.coordinates, float) for s in model.surfaces},
        weights={s.name: np.asarray(s.weights, float) for s in model.surfaces},
    )
    for s in model.surfaces:
        _check_rigid_surface(s, se.recovery[s.name])
    efl = model_efl(model)
    if efl is None or not efl > 0:
        raise InputError(
            model.label("sensitivity"),
            efl,
            "a sensitivity whose image moves by +EFL per radian of a rigid rotation (EFL > 0)",
        )
    return ImportedSuperelement(model, se, C, np.asarray(model.outputs @ T), T, efl)
