"""Phase stopping over its gain: duration relative to ideal for the generalized and nearest forces.

Kramberger et al. 2016 (Figs. 8, 10) show that the phase of an execution that tracks the
nearest demonstration's forces is stopped more often than one that tracks the generalized
forces, but give no value of the phase-stopping gain. :func:`sweep_phase_gain` therefore
sweeps it: for each seed the teacher records the library once, the movement and the two
sensory models are fitted once, and each gain ``alpha_s`` executes both references at the
evaluation depths (:func:`sim.insertion.runs.run_one`, the experiment's own execution). The
result is the duration relative to ideal (and the K3 ratio nearest / generalized) as a curve
over the gain, mean and std over seeds, with a figure.

Measured 2026-12-25 on the defaults (lab physics, the paper's recording;
``sweep_phase_gain(seeds=5, n_jobs=2, out=...)``, 43 s on 2 cores): ratio nearest /
generalized 1.000, 0.997, 0.995 ± 0.004, 0.988, 0.968 ± 0.020, 0.928 ± 0.046 at ``alpha_s`` =
0, 0.01, 0.03, 0.1, 0.3, 1 (1/N²); durations at 1/N²: 1.31 ± 0.07 (generalized), 1.22 ± 0.10
(nearest).

Measured earlier with the guided recording (the wrist sensor during the guiding, the only
recording before 2026-12-25), 2026-12-17, on the plain bore (``sweep_phase_gain(seeds=5,
n_jobs=1, out=..., physics="bore")``, LWR-4 round peg, library 16-4 cm, held out at 13, 9, 5
cm; 255 s): ratio nearest / generalized 1.000, 1.001, 1.003, 1.011, 1.030 ± 0.018, 1.087 ±
0.051 at ``alpha_s`` = 0, 0.01, 0.03, 0.1, 0.3, 1 (1/N²); durations relative to ideal at
1/N²: 1.14 ± 0.07 (generalized), 1.24 ± 0.12 (nearest). On the lab physics (the default;
``sweep_phase_gain(seeds=5, n_jobs=2, out=...)``, 110 s on 2 cores): ratio 1.000, 0.981 ±
0.005, 0.968 ± 0.006, 0.946 ± 0.013, 0.891 ± 0.047, 0.754 ± 0.058 at the same gains;
durations at 1/N²: 1.73 ± 0.16 (generalized), 1.30 ± 0.06 (nearest) -- the generalized
forces are the ones that hold the phase back, more so the larger the gain.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from sim.insertion.experiment import ExperimentConfig, _fit_models, _physics, _record_library
from sim.insertion.figures import save_figure

__all__ = ["DEFAULT_GAINS", "summarize_phase_gain", "sweep_phase_gain"]

#: phase-stopping gains swept by default (1/N², the experiment's default is 0.03)
DEFAULT_GAINS = (0.0, 0.01, 0.03, 0.1, 0.3, 1.0)


def _one(robot, peg, depth, method, gain, movement, model, cfg, seed) -> dict[str, Any]:
    from sim.insertion.runs import run_one

    res = run_one(
        robot, peg, depth, method, "cartesian_admittance", movement, model,
        replace(cfg, alpha_s=float(gain)), seed=seed,
    )  # fmt: skip
    return {
        "seed": cfg.seed,
        "alpha_s": float(gain),
        "method": method,
        "depth_cm": round(100 * depth, 2),
        "relative_duration": res.relative_duration,
        "force_rmse_N": res.force_rmse(),
        "success": bool(res.success),
        "stopped": bool(res.stop_reason),
    }


def _std(values: list[float]) -> float:
    """Sample std over the seeds with a finite value (0 for fewer than two)."""
    finite = [v for v in values if np.isfinite(v)]
    return float(np.std(finite, ddof=1)) if len(finite) > 1 else 0.0


def summarize_phase_gain(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per gain: mean and std over seeds of each method's duration, and the K3 ratio.

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`sweep_phase_gain` (one per seed, gain, method and depth).

    Returns
    -------
    list of dict
        ``alpha_s``, ``lwr_duration_mean/std``, ``nearest_duration_mean/std`` (relative to
        ideal, averaged over depths per seed first), ``ratio_mean/std`` (nearest / lwr) and
        ``n_seeds``.
    """
    out = []
    for gain in sorted({r["alpha_s"] for r in rows}):
        per_seed: dict[str, list[float]] = {"lwr": [], "nearest": [], "ratio": []}
        for seed in sorted({r["seed"] for r in rows}):
            sel = [r for r in rows if r["alpha_s"] == gain and r["seed"] == seed]
            d = {}
            for m in ("lwr", "nearest"):
                vals = [r["relative_duration"] for r in sel if r["method"] == m]
                vals = [v for v in vals if v is not None and np.isfinite(v)]
                d[m] = float(np.mean(vals)) if vals else np.nan
                per_seed[m].append(d[m])
            per_seed["ratio"].append(d["nearest"] / d["lwr"])
        row: dict[str, Any] = {"alpha_s": gain, "n_seeds": len(per_seed["lwr"])}
        for key, name in (("lwr", "lwr_duration"), ("nearest", "nearest_duration")):
            row[f"{name}_mean"] = float(np.nanmean(per_seed[key]))
            row[f"{name}_std"] = _std(per_seed[key])
        row["ratio_mean"] = float(np.nanmean(per_seed["ratio"]))
        row["ratio_std"] = _std(per_seed["ratio"])
        out.append(row)
    return out


