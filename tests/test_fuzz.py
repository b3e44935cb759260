"""Fuzz test of the ``hexiso`` command line on mutated example design files.

Every example design file (``examples/*.toml``) is parsed, mutated once (a value of
another type, an extreme or slightly changed number, a list of the wrong length, a
deleted, unknown or misspelt key or section) and written back as TOML; the fast
commands (``modes --json``, ``frf --json --points 50``, ``optimize --json``) then run
in-process through :func:`hexiso.cli.main`. Each case must end in one of two ways:

* exit status 0, stdout one strictly parseable JSON object with no NaN or infinity
  and no null that its object does not explain (``null_means``, tests/json_nulls.py);
* exit status 2, stderr exactly one line ``hexiso COMMAND: error: ...`` that names the
  mutated key (``FILE`` for a file that is not a TOML document at all);

never an exception escaping ``main``, another status, a run past ``fuzzing.CASE_TIME_LIMIT``
or a Python warning. ``HEXISO_FUZZ_EXAMPLES`` sets the number of hypothesis cases
(default :data:`DEFAULT_EXAMPLES`, about 6 s on the CI machine); the cases are
derandomised and no example database is used, so every run sees the same cases.

An infeasible optimisation (``problem NAME: infeasible constraints: ...``) is an
answer about the design problem, not a misread input: it counts as a clear refusal.

The failure classes the fuzzer first found are kept as explicit regression cases
(:data:`FOUND_CLASSES`, :func:`test_boolean_in_number_array_is_refused`), one per class:

1. LinAlgError escaping ``main`` (denormal or huge mass matrix).
2. ValueError "math domain error" in ``frf`` (a zero peak magnitude).
3. ValueError/TypeError escaping for a non-number in ``psd.frequencies_hz``.
4. RuntimeWarnings (overflow, divide by zero, invalid value) for accepted inputs.
5. Mass-matrix errors naming ``M`` or ``mass``, not the ``[payload]`` key.
6. Geometry errors naming ``payload_joints/base_joints`` or ``hexapod.hexapod``.
7. ``struts.model`` deleted or misspelt: the error named ``struts.stiffness``.
8. A huge ``response.attenuation_hz``: an error naming no key, with warnings.
9. ``psd.frequencies_hz`` of another length: the error named ``psd.x``.
10. ``optimize`` with a changed payload: the error named a constraint, not the key.
11. A boolean inside a number array read as 0 or 1 (accepted).

Run ``python tests/test_fuzz.py N [SEED]`` to draw N cases and print every distinct
failure signature (exploration by hand; not part of the suite).
"""

from __future__ import annotations

import os
import re
import sys
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzing import (
    CaseTimeout,
    Mutation,
    Outcome,
    dump,
    message_field,
    mutations,
    problems,
    run_cli,
    time_limit,
)
from hexiso.cli import COMMANDS, build_parser

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE_FILES = sorted((ROOT / "examples").glob("*.toml"))
DOCS = {p.stem: tomllib.loads(p.read_text(encoding="utf-8")) for p in EXAMPLE_FILES}

#: Hypothesis cases per run in CI (measured: 500 cases in about 6 s, 2000 in 22 s).
DEFAULT_EXAMPLES = 500
N_EXAMPLES = int(os.environ.get("HEXISO_FUZZ_EXAMPLES", DEFAULT_EXAMPLES))
#: Files that are design-optimisation problems, and the problem option to use.
OPTIMIZE_ARGS = {
    "custom_problem": [],
    "note_di": ["--problem", "note-di"],
    "note_ldi": ["--problem", "note-ldi"],
}

MUTATIONS = {name: mutations(doc) for name, doc in DOCS.items()}


def command_argv(command: str, name: str, path: Path) -> list[str]:
    if command == "modes":
        return ["modes", str(path), "--json"]
    if command == "frf":
        return ["frf", str(path), "--json", "--points", "50"]
    return ["optimize", str(path), "--json", *OPTIMIZE_ARGS[name]]


