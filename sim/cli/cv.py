"""``asm cv``: held-out RMSE of sensory models over the task conditions of a library.

Every selected model is scored on every split; a model that fails on a split (e.g. an
interpolating model asked to extrapolate to an end depth) fills that split's rows with the
reason, and the other models and splits still run. The reason's advice is worded in the
command line's spelling (``--set out_of_range=clamp``), not the Python argument's.

``--task pushing`` holds out the final wrist angles of pushes it teaches itself (Girgin and
Ugur): offline, or with ``--score execution`` executed at the held-out angle
(:func:`sim.pushing.model_selection.pushing_cv_rows`; the ranking over seeds is
:func:`~sim.pushing.model_selection.pushing_model_selection`).

Offline scores never mix units under a unit's name: ``rmse_N`` is the force RMSE (N, the
channels ``F...``), ``rmse_torque_Nm`` the torque RMSE (N·m, ``M...`` / ``T...``), and
``rmse_mixed_units`` the RMSE over all channels together (what ``rmse_N`` held before issue
22: N and N·m mixed, kept for comparison). ``--per-channel`` adds ``rmse_<channel>_N`` /
``rmse_<channel>_Nm`` per channel. Each is the root mean square per component
(:func:`asm.model_selection.wrench_rmse`).
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from typing import Any

import numpy as np

from sim.cli.cv_execution import (
    OneSplit as _OneSplit,
)
from sim.cli.cv_execution import (
    cv_text,
    execution_row,
    execution_summary,
    insertion_execution_rows,
    pushing_execution_rows,
)
from sim.cli.options import CLIError, check_settings, make_model, model_list, noise
from sim.cli.robot_options import add_robot_file_options, robot_list

__all__ = [
    "CV_HELP",
    "add_cv",
    "cli_advice",
    "cv_rows",
    "cv_summary",
    "cv_text",
    "execution_row",
    "execution_summary",
    "held_out_key",
    "paper_split_check",
    "run_cv",
]

#: what ``--cv paper`` means, in words (the ``--help`` text of the option)
CV_HELP = (
    "how conditions are held out: 'logo' (default) leaves each depth out in turn, fits on "
    "the others and scores the left-out one; 'paper' is the single split of Kramberger et al. "
    "2016, §IV: fit on the library depths 16, 14, ..., 4 cm and score the evaluation depths "
    "15, 13, ..., 5 cm (the library must hold recordings at all 13 depths; the one `asm demo` "
    "saves does)"
)


def _load_library(path: str):
    from asm.data import DemonstrationLibrary

    p = Path(path)
    if not p.exists():
        raise CLIError(f"library: no such file or folder {path!r}")
    try:
        if p.is_dir():
            return DemonstrationLibrary.from_csv(p)
        return DemonstrationLibrary.load(p)
    except ValueError as exc:
        raise CLIError(f"library: {exc}") from exc  # the message names the file once


def _cm(values: Any) -> str:
    return "[" + ", ".join(f"{100 * v:g}" for v in values) + "] cm"


def paper_split_check(groups: np.ndarray) -> None:
    """Refuse ``--cv paper`` on a library that lacks one of the paper's depths.

    Parameters
    ----------
    groups : ndarray of shape (n_samples,)
        Condition (hole depth, m) of each row of the library's table.

    Raises
    ------
    CLIError
        Naming the depths the library has and the ones the split needs but it lacks.
    """
    from asm.model_selection import PAPER_EVALUATION_DEPTHS, PAPER_LIBRARY_DEPTHS

    have = np.unique(np.asarray(groups, dtype=float))

    def missing(values: Any) -> list[float]:
        return [float(v) for v in values if not np.any(np.isclose(have, v, atol=1e-9, rtol=0))]

    lib, test = missing(PAPER_LIBRARY_DEPTHS), missing(PAPER_EVALUATION_DEPTHS)
    if not (lib or test):
        return
    needs = []
    if test:
        needs.append(f"the test depths {_cm(PAPER_EVALUATION_DEPTHS)} (missing {_cm(test)})")
    if lib:
        needs.append(f"the library depths {_cm(PAPER_LIBRARY_DEPTHS)} (missing {_cm(lib)})")
    raise CLIError(
        f"library: the library has depths {_cm(have)}; --cv paper needs "
        + " and ".join(needs)
        + " (use --cv logo, or the library.npz `asm demo` saves)"
    )


def cli_advice(message: str) -> str:
    """Reword a model's advice ``pass key='value'`` as the option ``--set key=value``."""
    return re.sub(
        r"pass (\w+)=['\"]?([\w.+-]+)['\"]?",
        lambda m: f"give --set {m.group(1)}={m.group(2)}",
        message,
    )


