"""``asm reproduce``: the papers' observations as one table (:mod:`sim.reproduce`).

Runs the default insertion (Kramberger et al. 2016) and pushing (Girgin and Ugur) experiments
over several seeds and prints one row per observation (K1-K5, G1-G5) with its measure, its
spread over the seeds, the fixed criterion and whether the simulation reproduces it.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

from sim.cli.options import positive_int
from sim.cli.parsers import add_recording, recording_mode

__all__ = ["DEFAULT_SEEDS", "QUICK_SEEDS", "ROW_SCHEMA", "add_reproduce", "run_command", "seeds_of"]

_STR = {"type": "string"}
_NUM_OR_NULL = {"type": ["number", "null"]}
#: JSON Schema of one row of ``asm reproduce --json`` (table ``rows``)
ROW_SCHEMA: dict[str, Any] = {
    "type": "object",
    "required": [
        "id",
        "paper",
        "figure",
        "observation",
        "measure",
        "value",
        "spread",
        "criterion",
        "reproduced",
    ],
    "properties": {
        "id": {"type": "string", "pattern": "^[KG][1-5]$"},
        "paper": _STR,
        "figure": _STR,
        "observation": _STR,
        "measure": _STR,
        "value": _NUM_OR_NULL,
        "spread": _NUM_OR_NULL,
        "criterion": _STR,
        "reproduced": {"type": "boolean"},
        "details": {"type": "object"},
    },
    "additionalProperties": False,
}


#: seeds per experiment without ``--seeds``: the full table, and ``--quick``'s smoke test
DEFAULT_SEEDS, QUICK_SEEDS = 5, 1


def seeds_of(args: argparse.Namespace) -> int:
    """Return the seeds to run: ``--seeds``, else 1 with ``--quick`` and 5 without."""
    if args.seeds is not None:
        return int(args.seeds)
    return QUICK_SEEDS if args.quick else DEFAULT_SEEDS


def run_command(args: argparse.Namespace, run: Any) -> tuple[list[dict], str]:
    """Run the observation table for the parsed ``args``; return its JSON rows and Markdown.

    Parameters
    ----------
    args : argparse.Namespace
        ``seeds``, ``jobs``, ``quick``, ``physics``, ``recording``, ``quiet``, ``json``.
    run : sim.cli.run.Run
        The run whose folder receives ``reproduce.json``, ``reproduce.md`` and the figures.

    Returns
    -------
    rows : list of dict
        One per observation (:func:`sim.reproduce.rows_to_json`).
    table : str
        The Markdown table (:func:`sim.reproduce.format_table`).
    """
    from sim.reproduce import format_table, rows_to_json, run_reproduce

    rows = run_reproduce(
        seeds=seeds_of(args),
        n_jobs=args.jobs,
        quick=args.quick,
        out=run.out,
        quiet=bool(args.quiet or args.json),
        physics=args.physics,
        recording=recording_mode(args.recording),
    )
    return rows_to_json(rows), format_table(rows)


def add_reproduce(sub: Any, func: Callable, common: Callable) -> None:
    """Add the ``reproduce`` sub-command (runs ``func(args)``; ``common`` adds shared options)."""
    p = sub.add_parser(
        "reproduce",
        help="the papers' observations (K1-K5, G1-G5) as one table, over several seeds",
        description="Runs the default insertion and pushing experiments over --seeds seeds and "
        "evaluates ten observations of the two papers against criteria fixed in advance "
        "(sim/reproduce/criteria.py): a row is 'reproduced' only if its criterion holds. "
        "Writes reproduce.json, reproduce.md and two figures. About 3 minutes on 2 free "
        "cores with the defaults; --quick for a smoke test.",
    )
    p.add_argument(
        "--seeds",
        type=positive_int,
        default=None,
        help=f"seeds per experiment (the spread is over them; default {DEFAULT_SEEDS}, "
        f"{QUICK_SEEDS} with --quick)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help=f"small configuration: {QUICK_SEEDS} seed unless --seeds is given, short runs "
        "(insertion library 16/12/8 cm, one held-out depth; one push per condition)",
    )
    p.add_argument(
        "--physics",
        choices=["lab", "lab_aluminium", "bore"],
        default="lab",
        help="insertion physics: 'lab' (default; stacked-plate hole of the paper's materials, "
        "reactive teacher), 'lab_aluminium' (aluminium plates) or 'bore' (plain bore, "
        "scripted teacher), as in 'asm insertion --physics'",
    )
    add_recording(p)
    common(p, seed=False)
    p.set_defaults(func=func)
