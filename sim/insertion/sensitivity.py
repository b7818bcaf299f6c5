"""Sensitivity of the peg-in-hole observations K1-K4 to the as-built physics and the teacher.

:func:`run_insertion_sensitivity` sweeps, one parameter at a time around a base point
(:data:`BASE`: the stacked-plate fixture, the reactive teacher, the rigid grip, the paper's
recording -- every value at its documented default, :mod:`sim.insertion.plates`,
:mod:`sim.insertion.teacher`, :mod:`sim.insertion.replay`), what the audit of the papers'
protocol found decisive and the earlier as-built values (:data:`DEFAULT_SWEEP`):

- ``recording``: the paper's per robot (``None``), ``"guided"``, ``"replayed_wrist"`` (the
  replay read by the wrist sensor: the wrench *source* apart from the replay) and
  ``"replayed"`` for every robot;
- ``landing_speed``, ``press_time``: the reactive teacher's speed at the bottom (fraction
  of its pace) and its dwell there (s), both assumptions;
- ``plate_material``: the paper's materials or aluminium plates;
- ``bottom_timeconst``: the bottom's contact time constant (s; larger is softer);
- ``command_latency_s``: the UR5's command latency (s; :data:`ROBOT_PARAMS`: its points run
  the UR5 setup only);
- ``position_tolerance``: the plates' bore offsets (m; ISO 286 H7/g6 dowel play 12 µm,
  swept up to about the 0.15 mm radial clearance of the plastic fit),
- ``friction_where``: the friction pair's position in its handbook range (0 ... 1),
- ``variability``: the scale of the reactive teacher's stated spreads (0.5 ... 2),
- ``grip_stiffness``: the rotational stiffness of a compliant grip (N·m/rad; ``None`` is
  the rigid tool),

and at every point runs the insertion experiment
(:func:`sim.insertion.experiment.run_insertion_experiment` with ``physics=``) for
``seeds`` seeds (seed ``s`` seeds the teacher *and* the fixture's plates: the spread over
seeds includes the spread over as-built fixtures). One run: per setup, a library, the
``"lwr"`` and ``"nearest"`` executions at the evaluation depths, a held-out demonstration
per evaluation depth; no iterative learning.

Observations, with the fixed criteria of :mod:`sim.reproduce.criteria` (never adjusted
here) and the measures of :mod:`sim.reproduce.insertion_measures`:

- K1: mean RMS(generalized - measured) / mean RMS(generalized - nearest) <= 0.5;
- K2: held-out-demonstration RMSE ratio LWR / nearest <= 0.8;
- K3: duration nearest / generalized >= 1.1 at the default phase-stopping gain;
- K4: share of the UR5's nearest-force executions ending in a protective stop >= 0.5
  (and none of the generalized ones).

K1-K3 are measured on the first LWR-4 setup given, K4 on the UR5 setup (NaN without one).

Outputs in ``out``: ``insertion_sensitivity_runs.csv/.md`` (one row per point and seed,
:data:`RUN_FIELDS`), ``insertion_sensitivity_table.csv/.md`` (one row per point, mean and
sample std over seeds, :data:`SUMMARY_FIELDS`), ``insertion_sensitivity_K1.png`` ...
``_K4.png`` (one panel per swept parameter, mean ± std over seeds, the criterion line
drawn and labelled). Run time: see ``models/README.md`` (section "The lab's insertion
physics").

Measured 2026-12-25 (:data:`DEFAULT_SWEEP`, the full protocol: 7 library and 6 held-out
depths, LWR-4 round and UR5 round, 5 seeds per point, ``run_insertion_sensitivity(seeds=5,
n_jobs=2, out=DIR)``; 125 runs, 3715 s with ``n_jobs=2`` on two cores that ran 2-5 other jobs
beside it: a full-protocol run took 17 s alone, 41 s median in the study; the command
latency re-run after it became the UR5's): no point meets K1, K2, K3 or K4. The table with
every value is in ``models/README.md`` ("The lab's insertion physics"). In short: K1 0.94 ±
0.14 at the base, 0.55 guided, 0.69 with a teacher that meets the bottom at 0.1 of its pace,
0.78 with a bottom 100x softer, 0.79-1.13 over the teacher's variability and the grip, and
within 0.03 of the base over the wrench source, the dwell, the material, the fixture
tolerance and the friction; K2 0.84-0.94; K3 0.981-1.002; K4 0. The braking teacher is the one
value that reverses the tracking ranking: at 0.25 and 0.1 of the pace the generalized forces
are tracked better than the nearest demonstration's (RMSE 0.52 / 0.56 and 0.49 / 0.55 N,
against 0.86 / 0.75 N at the base).
"""