#: what the offline columns hold (the title of the table)
_UNITS = "rmse_N forces in N, rmse_torque_Nm torques in N·m, rmse_mixed_units all channels"


def held_out_key(param: str) -> str:
    """Name the held-out condition's column: ``held_out_cm`` for a depth (m), else by name."""
    return "held_out_cm" if param == "depth" else f"held_out_{param}"


def cv_rows(
    names: list[str],
    models: list[Any],
    X,
    y,
    groups,
    cv,
    param: str = "depth",
    *,
    channel_names: Any = None,
    per_channel: bool = False,
) -> list[dict]:
    """Score every model on every split; a failing model's rows carry the reason.

    Parameters
    ----------
    names : list of str
        Registry names of the models (the ``model`` column).
    models : list of estimator
        Unfitted sensory models, one per name.
    X : ndarray of shape (n_samples, n_params + 1)
        The library's table (task parameters, then progress ``s``).
    y : ndarray of shape (n_samples, n_channels)
        Wrench (N, N·m).
    groups : ndarray of shape (n_samples,)
        Condition of each row (depth, m).
    cv : splitter
        ``LeaveOneGroupOut()`` or :class:`asm.model_selection.HeldOutConditions`.
    param : str, default="depth"
        Name of the held-out task parameter (the first one): a ``"depth"`` in metres is
        reported in cm (``held_out_cm``), any other in its own unit (``held_out_<param>``).
    channel_names : sequence of str, optional
        Names of the columns of ``y`` (default ``Fx .. Mz`` for six).
    per_channel : bool, default=False
        Add each channel's RMSE (``rmse_Fx_N``, ..., ``rmse_Mz_Nm``).

    Returns
    -------
    list of dict
        Per model and held-out condition ``{"model", held_out_key(param), "rmse_N",
        "rmse_torque_Nm", "rmse_mixed_units", ["rmse_<channel>_<unit>", ...], "error"}``:
        ``rmse_N`` the force RMSE (N; None without force channels), ``rmse_torque_Nm`` the
        torque RMSE (N·m; None without torque channels), ``rmse_mixed_units`` all channels
        together; every score None and ``error`` the reason when the model failed on that
        split.
    """
    from asm.model_selection import held_out_scores

    splits = list(cv.split(X, y, groups))
    key = held_out_key(param)
    rows: list[dict] = []
    for name, model in zip(names, models, strict=True):
        scores: dict[float, dict] = {}
        errors: dict[float, str] = {}
        for train, test in splits:
            try:
                scores.update(
                    held_out_scores(
                        model,
                        X,
                        y,
                        groups=groups,
                        cv=_OneSplit(train, test),
                        channel_names=channel_names,
                        per_channel=per_channel,
                    )
                )
            except (ValueError, np.linalg.LinAlgError) as exc:
                for value in np.unique(groups[test]):
                    errors[float(value)] = cli_advice(str(exc))
        fields = next(iter(scores.values()), None)
        for cond in sorted({*scores, *errors}):
            got = scores.get(cond)
            row = {"model": name, key: round(100 * cond, 4) if param == "depth" else cond}
            row["rmse_N"] = None if got is None else got["rmse_force_N"]
            row["rmse_torque_Nm"] = None if got is None else got["rmse_torque_Nm"]
            row["rmse_mixed_units"] = None if got is None else got["rmse_mixed_units"]
            for k in fields or {}:
                if k not in ("rmse_force_N", "rmse_torque_Nm", "rmse_mixed_units"):
                    row[k] = None if got is None else got[k]
            row["error"] = errors.get(cond)
            rows.append(row)
    return rows


