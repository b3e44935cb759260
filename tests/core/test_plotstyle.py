"""The figures' axis style: decade labels in plain text, the minor-tick policy, fixed
layouts in inches."""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from hexiso.core.plotstyle import (
    MINOR_DECADES,
    DecadeFormatter,
    DecadeMinorLocator,
    decade_label,
    engineering_grid,
    fixed_layout,
    log_axis,
    text_width,
)


@pytest.mark.parametrize(
    ("value", "label"),
    [
        (1e-3, "10⁻³"),
        (1.0, "10⁰"),
        (10.0, "10¹"),
        (1e5, "10⁵"),
        (1e-12, "10⁻¹²"),
        (1e-3 * (1 + 1e-12), "10⁻³"),  # round-off of a tick position
    ],
)
def test_decades_are_labelled_with_superscripts(value, label):
    assert decade_label(value) == label
    assert DecadeFormatter()(value) == label


@pytest.mark.parametrize("value", [2e-3, 5.0, 0.3, 999.0, 0.0, -10.0, math.nan, math.inf])
def test_other_values_have_no_label(value):
    assert decade_label(value) == ""


def test_minor_ticks_only_on_narrow_views():
    loc = DecadeMinorLocator()
    narrow = np.asarray(loc.tick_values(1.0, 100.0))
    # 2-9 of each of the two decades (and of the next, outside the view).
    assert {2.0, 5.0, 9.0, 20.0, 90.0} <= set(np.round(narrow, 9).tolist())
    assert not np.any(np.isclose(narrow, 10.0))  # the decades are the major ticks
    assert list(loc.tick_values(1.0, 10.0 ** (MINOR_DECADES + 0.5))) == []
    assert list(loc.tick_values(1e-15, 1.0)) == []
    assert list(DecadeMinorLocator(20.0).tick_values(1e-15, 1.0))


def _drawn(fig: Figure) -> None:
    fig.canvas.draw()  # an Agg canvas: the ticks are made


def test_log_axis_labels_decades_in_plain_text():
    fig = Figure(figsize=(4, 3))
    ax = fig.add_subplot()
    ax.loglog([1e-3, 1e2], [1.0, 1e1])
    log_axis(ax.xaxis)
    log_axis(ax.yaxis)
    engineering_grid(ax)
    _drawn(fig)
    labels = [t.get_text() for t in ax.get_xticklabels() if t.get_text()]
    assert "10⁻³" in labels and "10⁰" in labels
    assert not any("$" in t for t in labels)  # no mathtext
    # Five decades on x: no minor ticks; one decade on y: minor ticks 2-9, unlabelled.
    assert len(ax.xaxis.get_minorticklocs()) == 0
    minor_y = ax.yaxis.get_minorticklocs()
    assert len(minor_y) >= 8
    assert all(t.get_text() == "" for t in ax.yaxis.get_minorticklabels())


def test_log_axis_without_minor_ticks():
    fig = Figure(figsize=(4, 3))
    ax = fig.add_subplot()
    ax.loglog([1.0, 10.0], [1.0, 10.0])
    log_axis(ax.xaxis, minor=False)
    _drawn(fig)
    assert len(ax.xaxis.get_minorticklocs()) == 0


def test_fixed_layout_margins_in_inches():
    fig = Figure(figsize=(8.0, 5.0))
    axes = fig.subplots(2, 2)
    fixed_layout(fig, left=1.0, right=0.5, bottom=0.75, top=0.25, wspace=0.5, hspace=0.5)
    assert fig.get_layout_engine() is None
    (x0, y0), (x1, y1) = axes[1, 0].get_position().get_points() * [8.0, 5.0]
    assert x0 == pytest.approx(1.0) and y0 == pytest.approx(0.75)
    (x2, _), (x3, y3) = axes[0, 1].get_position().get_points() * [8.0, 5.0]
    assert x3 == pytest.approx(8.0 - 0.5) and y3 == pytest.approx(5.0 - 0.25)
    assert x2 - x1 == pytest.approx(0.5)  # the space between the columns, inches
    assert axes[0, 0].get_position().y0 * 5.0 - y1 == pytest.approx(0.5)  # and the rows
    # Before the axes are made, the grid's shape is given.
    fig = Figure(figsize=(8.0, 5.0))
    fixed_layout(fig, left=1.0, right=0.5, bottom=0.75, top=0.25, wspace=0.5, shape=(1, 2))
    a, b = fig.subplots(1, 2)
    assert (b.get_position().x0 - a.get_position().x1) * 8.0 == pytest.approx(0.5)


def test_text_width_grows_with_the_text():
    assert text_width([]) == 0.0
    short, long = text_width(["cubic"]), text_width(["cubic", "note Table 1 LDI design"])
    assert 0.0 < short < long < 3.0
    assert text_width(["cubic"], 20.0) == pytest.approx(2 * text_width(["cubic"], 10.0))
