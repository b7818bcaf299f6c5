"""The benchmarks run, in their ``--quick`` smoke mode, and README's table states their goals.

``tests/benchmarks/run_all.py --quick`` runs every ``bench_*.py`` with one or two repetitions
(and the closed-loop CV on a small split) in a subprocess; the test checks that each gives
its rows, the rows' shape, and that the rows of README's "## Benchmarks" table are the rows
of the code: the same benchmarks (names compared with their numbers blanked, since a name
states its sizes and some measured figures), the same units, the same goals, and a ratio
where the README shows one. Machines are shared and noisy: no time and no speed ratio is
asserted.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "tests" / "benchmarks"
README = ROOT / "README.md"
#: benchmarks that give rows only with a second checkout (the variable names it)
NEEDS_CHECKOUT = {"bench_env_tick_history.py": "ASM_BENCH_OLD_TREE"}
KEYS = {"file", "benchmark", "ours", "peer", "unit", "ratio", "goal"}
_NUMBER = re.compile(r"\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def normalized(name: str) -> str:
    """A row's name with each number blanked (``10k x 6`` -> ``#k x #``)."""
    return _NUMBER.sub("#", " ".join(name.split()))


def readme_rows(text: str) -> list[dict[str, str]]:
    """The rows of the table under ``## Benchmarks``: name, ours, peer, unit, ratio, goal.

    A cell is split at ``|``; a name may hold one (``max |diff|``), the five cells after the
    name never do.
    """
    start = text.index("\n## Benchmarks\n")
    end = text.find("\n## ", start + 1)
    section = text[start : end if end > 0 else None]
    rows = []
    for line in section.splitlines():
        if not line.startswith("|") or line.startswith(("| benchmark |", "|---")):
            continue
        cells = line.strip()[1:-1].split("|")
        name = "|".join(cells[:-5]).strip()
        ours, peer, unit, ratio, goal = (c.strip() for c in cells[-5:])
        rows.append(
            {"benchmark": name, "ours": ours, "peer": peer, "unit": unit, "ratio": ratio}
            | {"goal": goal}
        )
    return rows


def drift(rows: list[dict], readme: str) -> list[str]:
    """Where README's table and the code's rows disagree: rows, units, goals, ratios."""
    code = {normalized(r["benchmark"]): r for r in rows}
    problems = [] if len(code) == len(rows) else ["two rows of the code differ by numbers only"]
    table = {normalized(r["benchmark"]): r for r in readme_rows(readme)}
    problems += [f"in the code, not in README: {name}" for name in sorted(code.keys() - table)]
    problems += [f"in README, not in the code: {name}" for name in sorted(table.keys() - code)]
    for name in sorted(code.keys() & table.keys()):
        c, t = code[name], table[name]
        for key in ("goal", "unit"):
            if c[key] != t[key]:
                problems.append(f"{key} of {name!r}: code {c[key]!r}, README {t[key]!r}")
        if (c["ratio"] is None) != (t["ratio"] == "—"):
            problems.append(f"ratio of {name!r}: code {c['ratio']!r}, README {t['ratio']!r}")
    return problems


def test_the_readme_table_is_read_whole():
    rows = readme_rows(README.read_text())
    assert len(rows) >= 40, len(rows)
    assert all(r["benchmark"] and r["goal"] for r in rows)
    names = [normalized(r["benchmark"]) for r in rows]
    assert len(set(names)) == len(names), "two README rows differ only by their numbers"
    (row,) = [r for r in rows if r["benchmark"].startswith("LWR generalization query")]
    assert "max |diff|" in row["benchmark"] and row["unit"] == "µs"  # a name holding a |


def test_drift_is_found():
    readme = (
        "# x\n\n## Benchmarks\n\n| benchmark | ours | peer | unit | ours / peer | goal |\n"
        "|---|---|---|---|---|---|\n"
        "| fit, 10k x 6 | 1 | 2 | ms | 0.5 | <= 3x peer |\n"
        "| step | 4 | — | µs | — | orientation |\n"
        "| gone | 4 | — | µs | — | orientation |\n\n## Next\n| a | b | c | d | e | f |\n"
    )
    rows = [
        {"benchmark": "fit, 1k x 6", "ours": 1.0, "peer": 2.0, "unit": "ms", "ratio": 0.5}
        | {"goal": "<= 3x peer"},
        {"benchmark": "step", "ours": 4.0, "peer": None, "unit": "µs", "ratio": None}
        | {"goal": "orientation"},
        {"benchmark": "gone", "ours": 4.0, "peer": None, "unit": "µs", "ratio": None}
        | {"goal": "orientation"},
    ]
    assert drift(rows, readme) == []  # sizes differ (10k, 1k): the same row
    rows[0]["goal"], rows[1]["ratio"] = "<= 2x peer", 1.0
    rows[2]["benchmark"] = "new"
    problems = drift(rows, readme)
    assert "goal of 'fit, #k x #': code '<= 2x peer', README '<= 3x peer'" in problems
    assert any(p.startswith("ratio of 'step'") for p in problems)
    assert "in the code, not in README: new" in problems
    assert "in README, not in the code: gone" in problems and len(problems) == 4


def test_every_benchmark_has_a_quick_mode():
    for path in sorted(BENCH.glob("bench_*.py")):
        text = path.read_text()
        assert "def run(quick: bool = False)" in text, path.name
        assert '"--quick"' in text, f"{path.name}: its command line has no --quick"


@pytest.mark.slow
def test_the_quick_benchmarks_run_and_agree_with_the_readme(tmp_path):
    out = tmp_path / "rows.json"
    env = {k: v for k, v in os.environ.items() if k not in NEEDS_CHECKOUT.values()}
    proc = subprocess.run(
        [sys.executable, str(BENCH / "run_all.py"), "--quick", "--json", str(out)],
        capture_output=True,
        text=True,
        env={**env, "MPLBACKEND": "Agg"},
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-4000:]
    result = json.loads(out.read_text())
    assert result["errors"] == []
    rows = result["rows"]

    # each benchmark gives rows of the documented shape (those needing a checkout: none)
    for path in sorted(BENCH.glob("bench_*.py")):
        mine = [r for r in rows if r["file"] == path.name]
        assert (not mine) if path.name in NEEDS_CHECKOUT else mine, path.name
    for r in rows:
        assert set(r) == KEYS, r
        assert isinstance(r["benchmark"], str) and r["benchmark"], r
        assert isinstance(r["ours"], float | int) and math.isfinite(r["ours"]), r
        assert r["peer"] is None or isinstance(r["peer"], float | int), r
        assert r["ratio"] is None or (isinstance(r["ratio"], float | int) and r["ratio"] > 0), r

    problems = drift(rows, README.read_text())
    assert not problems, "\n".join(problems)
