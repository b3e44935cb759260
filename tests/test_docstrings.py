"""The Examples sections of the docstrings, run as doctests (as pyyeti and scikit-fem do).

Every module of the package is searched for doctests (:class:`doctest.DocTestFinder`), and
each one found runs here, one test per docstring. The main public functions and classes
(:data:`MAIN_API`) must carry an ``Examples`` section that runs: a docstring that loses its
example, or an example that stops matching its output, fails a test.
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import numpy as np
import pytest

import hexiso

#: The 20 most used public functions and classes (by their references in src, tests,
#: examples and docs), each with a runnable Examples section.
MAIN_API = (
    "hexiso.response.solve.transmissibility",
    "hexiso.core.modal.modes",
    "hexiso.core.geometry.Hexapod",
    "hexiso.core.payload.RigidPayload",
    "hexiso.structure.superelement.Superelement",
    "hexiso.io.reader.SectionReader",
    "hexiso.telescope.design.TelescopeDesign",
    "hexiso.io.config.load_design",
    "hexiso.core.struts.SpringDamper",
    "hexiso.infra.cache.ModelCache",
    "hexiso.isolator.system.IsolationSystem",
    "hexiso.isolator.note.note_design",
    "hexiso.response.model.rigid_model",
    "hexiso.response.random.BasePSD",
    "hexiso.core.frames.point_transport",
    "hexiso.io.writers.to_json",
    "hexiso.core.struts.DStrut",
    "hexiso.response.statespace.state_space",
    "hexiso.core.frames.rigid_mass_matrix",
    "hexiso.design.optimize",
)


def _modules() -> list[str]:
    names = [hexiso.__name__]
    for info in pkgutil.walk_packages(hexiso.__path__, prefix="hexiso."):
        if not info.name.endswith("__main__"):
            names.append(info.name)
    return sorted(names)


def _doctests() -> list[doctest.DocTest]:
    finder = doctest.DocTestFinder(exclude_empty=True)
    found: dict[str, doctest.DocTest] = {}
    for name in _modules():
        module = importlib.import_module(name)
        for test in finder.find(module, name):
            # a re-exported object is found in every module that imports it: run it once
            if test.examples and test.name not in found:
                found[test.name] = test
    return [found[k] for k in sorted(found)]


DOCTESTS = _doctests()


@pytest.mark.parametrize("test", DOCTESTS, ids=[t.name for t in DOCTESTS])
def test_docstring_examples_run(test: doctest.DocTest, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)  # an example that writes a file writes it here
    runner = doctest.DocTestRunner(
        optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, verbose=False
    )
    report: list[str] = []
    with np.printoptions(legacy="1.25"):  # scalars print as 1.0, not np.float64(1.0)
        result = runner.run(test, out=report.append)
    assert result.failed == 0, "".join(report)


def _resolve(dotted: str) -> object:
    module, _, attr = dotted.rpartition(".")
    try:
        return getattr(importlib.import_module(module), attr)
    except ModuleNotFoundError:
        return getattr(_resolve(module), attr)


@pytest.mark.parametrize("name", MAIN_API)
def test_the_main_api_has_a_runnable_example(name: str) -> None:
    obj = _resolve(name)
    doc = obj.__doc__ or ""
    assert "Examples\n" in doc and ">>> " in doc, f"{name}: no Examples section"
    qualname = f"{obj.__module__}.{obj.__qualname__}"
    assert any(t.name == qualname for t in DOCTESTS), f"{name}: its examples are not run"
