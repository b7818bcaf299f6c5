"""LWR-4 peg-in-hole in MuJoCo: simulated seconds per wall second with the whole loop at 1 kHz.

Run: ``python tests/benchmarks/bench_insertion_sim.py`` (or via ``run_all.py``). Medians over
repeated runs in this process, interleaved so that load changes hit all variants alike.

- One scripted insertion at 13 cm (``sim.insertion.demonstrator.demonstrate``: the teacher's
  admittance law in Python, DLS IK, the joint servos and physics at 1 kHz, F/T filtering,
  fault and safety checks). Goal: >= 10x real time. Peer: the raw ``mj_step`` rate of the
  same scene with the peg held inside the bore (no Python work per step, every collision
  check on).
- The same insertion replayed open loop through ``InsertionEnv.step`` (pose targets ->
  IK -> servos), with the per-tick time split into the IK, ``mj_step`` and the rest of the
  environment (observation, wrench, checks, contact culling), for the NumPy implementation
  and for the numba kernels (where the IK step is inside the kernel).
- The replay with contact culling off (all 96 side, chamfer and top-ring segments kept in the
  collision checks, instead of only those the peg can reach).
- The UR5 at its 50 Hz control rate (20 physics sub-steps per tick, every limit checked at
  each): the per-tick time with the compiled sub-step screen (the default with numba,
  :func:`sim.insertion.kernels.substep_screen`) against the NumPy sub-steps
  (``compiled=False``), the same simulation bit for bit.

The tick's history against an older commit (which cannot be imported beside this one) is
``tests/benchmarks/bench_env_tick_history.py``.

Every rate is given per wall second and per CPU second of this process
(``time.process_time``), which stays meaningful when other jobs share the cores.
"""

from __future__ import annotations

import statistics
import time

import mujoco
import numpy as np
from _common import clocks, print_rows, rates, row

from sim.insertion.demonstrator import demonstrate
from sim.insertion.env import InsertionEnv

DEPTH = 0.13


def _raw_rate(env: InsertionEnv, q_in_bore: np.ndarray, n: int) -> tuple[float, float]:
    env.reset()
    m, d = env.model, env.data
    d.qpos[: env.n_joints] = q_in_bore
    d.ctrl[: env.n_joints] = q_in_bore
    mujoco.mj_forward(m, d)
    t0 = clocks()
    for _ in range(n):
        mujoco.mj_step(m, d)
    return rates(n * m.opt.timestep, t0)


def _demo(env: InsertionEnv, seed: int) -> tuple[tuple[float, float], float, np.ndarray]:
    t0 = clocks()
    demonstrate(env=env, seed=seed)
    obs = env.observations
    sim = obs[-1].t
    poses = np.array([o.tcp_pose for o in obs])
    return rates(sim, t0), sim, poses


def _replay(env: InsertionEnv, poses: np.ndarray, split: bool = False):
    env.reset()
    timers = {"ik": 0.0, "mj_step": 0.0}
    if split:
        ik_step = env.ik.step
        raw_step = mujoco.mj_step

        def timed_ik(*a):
            t = time.perf_counter()
            out = ik_step(*a)
            timers["ik"] += time.perf_counter() - t
            return out

        def timed_step(m, d):
            t = time.perf_counter()
            raw_step(m, d)
            timers["mj_step"] += time.perf_counter() - t

        ik_step_j = env.ik.step_with_jacobian

        def timed_ik_j(*a):
            t = time.perf_counter()
            out = ik_step_j(*a)
            timers["ik"] += time.perf_counter() - t
            return out

        env.ik.step = timed_ik
        env.ik.step_with_jacobian = timed_ik_j
        mujoco.mj_step = timed_step
    try:
        t0 = clocks()
        for p in poses[1:]:
            env.step(p)
        sim_rates = rates((len(poses) - 1) * env.control_dt, t0)
        total = time.perf_counter() - t0[0]
    finally:
        if split:
            mujoco.mj_step = raw_step
            del env.ik.step
            del env.ik.step_with_jacobian
    n = len(poses) - 1
    per_tick = {k: v / n * 1e6 for k, v in timers.items()}
    per_tick["total"] = total / n * 1e6
    return sim_rates, per_tick


