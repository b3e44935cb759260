"""The integrated line-of-sight analysis of the note (sections V-VI, Fig. 5), and beyond.

:func:`build_jitter_analysis` couples a payload superelement (the Craig-Bampton telescope
or a rigid body) with isolator designs and the optics; :meth:`JitterAnalysis.run`
evaluates the note's load cases for every configuration (no isolator, each isolator,
and the optimal isolator with a fast steering mirror) as a modal sum, and
:meth:`JitterAnalysis.random` the RMS jitter for a base-acceleration PSD.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from hexiso.core.modal import DOF_NAMES
from hexiso.errors import InputError
from hexiso.isolator.model import Isolator
from hexiso.optics.coupled import (
    LineOfSight,
    OpticalSurface,
    line_of_sight,
    los_output_matrix,
    modal_damping_matrix,
    optic_vertices,
    surfaces_from_superelement,
)
from hexiso.optics.fsm import FastSteeringMirror
from hexiso.optics.loadcases import (
    DEFAULT_ANGULAR_ACCELERATION,
    LOAD_CASE_NAMES,
    frequency_grid,
    note_load_cases,
)
from hexiso.optics.sensitivity import (
    SENSITIVITY_COLUMNS,
    SENSITIVITY_ROWS,
    CassegrainOptics,
    first_order_sensitivity,
)
from hexiso.response import (
    BasePSD,
    FrequencyResponse,
    StateSpaceModel,
    random_response,
    state_space,
    transmissibility,
)
from hexiso.structure.coupled import CoupledModel
from hexiso.structure.superelement import Superelement
from hexiso.units import ARCSEC, MILLI_G

if TYPE_CHECKING:
    from hexiso.telescope.design import TelescopeDesign

__all__ = [
    "DEFAULT_REQUIREMENT_ARCSEC",
    "Isolator",
    "JitterAnalysis",
    "JitterSettings",
    "RandomJitter",
    "analysis_from_telescope",
    "build_jitter_analysis",
    "check_interface_fit",
    "jitter_analysis",
    "optic_vertices",
    "surfaces_from_superelement",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

#: The pointing-stability requirement quoted by the note (Hubble: 0.007 arcsec), arcsec.
DEFAULT_REQUIREMENT_ARCSEC = 0.007


@dataclass(frozen=True)
class JitterSettings:
    """Settings of the line-of-sight analysis (the ``[jitter]`` design-file section).

    Attributes
    ----------
    fmin_hz, fmax_hz : float
        Frequency range, Hz (note Table 3: 0.1 to 1000 Hz).
    points : int
        Log-spaced frequencies before the refinement around resonances.
    modal_damping : float
        Damping ratio of the telescope's fixed-interface modes (0.5 % by default).
    translational_acceleration : float
        m/s^2 (1 mg).
    angular_acceleration : float
        rad/s^2 (1e-6; docs/jitter.md, section "Load cases").
    strut_damping_ratio : float
        Damping ratio given to the lowest mode of an isolator design whose struts have
        no damping (the note gives none for its designs), see
        :meth:`hexiso.io.config.DesignFile.isolator`.
    fsm_bandwidth_hz : float or None
        Fast-steering-mirror loop bandwidth, Hz; None for no FSM curve.
    requirement_arcsec : float
        RMS jitter requirement, arcsec.
    cases : tuple of str
        Load cases, from tx ty tz rx ry rz.
    """

    fmin_hz: float = 0.1
    fmax_hz: float = 1000.0
    points: int = 2000
    modal_damping: float = 0.005
    translational_acceleration: float = MILLI_G
    angular_acceleration: float = DEFAULT_ANGULAR_ACCELERATION
    strut_damping_ratio: float = 0.05
    fsm_bandwidth_hz: float | None = 5.0
    requirement_arcsec: float = DEFAULT_REQUIREMENT_ARCSEC
    cases: tuple[str, ...] = LOAD_CASE_NAMES

    def __post_init__(self) -> None:
        if not (np.isfinite(self.requirement_arcsec) and self.requirement_arcsec > 0):
            raise InputError("jitter.requirement_arcsec", self.requirement_arcsec, "a number > 0")
        for c in self.cases:
            if c not in LOAD_CASE_NAMES:
                raise InputError("jitter.cases", c, "load cases from " + ", ".join(LOAD_CASE_NAMES))
        if self.fsm_bandwidth_hz is not None:
            FastSteeringMirror(self.fsm_bandwidth_hz)
        note_load_cases(self.translational_acceleration, self.angular_acceleration)
        modal_damping_matrix(0, [], self.modal_damping)
        if not (np.isfinite(self.strut_damping_ratio) and 0 <= self.strut_damping_ratio < 1):
            raise InputError(
                "jitter.strut_damping_ratio", self.strut_damping_ratio, "a damping ratio in [0, 1)"
            )


@dataclass(frozen=True, eq=False)
class RandomJitter:
    """RMS line of sight for a base-acceleration PSD, per configuration.

    Attributes
    ----------
    frequencies_hz : (N,) ndarray
    los_psd : mapping
        ``{configuration: (N,) LOS PSD, arcsec^2/Hz}`` (dx and dy combined).
    cumulative_rms_arcsec : mapping
        ``{configuration: (N,)}`` RMS accumulated from the lowest frequency, arcsec.
    rms_arcsec : mapping
        ``{configuration: float}``.
    requirement_arcsec : float
    grids : mapping
        ``{configuration: (M,) Hz}`` of the configurations on a grid of their own (the
        hard mount's, :meth:`JitterAnalysis.frequencies_of`).
    """

    frequencies_hz: Array
    los_psd: Mapping[str, Array]
    cumulative_rms_arcsec: Mapping[str, Array]
    rms_arcsec: Mapping[str, float]
    requirement_arcsec: float
    grids: Mapping[str, Array] = field(default_factory=dict)

    def meets(self, configuration: str) -> bool:
        """Whether the configuration's RMS meets the requirement."""
        return self.rms_arcsec[configuration] <= self.requirement_arcsec

    def as_dict(self, *, curves: bool = False) -> dict[str, Any]:
        """JSON-ready results (arcsec)."""
        out: dict[str, Any] = {
            "rms_arcsec": dict(self.rms_arcsec),
            "requirement_arcsec": self.requirement_arcsec,
            "meets_requirement": {k: self.meets(k) for k in self.rms_arcsec},
        }
        if curves:
            out["frequencies_hz"] = self.frequencies_hz.tolist()
            out["cumulative_rms_arcsec"] = {
                k: v.tolist() for k, v in self.cumulative_rms_arcsec.items()
            }
            out["frequencies_hz_of"] = {k: v.tolist() for k, v in self.grids.items()}
        return out


@dataclass(frozen=True, eq=False)
class JitterAnalysis:
    """The coupled models of every configuration, ready to evaluate.

    Attributes
    ----------
    models : mapping
        ``{"none": hard-mounted, name: isolated, ...}`` coupled models, outputs dx, dy
        (m).
    isolators : mapping
        The isolator designs by configuration name.
    sensitivity : (2, 6 k) ndarray
        L_img (note Eq. 19), rows dx dy, columns optic x (Tx..Rz): m1/m2/detector for
        the built-in telescope (k = 3).
    efl : float
        m.
    settings : JitterSettings
    telescope_modes_hz : (n,) ndarray
        The payload's fixed-interface modes (empty for a rigid payload).
    fsm : FastSteeringMirror or None
    sensitivity_columns : tuple of str
        The column labels of ``sensitivity`` (optic.DOF).
    cutoff_hz : float
        The payload superelement's modal cut-off, Hz: the model is valid below it (0:
        none stated).
    """

    models: Mapping[str, CoupledModel]
    isolators: Mapping[str, Isolator]
    sensitivity: Array
    efl: float
    settings: JitterSettings
    telescope_modes_hz: Array = field(default_factory=lambda: np.zeros(0))
    fsm: FastSteeringMirror | None = None
    sensitivity_columns: tuple[str, ...] = SENSITIVITY_COLUMNS
    cutoff_hz: float = 0.0

    @property
    def fsm_configuration(self) -> str | None:
        """The isolated configuration the fast steering mirror works on: the first one
        (the design the verdict is about); None without isolator."""
        return next(iter(self.isolators), None)

    def isolator_modes_hz(self, configuration: str) -> Array:
        """Undamped modes of an isolated configuration (static strut stiffness), Hz."""
        model = self.models[configuration]
        if model.mount != "isolated":
            raise InputError("configuration", configuration, "an isolated configuration")
        return model.natural_frequencies_hz()

    def resonances_hz(self) -> Array:
        """Every resonance of every configuration inside the frequency range, Hz."""
        f = [self.telescope_modes_hz]
        for name, model in self.models.items():
            if model.mount == "isolated":
                f.append(self.isolator_modes_hz(name))
        allf = np.concatenate(f) if f else np.zeros(0)
        s = self.settings
        return np.unique(allf[(allf >= s.fmin_hz) & (allf <= s.fmax_hz)])

    def frequencies(self) -> Array:
        """The log grid refined around :meth:`resonances_hz`, Hz."""
        s = self.settings
        return frequency_grid(s.fmin_hz, s.fmax_hz, s.points, self.resonances_hz(), s.modal_damping)

    def frequencies_of(self, configuration: str) -> Array:
        """The log grid refined around the telescope's own modes and, for an isolated
        configuration (``fsm``: the one it works on), its isolator's, Hz: a configuration's
        grid, so that its results depend on no other configuration compared."""
        s, on = self.settings, self.fsm_configuration
        name = on if configuration == "fsm" and on is not None else configuration
        own: list[Array] = []
        if self.models[name].mount == "isolated":
            own.append(self.isolator_modes_hz(name))
        fm = np.concatenate([self.telescope_modes_hz, *own])
        res = np.unique(fm[(fm >= s.fmin_hz) & (fm <= s.fmax_hz)])
        return frequency_grid(s.fmin_hz, s.fmax_hz, s.points, res, s.modal_damping)

    def transmissibilities(self, frequencies_hz: ArrayLike) -> dict[str, FrequencyResponse]:
        """Image motion (m) per unit base displacement or rotation at O_B, (N, 2, 6) each.

        The ``fsm`` configuration is the first isolated one (:attr:`fsm_configuration`)
        times the mirror's sensitivity.
        """
        f = np.asarray(frequencies_hz, float)
        out = {name: transmissibility(model, f) for name, model in self.models.items()}
        on = self.fsm_configuration
        if self.fsm is not None and on is not None:
            opt = out[on]
            out["fsm"] = replace(
                opt,
                values=np.asarray(opt.values * self.fsm.sensitivity(f)[:, None, None]),
                description={**opt.description, "configuration": "fsm"},
                evaluator=None,
            )
        return out

    def _responses(
        self, f: Array, responses: Mapping[str, FrequencyResponse] | None
    ) -> Mapping[str, FrequencyResponse]:
        """:meth:`transmissibilities` at ``f``, or ``responses`` when given (checked to be
        on the same grid)."""
        if responses is None:
            return self.transmissibilities(f)
        for name, T in responses.items():
            if not np.array_equal(T.frequencies_hz, f):
                raise InputError(f"responses[{name!r}]", "another grid", "the frequencies given")
        return responses

    def run(
        self,
        frequencies_hz: ArrayLike | None = None,
        *,
        responses: Mapping[str, FrequencyResponse] | None = None,
    ) -> LineOfSight:
        """The line of sight of the load cases for every configuration.

        ``responses``: :meth:`transmissibilities` at ``frequencies_hz`` when already
        computed (one solve for the line of sight and every RMS).
        """
        f = self.frequencies() if frequencies_hz is None else np.asarray(frequencies_hz, float)
        s = self.settings
        cases = note_load_cases(s.translational_acceleration, s.angular_acceleration, s.cases)
        return line_of_sight(f, self._responses(f, responses), cases, self.efl)

    def random(
        self,
        psd: BasePSD,
        frequencies_hz: ArrayLike | None = None,
        *,
        responses: Mapping[str, FrequencyResponse] | None = None,
        hard_mount_grid: bool = False,
    ) -> RandomJitter:
        """RMS line of sight for uncorrelated base accelerations of PSD ``psd``.

        ``responses`` as for :meth:`run`. ``hard_mount_grid``: the hard-mounted
        configuration on its own grid (:meth:`frequencies_of`), so that its RMS
        depends on no isolator compared.

        Raises
        ------
        InputError
            When the PSD table does not cover the analysis range.
        """
        s = self.settings
        psd.require_covers(s.fmin_hz, s.fmax_hz)
        f = self.frequencies() if frequencies_hz is None else np.asarray(frequencies_hz, float)
        psd_out: dict[str, Array] = {}
        cum: dict[str, Array] = {}
        rms: dict[str, float] = {}
        solved = dict(self._responses(f, responses))
        grids: dict[str, Array] = {}
        if hard_mount_grid and "none" in self.models:
            grids["none"] = self.frequencies_of("none")
            solved["none"] = transmissibility(self.models["none"], grids["none"])
        scale = 1.0 / (self.efl * ARCSEC)
        for name, T in solved.items():
            # Image motion per unit base acceleration: displacement = -a / omega^2.
            w2 = (2 * np.pi * T.frequencies_hz) ** 2
            H = replace(T, values=-T.values / w2[:, None, None], evaluator=None)
            rr = random_response(H, psd)
            psd_out[name] = rr.output_psd.sum(axis=1) * scale**2
            cum[name] = np.sqrt(np.sum(rr.cumulative_rms**2, axis=1)) * scale
            rms[name] = float(cum[name][-1])
        return RandomJitter(f, psd_out, cum, rms, s.requirement_arcsec, grids)

    def strut_stroke_m(
        self,
        configuration: str,
        frequencies_hz: ArrayLike | None = None,
        *,
        demand: str | None = None,
    ) -> dict[str, float]:
        """The stroke each of the note's load cases asks of the struts: ``{case: peak
        elongation amplitude}``, m (:func:`hexiso.optics.stroke.load_case_stroke`, with
        its ``demand``; the stroke under a budget's sources:
        :func:`hexiso.optics.budget_stroke.budget_stroke`)."""
        from hexiso.optics.stroke import load_case_stroke

        model = self.models[configuration]
        if model.mount != "isolated":
            raise InputError("configuration", configuration, "an isolated configuration")
        f = self.frequencies() if frequencies_hz is None else np.asarray(frequencies_hz, float)
        s = self.settings
        cases = note_load_cases(s.translational_acceleration, s.angular_acceleration, s.cases)
        return load_case_stroke(model, f, cases, demand=demand)

    def state_space(self, configuration: str = "optimal") -> StateSpaceModel:
        """The coupled model as a state-space system: 6 base accelerations (m/s^2, rad/s^2)
        in; image motion dx, dy (m) and the platform twist at O_P (m, rad) out."""
        model = self.models[configuration]
        if model.mount != "isolated":
            raise InputError("configuration", configuration, "an isolated configuration")
        platform = np.zeros((6, model.n_dof))
        platform[:, :6] = np.eye(6)
        full = model.with_outputs(
            np.vstack([model.output_matrix, platform]),
            (*model.output_labels, *(f"platform_{d}" for d in DOF_NAMES)),
        )
        return state_space(full, "displacement")

    def sensitivity_dict(self) -> dict[str, Any]:
        """L_img with its row and column labels and units, JSON-ready."""
        return {
            "matrix": self.sensitivity.tolist(),
            "rows": list(SENSITIVITY_ROWS),
            "columns": list(self.sensitivity_columns),
            "units": "m of image motion per m (T) or per rad (R) of optic motion",
        }


def build_jitter_analysis(
    payload: Superelement,
    surfaces: Sequence[OpticalSurface],
    optics: CassegrainOptics,
    isolators: Mapping[str, Isolator],
    settings: JitterSettings | None = None,
    *,
    hard_mount_height_m: float | None = None,
) -> JitterAnalysis:
    """Couple a payload superelement with isolators and the optics.

    Parameters
    ----------
    payload : Superelement
        The telescope's Craig-Bampton reduction, or a rigid payload
        (:meth:`Superelement.from_rigid`); the boundary is the platform twist at O_P.
        Its fixed-interface modes get the modal damping of the settings, and the
        analysis refuses frequencies above half its modal cut-off (when it has one),
        where the truncated modes make the reduced model inaccurate.
    surfaces : sequence of OpticalSurface
        m1, m2, detector.
    optics : CassegrainOptics
        For L_img and the EFL.
    isolators : mapping
        ``{configuration: Isolator}`` (the note: "optimal" and "cubic"); their strut
        models are used unchanged.
    settings : JitterSettings, optional
    hard_mount_height_m : float, optional
        The hard mount's height, m (:func:`jitter_analysis`).

    Returns
    -------
    JitterAnalysis
    """
    L = first_order_sensitivity(optics)
    R = los_output_matrix(surfaces, L)
    return jitter_analysis(
        payload, R, L, optics.efl, isolators, settings, hard_mount_height_m=hard_mount_height_m
    )


def jitter_analysis(
    payload: Superelement,
    output_matrix: ArrayLike,
    sensitivity: ArrayLike,
    efl: float,
    isolators: Mapping[str, Isolator],
    settings: JitterSettings | None = None,
    *,
    damping: ArrayLike | None = None,
    sensitivity_columns: Sequence[str] = SENSITIVITY_COLUMNS,
    hard_mount_height_m: float | None = None,
) -> JitterAnalysis:
    """Couple a payload superelement whose image motion is known with isolators.

    :func:`build_jitter_analysis` computes the image motion from the optical surfaces;
    an imported superelement (:func:`hexiso.optics.imported.analysis_from_imported`)
    brings it with the file.

    Parameters
    ----------
    payload : Superelement
        Boundary DOF (the platform twist at O_P) first; the analysis refuses frequencies
        above half its modal cut-off (when it has one).
    output_matrix : (2, 6 + n_modes) array_like
        Image motion dx, dy (m) per superelement coordinate.
    sensitivity : (2, 6 k) array_like
        L_img, for the reports.
    efl : float
        Effective focal length, m (line of sight = image motion / EFL).
    isolators : mapping
        ``{configuration: Isolator}``; their strut models are used unchanged.
    settings : JitterSettings, optional
    damping : (6 + n_modes, 6 + n_modes) array_like, optional
        The payload's own damping; by default the settings' modal damping on its
        fixed-interface modes (:func:`~hexiso.optics.coupled.modal_damping_matrix`).
    sensitivity_columns : sequence of str
        The 6 k column labels of ``sensitivity`` (optic.DOF).
    hard_mount_height_m : float, optional
        Height of O_P above O_B of the hard-mounted configuration ``"none"``, m (the rule:
        :func:`hexiso.services.isolators.hard_mount`); None: the first isolator's height.

    Returns
    -------
    JitterAnalysis
    """
    s = settings or JitterSettings()
    cutoff_hz = payload.cutoff_hz
    if cutoff_hz > 0 and s.fmax_hz > 0.5 * cutoff_hz:
        raise InputError(
            "jitter.fmax_hz",
            s.fmax_hz,
            f"at most half the superelement's modal cut-off ({0.5 * cutoff_hz:g} Hz); raise the "
            "cut-off or lower fmax",
        )
    fm = np.asarray(payload.modal_frequencies_hz, float)
    C = modal_damping_matrix(6, fm, s.modal_damping) if damping is None else damping
    L = np.asarray(sensitivity, float)
    if len(sensitivity_columns) != L.shape[1]:
        raise InputError("sensitivity_columns", len(sensitivity_columns), f"{L.shape[1]} labels")
    R = np.asarray(output_matrix, float)
    labels = ("dx", "dy")
    height = _hard_mount_height(isolators, hard_mount_height_m)
    models = {
        "none": CoupledModel.hard_mounted(
            payload, R, offset=height, damping=C, output_labels=labels
        )
    }
    for name, iso in isolators.items():
        if name in ("none", "fsm"):
            raise InputError("configuration", name, "a name other than 'none' and 'fsm'")
        models[name] = CoupledModel.isolated(payload, iso, R, damping=C, output_labels=labels)
    fsm = FastSteeringMirror(s.fsm_bandwidth_hz) if s.fsm_bandwidth_hz else None
    columns = tuple(sensitivity_columns)
    return JitterAnalysis(models, dict(isolators), L, float(efl), s, fm, fsm, columns, cutoff_hz)


def _hard_mount_height(isolators: Mapping[str, Isolator], height: float | None) -> float:
    """The hard mount's height of O_P above O_B, m: ``height``, or the first isolator's."""
    if height is None:
        return float(next(iter(isolators.values())).hexapod.height) if isolators else 0.0
    if not (np.isfinite(height) and height >= 0):
        raise InputError("hard_mount_height_m", height, "a height >= 0 m of O_P above O_B")
    return float(height)


def check_interface_fit(
    isolators: Mapping[str, Isolator], telescope_design: TelescopeDesign
) -> None:
    """Refuse an isolator whose payload joints do not land on the telescope's interface.

    The payload joints must lie on the support ring's bottom face, between its inner and
    outer radius (``ring_inner_radius``, ``ring_outer_radius`` of the telescope design).
    """
    lo = float(telescope_design.ring_inner_radius)
    hi = float(telescope_design.ring_outer_radius)
    for name, iso in isolators.items():
        p = iso.hexapod.payload_joints
        r = np.hypot(p[:, 0], p[:, 1])
        if np.any(r < lo - 1e-9) or np.any(r > hi + 1e-9) or np.any(np.abs(p[:, 2]) > 1e-9):
            outside = np.maximum(lo - r, r - hi)  # > 0 outside the ring
            raise InputError(
                f"{name}.hexapod.payload_radius",
                round(float(r[int(np.argmax(outside))]), 6),
                f"payload joints on the telescope interface ring: radius {lo * 1e3:g} to "
                f"{hi * 1e3:g} mm in the plane z = 0 of {{P}}",
            )


def analysis_from_telescope(
    telescope_design: TelescopeDesign,
    superelement: Superelement,
    isolators: Mapping[str, Isolator],
    settings: JitterSettings | None = None,
    *,
    hard_mount_height_m: float | None = None,
) -> JitterAnalysis:
    """The jitter analysis of the built-in telescope (or a rigid payload with its optics).

    Parameters
    ----------
    telescope_design : hexiso.telescope.TelescopeDesign
        For the vertices of M1, M2 and the focal plane (in {P}), the prescription and the
        interface ring.
    superelement : hexiso.structure.superelement.Superelement
        Its Craig-Bampton reduction, with node sets ``m1_surface``, ``m2_surface`` and
        ``detector``.
    isolators : mapping
        ``{configuration: Isolator}``.
    settings : JitterSettings, optional
    hard_mount_height_m : float, optional
        The hard mount's height, m (:func:`jitter_analysis`).
    """
    check_interface_fit(isolators, telescope_design)
    d = telescope_design
    surfaces = surfaces_from_superelement(superelement, optic_vertices(d))
    optics = CassegrainOptics.from_prescription(d.prescription)
    return build_jitter_analysis(
        superelement, surfaces, optics, isolators, settings, hard_mount_height_m=hard_mount_height_m
    )