def run_mutation(command: str, name: str, mutation: Mutation, folder: Path) -> list[str]:
    """Write the mutated example ``name`` into ``folder``, run ``command`` on it, judge."""
    path = folder / f"{name}.toml"
    path.write_text(dump(mutation.apply(DOCS[name])), encoding="utf-8")
    return problems(run_cli(command_argv(command, name, path)), mutation.keys)


# --------------------------------------------------------------------------- known bad

#: Numbers of extreme magnitude: most failure classes below come from them.
EXTREME_MAGNITUDES = (1e-300, 5e-324, 1e300, 2**63 - 1)


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


R = "replace"

#: One case per failure class the fuzzer found, now handled: (class, command, file, mutation).
FOUND_CLASSES: list[tuple[str, str, str, Mutation]] = [
    (
        "1 LinAlgError escapes (modal.py:174)",
        "modes",
        "dstrut_hexapod",
        Mutation(R, ("payload", "mass"), 5e-324),
    ),
    (
        "1 LinAlgError escapes (coupled.py:347)",
        "frf",
        "note_di",
        Mutation(R, ("payload", "mass"), 5e-324),
    ),
    (
        "1 LinAlgError escapes (objective.py:144)",
        "optimize",
        "note_ldi",
        Mutation(R, ("payload", "center_of_mass", 1), 2**63 - 1),
    ),
    (
        "2 ValueError math domain error (frf.py:101)",
        "frf",
        "cubic_hexapod",
        Mutation(R, ("struts", "stiffness"), 5e-324),
    ),
    (
        "3 ValueError escapes (random.py:94)",
        "frf",
        "dstrut_hexapod",
        Mutation(R, ("psd", "frequencies_hz", 2), "text"),
    ),
    (
        "3 TypeError escapes (random.py:94)",
        "frf",
        "dstrut_hexapod",
        Mutation(R, ("psd", "frequencies_hz", 2), {"a": 1.0}),
    ),
    (
        "3 ValueError inhomogeneous shape (random.py:94)",
        "frf",
        "dstrut_hexapod",
        Mutation(R, ("psd", "frequencies_hz", 3), [1.0, 2.0]),
    ),
    (
        "4 RuntimeWarning, accepted (modal.py:227)",
        "modes",
        "cubic_hexapod",
        Mutation(R, ("struts", "damping"), 1e300),
    ),
    (
        "4 RuntimeWarning, accepted (modal.py:79)",
        "modes",
        "dstrut_hexapod",
        Mutation(R, ("payload", "mass"), 1e-300),
    ),
    (
        "4 RuntimeWarning, accepted (modal.py:140)",
        "modes",
        "note_di",
        Mutation(R, ("payload", "mass"), 2**63 - 1),
    ),
    (
        "4 RuntimeWarning, accepted (modal.py:186, closed_form.py:285)",
        "modes",
        "note_ldi",
        Mutation(R, ("payload", "inertia", 2), 5e-324),
    ),
    (
        "4 RuntimeWarning, accepted (random.py:164)",
        "frf",
        "dstrut_hexapod",
        Mutation(R, ("psd", "frequencies_hz", 0), 5e-324),
    ),
    (
        "4 RuntimeWarning x1500, accepted (closed_form.py:218)",
        "optimize",
        "custom_problem",
        Mutation(R, ("payload", "mass"), 1e300),
    ),
    (
        "5 M/mass named, not payload.center_of_mass (modal.py:99, frames.py:115)",
        "modes",
        "note_di",
        Mutation(R, ("payload", "center_of_mass", 1), 1e300),
    ),
    (
        "5 M named, not payload.center_of_mass (modal.py:173)",
        "modes",
        "note_ldi",
        Mutation(R, ("payload", "center_of_mass", 1), 2**63 - 1),
    ),
    (
        "5 mass named, not payload.center_of_mass (coupled.py:135)",
        "frf",
        "note_ldi",
        Mutation(R, ("payload", "center_of_mass", 1), 2**63 - 1),
    ),
    (
        "6 payload_joints/base_joints named (geometry.py:207)",
        "modes",
        "note_ldi",
        Mutation(R, ("hexapod", "base_pair_angle_deg"), 0),
    ),
    (
        "6 payload_joints/base_joints named (geometry.py:207)",
        "modes",
        "cubic_hexapod",
        Mutation(R, ("hexapod", "base_radius"), 1e-300),
    ),
    (
        "6 hexapod.hexapod named, with warnings (geometry.py:204, 228)",
        "modes",
        "custom_problem",
        Mutation(R, ("hexapod", "payload_radius"), 1e300),
    ),
    (
        "6 hexapod.hexapod named, with warnings (geometry.py:204, 228)",
        "frf",
        "note_ldi",
        Mutation(R, ("hexapod", "height"), 1e300),
    ),
    (
        "7 struts.stiffness named, not the misspelt struts.modle (io/struts.py:36-49)",
        "modes",
        "dstrut_hexapod",
        Mutation("rename", ("struts", "model"), "modle"),
    ),
    (
        "7 struts.stiffness named, not struts.model/k_a (io/struts.py:36-49)",
        "frf",
        "dstrut_hexapod",
        Mutation("delete", ("struts", "model")),
    ),
    (
        "8 no key named, with warnings (solve.py:191, 236)",
        "frf",
        "dstrut_hexapod",
        Mutation(R, ("response", "attenuation_hz", 1), 1e300),
    ),
    (
        "9 psd.x named, not psd.frequencies_hz (random.py:106)",
        "frf",
        "dstrut_hexapod",
        Mutation(R, ("psd", "frequencies_hz"), [0.1, 10.0, 100.0]),
    ),
    (
        "10 constraint named, not payload.center_of_mass (problem.py:329)",
        "optimize",
        "note_di",
        Mutation(R, ("payload", "center_of_mass", 0), -1),
    ),
    (
        "10 infeasible problem, not payload.center_of_mass (design)",
        "optimize",
        "note_di",
        Mutation(R, ("payload", "center_of_mass", 2), -1),
    ),
    (
        "10 design.band named, not payload.inertia (problem.py:401)",
        "optimize",
        "note_ldi",
        Mutation(R, ("payload", "inertia", 2), 1e-300),
    ),
]


