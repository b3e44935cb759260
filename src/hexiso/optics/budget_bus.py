"""The paths of a budget's loads: from each source, through the bus, to the image motion.

A rigid bus (:class:`hexiso.response.bus.RigidBus`) or a flexible one
(:class:`FlexibleBus`: a :class:`hexiso.structure.bus.BusSuperelement` with the bus point
of every wrench source), the transfer of each load to the image motion, and the coupled
modes of each configuration on the bus (docs/theory.md, section 13).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from hexiso.core.frames import point_transport
from hexiso.disturbance.base import Source, wrench_map
from hexiso.errors import InputError
from hexiso.optics.jitter import JitterAnalysis
from hexiso.response.attitude import AttitudeControl, closed_loop_transfer
from hexiso.response.bus import (
    RigidBus,
    bus_acceleration,
    bus_state_space,
    carried_rigid_mass,
    with_apparent_mass_outputs,
)
from hexiso.response.condensed import CondensedPayload
from hexiso.response.solve import solve_batched, transmissibility
from hexiso.structure.bus import BusSuperelement
from hexiso.structure.coupled import CoupledModel

__all__ = [
    "TRANSFER_KEYS",
    "FlexibleBus",
    "Transfers",
    "configuration_modes",
    "input_map",
    "source_key",
    "transfer_function",
    "wrench_blocks",
]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]

Transfers = Callable[[Array], dict[str, dict[str, CArray]]]

#: The entries of a configuration's transfers besides the source names of a flexible bus
#: (:func:`transfer_function`): per unit base acceleration and per unit wrench at O_B. A
#: source named so would take the place of one (:func:`source_key`).
TRANSFER_KEYS: tuple[str, ...] = ("acceleration", "wrench")


@dataclass(frozen=True, eq=False)
class FlexibleBus:
    """A flexible bus (:class:`hexiso.response.bus.BusSuperelement`) with the point each
    wrench source acts at.

    Attributes
    ----------
    bus : BusSuperelement
    coordinates : (k, 3) ndarray
        The bus points' coordinates, m in {B} (the order of ``bus.points``).
    source_points : dict of str to str
        ``{source name: bus point name}``: every wrench source's point.
    """

    bus: BusSuperelement
    coordinates: Array
    source_points: dict[str, str]

    def block(self, source: Source) -> tuple[int, Array]:
        """The bus point's index and the (6, 6) map of the source's wrench (about its
        own point) to the wrench about the bus point."""
        name = self.source_points.get(source.name)
        if name is None or name not in self.bus.points:
            raise InputError(
                f"bus.points.{source.name}",
                name,
                "the bus point the source acts at: one of " + ", ".join(self.bus.points),
            )
        k = self.bus.points.index(name)
        return k, np.asarray(wrench_map(np.eye(3), source.point, self.coordinates[k]))


def wrench_blocks(
    bus: RigidBus | FlexibleBus | None, sources: Sequence[Source]
) -> dict[str, tuple[int, Array]]:
    """For a flexible bus, each wrench source's bus point and wrench map."""
    if not isinstance(bus, FlexibleBus):
        return {}
    return {s.name: bus.block(s) for s in sources if s.kind == "wrench"}


def transfer_function(
    analysis: JitterAnalysis,
    bus: RigidBus | FlexibleBus | None,
    blocks: Mapping[str, tuple[int, Array]],
    configurations: Sequence[str] | None = None,
    *,
    output: str = "los",
    payload: CondensedPayload | None = None,
    attitude: AttitudeControl | None = None,
    rows: Array | None = None,
) -> Transfers:
    """``f -> {configuration: {"acceleration": H_a, "wrench": H_W, source: H_W}}``, image
    motion (m) per unit base acceleration and per unit wrench at O_B, (N, 2, 6) each; with
    a flexible bus, per unit wrench of each wrench source (about its own point).
    ``configurations``: those of ``analysis`` to solve (all by default; ``fsm`` follows
    the configuration it works on). ``output="elongation"``: the six struts' elongation
    (m) instead of the image motion, (N, 6, 6) each, for the isolated configurations.
    ``payload``: the condensed payload (:class:`hexiso.response.condensed.CondensedPayload`)
    that solves the configurations it carries (the image motion); the others, and every
    configuration without it, go through :func:`hexiso.response.solve.transmissibility`.
    ``output="rows"``: the outputs ``rows @ x`` (p, 6 + n) of the telescope's coordinates
    ``x`` (e.g. its mirrors' Zernike terms), (N, p, 6) each, for every configuration but
    ``fsm`` (which corrects the line of sight only).
    ``attitude``: the attitude loop closed around a rigid bus
    (:func:`hexiso.response.attitude.closed_loop_transfer`) on the image motion per
    wrench; the transfer per base acceleration (a prescribed bus motion) is unchanged."""
    wanted = set(analysis.models if configurations is None else configurations)

    def transfers(f: Array) -> dict[str, dict[str, CArray]]:
        w2 = (2 * np.pi * f) ** 2
        out: dict[str, dict[str, CArray]] = {}
        for name, model in analysis.models.items():
            if name not in wanted and not (name == analysis.fsm_configuration and "fsm" in wanted):
                continue
            chosen = _outputs(model, output, rows)
            if chosen is None:
                continue
            model, base = chosen
            n = model.output_matrix.shape[0]
            # one solve: the outputs and the apparent mass Z (its last six rows)
            condensed = output == "los" and payload is not None and payload.matches(model)
            if condensed:
                V = payload.base_motion(model, f)  # type: ignore[union-attr]
            else:
                V = transmissibility(with_apparent_mass_outputs(model), f).values
            Ha = np.asarray(-(V[:, :n] - base) / w2[:, None, None])
            Z = np.asarray(V[:, n:])
            entry = {TRANSFER_KEYS[0]: Ha}
            if isinstance(bus, FlexibleBus):
                B = bus_acceleration(model, bus.bus, f, apparent=Z)
                for src, (k, G) in blocks.items():
                    entry[src] = np.asarray(Ha @ B[:, :, 6 * k : 6 * k + 6] @ G)
            elif isinstance(bus, RigidBus) and attitude is not None and output == "los":
                Y = bus_acceleration(model, bus, f, apparent=Z)
                entry[TRANSFER_KEYS[1]] = closed_loop_transfer(model, bus, attitude, f, Ha @ Y, Y)
            elif bus is not None and condensed:
                # H_W = H_a (M_b + Z)^-1: the transposed solve, two right-hand sides
                MZ = np.swapaxes(bus.mass_matrix()[None] + Z, 1, 2).astype(complex)
                HWt = solve_batched(MZ, np.swapaxes(Ha, 1, 2).astype(complex), f)
                entry[TRANSFER_KEYS[1]] = np.asarray(np.swapaxes(HWt, 1, 2))
            elif bus is not None:
                entry[TRANSFER_KEYS[1]] = np.asarray(
                    Ha @ bus_acceleration(model, bus, f, apparent=Z)
                )
            out[name] = entry
        on = analysis.fsm_configuration
        if analysis.fsm is not None and on in out and output == "los":
            # the FSM acts on the first isolated configuration's line of sight
            s = analysis.fsm.sensitivity(f)[:, None, None]
            out["fsm"] = {k: np.asarray(v * s) for k, v in out[on].items()}
            if on not in wanted:
                del out[on]
        return out

    return transfers


