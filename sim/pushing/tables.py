"""Per-run metrics and the result tables of the pushing experiment (Girgin and Ugur, Table I).

Per run: the box's final position and orientation error relative to the target (the mean
final box pose of the demonstrations), the path deviation (mean distance of the box path from
the demonstrated box path) and whether the box slipped away from the gripper; per condition
their mean ± std (:func:`summarize`); :func:`write_table` writes rows as CSV and Markdown.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["CONDITIONS", "CONDITION_COLORS", "run_metrics", "summarize", "write_table"]

CONDITIONS = (
    ("Default-No-Force", False, False),
    ("Default-With-Force", False, True),
    ("Misplaced-No-Force", True, False),
    ("Misplaced-With-Force", True, True),
)

#: One colour per condition, the same in every figure of the box paths (Fig. 5)
CONDITION_COLORS = {
    "Default-No-Force": "tab:blue",
    "Default-With-Force": "tab:green",
    "Misplaced-No-Force": "tab:red",
    "Misplaced-With-Force": "tab:purple",
}


def _wrap(a: float) -> float:
    return float((a + np.pi) % (2 * np.pi) - np.pi)


def run_metrics(res: Any, skill: Any) -> dict[str, Any]:
    """Return the final-pose errors, path deviation, slip flag and stop reason of a run."""
    tgt = skill.target
    pos_err = float(np.hypot(*(res.box_final[:2] - tgt[:2])))
    # square box: orientation is defined modulo 90°
    d = _wrap(res.box_final[2] - tgt[2])
    yaw_err = float(abs((d + np.pi / 4) % (np.pi / 2) - np.pi / 4))
    ref = skill.raw[0].box_path[:, :2]
    bp = res.box_path[:, :2]
    # path deviation: mean over the run of the distance to the nearest demonstrated box point
    sub = ref[::20]
    dd = np.sqrt(((bp[::20, None, :] - sub[None, :, :]) ** 2).sum(-1)).min(axis=1)
    n = len(res.contact)
    tail = res.contact[n // 2 :] if n else np.zeros(0, bool)
    slipped = bool(tail.size and not tail.any() and pos_err > 0.02)
    return {
        "final_pos_error_m": pos_err,
        "final_yaw_error_rad": yaw_err,
        "path_deviation_m": float(dd.mean()),
        "slipped": slipped,
        "stop_reason": res.stop_reason or "",
    }


def summarize(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Return the mean ± std of the run metrics per condition (one row each)."""
    out = []
    for name, *_ in CONDITIONS:
        rs = [r for r in rows if r["condition"] == name]
        if not rs:
            continue
        pe = np.array([r["final_pos_error_m"] for r in rs])
        ye = np.array([r["final_yaw_error_rad"] for r in rs])
        pdv = np.array([r["path_deviation_m"] for r in rs])
        out.append(
            {
                "condition": name,
                "runs": len(rs),
                "final_pos_error_cm": f"{100 * pe.mean():.2f} ± {100 * pe.std():.2f}",
                "final_yaw_error_deg": f"{np.degrees(ye.mean()):.1f} ± {np.degrees(ye.std()):.1f}",
                "path_deviation_cm": f"{100 * pdv.mean():.2f} ± {100 * pdv.std():.2f}",
                "slipped": f"{sum(r['slipped'] for r in rs)}/{len(rs)}",
                "stops": sum(bool(r["stop_reason"]) for r in rs),
            }
        )
    return out


def write_table(rows: list[dict[str, Any]], path: Path) -> None:
    """Write ``rows`` to ``path`` with suffixes ``.csv`` and ``.md``, each whole (none if empty).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from sim.pushing.tables import write_table
    >>> tmp = tempfile.TemporaryDirectory()
    >>> rows = [{"condition": "default", "final_error_m": 0.004}]
    >>> write_table(rows, pathlib.Path(tmp.name) / "runs")
    >>> sorted(p.name for p in pathlib.Path(tmp.name).iterdir())
    ['runs.csv', 'runs.md']
    >>> tmp.cleanup()
    """
    if not rows:
        return
    from asm.atomic import atomic_write, write_text

    keys = list(rows[0])
    with atomic_write(path.with_suffix(".csv"), newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    write_text(path.with_suffix(".md"), markdown_table(rows) + "\n")


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """Return ``rows`` (dicts with the same keys) as a Markdown table, floats to 4 digits."""
    keys = list(rows[0])
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for r in rows:
        cells = [f"{v:.4g}" if isinstance(v, float) else str(v) for v in r.values()]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
