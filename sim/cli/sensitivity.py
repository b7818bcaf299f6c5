"""``asm sensitivity``: the sensitivity study of the papers' observations, one command.

Sweeps, one parameter at a time, the physical parameters that plausibly govern each
observation (:mod:`sim.insertion.sensitivity`: fixture tolerance, friction, teacher
variability, grip compliance for K1-K4; :mod:`sim.pushing.sensitivity`: joint compliance,
finger clearance, box mass distribution, table friction for G1, G2, G4), with ``--seeds``
seeds per point, in parallel with joblib, and writes per-run and per-point tables and one
figure per observation into ``--out``.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from typing import Any

from sim.cli.options import choice_list, positive_int
from sim.cli.parsers import add_recording, recording_mode

__all__ = ["add_sensitivity", "run_command"]

_EXPERIMENTS = ("insertion", "pushing")


def _say(args: argparse.Namespace, text: str) -> None:
    """Print one progress line on stderr (unless ``--quiet`` or ``--json``)."""
    if not (args.quiet or args.json):
        print(f"asm sensitivity: {text}", file=sys.stderr, flush=True)


def run_command(args: argparse.Namespace, run: Any) -> list[dict]:
    """Run the study for the parsed ``args``; return one summary row per swept point.

    Progress goes to stderr from the start (unless ``--quiet`` or ``--json``): a line when
    each experiment starts and ends, with the elapsed time; the insertion study's runs
    count up as they finish (:func:`sim.insertion.runs.run_parallel`), the pushing study's
    points through joblib's own report (``verbose``) when they run in parallel.

    Parameters
    ----------
    args : argparse.Namespace
        ``experiment`` (list of names), ``seeds``, ``jobs``, ``quick``, ``quiet``, ``json``,
        ``recording`` (the insertion demonstrations' wrench,
        :func:`sim.cli.parsers.recording_mode`).
    run : sim.cli.run.Run
        The run whose folder receives the tables and figures (one subfolder per experiment).

    Returns
    -------
    list of dict
        The per-point summaries of each experiment, with a leading ``experiment`` field.
    """
    from joblib import parallel_config

    rows: list[dict] = []
    quiet = bool(args.quiet or args.json)
    start = time.perf_counter()
    for name in args.experiment:
        out = run.out / name
        t0 = time.perf_counter()
        seeds = f"{args.seeds} seed{'s' if args.seeds != 1 else ''}"
        _say(args, f"{name} study started ({seeds} per point, --jobs {args.jobs})")
        if name == "insertion":
            from sim.insertion.sensitivity import QUICK_PROTOCOL, run_insertion_sensitivity

            params = {"variability": (0.5, 2.0)} if args.quick else None
            protocol = QUICK_PROTOCOL if args.quick else {}
            recording = recording_mode(getattr(args, "recording", "paper"))
            _, summary = run_insertion_sensitivity(
                params, args.seeds, args.jobs, out, recording=recording, quiet=quiet, **protocol
            )
            summary = [{**r, "recording": recording or "paper"} for r in summary]
        else:
            from sim.pushing.sensitivity import run_pushing_sensitivity

            params = {"rated_deflection": (0.05, 0.2)} if args.quick else None
            with parallel_config(verbose=0 if quiet else 10):  # a line per finished point
                summary = run_pushing_sensitivity(params, args.seeds, args.jobs, out)["summary"]
        wall = round(time.perf_counter() - t0, 1)
        _say(args, f"{name} study done in {wall:.0f} s ({time.perf_counter() - start:.0f} s)")
        rows.extend({"experiment": name, **r, "experiment_wall_s": wall} for r in summary)
    return rows


def add_sensitivity(sub: Any, func: Callable, common: Callable) -> None:
    """Add the ``sensitivity`` sub-command (runs ``func(args)``; ``common`` adds shared options)."""
    p = sub.add_parser(
        "sensitivity",
        help="sweep the physical parameters behind the papers' observations (K1-K4, G1, G2, G4)",
        description="One parameter at a time around the documented physics (stacked-plate hole "
        "and reactive teacher for insertion; the as-built Baxter for pushing), --seeds seeds per "
        "point, joblib-parallel. Values come from datasheets, standards or documented ranges "
        "(models/README.md, models/README_baxter.md), never from the observation. The defaults "
        "take about 20-30 minutes per experiment with --jobs 2; --quick sweeps one parameter.",
    )
    p.add_argument(
        "--experiment",
        type=choice_list(_EXPERIMENTS),
        default=list(_EXPERIMENTS),
        help="insertion, pushing or both (comma-separated; default both)",
    )
    p.add_argument("--seeds", type=positive_int, default=5, help="seeds per point (default 5)")
    p.add_argument("--quick", action="store_true", help="one parameter, two values (smoke test)")
    add_recording(p)
    common(p, seed=False)
    p.set_defaults(func=func)
