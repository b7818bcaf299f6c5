"""Figures of the reproduction table: one per observation group, with the spread over seeds.

``reproduce_insertion.png``: K1-K3 ratios and K5's last/first ratios per setup (bars: mean
over seeds, error bars: sample std) with the criterion's threshold, K4's stop shares.
``reproduce_pushing.png``: box paths of the four Table I conditions (all seeds, Girgin and
Ugur, Fig. 5), the force and its 2-std band of one misplaced run with coupling with the
onset marked (Fig. 3), and G5's force RMSE at C per model (Fig. 6).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sim.insertion.figures import save_figure
from sim.pushing.tables import CONDITION_COLORS
from sim.reproduce.criteria import ObservationRow

__all__ = ["insertion_figure", "pushing_figure"]


def _bars(ax, row: ObservationRow, key: str | None, line: float, title: str) -> None:
    """One observation per setup: mean ± std over seeds, the criterion's threshold dashed."""
    per = row.details["per_setup"]
    labs = list(per)
    m = [per[k][key]["mean"] if key else per[k]["mean"] for k in labs]
    s = [per[k][key]["std"] if key else per[k]["std"] for k in labs]
    m = [np.nan if v is None else v for v in m]
    s = [0.0 if v is None else v for v in s]
    ax.errorbar(  # points, not bars from 0: the ratios differ by a few per cent
        range(len(labs)), m, yerr=s, fmt="o", capsize=4, color="tab:blue", label="mean ± std"
    )
    ax.set_xlim(-0.5, len(labs) - 0.5)
    ax.margins(y=0.25)
    ax.ticklabel_format(axis="y", useOffset=False)
    ax.grid(alpha=0.3, axis="y")
    ax.axhline(line, color="tab:red", ls="--", label=f"criterion ({line:g})")
    lo, hi = ax.get_ylim()
    mid, half = (lo + hi) / 2, max((hi - lo) / 2, 0.03 * abs(line))
    ax.set_ylim(mid - half, mid + half)  # a change of a few per mille stays small
    ax.set_xticks(range(len(labs)), labs, rotation=20, fontsize=8)
    ax.set_xlabel("setup")
    ax.set_ylabel("ratio")
    ax.legend(fontsize=7, loc="best")
    ax.set_title(
        f"{row.id} {'reproduced' if row.reproduced else 'NOT reproduced'}: {title}", fontsize=9
    )


def insertion_figure(rows: list[ObservationRow], out: str | Path) -> Path:
    """Write ``reproduce_insertion.png`` (K1-K5) to ``out``; return its path."""
    import matplotlib.pyplot as plt

    by = {r.id: r for r in rows}
    fig, axs = plt.subplots(2, 3, figsize=(13, 7))
    _bars(axs[0, 0], by["K1"], None, 0.5, "RMS(gen-meas) / RMS(gen-nearest)")
    _bars(axs[0, 1], by["K2"], None, 0.8, "prediction RMSE gen / nearest")
    _bars(axs[0, 2], by["K3"], None, 1.1, "duration nearest / gen")
    _bars(axs[1, 0], by["K5"], "rmse_last_over_first", 1.0, "ILC force RMSE last / first")
    _bars(axs[1, 1], by["K5"], "duration_last_over_first", 1.0, "ILC duration last / first")
    k4 = by["K4"]
    d = k4.details
    axs[1, 2].bar(
        [0, 1],
        [d["stops_generalized"] / max(d["n_generalized"], 1), k4.value or 0.0],
        yerr=[0.0, k4.spread or 0.0],
        capsize=4,
        color=["tab:green", "tab:orange"],
    )
    axs[1, 2].axhline(0.5, color="tab:red", ls="--", label="criterion (0.5)")
    axs[1, 2].legend(fontsize=7)
    shares = [d["stops_generalized"] / max(d["n_generalized"], 1), k4.value or 0.0]
    for x, v in enumerate(shares):
        axs[1, 2].annotate(f"{v:.2f}", (x, v), ha="center", va="bottom", fontsize=8)
    axs[1, 2].set_xticks([0, 1], ["generalized", "nearest"])
    axs[1, 2].set_xlabel("method")
    axs[1, 2].set_ylabel("share of UR5 executions stopped")
    axs[1, 2].set_ylim(0, 1)
    axs[1, 2].set_title(
        f"K4 {'reproduced' if k4.reproduced else 'NOT reproduced'}: UR5 protective-stop share",
        fontsize=9,
    )
    fig.suptitle("Kramberger et al. 2016: observations (mean ± std over seeds)")
    return save_figure(fig, Path(out) / "reproduce_insertion.png")


