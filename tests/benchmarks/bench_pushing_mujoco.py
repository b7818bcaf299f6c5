"""Baxter pushing in MuJoCo: simulated seconds per wall second at 1 kHz control.

Run: ``python tests/benchmarks/bench_pushing_mujoco.py`` (or via ``run_all.py``). Medians over
repeated runs in this process:

- ``BaxterPushingEnv`` executing the taught 4 s push with a joint-space ``asm.dmp.DMP``
  stepped in Python at 1 kHz and the coupling term ``asm.coupling.ForceCoupling``
  (K1 = 10, K2 = I, channels Fx, Fy, Mz) against a stored force profile (the wrench of a
  first execution, looked up per tick): the full control loop of seed 002's executions.
  Goal: >= 10x real time. Peer: the raw ``mj_step`` rate of the same scene (arm + table +
  box, servo targets held, no Python work per step), i.e. the ceiling of any Python loop.
- ``BaxterPushingEnv.step`` alone (servo targets from a precomputed trajectory), to show
  what the environment costs without the DMP and the coupling term.
"""

from __future__ import annotations

import statistics
import time

import mujoco
import numpy as np

from asm.coupling import ForceCoupling
from sim.pushing_env import BaxterPushingEnv

DT = 0.001


def _raw_rate(env: BaxterPushingEnv, n: int) -> float:
    env.reset()
    m, d = env.model, env.data
    d.ctrl[:7] = env.q_home
    t0 = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(m, d)
    return n * m.opt.timestep / (time.perf_counter() - t0)


def _env_only(env: BaxterPushingEnv, q: np.ndarray, qd: np.ndarray) -> float:
    env.reset()
    t0 = time.perf_counter()
    for k in range(len(q)):
        env.step(q[k], qd[k])
    return len(q) * env.control_dt / (time.perf_counter() - t0)


def _dmp_coupled(env: BaxterPushingEnv, dmp, coupling, f_des: np.ndarray, n: int) -> float:
    env.reset()
    dmp.reset()
    obs = env._obs
    t0 = time.perf_counter()
    for k in range(n):
        zeta = coupling(obs.jacobian, obs.wrench, f_des[k])
        y, yd, _ = dmp.step(DT, coupling=zeta)
        obs = env.step(y, yd)
    return n * DT / (time.perf_counter() - t0)


def run(quick: bool = False) -> list[dict]:
    from asm.dmp import DMP

    repeat = 2 if quick else 5
    env = BaxterPushingEnv(control_dt=DT)
    t, q = env.default_push_path()
    qd = np.gradient(q, t, axis=0)
    dmp = DMP(n_basis=50).fit(t, q)
    # the stored force profile: the wrench of one uncoupled execution
    env.reset()
    f_des = np.array([env.step(q[k], qd[k]).wrench for k in range(len(t))])
    coupling = ForceCoupling(K1=10.0, K2=1.0, channels=(0, 1, 5))
    n = len(t)

    raw = [_raw_rate(env, n) for _ in range(repeat)]
    ours = [_dmp_coupled(env, dmp, coupling, f_des, n) for _ in range(repeat)]
    bare = [_env_only(env, q, qd) for _ in range(repeat)]
    raw_m, ours_m, bare_m = (statistics.median(v) for v in (raw, ours, bare))
    return [
        {
            "benchmark": "Baxter pushing: DMP + ForceCoupling loop at 1 kHz (peer: raw mj_step)",
            "ours": ours_m,
            "peer": raw_m,
            "unit": "sim s / wall s",
            "ratio": ours_m / raw_m,
            "goal": ">= 10x real time",
        },
        {
            "benchmark": "Baxter pushing: BaxterPushingEnv.step alone (peer: raw mj_step)",
            "ours": bare_m,
            "peer": raw_m,
            "unit": "sim s / wall s",
            "ratio": bare_m / raw_m,
            "goal": "orientation",
        },
    ]


if __name__ == "__main__":
    import sys

    rows = run(quick="--quick" in sys.argv)
    for r in rows:
        print(
            f"{r['benchmark']}: ours {r['ours']:.1f} {r['unit']}, raw mj_step {r['peer']:.1f}, "
            f"ratio {r['ratio']:.3f} (goal {r['goal']})"
        )
