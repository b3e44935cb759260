"""Fuzz test of the newer commands on their mutated examples.

The examples of ``hexiso budget`` (``examples/budget/budget.toml``), ``hexiso
montecarlo`` (``examples/montecarlo/tolerances.toml``), ``hexiso superelement convert``
(the layout file of tests/superelement_models.py over its OP4 model; the file it writes
then goes through ``superelement check``) and ``hexiso telescope --tune``
(``examples/tuning/note.toml``) are parsed, mutated once (tests/fuzzing.py: a value of
another type, an extreme or slightly changed number, a list of the wrong length, a
deleted, unknown or misspelt key or section; and here a source name replaced by a
reserved word or by another source's name) and run in-process. Each case must end as in
tests/test_fuzz.py (exit 0 with strict JSON and no unexplained null, or exit 2 with one
line naming the mutated key; no exception, no warning), and besides:

* a mutation that must be refused is refused (exit 2): a source name that is reserved
  (:data:`hexiso.optics.budget.RESERVED_SOURCE_NAMES`) or already taken, and any
  number replaced by 1e300 (every number of these files is bounded: docs/user-guide.md);
* ``telescope --tune`` may also exit 1 when its targets are not all met (the JSON says
  ``"all_within": false``).

To stay fast the runs are small: the budget on the reduced bench (``--superelement``,
``--points 150``) instead of the built-in telescope, the Monte Carlo with 64 samples,
the fit at a 1000 mm mesh with two solver evaluations, two of the example's mass
parameters and two of its modes. ``HEXISO_FUZZ_EXAMPLES`` scales the number of cases.
Every example of the reliability review the fuzz grew from is an explicit case
(:data:`REVIEW_CASES`).
"""

from __future__ import annotations

import os
import shutil
import sys
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzing import Mutation, Outcome, dump, entries, mutations, problems, run_cli
from hexiso.disturbance import WHEELS_NAME
from hexiso.optics.budget import RESERVED_SOURCE_NAMES
from superelement_models import (
    LAYOUT,
    PRESCRIPTION_MM,
    bench_model,
    bench_reduced_model,
    to_mm_t_s,
)

op4 = pytest.importorskip("pyyeti.nastran.op4", reason="the nastran extra (pyyeti)")

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
R = "replace"
#: A number beyond every bound of these files.
HUGE = 1e300

