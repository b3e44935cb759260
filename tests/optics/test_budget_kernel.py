"""The budget through the kernel (the condensed telescope and the sources' spectra kept
across designs: optics/budget_kernel.py, response/condensed.py) against the reference
path (``jitter_budget(..., method="reference")``: every configuration through the general
solve of ``transmissibility``, every spectrum afresh). They must agree to 1e-9 relative
on random designs, every source kind, a rigid and a flexible bus, one kernel kept over
all the designs as a Monte Carlo keeps it.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from hexiso.core.geometry import Hexapod
from hexiso.core.struts import DStrut, Hysteretic, SpringDamper
from hexiso.disturbance import MeasuredSpectrum
from hexiso.io.budget import read_budget_inputs, read_bus
from hexiso.io.superelement import read_superelement_file, write_superelement_file
from hexiso.isolator.model import Isolator
from hexiso.optics.budget import jitter_budget
from hexiso.optics.budget_kernel import BudgetKernel
from hexiso.optics.imported import analysis_from_imported
from hexiso.optics.jitter import JitterSettings
from hexiso.response.bus import RigidBus, with_apparent_mass_outputs
from hexiso.response.condensed import CondensedPayload
from hexiso.response.solve import transmissibility
from superelement_models import bench_reduced_model

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "budget"
RTOL = 1e-9  # the kernel's stated accuracy (docs/jitter.md, "The budget kernel")
SETTINGS = JitterSettings(points=300, fmin_hz=0.5, fmax_hz=500.0, fsm_bandwidth_hz=5.0)
BUS = RigidBus(300.0, [0.0, 0.0, -0.5], [60.0, 60.0, 45.0])  # docs/disturbances.md default


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    path = tmp_path_factory.mktemp("kernel") / "bench.h5"
    write_superelement_file(path, bench_reduced_model())
    return read_superelement_file(path)


@pytest.fixture(scope="module")
def example_sources():
    """The default study's wheels, cryocooler and measured base spectrum."""
    sections = tomllib.loads((EXAMPLE / "budget.toml").read_text())
    return read_budget_inputs(sections, EXAMPLE, SETTINGS)


@pytest.fixture(scope="module")
def flexible_bus(tmp_path_factory):
    """The default bus's rigid body plus a 40 Hz appendage on its x translation, with
    the point P at (0.2, 0.1, -0.3) m for the wheels and the cryocooler."""
    from hexiso.core.frames import point_transport
    from hexiso.structure.reduced import ReducedModel

    folder = tmp_path_factory.mktemp("bus")
    n = 7
    M = np.zeros((n, n))
    M[:6, :6] = BUS.mass_matrix()
    M[6, 6] = 1.0
    M[0, 6] = M[6, 0] = 3.0
    K = np.zeros((n, n))
    K[6, 6] = (2 * np.pi * 40.0) ** 2
    point = np.array([0.2, 0.1, -0.3])
    rows = np.zeros((6, n))
    rows[:, :6] = point_transport(point)
    model = ReducedModel(
        stiffness=K,
        mass=M,
        outputs=rows,
        optics=("P",),
        sensitivity=np.zeros((2, 6)),
        modal_damping=0.01,
        reference_points=point[None, :],
        efl=1.0,
    )
    path = write_superelement_file(folder / "bus.h5", model)
    points = {"wheels": "P", "cooler": "P", "bus wrench": "P"}
    return read_bus({"superelement": str(path), "points": points}, folder)


def _measured_wrench() -> MeasuredSpectrum:
    """A measured wrench spectrum at P, coloured and correlated between components."""
    f = np.geomspace(0.5, 500.0, 80)
    shape = 1.0 / (1.0 + (f / 30.0) ** 2)
    S = np.zeros((f.size, 6, 6), complex)
    diag = np.array([1e-4, 2e-4, 5e-5, 1e-5, 3e-5, 2e-5])  # N^2/Hz and (N m)^2/Hz
    S[:, np.arange(6), np.arange(6)] = shape[:, None] * diag
    S[:, 0, 4] = 0.5j * np.sqrt(diag[0] * diag[4]) * shape
    S[:, 4, 0] = np.conj(S[:, 0, 4])
    point = np.array([0.2, 0.1, -0.3])
    return MeasuredSpectrum("bus wrench", f, S, point, kind="wrench", location="bus")


