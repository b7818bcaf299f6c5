"""The study machinery every experiment of ``sim`` shares: seeds, parallel runs, tables, figures.

- :func:`seed_list`: the seeds a study runs over;
- :func:`run_parallel`: picklable tasks run with joblib, results in order, progress on stderr;
- :func:`markdown_table`, :func:`write_table`: rows as Markdown, and as CSV plus Markdown
  files written whole;
- :func:`write_study`: a study's tables and its figure into one folder;
- :func:`save_figure`: a pyplot figure laid out tightly, saved whole, closed;
- :func:`renamed`: a keyword renamed to the house's spelling, the old one still taken with a
  ``FutureWarning``.

The experiments (:mod:`sim.insertion`, :mod:`sim.pushing`, ...) import these from here and
not from one another: each experiment is a room of its own (``tests/test_rooms.py``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "markdown_table",
    "renamed",
    "run_parallel",
    "save_figure",
    "seed_list",
    "write_study",
    "write_table",
]


def seed_list(seeds: int | Sequence[int]) -> list[int]:
    """Return the seeds a study runs over: ``0, ..., seeds - 1`` for a number, else the seeds.

    Parameters
    ----------
    seeds : int or sequence of int
        How many seeds (``0, 1, ...``), or the seeds themselves.

    Returns
    -------
    list of int

    Raises
    ------
    ValueError
        Naming ``seeds`` if there is none.

    Examples
    --------
    >>> seed_list(3), seed_list((7, 11))
    ([0, 1, 2], [7, 11])
    """
    out = list(range(int(seeds))) if np.ndim(seeds) == 0 else [int(s) for s in seeds]
    if not out:
        raise ValueError("seeds: expected at least one seed")
    return out


def renamed(old_value: Any, new_value: Any, old: str, new: str, new_default: Any = None) -> Any:
    """Return the value of a renamed keyword: the new one, or the old one with a warning.

    Parameters
    ----------
    old_value, new_value
        What the caller passed under the old name (``None``: not passed) and the new one.
    old, new : str
        The two names.
    new_default
        The new keyword's default object (compared by identity: not passed).

    Raises
    ------
    TypeError
        If both names were passed.

    Examples
    --------
    >>> import warnings
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     renamed((0.13,), None, "depths", "eval_depths")
    (0.13,)
    >>> print(caught[0].category.__name__, caught[0].message)
    FutureWarning depths= is renamed eval_depths= (the name every experiment uses)
    """
    if old_value is None:
        return new_value
    if new_value is not new_default:
        raise TypeError(f"{new}: given twice, as {new}= and as its old name {old}=")
    import warnings

    warnings.warn(
        f"{old}= is renamed {new}= (the name every experiment uses)", FutureWarning, stacklevel=3
    )
    return old_value


def _progress(results, total: int, desc: str):
    """Yield ``results``, reporting progress on stderr as each one finishes.

    On a terminal a tqdm bar; otherwise (a log file, a pipe, CI) one line per finished run
    with the elapsed time, ``desc: 3/40 done, 71 s``, so a log shows progress from the start
    instead of a single line of carriage returns.
    """
    import sys
    import time

    if sys.stderr.isatty():
        from tqdm import tqdm

        yield from tqdm(results, total=total, desc=desc)
        return
    t0 = time.perf_counter()
    print(f"{desc}: 0/{total} started", file=sys.stderr, flush=True)
    for k, result in enumerate(results, 1):
        print(
            f"{desc}: {k}/{total} done, {time.perf_counter() - t0:.0f} s",
            file=sys.stderr,
            flush=True,
        )
        yield result


def run_parallel(fn, tasks, n_jobs, quiet, desc):
    """Run ``fn(*task)`` over tasks with joblib; results in order.

    Unless ``quiet``, progress goes to stderr as each task finishes (:func:`_progress`: a
    tqdm bar on a terminal, else a line per finished task with the elapsed time).

    Parameters
    ----------
    fn : callable
        A picklable function (module level) for more than one worker.
    tasks : sequence of tuple
        The arguments of each call.
    n_jobs : int
        joblib workers; 1 (or a single task) runs in this process.
    quiet : bool
        No progress output.
    desc : str
        Name of the runs in the progress output.

    Returns
    -------
    list
        ``[fn(*t) for t in tasks]``, in the order of ``tasks``.

    Examples
    --------
    >>> run_parallel(pow, [(2, 3), (3, 2)], 1, True, "powers")
    [8, 9]
    """
    from joblib import Parallel, delayed

    if n_jobs == 1 or len(tasks) <= 1:
        it = (fn(*t) for t in tasks)
    else:
        it = Parallel(n_jobs=n_jobs, return_as="generator")(delayed(fn)(*t) for t in tasks)
    if not quiet:
        it = _progress(it, len(tasks), desc)
    return list(it)


def _fmt(v: Any) -> str:
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        return f"{v:.3f}" if abs(v) < 100 else f"{v:.1f}"
    return str(v)


def markdown_table(rows: list[dict]) -> str:
    """Return rows as a Markdown table (columns in order of first appearance).

    Floats are written with 3 decimals (1 from 100 on), booleans as ``yes`` / ``no``, a
    missing cell empty.

    Examples
    --------
    >>> print(markdown_table([{"method": "lwr", "rmse_N": 1.23456, "success": True}]))
    | method | rmse_N | success |
    |---|---|---|
    | lwr | 1.235 | yes |
    <BLANKLINE>
    """
    if not rows:
        return ""
    cols = list(dict.fromkeys(k for r in rows for k in r))
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        lines.append("| " + " | ".join(_fmt(r.get(c, "")) for c in cols) + " |")
    return "\n".join(lines) + "\n"


def write_table(rows: list[dict], stem: Path) -> None:
    """Write rows to ``stem.csv`` and ``stem.md``, each whole (columns in order of first use).

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     write_table([{"depth_cm": 13, "rmse_N": 0.5}], Path(tmp) / "results")
    ...     print((Path(tmp) / "results.csv").read_text().split())
    ['depth_cm,rmse_N', '13,0.5']
    """
    import csv

    from asm.atomic import atomic_write, write_text

    cols = list(dict.fromkeys(k for r in rows for k in r))
    with atomic_write(stem.with_suffix(".csv"), newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in rows:
            w.writerow(r)
    write_text(stem.with_suffix(".md"), markdown_table(rows))


def write_study(
    out: str | Path,
    tables: Mapping[str, list[dict]],
    figure: str,
    plot: Callable[[Path], Any],
) -> Path:
    """Write a study's tables and its figure into the folder ``out`` (created if missing).

    Parameters
    ----------
    out : path
        The folder.
    tables : mapping of str to list of dict
        File stem -> rows: each written as ``out/<stem>.csv`` and ``out/<stem>.md``
        (:func:`write_table`).
    figure : str
        File name of the figure in ``out`` (e.g. ``"growth.png"``).
    plot : callable
        ``plot(path)`` draws the figure and saves it at ``path``.

    Returns
    -------
    Path
        The folder.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     o = write_study(tmp, {"rows": [{"a": 1}]}, "fig.txt", lambda p: p.write_text("-"))
    ...     print(sorted(f.name for f in o.iterdir()))
    ['fig.txt', 'rows.csv', 'rows.md']
    """
    o = Path(out)
    o.mkdir(parents=True, exist_ok=True)
    for stem, rows in tables.items():
        write_table(rows, o / stem)
    plot(o / figure)
    return o


def save_figure(fig: Any, path: Path, dpi: int = 110, **layout: Any) -> Path:
    """Lay a pyplot figure out tightly, save it whole at ``path`` and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        A figure made by :mod:`matplotlib.pyplot` (closed afterwards).
    path : Path
        Where the image goes.
    dpi : int, default=110
        Resolution (dots per inch).
    **layout
        Passed to ``fig.tight_layout`` (e.g. ``rect``).

    Returns
    -------
    Path
        ``path``.

    Examples
    --------
    >>> import tempfile
    >>> from matplotlib.figure import Figure
    >>> fig = Figure()
    >>> _ = fig.add_subplot().plot([0, 1], [0, 1])
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     print(save_figure(fig, Path(tmp) / "line.png").name)
    line.png
    """
    import matplotlib.pyplot as plt

    from asm.atomic import save_figure as save_whole

    fig.tight_layout(**layout)
    save_whole(fig, path, dpi=dpi)
    plt.close(fig)
    return path