from __future__ import annotations

import csv
import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sim.insertion.experiment import EVAL_DEPTHS, LIBRARY_DEPTHS
from sim.insertion.figures import save_figure
from sim.insertion.plates import (
    BOTTOM_TIMECONST_SWEEP,
    LAB,
    LANDING_SPEED_SWEEP,
    PRESS_TIME_SWEEP,
    PhysicsOptions,
)

__all__ = [
    "BASE",
    "CRITERIA",
    "DEFAULT_SWEEP",
    "K_AXES",
    "PARAM_AXES",
    "QUICK_PROTOCOL",
    "RECORDING_PARAM",
    "ROBOT_PARAMS",
    "RUN_FIELDS",
    "SUMMARY_FIELDS",
    "plot_sensitivity",
    "run_insertion_sensitivity",
]

#: the base point of the one-at-a-time sweep
BASE = LAB
#: the default sweep (parameter -> values, the base value included: it runs once);
#: ``None`` in grip_stiffness is the rigid tool
DEFAULT_SWEEP: dict[str, tuple[Any, ...]] = {
    # what the audit of the papers' protocol found decisive
    "recording": (None, "guided", "replayed_wrist", "replayed"),
    "landing_speed": LANDING_SPEED_SWEEP,
    "press_time": PRESS_TIME_SWEEP,
    "plate_material": ("matched", "aluminium"),
    "bottom_timeconst": BOTTOM_TIMECONST_SWEEP,
    "command_latency_s": (0.0, 0.02, 0.04),
    # the earlier sweeps
    "position_tolerance": (0.0, 12e-6, 50e-6, 100e-6),
    "friction_where": (0.0, 0.5, 1.0),
    "variability": (0.5, 1.0, 2.0),
    "grip_stiffness": (None, 200.0, 50.0),
}
#: parameters of one robot's control path: their points run that robot's setups only, and
#: the observations of the other robot's setups are not measured there (NaN). The command
#: latency is the UR5's 50 Hz driver's (Kramberger et al. 2016 ran the UR5 through
#: ROS-Industrial; a latency on the LWR-4's 1 kHz loop is not what is asked)
ROBOT_PARAMS = {"command_latency_s": "ur5"}
#: the reduced protocol of ``asm sensitivity --quick`` (a smoke test: library 16/12/8 cm, the
#: 13 cm query only; the study's default is the experiment's full protocol)
QUICK_PROTOCOL = {"library_depths": (0.16, 0.12, 0.08), "eval_depths": (0.13,)}
#: the swept parameter that is not a physics option: how the demonstrations' wrench is
#: recorded (``None``: the paper's per robot, :data:`sim.insertion.replay.PAPER_RECORDING`)
RECORDING_PARAM = "recording"
#: observation -> (criterion value, "<=" or ">=", label)
CRITERIA = {
    "K1": (0.5, "<=", "K1 criterion <= 0.5"),
    "K2": (0.8, "<=", "K2 criterion <= 0.8"),
    "K3": (1.1, ">=", "K3 criterion >= 1.1"),
    "K4": (0.5, ">=", "K4 criterion >= 0.5 stopped"),
}
#: fields of a run row
RUN_FIELDS = (
    "param",
    "value",
    "seed",
    "K1",
    "K2",
    "K3",
    "K4",
    "K1_insertion",
    "K1_landing",
    "rmse_lwr_N",
    "rmse_nearest_N",
    "stops_lwr_ur5",
    "n_nearest_ur5",
    "peak_force_nearest_ur5_N",
    "recording",
    "wall_s",
    "error",
)
#: fields of a table row (per K: mean, std, n, passes)
SUMMARY_FIELDS = (
    "param",
    "value",
    "n_seeds",
    "n_failed",
    *tuple(f"{k}_{s}" for k in CRITERIA for s in ("mean", "std", "passes")),
)


