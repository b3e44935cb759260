"""The model cache's warm-up: a step's ``warm`` runs in a forked process while the steps
before it run, fills the cache before the step reads it, may wait for a value an earlier
step announces, and never breaks, holds up or outlives the study."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hexiso.infra.cache import ModelCache
from hexiso.io.study import load_inputs
from hexiso.study import Step, run_study
from hexiso.study.warmup import Warmup, _channel, _Inbox

needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")

#: The cache entry the toy steps share (kind, key).
KIND, KEY = "toy", {"what": "the toy step's value"}


def _inputs(tmp_path: Path) -> Any:
    return load_inputs(None, quick=True, cache=ModelCache(tmp_path / "cache"))


def _first(announce: bool, pause_s: float = 0.0) -> Step:
    def run(ctx: Any) -> str:
        if announce:
            ctx.announce("value", 7.0)
        time.sleep(pause_s)
        return "first"

    return Step("first", "First", run)


def _warm_from_announced(inputs: Any, announced: Any) -> None:
    value = announced("first", "value")
    inputs.model_cache.put(
        KIND, KEY, {"value": np.asarray(-1.0 if value is None else value), "pid": os.getpid()}
    )


def _second(warm: Any) -> Step:
    def run(ctx: Any, first: Any) -> dict[str, float]:
        found = ctx.inputs.model_cache.get(KIND, KEY)
        if found is None:  # computed here
            return {"value": 0.0, "pid": float(os.getpid())}
        return {"value": float(found["value"]), "pid": float(found["pid"])}

    return Step("second", "Second", run, uses=("first",), warm=warm)


@needs_fork
def test_warm_fills_the_cache_with_the_announced_value_before_its_step(tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    with Warmup(inputs) as warmup:
        study = run_study(inputs, [_first(True), _second(_warm_from_announced)], warmup=warmup)
    result = study.result("second")
    assert result["value"] == 7.0  # the announced value, through the cache
    assert result["pid"] != os.getpid()  # written by the forked process
    assert warmup.warmed == ["second"] and warmup.pid is None
    assert "waiting for its warm-up" in study.record("second").timings


@needs_fork
def test_the_process_runs_niced_on_one_blas_thread(tmp_path: Path) -> None:
    """Background work: the study's own process keeps the cores it asks for."""

    def records(inputs: Any, announced: Any) -> None:
        from threadpoolctl import threadpool_info

        threads = max(p["num_threads"] for p in threadpool_info())
        inputs.model_cache.put(KIND, KEY, {"value": np.asarray(os.nice(0)), "pid": threads})

    inputs = _inputs(tmp_path)
    with Warmup(inputs) as warmup:
        study = run_study(inputs, [_first(True), _second(records)], warmup=warmup)
    nice, threads = study.result("second")["value"], study.result("second")["pid"]
    assert nice == min(os.nice(0) + 19, 19) and threads == 1


