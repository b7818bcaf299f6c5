"""DMP speed: ours vs movement_primitives 0.9.1 in the same process.

Run: ``python tests/benchmarks/bench_dmp.py`` (or via ``run_all.py``). Each figure is the
median over repeated runs (single steps are timed in blocks of many steps, the median block
time divided by the block length), ours and the peer measured alternately.

- ``CartesianDMP.fit`` on 1000 samples, 50 basis functions (peer: ``CartesianDMP.imitate``).
- one closed-loop step of a 7-D joint-space DMP with a coupling term (peer: ``DMP.step`` with
  its compiled RK4 step and a constant coupling-term object).
- one ``CartesianDMP`` step (peer: ``CartesianDMP.step``).
- open-loop rollout of 1000 steps, 7-D (peer: ``DMP.open_loop``).
- the other control-loop fast paths, for information (no peer): one ``ForceCoupling`` call
  (Girgin and Ugur, eq. 5; 6x7 Jacobian, scalar gains and three selected channels with
  diagonal gains) and one ``AdmittanceAdapter.step`` (Kramberger et al. 2016, §III-C).
"""

from __future__ import annotations

import sys

import numpy as np
from _common import median_time, print_rows

from asm.admittance import AdmittanceAdapter
from asm.coupling import ForceCoupling
from asm.dmp import DMP, CartesianDMP
from asm.quaternion import qexp, qmul

try:
    from movement_primitives.dmp import DMP as PeerDMP
    from movement_primitives.dmp import CartesianDMP as PeerCartesianDMP
except ImportError:  # pragma: no cover - the bench extra installs it
    PeerDMP = PeerCartesianDMP = None


def _median(fn, repeat: int) -> float:
    return median_time(fn, 1, repeat, warm_up=True)


def _row(name, ours, peer, unit, scale, goal):
    return {
        "benchmark": name,
        "ours": ours * scale,
        "peer": None if peer is None else peer * scale,
        "unit": unit,
        "ratio": None if peer is None else ours / peer,
        "goal": goal,
    }


def _joint_demo(n_samples=1000, n_dims=7, duration=1.0):
    t = np.linspace(0.0, duration, n_samples)
    s = t / duration
    mj = 10 * s**3 - 15 * s**4 + 6 * s**5
    k = np.arange(1, n_dims + 1)
    y = 0.3 * k * mj[:, None] + 0.1 * np.sin(np.pi * s)[:, None] ** 2 * np.cos(k * s[:, None])
    return t, y


def _cartesian_demo(n_samples=1000, duration=1.0):
    t = np.linspace(0.0, duration, n_samples)
    s = t / duration
    mj = 10 * s**3 - 15 * s**4 + 6 * s**5
    axis = np.array([0.2, 0.3, 0.9])
    axis /= np.linalg.norm(axis)
    q = qmul(qexp(0.5 * 1.2 * mj[:, None] * axis), np.array([0.0, 1.0, 0.0, 0.0]))
    p = np.column_stack((0.5 + 0.1 * mj, 0.2 * np.sin(np.pi * s), 0.4 - 0.3 * mj))
    return t, np.hstack((p, q))


class _ConstantCoupling:
    """Peer coupling-term object: constant acceleration, no velocity term."""

    def __init__(self, n):
        self.cd = np.zeros(n)
        self.cdd = np.full(n, 0.1)

    def coupling(self, y, yd):
        return self.cd, self.cdd