def cv_summary(rows: list[dict]) -> list[dict]:
    """Per model: the mean held-out RMSEs over the scored conditions and the counts.

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`cv_rows` (or of an execution score).

    Returns
    -------
    list of dict
        ``{"model", "rmse_N_mean", "rmse_torque_Nm_mean", "rmse_mixed_units_mean", "n",
        "failed"}``: the means of ``rmse_N`` (offline the force RMSE, N),
        ``rmse_torque_Nm`` (the torque RMSE, N·m) and ``rmse_mixed_units`` (all channels
        together) over the conditions that have one, each None if none has (every
        condition failed, no such channels, or a score without that column); the number
        of held-out conditions and of failed ones (rows with an ``error``).
    """
    out = []
    for name in dict.fromkeys(r["model"] for r in rows):
        rs = [r for r in rows if r["model"] == name]
        out.append(
            {
                "model": name,
                "rmse_N_mean": _mean_of(rs, "rmse_N"),
                "rmse_torque_Nm_mean": _mean_of(rs, "rmse_torque_Nm"),
                "rmse_mixed_units_mean": _mean_of(rs, "rmse_mixed_units"),
                "n": len(rs),
                "failed": sum(1 for r in rs if r.get("error") is not None),
            }
        )
    return out


def _mean_of(rows: list[dict], key: str) -> float | None:
    """Return the mean of ``key`` over the rows with a value there (None if none has one)."""
    scored = [r[key] for r in rows if r.get(key) is not None]
    return float(np.mean(scored)) if scored else None


def _table(args: argparse.Namespace):
    """Return the table ``(X, y)``, its row groups, the held-out parameter, source, channels."""
    if args.library is None:
        from asm.model_selection import PAPER_EVALUATION_DEPTHS, PAPER_LIBRARY_DEPTHS
        from asm.synthetic import make_insertion_like_library

        depths = np.r_[PAPER_LIBRARY_DEPTHS, PAPER_EVALUATION_DEPTHS]
        X, y, _ = make_insertion_like_library(depths, noise=args.noise, random_state=args.seed)
        source, param, channels = "synthetic insertion-like library", "depth", None
    else:
        lib = _load_library(args.library)
        if not lib.param_names:
            raise CLIError("library: recordings carry no task parameters to hold out")
        X, y, _ = lib.to_table()
        source, param, channels = args.library, str(lib.param_names[0]), lib.channel_names
    from asm.model_selection import condition_groups

    return X, y, condition_groups(X), param, source, channels


def run_cv(args: argparse.Namespace) -> tuple[list[dict], str]:
    """Run ``asm cv``: the rows of :func:`cv_rows` and the table's title."""
    from sklearn.model_selection import LeaveOneGroupOut

    from asm.model_selection import HeldOutConditions

    if getattr(args, "task", "insertion") == "pushing":
        return _pushing_rows(args)
    X, y, groups, param, source, channels = _table(args)
    if args.cv == "paper":
        if param != "depth":
            raise CLIError(f"--cv paper: splits hole depths; the library's parameter is {param!r}")
        paper_split_check(groups)
        cv: Any = HeldOutConditions()
    else:
        cv = LeaveOneGroupOut()
        if np.unique(groups).size < 3:
            raise CLIError("library: leave-one-out needs recordings at >= 3 task conditions")
    models = [make_model(name, args.set) for name in args.model]
    check_settings(models, args.set)
    if args.score == "execution":
        rows = _execution_rows(args, models, X, y, groups, cv, param)
        what = f"closed-loop force-tracking RMSE (N; {args.robot}, {args.peg}, {args.scheme})"
        return rows, f"{what}, held out by {args.cv}, on {source}"
    rows = cv_rows(
        list(args.model),
        models,
        X,
        y,
        groups,
        cv,
        param,
        channel_names=channels,
        per_channel=getattr(args, "per_channel", False),
    )
    return rows, f"held-out RMSE ({_UNITS}; {args.cv}) on {source}"


def _execution_rows(args, models, X, y, groups, cv, param) -> list[dict]:
    """``--score execution``: execute the skill at each held-out depth (InsertionScorer)."""
    if args.library is None or param != "depth":
        raise CLIError(
            "--score execution: needs a LIBRARY of hole depths recorded by the simulated "
            "teacher (e.g. the library.npz `asm demo` saves)"
        )
    return insertion_execution_rows(args, models, X, y, groups, cv, _load_library(args.library))


