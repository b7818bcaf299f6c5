"""Long runs stay flat (issue 18, section 4): the execution soak and the bounded caches.

The soak (:func:`test_memory_stays_flat_over_2000_consecutive_adaptive_executions`, marked
``slow``) runs :mod:`tests.benchmarks.soak_executions`; the figure of the same soak comes
from ``python tests/benchmarks/soak_executions.py --out soak_execution_memory.png``. The
cache tests check the module-level library caches of :mod:`sim.insertion.scoring` and
:mod:`sim.pushing.scoring`: bounded (least recently used dropped), and what one caller gets
cannot change what the next caller gets.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import sim.insertion.scoring as ins_scoring
import sim.pushing.scoring as push_scoring


def _soak_module():
    path = Path(__file__).parent / "benchmarks" / "soak_executions.py"
    spec = importlib.util.spec_from_file_location("soak_executions", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("soak_executions", module)
    spec.loader.exec_module(module)
    return module


# --------------------------------------------------------------------------- the soak
@pytest.mark.slow
def test_memory_stays_flat_over_2000_consecutive_adaptive_executions():
    """2,000 consecutive adaptive executions in one process; memory flat after warm-up.

    One execution (``soak_executions.make_soak``): ``sim.insertion.execution.execute`` on one
    long-lived MuJoCo ``InsertionEnv`` (LWR-4, round peg, 4 cm hole) with one long-lived
    ``AdmittanceAdapter`` and phase stopping -- ``env.reset()`` (100 settling steps), then a
    Cartesian DMP moving the peg tip 15 mm down in 0.15 s, from 5 mm above the entry to
    10 mm into the bore, while the adapter tracks an expected axial force ``f s`` (N) and
    the phase slows by ``1 + alpha_s ||e||^2``; 153-246 control ticks at 1 kHz, recording
    built; about 15 ms on an idle core. Four variants ``(f, alpha_s)`` cycle.

    Memory: the resident set size (``/proc/self/statm``: Python, numpy, MuJoCo, numba) every
    50 executions after ``gc.collect()``. Bound: after the 200-execution warm-up (numba
    compilation, the DMP's step plans, the allocator's arenas) it grows by at most
    ``RSS_BOUND`` = 4 MiB. Justification: a leak of 2.3 kB per execution exceeds it over
    the 1,800 executions after warm-up -- retaining one environment observation per
    execution (1.8 kB measured) comes close, one execution's result arrays (54 kB at 160
    ticks) are 23 times over -- while the RSS of a run without a leak moves by whole
    allocator arenas only (measured: 0 MiB over 2,000 executions). The soak runs in a
    fresh interpreter, so memory that earlier tests freed cannot absorb a leak. The
    tracemalloc curve of the same soak (``tests/benchmarks/soak_executions.py``, 5 x slower
    traced, so not run here) bounds the Python and numpy allocations more tightly.

    Every execution succeeds, and execution ``k`` equals execution ``k - 4`` exactly (same
    process, same state after reset): nothing carries over from one execution to the next.
    """
    soak = _soak_module()
    out = _soak_in_a_fresh_process("soak.run_soak(2000, 50, trace=False)")
    assert out["executions"][-1] == 2000 and out["shape"] == [2000, len(soak.FIELDS)]
    assert out["all_succeeded"]
    assert out["periodic"]  # execution k == execution k - 4, every figure exactly
    growth = out["growth"]
    mib = 2.0**20
    assert growth <= soak.RSS_BOUND, (
        f"RSS grew by {growth / mib:.2f} MiB after warm-up: {np.array(out['rss']) / mib}"
    )


_SCRIPT = """
import json, sys
sys.path.insert(0, {folder!r})
import numpy as np
import soak_executions as soak

kept = []

def leaky(k):
    kept.append(np.zeros(375))  # 3 kB retained per execution
    return (float(k),)

