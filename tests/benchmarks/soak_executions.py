"""Soak: thousands of consecutive adaptive executions in one process; memory must stay flat.

Run: ``python tests/benchmarks/soak_executions.py [--n 2000] [--every 50] [--out
soak_execution_memory.png]``. Not a timing benchmark (``run_all.py`` runs only
``bench_*.py``); ``tests/test_soak_execution.py`` runs the same soak (:func:`run_soak`) and
asserts its bound (:data:`RSS_BOUND`, :data:`TRACED_BOUND`).

One execution (:func:`make_soak`): :func:`sim.insertion.execution.execute` of a short
insertion on one long-lived MuJoCo :class:`sim.insertion.env.InsertionEnv` (KUKA LWR-4,
round peg, 4 cm hole, numba kernels when installed) with one long-lived
:class:`asm.admittance.AdmittanceAdapter` (the Cartesian admittance scheme, Kramberger et
al. 2016, eqs. 14-15) and phase stopping: ``env.reset()`` (100 settling steps), then a
Cartesian DMP (15 basis functions, fitted once) that moves the peg tip 15 mm down in
0.15 s -- from 5 mm above the entry plane to 10 mm into the bore (measured force up to
about 1.8 N) -- while the adapter tracks an expected wrench ``[0, 0, f s, 0, 0, 0]`` (N,
tool frame) and the phase slows by ``1 + alpha_s ||e||^2``; at most 0.45 s, 153 to 246
control ticks at 1 kHz (by variant), with the recording (:attr:`ExecutionResult.recording`)
built; about 15 ms on an idle core.
Four variants (``f``, ``alpha_s``) cycle, so execution ``k`` must equal execution
``k - 4`` exactly (same process, same state after reset): the soak checks that nothing
leaks from one execution into the next, not only that memory stays flat.

Memory is sampled every ``every`` executions after ``gc.collect()``: the resident set size
(``/proc/self/statm``, everything the process holds: Python, numpy, MuJoCo, numba) and,
optionally, the bytes traced by :mod:`tracemalloc` (Python and numpy allocations only, but
without the allocator's and the OS's noise). The traced samples alternate by about
150 KiB with the variant run just before the sample: the environment keeps the last
execution's observations (1.8 kB per tick) until its next reset.
"""

from __future__ import annotations

import argparse
import gc
import os
import time
import tracemalloc
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "FIELDS",
    "RSS_BOUND",
    "TRACED_BOUND",
    "VARIANTS",
    "WARM_UP",
    "SoakRecord",
    "make_soak",
    "rss_bytes",
    "run_soak",
]

#: executions before the reference sample (numba compilation, the DMP's step plans, the
#: adapter's discretisation, MuJoCo's and the allocator's arenas are built by then)
WARM_UP = 200
#: largest growth of the resident set size after warm-up (bytes), 4 MiB. Justification: a
#: leak of 2.3 kB per execution grows the RSS by 4.1 MB over the 1,800 executions after
#: warm-up and fails: retaining one environment observation per execution (1.8 kB measured)
#: comes close, one execution's result arrays (42 floats per tick, 54 kB at 160 ticks) is 23
#: times over. Without a leak the RSS moves by whole allocator arenas only (measured: 0 MiB
#: over 2,000 executions)
RSS_BOUND = 4 * 2**20
#: largest growth of the memory traced by tracemalloc after warm-up (bytes), 256 KiB: it
#: fails on a leak of 150 bytes per execution over 1,800 executions (one small cache entry
#: per execution); measured without a leak: 9.5 KiB
TRACED_BOUND = 256 * 2**10
#: the cycled variants: (expected axial force slope f in N, phase-stopping gain alpha_s in 1/N^2)
VARIANTS: tuple[tuple[float, float], ...] = ((0.0, 0.01), (2.0, 0.02), (4.0, 0.03), (6.0, 0.05))

#: the figures of one execution, the columns of :attr:`SoakRecord.figures`
FIELDS = ("force_rmse", "duration", "depth_reached", "n_ticks", "success")

_PAGE = os.sysconf("SC_PAGE_SIZE")


def rss_bytes() -> int:
    """Return the resident set size of this process (bytes), from ``/proc/self/statm``."""
    with open("/proc/self/statm", encoding="ascii") as fh:
        return int(fh.read().split()[1]) * _PAGE


class _ShortSkill:
    """A skill as :func:`sim.insertion.execution.execute` reads it: DMP, reference, params.

    Parameters
    ----------
    dmp : asm.dmp.CartesianDMP
        The movement.
    force_slope : float
        The expected wrench is ``[0, 0, force_slope * s, 0, 0, 0]`` (N, tool frame) at
        progress ``s``.
    depth : float
        Target depth (m) of the execution (its success test).
    """

    def __init__(self, dmp: Any, force_slope: float, depth: float) -> None:
        self.dmp = dmp
        self.force_slope = float(force_slope)
        self.params = {"depth": float(depth)}

    def expected_wrench(self, s: float) -> NDArray[np.float64]:
        """Return the expected wrench at progress ``s`` (6,) (N, N·m)."""
        return np.array([0.0, 0.0, self.force_slope * s, 0.0, 0.0, 0.0])