def _options(base: PhysicsOptions, param: str, value: Any, seed: int) -> PhysicsOptions:
    opts = base.with_(fixture_seed=int(seed))
    if param == RECORDING_PARAM:
        return opts
    if param not in PhysicsOptions.__dataclass_fields__:
        raise ValueError(
            f"params: unknown parameter {param!r}; expected {RECORDING_PARAM!r} or a "
            "PhysicsOptions field"
        )
    return opts.with_(**{param: value})


def _recording(param: str, value: Any, experiment: dict) -> str | None:
    """Return the recording of a point: the swept value, or the experiment's."""
    return value if param == RECORDING_PARAM else experiment.get("recording")


def _one_point(
    param: str,
    value: Any,
    seed: int,
    base: PhysicsOptions,
    experiment: dict,
) -> dict:
    """Run the experiment at one point and seed; measure K1-K4 (NaN and ``error`` if failed)."""
    from sim.insertion.experiment import run_insertion_experiment
    from sim.reproduce import insertion_measures as im

    row: dict[str, Any] = {"param": param, "value": value, "seed": int(seed)}
    recording = _recording(param, value, experiment)
    row["recording"] = recording or "paper"
    t0 = time.perf_counter()
    try:
        setups = [tuple(rp) for rp in experiment["robots_pegs"]]
        if param in ROBOT_PARAMS and value != getattr(base, param):
            setups = [rp for rp in setups if rp[0] == ROBOT_PARAMS[param]]
        rows = run_insertion_experiment(
            physics=_options(base, param, value, seed),
            seed=int(seed),
            n_jobs=1,
            quiet=True,
            figures=False,
            ilc_repetitions=0,
            **{**experiment, "recording": recording, "robots_pegs": tuple(setups)},
        )
        lwr = next((rp for rp in setups if rp[0] == "lwr4"), None)
        nan = math.nan
        row["K1"] = im.tracking_over_gap(rows, *lwr) if lwr else nan
        row["K1_insertion"] = im.tracking_over_gap(rows, *lwr, "_insertion") if lwr else nan
        row["K1_landing"] = im.tracking_over_gap(rows, *lwr, "_landing") if lwr else nan
        row["K2"] = im.prediction_ratio(rows, *lwr) if lwr else nan
        row["K3"] = im.duration_ratio(rows, *lwr) if lwr else nan
        for method in ("lwr", "nearest"):
            row[f"rmse_{method}_N"] = im.mean_force_rmse(rows, *lwr, method) if lwr else nan
        ur5 = next((rp for rp in setups if rp[0] == "ur5"), None)
        if ur5 is not None:
            c = im.stop_counts(rows, *ur5)
            row["K4"] = c["stops_nearest"] / c["n_nearest"] if c["n_nearest"] else nan
            row["stops_lwr_ur5"] = c["stops_lwr"]
            row["n_nearest_ur5"] = c["n_nearest"]
            peaks = [
                float(r["peak_force_N"])
                for r in rows
                if (r["robot"], r["peg"], r["method"]) == (*ur5, "nearest") and "peak_force_N" in r
            ]
            row["peak_force_nearest_ur5_N"] = max(peaks) if peaks else nan
        else:
            row["K4"] = nan
        row["error"] = ""
    except (RuntimeError, ValueError) as exc:  # a failed demonstration is a result too
        for k in CRITERIA:
            row.setdefault(k, math.nan)
        row["error"] = f"{type(exc).__name__}: {exc}"[:200]
    row["wall_s"] = time.perf_counter() - t0
    return row