rec = {call}
f = rec.figures
period = len(soak.VARIANTS)
print(json.dumps({{
    "executions": rec.executions, "rss": rec.rss, "growth": rec.growth(rec.rss),
    "shape": list(f.shape), "wall_time": rec.wall_time,
    "all_succeeded": f.shape[1] == len(soak.FIELDS)
    and bool(np.all(f[:, soak.FIELDS.index("success")] == 1.0)),
    "periodic": bool(np.array_equal(f[period:], f[:-period])),
}}))
"""


def _soak_in_a_fresh_process(call: str) -> dict:
    """Run ``call`` (a :func:`run_soak` call) in a new interpreter; its record as a dict.

    A fresh process: the RSS of a leak is not absorbed by memory that earlier tests freed.
    """
    folder = str(Path(__file__).parent / "benchmarks")
    proc = subprocess.run(
        [sys.executable, "-c", _SCRIPT.format(folder=folder, call=call)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_the_soak_detects_the_leaks_its_bounds_are_stated_for():
    """The soak's measures fail the leaks the bounds name (a cheap stand-in execution)."""
    soak = _soak_module()
    # 3 kB retained per execution (> 2.3 kB, the RSS bound's), in a fresh process
    out = _soak_in_a_fresh_process(
        "soak.run_soak(2000, 50, trace=False, execute_one=leaky, n_fields=1)"
    )
    assert out["growth"] > soak.RSS_BOUND  # 1,800 x 3.1 kB = 5.6 MB > 4 MiB
    kept = []

    def leaky_small(k):
        kept.append(np.zeros(20))  # 272 bytes retained per execution, traced
        return (float(k),)

    rec = soak.run_soak(2000, 50, trace=True, execute_one=leaky_small, n_fields=1)
    # 1,800 x (160 bytes of data + the array's header) > 256 KiB
    assert rec.growth(rec.traced) > soak.TRACED_BOUND
    assert rec.growth(rec.traced) == pytest.approx(1800 * (160 + 112 + 8), rel=0.25)