@needs_fork
def test_announced_is_none_when_the_step_finishes_without_it(tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    with Warmup(inputs) as warmup:
        study = run_study(inputs, [_first(False), _second(_warm_from_announced)], warmup=warmup)
    assert study.result("second")["value"] == -1.0


@needs_fork
def test_a_failing_warm_leaves_the_step_to_compute_itself(tmp_path: Path) -> None:
    def fails(inputs: Any, announced: Any) -> None:
        raise RuntimeError("a warm-up that fails")

    inputs = _inputs(tmp_path)
    with Warmup(inputs) as warmup:
        study = run_study(inputs, [_first(True), _second(fails)], warmup=warmup)
    assert study.result("second") == {"value": 0.0, "pid": float(os.getpid())}
    assert warmup.warmed == []


def test_nothing_is_forked_without_a_cache(tmp_path: Path) -> None:
    inputs = load_inputs(None, quick=True, cache=None)
    with Warmup(inputs) as warmup:
        study = run_study(inputs, [_first(True), _second(_warm_from_announced)], warmup=warmup)
        assert warmup.pid is None
    assert study.result("second")["value"] == 0.0


def test_a_warm_may_wait_only_for_the_steps_its_step_needs_or_uses() -> None:
    ours, theirs = _channel()
    try:
        announced = _Inbox(theirs).reader(_second(_warm_from_announced))
        with pytest.raises(ValueError, match="can wait only for the steps it needs or uses"):
            announced("telescope", "mass_properties")
    finally:
        ours.close()
        theirs.close()


@needs_fork
def test_the_process_is_killed_when_the_study_fails(tmp_path: Path) -> None:
    def sleeps(inputs: Any, announced: Any) -> None:
        time.sleep(60.0)

    seen: list[int | None] = []

    def boom(ctx: Any) -> None:
        seen.append(warmup.pid)
        raise RuntimeError("a step that fails")

    inputs = _inputs(tmp_path)
    t0 = time.perf_counter()
    with pytest.raises(RuntimeError, match="a step that fails"), Warmup(inputs) as warmup:
        run_study(inputs, [Step("first", "First", boom), _second(sleeps)], warmup=warmup)
    assert time.perf_counter() - t0 < 30.0
    (pid,) = seen
    assert pid is not None and warmup.pid is None
    with pytest.raises(ChildProcessError):  # reaped: no zombie left
        os.waitpid(pid, os.WNOHANG)


@needs_fork
def test_a_process_that_left_early_is_no_sigpipe(tmp_path: Path) -> None:
    """The process warms its step and leaves before the study announces again: writing
    to it then must not kill the study, even with SIGPIPE's default action (a library
    may restore it)."""
    script = textwrap.dedent(
        f"""
        import signal, time
        from pathlib import Path
        import numpy as np
        from hexiso.infra.cache import ModelCache
        from hexiso.io.study import load_inputs
        from hexiso.study import Step, run_study
        from hexiso.study.warmup import Warmup

        signal.signal(signal.SIGPIPE, signal.SIG_DFL)

        def first(ctx):
            time.sleep(1.0)  # the process has warmed "second" and left by now
            ctx.announce("late", 1.0)
            return 1

        def warm(inputs, announced):
            inputs.model_cache.put("toy", {{"k": 1}}, {{"x": np.zeros(1)}})

        inputs = load_inputs(None, quick=True, cache=ModelCache(Path({str(tmp_path / "c")!r})))
        steps = [Step("first", "First", first),
                 Step("second", "Second", lambda ctx, first: 2, uses=("first",), warm=warm)]
        with Warmup(inputs) as warmup:
            study = run_study(inputs, steps, warmup=warmup)
        assert warmup.warmed == ["second"], warmup.warmed
        print("study finished", study.result("second"))
        """
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, (done.returncode, done.stderr)
    assert "study finished 2" in done.stdout


@needs_fork
def test_then_runs_after_the_warm_functions_and_may_wait_for_any_step(tmp_path: Path) -> None:
    then_key = {"what": "the work after the warm functions"}

    def then(inputs: Any, announced: Any) -> None:
        value = announced("first", "value")  # "first" is no dependency of any warm
        inputs.model_cache.put(KIND, then_key, {"value": np.asarray(value)})

    def polls(ctx: Any, first: Any) -> float:
        for _ in range(600):  # the process is still running: it has a step to wait for
            found = ctx.inputs.model_cache.get(KIND, then_key)
            if found is not None:
                return float(found["value"])
            time.sleep(0.05)
        raise AssertionError("then() did not run")

    inputs = _inputs(tmp_path)
    steps = [
        _first(True),
        _second(_warm_from_announced),
        Step("third", "Third", polls, uses=("first",)),
    ]
    with Warmup(inputs, then=then) as warmup:
        study = run_study(inputs, steps, warmup=warmup)
        assert warmup.pid is not None  # not stopped when the warm functions were done
    assert study.result("third") == 7.0 and warmup.pid is None


def _then_after(pause_s: float) -> Any:
    """A ``then`` that stores its process id after ``pause_s``."""

    def then(inputs: Any, announced: Any) -> None:
        time.sleep(pause_s)
        inputs.model_cache.put(KIND, KEY, {"pid": np.asarray(os.getpid())})

    return then


@needs_fork
def test_finish_lets_the_process_end_its_work_and_kills_it_after_the_timeout(
    tmp_path: Path,
) -> None:
    inputs = _inputs(tmp_path)
    steps = [_first(False)]
    # without finish, leaving the block kills the process before its work is done
    with Warmup(inputs, then=_then_after(2.0)) as warmup:
        run_study(inputs, steps, warmup=warmup)
    assert not inputs.model_cache.has(KIND, KEY)
    with Warmup(inputs, then=_then_after(0.5)) as warmup:
        run_study(inputs, steps, warmup=warmup)
        pid = warmup.pid
        warmup.finish()
        assert warmup.pid is None
    found = inputs.model_cache.get(KIND, KEY)
    assert found is not None and int(found["pid"]) == pid
    with pytest.raises(ChildProcessError):
        os.waitpid(pid, os.WNOHANG)  # reaped
    t0 = time.monotonic()
    with Warmup(inputs, then=_then_after(60.0)) as warmup:
        run_study(inputs, steps, warmup=warmup)
        warmup.finish(timeout=0.5)
        assert warmup.pid is None
    assert time.monotonic() - t0 < 30.0