#: Hypothesis cases per run (scaled by HEXISO_FUZZ_EXAMPLES against test_fuzz's 500).
N_EXAMPLES = max(20, int(os.environ.get("HEXISO_FUZZ_EXAMPLES", 500)) * 3 // 10)


def _load(path: Path) -> dict[str, Any]:
    return tomllib.loads(path.read_text(encoding="utf-8"))


def _montecarlo_doc() -> dict[str, Any]:
    doc = _load(EXAMPLES / "montecarlo" / "tolerances.toml")
    doc["uncertainty"] |= {"samples": 64, "chunk_size": 64}
    return doc


def _targets_doc() -> dict[str, Any]:
    doc = _load(EXAMPLES / "tuning" / "note.toml")
    doc["tune"] |= {"mesh_size_mm": 1000, "max_iterations": 2}
    masses = ("electronics_box_mass_kg", "thermal_hardware_mass_kg")
    doc["tune"]["parameters"] = {k: doc["tune"]["parameters"][k] for k in masses}
    doc["tune"]["modes"] = doc["tune"]["modes"][:2]
    return doc


@dataclass(frozen=True)
class Base:
    """A command's example: its parsed document and how a case of it runs."""

    name: str
    doc: dict[str, Any]
    #: (mutated file, folder of the case, shared files) -> the outcomes to judge
    run: Callable[[Path, Path, Path], list[Outcome]]


def _budget(path: Path, folder: Path, shared: Path) -> list[Outcome]:
    shutil.copy(EXAMPLES / "budget" / "base_acceleration.csv", folder)
    bench = str(shared / "bench.h5")
    return [run_cli(["budget", str(path), "--json", "--superelement", bench, "--points", "150"])]


def _montecarlo(path: Path, folder: Path, shared: Path) -> list[Outcome]:
    return [run_cli(["montecarlo", str(path), "--json", "--workers", "1", "--no-cache"])]


def _layout(path: Path, folder: Path, shared: Path) -> list[Outcome]:
    shutil.copy(shared / "model.op4", folder)
    h5 = folder / "model.h5"
    out = [run_cli(["superelement", "convert", str(path), "--out", str(h5), "--json"])]
    if out[0].status == 0:
        out.append(run_cli(["superelement", "check", str(h5), "--json"]))
    return out


def _tune(path: Path, folder: Path, shared: Path) -> list[Outcome]:
    return [run_cli(["telescope", "--tune", str(path), "--json", "--no-cache"])]


#: The layout file of tests/superelement_models.py (the bench in mm-t-s).
LAYOUT_TEXT = LAYOUT.format(
    op4="model.op4",
    optics='["M1", "M2", "detector"]',
    units="mm-t-s",
    damping="0.005",
    sensitivity=PRESCRIPTION_MM,
)

BASES = {
    b.name: b
    for b in (
        Base("budget", _load(EXAMPLES / "budget" / "budget.toml"), _budget),
        Base("montecarlo", _montecarlo_doc(), _montecarlo),
        Base("layout", tomllib.loads(LAYOUT_TEXT), _layout),
        Base("targets", _targets_doc(), _tune),
    )
}

#: Names a source may not take besides the reserved words: the wheel set's row and the
#: pyramid's first wheel (docs/disturbances.md).
TAKEN_NAMES = (WHEELS_NAME, "RWA1")


def name_mutations(doc: dict[str, Any]) -> list[Mutation]:
    """Each source name (a ``name`` key) replaced by each reserved word, by each name the
    budget gives itself and by every other source's name."""
    names = [(path, v) for path, v in entries(doc) if path[-1] == "name" and isinstance(v, str)]
    out: list[Mutation] = []
    for path, value in names:
        taken = (*RESERVED_SOURCE_NAMES, *TAKEN_NAMES, *(v for _, v in names if v != value))
        out += [Mutation(R, path, w) for w in taken]
    return out


def must_refuse(mutation: Mutation) -> bool:
    """Whether the mutation has to be refused: a number beyond every bound, or a source
    name that is reserved or taken."""
    if mutation.kind != R:
        return False
    if mutation.value == HUGE:
        return True
    return mutation.path[-1] == "name" and mutation.value in (
        *RESERVED_SOURCE_NAMES,
        *TAKEN_NAMES,
        "cooler",
        "base",
    )


MUTATIONS = {name: [*mutations(b.doc), *name_mutations(b.doc)] for name, b in BASES.items()}
#: Per base, the mutations that must be refused: numbers beyond every bound, and names.
REFUSALS = {
    name: (
        [m for m in ms if must_refuse(m) and m.path[-1] != "name"],
        [m for m in ms if must_refuse(m) and m.path[-1] == "name"],
    )
    for name, ms in MUTATIONS.items()
}


def judge(outcomes: list[Outcome], mutation: Mutation, base: str) -> list[str]:
    """What is wrong with the outcomes of one case (empty when acceptable)."""
    found: list[str] = []
    for o in outcomes:
        if base == "targets" and o.status == 1 and o.error is None:
            # the fit ran and missed a target: its JSON says so, nothing else is wrong
            o = Outcome(0, o.stdout, o.stderr, o.warnings, None)
            if '"all_within": false' not in o.stdout:
                found.append("exit 1 without all_within false")
        found += problems(o, mutation.keys)
    if must_refuse(mutation) and outcomes[0].status != 2:
        found.append(f"accepted (exit {outcomes[0].status}); it must be refused")
    return found


@pytest.fixture(scope="module")
def shared(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The files every case reads: the bench's superelement file and its OP4 model."""
    from hexiso.io.superelement import write_superelement_file

    folder = tmp_path_factory.mktemp("fuzz-shared")
    write_superelement_file(folder / "bench.h5", bench_reduced_model())
    b = bench_model()
    K, M, O = (np.array(a) for a in to_mm_t_s(b.K, b.M, b.O))
    op4.write(str(folder / "model.op4"), {"KAA": K, "MAA": M, "OTM": O})
    return folder


def run_case(base: str, mutation: Mutation, folder: Path, shared: Path) -> list[str]:
    """Write the mutated example of ``base`` into ``folder``, run it, judge it."""
    b = BASES[base]
    path = folder / f"{base}.toml"
    path.write_text(dump(mutation.apply(b.doc)), encoding="utf-8")
    return judge(b.run(path, folder, shared), mutation, base)


def _case(base: str, path: tuple[str | int, ...], value: Any) -> tuple[str, Mutation]:
    return base, Mutation(R, path, value)


#: Every file example of the reliability review, one case each (exit 2 naming the key).
REVIEW_CASES: dict[str, tuple[str, Mutation]] = {
    "a cryocooler named total": _case("budget", ("disturbance", "cryocooler", 0, "name"), "total"),
    "a cryocooler and a spectrum of one name": _case(
        "budget", ("disturbance", "cryocooler", 0, "name"), "base"
    ),
    "a cryocooler named as a pyramid wheel": _case(
        "budget", ("disturbance", "cryocooler", 0, "name"), "RWA1"
    ),
    "bus mass 1e-300": _case("budget", ("bus", "mass"), 1e-300),
    "integration time 1e300 s": _case("budget", ("budget", "integration_time_s"), 1e300),
    "wheel speeds to 1e300 rpm": _case(
        "budget", ("disturbance", "wheel_speed", "rpm"), [300.0, 1e300]
    ),
    "pyramid radius 1e300 m": _case("budget", ("disturbance", "pyramid", "radius"), 1e300),
    "cryocooler drive 1e300 Hz": _case(
        "budget", ("disturbance", "cryocooler", 0, "drive_hz"), 1e300
    ),
    "cryocooler harmonic 1e15": _case(
        "budget", ("disturbance", "cryocooler", 0, "harmonics"), [1, 2, 10**15]
    ),
    "cryocooler amplitude 1e300 N": _case(
        "budget", ("disturbance", "cryocooler", 0, "axial_n"), [0.05, 0.02, 1e300]
    ),
    "cryocooler damping 1e-300": _case(
        "budget", ("disturbance", "cryocooler", 0, "damping_ratio"), 1e-300
    ),
    "bus centre of mass 1e300 m": _case("budget", ("bus", "center_of_mass"), [0.0, 0.0, 1e300]),
    "an unknown requirement": _case(
        "montecarlo", ("uncertainty", "requirements", "kapa"), {"max": 2.95}
    ),
    "seed 2^63": _case("montecarlo", ("uncertainty", "seed"), 2**63),
    "a stiffness tolerance that makes struts negative": _case(
        "montecarlo", ("uncertainty", "vary", "struts.stiffness", "relative_sigma"), 2.0
    ),
    "a mass tolerance that makes the mass negative": _case(
        "montecarlo", ("uncertainty", "vary", "payload.mass", "relative_sigma"), 5.0
    ),
    "an interface point 1e300 m away": _case(
        "layout", ("superelement", "interface_point"), [1e300, 0.0, 0.0]
    ),
    "a negative target mass": _case(
        "targets", ("tune", "targets", "mass_kg"), {"value": -14.233, "tolerance": 0.01}
    ),
    "a target mass of 1e300": _case(
        "targets", ("tune", "targets", "mass_kg"), {"value": 1e300, "tolerance": 0.01}
    ),
}


@pytest.mark.parametrize("label", sorted(REVIEW_CASES))
def test_review_case_is_refused(label: str, tmp_path: Path, shared: Path) -> None:
    base, mutation = REVIEW_CASES[label]
    b = BASES[base]
    path = tmp_path / f"{base}.toml"
    path.write_text(dump(mutation.apply(b.doc)), encoding="utf-8")
    outcomes = b.run(path, tmp_path, shared)
    assert outcomes[0].status == 2, (label, outcomes[0])
    assert problems(outcomes[0], mutation.keys) == [], label


def test_review_measured_spectrum_value_is_refused(tmp_path: Path, shared: Path) -> None:
    # the budget example's measured spectrum with one value of 1e300 (m/s^2)^2/Hz
    b = BASES["budget"]
    path = tmp_path / "budget.toml"
    path.write_text(dump(b.doc), encoding="utf-8")
    csv = EXAMPLES / "budget" / "base_acceleration.csv"
    lines = csv.read_text().splitlines()
    row = next(i for i, line in enumerate(lines) if line[:1].isdigit())
    cells = lines[row].split(",")
    lines[row] = ",".join([cells[0], "1e300", *cells[2:]])

    (tmp_path / "base_acceleration.csv").write_text("\n".join(lines) + "\n")
    bench = str(shared / "bench.h5")
    o = run_cli(["budget", str(path), "--json", "--superelement", bench, "--points", "150"])
    assert o.status == 2, o
    assert problems(o, ("disturbance.measured[0].file",)) == []
    assert "row 2: x = 1e+300" in o.stderr


def test_unmutated_examples_are_accepted(tmp_path: Path, shared: Path) -> None:
    for name, b in BASES.items():
        folder = tmp_path / name
        folder.mkdir()
        path = folder / f"{name}.toml"
        path.write_text(dump(b.doc), encoding="utf-8")
        outcomes = b.run(path, folder, shared)
        assert [o.status for o in outcomes] in ([0], [0, 0], [1]), (name, outcomes)
        assert judge(outcomes, Mutation("add", ("bogus",)), name) == [], name


def test_judge_requires_refusals() -> None:
    ok = Outcome(0, '{"a": 1.0}', "", (), None)
    name = Mutation(R, ("disturbance", "cryocooler", 0, "name"), "total")
    assert judge([ok], name, "budget")
    assert judge([ok], Mutation(R, ("bus", "mass"), HUGE), "budget")
    assert judge([ok], Mutation(R, ("bus", "mass"), 1.5), "budget") == []
    refused = Outcome(2, "", "hexiso budget: error: bus.mass = 1e+300: x\n", (), None)
    assert judge([refused], Mutation(R, ("bus", "mass"), HUGE), "budget") == []
    missed = Outcome(1, '{"all_within": false}', "", (), None)
    assert judge([missed], Mutation(R, ("tune", "diff_step"), 0.1), "targets") == []
    assert judge([Outcome(1, "{}", "", (), None)], Mutation(R, ("tune",), 1), "targets")
    assert judge([missed], Mutation(R, ("bus", "mass"), 1.5), "budget")


@st.composite
def cases(draw: Callable[..., Any]) -> tuple[str, Mutation]:
    # a fit that runs is about 2 s (the others 0.02-0.2 s): one case in twenty-five
    base = draw(
        st.sampled_from(["budget"] * 10 + ["montecarlo"] * 8 + ["layout"] * 6 + ["targets"])
    )
    # every mutation, and as often those that must be refused (a bound, a name: few
    # among the mutations, and the cases the fuzz must not miss)
    pools = [MUTATIONS[base], *(p for p in REFUSALS[base] if p)]
    return base, draw(st.one_of(*(st.sampled_from(p) for p in pools)))


@settings(
    derandomize=True,
    max_examples=N_EXAMPLES,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(case=cases())
def test_fuzz_newer_commands(case: tuple[str, Mutation], tmp_path_factory, shared: Path) -> None:
    base, mutation = case
    folder = tmp_path_factory.mktemp("case")
    assert run_case(base, mutation, folder, shared) == [], (base, str(mutation))


def test_fuzz_reaches_every_command_and_the_refusals(
    monkeypatch: pytest.MonkeyPatch, tmp_path_factory, shared: Path
) -> None:
    # The fuzz test itself with a recorder in place of the runs: its cases reach every
    # command, and among them mutations that must be refused (a bound, a name).
    ran: list[tuple[str, Mutation]] = []

    def record(base: str, mutation: Mutation, folder: Path, shared: Path) -> list[str]:
        ran.append((base, mutation))
        return []

    monkeypatch.setattr(sys.modules[__name__], "run_case", record)
    test_fuzz_newer_commands(tmp_path_factory=tmp_path_factory, shared=shared)
    assert {b for b, _ in ran} == set(BASES)
    refusals = [m for _, m in ran if must_refuse(m)]
    assert any(m.value == HUGE for m in refusals)
    assert any(m.path[-1] == "name" for m in refusals)
