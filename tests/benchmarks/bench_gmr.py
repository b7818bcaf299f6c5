"""Benchmarks of the GMR-based sensory models, side by side with their peers.

- ``profile(params)(s)`` for one scalar ``s`` (6 channels, 10 states) vs ``gmr.GMM.predict``
  for one query (same mixture parameters); goal <= 15 µs.
- the same for 1000 values of ``s`` at once; goal <= 0.3 ms.
- ``HMMGMRRegressor.fit`` on 3 recordings x 1000 samples x 6 channels, 10 states, vs
  hmmlearn's plain ``GaussianHMM(10, "full").fit`` on the same data (its defaults: k-means
  initialisation, ``n_iter=10``); goal <= 1.5x, with no singular state (smallest state
  covariance eigenvalue reported). Both run
  single-threaded (``HMMGMRRegressor`` limits BLAS to one thread internally; the peer runs
  under ``threadpool_limits(1)``), so the comparison measures the algorithms, not thread
  contention on a shared machine. A second row compares the cost per EM iteration.

Run: ``python tests/benchmarks/bench_gmr.py`` (``--quick`` for fewer repeats).
"""

from __future__ import annotations

import sys
import time
import warnings

import numpy as np
from _common import median_time, print_rows
from gmr import GMM
from hmmlearn.hmm import GaussianHMM
from threadpoolctl import threadpool_limits

from asm.hmm_gmr import HMMGMRRegressor
from asm.table import stack_table


def _interleaved(fa, fb, repeat: int) -> tuple[float, float]:
    ta, tb = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fa()
        ta.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        fb()
        tb.append(time.perf_counter() - t0)
    return float(np.median(ta)), float(np.median(tb))


def _data(n_rec: int = 3, T: int = 1000, seed: int = 0):
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, T)
    base = np.column_stack(
        [
            np.where(s < 0.2, 0.0, 20 * (s - 0.2)),  # Fz-like ramp after contact
            3 * np.sin(2 * np.pi * s),
            2 * np.cos(np.pi * s),
            0.5 * s**2,
            0.2 * np.sin(3 * np.pi * s),
            0.1 * s,
        ]
    )
    ys = [base + 0.05 * rng.normal(size=base.shape) for _ in range(n_rec)]
    return stack_table([[]] * n_rec, [s] * n_rec, ys)


def run(quick: bool = False) -> list[dict]:
    rows: list[dict] = []
    X, y = _data()
    Z = np.column_stack([X[:, -1], y])
    lengths = [1000, 1000, 1000]
    repeat = 1 if quick else 7  # quick: a smoke run (run_all.py --quick)

    # ---- fit: ours vs hmmlearn's plain GaussianHMM
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = HMMGMRRegressor(n_states=10).fit(X, y)
    D = np.diag(1 / Z.std(axis=0))  # eigenvalues compared in standardised units
    plain_failed = []
    plain_eig = []

    def plain_fit(n_iter=10):
        with threadpool_limits(1):
            try:
                h = GaussianHMM(10, "full", n_iter=n_iter, random_state=0).fit(Z, lengths)
            except ValueError as exc:  # hmmlearn's singular-state failure
                plain_failed.append(str(exc))
                return None
        plain_eig.append(np.linalg.eigvalsh(D @ h.covars_ @ D).min())
        return h

    # interleaved, so that a change of machine load hits both alike
    t_ours, t_plain = _interleaved(
        lambda: HMMGMRRegressor(n_states=10).fit(X, y), plain_fit, repeat
    )
    rows.append(
        {
            "benchmark": "HMMGMRRegressor.fit 3x1000x6, 10 states (vs GaussianHMM.fit defaults)",
            "ours": t_ours,
            "peer": t_plain,
            "unit": "s",
            "ratio": t_ours / t_plain,
            "goal": "<= 1.5",
        }
    )
    # per EM iteration (the peer stops early when its likelihood falls, so count its
    # iterations; its time includes the k-means initialisation)
    n_it = model.n_iter_
    peer_iters = []

    def plain_counted():
        h = plain_fit(n_it)
        if h is not None:
            peer_iters.append(h.monitor_.iter)

    t_plain_same = median_time(plain_counted, 1, max(1 if quick else 2, repeat // 2))
    it_peer = int(np.median(peer_iters)) if peer_iters else n_it
    rows.append(
        {
            "benchmark": (
                f"fit time per EM iteration (ours {n_it} iterations, GaussianHMM "
                f"n_iter={n_it}: {it_peer} iterations)"
            ),
            "ours": t_ours / n_it * 1e3,
            "peer": t_plain_same / it_peer * 1e3,
            "unit": "ms",
            "ratio": (t_ours / n_it) / (t_plain_same / it_peer),
            "goal": "info",
        }
    )
    ours_eig = min(np.linalg.eigvalsh(D @ c @ D).min() for c in model.hmm_.covars_)
    peer_eig = min(plain_eig) if plain_eig else float("nan")
    rows.append(
        {
            "benchmark": (
                "smallest state-covariance eigenvalue after fit, standardised units "
                f"(peer: {len(plain_failed)} failed fits)"
            ),
            "ours": float(ours_eig),
            "peer": float(peer_eig),
            "unit": "",
            "ratio": None,
            "goal": f">= reg_covar = {model.reg_covar} (no singular state)",
        }
    )

    # ---- profile: one scalar s and 1000 values vs gmr.GMM.predict
    p = model.profile()
    peer = GMM(
        n_components=10,
        priors=model.weights_,
        means=model.hmm_.means_,
        covariances=model.hmm_.covars_,
    )
    s0 = 0.437
    q1 = np.array([[s0]])
    assert np.allclose(p(s0), peer.predict([0], q1)[0], atol=1e-9)
    n_fast = 2000 if quick else 20000
    t_p1 = median_time(lambda: p(s0), n_fast, repeat)
    t_g1 = median_time(lambda: peer.predict([0], q1), 20 if quick else 200, repeat)
    rows.append(
        {
            "benchmark": "profile(params)(s), one scalar s, 6 channels, 10 states (vs gmr)",
            "ours": t_p1 * 1e6,
            "peer": t_g1 * 1e6,
            "unit": "us",
            "ratio": t_p1 / t_g1,
            "goal": "<= 15 us",
        }
    )
    s_many = np.linspace(0, 1, 1000)
    q_many = s_many[:, None]
    t_pm = median_time(lambda: p(s_many), 50 if quick else 500, repeat)
    t_gm = median_time(lambda: peer.predict([0], q_many), 5 if quick else 30, repeat)
    rows.append(
        {
            "benchmark": "profile(params)(s), 1000 values of s (vs gmr)",
            "ours": t_pm * 1e3,
            "peer": t_gm * 1e3,
            "unit": "ms",
            "ratio": t_pm / t_gm,
            "goal": "<= 0.3 ms",
        }
    )
    t_std = median_time(lambda: p.std(s0), n_fast // 4, repeat)
    rows.append(
        {
            "benchmark": "profile(params).std(s), one scalar s",
            "ours": t_std * 1e6,
            "peer": None,
            "unit": "us",
            "ratio": None,
            "goal": "info",
        }
    )
    return rows


if __name__ == "__main__":
    print_rows(run(quick="--quick" in sys.argv))
