"""The model cache's warm-up: a step's ``warm`` runs in a forked process while the steps
before it run; the step finds its entry in the cache, or waits for the entry being built
and reads it (built once); a failing warm-up never breaks the study."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from hexiso.infra.arrays import pack, unpack
from hexiso.infra.cache import ModelCache
from hexiso.infra.fork import Forked
from hexiso.study import Step, run_study
from hexiso.study.inputs import load_inputs
from hexiso.study.warmup import warm_up

needs_fork = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")

#: The cache entry the toy steps share (kind, key).
KIND, KEY = "toy", {"what": "the toy step's value"}


@dataclass(frozen=True)
class Toy:
    """The toy entry: who built it."""

    pid: int
    nice: int


def _inputs(tmp_path: Path) -> Any:
    return load_inputs(None, quick=True, cache=ModelCache(tmp_path / "cache"))


def _toy(inputs: Any, pause_s: float = 0.0) -> Toy:
    """The toy entry, built (slowly) by the calling process when the cache lacks it."""

    def build() -> Toy:
        time.sleep(pause_s)
        return Toy(os.getpid(), os.nice(0))

    return inputs.model_cache.get_or_build(KIND, KEY, build, pack, lambda a: unpack(Toy, a)).value


def _steps(warm: Any) -> list[Step]:
    first = Step("first", "First", lambda ctx: time.sleep(0.2))
    second = Step(
        "second", "Second", lambda ctx, first: _toy(ctx.inputs), uses=("first",), warm=warm
    )
    return [first, second]


@needs_fork
def test_the_step_reads_what_its_warm_built_in_the_niced_process(tmp_path: Path) -> None:
    inputs = _inputs(tmp_path)
    steps = _steps(lambda inputs: _toy(inputs, pause_s=1.0))  # still building when asked
    with Forked(nice=19) as forked:
        assert warm_up(forked, inputs, steps)
        study = run_study(inputs, steps)
    toy = study.result("second")
    assert toy.pid != os.getpid()  # built by the forked process; the step waited for it
    assert toy.nice == min(os.nice(0) + 19, 19)
    assert len(inputs.model_cache.hits) == 1 and not inputs.model_cache.rejected


@needs_fork
def test_a_failing_warm_leaves_the_step_to_compute_itself(tmp_path: Path) -> None:
    def fails(inputs: Any) -> None:
        raise RuntimeError("a warm-up that fails")

    inputs = _inputs(tmp_path)
    steps = _steps(fails)
    with Forked(nice=19) as forked:
        assert warm_up(forked, inputs, steps)
        study = run_study(inputs, steps)
    assert study.result("second").pid == os.getpid()


def test_nothing_is_forked_without_a_cache_or_a_warm_function(tmp_path: Path) -> None:
    with Forked() as forked:
        no_cache = load_inputs(None, quick=True, cache=None)
        assert not warm_up(forked, no_cache, _steps(lambda inputs: None))
        assert not warm_up(forked, _inputs(tmp_path), _steps(None))
        assert not forked.busy


@needs_fork
def test_then_runs_after_the_warm_functions(tmp_path: Path) -> None:
    order = tmp_path / "order"

    def warm(inputs: Any) -> None:
        time.sleep(0.3)
        with order.open("a") as fh:
            fh.write("warm ")

    def then(inputs: Any) -> None:
        with order.open("a") as fh:
            fh.write("then")

    inputs = _inputs(tmp_path)
    with Forked() as forked:
        assert warm_up(forked, inputs, _steps(warm), then=then)
        forked.wait(timeout=60.0)
    assert order.read_text() == "warm then"


@needs_fork
def test_the_warm_up_waits_for_the_telescope_model_the_study_stores(tmp_path: Path) -> None:
    """The mounted payload's search needs the telescope's mass properties: the warm-up
    reads the model the telescope step stores (waiting for it), and the optimisation step
    then finds every search in the cache."""
    from hexiso.study import default_steps

    inputs = _inputs(tmp_path)
    steps = [s for s in default_steps() if s.name in ("telescope", "optimisation")]
    with Forked(nice=19) as forked:
        warm_up(forked, inputs, steps)
        study = run_study(inputs, steps)
    cache = inputs.model_cache
    assert cache.misses[0].startswith("telescope/")  # the study built it
    # the first search, started at once by the warm-up, was read (or waited for) by the
    # step; which of the others each process ran depends on the machine's load
    assert sum(n.startswith("search/") for n in cache.hits) >= 1
    assert study.result("optimisation").mounted is not None
