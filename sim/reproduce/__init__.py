"""The papers' own observations as one table (Kramberger et al. 2016; Girgin and Ugur).

:func:`run_reproduce` runs the default insertion experiment (three setups) and the default
pushing experiment (planar env) over several seeds, measures ten observations of the papers
(K1-K5: Kramberger et al. 2016, Figs. 7-10 and the iterative learning of Abu-Dakka et al.
2015; G1-G5: Girgin and Ugur, Figs. 3, 5, 6) and checks each against a fixed criterion
(:mod:`sim.reproduce.criteria`). :func:`format_table` and :func:`rows_to_json` present the
result. Modules: ``criteria`` (the row type and the criteria), ``insertion_measures``,
``pushing_measures`` (slip and onset detectors), ``rows`` (aggregation over seeds),
``table``, ``figures``.

(The figures below were measured with the guided recording -- the wrist sensor during the
guiding, the only recording before 2026-12-25; the default is now the paper's per robot,
:mod:`sim.insertion.replay`.)
Measured (``run_reproduce(seeds=5, n_jobs=2, out=DIR)``, 2026-12-17, insertion on the lab
physics, 159 s wall on 2 cores with one light job beside it; 704 s on the same cores shared
with four heavy jobs, every value identical): all 5 seeds completed.
Value ± sample std over seeds:

====  ==================  ===========  ============================================
row   value               reproduced   per setup / detail
====  ==================  ===========  ============================================
K1    0.845 ± 0.064       no           LWR-4 round 0.66, square 0.64, UR5 0.85
K2    0.967 ± 0.117       no           0.92 / 0.92 / 0.97
K3    0.980 ± 0.001       no           0.980 / 0.991 (UR5 0.972)
K4    0.0 ± 0.0           no           0/30 nearest, 0/30 generalized UR5 stops
K5    1.002 ± 0.004       no           RMSE last/first 0.94 / 0.95 / 0.91; duration
                                       1.001 / 1.002 / 1.002
G1    0.0 ± 0.0           no           13/15 slip, all after the first half (mean
                                       t/tau 0.65; contact only begins at ~0.4)
G2    0.064 ± 0.014       yes          0.32 cm with vs 5.04 cm without, 0 slips/stops
G3    +0.065 ± 0.090 cm   yes          0.28 vs 0.22 cm
G4    0.318 ± 0.006       yes          15/15 onsets (at the first contact); the
                                       detector also fires in 15/30 default runs
G5    0.40 ± 0.08         yes          interpolated 0.72 N, A 1.79 N, B 1.94 N
====  ==================  ===========  ============================================

On the plain bore (``physics="bore"``; seed 2 fails there: the UR5 teacher's 4 cm
demonstration starts on the bottom, 12 samples for the DMP's 50 basis functions): K1 0.905 ±
0.187, K2 0.932 ± 0.123, K3 1.010 ± 0.015, K4 0/24, K5 1.14 ± 0.64 (4 seeds).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

from sim.reproduce.criteria import ObservationRow
from sim.reproduce.table import format_table, rows_to_json, write_table

__all__ = ["ObservationRow", "format_table", "rows_to_json", "run_reproduce"]


def _say(progress: bool, msg: str) -> None:
    if progress:
        print(f"[reproduce] {msg}", file=sys.stderr, flush=True)


def _check(seeds: int, n_jobs: int) -> None:
    if isinstance(seeds, bool) or int(seeds) != seeds or seeds < 1:
        raise ValueError(f"seeds: expected a positive integer, got {seeds!r}")
    if isinstance(n_jobs, bool) or int(n_jobs) != n_jobs or n_jobs < 1:
        raise ValueError(f"n_jobs: expected a positive integer, got {n_jobs!r}")


def _guarded(fn: Any, index: int, **kw: Any) -> dict[str, Any]:
    """Run ``fn(index, **kw)``; a failing seed becomes ``{"seed", "error"}`` (reported)."""
    try:
        return fn(index, **kw)
    except Exception as exc:  # a failed experiment is a result of the table, not a crash
        return {"seed": index, "error": f"{type(exc).__name__}: {exc}"}


def _with_failures(build: Any, results: list[dict]) -> list[ObservationRow]:
    """Build rows from the seeds that completed; name the failed ones in every row."""
    ok = [r for r in results if "error" not in r]
    failed = {str(r["seed"]): r["error"] for r in results if "error" in r}
    rows = build(ok)
    for r in rows:
        r.details["seeds_completed"] = len(ok)
        if failed:
            r.details["failed_seeds"] = failed
            r.measure += f" (seeds {', '.join(failed)} failed, see details)"
    return rows


def run_reproduce(
    *,
    seeds: int = 5,
    n_jobs: int = 1,
    quick: bool = False,
    out: str | Path | None = None,
    quiet: bool = False,
    physics: str = "lab",
    recording: str | None = None,
    progress: bool | None = None,
) -> list[ObservationRow]:
    """Run the default experiments over ``seeds`` seeds and evaluate the ten observations.

    Insertion: :func:`sim.insertion.experiment.run_insertion_experiment` with its defaults
    and ``seed = 0, ..., seeds - 1`` (:func:`sim.reproduce.insertion_measures.insertion_seed`).
    Pushing: the planar environment's Table I at the calibrated gain (3 runs per condition)
    and the generalization of §III-G, seed index ``0, ..., seeds - 1``
    (:func:`sim.reproduce.pushing_measures.pushing_seed`; index 0 is the default experiment).

    Parameters
    ----------
    seeds : int, default=5
        Seeds per experiment (the spread of every row is over them).
    n_jobs : int, default=1
        Worker processes: the insertion experiment's ``n_jobs``; the pushing seeds run in
        parallel over as many processes.
    quick : bool, default=False
        Small settings (tests): insertion library 16/12/8 cm, one held-out depth (13 cm),
        2 iterative-learning repetitions; pushing 1 run per condition and 2 demonstrations
        per generalization model. The criteria are the same.
    out : path, optional
        Folder for ``reproduce.json``, ``reproduce.md``, ``reproduce_insertion.png`` and
        ``reproduce_pushing.png``.
    quiet : bool, default=False
        Print nothing; otherwise one line per stage to stderr (the table itself is not
        printed).
    physics : {"lab", "bore"}, default="lab"
        The insertion physics (:data:`sim.insertion.plates.PRESETS`): the stacked-plate hole
        and the reactive teacher, or the plain bore with the scripted teacher.
    recording : {"replayed", "guided"} or None, default=None
        How the insertion demonstrations' wrench is recorded
        (:func:`sim.insertion.demonstrator.demonstrate`): ``None`` the paper's per robot
        (Kramberger et al. 2016, §III-A: replayed for the LWR-4, guided with the wrist
        sensor for the UR5).
    progress : bool, optional
        The former spelling, ``progress = not quiet`` (``FutureWarning``).

    Notes
    -----
    A seed whose experiment raises is left out of the rows and named in every row's
    ``details["failed_seeds"]`` and ``measure``; ``details["seeds_completed"]`` counts the
    rest (a row with no completed seed has no value and is not reproduced).

    Returns
    -------
    list of ObservationRow
        K1-K5, G1-G5 in that order; the insertion rows' ``details["recording"]`` holds the
        requested mode (``"paper"`` for ``None``) and the mode of each robot's library.
    """
    if progress is not None:
        import warnings

        warnings.warn(
            "progress= is renamed quiet= (quiet = not progress), the name every experiment uses",
            FutureWarning,
            stacklevel=2,
        )
        quiet = not progress
    progress = not quiet
    _check(seeds, n_jobs)
    modes = _recording_modes(recording)  # names a bad ``recording`` before any run
    t0 = time.perf_counter()
    ins = _insertion_seeds(seeds, n_jobs, quick, physics, recording, progress, t0)
    push = _pushing_seeds(seeds, n_jobs, quick, progress, t0)
    rows = _table(ins, push, recording, modes)
    wall = time.perf_counter() - t0
    _say(progress, f"wall time {wall:.0f} s")
    if out is not None:
        head = (
            f"# Reproduction table\n\nseeds = {seeds}, n_jobs = {n_jobs}, quick = {quick}, "
            f"insertion physics {physics}, recording {recording or 'paper'}, "
            f"wall time {wall:.0f} s"
        )
        _write_outputs(Path(out), rows, push, head)
    return rows


def _recording_modes(recording: str | None) -> dict[str, str]:
    """Return the insertion recording mode per robot (``ValueError`` naming a bad one)."""
    from sim.insertion.replay import resolve_recording

    return {robot: resolve_recording(recording, robot) for robot in ("lwr4", "ur5")}


def _insertion_seeds(
    seeds: int,
    n_jobs: int,
    quick: bool,
    physics: str,
    recording: str | None,
    progress: bool,
    t0: float,
) -> list[dict[str, Any]]:
    """Run the insertion experiment once per seed, one after the other (guarded).

    Each seed's experiment runs on ``n_jobs`` processes; a progress line per seed gives
    the time since ``t0`` (s, :func:`time.perf_counter`).
    """
    from sim.reproduce.insertion_measures import insertion_seed

    ins = []
    for i in range(int(seeds)):
        ins.append(
            _guarded(
                insertion_seed,
                i,
                n_jobs=int(n_jobs),
                quick=quick,
                physics=physics,
                recording=recording,
            )
        )
        _say(
            progress,
            f"insertion seed {i + 1}/{seeds} ({time.perf_counter() - t0:.0f} s)"
            + (f": FAILED {ins[-1]['error']}" if "error" in ins[-1] else ""),
        )
    return ins


def _pushing_seeds(
    seeds: int, n_jobs: int, quick: bool, progress: bool, t0: float
) -> list[dict[str, Any]]:
    """Run the pushing measures once per seed (guarded), over ``n_jobs`` processes.

    Failed seeds and the end are reported with the time since ``t0`` (s).
    """
    from sim.reproduce.pushing_measures import pushing_seed

    kw = {"runs": 1, "n_demos": 2} if quick else {}
    if n_jobs == 1 or seeds == 1:
        push = [_guarded(pushing_seed, i, **kw) for i in range(int(seeds))]
    else:
        from joblib import Parallel, delayed

        push = Parallel(n_jobs=int(n_jobs))(
            delayed(_guarded)(pushing_seed, i, **kw) for i in range(int(seeds))
        )
    for s in push:
        if "error" in s:
            _say(progress, f"pushing seed {s['seed']}: FAILED {s['error']}")
    _say(progress, f"pushing seeds done ({time.perf_counter() - t0:.0f} s)")
    return push


def _table(
    ins: list[dict], push: list[dict], recording: str | None, modes: dict[str, str]
) -> list[ObservationRow]:
    """Return the rows K1-K5 (from ``ins``) and G1-G5 (from ``push``).

    The insertion rows' ``details["recording"]`` holds the requested mode and ``modes``,
    how each robot's library was recorded.
    """
    from sim.reproduce.rows import insertion_rows, pushing_rows

    ins_rows = _with_failures(insertion_rows, ins)
    for r in ins_rows:
        r.details["recording"] = {"requested": recording or "paper", **modes}
    return ins_rows + _with_failures(pushing_rows, push)


def _write_outputs(o: Path, rows: list[ObservationRow], push: list[dict], head: str) -> None:
    """Write the table (JSON, Markdown under ``head``) and the two figures to folder ``o``."""
    from sim.reproduce.figures import insertion_figure, pushing_figure

    o.mkdir(parents=True, exist_ok=True)
    write_table(rows, o, header=head)
    insertion_figure(rows, o)
    pushing_figure(rows, push, o)