def test_rss_is_read_from_proc_self_statm():
    soak = _soak_module()
    before = soak.rss_bytes()
    block = np.ones(64 * 2**20 // 8)  # 64 MiB, touched
    grown = soak.rss_bytes() - before
    del block
    assert 48 * 2**20 <= grown <= 80 * 2**20


# --------------------------------------------------------------------------- the caches
@pytest.fixture
def insertion_caches(monkeypatch):
    """Fresh library caches, and a recorder that counts its calls (no simulation)."""
    libs = ins_scoring._LRUCache(ins_scoring.LIBRARY_CACHE_SIZE)
    monkeypatch.setattr(ins_scoring, "_LIBRARIES", libs)
    calls = []

    def record_library(robot, peg, depths, seed=0, n_jobs=1, physics=None):
        calls.append(seed)
        return SimpleNamespace(wrench=np.full((3, 6), float(seed)), demos=[seed])

    import sim.insertion.demonstrator as demonstrator

    monkeypatch.setattr(demonstrator, "record_library", record_library)
    return libs, calls


def test_the_library_cache_is_bounded_and_drops_the_least_recently_used(insertion_caches):
    libs, calls = insertion_caches
    size = ins_scoring.LIBRARY_CACHE_SIZE
    assert size == 4
    for seed in range(size + 3):
        ins_scoring.InsertionScorer(seed=seed).recorded_library()
        assert len(libs) == min(seed + 1, size)
    assert calls == list(range(size + 3))
    assert [k[3] for k in libs.keys()] == [3, 4, 5, 6]  # seeds 0-2 dropped, oldest first
    ins_scoring.InsertionScorer(seed=3).recorded_library()  # a hit: no new recording ...
    assert calls == list(range(size + 3))
    ins_scoring.InsertionScorer(seed=7).recorded_library()  # ... and 3 is now the newest
    assert [k[3] for k in libs.keys()] == [4, 5, 6, 3, 7][-size:]
    ins_scoring.InsertionScorer(seed=0).recorded_library()  # dropped: recorded again
    assert calls[-1] == 0 and len(libs) == size


def test_mutating_a_cached_library_does_not_reach_the_next_caller(insertion_caches):
    _, calls = insertion_caches
    first = ins_scoring.InsertionScorer(seed=5).recorded_library()  # recorded now
    first.wrench[:] = -1.0
    first.demos.append("mine")
    second = ins_scoring.InsertionScorer(seed=5).recorded_library()  # from the cache
    second.wrench[0, 0] = 99.0
    third = ins_scoring.InsertionScorer(seed=5).recorded_library()
    assert calls == [5]
    for lib in (second, third):
        assert lib.demos == [5]
    np.testing.assert_array_equal(third.wrench, np.full((3, 6), 5.0))
    assert second is not third


def test_a_recorded_library_is_copied_for_the_next_scorer(monkeypatch):
    # the real recorder: Demonstrations (arrays, metadata) survive the copy intact
    monkeypatch.setattr(ins_scoring, "_LIBRARIES", ins_scoring._LRUCache(2))
    a = ins_scoring.InsertionScorer(library_depths=(0.14, 0.12)).recorded_library()
    X0, y0, _ = a.to_table()
    n = len(a.demos)
    assert n == 2
    assert not a.demos[0].wrench.flags.writeable  # a Demonstration's arrays are read-only
    # what a careless caller may still do: change the metadata's dicts and lists
    a.demos[0].metadata["robot"] = "mine"
    a.demos[1].metadata["teacher"]["offset"].append(1.0)
    b = ins_scoring.InsertionScorer(library_depths=(0.14, 0.12)).recorded_library()
    assert len(b.demos) == n and b.demos[0].metadata["robot"] == "lwr4"
    assert len(b.demos[1].metadata["teacher"]["offset"]) == 2
    X1, y1, _ = b.to_table()
    np.testing.assert_array_equal(X1, X0)
    np.testing.assert_array_equal(y1, y0)


def test_the_held_out_cache_is_bounded(monkeypatch):
    held = ins_scoring._LRUCache(ins_scoring.HELD_OUT_CACHE_SIZE)
    monkeypatch.setattr(ins_scoring, "_HELD_OUT", held)
    for k in range(3 * ins_scoring.HELD_OUT_CACHE_SIZE):
        held.put(("lwr4", "round", 0.13, 0, k), np.arange(3.0))
    assert len(held) == ins_scoring.HELD_OUT_CACHE_SIZE == 12
    assert held.keys()[0][4] == 24  # the newest twelve


@pytest.fixture
def skill_caches(monkeypatch):
    cache = push_scoring.LRUCache(push_scoring.SKILL_CACHE_SIZE)
    monkeypatch.setattr(push_scoring, "_SKILLS", cache)
    calls = []

    def build_pushing_skill(env, final_wrist_angle, n_demos, seed, env_kwargs=None):
        calls.append((final_wrist_angle, seed))
        return SimpleNamespace(target=np.array([final_wrist_angle, 0.0, 0.0]), demos=[seed])

    import sim.pushing.demonstrator as demonstrator

    monkeypatch.setattr(demonstrator, "build_pushing_skill", build_pushing_skill)
    return cache, calls


def test_the_skill_cache_is_bounded(skill_caches):
    cache, calls = skill_caches
    assert push_scoring.SKILL_CACHE_SIZE == 6
    for seed in range(4):  # 3 wrist angles each: 12 skills built, 6 kept
        push_scoring.PushingScorer(seed=seed).skills()
        assert len(cache) == min(3 * (seed + 1), 6)
    assert len(calls) == 12
    assert [k[-1] for k in cache.keys()] == [2, 12, 22, 3, 13, 23]  # seeds 2 and 3 kept
    push_scoring.PushingScorer(seed=3).skills()
    assert len(calls) == 12  # hits


def test_mutating_a_cached_skill_does_not_reach_the_next_caller(skill_caches):
    _, calls = skill_caches
    first = push_scoring.PushingScorer(seed=1).skills()
    first[0.95].target[:] = np.nan
    first[0.95].demos.clear()
    second = push_scoring.PushingScorer(seed=1).skills()
    assert len(calls) == 3
    np.testing.assert_array_equal(second[0.95].target, [0.95, 0.0, 0.0])
    assert second[0.95].demos == [11]
    second[0.7].target[0] = -1.0
    assert push_scoring.PushingScorer(seed=1).skills()[0.7].target[0] == 0.7