def _outputs(
    model: CoupledModel, output: str, rows: Array | None
) -> tuple[CoupledModel, Array | float] | None:
    """The model with the outputs of :func:`transfer_function` and the base term of its
    relative output (None: the model has none of that kind)."""
    if output == "elongation":  # delta = J x - J_B x_B (docs/theory.md, section 3)
        if model.strut_jacobian is None or model.base_jacobian is None:
            return None
        labels = [f"strut {i + 1}" for i in range(6)]
        return model.with_outputs(model.strut_jacobian, labels), model.base_jacobian
    if output == "rows":
        if rows is None:
            return None
        return model.with_outputs(rows, [f"row {i + 1}" for i in range(rows.shape[0])]), 0.0
    return model, 0.0


def source_key(source: Source, blocks: Mapping[str, tuple[int, Array]]) -> str:
    """The transfer entry of a source: its name on a flexible bus (``blocks``), else its
    kind (``"wrench"`` or ``"acceleration"``)."""
    return str(source.name) if source.name in blocks else str(source.kind)


def input_map(source: Source) -> Array:
    """(6, 6): the source's load at its point as the load at O_B: a wrench at r is moved
    to O_B (``M_O = M + r x F``); an acceleration at a point r of the rigid base is the
    base's twist carried there, ``a(r) = G(r) a(O_B)``, so ``a(O_B) = G(r)^-1 a(r)``."""
    point = np.asarray(source.point, float)
    if source.kind == "wrench":
        return np.asarray(wrench_map(np.eye(3), point, np.zeros(3)))
    return np.asarray(np.linalg.inv(point_transport(point)))


def _bus_modes(model: CoupledModel, bus: RigidBus) -> Array:
    """The elastic modes of a rigid bus carrying ``model``, Hz (free-free, the six
    rigid-body modes of the whole left out).

    Hard-mounted: the structure's free modes with the bus mass added at its boundary;
    isolated: the oscillating eigenvalues of the state space with the bus
    (:func:`hexiso.response.bus.bus_state_space`), ``|lambda| / 2 pi``.
    """
    if model.mount == "hard-mounted":
        M = np.array(model.mass, float)
        M[:6, :6] += bus.mass_matrix()
        lam = scipy.linalg.eigh(model.stiffness, M, eigvals_only=True)
        f = np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi)
        return np.asarray(np.sort(f)[6:])
    ev = np.linalg.eigvals(bus_state_space(model, bus).A)
    osc = ev[ev.imag > 1e-9 * np.maximum(np.abs(ev), 1e-300)]
    return np.asarray(np.sort(np.abs(osc)) / (2 * np.pi))


def _flexible_bus_modes(model: CoupledModel, bus: BusSuperelement) -> Array:
    """The bus's own elastic modes with the carried structure's rigid mass on its
    boundary, Hz (an estimate for the mode table: the carried structure's dynamics are
    left out)."""
    M = np.array(bus.mass, float)
    M[:6, :6] += carried_rigid_mass(model)
    lam = scipy.linalg.eigh(bus.stiffness, M, eigvals_only=True)
    f = np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi)
    own = np.sort(f)[6:]
    return np.asarray(np.unique(np.r_[own, model.natural_frequencies_hz()]))


def configuration_modes(
    analysis: JitterAnalysis, bus: RigidBus | FlexibleBus | None
) -> dict[str, Array]:
    """The coupled modes of each configuration (``fsm``: the first isolated one's), Hz: with a
    rigid bus, those of the bus, the isolator and the structure together."""
    if isinstance(bus, RigidBus):
        out = {n: _bus_modes(m, bus) for n, m in analysis.models.items()}
    elif isinstance(bus, FlexibleBus):
        out = {n: _flexible_bus_modes(m, bus.bus) for n, m in analysis.models.items()}
    else:
        out = {n: np.asarray(m.natural_frequencies_hz()) for n, m in analysis.models.items()}
    on = analysis.fsm_configuration
    if analysis.fsm is not None and on in out:
        out["fsm"] = out[on]
    return out
