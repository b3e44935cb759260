"""Rendered figures in the model cache: a figure drawn from the same arguments is copied
from the cache without being drawn, its files equal to a fresh rendering; any change of
the arguments, of matplotlib's settings or of the code draws it again; a tampered entry
is rejected and drawn again; figures that cannot be keyed are never cached."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.figure import Figure

from hexiso.infra.cache import ModelCache
from hexiso.report import FigureItem, FigureSpec
from hexiso.report.figcache import FIGURE_KIND, FigureCache
from hexiso.report.render import PNG_DPI, render_figures


def resonance_figure(f: np.ndarray, zeta: float, title: str = "resonance") -> Figure:
    """A log-log resonance curve (a module-level builder, as a presenter gives)."""
    fig = Figure(figsize=(4, 3), layout="constrained")
    ax = fig.add_subplot()
    ax.loglog(f, 1 / np.abs(1 - f**2 + 2j * zeta * f))
    ax.set(title=title, xlabel="frequency ratio", ylabel="|H|")
    return fig


def _items(zeta: float = 0.05, **kwargs: object) -> list[FigureItem]:
    f = np.logspace(-1, 1, 300)
    return [
        FigureItem("curve", FigureSpec(resonance_figure, (f, zeta), kwargs), "a curve"),
        FigureItem("other", FigureSpec(resonance_figure, (f, 0.3), {"title": "b"}), "b"),
    ]


def _files(root: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in (root / "figures").iterdir()}


def _entries(cache: ModelCache) -> int:
    return sum(1 for e in cache.entries() if e.kind == FIGURE_KIND)


def test_a_second_rendering_is_copied_without_drawing(tmp_path: Path) -> None:
    cache = ModelCache(tmp_path / "cache")
    cold = _items()
    pngs = render_figures(cold, tmp_path / "a", jobs=1, cache=cache)
    assert _entries(cache) == 2 and len(cache.misses) == 2
    warm = _items()
    pngs_warm = render_figures(warm, tmp_path / "b", jobs=1, cache=cache)
    assert len(cache.hits) == 2
    assert all("drawn" not in item.__dict__ for item in warm)  # never drawn
    assert pngs_warm == pngs
    assert _files(tmp_path / "b") == _files(tmp_path / "a")
    # and equal to a rendering without any cache
    render_figures(_items(), tmp_path / "c", jobs=1)
    assert _files(tmp_path / "c") == _files(tmp_path / "a")


def test_a_change_of_arguments_settings_or_code_draws_again(tmp_path: Path) -> None:
    cache = ModelCache(tmp_path / "cache")
    render_figures(_items(), tmp_path / "a", jobs=1, cache=cache)
    # one argument (the damping of the first figure) changed: only that figure is drawn
    changed = _items(zeta=0.05 + 1e-12)
    render_figures(changed, tmp_path / "b", jobs=1, cache=cache)
    assert ["drawn" in item.__dict__ for item in changed] == [True, False]
    a, b = _files(tmp_path / "a"), _files(tmp_path / "b")
    assert b["other.png"] == a["other.png"]
    keyword = _items(title="another title")
    render_figures(keyword, tmp_path / "c", jobs=1, cache=cache)
    assert "drawn" in keyword[0].__dict__
    assert _files(tmp_path / "c")["curve.png"] != a["curve.png"]
    # matplotlib's settings and the code are part of every key
    store = FigureCache.of(cache, PNG_DPI)
    assert store is not None
    key = store.key(_items()[0])
    with matplotlib.rc_context({"lines.linewidth": 3.0}):
        restyled = FigureCache.of(cache, PNG_DPI)
        assert restyled is not None and restyled.key(_items()[0]) != key
    recoded = replace(store, code="0" * 64, _seen={})
    assert recoded.key(_items()[0]) != key
    assert replace(store, dpi=PNG_DPI + 1, _seen={}).key(_items()[0]) != key


def test_a_tampered_entry_is_drawn_again(tmp_path: Path) -> None:
    cache = ModelCache(tmp_path / "cache")
    render_figures(_items(), tmp_path / "a", jobs=1, cache=cache)
    data = next(p for p in (tmp_path / "cache" / FIGURE_KIND).rglob("data.npz"))
    raw = bytearray(data.read_bytes())
    raw[len(raw) // 2] ^= 0x10
    data.write_bytes(bytes(raw))
    again = _items()
    render_figures(again, tmp_path / "b", jobs=1, cache=cache)
    assert len(cache.rejected) == 1
    assert sum("drawn" in item.__dict__ for item in again) == 1
    assert _files(tmp_path / "b") == _files(tmp_path / "a")


def test_figures_that_cannot_be_keyed_are_rendered_and_not_cached(tmp_path: Path) -> None:
    cache = ModelCache(tmp_path / "cache")
    drawn = resonance_figure(np.logspace(-1, 1, 50), 0.1)
    local = FigureSpec(lambda: resonance_figure(np.logspace(-1, 1, 50), 0.1))
    odd = FigureSpec(resonance_figure, (np.logspace(-1, 1, 50), 0.1), {"title": object()})
    items = [
        FigureItem("drawn", drawn, "a drawn figure"),
        FigureItem("local", local, "a local builder"),
        FigureItem("odd", FigureSpec(resonance_figure, odd.args), "digestable"),
    ]
    render_figures(items, tmp_path / "a", jobs=1, cache=cache)
    assert _entries(cache) == 1  # only the third one
    assert {p.name for p in (tmp_path / "a" / "figures").iterdir()} == {
        f"{k}.{x}" for k in ("drawn", "local", "odd") for x in ("png", "svg")
    }
    store = FigureCache.of(cache, PNG_DPI)
    assert store is not None and store.key(FigureItem("x", odd, "x")) is None
    assert FigureCache.of(ModelCache.disabled(), PNG_DPI) is None


def test_png_only_figures_are_cached_apart_from_those_with_svg(tmp_path: Path) -> None:
    cache = ModelCache(tmp_path / "cache")
    render_figures(_items(), tmp_path / "a", jobs=2, cache=cache, svg=False)
    png_only = _files(tmp_path / "a")
    assert set(png_only) == {"curve.png", "other.png"}
    # the same PNG files as a rendering with SVG, serial and without a cache
    render_figures(_items(), tmp_path / "b", jobs=1)
    both = _files(tmp_path / "b")
    assert set(both) == {"curve.png", "curve.svg", "other.png", "other.svg"}
    assert {k: v for k, v in both.items() if k.endswith(".png")} == png_only
    # a PNG-only entry never serves a rendering with SVG ...
    with_svg = _items()
    render_figures(with_svg, tmp_path / "c", jobs=1, cache=cache)
    assert all("drawn" in item.__dict__ for item in with_svg)
    assert _files(tmp_path / "c") == both
    # ... and each kind serves its own
    for svg, expected, folder in ((False, png_only, "d"), (True, both, "e")):
        warm = _items()
        render_figures(warm, tmp_path / folder, jobs=1, cache=cache, svg=svg)
        assert not any("drawn" in item.__dict__ for item in warm)
        assert _files(tmp_path / folder) == expected
