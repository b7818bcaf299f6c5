"""The end-to-end demonstration behind ``asm demo``.

1. Record a peg-in-hole library in simulation: KUKA LWR-4, round plastic peg (30 mm,
   0.3 mm clearance), scripted compliant demonstrations at the paper's library depths
   16 + [0, -2, ..., -12] cm (Kramberger et al. 2016, §IV), and one demonstration by the
   same teacher at each evaluation depth 16 + [-1, -3, ..., -11] cm. ``library.npz`` holds
   all of them, so ``asm cv asm_output/library.npz --cv paper`` scores the paper's split;
   the pipeline itself fits only the library depths.
2. Fit the sensory models (LWR-RBF of Kramberger et al. 2016, the nearest-demonstration
   baseline, the interpolated HMM-GMR after Girgin and Ugur) and cross-validate them over
   held-out depths (``LeaveOneGroupOut`` with the depth as group).
3. Generalize the skill (trajectory by LWR over DMP parameters, forces by LWR-RBF) to a depth
   that is not in the library (13 cm) and execute it with on-line admittance adaptation and
   phase stopping; the same trajectory with the nearest demonstration's forces as baseline.
4. Print a results table and write figures and tables to the output folder.
"""

from __future__ import annotations

import csv
import time
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from asm.atomic import save_figure
from sim.insertion.figure_style import (
    CH,
    COLORS,
    DISPLAY_FILTER,
    UNITS,
    depth_grey,
    measured_line,
)
from sim.insertion.figures import execution_wrench, phase_panel

__all__ = ["run"]

QUERY_DEPTH = 0.13


def _say(quiet: bool, *msg: Any) -> None:
    if not quiet:
        print(*msg, flush=True)


def _bar(items: Any, quiet: bool, total: int, desc: str) -> Any:
    """Iterate ``items`` under a tqdm progress bar (on stderr) unless ``quiet``."""
    if quiet:
        return items
    from tqdm import tqdm

    return tqdm(items, total=total, desc=desc)


def _write_csv(rows: list[dict], path: Path) -> None:
    from asm.atomic import atomic_write

    cols = list(dict.fromkeys(k for r in rows for k in r))
    with atomic_write(path, newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)


def run(
    out: Path,
    *,
    quiet: bool = False,
    seed: int = 0,
    n_jobs: int = 1,
    library_depths: tuple[float, ...] | None = None,
    query_depth: float = QUERY_DEPTH,
    n_states: int = 10,
    video: bool = False,
    eval_depths: tuple[float, ...] | None = None,
    tables: dict | None = None,
    depths: tuple[float, ...] | None = None,
    heldout_depths: tuple[float, ...] | None = None,
) -> list[dict]:
    """Run the pipeline and return the execution table (one row per method).

    Parameters
    ----------
    out : pathlib.Path
        Output folder (created) for ``demo_cv.csv``, ``demo_results.csv`` and the figures.
    quiet : bool, default=False
        No progress output.
    seed : int, default=0
        Seed of the demonstrator's variability and the estimators.
    n_jobs : int, default=1
        joblib workers for recording the library.
    library_depths : tuple of float, optional
        Library hole depths in metres; default the paper's seven.
    query_depth : float, default=0.13
        Held-out depth at which the generalized skill is executed (m).
    n_states : int, default=10
        HMM states of the interpolated HMM-GMR.
    video : bool, default=False
        Also write ``demo_execution.mp4`` of the generalized execution (needs the ``video``
        extra and offscreen rendering, e.g. ``MUJOCO_GL=egl``).
    eval_depths : tuple of float, optional
        Held-out depths (m): the extra demonstrations saved with the library in
        ``library.npz`` (not fitted by the pipeline); default the paper's evaluation depths
        when ``library_depths`` is the default, none otherwise.
    tables : dict, optional
        If given, receives the cross-validation table under ``"cv"`` (the rows of
        ``demo_cv.csv``: per model the mean held-out RMSE over the interior depths and the
        RMSE per depth, N and N·m).
    depths, heldout_depths : tuple of float, optional
        The former names of ``library_depths`` and ``eval_depths`` (``FutureWarning``).

    Returns
    -------
    list of dict
        Per method: force-tracking RMSE (N), peak force (N), execution time relative to the
        ideal duration, depth reached (cm), success and protective stop.
    """
    from asm.model_selection import PAPER_EVALUATION_DEPTHS, PAPER_LIBRARY_DEPTHS
    from sim.study import renamed

    depths = renamed(depths, library_depths, "depths", "library_depths")
    heldout_depths = renamed(heldout_depths, eval_depths, "heldout_depths", "eval_depths")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if heldout_depths is None:
        heldout_depths = tuple(PAPER_EVALUATION_DEPTHS) if depths is None else ()
    depths = tuple(PAPER_LIBRARY_DEPTHS) if depths is None else tuple(depths)
    t0 = time.perf_counter()

    _say(
        quiet,
        f"[1/4] recording {len(depths)} library and {len(heldout_depths)} evaluation-depth "
        "demonstrations (LWR-4, round peg) ...",
    )
    library, heldout = _record(depths, tuple(heldout_depths), seed, n_jobs, quiet)
    (library + heldout if heldout else library).save(out / "library.npz")

    _say(quiet, "[2/4] cross-validating sensory models over held-out depths ...")
    cv_rows = _cross_validate(library, depths, n_states, seed, quiet)
    _write_csv(cv_rows, out / "demo_cv.csv")
    if tables is not None:
        tables["cv"] = cv_rows
    if not quiet:
        print("  leave-one-depth-out RMSE (mean over interior depths):")
        for r in cv_rows:
            print(f"    {r['model']:11s} {r['held_out_rmse_N']:.3f} N")

    _say(quiet, f"[3/4] executing the generalized skill at {100 * query_depth:.0f} cm ...")
    fitted, results, envs = _execute_generalized(library, query_depth, seed, quiet)
    rows = _result_rows(fitted, results, query_depth)
    _write_csv(rows, out / "demo_results.csv")

    _say(quiet, "[4/4] writing figures ...")
    _figures(out, library, fitted, results, query_depth)
    if video:
        from sim.video import insertion_video

        path = insertion_video(envs["lwr"], out / "demo_execution.mp4")
        _say(quiet, f"      video: {path}")
    _say(quiet, f"done in {time.perf_counter() - t0:.0f} s; outputs in {out}/")
    return rows


