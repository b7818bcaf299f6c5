"""Output of the ``asm`` command line (:mod:`sim.cli`): results tables and failure reports.

A table is printed once, with the columns that are empty, zero or false in every row left out
and named below it; ``--json`` prints one document instead (:mod:`sim.cli.json_schema`). A failed
execution is reported on its own line (an open tqdm bar is closed first), and the
result files the failed, interrupted or terminated run had already written or changed are
named as incomplete.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
import traceback
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from sim.cli.options import CLIError
from sim.cli.run import run_files
from sim.cli.stop import Terminated

__all__ = [
    "RunFailed",
    "close_progress_bars",
    "emit",
    "finish",
    "report_failure",
    "report_interrupt",
    "report_library",
    "results_in",
]


def _blank(v: Any) -> bool:
    return v is None or v == "" or v is False or (isinstance(v, (int, float)) and v == 0)


def emit(rows: list[dict], args: argparse.Namespace, title: str = "") -> None:
    """Print a results table, leaving out the columns that are blank in every row.

    A column whose every value is None, empty, zero or false (e.g. ``protective_stop`` when
    no run stopped) is named in a note under the table instead of printed.
    """
    if getattr(args, "quiet", False) or getattr(args, "json", False) or not rows:
        return
    every = list(dict.fromkeys(k for r in rows for k in r))
    cols = [c for c in every if not all(_blank(r.get(c)) for r in rows)]
    cells = [[_cell(r.get(c)) for c in cols] for r in rows]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(cols)]
    if title:
        print(title)
    print("  ".join(c.ljust(w) for c, w in zip(cols, widths, strict=True)).rstrip())
    for row in cells:
        print("  ".join(v.ljust(w) for v, w in zip(row, widths, strict=True)).rstrip())
    left_out = [c for c in every if c not in cols]
    if left_out:
        print(f"(zero, false or empty in every row: {', '.join(left_out)})")
    print()


def finish(
    args: argparse.Namespace,
    text: list[tuple[str, list[dict]]],
    tables: dict[str, list[dict]],
    run: Any = None,
) -> None:
    """Report a successful run: its tables and written files, or its ``--json`` document.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options (``command``, ``json``, ``quiet``).
    text : list of (str, list of dict)
        The tables printed without ``--json``, each with its title.
    tables : dict of str to list of dict
        The tables of the JSON document (:data:`sim.cli.json_schema.SCHEMAS`).
    run : sim.cli.run.Run, optional
        The run that wrote files (its manifest is written here).
    """
    from sim.cli.json_schema import document

    files = run.finish() if run is not None else []
    if args.json:
        out = None if run is None else str(run.out)
        doc = document(args.command, tables, files, out)
        print(json.dumps(doc, indent=1, allow_nan=False), file=getattr(args, "stdout", sys.stdout))
        return
    for title, rows in text:
        emit(rows, args, title)
    if run is not None:
        run.report()


def _cell(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


class RunFailed(Exception):
    """An error raised while a command was executing (progress bars may be on screen)."""

    def __init__(self, exc: BaseException, written: list[Path]) -> None:
        super().__init__(str(exc))
        self.exc = exc
        self.written = written


def _changed(out: Path, before: dict[Path, int]) -> list[Path]:
    """Return the result files under ``out`` written or changed since ``before``."""
    return sorted(p for p, mtime in run_files(out).items() if before.get(p) != mtime)


@contextlib.contextmanager
def results_in(out: Path, args: argparse.Namespace) -> Iterator[None]:
    """Run a command's executions; on failure or interruption, name the files it wrote.

    A failure becomes :class:`RunFailed`; a :class:`KeyboardInterrupt` (Ctrl-C, or SIGTERM as
    :class:`sim.cli.stop.Terminated`) propagates with the list in its ``written`` attribute.
    Files are written whole (:mod:`asm.atomic`), so a named file is complete in itself; the
    run's results as a set are what is incomplete.
    """
    before = run_files(out)
    try:
        yield
    except (CLIError, ValueError, RuntimeError, OSError) as exc:
        raise RunFailed(exc, _changed(out, before)) from exc
    except KeyboardInterrupt as exc:
        exc.written = _changed(out, before)  # type: ignore[attr-defined]
        raise


def close_progress_bars(exc: BaseException) -> None:
    """Close the tqdm bars a failed run left open, so that its error starts its own line.

    A bar that a loop was iterating is closed by tqdm as the error leaves the loop; one
    that a function of the run still holds (``bar = tqdm(total=n)``) stays open, and would
    be drawn again below the error, as long as the error's traceback keeps that function's
    variables. Those variables are released here (:func:`traceback.clear_frames`, for the
    error and the errors it was raised from or during), which closes the bar.

    Parameters
    ----------
    exc : BaseException
        The failure or interruption being reported.
    """
    seen: set[int] = set()
    pending: list[BaseException | None] = [exc]
    while pending:
        e = pending.pop()
        if e is None or id(e) in seen:
            continue
        seen.add(id(e))
        traceback.clear_frames(e.__traceback__)
        pending += [e.__cause__, e.__context__]


def report_interrupt(command: str, exc: KeyboardInterrupt) -> None:
    """Say that the run was interrupted (or terminated), and name the incomplete files."""
    close_progress_bars(exc)
    sys.stdout.flush()
    how = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted"
    print(f"\nasm {command}: {how}", file=sys.stderr)
    written = getattr(exc, "written", None)
    if written:
        names = ", ".join(str(p) for p in written)
        print(
            f"asm {command}: note: the run was stopped after writing {names}; these results "
            f"are incomplete",
            file=sys.stderr,
        )


def report_failure(command: str, failure: RunFailed) -> None:
    """Print a failed run's error on its own line, and name the incomplete result files."""
    close_progress_bars(failure)
    sys.stdout.flush()
    print(file=sys.stderr)  # a progress bar may still hold the current line
    print(f"asm {command}: error: {failure.exc}", file=sys.stderr)
    if failure.written:
        names = ", ".join(str(p) for p in failure.written)
        print(
            f"asm {command}: note: the run failed after writing {names}; these results are "
            f"incomplete",
            file=sys.stderr,
        )


def recording_rows(library: Any) -> list[dict]:
    """One row per recording of a library: index, samples, duration (s), task parameters."""
    rows = []
    for i, demo in enumerate(library):
        row: dict[str, Any] = {
            "recording": i,
            "n_samples": int(demo.n_samples),
            "duration_s": float(demo.duration),
        }
        row.update({str(k): float(v) for k, v in dict(demo.params).items()})
        rows.append(row)
    return rows


def report_library(args: argparse.Namespace, path: Path, library: Any, message: str) -> None:
    """Report a library an import wrote: one line, or with ``--json`` the document.

    Parameters
    ----------
    args : argparse.Namespace
        ``command``, ``quiet``, ``json`` (and ``stdout``, where the document goes).
    path : Path
        The library file written.
    library : asm.data.DemonstrationLibrary
        What was written (its recordings are the table ``rows``).
    message : str
        The line printed without ``--json`` (``wrote ...``).
    """
    if getattr(args, "json", False):
        from sim.cli.json_schema import document

        rows = recording_rows(library)
        doc = document(args.command, {"rows": rows}, [path.name], str(path.parent))
        print(json.dumps(doc, indent=1, allow_nan=False), file=getattr(args, "stdout", sys.stdout))
    elif not getattr(args, "quiet", False):
        print(message)