def run(quick: bool = False) -> list[dict]:
    repeat = 1 if quick else 5  # quick: a smoke run (run_all.py --quick)
    env = InsertionEnv("lwr4", "round", DEPTH)  # numba kernels when installed
    env_nocull = InsertionEnv("lwr4", "round", DEPTH, contact_culling=False)
    env_np = InsertionEnv("lwr4", "round", DEPTH, compiled=False)
    _, sim, poses = _demo(env, 0)  # warm-up and the trajectory to replay
    q_in_bore = env.inverse_kinematics(
        env.hole_entry_pose + np.r_[0.0, 0.0, -0.06, 0.0, 0.0, 0.0, 0.0]
    )
    ur5, ur5_np = (
        InsertionEnv("ur5", "round", DEPTH),
        InsertionEnv("ur5", "round", DEPTH, compiled=False),
    )
    _, _, poses_ur5 = _demo(ur5, 0)
    raw, demo, replay, nocull, split, split_np, sub, sub_np = [], [], [], [], [], [], [], []
    for _ in range(repeat):
        sub.append(_replay(ur5, poses_ur5)[1]["total"])
        sub_np.append(_replay(ur5_np, poses_ur5)[1]["total"])
        raw.append(_raw_rate(env_nocull, q_in_bore, 3000))
        demo.append(_demo(env, 0)[0])
        replay.append(_replay(env, poses)[0])
        nocull.append(_replay(env_nocull, poses)[0])
        split.append(_replay(env, poses, split=True)[1])
        split_np.append(_replay(env_np, poses, split=True)[1])
    rows = []
    for i, clock in enumerate(("wall", "CPU")):
        raw_m = statistics.median(r[i] for r in raw)
        demo_m = statistics.median(r[i] for r in demo)
        rep_m = statistics.median(r[i] for r in replay)
        noc_m = statistics.median(r[i] for r in nocull)
        rows += [
            row(
                f"LWR-4 round peg, scripted insertion at {DEPTH * 100:.0f} cm "
                f"({sim:.1f} s simulated), teacher + IK + physics at 1 kHz ({clock}; "
                "peer: raw mj_step, peg in the bore)",
                demo_m,
                raw_m,
                f"sim s / {clock} s",
                ">= 10x real time",
            ),
            row(
                f"LWR-4 replay through InsertionEnv.step, culling on vs off ({clock})",
                rep_m,
                noc_m,
                f"sim s / {clock} s",
                "culling faster (ratio > 1)",
            ),
        ]
    screen = "compiled screen" if ur5._k_screen is not None else "NumPy, numba not installed"
    rows.append(
        row(
            f"UR5 InsertionEnv.step per 50 Hz tick (20 sub-steps, limits at each): {screen} "
            "vs NumPy sub-steps",
            statistics.median(sub),
            statistics.median(sub_np),
            "µs / tick (wall)",
            "screen faster (ratio < 1)",
        )
    )
    path = "numba kernels" if env.compiled else "NumPy, numba not installed"
    for splits, name, keys in (
        (split_np, "NumPy path", ("ik", "mj_step", "total")),
        (split, path, ("mj_step", "total")),
    ):
        labels = {"ik": "DLS IK", "mj_step": "mj_step", "total": "whole tick"}
        tick = f"LWR-4 InsertionEnv.step per tick ({name}):"
        for key in keys:
            median = statistics.median(s[key] for s in splits)
            rows.append(
                row(f"{tick} {labels[key]}", median, None, "µs / tick (wall)", "orientation")
            )
        rest = statistics.median(s["total"] - s["ik"] - s["mj_step"] for s in splits)
        what = "observation, wrench, checks, culling" + (", IK" if "ik" not in keys else "")
        rows.append(row(f"{tick} rest ({what})", rest, None, "µs / tick (wall)", "orientation"))
    return rows


if __name__ == "__main__":
    import sys

    print_rows(run("--quick" in sys.argv))
