"""Benchmark: planar pushing in pymunk at 1 kHz control with a joint DMP and force coupling.

Measures simulated seconds per wall second of the full control loop of
:func:`sim.pushing.demonstrator.execute_push` (DMP step, sensory-model profile, coupling term
``K1 J^T K2 (F - F_des)``, environment tick with the compliant wrist) and, beside it, of the
bare pymunk scene (box with four support-friction points + gripper, ``Space.step`` only) as
the peer: the ratio says how much of the physics engine's speed the Python loop keeps.
Goal (issue 5): >= 100x real time.
"""

from __future__ import annotations

import statistics
import time

from _common import print_rows, row


def _loop_rate(skill, repeats: int) -> float:
    from asm.coupling import ForceCoupling
    from sim.pushing.demonstrator import execute_push, make_env

    prof = skill.profile()
    cp = ForceCoupling(K1=10.0, K2=1.0)
    rates = []
    for r in range(repeats):
        env = make_env("planar", misplacement=0.05, seed=r)
        t0 = time.perf_counter()
        res = execute_push(env, skill.dmp, profile=prof, coupling=cp, settle=0.0)
        wall = time.perf_counter() - t0
        rates.append(res.t[-1] / wall)
    return float(statistics.median(rates))


def _bare_rate(repeats: int, n_steps: int) -> float:
    from sim.pushing.planar_env import PlanarPushingEnv

    rates = []
    for r in range(repeats):
        env = PlanarPushingEnv(seed=r)
        env.reset()
        space, grip = env._scene.space, env._scene.grip
        grip.velocity = (0.0, 0.0)
        t0 = time.perf_counter()
        for _ in range(n_steps):
            space.step(0.001)
        rates.append(n_steps * 0.001 / (time.perf_counter() - t0))
    return float(statistics.median(rates))


def run(quick: bool = False) -> list[dict]:
    from sim.pushing.demonstrator import build_pushing_skill

    skill = build_pushing_skill("planar", duration=1.0 if quick else 4.0)
    repeats = 1 if quick else 7  # quick: a smoke run (run_all.py --quick)
    ours = _loop_rate(skill, repeats)
    peer = _bare_rate(repeats, 1000 if quick else 4000)
    return [
        row(
            "pymunk pushing, 1 kHz DMP + HMM-GMR F_des + coupling (sim s / wall s)",
            ours,
            peer,
            "x real time",
            ">= 100x real time (ours); peer = bare pymunk Space.step of the same scene",
        )
    ]


if __name__ == "__main__":
    import sys

    print_rows(run(quick="--quick" in sys.argv))
