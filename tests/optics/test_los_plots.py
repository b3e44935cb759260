"""The line-of-sight figures: the requirement apart from every curve, mode labels clear
of the curves."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.colors import to_rgba

from hexiso.optics.coupled import LineOfSight
from hexiso.optics.loadcases import LoadCase
from hexiso.optics.plots import (
    CONFIGURATION_STYLES,
    MARK_STYLE,
    REQUIREMENT_STYLE,
    plot_cumulative_jitter,
    plot_los_panels,
)

F = np.geomspace(0.1, 1000.0, 200)  # Hz


def _cumulative() -> dict[str, np.ndarray]:
    # Zero below 5 Hz (a PSD starting there), then rising: the shape of the study's curves.
    ramp = np.where(F >= 5.0, np.log10(F / 5.0 + 1.0), 0.0)
    return {"none": 2e-2 * ramp, "optimal": 3e-5 * ramp, "cubic": 8e-2 * ramp}


def test_requirement_is_unlike_every_configuration():
    _fig, ax = plot_cumulative_jitter(F, _cumulative(), requirement=0.007)
    (req,) = [ln for ln in ax.get_lines() if ln.get_gid() == "requirement"]
    for style in CONFIGURATION_STYLES.values():
        assert to_rgba(style["color"]) != to_rgba(req.get_color())
    assert req.get_linestyle() == "-" and req.get_linewidth() == REQUIREMENT_STYLE["lw"]
    assert req.get_ydata()[0] == 0.007
    # Labelled on the line (and in the legend), just above it.
    (text,) = [t for t in ax.texts if t.get_gid() == "requirement-label"]
    assert text.get_text().startswith("requirement 0.007 arcsec")
    assert text.get_position()[1] == pytest.approx(0.007 * 1.12)
    assert "requirement 0.007 arcsec" in [t.get_text() for t in ax.get_legend().get_texts()]
    # The frequencies where every curve is still 0 are left out.
    assert ax.get_xlim()[0] == pytest.approx(F[np.flatnonzero(F >= 5.0)[0] - 1])


def _los() -> LineOfSight:
    """Six load cases with a resonance at 200 Hz (tz and rz: none, as for the telescope)."""
    cases = ("tx", "ty", "rx", "ry", "tz", "rz")
    peak = 1e-6 / (1.0 + ((F - 200.0) / 5.0) ** 2)  # m
    motion = {}
    for c in cases:
        scale = 0.0 if c in ("tz", "rz") else 1.0
        motion[c] = {
            k: np.vstack([scale * (1 + i) * peak, 0 * peak]).astype(complex)
            for i, k in enumerate(("none", "optimal"))
        }
    return LineOfSight(F, motion, 1.0, tuple(LoadCase(c, j, 1.0) for j, c in enumerate(cases)))


def test_mode_labels_sit_above_the_panels():
    label = "200 Hz: first telescope mode (support_frame)"
    fig = plot_los_panels(_los(), annotate={label: 200.0})
    panels = [ax for ax in fig.axes if ax.get_ylabel()]
    assert len(panels) == 6
    for ax in panels:
        # No text of the mode inside the panel, where the curves are.
        assert not any("200 Hz" in t.get_text() for t in ax.texts)
        (mark,) = [ln for ln in ax.get_lines() if ln.get_gid() == f"mark:{label}"]
        assert mark.get_xdata()[0] == 200.0 and mark.get_color() == MARK_STYLE["color"]
        # The frequency is a tick label of the panel's top edge.
        (top,) = [c for c in ax.child_axes]
        assert [t.get_text() for t in top.get_xticklabels()] == ["200 Hz"]
        assert list(top.get_xticks()) == [200.0]
    # The full label once, in the figure's legend.
    assert label in [t.get_text() for t in fig.legends[0].get_texts()]
