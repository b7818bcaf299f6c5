"""Two recordings of the same demonstrations, side by side: replayed and guided.

Kramberger et al. 2016 record the LWR-4's wrench by replaying the guided motion on the stiff
robot and estimating it from the joint torques (Fig. 2, §III-A); asm can also record it as a
wrist sensor would during the guiding (:mod:`sim.insertion.replay`). :func:`compare_recordings`
runs the insertion experiment once per recording at the same seed -- the same teacher, the
same fixture, only the wrench's source differs -- and puts each of the experiment's Figs. 5-8
(:mod:`sim.insertion.figures`: library forces and torques by depth with the generalized
profile, the executions' measured, nearest and generalized forces, the phase evolution) for
each setup next to its counterpart: ``<figure>_<setup>_replayed_vs_guided.png``, the replayed
run on the left. It returns the experiment's rows per recording (the RMSE of each execution,
etc.), and writes ``recording_comparison.md``: per setup and recording, the mean force RMSE of
the generalized and the nearest executions and their ratio.

``asm insertion --recording replayed|guided`` runs either one alone.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sim.insertion.experiment import EVAL_DEPTHS, FIG_DEPTH, LIBRARY_DEPTHS, ROBOTS_PEGS
from sim.reproduce.insertion_measures import mean_force_rmse

__all__ = ["FIGURES", "compare_recordings", "rmse_table", "side_by_side"]

#: the experiment's figures put side by side (file-name stems before the setup's tag)
FIGURES = ("fig5_forces", "fig6_torques", "fig7_execution_forces", "fig8_phase")


def side_by_side(
    left: str | Path,
    right: str | Path,
    out: str | Path,
    labels: tuple[str, str] = ("replayed", "guided"),
    stems: Sequence[str] = FIGURES,
) -> list[Path]:
    """Put each figure of ``left`` beside the same-named figure of ``right``.

    Parameters
    ----------
    left, right : path
        Folders of two runs of the experiment (``fig5_forces_lwr4_round.png`` ...).
    out : path
        Output folder; ``<name>_<labels[0]>_vs_<labels[1]>.png`` per pair.
    labels : (str, str), default=("replayed", "guided")
        Titles of the two columns.
    stems : sequence of str, default=FIGURES
        File-name beginnings of the figures to pair.

    Returns
    -------
    list of Path
        The written figures (pairs where either side is missing are left out).

    Raises
    ------
    ValueError
        If ``left`` or ``right`` is not a folder.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt

    from asm.atomic import save_figure

    left, right, out = Path(left), Path(right), Path(out)
    for name, folder in (("left", left), ("right", right)):
        if not folder.is_dir():
            raise ValueError(f"{name}: expected a folder of the experiment's figures, got {folder}")
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for a in sorted(p for p in left.glob("*.png") if p.name.startswith(tuple(stems))):
        b = right / a.name
        if not b.exists():
            continue
        ia, ib = mpimg.imread(a), mpimg.imread(b)
        h = max(ia.shape[0], ib.shape[0]) / 100.0
        w = (ia.shape[1] + ib.shape[1]) / 100.0
        fig, axs = plt.subplots(1, 2, figsize=(w, h + 0.4))
        for ax, img, label in zip(axs, (ia, ib), labels, strict=True):
            ax.imshow(img)
            ax.set_axis_off()
            ax.set_title(f"recording: {label}", fontsize=14)
        fig.tight_layout()
        dest = out / f"{a.stem}_{labels[0]}_vs_{labels[1]}.png"
        paths.append(save_figure(fig, dest, dpi=100))
        plt.close(fig)
    return paths


def rmse_table(rows_by_recording: dict[str, list[dict]]) -> list[dict]:
    """Per setup and recording: mean force RMSE of the generalized and nearest executions.

    Parameters
    ----------
    rows_by_recording : dict of str to list of dict
        The experiment's rows (:func:`sim.insertion.summary.result_row`) per recording.

    Returns
    -------
    list of dict
        ``robot``, ``peg``, ``recording``, ``rmse_lwr_N``, ``rmse_nearest_N`` (means over the
        held-out depths with a finite RMSE, N) and ``lwr_over_nearest``.
    """
    table = []
    for mode, rows in rows_by_recording.items():
        setups = list(dict.fromkeys((r["robot"], r["peg"]) for r in rows))
        for robot, peg in setups:
            entry: dict[str, Any] = {"robot": robot, "peg": peg, "recording": mode}
            for method in ("lwr", "nearest"):
                entry[f"rmse_{method}_N"] = mean_force_rmse(rows, robot, peg, method)
            den = entry["rmse_nearest_N"]
            entry["lwr_over_nearest"] = entry["rmse_lwr_N"] / den if den > 0 else math.nan
            table.append(entry)
    return table


def compare_recordings(
    out: str | Path,
    *,
    seed: int = 0,
    robots_pegs: Sequence[tuple[str, str]] = ROBOTS_PEGS,
    library_depths: Sequence[float] = LIBRARY_DEPTHS,
    eval_depths: Sequence[float] = EVAL_DEPTHS,
    fig_depth: float = FIG_DEPTH,
    n_jobs: int = 1,
    quiet: bool = True,
    recordings: tuple[str, str] = ("replayed", "guided"),
) -> dict[str, list[dict]]:
    """Run the insertion experiment once per recording; write the figures side by side.

    Parameters
    ----------
    out : path
        Output folder: one subfolder per recording (the experiment's own outputs),
        ``side_by_side/`` with the paired figures, ``recording_comparison.md``.
    seed : int, default=0
        The experiment's seed (the same for both recordings).
    robots_pegs, library_depths, eval_depths, fig_depth
        As :func:`sim.insertion.experiment.run_insertion_experiment` (m).
    n_jobs : int, default=1
        joblib workers of each experiment.
    quiet : bool, default=True
        No progress bars.
    recordings : (str, str), default=("replayed", "guided")
        The two recordings (:data:`sim.insertion.replay.RECORDINGS`), left and right.

    Returns
    -------
    dict of str to list of dict
        The experiment's rows per recording.
    """
    from asm.atomic import write_text
    from sim.insertion.experiment import run_insertion_experiment
    from sim.insertion.replay import resolve_recording

    for mode in recordings:
        resolve_recording(mode, "lwr4")  # names a bad recording before any run
    out = Path(out)
    rows = {}
    for mode in recordings:
        rows[mode] = run_insertion_experiment(
            robots_pegs=robots_pegs,
            library_depths=library_depths,
            eval_depths=eval_depths,
            fig_depth=fig_depth,
            ilc_repetitions=0,
            n_jobs=n_jobs,
            out=out / mode,
            quiet=quiet,
            seed=seed,
            recording=mode,
        )
    side_by_side(out / recordings[0], out / recordings[1], out / "side_by_side", recordings)
    table = rmse_table(rows)
    head = "| robot | peg | recording | RMSE LWR (N) | RMSE nearest (N) | LWR / nearest |"
    lines = [head, "|---|---|---|---|---|---|"]
    for r in table:
        lines.append(
            f"| {r['robot']} | {r['peg']} | {r['recording']} | {r['rmse_lwr_N']:.3f} | "
            f"{r['rmse_nearest_N']:.3f} | {r['lwr_over_nearest']:.2f} |"
        )
    write_text(out / "recording_comparison.md", "\n".join(lines) + "\n")
    return rows