@pytest.mark.parametrize(
    ("label", "command", "name", "mutation"),
    [pytest.param(*case, id=f"{case[1]}-{case[2]}-{case[3]}") for case in FOUND_CLASSES],
)
def test_found_failure_class_is_handled(
    label: str, command: str, name: str, mutation: Mutation, tmp_path: Path
) -> None:
    assert run_mutation(command, name, mutation, tmp_path) == [], label


@pytest.mark.parametrize("command", ["modes", "frf"])
def test_boolean_in_number_array_is_refused(command: str, tmp_path: Path) -> None:
    mutation = Mutation(R, ("payload", "center_of_mass", 2), True)
    path = tmp_path / "note_di.toml"
    path.write_text(dump(mutation.apply(DOCS["note_di"])), encoding="utf-8")
    outcome = run_cli(command_argv(command, "note_di", path))
    assert outcome.status == 2, outcome
    assert "payload.center_of_mass" in message_field(outcome.stderr), outcome.stderr


# --------------------------------------------------------------------------- the tests


def test_writer_round_trips_every_example() -> None:
    for name, doc in DOCS.items():
        assert tomllib.loads(dump(doc)) == doc, name


def test_unmutated_examples_are_accepted(tmp_path: Path) -> None:
    for p in EXAMPLE_FILES:
        for command in ("modes", "frf", "optimize")[: 3 if p.stem in OPTIMIZE_ARGS else 2]:
            outcome = run_cli(command_argv(command, p.stem, p))
            assert outcome.status == 0, (p.name, command, outcome)
            assert problems(outcome, ("FILE",)) == [], (p.name, command)


