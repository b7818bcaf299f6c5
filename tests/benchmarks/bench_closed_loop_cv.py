"""Closed-loop cross-validation: three sensory models scored by execution at six held-out depths.

Run: ``python tests/benchmarks/bench_closed_loop_cv.py`` (or via ``run_all.py``).

The paper's split (Kramberger et al. 2016, §IV) scored in closed loop: ``lwr``, ``nearest``
and ``interp-gmr`` (:func:`sim.insertion.scoring.method_model`) are fitted on the LWR-4
round-peg library (16, 14, ..., 4 cm) and each executed at the six held-out depths
(15, 13, ..., 5 cm) by :class:`sim.insertion.scoring.InsertionScorer` -- 18 insertions --
through ``cross_val_score(cv=HeldOutConditions(), scoring=scorer)``. The library and the
held-out demonstrations are recorded once before the clock starts (the scorer caches them);
the time is fitting the three models plus the 18 executions, the start of the two worker
processes included. Ours: ``n_jobs=2`` (the
executions of a fold in two joblib processes); peer: the same with ``n_jobs=1``.
"""

from __future__ import annotations

import time

from _common import print_rows, row
from sklearn.model_selection import cross_val_score

from asm.model_selection import HeldOutConditions
from sim.insertion.experiment import EVAL_DEPTHS, LIBRARY_DEPTHS
from sim.insertion.scoring import InsertionScorer, method_model

MODELS = ("lwr", "nearest", "interp-gmr")
#: the smoke run's split (``run_all.py --quick``): 3 recorded depths, 1 held out, 3 insertions
QUICK_LIBRARY, QUICK_EVAL = (0.16, 0.10, 0.04), (0.13,)


def closed_loop_cv(
    n_jobs: int, library: tuple = LIBRARY_DEPTHS, held_out: tuple = EVAL_DEPTHS
) -> tuple[float, dict[str, float]]:
    """Return the wall time (s) of the closed-loop CV and each model's score (-RMSE, N)."""
    scorer = InsertionScorer(n_jobs=n_jobs, library_depths=library)
    X, y, _ = scorer.table(held_out=held_out)  # cached after the first call
    cv = HeldOutConditions(library, held_out)
    t0 = time.perf_counter()
    scores = {
        m: float(cross_val_score(method_model(m), X, y, cv=cv, scoring=scorer)[0]) for m in MODELS
    }
    return time.perf_counter() - t0, scores


def run(quick: bool = False) -> list[dict]:
    library, held_out = (QUICK_LIBRARY, QUICK_EVAL) if quick else (LIBRARY_DEPTHS, EVAL_DEPTHS)
    # records the library and held-out demos
    InsertionScorer(library_depths=library).table(held_out=held_out)
    ours, scores = closed_loop_cv(2, library, held_out)
    peer = closed_loop_cv(1, library, held_out)[0]
    rmse = ", ".join(f"{m} {-s:.3f} N" for m, s in scores.items())
    n = len(MODELS) * len(held_out)
    return [
        row(
            f"closed-loop CV, LWR-4 round peg: {len(MODELS)} models x {len(held_out)} held-out "
            f"depths ({n} insertions; force RMSE {rmse}), n_jobs=2 (peer: n_jobs=1)",
            ours,
            peer,
            "s (wall)",
            "<= 120 s on 2 cores (issue 14); ratio ~0.5 on 2 free cores",
        ),
        row(
            "closed-loop CV: wall time per insertion (n_jobs=2)",
            ours / n,
            None,
            "s / insertion (wall)",
            "orientation",
        ),
    ]


if __name__ == "__main__":
    import sys

    print_rows(run("--quick" in sys.argv))