def _demonstration(kind: str, depth: float, k: int, seed: int):
    """Record library demonstration ``k`` or held-out demonstration ``k`` at ``depth`` (m).

    The seeds are those of :func:`sim.insertion.demonstrator.record_library` and of
    :func:`sim.insertion.runs.heldout_demo` (the same teacher's habits, new variability).
    """
    from sim.insertion.demonstrator import demonstrate
    from sim.insertion.runs import heldout_demo

    if kind == "library":
        return demonstrate("lwr4", "round", depth, seed * 1000 + k, habit_seed=seed)
    return heldout_demo("lwr4", "round", depth, seed, k)


def _record(depths: tuple, heldout_depths: tuple, seed: int, n_jobs: int, quiet: bool):
    """Record the library and the evaluation-depth demonstrations (a progress bar).

    Returns the library and the list of held-out demonstrations.
    """
    from asm.data import DemonstrationLibrary
    from sim.study import run_parallel

    tasks = [("library", float(d), k, seed) for k, d in enumerate(depths)]
    tasks += [("heldout", float(d), k, seed) for k, d in enumerate(heldout_depths)]
    demos = run_parallel(_demonstration, tasks, n_jobs, quiet, "demonstrations")
    return DemonstrationLibrary(demos[: len(depths)]), demos[len(depths) :]


def _cross_validate(library, depths, n_states: int, seed: int, quiet: bool = True) -> list[dict]:
    """Leave-one-depth-out RMSE (N) of each sensory model; the mean over interior depths."""
    from sklearn.model_selection import LeaveOneGroupOut

    from asm.model_selection import held_out_rmse
    from asm.registry import make_preset

    X, y, groups = library.to_table()
    models = {  # the experiments' presets (asm.registry.PRESETS), the demo's states and seed
        "lwr": make_preset("lwr"),
        "nearest": make_preset("nearest"),
        "interp-gmr": make_preset("interp-gmr", n_states=n_states, random_state=seed),
    }
    inner = slice(1, -1)  # held-out depths with library neighbours on both sides
    cv_rows = []
    for name, model in _bar(models.items(), quiet, len(models), "cross-validation"):
        scores = held_out_rmse(model, X, y, groups=groups, cv=LeaveOneGroupOut())
        inside = [scores[float(h)] for h in sorted(depths)[inner]]
        cv_rows.append(
            {
                "model": name,
                "held_out_rmse_N": float(np.mean(inside)),
                **{f"rmse_{100 * h:.0f}cm": scores[float(h)] for h in sorted(depths)},
            }
        )
    return cv_rows


def _execute_generalized(
    library, query_depth: float, seed: int, quiet: bool = True
) -> tuple[dict, dict, dict]:
    """Execute the generalized trajectory with the LWR and the nearest demonstration's forces.

    Returns the fitted sensory models, the execution results and the environments, by method.
    """
    from asm.generalization import MovementGeneralizer
    from asm.phase import ALPHA_S_DEFAULT
    from asm.registry import make_preset
    from asm.skill import Skill
    from sim.insertion.env import InsertionEnv
    from sim.insertion.execution import execute
    from sim.insertion.runs import default_adapter
    from sim.insertion.schemes import CartesianAdmittance

    X, y, _ = library.to_table()
    movement = MovementGeneralizer(out_of_range="nearest").fit(library)
    fitted = {
        "lwr": make_preset("lwr").fit(X, y),
        "nearest": make_preset("nearest").fit(X, y),
    }
    results, envs = {}, {}
    for name, model in _bar(fitted.items(), quiet, len(fitted), "executions"):
        env = InsertionEnv("lwr4", "round", depth=query_depth, seed=seed)
        skill = Skill(movement, model, [query_depth])
        scheme = CartesianAdmittance(adapter=default_adapter("lwr4"))
        results[name] = execute(env, skill, scheme=scheme, alpha_s=ALPHA_S_DEFAULT)
        envs[name] = env
    return fitted, results, envs


