"""Run every benchmark in this folder and print one table (ours vs peer, medians, ratios).

Usage::

    python tests/benchmarks/run_all.py            # full repetitions
    python tests/benchmarks/run_all.py --quick    # smoke run: 1-2 repetitions, small sizes
    python tests/benchmarks/run_all.py --out BENCHMARKS.md
    python tests/benchmarks/run_all.py --quick --json rows.json   # the rows as JSON too

Each ``bench_*.py`` exposes ``run(quick: bool = False) -> list[dict]`` with the keys
``benchmark, ours, peer, unit, ratio, goal``. Times are medians over repeated runs on this
machine, measured side by side with the peer in the same process.

``--quick`` is a smoke run (``tests/test_benchmarks_smoke.py`` runs it in CI): every
benchmark with one or two repetitions and, where a size sets the time (the closed-loop CV's
split), a small one; its figures say that the benchmarks run, not how fast. A row's name is
the same in both modes up to the sizes it states, and its goal is the same.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import importlib.util
import json
import os
import platform
import sys
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _load(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    assert spec.loader is not None
    spec.loader.exec_module(module)
    return module


def _fmt(value) -> str:
    if value is None:
        return "—"
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def machine_line() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}"


def collect(quick: bool = False, only: list[str] | None = None) -> tuple[list[dict], list[str]]:
    rows: list[dict] = []
    errors: list[str] = []
    for path in sorted(HERE.glob("bench_*.py")):
        if only and not any(o in path.stem for o in only):
            continue
        print(f"running {path.name} ...", file=sys.stderr, flush=True)
        try:
            for row in _load(path).run(quick=quick):
                rows.append({"file": path.name, **row})
        except Exception:  # report and go on with the other benchmarks
            errors.append(f"{path.name}: {traceback.format_exc(limit=3)}")
    return rows, errors


def to_markdown(rows: list[dict]) -> str:
    head = "| benchmark | ours | peer | unit | ours / peer | goal |\n|---|---|---|---|---|---|\n"
    body = "".join(
        f"| {r['benchmark']} | {_fmt(r.get('ours'))} | {_fmt(r.get('peer'))} | "
        f"{r.get('unit', '')} | {_fmt(r.get('ratio'))} | {r.get('goal', '')} |\n"
        for r in rows
    )
    return head + body


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smoke run: 1-2 repetitions")
    parser.add_argument("--only", nargs="*", help="substrings of bench file names to run")
    parser.add_argument("--out", help="also write the Markdown table to this file")
    parser.add_argument("--json", help="also write the rows and the failures to this JSON file")
    args = parser.parse_args(argv)
    rows, errors = collect(args.quick, args.only)
    stamp = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d")
    text = f"Measured {stamp} on {machine_line()}.\n\n" + to_markdown(rows)
    print(text)
    for e in errors:
        print(f"FAILED {e}", file=sys.stderr)
    if args.out:
        Path(args.out).write_text(text)
    if args.json:
        Path(args.json).write_text(json.dumps({"rows": rows, "errors": errors}, indent=1))
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
