"""The note's statements about its Fig. 5 side by side with what this study computes.

The note's Fig. 5 has no numbers on its axes; its section VI makes eight statements about
the line of sight with and without the isolators. Each row of :func:`fig5_table` gives
the statement, the numbers of this study that test it, whether they agree, and the
reason for any difference.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hexiso.report.document import Table
from hexiso.response import local_peaks
from hexiso.study.steps.jitter import JitterResult

__all__ = ["fig5_rows", "fig5_table", "los_at", "los_symmetry"]

#: The note's frequency of the support frame's elastic resonance, Hz (section VI).
NOTE_FRAME_MODE_HZ = 285.0

Row = tuple[str, str, str, str]


def los_at(r: JitterResult, case: str, conf: str, fq: float) -> float:
    """The LOS of a load case and configuration at ``fq`` Hz, arcsec (interpolated)."""
    los = r.los
    return float(np.interp(fq, los.frequencies_hz, los.los_arcsec(case, conf)))


def los_symmetry(r: JitterResult) -> float:
    """Largest relative difference of the ty from the tx (ry from rx) curves."""
    los, sym = r.los, 0.0
    for a, b in (("tx", "ty"), ("rx", "ry")):
        for k in los.configurations:
            ya, yb = los.los_arcsec(a, k), los.los_arcsec(b, k)
            big = ya > 1e-3 * ya.max()
            sym = max(sym, float(np.max(np.abs(yb[big] / ya[big] - 1))))
    return sym


def _low_peaks(r: JitterResult, case: str, conf: str, below_hz: float = 5.0) -> list[float]:
    """Frequencies of the resonance peaks of a curve below ``below_hz``, Hz: local maxima
    at least 1.5 times the curve a quarter above their frequency (a resonance, not a
    ripple of the falling base-motion curve)."""
    f = r.los.frequencies_hz
    y = r.los.los_arcsec(case, conf)
    out = []
    for i in local_peaks(f, y, 20):
        if f[i] < below_hz and y[i] > 1.5 * np.interp(1.25 * f[i], f, y):
            out.append(float(f[i]))
    return out


def _reduces(r: JitterResult) -> Row:
    pts = [(c, fq) for c in ("tx", "rx") for fq in (10.0, 30.0, 100.0)]
    ok = all(los_at(r, c, "optimal", fq) < los_at(r, c, "none", fq) for c, fq in pts)
    nums = "; ".join(
        f"{c} at {fq:g} Hz {los_at(r, c, 'none', fq):.1e} -> {los_at(r, c, 'optimal', fq):.1e}"
        for c, fq in pts
    )
    return (
        "The isolator reduces the LOS jitter; it improves the image at high frequency",
        f"no isolator -> adopted, arcsec: {nums}",
        "yes" if ok else "no",
        "",
    )


def _low_frequency(r: JitterResult) -> Row:
    none, opt = los_at(r, "tx", "none", 1.0), los_at(r, "tx", "optimal", 1.0)
    has_fsm = "fsm" in r.los.configurations
    fsm = los_at(r, "tx", "fsm", 1.0) if has_fsm else float("nan")
    ok = opt > none and (not has_fsm or fsm < opt)
    return (
        "... but degrades it at low frequency, which a fast steering mirror (FSM) can fix",
        f"tx at 1 Hz: no isolator {none:.1e}, adopted {opt:.1e}"
        + (f", with the FSM {fsm:.1e} arcsec" if has_fsm else " arcsec"),
        "yes" if ok else "no",
        "a loop of a few Hz reduces but cannot remove a resonance at 1 Hz" if ok else "",
    )


def _symmetry(r: JitterResult) -> Row:
    sym = los_symmetry(r)
    return (
        "Figs. 5a and 5b are almost identical, as are 5c and 5d (symmetric payload)",
        f"largest relative difference tx/ty and rx/ry: {sym:.1e}",
        "yes" if sym < 0.01 else "no",
        "",
    )


def _translation(r: JitterResult) -> Row:
    po = float(r.los.los_arcsec("tx", "optimal").max())
    pc = float(r.los.los_arcsec("tx", "cubic").max())
    o10, c10 = los_at(r, "tx", "optimal", 10.0), los_at(r, "tx", "cubic", 10.0)
    return (
        "The optimal configuration isolates translation better than the cubic one (decoupling)",
        f"tx peak: adopted {po:.2g}, cubic {pc:.2g} arcsec; at 10 Hz {o10:.1e} against {c10:.1e}",
        "yes" if po < pc and o10 < c10 else "no",
        "the cubic isolator's CoM is far from its compliance centre: it rocks the telescope",
    )


def _rotation(r: JitterResult) -> Row:
    ratios = [los_at(r, "rx", "optimal", fq) / los_at(r, "rx", "cubic", fq) for fq in (10.0, 100.0)]
    worst = max(max(ratios), 1 / min(ratios))
    verdict = "yes" if worst <= 2 else ("partly" if worst <= 10 else "no")
    return (
        "For rotational vibration both isolators give almost the same isolation",
        "rx, adopted/cubic: "
        + ", ".join(f"{x:.2g} at {fq:g} Hz" for x, fq in zip(ratios, (10, 100), strict=True)),
        verdict,
        ""
        if verdict == "yes"
        else "the same order; the cubic design's rotational modes are lower, so above them "
        "it transmits less rotation",
    )


def _peaks(r: JitterResult) -> Row:
    pc, po = _low_peaks(r, "rx", "cubic"), _low_peaks(r, "rx", "optimal")
    ok = len(pc) == 2 and len(po) == 1
    return (
        "The cubic isolator has two resonance peaks at low frequency, the optimal one",
        "rx, peaks below 5 Hz: cubic "
        + (", ".join(f"{x:.2f}" for x in pc) + " Hz" if pc else "none")
        + "; adopted "
        + (", ".join(f"{x:.2f}" for x in po) + " Hz" if po else "none"),
        "yes" if ok else "no",
        "the adopted design's rotational modes coincide (dynamic isotropy)"
        if ok
        else "isolator modes below 5 Hz: cubic "
        + ", ".join(f"{x:.2f}" for x in _modes_below(r, "cubic"))
        + ", adopted "
        + ", ".join(f"{x:.2f}" for x in _modes_below(r, "optimal"))
        + " Hz; a mode that rides on the falling base-rotation curve shows as a shoulder, "
        "not a peak",
    )


def _modes_below(r: JitterResult, conf: str, below_hz: float = 5.0) -> list[float]:
    """The distinct isolator modes of a configuration below ``below_hz``, Hz."""
    f = np.asarray(r.isolator_modes_hz[conf], float)
    out: list[float] = []
    for x in f[f < below_hz]:
        if not out or x > out[-1] * (1 + 1e-6):
            out.append(float(x))
    return out


def _frame(r: JitterResult) -> Row:
    f = r.los.frequencies_hz
    none = r.los.los_arcsec("tx", "none")
    fp = float(f[np.argmax(none)])
    first, part = r.first_mode
    dev = fp / NOTE_FRAME_MODE_HZ - 1
    return (
        f"A peak at {NOTE_FRAME_MODE_HZ:g} Hz from the elastic resonance of the support frame",
        f"no-isolator peak {none.max():.2g} arcsec at {fp:.1f} Hz; first telescope mode "
        f"{first:.1f} Hz ({part})",
        "yes" if abs(dev) <= 0.03 and part == "support_frame" else "the mechanism",
        ""
        if abs(dev) <= 0.03
        else f"{100 * dev:+.0f} % from the note: the note does not describe its frame; this "
        "telescope's frame sets the frequency",
    )


def _axial(r: JitterResult) -> Row:
    los = r.los
    confs = los.configurations
    tx_peak = max(float(los.los_arcsec("tx", c).max()) for c in confs)
    axial = max(float(los.los_arcsec(c, k).max()) for c in ("tz", "rz") for k in confs)
    return (
        "The z and rz load cases give no LOS",
        f"largest tz/rz LOS {axial / tx_peak:.1e} of the tx peak",
        "yes" if axial < 1e-3 * tx_peak else "no",
        "",
    )


_ROWS: tuple[Callable[[JitterResult], Row], ...] = (
    _reduces,
    _low_frequency,
    _symmetry,
    _translation,
    _rotation,
    _peaks,
    _frame,
    _axial,
)


def fig5_rows(r: JitterResult) -> list[Row]:
    """One row per statement of the note about its Fig. 5 (all six load cases needed)."""
    return [row(r) for row in _ROWS]


def fig5_table(r: JitterResult) -> Table | None:
    """The note's Fig. 5 statements beside this study's numbers (None without the six
    load cases or the three configurations they compare)."""
    need_cases = {"tx", "ty", "tz", "rx", "ry", "rz"}
    need_confs = {"none", "optimal", "cubic"}
    if not need_cases <= set(r.los.image_motion_m) or not need_confs <= set(r.los.configurations):
        return None
    return Table(
        "fig5-statements",
        "The note's statements on its Fig. 5 (section VI) and this study's line of sight",
        ("statement of the note", "this study", "agrees", "reason for a difference"),
        tuple(fig5_rows(r)),
        "arcsec (object space), Hz",
        "note Fig. 5",
    )
