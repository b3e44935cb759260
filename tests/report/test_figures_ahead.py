"""Figures drawn into the model cache by other processes (the study's work ahead): they
are those of a rendering at the end, byte for byte; the report writer waits for a figure
another process is drawing instead of drawing it twice; a figure that fails there is
drawn again by the writer, which names it; the figures drawn ahead are the study's."""

from __future__ import annotations

import dataclasses
import os
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.figure import Figure

from hexiso.infra.cache import ModelCache
from hexiso.infra.fork import Forked
from hexiso.report import FigureItem, FigureSpec
from hexiso.report.figcache import FIGURE_KIND, FigureCache
from hexiso.report.render import draw_free, figure_files, render_figures, study_figure_cache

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


def _item(key: str, n: int, **kwargs: object) -> FigureItem:
    return FigureItem(key, FigureSpec(curve_figure, (n,), kwargs), f"figure {key}")


def _inputs(tmp_path: Path) -> SimpleNamespace:
    settings = SimpleNamespace(vector_figures=True)
    return SimpleNamespace(model_cache=ModelCache(tmp_path / "cache"), settings=settings)


def _files(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in folder.iterdir()}


def _placed(store: FigureCache, *figures: FigureItem) -> list:
    return [(fig, store, store.key(fig)) for fig in figures]


@needs_fork
def test_figures_drawn_elsewhere_are_those_of_a_rendering_at_the_end(tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    store = study_figure_cache(inputs)
    assert store is not None
    figures = [_item("a", 1), _item("b", 2), _item("c", 3)]
    with Forked() as forked:
        assert forked.start(lambda: draw_free(_placed(store, *figures)))
        forked.wait()
    cache = inputs.model_cache
    assert sum(e.kind == FIGURE_KIND for e in cache.entries()) == 3
    later = [_item("a", 1), _item("b", 2), _item("c", 3)]
    render_figures(later, tmp_path / "report", jobs=1, cache=cache)
    assert len(cache.hits) == 3 and all("drawn" not in f.__dict__ for f in later)
    render_figures([_item("a", 1), _item("b", 2), _item("c", 3)], tmp_path / "plain", jobs=1)
    assert _files(tmp_path / "report" / "figures") == _files(tmp_path / "plain" / "figures")


@needs_fork
def test_the_report_writer_waits_for_a_figure_another_process_draws(tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    store = study_figure_cache(inputs)
    assert store is not None
    drawn = tmp_path / "pids"
    drawn.mkdir()
    slow, other = _pid_item(1, 2.0, folder=drawn), _pid_item(2, folder=drawn)
    with Forked() as forked:
        forked.start(lambda: draw_free(_placed(store, slow)))
        _wait_started(drawn, 1)
        render_figures([slow, other], tmp_path / "r", jobs=1, cache=store)
    pids = _pids(drawn)
    assert pids[1] != os.getpid() and pids[2] == os.getpid()
    # the writer waited for f1 and read it from the cache; it drew f2 and stored it
    assert len(inputs.model_cache.hits) == 1 and len(inputs.model_cache.misses) == 2


def test_a_figure_another_process_holds_is_left_to_it(tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    store = study_figure_cache(inputs)
    assert store is not None
    fig = _item("a", 1)
    key = store.key(fig)
    assert key is not None
    with inputs.model_cache.building(FIGURE_KIND, key) as mine:  # another's, say
        assert mine
        assert draw_free(_placed(store, fig, _item("b", 2))) == 1  # "b" only
        assert not store.has(key)
        store.put(key, *figure_files(fig))
    assert sum(e.kind == FIGURE_KIND for e in inputs.model_cache.entries()) == 2


def test_a_failing_figure_is_left_to_the_report_writer(tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    store = study_figure_cache(inputs)
    assert store is not None
    bad = _item("bad", 2, fail=True)
    assert draw_free(_placed(store, bad, _item("good", 1))) == 1  # skipped, not raised
    assert sum(e.kind == FIGURE_KIND for e in inputs.model_cache.entries()) == 1
    with pytest.raises(RuntimeError, match="cannot be drawn") as info:
        render_figures([bad], tmp_path / "r", jobs=1, cache=store)
    assert any("'bad'" in note for note in info.value.__notes__)


def test_nothing_is_drawn_ahead_without_a_cache(tmp_path: Path) -> None:
    from hexiso.report.ahead import figures_ahead
    from hexiso.study.inputs import load_inputs

    inputs = load_inputs(None, quick=True, cache=None)
    figures_ahead(inputs)
    assert study_figure_cache(inputs) is None


@needs_fork
def test_figures_ahead_are_the_figures_of_the_study(tmp_path: Path) -> None:
    """The figures rendered ahead (in the warm-up's process) are those the study's steps
    present: the same keys, so the study finds every one of them in the cache."""
    from hexiso.report.ahead import figures_ahead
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
