"""Adaptive LWR-4 insertion: simulated seconds per wall second with the whole controller.

Run: ``python tests/benchmarks/bench_insertion_execution.py`` (or via ``run_all.py``).
Medians over repeated runs in this process, interleaved.

- One execution of the LWR-generalized skill at 13 cm with ``sim.insertion.execution.execute``
  and the :class:`sim.insertion.schemes.CartesianAdmittance` scheme (Cartesian DMP step,
  the sensory model's profile, the rotated error of Kramberger et al. 2016, eqs. 14-15, the
  admittance law, phase stopping, then ``InsertionEnv.step``: DLS IK, servos, physics at
  1 kHz). Goal (issue 4): >= 10x real time. Peer: the same command sequence replayed through
  ``InsertionEnv.step`` alone (no controller), i.e. what the environment costs by itself.
- The same with the environment's NumPy implementation (``compiled=False``) beside its numba
  kernels (:mod:`sim.insertion.kernels`, the default when numba is installed).
- The controller's own time per tick (everything in ``execute`` except ``env.step``: the
  Python loop, the sensory model's profile, the scheme's command -- with the built-in
  Cartesian admittance one call of :func:`asm._control_kernels.admittance_command`, the DMP
  step, admittance law and offsets compiled with numba when installed -- the approach and
  ``env.reset``) against the environment's time per tick, medians of the same runs. Goal
  (issue 14): at most 0.5. The same without ``env.reset`` for orientation.
"""

from __future__ import annotations

import statistics
import time

import numpy as np
from _common import print_rows, row

DEPTH = 0.13


def _skill():
    from asm.skill import Skill
    from sim.insertion.demonstrator import record_library
    from sim.insertion.experiment import ExperimentConfig, _fit_models

    lib = record_library("lwr4", "round", [0.14, 0.12], seed=0, n_jobs=1)
    movement, models = _fit_models(lib, ("lwr",), None, ExperimentConfig())
    return Skill(movement, models["lwr"], [DEPTH])


def _execute(env, skill, keep: bool = False):
    """Run one execution; ``keep``: also return the commands sent (a copy per tick)."""
    from sim.insertion.execution import execute
    from sim.insertion.runs import default_adapter
    from sim.insertion.schemes import CartesianAdmittance

    spent = {"env": 0.0, "reset": 0.0, "n": 0}
    sent = []
    raw_step, raw_reset = env.step, env.reset

    def timed(pose):
        if keep:  # outside the timed runs: the copy would count as the controller's time
            sent.append(np.array(pose, dtype=float))
        t = time.perf_counter()
        out = raw_step(pose)
        spent["env"] += time.perf_counter() - t
        spent["n"] += 1
        return out

    def timed_reset(*args, **kwargs):
        t = time.perf_counter()
        out = raw_reset(*args, **kwargs)
        spent["reset"] += time.perf_counter() - t
        return out

    env.step, env.reset = timed, timed_reset
    try:
        t0 = time.perf_counter()
        scheme = CartesianAdmittance(adapter=default_adapter("lwr4"))
        execute(env, skill, scheme=scheme, alpha_s=0.03, record=False)
        wall = time.perf_counter() - t0
    finally:
        del env.step, env.reset
    n = spent["n"]  # every control tick, the approach to the start pose included
    return {
        "rate": n * env.control_dt / wall,
        "ctrl_us": (wall - spent["env"]) / n * 1e6,
        "ctrl_noreset_us": (wall - spent["env"] - spent["reset"]) / n * 1e6,
        "env_us": spent["env"] / n * 1e6,
        "reset_ms": spent["reset"] * 1e3,
        "commands": np.array(sent),
    }


def _replay(env, commands):
    env.reset()
    t0 = time.perf_counter()
    for p in commands:
        env.step(p)
    wall = time.perf_counter() - t0
    return len(commands) * env.control_dt / wall


def run(quick: bool = False) -> list[dict]:
    from sim.insertion.env import InsertionEnv

    repeat = 1 if quick else 5  # quick: a smoke run (run_all.py --quick)
    skill = _skill()
    env = InsertionEnv("lwr4", "round", depth=DEPTH)  # numba kernels when installed
    env_np = InsertionEnv("lwr4", "round", depth=DEPTH, compiled=False)
    # warm-up (plan caches, kernels) and the commands to replay
    first = _execute(env, skill, keep=True)
    _execute(env_np, skill)
    ex, ex_np, rep = [], [], []
    for _ in range(repeat):
        ex.append(_execute(env, skill))
        ex_np.append(_execute(env_np, skill))
        rep.append(_replay(env, first["commands"]))
    rate = statistics.median(e["rate"] for e in ex)
    rate_np = statistics.median(e["rate"] for e in ex_np)
    peer = statistics.median(rep)
    path = "numba kernels" if env.compiled else "NumPy (numba not installed)"
    ctrl = statistics.median(e["ctrl_us"] for e in ex)
    env_us = statistics.median(e["env_us"] for e in ex)
    # the ratio of each run (controller and env.step timed in the same execution), median:
    # robust to the load of a shared machine changing between runs
    ratio = statistics.median(e["ctrl_us"] / e["env_us"] for e in ex)
    per_tick = row(
        "LWR-4 adaptive insertion per tick: controller (execute minus env.step; Python "
        "loop, profile, fused DMP + admittance + offsets kernel, the approach, env.reset) "
        "vs env.step (peer); medians, the ratio the median of each run's",
        ctrl,
        env_us,
        "µs / tick (wall)",
        "<= 0.5",
    )
    per_tick["ratio"] = ratio
    no_reset = row(
        "LWR-4 adaptive insertion per tick: controller without env.reset (execute minus "
        "env.step and env.reset) vs env.step (peer); the ratio the median of each run's",
        statistics.median(e["ctrl_noreset_us"] for e in ex),
        env_us,
        "µs / tick (wall)",
        "orientation",
    )
    no_reset["ratio"] = statistics.median(e["ctrl_noreset_us"] / e["env_us"] for e in ex)
    return [
        row(
            f"LWR-4 adaptive insertion at {DEPTH * 100:.0f} cm: DMP + sensory model "
            f"+ eqs. 14-15 admittance + phase stopping + env at 1 kHz, env per tick by {path} "
            "(peer: env.step alone replaying the commands)",
            rate,
            peer,
            "sim s / wall s",
            ">= 10x real time",
        ),
        row(
            "LWR-4 adaptive insertion: the environment's per-tick work as numba "
            "kernels (ours, default when installed) vs its NumPy implementation (peer, "
            "compiled=False)",
            rate,
            rate_np,
            "sim s / wall s",
            "orientation (the same simulation to round-off)",
        ),
        per_tick,
        no_reset,
        row(
            "LWR-4 adaptive insertion per tick: env.step (IK, servos, mj_step, observation)",
            env_us,
            None,
            "µs / tick (wall)",
            "orientation",
        ),
        row(
            "LWR-4 adaptive insertion: env.reset per execution (in the controller's figure)",
            statistics.median(e["reset_ms"] for e in ex),
            None,
            "ms / execution (wall)",
            "orientation",
        ),
    ]


if __name__ == "__main__":
    import sys

    print_rows(run("--quick" in sys.argv))