def run(quick: bool = False) -> list[dict]:
    repeat = 2 if quick else 31  # quick: a smoke run (run_all.py --quick)
    steps = 100 if quick else 1000
    rows = []

    # --- CartesianDMP.fit, 1000 samples, 50 basis functions
    t, Y = _cartesian_demo()
    ours = _median(lambda: CartesianDMP(n_basis=50).fit(t, Y), repeat)
    peer = None
    if PeerCartesianDMP is not None:

        def peer_fit():
            PeerCartesianDMP(execution_time=1.0, dt=t[1] - t[0], n_weights_per_dim=50).imitate(t, Y)

        peer = _median(peer_fit, max(1 if quick else 3, repeat // 3))
    rows.append(_row("CartesianDMP.fit (1000 samples, 50 basis)", ours, peer, "ms", 1e3, "<= 5 ms"))

    # --- one closed-loop step, 7-D DMP with coupling term
    tj, Yj = _joint_demo()
    dt = 0.001
    dmp = DMP(n_basis=50).fit(tj, Yj)
    zeta = np.full(7, 0.1)

    def ours_steps():
        dmp.reset()
        for _ in range(steps):
            dmp.step(dt, coupling=zeta)

    ours = _median(ours_steps, repeat) / steps
    peer = None
    if PeerDMP is not None:
        pdmp = PeerDMP(n_dims=7, execution_time=1.0, dt=dt, n_weights_per_dim=50)
        pdmp.imitate(tj, Yj)
        ct = _ConstantCoupling(7)

        def peer_steps():
            pdmp.reset()
            y, yd = pdmp.start_y.copy(), np.zeros(7)
            for _ in range(steps):
                y, yd = pdmp.step(y, yd, coupling_term=ct)

        peer = _median(peer_steps, repeat) / steps
    rows.append(_row("DMP.step, 7-D with coupling", ours, peer, "µs", 1e6, "<= 8 µs"))

    # --- the same step while phase stopping is active (no peer equivalent)
    err = np.array([0.5, -0.2, 0.1])
    dmp_s = DMP(n_basis=50, alpha_s=2.0).fit(tj, Yj)

    def ours_stopped_steps():
        dmp_s.reset()
        for _ in range(steps):
            dmp_s.step(dt, coupling=zeta, phase_error=err)

    ours = _median(ours_stopped_steps, repeat) / steps
    rows.append(
        _row("DMP.step, 7-D, coupling + phase error", ours, None, "µs", 1e6, "(information)")
    )

    # --- one CartesianDMP step
    cdmp = CartesianDMP(n_basis=50).fit(t, Y)

    def ours_csteps():
        cdmp.reset()
        for _ in range(steps):
            cdmp.step(dt)

    ours = _median(ours_csteps, repeat) / steps
    peer = None
    if PeerCartesianDMP is not None:
        pc = PeerCartesianDMP(execution_time=1.0, dt=dt, n_weights_per_dim=50)
        pc.imitate(t, Y)

        def peer_csteps():
            pc.reset()
            y, yd = pc.start_y.copy(), np.zeros(6)
            for _ in range(steps):
                y, yd = pc.step(y, yd)

        peer = _median(peer_csteps, repeat) / steps
    rows.append(_row("CartesianDMP.step", ours, peer, "µs", 1e6, "<= 15 µs"))

    # --- open-loop rollout, 1000 steps, 7-D
    tq = np.linspace(0.0, 1.0, 1001)
    ours = _median(lambda: dmp.rollout(tq), repeat)
    peer = None
    if PeerDMP is not None:
        pdmp = PeerDMP(n_dims=7, execution_time=1.0, dt=1e-3, n_weights_per_dim=50)
        pdmp.imitate(tj, Yj)
        peer = _median(pdmp.open_loop, max(1 if quick else 3, repeat // 3))
    rows.append(_row("DMP open-loop rollout, 1000 steps, 7-D", ours, peer, "ms", 1e3, "<= 3 ms"))
    rows.extend(_other_fast_paths(repeat, steps))
    return rows


def _other_fast_paths(repeat: int, steps: int) -> list[dict]:
    """ForceCoupling and AdmittanceAdapter per call (information rows, no peer)."""
    J = np.random.default_rng(0).normal(size=(6, 7))
    F, F_des = np.ones(6), np.zeros(6)
    rows = []
    for name, c in (
        ("ForceCoupling call, scalar gains", ForceCoupling(K1=10.0, K2=1.0)),
        (
            "ForceCoupling call, 3 channels",
            ForceCoupling(K1=np.ones(7), K2=np.ones(3), channels=(0, 1, 5)),
        ),
    ):

        def calls(c=c):
            for _ in range(steps):
                c(J, F, F_des)

        rows.append(_row(name, _median(calls, repeat) / steps, None, "µs", 1e6, "(information)"))
    ad = AdmittanceAdapter(mass=0.5)
    ef, et, R = np.array([1.0, 2.0, 3.0]), np.array([0.1, 0.2, 0.3]), np.eye(3)

    def ad_steps():
        ad.reset()
        for _ in range(steps):
            ad.step(1e-3, ef, et, R)

    rows.append(
        _row(
            "AdmittanceAdapter.step",
            _median(ad_steps, repeat) / steps,
            None,
            "µs",
            1e6,
            "(information)",
        )
    )
    return rows


if __name__ == "__main__":
    print_rows(run(quick="--quick" in sys.argv))
