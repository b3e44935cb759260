"""The layering of src/hexiso (docs/architecture.md), checked on the source with ast.

Every import is read: top level, inside functions and ``if TYPE_CHECKING:`` blocks,
absolute and relative (``from . import x``). Each package imports only itself, the
packages :data:`IMPORTS` lists for it (the real, branching graph of docs/architecture.md)
and the leaf modules; every listed pair is used (the table stays the true graph); the
table has no cycle; a leaf module imports only leaf modules; no two modules import each
other through any chain; no module is longer than :data:`MAX_MODULE_LINES` lines and no
function longer than :data:`MAX_FUNCTION_LINES` lines. Each check runs once per package,
so that a failure names the package, and prints every offender with its file and line.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
ROOT_PACKAGE = "hexiso"

#: The packages each package may import (besides itself and the leaf modules): the
#: graph of docs/architecture.md. A new import between packages is a change of this
#: table (and of that page), made on purpose.
IMPORTS: dict[str, frozenset[str]] = {
    "infra": frozenset(),
    "core": frozenset(),
    "isolator": frozenset({"core"}),
    "structure": frozenset({"infra", "core", "isolator"}),
    "response": frozenset({"core", "isolator", "structure"}),
    "disturbance": frozenset({"core", "response"}),
    "design": frozenset({"infra", "core", "isolator"}),
    "telescope": frozenset({"infra", "core", "structure"}),
    "optics": frozenset({"core", "isolator", "structure", "response", "disturbance", "telescope"}),
    "uncertainty": frozenset({"infra", "core", "isolator", "response", "design", "optics"}),
    "attitude": frozenset({"infra", "core", "structure", "response", "optics"}),
    "requirement": frozenset(
        {"core", "isolator", "response", "design", "optics", "uncertainty", "attitude"}
    ),
    "io": frozenset(
        {
            "infra",
            "core",
            "isolator",
            "structure",
            "response",
            "disturbance",
            "design",
            "telescope",
            "optics",
            "uncertainty",
            "attitude",
            "requirement",
        }
    ),
    "services": frozenset(
        {
            "infra",
            "core",
            "isolator",
            "structure",
            "response",
            "design",
            "telescope",
            "optics",
            "uncertainty",
            "attitude",
            "requirement",
        }
    ),
    "study": frozenset(
        {
            "infra",
            "core",
            "isolator",
            "structure",
            "response",
            "design",
            "telescope",
            "optics",
            "uncertainty",
            "io",
            "services",
            "attitude",
            "requirement",
        }
    ),
    "report": frozenset(
        {
            "infra",
            "core",
            "isolator",
            "response",
            "design",
            "telescope",
            "optics",
            "uncertainty",
            "io",
            "services",
            "study",
            "attitude",
            "requirement",
        }
    ),
    "cli": frozenset(
        {
            "infra",
            "core",
            "isolator",
            "structure",
            "response",
            "design",
            "telescope",
            "optics",
            "uncertainty",
            "io",
            "services",
            "study",
            "report",
            "attitude",
            "requirement",
        }
    ),
}
#: The packages, each after every package it may import.
ORDER = tuple(IMPORTS)
#: Modules every package may import; they import only each other.
LEAVES = ("errors", "units", "reference", "_version")
#: The public facade (``hexiso/__init__.py``) and ``python -m hexiso`` may import anything.
ENTRY_POINTS = ("hexiso", "hexiso.__main__")

MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 80


@dataclass(frozen=True)
class Import:
    """One import statement: the importing module, its line and the module imported."""

    module: str
    line: int
    target: str


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


@cache
def modules() -> dict[str, Path]:
    """Every module of the package: dotted name -> file."""
    return {_module_name(p): p for p in sorted((SRC / ROOT_PACKAGE).rglob("*.py"))}


def _is_package(name: str) -> bool:
    return modules()[name].name == "__init__.py"


def _resolve(module: str, node: ast.ImportFrom) -> str:
    """The absolute module a ``from X import ...`` names (relative imports resolved)."""
    if not node.level:
        return node.module or ""
    base = module.split(".")
    if not _is_package(module):
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _targets(module: str, node: ast.AST) -> list[str]:
    if isinstance(node, ast.Import):
        return [alias.name for alias in node.names]
    if isinstance(node, ast.ImportFrom):
        base = _resolve(module, node)
        # ``from pkg import sub`` imports the module pkg.sub when there is one.
        subs = [f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in modules()]
        return subs if len(subs) == len(node.names) else [base, *subs]
    return []


@cache
def imports() -> tuple[Import, ...]:
    """Every import of a hexiso module by a hexiso module."""
    out = []
    for name, path in modules().items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for node in ast.walk(tree):
            for target in _targets(name, node):
                if target == ROOT_PACKAGE or target.startswith(ROOT_PACKAGE + "."):
                    out.append(Import(name, node.lineno, _known(target)))
    return tuple(out)


def _known(target: str) -> str:
    """The longest prefix of ``target`` that is a module of the package."""
    parts = target.split(".")
    while parts and ".".join(parts) not in modules():
        parts.pop()
    return ".".join(parts) or target


def layer(module: str) -> str:
    """The package (``core`` ...) or leaf module (``errors`` ...) a module belongs to."""
    if module in ENTRY_POINTS:
        return module
    return module.split(".")[1]


def allowed(importer: str, target: str) -> bool:
    """Whether the layering lets ``importer`` import ``target``."""
    a, b = layer(importer), layer(target)
    if a in ENTRY_POINTS or a == b or b in LEAVES:
        return True
    if a in LEAVES or b in ENTRY_POINTS or a not in IMPORTS:
        return False
    return b in IMPORTS[a]


def _where(module: str, line: int) -> str:
    return f"{modules()[module].relative_to(SRC.parent)}:{line}"


def _report(title: str, offenders: list[str]) -> str:
    return f"{title} ({len(offenders)}):\n  " + "\n  ".join(offenders)


LAYERS = (*ORDER, *LEAVES)


def _in_layer(name: str) -> list[str]:
    return [m for m in modules() if m not in ENTRY_POINTS and layer(m) == name]


@pytest.mark.parametrize("name", LAYERS)
def test_imports_follow_the_data_flow(name):
    bad = [
        f"{_where(i.module, i.line)}: {i.module} imports {i.target} "
        f"({layer(i.module)} -> {layer(i.target)})"
        for i in imports()
        if layer(i.module) == name and not allowed(i.module, i.target)
    ]
    print(_report(f"imports outside the table IMPORTS[{name!r}]", bad))
    assert not bad, _report("imports against the layering", bad)


@pytest.mark.parametrize("name", ORDER)
def test_every_allowed_import_is_used(name):
    """The table is the real graph: a pair no module uses any more is taken out."""
    used = {layer(i.target) for i in imports() if layer(i.module) == name}
    unused = sorted(IMPORTS[name] - used)
    assert not unused, f"{name} may import {unused} but does not: remove them from IMPORTS"


def test_the_table_is_ordered_and_acyclic():
    """Each package comes after every package it may import: the graph has no cycle."""
    for i, name in enumerate(ORDER):
        later = IMPORTS[name] - set(ORDER[:i])
        assert not later, f"{name} may import {sorted(later)}, listed after it"


def _cycles() -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    graph: dict[str, set[str]] = {m: set() for m in modules()}
    for i in imports():
        if i.target in graph and i.target != i.module:
            graph[i.module].add(i.target)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


@pytest.mark.parametrize("name", LAYERS)
def test_no_import_cycle(name):
    members = set(_in_layer(name))
    bad = []
    for component in _cycles():
        if members & set(component):
            links = [
                f"{_where(i.module, i.line)}: {i.module} -> {i.target}"
                for i in imports()
                if i.module in component and i.target in component
            ]
            bad.append(" <-> ".join(component) + "\n    " + "\n    ".join(links))
    print(_report(f"import cycles through {name}", bad))
    assert not bad, _report("import cycles", bad)


@pytest.mark.parametrize("name", LAYERS)
def test_module_length(name):
    bad = []
    for m in _in_layer(name):
        n = len(modules()[m].read_text(encoding="utf-8").splitlines())
        if n > MAX_MODULE_LINES:
            bad.append(f"{_where(m, 1)}: {n} lines (at most {MAX_MODULE_LINES})")
    print(_report(f"modules longer than {MAX_MODULE_LINES} lines in {name}", bad))
    assert not bad, _report("modules too long", bad)


@pytest.mark.parametrize("name", LAYERS)
def test_function_length(name):
    bad = []
    for m in _in_layer(name):
        tree = ast.parse(modules()[m].read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                n = (node.end_lineno or node.lineno) - node.lineno + 1
                if n > MAX_FUNCTION_LINES:
                    bad.append(
                        f"{_where(m, node.lineno)}: {node.name}, {n} lines "
                        f"(at most {MAX_FUNCTION_LINES})"
                    )
    print(_report(f"functions longer than {MAX_FUNCTION_LINES} lines in {name}", bad))
    assert not bad, _report("functions too long", bad)


def test_every_module_is_in_a_layer():
    # a new top-level package or module must be placed in the order or among the leaves
    stray = [m for m in modules() if m not in ENTRY_POINTS and layer(m) not in LAYERS]
    assert not stray, _report("modules outside the layers", stray)


def test_the_checker_sees_every_kind_of_import(tmp_path):
    # the parser finds relative, in-function and TYPE_CHECKING imports
    src = (
        "from typing import TYPE_CHECKING\n"
        "from . import frames\n"
        "if TYPE_CHECKING:\n"
        "    from hexiso.io.config import SectionReader\n"
        "def f():\n"
        "    import hexiso.cli.args\n"
    )
    tree = ast.parse(src)
    found = [t for node in ast.walk(tree) for t in _targets("hexiso.core.struts", node)]
    assert "hexiso.core.frames" in found
    assert "hexiso.io.config" in found
    assert "hexiso.cli.args" in found
    assert not allowed("hexiso.core.struts", "hexiso.io.config")
    assert not allowed("hexiso.reference", "hexiso.core.payload")
    assert allowed("hexiso.io.config", "hexiso.core.struts")
    assert allowed("hexiso.cli.modes", "hexiso.errors")
    # the graph branches: design and telescope do not see each other
    assert not allowed("hexiso.telescope.model", "hexiso.design.solver")
    assert not allowed("hexiso.design.solver", "hexiso.telescope.model")
