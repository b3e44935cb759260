"""The fuzz tests' harness (imported by name: tests/ is on the path).

Design documents as TOML (:func:`dump`), their mutations (:class:`Mutation`,
:func:`mutations`), one in-process run of the command line with its output, warnings and
time limit (:func:`run_cli`) and the judgement of what it did (:func:`problems`): exit 0
with one strictly parseable JSON object without NaN, infinity or an unexplained null; or
exit 2 with one ``hexiso COMMAND: error: ...`` line that names the mutated key.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math
import re
import signal
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from hexiso.cli import main
from json_nulls import unexplained_nulls

#: A case that runs longer than this (seconds) fails: "never a hang past 60 s".
CASE_TIME_LIMIT = 60.0

Path_ = tuple[str | int, ...]


# --------------------------------------------------------------------------- TOML writer


def toml_value(value: Any) -> str:
    """One TOML value (inline tables for mappings; strings JSON-escaped, valid in TOML)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        assert math.isfinite(value), value
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(v)}" for k, v in value.items()) + "}"
    raise TypeError(type(value))


def dump(doc: dict[str, Any]) -> str:
    """A document of tables as TOML text; a non-table top-level value is written first."""
    lines = [
        f"{json.dumps(k)} = {toml_value(v)}" for k, v in doc.items() if not isinstance(v, dict)
    ]

    def table(prefix: str, tbl: dict[str, Any]) -> None:
        lines.append(f"[{prefix}]")
        for k, v in tbl.items():
            if not isinstance(v, dict):
                lines.append(f"{json.dumps(k)} = {toml_value(v)}")
        for k, v in tbl.items():
            if isinstance(v, dict):
                table(f"{prefix}.{json.dumps(k)}", v)

    for name, tbl in doc.items():
        if isinstance(tbl, dict):
            table(json.dumps(name), tbl)
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- mutations


@dataclass(frozen=True)
class Mutation:
    """One change of a parsed design document.

    ``path`` leads from the document to the changed entry (table keys, list indices);
    ``kind`` is one of ``replace``, ``delete``, ``add``, ``rename``; ``value`` is the new
    value (``replace``, ``add``) or the new key (``rename``). ``keys`` are the names of
    which one must appear in the error message.
    """

    kind: str
    path: Path_
    value: Any = None

    @property
    def keys(self) -> tuple[str, ...]:
        names = tuple(str(p) for p in self.path if isinstance(p, str))
        last = names[-1] if names else "FILE"
        if self.kind == "rename":
            return (last, str(self.value))
        return (last,)

    def apply(self, doc: dict[str, Any]) -> dict[str, Any]:
        new = copy.deepcopy(doc)
        parent: Any = new
        for p in self.path[:-1]:
            parent = parent[p]
        last = self.path[-1]
        if self.kind == "replace" or self.kind == "add":
            parent[last] = self.value
        elif self.kind == "delete":
            del parent[last]
        elif self.kind == "rename":
            parent[self.value] = parent.pop(last)
        else:  # pragma: no cover
            raise ValueError(self.kind)
        return new

    def __str__(self) -> str:
        where = ".".join(str(p) for p in self.path)
        return (
            f"{self.kind} {where} {self.value!r}"
            if self.value is not None
            else f"{self.kind} {where}"
        )


OTHER_TYPES: tuple[Any, ...] = ("text", True, [1.0, 2.0], {"a": 1.0}, [])
EXTREMES: tuple[Any, ...] = (0, -1, 1e-300, 1e300, 5e-324, 2**63 - 1, -1.0, 0.0)


