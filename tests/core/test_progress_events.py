"""Progress events: a str with a count, and the block Lanczos solver reporting them."""

from __future__ import annotations

import json
import pickle

import numpy as np
import scipy.sparse as sp

from hexiso.core.eigen import eigenmodes
from hexiso.core.progress import ProgressEvent

# A fixed-fixed chain of N equal masses and springs: omega_j = 2 sqrt(k/m) sin(j pi / (2(N+1)))
# (the textbook discrete string, e.g. Meirovitch, Fundamentals of Vibrations, section 8.6).
N, KS, MS = 300, 1.0e4, 0.5  # -, N/m, kg


def _chain() -> tuple[sp.csc_matrix, sp.csc_matrix]:
    K = sp.diags([-KS, 2 * KS, -KS], [-1, 0, 1], shape=(N, N), format="csc")
    M = sp.identity(N, format="csc") * MS
    return K, M


def _analytic_hz(j: np.ndarray) -> np.ndarray:
    return 2 * np.sqrt(KS / MS) * np.sin(j * np.pi / (2 * (N + 1))) / (2 * np.pi)


def test_event_is_the_plain_message_with_a_count() -> None:
    e = ProgressEvent(
        "block Lanczos: 24 vectors, 3 modes converged",
        stage="block Lanczos",
        done=3,
        total=12,
        unit="modes",
        detail="24 vectors",
    )
    assert isinstance(e, str) and e == "block Lanczos: 24 vectors, 3 modes converged"
    assert f"step: {e}" == "step: block Lanczos: 24 vectors, 3 modes converged"
    assert json.dumps(e) == json.dumps(str(e))
    assert (e.stage, e.done, e.total, e.unit, e.detail) == (
        "block Lanczos",
        3,
        12,
        "modes",
        "24 vectors",
    )
    assert not e.finished
    assert ProgressEvent("x", stage="s", done=12, total=12).finished
    assert not ProgressEvent("x", stage="s", done=40).finished  # total unknown


def test_event_survives_pickling_with_its_count() -> None:
    e = ProgressEvent("m", stage="s", done=2, total=5, unit="modes", detail="d")
    back = pickle.loads(pickle.dumps(e))
    assert isinstance(back, ProgressEvent) and back == "m"
    assert (back.stage, back.done, back.total, back.unit, back.detail) == ("s", 2, 5, "modes", "d")


def test_block_lanczos_reports_events_for_n_modes() -> None:
    K, M = _chain()
    seen: list[str] = []
    f, _, _ = eigenmodes(K, M, n_modes=8, solver="superlu-sym", progress=seen.append)
    np.testing.assert_allclose(f, _analytic_hz(np.arange(1, 9)), rtol=1e-9)
    # the stage line first, a plain string (what the printers print as it is)
    assert not isinstance(seen[0], ProgressEvent) and seen[0].startswith("factorising")
    events = [m for m in seen if isinstance(m, ProgressEvent)]
    assert events and all(m in events for m in seen[1:])
    assert all(e.stage == "block Lanczos" and e.unit == "modes" for e in events)
    assert all(e.startswith("block Lanczos: ") and "vectors" in e.detail for e in events)
    assert all(e.total == 8 for e in events)  # the number wanted, known from the start
    done = [e.done for e in events]
    assert done == sorted(done) and done[0] >= 0 and done[-1] == 8
    assert events[-1].finished and not any(e.finished for e in events[:-1])
    vectors = [int(e.detail.split()[0]) for e in events]
    assert vectors == sorted(set(vectors))  # one event per block, the basis growing


def test_block_lanczos_total_is_known_at_the_end_for_f_max() -> None:
    K, M = _chain()
    f_max = 5.0  # Hz
    seen: list[str] = []
    f, _, _ = eigenmodes(K, M, f_max=f_max, solver="superlu-sym", progress=seen.append)
    j = np.arange(1, N + 1)
    expected = _analytic_hz(j)[_analytic_hz(j) <= f_max]
    np.testing.assert_allclose(f, expected, rtol=1e-9)
    events = [m for m in seen if isinstance(m, ProgressEvent)]
    assert all(e.total is None for e in events[:-1])
    last = events[-1]
    assert last.finished and last.total == last.done == f.size
    assert all(e.done <= f.size for e in events)


def test_plain_string_callback_still_receives_every_message() -> None:
    K, M = _chain()
    lines: list[str] = []

    def printer(message: str) -> None:
        lines.append(message.upper())  # any str operation

    eigenmodes(K, M, n_modes=3, solver="superlu-sym", progress=printer)
    assert lines[0].startswith("FACTORISING")
    assert any(line.startswith("BLOCK LANCZOS: ") for line in lines[1:])