def _passes(k: str, v: float) -> bool:
    thr, op, _ = CRITERIA[k]
    return bool(np.isfinite(v) and (v <= thr if op == "<=" else v >= thr))


def _summarize(runs: list[dict]) -> list[dict]:
    """One row per (param, value): mean, sample std over seeds, and whether the mean passes."""
    out = []
    keys = list(dict.fromkeys((r["param"], _key(r["value"])) for r in runs))
    for param, vkey in keys:
        sel = [r for r in runs if r["param"] == param and _key(r["value"]) == vkey]
        row: dict[str, Any] = {
            "param": param,
            "value": sel[0]["value"],
            "n_seeds": len(sel),
            "n_failed": sum(bool(r.get("error")) for r in sel),
        }
        for k in CRITERIA:
            vals = np.array([float(r.get(k, math.nan)) for r in sel], dtype=float)
            ok = vals[np.isfinite(vals)]
            mean = float(ok.mean()) if ok.size else math.nan
            row[f"{k}_mean"] = mean
            row[f"{k}_std"] = float(ok.std(ddof=1)) if ok.size > 1 else math.nan
            row[f"{k}_passes"] = _passes(k, mean)
        out.append(row)
    return out


def _key(v: Any) -> str:
    return "rigid" if v is None else repr(v)


def _none_name(param: str) -> str:
    """Return what ``None`` means as a value of ``param`` (the paper's recording, rigid grip)."""
    return "paper" if param == RECORDING_PARAM else "rigid"


def _cell(r: dict, k: str) -> Any:
    v = r.get(k, "")
    return _none_name(str(r.get("param", ""))) if v is None else v


def _write(rows: list[dict], stem: Path, fields: Sequence[str]) -> None:
    from asm.atomic import atomic_write, write_text

    with atomic_write(stem.with_suffix(".csv"), newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(fields), extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: _cell(r, k) for k in fields})

    def fmt(v: Any) -> str:
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    lines = ["| " + " | ".join(fields) + " |", "|" + "---|" * len(fields)]
    lines += ["| " + " | ".join(fmt(_cell(r, k)) for k in fields) + " |" for r in rows]
    write_text(stem.with_suffix(".md"), "\n".join(lines) + "\n")


#: axis label (with its unit) and tick format of each swept parameter
PARAM_AXES: dict[str, tuple[str, Any]] = {
    "recording": ("recording of the wrench", lambda v: "paper" if v is None else str(v)),
    "landing_speed": ("fraction of the pace left at the bottom (teacher)", lambda v: f"{v:g}"),
    "press_time": ("teacher's dwell on the bottom (s)", lambda v: f"{v:g}"),
    "plate_material": ("material of the plates", str),
    "bottom_timeconst": ("bottom's contact time constant (ms)", lambda v: f"{1e3 * v:g}"),
    "command_latency_s": ("command latency (ms)", lambda v: f"{1e3 * v:g}"),
    "position_tolerance": ("plates' bore offset tolerance (µm)", lambda v: f"{1e6 * v:g}"),
    "friction_where": ("position in the friction pair's range (0 ... 1)", lambda v: f"{v:g}"),
    "variability": ("scale of the teacher's stated spreads", lambda v: f"{v:g}"),
    "grip_stiffness": ("grip stiffness (N·m/rad)", lambda v: "rigid" if v is None else f"{v:g}"),
}
#: y label of each observation (all are dimensionless)
K_AXES = {
    "K1": "ratio K1: tracking / reference gap",
    "K2": "ratio K2: prediction RMSE LWR / nearest",
    "K3": "ratio K3: duration nearest / LWR",
    "K4": "share K4: UR5 nearest runs stopped",
}