def _pushing_rows(args: argparse.Namespace) -> tuple[list[dict], str]:
    """``--task pushing``: leave one wrist angle out over taught pushes (offline or executed)."""
    from sklearn.model_selection import LeaveOneGroupOut

    from sim.pushing.model_selection import (
        SELECTION_WRISTS,
        selection_scorer,
    )

    if args.library is not None:
        raise CLIError("--task pushing: teaches its own pushes; give no LIBRARY")
    if args.cv == "paper":
        raise CLIError("--cv paper: splits hole depths; --task pushing holds out wrist angles")
    wrists = args.wrists or SELECTION_WRISTS[args.env]
    if len(set(wrists)) < 3:
        raise CLIError(f"--wrists: leave-one-out needs >= 3 distinct angles, got {wrists}")
    models = [_push_model(n, args.set) for n in args.model]
    check_settings(models, args.set)
    robot = None
    if args.env == "mujoco":
        from sim.cli.robot_options import resolve_robots

        if args.robot in ("lwr4", "ur5"):
            raise CLIError("--env mujoco: give --robot PATH.xml and --tool, the arm of your own")
        robot = resolve_robots([args.robot], args)[0]
    scorer, X, y, g = selection_scorer(
        args.env, wrists, seed=args.seed, n_demos=args.demos, robot=robot
    )
    where = (
        f"{args.env} pushes taught at wrist angles {list(wrists)} rad ({args.demos} "
        f"demonstrations each), seed {args.seed}"
    )
    if args.score == "offline":
        rows = cv_rows(
            list(args.model),
            models,
            X,
            y,
            g,
            LeaveOneGroupOut(),
            "wrist",
            channel_names=_pushing_channels(scorer, y),
            per_channel=getattr(args, "per_channel", False),
        )
        return rows, f"held-out RMSE ({_UNITS}; leave one wrist angle out) on {where}"
    rows = pushing_execution_rows(args, models, scorer, X, y, g)
    out = [
        {
            "model": r["model"],
            "held_out_wrist": r["held_out_wrist"],
            "rmse_N": r.get("closed_force_rmse_N"),
            "offline_rmse_N": r["rmse_N"],
            "final_pos_error_cm": r.get("final_pos_error_cm"),
            "final_yaw_error_deg": r.get("final_yaw_error_deg"),
            "success": r.get("success"),
            "slipped": r.get("slipped"),
            "stopped": r.get("stopped"),
            "error": r["error"],
        }
        for r in rows
    ]
    what = (
        f"closed-loop push, box misplaced 5 cm, K1 = {scorer.K1:.3g}: force RMSE (N, F_des "
        "against the measured wrench), offline RMSE (N, Fx and Fy), final box error"
    )
    return out, f"{what}; leave one wrist angle out on {where}"


def _pushing_channels(scorer: Any, y: np.ndarray) -> Any:
    """Channel names of the taught pushes (their recordings'), None when unknown."""
    try:
        skills = scorer.skills()
        names = next(iter(skills.values())).demos[0].channel_names
    except (AttributeError, IndexError, StopIteration, TypeError):
        return None
    return names if len(names) == np.shape(y)[1] else None


def _angles(text: str) -> list[float]:
    """Parse comma-separated wrist angles (rad)."""
    bad = argparse.ArgumentTypeError(f"expected comma-separated angles (rad), got {text!r}")
    try:
        vals = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise bad from None
    if not vals or not all(np.isfinite(vals)):
        raise bad
    return vals


def _positive_int(text: str) -> int:
    """Parse a positive integer."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return n


def _push_model(name: str, settings: list[str]) -> Any:
    """Build the comparison's model (:func:`selection_model`) with its ``--set`` values."""
    from sim.pushing.model_selection import selection_model

    keys = {item.partition("=")[0] for item in settings}
    given = make_model(name, settings).get_params(deep=False)
    return selection_model(name).set_params(**{k: v for k, v in given.items() if k in keys})