def pushing_figure(rows: list[ObservationRow], seeds: list[dict], out: str | Path) -> Path:
    """Write ``reproduce_pushing.png`` (G1-G5) to ``out``; return its path."""
    import matplotlib.pyplot as plt

    by = {r.id: r for r in rows}
    fig, axs = plt.subplots(1, 3, figsize=(15, 4.8))
    for name, col in CONDITION_COLORS.items():
        for k, s in enumerate(seeds):
            for j, p in enumerate(s["paths"].get(name, [])):
                axs[0].plot(
                    p[:, 0], p[:, 1], color=col, lw=0.8, label=name if k == 0 and j == 0 else None
                )
    tg = np.array([s["target"] for s in seeds])
    axs[0].plot(tg[:, 0], tg[:, 1], "k*", ms=10, label="target")
    axs[0].set_aspect("equal")
    axs[0].set_xlabel("x (m)")
    axs[0].set_ylabel("y (m)")
    axs[0].legend(fontsize=7)
    g = ", ".join(f"{i} {'yes' if by[i].reproduced else 'NO'}" for i in ("G1", "G2", "G3"))
    axs[0].set_title(f"box paths (Fig. 5): {g}", fontsize=9)
    band = seeds[0]["band"]
    if band is not None:
        t = band["t"]
        for c, col in zip(range(band["force"].shape[1]), ("tab:blue", "tab:orange"), strict=False):
            axs[1].plot(t, band["force"][:, c], color=col, lw=0.8, label=f"F{'xy'[c]} measured")
            axs[1].plot(
                t, band["predicted"][:, c], color=col, ls="--", lw=0.8, label=f"F{'xy'[c]}_des"
            )
            axs[1].fill_between(
                t,
                band["predicted"][:, c] - 2 * band["std"][:, c],
                band["predicted"][:, c] + 2 * band["std"][:, c],
                color=col,
                alpha=0.2,
                label=f"F{'xy'[c]}_des ± 2 std",
            )
    r4 = by["G4"]
    tau = seeds[0]["runs"][0]["tau_s"]
    onsets = [
        r["onset_fraction"]
        for s in seeds
        for r in s["runs"]
        if r["condition"] == "Misplaced-With-Force" and r["onset_fraction"] is not None
    ]
    for k, f in enumerate(onsets):
        label = "coupling onsets (all seeds)" if k == 0 else None
        axs[1].axvline(f * tau, color="k", lw=0.5, alpha=0.5, label=label)
    axs[1].axvline(0.6 * tau, color="tab:red", ls="--", label="60 % of the push")
    axs[1].set_xlabel("t (s)")
    axs[1].set_ylabel("force (N)")
    axs[1].legend(fontsize=7, loc="best")
    axs[1].set_title(
        f"G4 {'yes' if r4.reproduced else 'NO'}: misplaced + coupling, "
        "F, F_des ± 2 std, onsets (Fig. 3)",
        fontsize=9,
    )
    r5 = by["G5"]
    models = r5.details.get("models", {})
    labs = list(models)
    axs[2].bar(
        range(len(labs)),
        [models[k]["mean_N"] for k in labs],
        yerr=[models[k]["std_N"] or 0.0 for k in labs],
        capsize=4,
    )
    axs[2].set_xticks(
        range(len(labs)), [k.replace(" (A,B -> C)", "") for k in labs], rotation=15, fontsize=8
    )
    axs[2].set_xlabel("model")
    axs[2].set_ylabel("force RMSE at C (N)")
    axs[2].set_title(f"G5 {'yes' if r5.reproduced else 'NO'}: prediction at C (Fig. 6)", fontsize=9)
    fig.suptitle("Girgin and Ugur: observations (planar env, all seeds)")
    return save_figure(fig, Path(out) / "reproduce_pushing.png")
