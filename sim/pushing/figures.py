"""The figures of the pushing experiment (Girgin and Ugur, Figs. 3, 5 and 6), a K1 sweep, videos.

Fig. 3: predicted against measured force in the misplaced conditions and the gripper position
against the taught one; Fig. 5: box paths; Fig. 6: the force predicted at the novel wrist
angle C against the measured executions; the K1 sweep's errors; MP4 videos of the first run
of each condition without and with force coupling (:func:`sim.video.push_video`).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from sim.pushing.tables import CONDITION_COLORS, write_table
from sim.study import save_figure

__all__ = ["gain_label", "plot_gain_sweep", "write_figures", "write_videos"]


def gain_label(K2: Any) -> str:
    """Return ``I``, ``k I`` or ``diag(a, b, c)`` for a plot label.

    Examples
    --------
    >>> from sim.pushing.figures import gain_label
    >>> gain_label(1.0), gain_label(2.0), gain_label([1.0, 0.0, 0.5])
    ('I', '2 I', 'diag(1, 0, 0.5)')
    """
    a = np.asarray(K2, dtype=np.float64)
    if a.ndim == 0:
        return "I" if float(a) == 1.0 else f"{float(a):g} I"
    if a.ndim == 1:
        return "diag(" + ", ".join(f"{v:g}" for v in a) + ")"
    return "matrix"


#: unit of the gain K1 (``K1 = value·I`` maps J^T F, N·m, to a joint offset, rad)
K1_UNIT = "rad/(N·m)"
#: unit of each kept wrench channel
CHANNEL_UNITS = {"Fx": "N", "Fy": "N", "Fz": "N", "Mx": "N·m", "My": "N·m", "Mz": "N·m"}


def _sweep_table(rows: list[dict[str, Any]], n_runs: int) -> list[dict[str, Any]]:
    """Return the sweep as written next to its figure: errors in cm, as in Table I."""
    return [
        {
            "K1": r["K1"],
            "condition": r["condition"],
            "final_pos_error_cm_mean": 100.0 * r["mean_error_m"],
            "final_pos_error_cm_std": 100.0 * r["std_error_m"],
            "n": n_runs,
        }
        for r in rows
    ]


def plot_gain_sweep(
    rows: list[dict[str, Any]],
    base: list[dict[str, Any]],
    env: str,
    mapping: str,
    K2: Any,
    out: str | os.PathLike | None,
) -> Any:
    """Draw the final box error against K1 (``pushing_gain_sweep.png`` and its table in ``out``).

    ``rows``: one per (K1, with-force condition); ``base``: the runs without coupling (their
    count per condition is the number of runs behind each point). The figure and the table
    (``pushing_gain_sweep.csv/.md``) give the error in cm, like Table I; the returned rows
    and ``--json`` are unchanged. Returns the figure.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FixedLocator, NullLocator

    n = max(sum(r["condition"] == "Default-No-Force" for r in base), 1)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    spread = f"± std over {n} runs (the lower bar stops at 0)" if n > 1 else "1 run, no spread"
    for name, col in (("Default-With-Force", "tab:blue"), ("Misplaced-With-Force", "tab:red")):
        rs = [r for r in rows if r["condition"] == name]
        m = np.array([100 * r["mean_error_m"] for r in rs])
        sd = np.array([100 * r["std_error_m"] for r in rs])
        ax.errorbar(
            [r["K1"] for r in rs],
            m,
            np.vstack([np.minimum(sd, m), sd]),  # a distance is never negative
            marker="o",
            color=col,
            label=f"{name}, mean {spread}",
            capsize=3,
        )
    for name, col in (("Default-No-Force", "tab:blue"), ("Misplaced-No-Force", "tab:red")):
        e = np.mean([r["final_pos_error_m"] for r in base if r["condition"] == name])
        ax.axhline(100 * e, color=col, ls="--", lw=1, label=f"{name} (no coupling, mean)")
    gains = sorted({float(r["K1"]) for r in rows})
    ax.set_xscale("log")
    ax.xaxis.set_major_locator(FixedLocator(gains))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.set_xticks(gains, [f"{g:g}" for g in gains])
    ax.set_ylim(bottom=0)
    ax.set_xlabel(f"K1 ({K1_UNIT}), K2 = {gain_label(K2)}")
    ax.set_ylabel("final box position error (cm)")
    ax.set_title(f"Force-coupling gain sweep ({env}, {mapping})", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    if out is not None:
        o = Path(out)
        o.mkdir(parents=True, exist_ok=True)
        from asm.atomic import save_figure

        save_figure(fig, o / "pushing_gain_sweep.png", dpi=110)
        write_table(_sweep_table(rows, n), o / "pushing_gain_sweep")
    plt.close(fig)
    return fig


def _fig3_forces(axes, skill: Any, results: dict[str, list[Any]]) -> None:
    """Rows 1-2 of Fig. 3: measured and predicted force, the gap shaded, per channel."""
    for row, cond in enumerate(("Misplaced-No-Force", "Misplaced-With-Force")):
        for j, c in enumerate(skill.channels):
            ax = axes[row, j]
            for k, res in enumerate(results.get(cond, [])):
                first = row == 0 and j == 0 and k == 0
                measured = res.wrench[:, skill.channel_index[j]]
                ax.plot(
                    res.t, measured, color="tab:blue", lw=0.8, label="measured F" if first else None
                )
                if res.f_des is not None:
                    ax.fill_between(
                        res.t,
                        res.f_des[:, j],
                        measured,
                        color="orange",
                        alpha=0.25,
                        lw=0,
                        label="F − F_des (shaded)" if first else None,
                    )
                    ax.plot(
                        res.t,
                        res.f_des[:, j],
                        "r--",
                        lw=1,
                        zorder=4,
                        label="predicted F_des" if first else None,
                    )
            ax.set_title(f"{cond}: {c}", fontsize=9)
            ax.set_ylabel(f"{c} ({CHANNEL_UNITS.get(c, 'N')})")
            ax.grid(alpha=0.3)


def _fig3_gripper(axes, skill: Any, results: dict[str, list[Any]]) -> None:
    """Row 3 of Fig. 3: the gripper position against the taught one (Fig. 3c-d)."""
    taught = skill.raw[0]
    for j, lab in enumerate(("x", "y")):
        ax = axes[j]
        if len(taught.ee_path) > 1:
            n = min(len(taught.t), len(taught.ee_path) - 1)
            ax.plot(taught.t[:n], taught.ee_path[1 : n + 1, j], "r--", lw=1.2, label="taught")
        for cond, col in (("Misplaced-No-Force", "tab:gray"), ("Misplaced-With-Force", "tab:blue")):
            for i, res in enumerate(results.get(cond, [])):
                n = min(len(res.t), len(res.ee_path) - 1)
                if n > 0:
                    ax.plot(
                        res.t[:n],
                        res.ee_path[1 : n + 1, j],
                        color=col,
                        lw=0.8,
                        label=cond if i == 0 else None,
                    )
        ax.set_title(f"gripper {lab}", fontsize=9)
        ax.set_ylabel(f"gripper {lab} (m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)


def write_figures(
    out: Path,
    skill: Any,
    results: dict[str, list[Any]],
    gen: dict[str, Any] | None,
    env: str,
) -> None:
    """Write Figs. 3, 5 and (with ``gen``) 6 of Girgin and Ugur for these results into ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = skill.channels
    # Fig. 3: predicted vs measured in the misplaced conditions (rows 1-2), and the gripper
    # position against the taught one (row 3, Girgin and Ugur, Fig. 3c-d)
    ncol = max(len(names), 2)
    fig, axes = plt.subplots(3, ncol, figsize=(4 * ncol, 9), sharex=True)
    _fig3_forces(axes, skill, results)
    _fig3_gripper(axes[2], skill, results)
    for ax in axes[2, 2:]:
        fig.delaxes(ax)  # no empty panel
    for ax in axes[1, 2:]:
        ax.set_xlabel("t (s)")
        ax.tick_params(labelbottom=True)
    for ax in axes[-1, :2]:
        ax.set_xlabel("t (s)")
    fig.legend(
        *axes[0, 0].get_legend_handles_labels(),
        loc="lower right",
        fontsize=8,
        bbox_to_anchor=(0.97, 0.08),
        title="rows 1-2",
        title_fontsize=8,
    )
    save_figure(fig, out / "fig3_force_deviation.png", dpi=100)
    _fig5(out, skill, results, env)
    if gen is not None:
        _fig6(out, names, gen)


def _fig5(out: Path, skill: Any, results: dict[str, list[Any]], env: str) -> None:
    """Fig. 5: the box paths of every run and the target."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4))
    for cond, rs in results.items():
        for i, res in enumerate(rs):
            ax.plot(
                res.box_path[:, 0],
                res.box_path[:, 1],
                color=CONDITION_COLORS[cond],
                lw=1,
                label=cond if i == 0 else None,
            )
            ax.plot(*res.box_final[:2], "o", color=CONDITION_COLORS[cond], ms=4)
    ax.plot(*skill.target[:2], "k*", ms=14, label="target")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m, frontal)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"Box paths ({env}; dots: final positions)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save_figure(fig, out / "fig5_box_paths.png", dpi=100)


def _fig6(out: Path, names: tuple[str, ...], gen: dict[str, Any]) -> None:
    """Fig. 6: the force predicted at the novel wrist angle C and the measured executions."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(names), figsize=(5 * len(names), 4.2))
    s = gen["s"]
    wa, wb, wc = gen["wrists"]
    for j, c in enumerate(names):
        ax = axes[j]
        ax.plot(s, gen["A"][:, j], "r", label=f"model A ({wa:g} rad)")
        ax.plot(s, gen["B"][:, j], "b", label=f"model B ({wb:g} rad)")
        for i, d in enumerate(gen["measured"]):
            ax.plot(
                d.progress,
                d.wrench[:, j],
                "0.45",
                lw=0.7,
                label=f"measured at C ({wc:g} rad)" if i == 0 else None,
            )
        ax.plot(
            s,
            gen["interpolated GMR (A,B -> C)"][:, j],
            "k",
            lw=2,
            label=f"interpolated GMR, A, B → C ({wc:g} rad)",
        )
        ax.plot(
            s, gen["LWR-RBF over wrist (A,B -> C)"][:, j], "g", lw=1.2, label="LWR-RBF, A, B → C"
        )
        ax.set_title(c)
        ax.set_xlabel("progress s")
        ax.set_ylabel(f"{c} ({CHANNEL_UNITS.get(c, 'N')})")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("Force models at the final wrist angles A and B, generalized to C", fontsize=10)
    save_figure(fig, out / "fig6_generalization.png", dpi=100)


def write_videos(
    out: Path,
    skill: Any,
    results: dict[str, list[Any]],
    env: str,
    env_kwargs: dict[str, Any] | None,
    quiet: bool,
) -> None:
    """Write the misplaced and default executions, without and with coupling, as MP4."""
    from sim.pushing.demonstrator import make_env
    from sim.video import push_video

    probe = make_env(env, **(env_kwargs or {}))
    side = float(getattr(probe, "box_side", 0.08))
    for stem, pair in (
        ("pushing_misplaced", ("Misplaced-No-Force", "Misplaced-With-Force")),
        ("pushing_default", ("Default-No-Force", "Default-With-Force")),
    ):
        shown = {c: results[c][0] for c in pair if results.get(c)}
        if not shown:
            continue
        path = push_video(
            shown,
            out / f"{stem}.mp4",
            control_dt=float(probe.control_dt),
            target=skill.target,
            taught_box_path=skill.raw[0].box_path,
            box_side=side,
        )
        if not quiet:
            print(f"video: {path}")