def _design(rng: np.random.Generator, strut: str = "spring-damper") -> Isolator:
    """A random hexapod within physical ranges: R_P, R_B 0.12 to 0.25 m, phi, theta 5 to
    100 deg, H 0.08 to 0.25 m, k 300 to 5000 N/m, c 0.5 to 20 N s/m."""
    rp, rb = rng.uniform(0.12, 0.25, 2)
    phi, theta = rng.uniform(5.0, 100.0, 2)
    h = rng.uniform(0.08, 0.25)
    k, c = rng.uniform(300.0, 5000.0), rng.uniform(0.5, 20.0)
    hexapod = Hexapod.symmetric(rp, rb, phi, theta, h)
    if strut == "d-strut":
        struts = DStrut(k, 2.0 * k, c)
    elif strut == "hysteretic":
        struts = Hysteretic(k, 0.05)
    else:
        struts = SpringDamper(k, c)
    return Isolator(hexapod, struts)


def _close(a, b, what: str) -> None:
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(float(np.max(np.abs(b))), 1e-300) if b.size else 1.0
    assert a.shape == b.shape, what
    assert np.max(np.abs(a - b), initial=0.0) <= RTOL * scale, what


def _same_budget(kernel, today) -> None:  # the kernel's budget, the reference's
    np.testing.assert_array_equal(kernel.frequencies_hz, today.frequencies_hz)
    assert kernel.configurations == today.configurations
    for c in today.configurations:
        np.testing.assert_array_equal(kernel.frequencies(c), today.frequencies(c))
        _close(kernel.modes_hz[c], today.modes_hz[c], f"{c} modes")
        for name, s in today.sources[c].items():
            t = kernel.sources[c][name]
            _close(t.psd, s.psd, f"{c} {name} psd")
            _close(t.rms_arcsec, s.rms_arcsec, f"{c} {name} rms")
            assert (t.sweep is None) == (s.sweep is None)
            if s.sweep is not None:
                _close(t.sweep.line_rms_arcsec, s.sweep.line_rms_arcsec, f"{c} {name} lines")
                assert t.sweep.worst == s.sweep.worst, (c, name)
                np.testing.assert_equal(t.sweep.mode_hz, s.sweep.mode_hz)
        ks, ts = kernel.summary(c), today.summary(c)
        _close(ks["worst_los_arcsec"], ts["worst_los_arcsec"], f"{c} worst")
        _close(ks["drift_arcsec"], ts["drift_arcsec"], f"{c} drift")
        _close(ks["jitter_arcsec"], ts["jitter_arcsec"], f"{c} jitter")
        _close(
            [m["share"] for m in ks["mode_shares"]],
            [m["share"] for m in ts["mode_shares"]],
            f"{c} mode shares",
        )
    assert kernel.left_out == today.left_out


@pytest.mark.parametrize("bus_kind", ["rigid", "flexible"])
def test_the_kernel_equals_the_reference_budget_on_random_designs(
    imported, example_sources, flexible_bus, bus_kind
) -> None:
    rng = np.random.default_rng(20261224 if bus_kind == "rigid" else 7)
    bus = BUS if bus_kind == "rigid" else flexible_bus
    # wheels and cryocooler (wrenches), a measured base spectrum, a measured wrench
    sources = (*example_sources.sources, _measured_wrench())
    cfg = example_sources.settings
    kernel = BudgetKernel()  # one for all the designs, as a Monte Carlo keeps it
    for _ in range(25):
        analysis = analysis_from_imported(imported, {"d": _design(rng)}, SETTINGS)
        mine = jitter_budget(analysis, sources, bus, cfg, kernel=kernel)
        ref = jitter_budget(analysis, sources, bus, cfg, method="reference")
        _same_budget(mine, ref)
    assert kernel.payload is not None  # the designs went through the condensed telescope


def test_the_kernel_keeps_only_what_no_design_changes(imported, example_sources) -> None:
    # the tables hold the frequencies every design is solved at: they do not grow with
    # the designs (a Monte Carlo of thousands of samples keeps one kernel)
    rng = np.random.default_rng(8)
    sources, cfg = example_sources.sources, example_sources.settings
    kernel = BudgetKernel()
    sizes = []
    for _ in range(3):
        analysis = analysis_from_imported(imported, {"d": _design(rng)}, SETTINGS)
        jitter_budget(analysis, sources, BUS, cfg, kernel=kernel)
        assert kernel.payload is not None
        sizes.append(kernel.payload.remembered)
    assert sizes[0] > 1000 and sizes == [sizes[0]] * 3


