"""The reproduction table as text (Markdown) and as JSON-serialisable dicts."""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path
from typing import Any

from sim.reproduce.criteria import ObservationRow

__all__ = ["format_table", "rows_to_json", "write_table"]


def _clean(v: Any) -> Any:
    """Return ``v`` with NumPy scalars as Python numbers and non-finite floats as None."""
    if isinstance(v, dict):
        return {str(k): _clean(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_clean(x) for x in v]
    if hasattr(v, "item") and not isinstance(v, str):  # NumPy scalar
        v = v.item()
    if isinstance(v, bool) or v is None or isinstance(v, int | str):
        return v
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    raise TypeError(f"rows: a value of type {type(v).__name__} is not JSON-serialisable")


def rows_to_json(rows: list[ObservationRow]) -> list[dict[str, Any]]:
    """Return the rows as dicts of plain Python values (``json.dumps`` works on them).

    Parameters
    ----------
    rows : list of ObservationRow

    Returns
    -------
    list of dict
        Keys ``id, paper, figure, observation, measure, value, spread, criterion,
        reproduced, details``; numbers stay numbers, a non-finite number becomes None.

    Examples
    --------
    >>> import json
    >>> from sim.reproduce.criteria import ObservationRow
    >>> from sim.reproduce.table import rows_to_json
    >>> row = ObservationRow("G3", "Girgin and Ugur", "Table I", "both reach the target",
    ...                      "error (m)", 0.006, 0.001, "<= 0.01", True)
    >>> json.dumps(rows_to_json([row])[0]["reproduced"])
    'true'
    """
    return [_clean(asdict(r)) for r in rows]


def _num(v: float | None) -> str:
    if v is None or not math.isfinite(v):
        return "n/a"
    return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"


def format_table(rows: list[ObservationRow]) -> str:
    """Return the rows as a Markdown table, one line per observation.

    Columns: id, paper and figure, observation, value ± spread, criterion, reproduced
    (``yes`` / ``NO``), then the measure (how the value and spread are computed).

    Examples
    --------
    >>> from sim.reproduce.criteria import ObservationRow
    >>> from sim.reproduce.table import format_table
    >>> row = ObservationRow("G5", "Girgin and Ugur", "Sec. III-G", "interpolation helps",
    ...                      "RMSE (N)", 1.2, None, "below both", True)
    >>> format_table([row]).splitlines()[0].split(" | ")[:3]
    ['| id', 'paper, figure', 'observation']
    """
    cols = ("id", "paper, figure", "observation", "value ± spread", "criterion", "reproduced")
    lines = ["| " + " | ".join((*cols, "measure")) + " |", "|---" * 7 + "|"]
    for r in rows:
        val = f"{_num(r.value)} ± {_num(r.spread)}"
        cells = (
            r.id,
            f"{r.paper}, {r.figure}",
            r.observation,
            val,
            r.criterion,
            "yes" if r.reproduced else "NO",
            r.measure,
        )
        lines.append("| " + " | ".join(c.replace("|", "/") for c in cells) + " |")
    return "\n".join(lines) + "\n"


def write_table(rows: list[ObservationRow], out: str | Path, header: str = "") -> None:
    """Write ``reproduce.json`` and ``reproduce.md`` (``header`` above the table) to ``out``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from sim.reproduce.criteria import ObservationRow
    >>> from sim.reproduce.table import write_table
    >>> row = ObservationRow("K2", "Kramberger 2016", "Fig. 5", "better predicted forces",
    ...                      "RMSE ratio", 0.7, 0.1, "<= 0.8", True)
    >>> tmp = tempfile.TemporaryDirectory()
    >>> write_table([row], tmp.name, header="# Reproduction")
    >>> sorted(p.name for p in pathlib.Path(tmp.name).iterdir())
    ['reproduce.json', 'reproduce.md']
    >>> tmp.cleanup()
    """
    o = Path(out)
    o.mkdir(parents=True, exist_ok=True)
    from asm.atomic import write_text

    write_text(o / "reproduce.json", json.dumps(rows_to_json(rows), indent=1) + "\n")
    write_text(o / "reproduce.md", (header + "\n\n" if header else "") + format_table(rows))
