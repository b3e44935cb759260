"""Figures rendered while the study runs: a finished step's figures are in the model
cache when the report is written, byte for byte a rendering at the end; a figure being
drawn by another process is waited for, not drawn twice; a failing or slow rendering
process never breaks or holds up the study, and is killed with it."""

from __future__ import annotations

import dataclasses
import functools
import os
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.figure import Figure

from hexiso.infra.cache import ModelCache
from hexiso.infra.fork import Forked
from hexiso.report import FigureItem, FigureSpec, Presentation
from hexiso.report.early import EarlyFigures
from hexiso.report.figcache import FIGURE_KIND, FigureCache
from hexiso.report.render import PNG_DPI, figure_files, render_figures, study_figure_cache
from hexiso.study import Step, StepRecord

needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")


def curve_figure(n: int, pause_s: float = 0.0, fail: bool = False) -> Figure:
    """A small figure; ``pause_s`` makes its drawing slow, ``fail`` makes it raise."""
    if fail:
        raise RuntimeError("a figure that cannot be drawn")
    time.sleep(pause_s)
    fig = Figure(figsize=(3, 2), layout="constrained")
    ax = fig.add_subplot()
    x = np.linspace(0.0, 1.0, 50)
    ax.plot(x, x**n)
    ax.set(title=f"x^{n}", xlabel="x")
    return fig


def pid_figure(n: int, folder: str, pause_s: float = 0.0) -> Figure:
    """A small figure whose drawing writes its process id into ``folder/<n>`` (and, as it
    starts, ``folder/started-<n>``)."""
    (Path(folder) / f"started-{n}").touch()
    time.sleep(pause_s)
    (Path(folder) / str(n)).write_text(str(os.getpid()))
    return curve_figure(n)


def _wait_started(folder: Path, n: int) -> None:
    """Wait until figure ``n`` is being drawn (by a forked process)."""
    deadline = time.monotonic() + 60.0
    while not (folder / f"started-{n}").exists():
        assert time.monotonic() < deadline
        time.sleep(0.01)


def _pid_item(n: int, pause_s: float = 0.0, *, folder: Path) -> FigureItem:
    """Figure ``f<n>``, drawn by :func:`pid_figure` into ``folder``."""
    spec = FigureSpec(pid_figure, (n, str(folder)), {"pause_s": pause_s})
    return FigureItem(f"f{n}", spec, f"figure {n}")


def _pids(folder: Path) -> dict[int, int]:
    """The process that drew each :func:`_pid_item` figure, by its number."""
    return {int(p.name): int(p.read_text()) for p in folder.iterdir() if p.name.isdigit()}


def _record(name: str, *figures: FigureItem) -> StepRecord:
    step = Step(name, name, lambda ctx: None)
    return StepRecord(step, Presentation(figures=figures), 0.0)


def _item(key: str, n: int, **kwargs: object) -> FigureItem:
    return FigureItem(key, FigureSpec(curve_figure, (n,), kwargs), f"figure {key}")


def _inputs(tmp_path: Path) -> SimpleNamespace:
    settings = SimpleNamespace(vector_figures=True)
    return SimpleNamespace(model_cache=ModelCache(tmp_path / "cache"), settings=settings)


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in folder.iterdir()}