def test_checker_flags_bad_outcomes() -> None:
    ok = Outcome(0, '{"a": 1.0}', "", (), None)
    assert problems(ok, ("k",)) == []
    assert problems(Outcome(0, '{"a": NaN}', "", (), None), ("k",))
    assert problems(Outcome(0, '{"a": 1e999}', "", (), None), ("k",))
    assert problems(Outcome(0, "[1]", "", (), None), ("k",))
    assert problems(Outcome(0, '{"a": null}', "", (), None), ("k",))
    assert problems(Outcome(0, '{"a": [null], "null_means": "x"}', "", (), None), ("k",)) == []
    assert problems(Outcome(2, "", "hexiso modes: error: k = 1: x\n", (), None), ("k",)) == []
    assert problems(Outcome(2, "", "hexiso modes: error: j = 1: x\n", (), None), ("k",))
    assert problems(Outcome(2, "", "hexiso modes: error: k\nmore\n", (), None), ("k",))
    assert problems(Outcome(2, "", "hexiso modes: error: s.j = {'k': 1}: x\n", (), None), ("k",))
    assert (
        problems(Outcome(2, "", "hexiso modes: error: c (H = H*) needs k\n", (), None), ("k",))
        == []
    )
    assert problems(Outcome(1, "", "", (), None), ("k",))
    assert problems(Outcome(None, "", "", (), "ValueError: x"), ("k",))
    assert problems(Outcome(0, '{"a": 1.0}', "", ("RuntimeWarning: x",), None), ("k",))


def test_time_limit_fails_a_hanging_case() -> None:
    with pytest.raises(CaseTimeout), time_limit(0.05):
        while True:
            pass


#: The mutations the hypothesis test draws from: every mutation of every file.
FUZZ_MUTATIONS = {
    (command, name): MUTATIONS[name]
    for command in ("modes", "frf", "optimize")
    for name in (OPTIMIZE_ARGS if command == "optimize" else DOCS)
}


@st.composite
def cases(draw: Callable[..., Any]) -> tuple[str, str, Mutation]:
    # optimize is about 0.3 s a case in-process (modes, frf: 10 ms): one case in ten.
    command = draw(st.sampled_from(["modes"] * 5 + ["frf"] * 4 + ["optimize"]))
    names = sorted(OPTIMIZE_ARGS) if command == "optimize" else sorted(DOCS)
    name = draw(st.sampled_from(names))
    mutation = draw(st.sampled_from(FUZZ_MUTATIONS[command, name]))
    return command, name, mutation