def add_cv(sub: Any, common: Any, func: Any) -> None:
    """Add the ``cv`` sub-command to the sub-parsers ``sub``.

    Parameters
    ----------
    sub : argparse sub-parsers action
        What ``ArgumentParser.add_subparsers`` returned.
    common : callable
        Adds the shared options (``--seed``, ``--jobs``, ``--quiet``, ``--json``) to a parser.
    func : callable
        The command, ``func(args) -> int``.
    """
    cv = sub.add_parser(
        "cv",
        help="cross-validate sensory models over held-out task conditions of a library",
        description="Held-out RMSE per condition: forces (rmse_N, N) and torques "
        "(rmse_torque_Nm, N·m) separately, all channels together as rmse_mixed_units, and "
        "each channel with --per-channel. LIBRARY is "
        "a saved DemonstrationLibrary (.npz) or a folder of CSV recordings; without it a "
        "synthetic insertion-like library with a known wrench model is used. A model that "
        "fails on a condition reports the reason in its rows; the others still run.",
    )
    cv.add_argument("library", nargs="?", default=None, help="library .npz file or CSV folder")
    cv.add_argument(
        "--model",
        action="append",
        type=model_list,
        help="model(s) to score, asm.registry names (repeatable or comma-separated, e.g. "
        "--model lwr,interp-gmr; default: lwr and nearest)",
    )
    cv.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="hyper-parameter for the models that have it, e.g. bandwidth=0.03 (m) or n_states=8",
    )
    cv.add_argument("--cv", choices=["logo", "paper"], default="logo", help=CV_HELP)
    cv.add_argument(
        "--per-channel",
        action="store_true",
        help="also report each channel's offline RMSE (rmse_Fx_N, ..., rmse_Mz_Nm)",
    )
    cv.add_argument(
        "--noise", type=noise, default=0.2, help="noise std of the synthetic library (N, N·m)"
    )
    cv.add_argument(
        "--score",
        choices=["offline", "execution"],
        default="offline",
        help="'offline' (default): RMSE of the predicted wrench against the held-out "
        "recordings; 'execution': fit on the training conditions, then execute the skill in "
        "simulation at each held-out depth and report its force-tracking RMSE, duration "
        "relative to ideal, peak force and success (needs a simulated-teacher LIBRARY; with "
        "--task pushing: per held-out wrist angle)",
    )
    _add_execution_options(cv)
    cv.add_argument(
        "--task",
        choices=["insertion", "pushing"],
        default="insertion",
        help="'insertion' (default): a LIBRARY of hole depths; 'pushing': teach the box push "
        "(Girgin and Ugur) at several final wrist angles and leave one angle out; with "
        "--score execution the push at the held-out angle runs with the model's F_des, the box "
        "misplaced by 5 cm",
    )
    cv.add_argument(
        "--env",
        choices=["planar", "baxter", "mujoco"],
        default="planar",
        help="with --task pushing: the planar arm, Baxter, or 'mujoco' with --robot PATH.xml "
        "--tool NAME (an arm of your own)",
    )
    cv.add_argument(
        "--wrists",
        type=_angles,
        default=None,
        help="final wrist angles (rad) of the taught pushes, comma-separated, with --task "
        "pushing (default planar 0.7,0.825,0.95,1.075,1.2; baxter 0.2,0.45,0.7)",
    )
    cv.add_argument(
        "--demos",
        type=_positive_int,
        default=3,
        help="demonstrations per wrist angle with --task pushing (default 3, as Girgin and Ugur)",
    )
    common(cv)
    cv.set_defaults(func=func)


def _add_execution_options(cv: argparse.ArgumentParser) -> None:
    """Add the options of ``--score execution``: robot, peg, physics, scheme."""
    cv.add_argument(
        "--robot",
        type=_one_robot,
        default="lwr4",
        help="with --score execution: lwr4, ur5 or an MJCF file ending in .xml with --tool "
        "(default: lwr4)",
    )
    add_robot_file_options(cv)
    cv.add_argument(
        "--peg", choices=["round", "square"], default="round", help="with --score execution"
    )
    cv.add_argument(
        "--physics",
        choices=["bore", "lab", "lab_aluminium"],
        default="bore",
        help="with --score execution: the physics the held-out demonstrations and the "
        "executions run on, the one LIBRARY was recorded on ('bore', the default: the plain "
        "bore of asm demo's library; 'lab': asm insertion's stacked plates; "
        "sim/insertion/plates.py)",
    )
    cv.add_argument(
        "--scheme",
        choices=["cartesian_admittance", "joint_coupling"],
        default="cartesian_admittance",
        help="execution scheme with --score execution",
    )


def _one_robot(text: str) -> str:
    """Option type of ``asm cv --robot``: one shipped name or one ``.xml`` path."""
    names = robot_list(text)
    if len(names) != 1:
        raise argparse.ArgumentTypeError(f"expected one robot, got {text!r}")
    return names[0]
