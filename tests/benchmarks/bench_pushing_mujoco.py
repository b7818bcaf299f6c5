"""Baxter pushing in MuJoCo: simulated seconds per wall second at 1 kHz control.

Run: ``python tests/benchmarks/bench_pushing_mujoco.py`` (or via ``run_all.py``). Medians over
repeated runs in this process:

- ``BaxterPushingEnv`` executing the taught 4 s push with a joint-space ``asm.dmp.DMP``
  stepped in Python at 1 kHz and the coupling term ``asm.coupling.ForceCoupling``
  (K1 = 1, K2 = I, channels Fx, Fy, Mz) against a stored force profile (the wrench of a
  first execution, looked up per tick): the full control loop of Girgin and Ugur's executions.
  (The cost does not depend on the gains; K1 = 10 drives the gripper into a protective stop
  in this arm's joint space, see models/README_baxter.md.)
  Goal: >= 10x real time. Peer: the raw ``mj_step`` rate of the same push (arm + table +
  box, the servo targets written to ``ctrl``, no other Python work per step), i.e. the
  ceiling of any Python loop.
- ``BaxterPushingEnv.step`` alone (servo targets from a precomputed trajectory), to show
  what the environment costs without the DMP and the coupling term.

Every figure is given twice: per wall-clock second (what the issue asks for) and per CPU
second of this process (``time.process_time``), which stays meaningful when other jobs
share the two cores (the wall figure then drops with the load, the CPU figure does not).
"""

from __future__ import annotations

import statistics

import mujoco
import numpy as np
from _common import clocks, print_rows, rates, row

from asm.coupling import ForceCoupling
from sim.pushing.baxter_env import BaxterPushingEnv

DT = 0.001


def _raw_rate(env: BaxterPushingEnv, q: np.ndarray) -> tuple[float, float]:
    """Bare ``mj_step`` along the same push (the servo targets written to ``ctrl``)."""
    env.reset()
    m, d = env.model, env.data
    t0 = clocks()
    for k in range(len(q)):
        d.ctrl[:7] = q[k]
        mujoco.mj_step(m, d)
    return rates(len(q) * m.opt.timestep, t0)


def _env_only(env: BaxterPushingEnv, q: np.ndarray, qd: np.ndarray) -> tuple[float, float]:
    env.reset()
    t0 = clocks()
    for k in range(len(q)):
        env.step(q[k], qd[k])
    return rates(len(q) * env.control_dt, t0)


def _dmp_coupled(
    env: BaxterPushingEnv, dmp, coupling, f_des: np.ndarray, n: int
) -> tuple[float, float]:
    obs = env.reset()
    dmp.reset()
    t0 = clocks()
    for k in range(n):
        zeta = coupling(obs.jacobian, obs.wrench, f_des[k])
        y, yd, _ = dmp.step(DT, coupling=zeta)
        obs = env.step(y, yd)
    return rates(n * DT, t0)


def run(quick: bool = False) -> list[dict]:
    from asm.dmp import DMP

    repeat = 1 if quick else 5  # quick: a smoke run (run_all.py --quick)
    # no random parts, so that every repetition runs the same physics
    env = BaxterPushingEnv(control_dt=DT, wrench_noise=0.0, placement_noise=0.0, yaw_noise=0.0)
    t, q = env.default_push_path()
    qd = np.gradient(q, t, axis=0)
    dmp = DMP(n_basis=50).fit(t, q)
    # the stored force profile: the wrench of one uncoupled execution of the DMP
    obs = env.reset()
    dmp.reset()
    f_des = []
    for _ in range(len(t)):
        y, yd, _ = dmp.step(DT)
        obs = env.step(y, yd)
        f_des.append(obs.wrench)
    f_des = np.array(f_des)
    coupling = ForceCoupling(K1=1.0, K2=1.0, channels=(0, 1, 5))
    n = len(t)

    raw, ours, bare = [], [], []
    for _ in range(repeat):  # interleaved, so that load changes hit all three alike
        raw.append(_raw_rate(env, q))
        ours.append(_dmp_coupled(env, dmp, coupling, f_des, n))
        bare.append(_env_only(env, q, qd))
    rows = []
    for i, clock in enumerate(("wall", "CPU")):
        raw_m, ours_m, bare_m = (statistics.median(r[i] for r in v) for v in (raw, ours, bare))
        rows += [
            row(
                f"Baxter pushing, DMP + ForceCoupling at 1 kHz ({clock}; peer: raw mj_step)",
                ours_m,
                raw_m,
                f"sim s / {clock} s",
                ">= 10x real time",
            ),
            row(
                f"Baxter pushing, BaxterPushingEnv.step alone ({clock}; peer: raw mj_step)",
                bare_m,
                raw_m,
                f"sim s / {clock} s",
                "orientation",
            ),
        ]
    return rows


if __name__ == "__main__":
    import sys

    print_rows(run(quick="--quick" in sys.argv))
