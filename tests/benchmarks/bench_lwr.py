"""Benchmarks of the LWR-RBF sensory model (Kramberger et al. 2016, eqs. 4-13) beside peers.

No library implements LWR-RBF, so the peers are straightforward scikit-learn equivalents run
in the same process on the same data (7 recordings at the paper's library depths, 6 channels,
50 basis functions, 200 samples each):

- ``profile(params)(s)`` for one scalar ``s``: goal <= 10 µs. Peer: ``KNeighborsRegressor``
  (2 neighbours, distance-weighted) over the same table, ``predict`` for one ``[depth, s]``
  row, the standard scikit-learn way to query a nonparametric regressor.
- the same for 1000 values of ``s`` at once: goal <= 0.3 ms; same peer with 1000 rows.
- one LWR generalization query (``generalize(params)``: eq. 12, the RBF weights for a new
  depth): goal <= 30 µs. Peer: a per-query ``LinearRegression().fit(depths, weights,
  sample_weight=tricube kernel)`` over the library's weight vectors, then ``predict`` at the
  query: the same locally weighted linear regression (the benchmark checks that both give
  the same weights, max abs difference reported in the row name).

Times are medians over repeated runs. Run: ``python tests/benchmarks/bench_lwr.py``
(``--quick`` for fewer repeats).
"""

from __future__ import annotations

import sys

import numpy as np
from _common import median_time, print_rows, row
from sklearn.linear_model import LinearRegression
from sklearn.neighbors import KNeighborsRegressor

from asm.kernels import tricube
from asm.lwr_rbf import LWRRBFRegressor
from asm.synthetic import make_insertion_like_library

_SCALE = {"µs": 1e6, "ms": 1e3}


def run(quick: bool = False) -> list[dict]:
    repeat = 2 if quick else 15  # quick: a smoke run (run_all.py --quick)
    X, y, _ = make_insertion_like_library(n_samples=200)
    model = LWRRBFRegressor(n_basis=50).fit(X, y)
    h = 0.11
    knn = KNeighborsRegressor(n_neighbors=2, weights="distance").fit(X, y)
    p = model.profile([h])
    s0 = 0.37
    q1 = np.array([[h, s0]])
    s = np.linspace(0, 1, 1000)
    q = np.column_stack([np.full(1000, h), s])

    # one generalization query: 7 recordings, 6 channels, 50 basis functions
    H = model.supports_
    W = model.weights_.reshape(len(H), -1)
    bw = float(model.bandwidth_[0])
    hq = np.array([h])

    def peer_query():
        k = tricube((H[:, 0] - h) / bw)
        lr = LinearRegression().fit(H, W, sample_weight=k)
        return lr.predict(hq[None, :])[0]

    diff = float(np.abs(peer_query() - model.generalize(hq).ravel()).max())
    # (row, (ours, calls per block), (peer, calls per block), unit, goal); calls: full, quick
    cases = [
        (
            "LWR-RBF profile(params)(s), 1 scalar s, 6 ch (peer: KNeighborsRegressor"
            ".predict 1 row)",
            (lambda: p(s0), 2000, 500),
            (lambda: knn.predict(q1), 50, 20),
            "µs",
            "<= 10 µs",
        ),
        (
            "LWR-RBF profile(params)(s), 1000 s at once, 6 ch (peer: "
            "KNeighborsRegressor.predict 1000 rows)",
            (lambda: p(s), 100, 20),
            (lambda: knn.predict(q), 10, 3),
            "ms",
            "<= 0.3 ms",
        ),
        (
            f"LWR generalization query, 7 rec x 6 ch x 50 basis (peer: weighted "
            f"LinearRegression per query; max |diff| {diff:.1e})",
            (lambda: model.generalize(hq), 2000, 300),
            (peer_query, 100, 30),
            "µs",
            "<= 30 µs",
        ),
    ]
    rows = []
    for name, (f_ours, n_ours, n_ours_quick), (f_peer, n_peer, n_peer_quick), unit, goal in cases:
        ours = median_time(f_ours, n_ours if not quick else n_ours_quick, repeat) * _SCALE[unit]
        peer = median_time(f_peer, n_peer if not quick else n_peer_quick, repeat) * _SCALE[unit]
        rows.append(row(name, ours, peer, unit, goal))
    return rows


if __name__ == "__main__":
    print_rows(run(quick="--quick" in sys.argv))
