"""Reports of closed-loop model selection shared by the experiments: ranks, panels, a figure.

:func:`rank` and :func:`model_panel` (offline against closed-loop score, one marker per model
and seed) serve both :func:`sim.insertion.scoring.closed_loop_model_selection` and
:func:`sim.pushing.model_selection.pushing_model_selection`; :func:`figure` is the former's
figure (models and the LWR bandwidth search). Formerly ``sim.insertion._scoring_report``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["figure", "model_panel", "rank"]


def rank(scores: Sequence[float]) -> list[int]:
    """Rank 1 = best (highest score).

    Examples
    --------
    >>> from sim.scoring_report import rank
    >>> rank([-0.5, -0.2, -0.9])  # scores: higher is better
    [2, 1, 3]
    """
    order = np.argsort(-np.asarray(scores, float), kind="stable")
    ranks = np.empty(len(order), dtype=int)
    ranks[order] = np.arange(1, len(order) + 1)
    return ranks.tolist()


def model_panel(
    ax: Any,
    model_rows: list[dict],
    metric: str,
    offline_key: str = "offline_logo_rmse_N",
    xlabel: str = "offline force RMSE, leave one library depth out (N)",
) -> None:
    """Plot each model's offline error (x) against its closed-loop score (y), per seed.

    Parameters
    ----------
    ax : matplotlib Axes
    model_rows : list of dict
        Rows with ``model``, ``offline_key`` and ``closed_loop_<metric>``.
    metric : str
        The closed-loop metric (higher better).
    offline_key, xlabel : str
        Column of the offline error (lower better) and its axis label.
    """
    closed = f"closed_loop_{metric}"
    for k, name in enumerate(dict.fromkeys(r["model"] for r in model_rows)):
        rs = [r for r in model_rows if r["model"] == name]
        ax.plot(
            [r[offline_key] for r in rs],
            [r[closed] for r in rs],
            "os^dv"[k % 5],
            ms=8,
            label=name,
        )
    ax.set_xlabel(xlabel)
    ax.set_ylabel(f"closed-loop score ({metric}; higher better)")
    ax.set_title("models: offline vs closed loop (one marker per seed)")
    ax.legend()


def figure(model_rows: list[dict], bw_rows: list[dict], metric: str, path: Any) -> None:
    """Offline against closed-loop score per model and seed; both bandwidth searches."""
    import matplotlib.pyplot as plt

    closed = f"closed_loop_{metric}"
    fig, (ax_m, ax_b) = plt.subplots(1, 2, figsize=(11, 4.2))
    model_panel(ax_m, model_rows, metric)
    bws = sorted({r["bandwidth_cm"] for r in bw_rows})
    for key, label in (
        ("offline_logo_rmse_N", "offline RMSE, leave one depth out (N)"),
        ("offline_heldout_rmse_N", "offline RMSE, held-out demos (N)"),
        (closed, f"closed loop: -score ({metric})"),
    ):
        vals = [np.mean([r[key] for r in bw_rows if r["bandwidth_cm"] == b]) for b in bws]
        vals = [-v for v in vals] if key == closed else vals
        ax_b.plot(bws, vals, "o-", label=label)
    ax_b.set_xlabel("LWR bandwidth (cm)")
    ax_b.set_ylabel("error, mean over seeds (lower better)")
    ax_b.set_title("bandwidth search: offline vs closed loop")
    ax_b.legend(fontsize=8)
    fig.tight_layout()
    from asm.atomic import save_figure

    save_figure(fig, path, dpi=120)
    plt.close(fig)