def _result_rows(fitted: dict, results: dict, query_depth: float) -> list[dict]:
    """One row per method: tracking RMSE (N), peak force (N), relative duration, depth (cm)."""
    lwr_profile = fitted["lwr"].profile([query_depth])
    rows = []
    for name, res in results.items():
        rows.append(
            {
                "method": name,
                "depth_cm": round(100 * query_depth, 2),
                "force_rmse_N": res.force_rmse(),
                "force_rmse_vs_lwr_N": res.force_rmse(np.asarray(lwr_profile(res.progress))),
                "peak_force_N": res.peak_force,
                "relative_duration": res.relative_duration,
                "depth_reached_cm": 100 * res.depth_reached,
                "success": bool(res.success),
                "protective_stop": bool(res.protective_stop),
            }
        )
    return rows


def _wrench_grid(title: str, bottom: bool = True):
    """Return a figure, its six wrench axes (forces left, torques right) and a wide bottom one.

    Every axis shares the time (or progress) axis of its column; the lowest wrench panels
    carry its label, the bottom panel its own.
    """
    fig = plt.figure(figsize=(11, 9.0 if bottom else 6.8))
    grid = fig.add_gridspec(4 if bottom else 3, 2)
    axes: list = []
    for k in range(6):
        share = axes[k - 1] if k % 3 else None
        axes.append(fig.add_subplot(grid[k % 3, k // 3], sharex=share))
    for k, ax in enumerate(axes):
        ax.set_ylabel(f"{CH[k]} ({UNITS[k]})")
        ax.grid(alpha=0.3)
        if k % 3 != 2:
            ax.tick_params(labelbottom=False)
    fig.suptitle(title, fontsize=10)
    return fig, axes, fig.add_subplot(grid[3, :], sharex=axes[0]) if bottom else None


def _figures(out: Path, library, fitted, results, query_depth: float) -> None:
    """Write ``demo_library_forces.png`` and ``demo_execution.png`` (colours: figures.COLORS)."""
    h = 100 * query_depth
    s = np.linspace(0, 1, 300)
    # library forces and torques, and the generalized profile (Kramberger et al. 2016, Figs. 5-6)
    fig, axes, _ = _wrench_grid(
        f"library recordings (grey, darker = deeper; raw, pale, and through a {DISPLAY_FILTER})\n"
        f"and the LWR-generalized profile at {h:.0f} cm",
        bottom=False,
    )
    depths = [float(d.params["depth"]) for d in library]
    for i in np.argsort(depths):
        d = library[int(i)]
        for k, ax in enumerate(axes):
            measured_line(
                ax,
                d.t,
                d.wrench[:, k],
                depth_grey(depths[i], depths),
                x=d.progress,
                lw=0.8,
                label=f"{100 * depths[i]:.0f} cm" if k == 0 else None,
            )
    gen = fitted["lwr"].profile([query_depth])(s)
    for k, ax in enumerate(axes):
        ax.plot(
            s,
            gen[:, k],
            color=COLORS["lwr"],
            lw=2,
            label=f"generalized (LWR), {h:.0f} cm" if k == 0 else None,
        )
    for ax in (axes[2], axes[5]):
        ax.set_xlabel("progress s")
    axes[0].legend(fontsize=7, ncol=2, title="library depth", title_fontsize=7)
    fig.tight_layout()
    save_figure(fig, out / "demo_library_forces.png", dpi=110)
    plt.close(fig)

    # each reference and the run that tracked it (Fig. 7) and the phase (Fig. 8)
    fig, axes, bottom = _wrench_grid(
        f"execution at {h:.0f} cm (held out): each reference (dashed, on top) and the wrench "
        f"measured while tracking it\nmeasured: raw (pale) and through a {DISPLAY_FILTER};\n"
        "references through the same; the RMSE (of the raw signals) above each panel"
    )
    execution_wrench(axes, results)
    for ax in (axes[2], axes[5]):
        ax.set_xlabel("t (s)")
    fig.legend(fontsize=7, ncol=4, loc="lower center", bbox_to_anchor=(0.5, 0.0))
    phase_panel(bottom, results, results["lwr"].tau)
    fig.tight_layout(rect=(0, 0.035, 1, 1))
    save_figure(fig, out / "demo_execution.png", dpi=110)
    plt.close(fig)
