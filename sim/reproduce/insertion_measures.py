"""Measures of the peg-in-hole observations (Kramberger et al. 2016, §IV, Figs. 7-10).

Every measure reads the rows of :func:`sim.insertion.experiment.run_insertion_experiment`
(one per setup, method and held-out depth; :func:`sim.insertion.summary.result_row`) or its
iterative-learning table (``insertion_ilc.csv``, one row per repetition), for one setup
``(robot, peg)``. Forces are the three force channels; RMS values in N.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "SETUPS",
    "duration_ratio",
    "ilc_last_over_first",
    "insertion_seed",
    "mean_force_rmse",
    "precondition_demos",
    "prediction_ratio",
    "read_ilc_rows",
    "split_details",
    "spread_and_change",
    "stop_counts",
    "tracking_over_gap",
]

#: the three setups of Kramberger et al. 2016, §IV: label -> (robot, peg)
SETUPS = {
    "LWR-4 round": ("lwr4", "round"),
    "LWR-4 square": ("lwr4", "square"),
    "UR5 round": ("ur5", "round"),
}


def _sel(rows: Sequence[dict], robot: str, peg: str, method: str) -> list[dict]:
    return [r for r in rows if (r["robot"], r["peg"], r["method"]) == (robot, peg, method)]


def _mean(rows: Sequence[dict], key: str) -> float:
    vals = [float(r[key]) for r in rows if key in r]
    return float(np.mean(vals)) if vals else math.nan


def tracking_over_gap(rows: Sequence[dict], robot: str, peg: str, part: str = "") -> float:
    """K1: mean RMS(measured - generalized) / mean RMS(nearest - generalized), dimensionless.

    Both halves on one axis, the samples of the execution *with the generalized reference*
    (the ``"lwr"`` rows), each at its own phase ``s_i`` (:mod:`sim.insertion.landing`):
    numerator ``k1_num_N`` = RMS(measured force - generalized profile(s_i)), denominator
    ``k1_den_N`` = RMS(nearest profile(s_i) - generalized profile(s_i)), each averaged over
    the held-out depths. Kramberger et al. 2016, Figs. 7, 9: the measured forces lie close
    to the generalized ones, the nearest demonstration's far from them.

    Parameters
    ----------
    rows : sequence of dict
        The experiment's rows (:func:`sim.insertion.summary.result_row`).
    robot, peg : str
        The setup.
    part : {"", "_insertion", "_landing", "_uniform"}, default=""
        The whole execution, the samples before or from the landing, or the
        uniform-in-phase detail.
    """
    lwr = _sel(rows, robot, peg, "lwr")
    if part == "_uniform":
        num, den = _mean(lwr, "k1_num_uniform_N"), _mean(lwr, "k1_den_uniform_N")
    else:
        num, den = _mean(lwr, f"k1_num_N{part}"), _mean(lwr, f"k1_den_N{part}")
    return num / den if den > 0 else math.nan


def _finite_mean(rows: Sequence[dict], key: str) -> float:
    vals = [float(r[key]) for r in rows if r.get(key) is not None and math.isfinite(float(r[key]))]
    return float(np.mean(vals)) if vals else math.nan


def mean_force_rmse(rows: Sequence[dict], robot: str, peg: str, method: str) -> float:
    """Return the mean force-tracking RMSE (N) of a setup's executions with ``method``.

    Executions without a finite ``force_rmse_N`` are left out; NaN if none is left.

    Examples
    --------
    >>> rows = [
    ...     {"robot": "lwr4", "peg": "round", "method": "lwr", "force_rmse_N": 1.0},
    ...     {"robot": "lwr4", "peg": "round", "method": "lwr", "force_rmse_N": float("nan")},
    ...     {"robot": "lwr4", "peg": "round", "method": "lwr", "force_rmse_N": 2.0},
    ... ]
    >>> mean_force_rmse(rows, "lwr4", "round", "lwr")
    1.5
    """
    return _finite_mean(_sel(rows, robot, peg, method), "force_rmse_N")


def split_details(rows: Sequence[dict], robot: str, peg: str) -> dict[str, Any]:
    """K1, K3 and the tracking RMSE for the insertion and for the landing separately.

    The landing starts at the first sample within 1 mm of the bottom
    (:func:`sim.insertion.landing.landing_index`). K1 per part as in
    :func:`tracking_over_gap`; K3 per part: mean time spent in the part with the nearest /
    with the generalized forces, over the depths where both executions finished; the
    tracking RMSE (measured vs the execution's own reference, N) per method and part.
    """
    out: dict[str, Any] = {"k1_uniform_in_phase": tracking_over_gap(rows, robot, peg, "_uniform")}
    lwr = {r["depth_cm"]: r for r in _sel(rows, robot, peg, "lwr") if _done(r)}
    nea = {r["depth_cm"]: r for r in _sel(rows, robot, peg, "nearest") if _done(r)}
    common = sorted(set(lwr) & set(nea))
    for part in ("_insertion", "_landing"):
        name = part[1:]
        k3 = math.nan
        if common:
            t_n = np.mean([float(nea[d][f"time_s{part}"]) for d in common])
            t_l = np.mean([float(lwr[d][f"time_s{part}"]) for d in common])
            k3 = float(t_n / t_l) if t_l > 0 else math.nan
        out[name] = {
            "k1": tracking_over_gap(rows, robot, peg, part),
            "k3": k3,
            "tracking_rmse_lwr_N": _finite_mean(
                _sel(rows, robot, peg, "lwr"), f"tracking_rmse_N{part}"
            ),
            "tracking_rmse_nearest_N": _finite_mean(
                _sel(rows, robot, peg, "nearest"), f"tracking_rmse_N{part}"
            ),
        }
    return out


#: K2's precondition: demonstrations recorded at each of these library depths (m), per setup
PRECONDITION_DEPTHS = (0.12, 0.14)
#: K2's precondition: demonstrations per depth (Kramberger et al. 2016 require that "the
#: recorded data must transition smoothly between queries")
PRECONDITION_DEMOS = 3


def spread_and_change(demos_by_depth: Sequence[Sequence[Any]], n_grid: int = 201) -> dict:
    """K2's precondition: the spread within one depth beside the change between two depths.

    Parameters
    ----------
    demos_by_depth : sequence of two sequences of Demonstration
        At least two demonstrations at each of two depths (a ``wrench`` and a ``progress``).
    n_grid : int, default=201
        Even phase grid on which the forces are compared.

    Returns
    -------
    dict
        ``within_N``: the mean over the two depths of ``sqrt(mean_s sum_c var_k F_c(s))``, the
        RMS over the phase of the demonstrations' standard deviation (ddof=1; force channels,
        N); ``between_N``: ``sqrt(mean_s ||mean_a(s) - mean_b(s)||^2)``, the RMS change of the
        mean profile from one depth to the other (N); ``met``: ``between_N > within_N`` (the
        signal to generalize is larger than the noise within one depth).
    """
    if len(demos_by_depth) != 2 or any(len(ds) < 2 for ds in demos_by_depth):
        raise ValueError("demos_by_depth: expected two depths with >= 2 demonstrations each")
    grid = np.linspace(0.0, 1.0, n_grid)
    means, within = [], []
    for demos in demos_by_depth:
        F = np.stack(
            [
                np.column_stack(
                    [
                        np.interp(grid, np.asarray(d.progress), np.asarray(d.wrench)[:, c])
                        for c in range(3)
                    ]
                )
                for d in demos
            ]
        )  # (k, grid, 3)
        means.append(F.mean(axis=0))
        within.append(float(np.sqrt(np.mean(np.sum(F.var(axis=0, ddof=1), axis=1)))))
    between = float(np.sqrt(np.mean(np.sum((means[0] - means[1]) ** 2, axis=1))))
    w = float(np.mean(within))
    return {"met": bool(between > w), "within_N": w, "between_N": between}


def precondition_demos(
    robot: str,
    peg: str,
    seed: int,
    physics: Any = "lab",
    n_jobs: int = 1,
    recording: str | None = None,
) -> list[list[Any]]:
    """Record :data:`PRECONDITION_DEMOS` demonstrations at each :data:`PRECONDITION_DEPTHS`.

    By the library's teacher (its session habits, ``habit_seed=seed``), each with new
    variability (seeds ``seed * 1000 + 600 + k``, apart from the library's and the held-out
    demonstrations'), on the experiment's physics, recorded as the library is
    (``recording``, :func:`sim.insertion.demonstrator.demonstrate`; ``None`` the paper's).
    """
    from sim.insertion.experiment import _physics
    from sim.insertion.runs import heldout_demo, run_parallel

    ph = _physics(physics)
    tasks = [
        (robot, peg, h, seed, 100 + j * PRECONDITION_DEMOS + k, ph, recording)
        for j, h in enumerate(PRECONDITION_DEPTHS)
        for k in range(PRECONDITION_DEMOS)
    ]
    demos = run_parallel(heldout_demo, tasks, n_jobs, True, "precondition")
    n = PRECONDITION_DEMOS
    return [demos[j * n : (j + 1) * n] for j in range(len(PRECONDITION_DEPTHS))]


def prediction_ratio(rows: Sequence[dict], robot: str, peg: str) -> float:
    """K2: mean offline RMSE of the generalized / of the nearest profile vs a new demonstration.

    ``prediction_rmse_N`` (:func:`sim.insertion.summary.prediction_rmse`) against the
    held-out demonstration the experiment records at each evaluation depth
    (:func:`sim.insertion.runs.heldout_demo`), averaged over the depths.
    """
    num = _mean(_sel(rows, robot, peg, "lwr"), "prediction_rmse_N")
    den = _mean(_sel(rows, robot, peg, "nearest"), "prediction_rmse_N")
    return num / den if den > 0 else math.nan


def _done(r: dict) -> bool:
    return not _truthy(r["protective_stop"]) and not r.get("stop_reason")


def _truthy(v: Any) -> bool:
    return v is True or str(v).strip().lower() in ("true", "1", "yes")


def duration_ratio(rows: Sequence[dict], robot: str, peg: str) -> float:
    """K3: mean execution time with the nearest / with the generalized forces (phase stopping).

    ``duration_s`` of complete executions only (start to progress 1), at the default
    phase-stopping gain, over the held-out depths at which both executions finished (a
    stopped run has no duration); NaN if there is none.
    Kramberger et al. 2016, Figs. 8, 10: phase stopping slows the nearest-force execution.

    Examples
    --------
    >>> from sim.reproduce.insertion_measures import duration_ratio
    >>> rows = [{"robot": "lwr4", "peg": "round", "method": m, "depth_cm": d, "duration_s": s,
    ...          "protective_stop": False} for m, d, s in
    ...         (("lwr", 13, 4.0), ("nearest", 13, 5.0), ("lwr", 9, 3.0), ("nearest", 9, 3.6))]
    >>> round(duration_ratio(rows, "lwr4", "round"), 3)  # (5 + 3.6) / (4 + 3)
    1.229
    """
    lwr = {r["depth_cm"]: r for r in _sel(rows, robot, peg, "lwr") if _done(r)}
    nea = {r["depth_cm"]: r for r in _sel(rows, robot, peg, "nearest") if _done(r)}
    common = sorted(set(lwr) & set(nea))
    if not common:
        return math.nan
    num = np.mean([float(nea[d]["duration_s"]) for d in common])
    return float(num / np.mean([float(lwr[d]["duration_s"]) for d in common]))


def stop_counts(rows: Sequence[dict], robot: str, peg: str) -> dict[str, int]:
    """K4: executions and protective stops per method (``n_<method>``, ``stops_<method>``).

    Examples
    --------
    >>> from sim.reproduce.insertion_measures import stop_counts
    >>> rows = [{"robot": "ur5", "peg": "round", "method": m, "protective_stop": s}
    ...         for m, s in (("nearest", True), ("nearest", False), ("lwr", False))]
    >>> stop_counts(rows, "ur5", "round")
    {'n_lwr': 1, 'stops_lwr': 0, 'n_nearest': 2, 'stops_nearest': 1}
    """
    out = {}
    for m in ("lwr", "nearest"):
        rs = _sel(rows, robot, peg, m)
        out[f"n_{m}"] = len(rs)
        out[f"stops_{m}"] = sum(_truthy(r["protective_stop"]) for r in rs)
    return out


def ilc_last_over_first(ilc_rows: Sequence[dict], robot: str, peg: str) -> tuple[float, float]:
    """K5: (force RMSE, duration) at the last repetition / at the first, dimensionless.

    Iterative learning of the feed-forward term over the repetitions at one held-out depth
    (Abu-Dakka et al. 2015; Kramberger et al. 2016, §III-C); ``force_rmse_N`` against the
    execution's own (generalized) reference and ``duration_s``. NaN without two repetitions.
    """
    rs = sorted(
        (r for r in ilc_rows if (r["robot"], r["peg"]) == (robot, peg)),
        key=lambda r: int(float(r["repetition"])),
    )
    if len(rs) < 2:
        return math.nan, math.nan
    f0, f1 = float(rs[0]["force_rmse_N"]), float(rs[-1]["force_rmse_N"])
    d0, d1 = float(rs[0]["duration_s"]), float(rs[-1]["duration_s"])
    return f1 / f0, d1 / d0


def read_ilc_rows(path: str | Path) -> list[dict]:
    """Read ``insertion_ilc.csv`` as written by the insertion experiment (strings kept)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def insertion_seed(
    seed: int,
    *,
    n_jobs: int = 1,
    quick: bool = False,
    physics: Any = "lab",
    recording: str | None = None,
) -> dict[str, Any]:
    """Run the default insertion experiment at one seed and measure K1-K5 per setup.

    The experiment (:func:`sim.insertion.experiment.run_insertion_experiment`) with its
    defaults -- the three setups, library 16 + [0, -2, ..., -12] cm, held-out depths
    16 + [-1, ..., -11] cm, ``"lwr"`` and ``"nearest"`` references, phase-stopping gain
    0.03 1/N², 4 iterative-learning repetitions at 13 cm, held-out demonstrations -- and
    ``seed`` (the demonstrators' variability), on ``physics`` (the experiment's default
    ``"lab"``, or ``"bore"``: :data:`sim.insertion.plates.PRESETS`). ``quick``: library
    16/12/8 cm, one held-out depth (13 cm), 2 repetitions, all three setups.
    ``recording``: how the demonstrations' wrench is recorded (``None``: the paper's per
    robot, replayed for the LWR-4 and guided for the UR5,
    :func:`sim.insertion.demonstrator.demonstrate`); every row names it.

    Returns
    -------
    dict
        ``rows`` (the experiment's rows), and per setup label ``k1``, ``k2``, ``k3``
        (floats), ``k4`` (:func:`stop_counts`), ``k5`` (:func:`ilc_last_over_first`).
    """
    import tempfile

    from sim.insertion.experiment import run_insertion_experiment

    kw: dict[str, Any] = {
        "n_jobs": n_jobs,
        "quiet": True,
        "figures": False,
        "physics": physics,
        "recording": recording,
    }
    if quick:
        kw |= {"library_depths": (0.16, 0.12, 0.08), "eval_depths": (0.13,), "ilc_repetitions": 2}
    with tempfile.TemporaryDirectory(prefix="asm_reproduce_") as tmp:
        rows = run_insertion_experiment(out=tmp, seed=int(seed), **kw)
        ilc_path = Path(tmp) / "insertion_ilc.csv"
        ilc_rows = read_ilc_rows(ilc_path) if ilc_path.exists() else []
    per: dict[str, Any] = {}
    for label, (robot, peg) in SETUPS.items():
        per[label] = {
            "k1": tracking_over_gap(rows, robot, peg),
            "k2": prediction_ratio(rows, robot, peg),
            "k3": duration_ratio(rows, robot, peg),
            "k4": stop_counts(rows, robot, peg),
            "k5": ilc_last_over_first(ilc_rows, robot, peg),
            "split": split_details(rows, robot, peg),
            "precondition": spread_and_change(
                precondition_demos(robot, peg, int(seed), physics, n_jobs, recording)
            ),
        }
    return {"rows": rows, "setups": per}