@pytest.mark.parametrize("strut", ["d-strut", "hysteretic"])
def test_frequency_dependent_struts_are_condensed_too(
    imported, example_sources, flexible_bus, strut
) -> None:
    # the condensed solve takes any strut law by its impedance (on the flexible bus for
    # the hysteretic law: the rigid bus's coupled modes come from a state space it lacks)
    bus = BUS if strut == "d-strut" else flexible_bus
    rng = np.random.default_rng(3)
    sources, cfg = example_sources.sources, example_sources.settings
    kernel = BudgetKernel()
    for _ in range(3):
        analysis = analysis_from_imported(imported, {"d": _design(rng, strut)}, SETTINGS)
        mine = jitter_budget(analysis, sources, bus, cfg, kernel=kernel)
        _same_budget(mine, jitter_budget(analysis, sources, bus, cfg, method="reference"))


def test_the_condensed_solve_equals_the_general_one_at_any_frequency(imported) -> None:
    rng = np.random.default_rng(11)
    f = np.r_[0.0, np.geomspace(0.01, 3000.0, 400)]  # beyond the band, and 0 Hz
    payload = None
    for strut in ("spring-damper", "d-strut", "hysteretic"):
        analysis = analysis_from_imported(imported, {"d": _design(rng, strut)}, SETTINGS)
        model = analysis.models["d"]
        payload = payload or CondensedPayload(model)
        payload.remember(f[::3])  # some frequencies from the table, the others computed
        mine = payload.base_motion(model, f)
        ref = transmissibility(with_apparent_mass_outputs(model), f).values
        scale = np.max(np.abs(ref), axis=(1, 2))[:, None, None]
        assert np.all(np.abs(mine - ref) <= RTOL * scale), strut


def test_the_condensed_payload_refuses_another_telescope(imported) -> None:
    from dataclasses import replace

    from hexiso.errors import InputError

    rng = np.random.default_rng(2)
    analysis = analysis_from_imported(imported, {"d": _design(rng)}, SETTINGS)
    model = analysis.models["d"]
    payload = CondensedPayload(model)
    K = np.array(model.stiffness)
    K[7, 7] *= 1.01  # one mode moved
    other = replace(model, stiffness=K)
    assert payload.matches(model) and not payload.matches(other)
    with pytest.raises(InputError, match="the payload this one was built on"):
        payload.base_motion(other, [1.0])
    assert not CondensedPayload.applies(analysis.models["none"])  # the hard mount


def test_a_one_configuration_analysis_gives_the_reference_budget(imported, example_sources) -> None:
    # what a Monte Carlo of the budget evaluates: one isolated configuration, no hard
    # mount and no FSM (its grid is then the grid of the whole budget)
    from dataclasses import replace

    rng = np.random.default_rng(5)
    sources, cfg = example_sources.sources, example_sources.settings
    kernel = BudgetKernel()
    for _ in range(3):
        full = analysis_from_imported(imported, {"d": _design(rng)}, SETTINGS)
        one = replace(full, models={"d": full.models["d"]}, fsm=None)
        mine = jitter_budget(one, sources, BUS, cfg, kernel=kernel)
        assert mine.configurations == ("d",)
        _same_budget(mine, jitter_budget(one, sources, BUS, cfg, method="reference"))


def test_a_pickled_kernel_travels_empty(imported, example_sources) -> None:
    import pickle

    rng = np.random.default_rng(4)
    analysis = analysis_from_imported(imported, {"d": _design(rng)}, SETTINGS)
    sources, cfg = example_sources.sources, example_sources.settings
    kernel = BudgetKernel()
    first = jitter_budget(analysis, sources, BUS, cfg, kernel=kernel)
    assert kernel.payload is not None
    copy = pickle.loads(pickle.dumps(kernel))
    assert copy.payload is None  # its tables are filled again where it runs
    _same_budget(jitter_budget(analysis, sources, BUS, cfg, kernel=copy), first)
