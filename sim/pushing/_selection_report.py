"""The figure of :func:`sim.pushing.model_selection.pushing_model_selection`."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from sim.scoring_report import model_panel

__all__ = ["selection_figure"]


def selection_figure(
    model_rows: list[dict], rho: Mapping[int, float], metric: str, path: str | Path
) -> None:
    """Offline error against closed-loop score per model and seed; offline vs closed rank.

    The closed-loop score is drawn relative to the seed's mean over the models (the
    comparison is paired within a seed: its pushes share the demonstrations).

    Parameters
    ----------
    model_rows : list of dict
        The ``models`` rows of :func:`pushing_model_selection`.
    rho : mapping of int to float
        Spearman's rho per seed.
    metric : str
        The closed-loop metric.
    path : path
        The PNG written.
    """
    import matplotlib.pyplot as plt

    closed = f"closed_loop_{metric}"
    centre = {
        s: np.mean([r[closed] for r in model_rows if r["seed"] == s])
        for s in {r["seed"] for r in model_rows}
    }
    paired = [{**r, closed: r[closed] - centre[r["seed"]]} for r in model_rows]
    fig, (ax_m, ax_r) = plt.subplots(1, 2, figsize=(11, 4.2))
    model_panel(
        ax_m,
        paired,
        metric,
        xlabel="offline force RMSE (Fx, Fy), leave one wrist angle out (N)",
    )
    unit = " (m)" if metric in ("final_pos_error", "path_deviation") else ""
    ax_m.set_ylabel(f"closed-loop score{unit} minus the seed's mean\n({metric}; higher better)")
    names = list(dict.fromkeys(r["model"] for r in model_rows))
    seeds = sorted({r["seed"] for r in model_rows})
    for k, name in enumerate(names):
        rs = [r for r in model_rows if r["model"] == name]
        jit = [0.08 * (seeds.index(r["seed"]) - (len(seeds) - 1) / 2) for r in rs]
        ax_r.plot(
            [r["rank_offline"] + j for r, j in zip(rs, jit, strict=True)],
            [r["rank_closed_loop"] + j for r, j in zip(rs, jit, strict=True)],
            "os^dv"[k % 5],
            ms=7,
            label=name,
        )
    n = len(names)
    ax_r.plot([0.5, n + 0.5], [0.5, n + 0.5], "k:", lw=1)
    vals = np.array([v for v in rho.values() if np.isfinite(v)])
    txt = (
        f"{vals.mean():.2f} ± {vals.std(ddof=1) if vals.size > 1 else 0:.2f}"
        if vals.size
        else "n/a"
    )
    ax_r.set_title(
        f"ranks per seed (1 = best)\nSpearman rho {txt} (mean ± sd over {len(rho)} seeds)",
        fontsize=10,
    )
    ax_r.set_xlabel("rank, offline force RMSE")
    ax_r.set_ylabel(f"rank, closed loop ({metric})")
    ax_r.set_xticks(range(1, n + 1))
    ax_r.set_yticks(range(1, n + 1))
    ax_r.legend(fontsize=8)
    fig.tight_layout()
    from asm.atomic import save_figure

    save_figure(fig, path, dpi=120)
    plt.close(fig)