@needs_fork
def test_figures_of_finished_steps_are_cached_and_equal(tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    records = [_record("one", _item("a", 1), _item("b", 2)), _record("two", _item("c", 3))]
    with Forked() as forked:
        early = EarlyFigures(inputs, forked)
        early.step_done(records[:1])
        forked.wait()  # the first process is done: the second step's figures go at once
        early.step_done(records)
        forked.wait()
    assert early.sent == ["a", "b", "c"]
    # a second run of the same steps finds them all in the cache: nothing is sent
    with Forked() as forked:
        again = EarlyFigures(inputs, forked)
        again.step_done(records[:1])
        again.step_done(records)
        assert not again.busy
    assert again.sent == []
    cache = inputs.model_cache
    assert sum(e.kind == FIGURE_KIND for e in cache.entries()) == 3
    later = [_item("a", 1), _item("b", 2), _item("c", 3)]
    render_figures(later, tmp_path / "report", jobs=1, cache=cache)
    assert len(cache.hits) == 3 and all("drawn" not in f.__dict__ for f in later)
    render_figures([_item("a", 1), _item("b", 2), _item("c", 3)], tmp_path / "plain", jobs=1)
    assert _files(tmp_path / "report" / "figures") == _files(tmp_path / "plain" / "figures")


@needs_fork
def test_a_busy_process_makes_later_figures_wait_for_the_report_writer(tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    drawn = tmp_path / "pids"
    drawn.mkdir()
    item = functools.partial(_pid_item, folder=drawn)
    slow, other = item(1, pause_s=2.0), item(2)
    with Forked() as forked:
        early = EarlyFigures(inputs, forked)
        early.step_done([_record("slow", slow)])
        assert early.busy
        early.step_done([_record("next", other)])  # waits: one process at a time
        assert early.sent == ["f1"]
        _wait_started(drawn, 1)
        # the report writer draws the waiting one and waits for the one being drawn
        render_figures([slow, other], tmp_path / "r", jobs=1, cache=early.store)
    pids = _pids(drawn)
    assert pids[1] != os.getpid() and pids[2] == os.getpid()
    assert sum(e.kind == FIGURE_KIND for e in inputs.model_cache.entries()) == 2
    # the writer waited for f1 and read it from the cache; it drew f2 and stored it
    assert len(inputs.model_cache.hits) == 1 and len(inputs.model_cache.misses) == 2


@needs_fork
def test_a_figure_another_process_is_drawing_is_skipped_and_waited_for(tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    fig = _item("a", 1)
    drawn = tmp_path / "pids"
    drawn.mkdir()
    with Forked() as forked:
        early = EarlyFigures(inputs, forked)
        assert early.store is not None
        key = early.store.key(fig)
        assert key is not None
        with inputs.model_cache.building(FIGURE_KIND, key) as mine:  # the warm-up's, say
            assert mine
            early.step_done([_record("one", fig, _pid_item(2, folder=drawn))])
            forked.wait()
            # "a" is left to the process that holds it; "f2" is drawn
            assert not early.store.has(key) and 2 in _pids(drawn)
            early.store.put(key, *figure_files(fig))
    assert sum(e.kind == FIGURE_KIND for e in inputs.model_cache.entries()) == 2


@needs_fork
def test_a_failing_figure_leaves_the_study_and_the_others_alone(tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    with Forked() as forked:
        early = EarlyFigures(inputs, forked)
        early.step_done([_record("one", _item("bad", 2, fail=True), _item("good", 1))])
        forked.wait()
    # the process skipped the failing figure and rendered the next; the report writer
    # draws the failing one again, raising its own error there
    assert sum(e.kind == FIGURE_KIND for e in inputs.model_cache.entries()) == 1
    with pytest.raises(RuntimeError, match="cannot be drawn") as info:
        render_figures([_item("bad", 2, fail=True)], tmp_path / "r", jobs=1)
    assert any("'bad'" in note for note in info.value.__notes__)


@needs_fork
def test_an_exception_of_the_study_kills_the_rendering_process(tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    drawn = tmp_path / "pids"
    drawn.mkdir()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt), Forked() as forked:
        early = EarlyFigures(inputs, forked)
        early.step_done([_record("slow", _pid_item(1, 60.0, folder=drawn))])
        _wait_started(drawn, 1)
        (process,) = forked._processes
        raise KeyboardInterrupt
    assert time.monotonic() - t0 < 30.0
    assert process.exitcode is not None  # killed and reaped
    assert not inputs.model_cache.entries()


def test_nothing_is_rendered_without_a_cache_or_when_disabled(tmp_path: Path) -> None:
    no_cache = SimpleNamespace(
        model_cache=ModelCache.disabled(), settings=SimpleNamespace(vector_figures=True)
    )
    for inputs, forked in ((no_cache, Forked()), (_inputs(tmp_path), Forked(enabled=False))):
        with forked:
            early = EarlyFigures(inputs, forked)
            early.step_done([_record("one", _item("a", 1))])
            assert early.store is None and early.sent == [] and not early.busy
    assert not (tmp_path / "cache").exists()


@needs_fork
def test_figures_ahead_are_the_figures_of_the_study(tmp_path: Path) -> None:
    """The figures rendered ahead (in the warm-up's process) are those the study's steps
    present: the same keys, so the study finds every one of them in the cache."""
    from hexiso.report.early import figures_ahead
    from hexiso.report.presenters import PresentContext, default_presenters, present_result
    from hexiso.study import default_steps, run_study
    from hexiso.study.inputs import load_inputs

    inputs = load_inputs(None, quick=True, cache=ModelCache(tmp_path / "cache"))
    settings = dataclasses.replace(inputs.settings, telescope=False)
    figures_ahead(dataclasses.replace(inputs, settings=settings))  # without the telescope
    cache = inputs.model_cache
    ahead = {e.digest for e in cache.entries() if e.kind == FIGURE_KIND}
    names = ("cubic", "optimisation", "transmissibility")
    study = run_study(inputs, [s for s in default_steps() if s.name in names])
    store = study_figure_cache(inputs)
    keys = []
    for rec in study.records:
        presentation = present_result(
            rec.step.name, rec.result, PresentContext(inputs), default_presenters()
        )
        keys += [store.key(fig) for fig in presentation.figures]
    assert len(keys) == len(ahead) >= 4
    assert all(k is not None and cache.has(FIGURE_KIND, k) for k in keys)


@needs_fork
def test_a_shared_value_sends_its_figures_once(tmp_path: Path) -> None:
    """A step's figures drawable from a value it shares before it ends are sent then,
    and not again when the step ends."""
    inputs = _inputs(tmp_path)
    with Forked() as forked:
        early = EarlyFigures(inputs, forked)
        early._from_shared = {"toy": lambda shared: [_item("a", shared["n"], pause_s=1.0)]}
        early.shared("toy", "n", 1)
        assert early.sent == ["a"] and early.busy
        early.shared("other", "n", 2)  # no figures for that step
        forked.wait()
        early.step_done([_record("toy", _item("a", 1, pause_s=1.0), _item("b", 2))])
        forked.wait()
    assert early.sent == ["a", "b"]
    assert sum(e.kind == FIGURE_KIND for e in inputs.model_cache.entries()) == 2


def test_the_telescope_figures_of_its_shared_values_are_those_of_its_presentation(
    tmp_path: Path,
) -> None:
    """The figures drawn from the telescope step's shared model and clamped modes have
    the keys of the figures its presenter gives: the report finds them in the cache."""
    from hexiso.report.presenters import (
        PresentContext,
        default_presenters,
        default_shared_figures,
        present_result,
    )
    from hexiso.study import default_steps, run_study
    from hexiso.study.inputs import load_inputs

    cache = ModelCache(tmp_path / "cache")
    inputs = load_inputs(None, quick=True, mesh_size_mm=300.0, cache=cache)
    shared: dict[str, dict[str, object]] = {}
    seen: list[list[str]] = []
    figures = default_shared_figures()["telescope"]

    def on_share(step: str, name: str, value: object) -> None:
        shared.setdefault(step, {})[name] = value
        seen.append([f.key for f in figures(shared[step])])

    steps = [s for s in default_steps() if s.name == "telescope"]
    study = run_study(inputs, steps, on_share=on_share)
    assert seen == [["telescope-mesh"], ["telescope-mesh", "telescope-modes"]]
    result = study.result("telescope")
    presented = present_result("telescope", result, PresentContext(inputs), default_presenters())
    store = FigureCache.of(cache, PNG_DPI)
    assert store is not None
    early = [store.key(f) for f in figures(shared["telescope"])]
    later = [store.key(f) for f in presented.figures]
    assert len(later) == 2 and early == later and None not in early