def entries(doc: Any, prefix: Path_ = ()) -> Iterator[tuple[Path_, Any]]:
    """Every entry (tables, values, list elements) of a document, with its path."""
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield (*prefix, k), v
            yield from entries(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield (*prefix, i), v
            yield from entries(v, (*prefix, i))


def typo(key: str) -> str:
    """The key with its last two letters swapped (or a letter doubled)."""
    return key[:-2] + key[-1] + key[-2] if len(key) > 2 and key[-1] != key[-2] else key + key[-1]


def mutations(doc: dict[str, Any]) -> list[Mutation]:
    """Every mutation of one document, in a fixed order."""
    out: list[Mutation] = [Mutation("add", ("bogus_section",), {"x": 1.0})]
    for path, value in entries(doc):
        is_key = isinstance(path[-1], str)
        if isinstance(value, dict):
            out.append(Mutation("add", (*path, "bogus_key"), 1.0))
        out += [Mutation("replace", path, v) for v in OTHER_TYPES if type(v) is not type(value)]
        if isinstance(value, int | float) and not isinstance(value, bool):
            out += [Mutation("replace", path, v) for v in EXTREMES if v != value]
            out.append(Mutation("replace", path, float(value) * (1 + 1e-4) or 1e-4))
        if isinstance(value, list) and value:
            out.append(Mutation("replace", path, value[:-1]))
            out.append(Mutation("replace", path, [*value, value[-1]]))
        if is_key:
            out.append(Mutation("delete", path))
            out.append(Mutation("rename", path, typo(str(path[-1]))))
    return out


# --------------------------------------------------------------------------- one case


class CaseTimeout(BaseException):
    """A case ran longer than :data:`CASE_TIME_LIMIT` (BaseException: nothing swallows it)."""


@dataclass(frozen=True)
class Outcome:
    """What one run of ``main`` did."""

    status: int | None
    stdout: str
    stderr: str
    warnings: tuple[str, ...]
    error: str | None  # an exception that escaped main: "Type: message (file:line)"


@contextlib.contextmanager
def time_limit(seconds: float) -> Iterator[None]:
    def fire(signum: int, frame: Any) -> None:
        raise CaseTimeout(f"over {seconds} s")

    old = signal.signal(signal.SIGALRM, fire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def last_hexiso_frame(exc: BaseException) -> str:
    """``file:line`` of the innermost traceback frame inside hexiso (else the innermost)."""
    tb = exc.__traceback__
    where = "?"
    while tb is not None:
        name = tb.tb_frame.f_code.co_filename
        if "hexiso" in name and "test_fuzz" not in name:
            where = f"{name.split('src/')[-1]}:{tb.tb_lineno}"
        tb = tb.tb_next
    return where


def run_cli(argv: list[str]) -> Outcome:
    """Run ``hexiso ARGV`` in-process with captured output, warnings and a time limit."""
    out, err = io.StringIO(), io.StringIO()
    status: int | None = None
    error = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            with (
                contextlib.redirect_stdout(out),
                contextlib.redirect_stderr(err),
                time_limit(CASE_TIME_LIMIT),
            ):
                status = main(argv)
        except BaseException as exc:
            error = f"{type(exc).__name__}: {str(exc)[:200]} ({last_hexiso_frame(exc)})"
    shown = tuple(f"{w.category.__name__}: {w.message} ({w.filename}:{w.lineno})" for w in caught)
    return Outcome(status, out.getvalue(), err.getvalue(), shown, error)


def _no_constant(name: str) -> float:
    raise ValueError(f"non-finite JSON constant {name}")


def _finite_float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(f"non-finite JSON number {text}")
    return value


def message_field(line: str) -> str:
    """The named field of an error line ``hexiso CMD: error: FIELD = VALUE: ...``.

    Messages not of that form (problem-level refusals such as ``constraint ... (H = H*)
    needs height ...``) count as a whole. The key must be in
    the field, not only inside the printed value (``hexapod.hexapod = {'height': ...}``).
    """
    text = line.split(": error: ", 1)[-1]
    field = text.split(" = ", 1)[0]
    return text if " " in field else field


def _relation(key: str, line: str) -> bool:
    """Whether a refused relation between two keys names ``key`` in what is accepted:
    with its value (``separation = 250.0: less than primary_focal_length = 1e-300``) or
    as the table it needs (``wheel_speed = ...: wheels to spin: a [disturbance.pyramid]``).
    """
    accepted = line.split(": error: ", 1)[-1].split(": ", 1)[-1]
    return re.search(rf"\b{re.escape(key)}( = |\]\]?)", accepted) is not None


#: An optimisation refused as infeasible names its problem: ``problem NAME: infeasible``.
INFEASIBLE = re.compile(r": error: problem \S+: infeasible constraints: ")


def problems(outcome: Outcome, keys: tuple[str, ...]) -> list[str]:
    """What is wrong with an outcome (empty when it is acceptable)."""
    found = []
    if outcome.error is not None:
        found.append(f"exception escaped main: {outcome.error}")
    elif outcome.status == 0:
        try:
            obj = json.loads(outcome.stdout, parse_constant=_no_constant, parse_float=_finite_float)
            if not isinstance(obj, dict):
                found.append("stdout is JSON but not one object")
            found += [f"null without null_means at {n}" for n in unexplained_nulls(obj)[:3]]
        except ValueError as exc:
            found.append(f"stdout is not strict finite JSON: {exc}")
    elif outcome.status == 2:
        lines = outcome.stderr.splitlines()
        if len(lines) != 1 or not lines[0].startswith("hexiso "):
            found.append(f"stderr is not one 'hexiso ' line: {outcome.stderr[:300]!r}")
        elif INFEASIBLE.search(lines[0]):
            pass  # an answer about the design problem, which the message names
        elif not any(k in message_field(lines[0]) or _relation(k, lines[0]) for k in keys):
            found.append(f"message does not name {' or '.join(keys)}: {lines[0][:300]}")
    else:
        found.append(f"exit status {outcome.status}: {outcome.stderr[-300:]!r}")
    found += [f"warning: {w}" for w in outcome.warnings]
    return found