def _figure(summary: list[dict[str, Any]], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    g = np.array([r["alpha_s"] for r in summary])
    x = np.where(g > 0, g, g[g > 0].min() / 3 if (g > 0).any() else 1e-3)  # 0 drawn at the left
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    for m, colour in (("lwr", "tab:blue"), ("nearest", "tab:red")):
        mean = [r[f"{m}_duration_mean"] for r in summary]
        std = [r[f"{m}_duration_std"] for r in summary]
        a.errorbar(x, mean, yerr=std, marker="o", color=colour, capsize=3, label=m)
    a.axhline(1.0, color="k", ls="--", lw=0.8, label="ideal (no phase stopping)")
    a.set(xscale="log", xlabel="phase-stopping gain alpha_s (1/N², 0 at the left)",
          ylabel="duration / ideal")  # fmt: skip
    a.legend()
    b.errorbar(x, [r["ratio_mean"] for r in summary], yerr=[r["ratio_std"] for r in summary],
               marker="o", color="k", capsize=3, label="nearest / generalized")  # fmt: skip
    b.axhline(1.1, color="tab:green", ls="--", label="K3 criterion 1.1")
    b.set(xscale="log", xlabel="phase-stopping gain alpha_s (1/N²)", ylabel="duration ratio")
    b.legend()
    for ax in (a, b):  # a tick at every gain swept, the zero gain named
        ax.set_xticks(x, [f"{v:g}" for v in g])
        ax.minorticks_off()
    fig.suptitle("Kramberger et al. 2016, Figs. 8, 10: phase stopping over its gain (mean ± std)")
    return save_figure(fig, path, dpi=120)


def sweep_phase_gain(
    gains: Sequence[float] = DEFAULT_GAINS,
    *,
    robot: str = "lwr4",
    peg: str = "round",
    library_depths: Sequence[float] = (0.16, 0.14, 0.12, 0.10, 0.08, 0.06, 0.04),
    eval_depths: Sequence[float] = (0.13, 0.09, 0.05),
    seeds: int | Sequence[int] = 5,
    n_jobs: int = 1,
    out: str | Path | None = None,
    physics: Any = "lab",
    recording: str | None = None,
) -> dict[str, Any]:
    """Execute the generalized and the nearest forces over a range of phase-stopping gains.

    Parameters
    ----------
    gains : sequence of float
        Phase-stopping gains ``alpha_s`` (1/N²), each >= 0.
    robot, peg : str
        The setup (e.g. ``"lwr4"``, ``"round"``).
    library_depths, eval_depths : sequence of float
        Depths of the library and of the executions (m).
    seeds : int or sequence of int, default=5
        Teacher seeds (0, 1, ... for an int).
    n_jobs : int, default=1
        joblib processes over the executions.
    out : path, optional
        Folder for ``phase_gain_runs.csv``, ``phase_gain.csv`` and ``phase_gain.png``.
    physics : {"lab", "bore"}, PhysicsOptions or dict, default="lab"
        The insertion physics, as in :func:`sim.insertion.experiment.run_insertion_experiment`
        (the library, the executions).
    recording : {"replayed", "guided"} or None, default=None
        How the library's wrench is recorded (:func:`sim.insertion.demonstrator.
        demonstrate`; ``None`` the paper's per robot); each row's ``recording`` names it.

    Returns
    -------
    dict
        ``rows`` (one per seed, gain, method and depth) and ``summary``
        (:func:`summarize_phase_gain`).
    """
    gains = [float(g) for g in gains]
    if not gains or any(not np.isfinite(g) or g < 0 or g > 1e3 for g in gains):
        raise ValueError(f"gains: expected finite gains in [0, 1000] (1/N^2), got {gains!r}")
    from joblib import Parallel, delayed

    from sim.insertion.replay import resolve_recording
    from sim.insertion.runs import seed_list

    mode = resolve_recording(recording, robot)
    opts = _physics(physics)
    tasks = []
    for seed in seed_list(seeds):
        cfg = ExperimentConfig(
            library_depths=tuple(library_depths), seed=seed, physics=opts, recording=recording
        )
        library = _record_library(robot, peg, library_depths, seed, n_jobs, opts, recording)
        movement, models = _fit_models(library, ("lwr", "nearest"), None, cfg)
        for i, depth in enumerate(eval_depths):
            for g in gains:
                for m in ("lwr", "nearest"):
                    task = (robot, peg, depth, m, g, movement, models[m], cfg, 1000 * seed + i)
                    tasks.append(task)
    rows = Parallel(n_jobs=n_jobs)(delayed(_one)(*t) for t in tasks)
    for r in rows:
        r["recording"] = mode
    summary = summarize_phase_gain(rows)
    if out is not None:
        from sim.insertion.summary import write_study

        tables = {"phase_gain_runs": rows, "phase_gain": summary}
        write_study(out, tables, "phase_gain.png", partial(_figure, summary))
    return {"rows": rows, "summary": summary}