def plot_sensitivity(table: list[dict], out: str | Path) -> list[Path]:
    """Write one figure per observation (``insertion_sensitivity_K*.png``); return the paths.

    One panel per swept parameter (five per row), the mean over seeds with its sample std
    (error bars stopped at 0: every observation is non-negative), the criterion dashed, the
    number of seeds in the legend.

    Parameters
    ----------
    table : list of dict
        Rows of :data:`SUMMARY_FIELDS` (from :func:`run_insertion_sensitivity`).
    out : path
        Output folder.

    Returns
    -------
    list of Path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    params = list(dict.fromkeys(r["param"] for r in table))
    cols = min(len(params), 5)
    rows = -(-len(params) // cols)
    n = max(int(r["n_seeds"]) for r in table)
    paths = []
    for k, (thr, _op, label) in CRITERIA.items():
        fig, axs = plt.subplots(
            rows, cols, figsize=(3.1 * cols, 2.9 * rows), squeeze=False, sharey=True
        )
        for ax, p in zip(axs.flat, params, strict=False):
            sel = [r for r in table if r["param"] == p]
            x = np.arange(len(sel))
            m = np.array([float(r[f"{k}_mean"]) for r in sel])
            s = np.nan_to_num(np.array([float(r[f"{k}_std"]) for r in sel]))
            lower = np.minimum(s, np.where(np.isfinite(m), np.maximum(m, 0.0), 0.0))
            ax.errorbar(
                x, m, yerr=[lower, s], marker="o", capsize=3, label=f"mean ± std, {n} seeds"
            )
            ax.axhline(thr, color="r", ls="--", label=label)
            name, fmt = PARAM_AXES.get(p, (p, str))
            ax.set_xticks(x, [fmt(r["value"]) for r in sel], rotation=25, fontsize=7)
            ax.set_xlim(-0.5, len(sel) - 0.5)
            ax.set_xlabel(name, fontsize=7)
            ax.grid(alpha=0.3)
        for ax in axs.flat[len(params) :]:
            ax.set_visible(False)
        for ax in axs.flat[: len(params)]:
            ax.set_ylabel(K_AXES[k], fontsize=7)
        axs[0, 0].legend(fontsize=6, loc="best")
        fig.suptitle(f"{k} over the swept parameters (one at a time around the lab's physics)")
        fig.tight_layout()
        paths.append(save_figure(fig, out / f"insertion_sensitivity_{k}.png"))
        plt.close(fig)
    return paths


def _checked_sweep(
    params: Mapping[str, Sequence[Any]] | None,
    seeds: int,
    base: PhysicsOptions,
    recording: str | None,
    robots_pegs: Sequence[tuple[str, str]],
) -> dict[str, tuple[Any, ...]]:
    """Return the sweep (``params`` or :data:`DEFAULT_SWEEP`), every value checked.

    Raises
    ------
    ValueError
        Naming ``params``, ``seeds``, the physics field or ``recording`` (before any run).
    """
    from sim.insertion.replay import resolve_recording

    sweep = dict(DEFAULT_SWEEP if params is None else params)
    if not sweep:
        raise ValueError("params: expected at least one parameter to sweep")
    if int(seeds) < 1:
        raise ValueError(f"seeds: expected >= 1, got {seeds!r}")
    for p, vals in sweep.items():
        if not list(vals):
            raise ValueError(f"params: no values for {p!r}")
        for v in vals:
            _options(base, p, v, 0)  # validates name and value
            if p == RECORDING_PARAM:
                resolve_recording(v, "lwr4")
    for robot, _peg in robots_pegs:
        resolve_recording(recording, robot)
    return {p: tuple(v) for p, v in sweep.items()}


def run_insertion_sensitivity(
    params: Mapping[str, Sequence[Any]] | None = None,
    seeds: int = 5,
    n_jobs: int = 1,
    out: str | Path | None = None,
    *,
    base: PhysicsOptions = BASE,
    robots_pegs: Sequence[tuple[str, str]] = (("lwr4", "round"), ("ur5", "round")),
    library_depths: Sequence[float] = LIBRARY_DEPTHS,
    eval_depths: Sequence[float] = EVAL_DEPTHS,
    quiet: bool = True,
    recording: str | None = None,
) -> tuple[list[dict], list[dict]]:
    """Sweep the physics and the teacher one parameter at a time; measure K1-K4 per seed.

    Parameters
    ----------
    params : mapping of str to sequence, optional
        Parameter (a :class:`PhysicsOptions` field, or :data:`RECORDING_PARAM` with values
        of ``recording`` below) -> values; default :data:`DEFAULT_SWEEP`.
    seeds : int, default=5
        Seeds per point (0 ... seeds - 1), at least 1.
    n_jobs : int, default=1
        joblib processes over (point, seed).
    out : path, optional
        Output folder for the tables and figures.
    base : PhysicsOptions, default=BASE
        The point the sweep varies one parameter around.
    robots_pegs : sequence of (robot, peg)
        Setups (K1-K3 from the first LWR-4 one, K4 from the UR5 one).
    library_depths, eval_depths : sequence of float
        Depths of the library and of the evaluation (m); default the experiment's full
        protocol (7 library depths 16 ... 4 cm, 6 held-out depths 15 ... 5 cm).
    quiet : bool, default=True
        No progress bar.
    recording : {"replayed", "replayed_wrist", "guided"} or None, default=None
        How every library's and held-out demonstration's wrench is recorded
        (:func:`sim.insertion.demonstrator.demonstrate`; ``None`` the paper's per robot)
        at every point but those of a swept ``"recording"``; each run row's ``recording``
        says ``"paper"`` or the mode.

    Returns
    -------
    runs : list of dict
        One row per point and seed (:data:`RUN_FIELDS`).
    table : list of dict
        One row per point (:data:`SUMMARY_FIELDS`).
    """
    from sim.insertion.runs import run_parallel

    sweep = _checked_sweep(params, seeds, base, recording, robots_pegs)
    experiment = {
        "robots_pegs": tuple(tuple(rp) for rp in robots_pegs),
        "library_depths": tuple(library_depths),
        "eval_depths": tuple(eval_depths),
        "recording": recording,
    }
    tasks = [
        (p, v, s, base, experiment) for p, vals in sweep.items() for v in vals for s in range(seeds)
    ]

    # the same options and recording at the same seed (e.g. the base value in every
    # panel) run once
    def point(p: str, v: Any, s: int) -> tuple:
        return (_options(base, p, v, s), _recording(p, v, experiment), s)

    unique: dict[tuple, int] = {}
    for p, v, s, _, _ in tasks:
        unique.setdefault(point(p, v, s), len(unique))
    first = {}
    for t in tasks:
        first.setdefault(unique[point(*t[:3])], t)
    t0 = time.perf_counter()
    done = run_parallel(_one_point, [first[i] for i in range(len(first))], n_jobs, quiet, "runs")
    runs = []
    for p, v, s, _, _ in tasks:
        row = dict(done[unique[point(p, v, s)]])
        row.update({"param": p, "value": v, "seed": s})
        runs.append(row)
    table = _summarize(runs)
    wall = time.perf_counter() - t0
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        _write(runs, out / "insertion_sensitivity_runs", RUN_FIELDS)
        _write(table, out / "insertion_sensitivity_table", SUMMARY_FIELDS)
        plot_sensitivity(table, out)
        from asm.atomic import write_text

        write_text(
            out / "insertion_sensitivity_wall_time.txt",
            f"{wall:.1f} s for {len(first)} runs ({len(tasks)} rows), n_jobs={n_jobs}\n",
        )
    return runs, table
