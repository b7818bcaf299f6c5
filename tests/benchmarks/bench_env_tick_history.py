"""``InsertionEnv.step`` per tick on this tree against an older commit, in alternating subprocesses.

It needs a second checkout, so ``run_all.py`` gets rows only with ``ASM_BENCH_OLD_TREE``
set to it (else none). Usage::

    git worktree add /tmp/before f39483f      # the layout before the restructuring
    python tests/benchmarks/bench_env_tick_history.py --old /tmp/before [--rounds 5]
    ASM_BENCH_OLD_TREE=/tmp/before python tests/benchmarks/run_all.py --only env_tick

A fixed command sequence -- the tool poses of one scripted insertion at 13 cm
(:func:`sim.insertion.demonstrator.demonstrate`, seed 0, recorded once on this tree) -- is
replayed open loop through ``InsertionEnv.step`` by a fresh interpreter on either tree
(``PYTHONPATH`` = the old checkout or this one, the same virtual environment), alternating
old/new ``--rounds`` times so that load changes hit both alike. Each worker builds the
environments, replays once to warm up (numba compilation, caches), then times ``--repeat``
replays and reports its median µs per tick; the table gives the median over the rounds.

Configurations: LWR-4 round peg at 1 kHz with the numba kernels and with the NumPy path
(``compiled=False``), and the UR5 round peg at its 50 Hz default (NumPy path, 20 physics
sub-steps per tick, every limit screened at each). Besides the whole tick, the ``own``
columns subtract the time spent inside ``mujoco.mj_step`` (measured in a second, wrapped
replay), i.e. the environment's own per-tick work.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
NEW_ROOT = HERE.parent.parent
#: (label, robot, InsertionEnv keyword arguments)
CONFIGS = (
    ("lwr4 numba", "lwr4", {}),
    ("lwr4 numpy", "lwr4", {"compiled": False}),
    ("ur5 numpy (50 Hz)", "ur5", {}),
)
DEPTH = 0.13
#: the clock of every figure: this process's CPU time, which other jobs on the cores
#: disturb far less than the wall clock
clock = time.process_time


def _env_class():
    try:
        from sim.insertion.env import InsertionEnv
    except ImportError:  # the layout before the restructuring
        from sim.insertion_env import InsertionEnv
    return InsertionEnv


def _replay(env, poses: np.ndarray, wrap: bool) -> tuple[float, float, int]:
    """Replay ``poses``; return (seconds in step, seconds in mj_step, ticks)."""
    import mujoco

    env.reset()
    inside = [0.0]
    raw = mujoco.mj_step
    if wrap:

        def timed(m, d):
            t = clock()
            raw(m, d)
            inside[0] += clock() - t

        mujoco.mj_step = timed
    step, ticks = env.step, 0
    t0 = clock()
    try:
        for p in poses:
            step(p)
            ticks += 1
    except RuntimeError:  # a protective stop ends the replay (the same tick on both trees)
        pass
    finally:
        total = clock() - t0
        mujoco.mj_step = raw
    return total, inside[0], ticks


def worker(poses_file: str, repeat: int) -> None:
    """Time every configuration on the tree first on ``sys.path``; print JSON."""
    InsertionEnv = _env_class()
    poses = np.load(poses_file)
    out = {}
    for label, robot, kwargs in CONFIGS:
        env = InsertionEnv(robot, "round", DEPTH, **kwargs)
        seq = poses[robot]
        _replay(env, seq, False)  # warm-up
        whole, own = [], []
        for _ in range(repeat):
            total, _, ticks = _replay(env, seq, False)
            whole.append(total / ticks * 1e6)
            _, inside, ticks = _replay(env, seq, True)
            own.append((total - inside) / ticks * 1e6)
        out[label] = {
            "whole": statistics.median(whole),
            "own": statistics.median(own),
            "ticks": ticks,
            "compiled": bool(getattr(env, "compiled", False)),
        }
    print(json.dumps(out))


def _record(path: str) -> None:
    """Record the command sequences on this tree (tool poses of one scripted insertion)."""
    from sim.insertion.demonstrator import demonstrate
    from sim.insertion.env import InsertionEnv

    seqs = {}
    for robot in ("lwr4", "ur5"):
        env = InsertionEnv(robot, "round", DEPTH)
        demonstrate(env=env, seed=0)
        seqs[robot] = np.array([o.tcp_pose for o in env.observations[1:]])
    np.savez(path, **seqs)


def compare(old: str, rounds: int = 5, repeat: int = 3, poses: str | None = None) -> dict:
    """Alternate workers on ``old`` and on this tree; return the medians per configuration.

    Returns
    -------
    dict
        ``{label: {"old": {"whole": µs, "own": µs}, "new": {...}}}`` (CPU time per tick,
        the median over ``rounds``).
    """
    with tempfile.TemporaryDirectory() as tmp:
        poses = poses or os.path.join(tmp, "poses.npz")
        if not os.path.exists(poses):
            _record(poses)
        results: dict[str, list[dict]] = {"old": [], "new": []}
        for r in range(rounds):
            for tree, root in (("old", old), ("new", str(NEW_ROOT))):
                env = dict(os.environ, PYTHONPATH=root)
                cmd = [sys.executable, __file__, "--worker", poses, "--repeat", str(repeat)]
                res = subprocess.run(cmd, env=env, cwd=root, capture_output=True, text=True)
                if res.returncode:
                    raise RuntimeError(f"worker on {root} failed:\n{res.stderr}")
                results[tree].append(json.loads(res.stdout.strip().splitlines()[-1]))
                print(f"round {r + 1} {tree}: {res.stdout.strip()}", file=sys.stderr)
    return {
        label: {
            t: {k: statistics.median(x[label][k] for x in results[t]) for k in ("whole", "own")}
            for t in results
        }
        for label, _, _ in CONFIGS
    }


def run(quick: bool = False) -> list[dict]:
    """Rows for ``run_all.py``: only with ``ASM_BENCH_OLD_TREE`` set to the old checkout."""
    from _common import row

    old = os.environ.get("ASM_BENCH_OLD_TREE")
    if not old:
        print("bench_env_tick_history: set ASM_BENCH_OLD_TREE to compare", file=sys.stderr)
        return []
    med = compare(old, rounds=2 if quick else 5, repeat=1 if quick else 3)
    rows = []
    for label, m in med.items():
        for key, what in (("whole", "whole tick"), ("own", "tick without mj_step")):
            rows.append(
                row(
                    f"InsertionEnv.step, {label}: {what}, this tree vs {old}",
                    m["new"][key],
                    m["old"][key],
                    "µs / tick (CPU)",
                    "no slower (ratio <= 1)",
                )
            )
    return rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", required=False, help="checkout of the older commit")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="smoke run: 2 rounds of 1 replay")
    ap.add_argument("--poses", help="reuse (or create) this .npz of command sequences")
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        worker(args.worker, args.repeat)
        return
    if not args.old:
        ap.error("--old: the checkout of the older commit is required")
    if args.quick:
        args.rounds, args.repeat = 2, 1
    med = compare(args.old, args.rounds, args.repeat, args.poses)
    print(
        f"{'configuration':22s} {'old whole':>10s} {'new whole':>10s} {'ratio':>6s}   "
        f"{'old own':>8s} {'new own':>8s} {'ratio':>6s}  (µs / tick, median of {args.rounds})"
    )
    for label, m in med.items():
        o, n = m["old"], m["new"]
        print(
            f"{label:22s} {o['whole']:10.1f} {n['whole']:10.1f} {n['whole'] / o['whole']:6.3f}   "
            f"{o['own']:8.1f} {n['own']:8.1f} {n['own'] / o['own']:6.3f}"
        )


if __name__ == "__main__":
    main()