@settings(
    derandomize=True,
    max_examples=N_EXAMPLES,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(case=cases())
def test_fuzz_mutated_examples(case: tuple[str, str, Mutation], tmp_path: Path) -> None:
    command, name, mutation = case
    assert run_mutation(command, name, mutation, tmp_path) == [], (command, name, str(mutation))


def test_fuzz_ran_every_command(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    # The fuzz test itself (its strategy, settings and body), with a recorder in place of
    # the command line: its cases are not all alike, they reach every fuzzed command, and
    # each is a command line that hexiso's parser accepts.
    ran: list[tuple[str, str, Mutation]] = []

    def record(command: str, name: str, mutation: Mutation, folder: Path) -> list[str]:
        ran.append((command, name, mutation))
        return []

    monkeypatch.setattr(sys.modules[__name__], "run_mutation", record)
    test_fuzz_mutated_examples(tmp_path=tmp_path)
    assert {c for c, _, _ in ran} == {"modes", "frf", "optimize"}
    assert len({(c, n, str(m)) for c, n, m in ran}) > min(N_EXAMPLES, 100) // 2
    parser = build_parser()
    for command, name in sorted({(c, n) for c, n, _ in ran}):
        assert command in COMMANDS
        argv = command_argv(command, name, tmp_path / f"{name}.toml")
        assert parser.parse_args(argv).command == command, argv


FILE_ABUSE: dict[str, Callable[[Path], Path]] = {}


def _abuse(name: str) -> Callable[[Callable[[Path], Path]], Callable[[Path], Path]]:
    def register(make: Callable[[Path], Path]) -> Callable[[Path], Path]:
        FILE_ABUSE[name] = make
        return make

    return register


@_abuse("empty file")
def _empty(folder: Path) -> Path:
    (folder / "empty.toml").write_text("")
    return folder / "empty.toml"


@_abuse("directory")
def _directory(folder: Path) -> Path:
    (folder / "dir.toml").mkdir()
    return folder / "dir.toml"


@_abuse("missing file")
def _missing(folder: Path) -> Path:
    return folder / "missing.toml"


@_abuse("binary file")
def _binary(folder: Path) -> Path:
    (folder / "binary.toml").write_bytes(bytes(range(256)) * 4)
    return folder / "binary.toml"


@_abuse("non-UTF-8 file")
def _latin1(folder: Path) -> Path:
    text = (ROOT / "examples" / "note_di.toml").read_text() + '\nnote = "\xe9t\xe9"\n'
    (folder / "latin1.toml").write_bytes(text.encode("latin-1"))
    return folder / "latin1.toml"


@_abuse("invalid TOML")
def _invalid(folder: Path) -> Path:
    (folder / "invalid.toml").write_text("[hexapod\nheight = = 1\n")
    return folder / "invalid.toml"


@_abuse("top-level value")
def _top_value(folder: Path) -> Path:
    (folder / "top.toml").write_text(
        "height = 1.0\n" + (ROOT / "examples/note_di.toml").read_text()
    )
    return folder / "top.toml"


FILE_ABUSE_BAD: dict[tuple[str, str], str] = {}


@pytest.mark.parametrize("command", ["modes", "frf", "optimize"])
@pytest.mark.parametrize("abuse", sorted(FILE_ABUSE))
def test_file_level_abuse(abuse: str, command: str, tmp_path: Path) -> None:
    if (abuse, command) in FILE_ABUSE_BAD:
        pytest.xfail(FILE_ABUSE_BAD[abuse, command])
    path = FILE_ABUSE[abuse](tmp_path)
    outcome = run_cli(command_argv(command, "note_di", path))
    assert outcome.status == 2, outcome
    # An empty file is a TOML document without sections: naming the first one is right.
    keys = {"top-level value": ("height",), "empty file": ("hexapod",)}.get(abuse, ("FILE",))
    assert problems(outcome, keys) == []


# --------------------------------------------------------------------------- exploration


def explore(n: int, seed: int = 0) -> None:  # pragma: no cover - run by hand
    """Draw ``n`` cases (plus every file-level abuse) and print the distinct failures."""
    import random
    import tempfile
    import time

    rng = random.Random(seed)
    classes: dict[str, list[str]] = {}
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(n):
            command = rng.choice(["modes"] * 5 + ["frf"] * 4 + ["optimize"])
            name = rng.choice(sorted(OPTIMIZE_ARGS) if command == "optimize" else sorted(DOCS))
            mutation = rng.choice(MUTATIONS[name])
            folder = Path(tmp) / str(i)
            folder.mkdir()
            for p in run_mutation(command, name, mutation, folder):
                sig = re.sub(r"(?<![:\w])[-+]?\d[\d.e+-]*", "#", f"{command}: {p}")[:200]
                classes.setdefault(sig, []).append(f"{name}: {mutation}")
    for sig, where in sorted(classes.items()):
        print(f"{len(where):4d} {sig}\n       e.g. {where[0]}")
    print(f"{n} cases in {time.perf_counter() - t0:.0f} s, {len(classes)} signatures")


if __name__ == "__main__":  # pragma: no cover
    explore(
        int(sys.argv[1]) if len(sys.argv) > 1 else 200,
        seed=int(sys.argv[2]) if len(sys.argv) > 2 else 0,
    )