def make_soak(compiled: bool | None = None) -> Callable[[int], tuple[float, ...]]:
    """Build the environment, adapter and skills of the soak; return ``execute_one(k)``.

    Parameters
    ----------
    compiled : bool or None, default=None
        The environment's per-tick implementation (:class:`InsertionEnv`'s argument).

    Returns
    -------
    callable
        ``execute_one(k)`` runs execution ``k`` (variant ``k % 4``) and returns its figures
        :data:`FIELDS`: ``force_rmse`` (N), ``duration`` (s), ``depth_reached`` (m),
        ``n_ticks``, ``success`` (0 or 1).
    """
    from asm.admittance import AdmittanceAdapter
    from asm.dmp import CartesianDMP
    from sim.insertion.env import InsertionEnv
    from sim.insertion.execution import execute

    env = InsertionEnv("lwr4", "round", depth=0.04, compiled=compiled)
    start = env.reset().tcp_pose.copy()
    tau, n = 0.15, 151
    t = np.linspace(0.0, tau, n)
    u = t / tau
    pose = np.tile(start, (n, 1))
    pose[:, 2] = start[2] - 0.015 * (10 * u**3 - 15 * u**4 + 6 * u**5)
    dmp = CartesianDMP(n_basis=15).fit(t, pose)
    skills = [_ShortSkill(dmp, f, depth=0.01) for f, _ in VARIANTS]
    adapter = AdmittanceAdapter()

    def execute_one(k: int) -> tuple[float, ...]:
        i = k % len(VARIANTS)
        res = execute(
            env,
            skills[i],
            adapter=adapter,
            alpha_s=VARIANTS[i][1],
            max_duration=3.0 * tau,
            approach_time=0.5,
        )
        return (
            float(res.force_rmse()),
            float(res.duration),
            float(res.depth_reached),
            float(len(res.t)),
            float(res.success),
        )

    return execute_one


@dataclass
class SoakRecord:
    """Memory samples of a soak and the figures of every execution.

    Attributes
    ----------
    executions : list of int
        Executions done at each sample.
    rss : list of int
        Resident set size at each sample (bytes).
    traced : list of int
        Bytes traced by tracemalloc at each sample (empty without tracing).
    figures : ndarray of shape (n, n_fields)
        The figures of every execution (:data:`FIELDS` for :func:`make_soak`'s), in order;
        allocated before the tracing starts, so the bookkeeping does not grow the traced
        memory.
    wall_time : float
        Seconds.
    """

    executions: list[int] = field(default_factory=list)
    rss: list[int] = field(default_factory=list)
    traced: list[int] = field(default_factory=list)
    figures: NDArray[np.float64] = field(default_factory=lambda: np.empty((0, 0)))
    wall_time: float = 0.0

    def growth(self, values: list[int], warm_up: int = WARM_UP) -> int:
        """Return the largest sample after ``warm_up`` executions minus the one at ``warm_up``."""
        ref = self.executions.index(warm_up)
        return int(max(values[ref:]) - values[ref])


def run_soak(
    n: int = 2000,
    every: int = 50,
    *,
    trace: bool = True,
    compiled: bool | None = None,
    execute_one: Callable[[int], tuple[float, ...]] | None = None,
    n_fields: int = len(FIELDS),
) -> SoakRecord:
    """Run ``n`` consecutive executions, sampling the memory every ``every`` of them.

    Parameters
    ----------
    n : int, default=2000
        Executions.
    every : int, default=50
        Sampling period (executions); ``WARM_UP`` should be a multiple of it.
    trace : bool, default=True
        Also sample :func:`tracemalloc.get_traced_memory` (started here, stopped at the end;
        it slows the Python allocations by about a third).
    compiled : bool or None, default=None
        Passed to :func:`make_soak`.
    execute_one : callable, optional
        Instead of :func:`make_soak`'s executions (``k -> tuple of n_fields floats``).
    n_fields : int, default=len(FIELDS)
        Figures per execution.

    Returns
    -------
    SoakRecord
        The first sample is taken before the first execution (0).
    """
    run = make_soak(compiled) if execute_one is None else execute_one
    rec = SoakRecord(figures=np.full((n, n_fields), np.nan))
    if trace:
        tracemalloc.start()
    t0 = time.perf_counter()
    try:
        for k in range(n + 1):
            if k % every == 0:
                gc.collect()
                rec.executions.append(k)
                rec.rss.append(rss_bytes())
                if trace:
                    rec.traced.append(tracemalloc.get_traced_memory()[0])
            if k < n:
                rec.figures[k] = run(k)
    finally:
        if trace:
            tracemalloc.stop()
    rec.wall_time = time.perf_counter() - t0
    return rec


def _figure(rec: SoakRecord, out: Path) -> None:
    """Write the memory-vs-execution figure: the RSS (top) and the traced memory (bottom)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ref = rec.executions.index(WARM_UP)
    x = np.array(rec.executions)
    n_rows = 2 if rec.traced else 1
    fig, axes = plt.subplots(n_rows, 1, figsize=(7.5, 2.8 * n_rows + 0.6), sharex=True)
    axes = np.atleast_1d(axes)
    mib = 2.0**20
    rss = np.array(rec.rss) / mib
    ax = axes[0]
    ax.plot(x, rss, "o-", ms=3, color="C0", label="resident set size (/proc/self/statm)")
    ax.fill_between(
        [WARM_UP, x[-1]], rss[ref], rss[ref] + RSS_BOUND / mib, color="C0", alpha=0.12,
        label=f"bound: value after warm-up + {RSS_BOUND / mib:.0f} MiB",
    )  # fmt: skip
    ax.set_ylabel("RSS (MiB)")
    ax.set_title("Soak: consecutive short LWR-4 insertions (admittance, phase stopping)")
    if rec.traced:
        kib = 1024.0
        tr = (np.array(rec.traced) - rec.traced[ref]) / kib
        ax = axes[1]
        ax.plot(x, tr, "s-", ms=3, color="C1", label="traced by tracemalloc, minus after warm-up")
        ax.axhline(TRACED_BOUND / kib, color="C1", ls="--", lw=1,
                   label=f"bound (+{TRACED_BOUND / kib:.0f} KiB)")  # fmt: skip
        ax.set_ylim(-1.0 * TRACED_BOUND / kib, 1.3 * TRACED_BOUND / kib)
        ax.set_ylabel("traced memory (KiB)")
        if tr[0] < ax.get_ylim()[0]:
            ax.annotate(f"start: {tr[0]:.0f} KiB (off scale)", (x[1], ax.get_ylim()[0]),
                        xytext=(5, 8), textcoords="offset points", fontsize=8)  # fmt: skip
    for ax in axes:
        ax.axvline(WARM_UP, color="0.5", lw=1, ls=":")
        ax.legend(fontsize=8, loc="center right")
    axes[-1].set_xlabel(f"consecutive adaptive executions (warm-up: the first {WARM_UP})")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Run the soak, print the memory curve's summary and write the figure."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=2000, help="executions (default 2000)")
    ap.add_argument("--every", type=int, default=50, help="sampling period (default 50)")
    ap.add_argument("--no-trace", action="store_true", help="RSS only (no tracemalloc)")
    ap.add_argument("--out", type=Path, default=Path("soak_execution_memory.png"))
    args = ap.parse_args(argv)
    if args.every < 1 or args.n <= WARM_UP or WARM_UP % args.every:
        ap.error(
            f"--n must exceed the warm-up ({WARM_UP} executions) and --every must divide it "
            f"(got --n {args.n} --every {args.every}): growth is measured from execution {WARM_UP}"
        )
    rec = run_soak(args.n, args.every, trace=not args.no_trace)
    mib = 2.0**20
    print(
        f"{args.n} executions in {rec.wall_time:.1f} s ({rec.wall_time / args.n * 1e3:.1f} ms each)"
    )
    ok = float(np.sum(rec.figures[:, FIELDS.index("success")]))
    print(f"successful executions: {ok:.0f} / {args.n}")
    ref = rec.executions.index(WARM_UP)
    rss = np.array(rec.rss) / mib
    print(
        f"RSS: start {rss[0]:.1f} MiB, after warm-up ({WARM_UP}) {rss[ref]:.1f} MiB, "
        f"end {rss[-1]:.1f} MiB; largest growth after warm-up "
        f"{rec.growth(rec.rss) / mib:.2f} MiB (bound {RSS_BOUND / mib:.0f} MiB)"
    )
    if rec.traced:
        tr = np.array(rec.traced) / 1024
        print(
            f"traced: after warm-up {tr[ref]:.0f} KiB, end {tr[-1]:.0f} KiB; largest growth "
            f"after warm-up {rec.growth(rec.traced) / 1024:.1f} KiB "
            f"(bound {TRACED_BOUND / 1024:.0f} KiB)"
        )
    print("samples (executions, RSS MiB, traced KiB):")
    for i, k in enumerate(rec.executions):
        t_kib = f"{rec.traced[i] / 1024:.0f}" if rec.traced else "-"
        print(f"  {k:5d}  {rec.rss[i] / mib:8.2f}  {t_kib}")
    _figure(rec, args.out)
    print(f"figure: {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
