"""The sub-command parsers of the ``asm`` command line (:mod:`sim.cli`): options, units, help.

Each ``add_*`` function adds one sub-command to the sub-parsers of :func:`sim.cli.build_parser`
and binds it to the function that runs it; :func:`common` adds the shared options.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

from asm.registry import model_names
from sim.cli.options import (
    choice_list,
    count,
    distance,
    float_list,
    gain,
    gain_list,
    model_name,
    non_negative_int,
    positive_int,
    scheme_list,
)
from sim.cli.robot_options import add_robot_file_options, robot_list

__all__ = [
    "MODELS",
    "RECORDING_CHOICES",
    "add_demo",
    "add_dmp_demo",
    "add_insertion",
    "add_pushing",
    "add_recording",
    "common",
    "recording_mode",
]

#: values of ``--recording``: ``paper`` (the paper's per robot), or one of
#: :data:`sim.insertion.replay.RECORDINGS` for every robot (written out: the parser does not
#: import the simulation; tests/test_teacher_landing.py checks they agree)
RECORDING_CHOICES = ("paper", "replayed", "replayed_wrist", "guided")


def add_recording(parser: argparse.ArgumentParser) -> None:
    """Add ``--recording {paper,replayed,replayed_wrist,guided}`` (default paper)."""
    parser.add_argument(
        "--recording",
        choices=list(RECORDING_CHOICES),
        default="paper",
        help="how the demonstrations' wrench is recorded: 'paper' (default; Kramberger et al. "
        "2016, §III-A: the LWR-4 replays the guided motion and estimates the wrench from its "
        "joint torques, the UR5 reads its wrist F/T sensor during the guiding), 'replayed', "
        "'replayed_wrist' (the replay read by the wrist sensor) or 'guided' for every robot "
        "(sim/insertion/replay.py)",
    )


def recording_mode(value: str) -> str | None:
    """Return the ``recording`` argument of the experiments for a ``--recording`` value."""
    return None if value == "paper" else value


#: Sensory models selectable by ``--model``: the canonical names of :mod:`asm.registry`
#: (its aliases, e.g. ``gmr`` for ``interp-gmr``, are accepted too).
MODELS: tuple[str, ...] = tuple(model_names())


def common(
    p: argparse.ArgumentParser, *, out: bool = True, jobs: bool = True, seed: bool = True
) -> None:
    """Add the options every command shares: --out, --seed, --jobs, --quiet, --json."""
    if out:
        p.add_argument(
            "--out",
            default="asm_output",
            help="output folder for tables, figures and manifest.json (created; if it already "
            "holds another run's manifest.json, this run writes into a new subfolder "
            "OUT/run-YYYYmmdd-HHMMSS and nothing is overwritten)",
        )
    if seed:
        p.add_argument(
            "--seed", type=non_negative_int, default=0, help="random seed (non-negative integer)"
        )
    if jobs:
        p.add_argument(
            "--jobs",
            type=positive_int,
            default=1,
            help="independent executions run in parallel with joblib (-1: all cores)",
        )
        p.add_argument(
            "--dask-scheduler",
            default=None,
            metavar="ADDRESS",
            help="run the parallel executions on an existing Dask cluster, e.g. "
            "tcp://scheduler:8786 (needs the 'cluster' extra; default: local processes)",
        )
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.add_argument(
        "--json",
        action="store_true",
        help="print one JSON document on stdout and nothing else (numbers as numbers; the "
        "schema is sim.cli.json_schema.SCHEMAS)",
    )


def add_demo(sub: Any, func: Callable) -> None:
    """Add the ``demo`` sub-command (runs ``func(args)``)."""
    demo = sub.add_parser(
        "demo",
        help="the whole pipeline on built-in defaults (about 20 s on free cores)",
        description="Record a peg-in-hole library in simulation (KUKA LWR-4, round peg), fit the "
        "sensory models, cross-validate them over held-out depths, execute the generalized skill "
        "at a new depth with adaptation, print a results table and write figures.",
    )
    demo.add_argument(
        "--video",
        action="store_true",
        help="also write demo_execution.mp4 (needs the 'video' extra; offscreen OpenGL, EGL or "
        "OSMesa, chosen by itself)",
    )
    demo.add_argument(
        "--quick",
        action="store_true",
        help="small configuration (library 16/12/8 cm, 4 HMM states; for smoke tests; its "
        "library.npz lacks the depths --cv paper needs)",
    )
    common(demo)
    demo.set_defaults(func=func)


def add_dmp_demo(sub: Any, func: Callable) -> None:
    """Add the ``dmp-demo`` sub-command (runs ``func(args)``)."""
    p = sub.add_parser(
        "dmp-demo",
        help="the movement primitives on their own (a few seconds; needs the 'lasa' extra)",
        description="Fit a DMP to a LASA handwriting shape and a Cartesian DMP to an insertion "
        "motion; reproduce them, run them to a new goal and with phase stopping; write "
        "dmp_demo.png and print the errors.",
    )
    common(p, jobs=False, seed=False)  # deterministic: nothing to seed
    p.set_defaults(func=func)


def add_insertion(sub: Any, func: Callable) -> None:
    """Add the ``insertion`` sub-command (runs ``func(args)``)."""
    ins = sub.add_parser(
        "insertion",
        help="the peg-in-hole experiment of Kramberger et al. 2016 (§IV)",
        description="Library at --library-depths, executions at --eval-depths; methods: "
        "'lwr' (generalized trajectory and forces) and 'nearest' (generalized trajectory, "
        "nearest demonstration's forces).",
    )
    ins.add_argument(
        "--robot",
        action="append",
        type=robot_list,
        help="robot(s), comma-separated or repeated: shipped names or MJCF files, e.g. "
        "lwr4,ur5 or lwr4,my_arm.xml (a file needs --tool; default: lwr4 with round and "
        "square pegs, ur5 with the round wooden peg; a file's arm: the round peg)",
    )
    add_robot_file_options(ins)
    ins.add_argument(
        "--peg",
        action="append",
        type=choice_list(("round", "square")),
        help="peg shape(s) for --robot: one for all, or one per robot (e.g. round,square; "
        "default: the paper's pegs of each robot)",
    )
    ins.add_argument(
        "--library-depths",
        type=float_list,
        default=None,
        help="hole depths of the library in metres, comma-separated (default 0.16,0.14,...,0.04)",
    )
    ins.add_argument(
        "--eval-depths",
        type=float_list,
        default=None,
        help="held-out hole depths in metres, comma-separated (default 0.15,0.13,...,0.05)",
    )
    ins.add_argument(
        "--methods",
        default="lwr,nearest",
        help="comma-separated reference force models, asm.registry names (default "
        "lwr,nearest): lwr, nearest (the nearest demonstration; halfway between two, the first "
        "in the library's order), nearest_lower / nearest_upper (halfway: the shallower / "
        "deeper one), interp-gmr (one HMM-GMR per library depth, interpolated), stored",
    )
    ins.add_argument(
        "--scheme",
        type=scheme_list,
        default=["cartesian_admittance"],
        help="execution scheme(s), comma-separated: cartesian_admittance (the admittance and "
        "phase stopping of Kramberger et al. 2016, §III-C), joint_coupling (the coupling term "
        "of Girgin and Ugur, eq. 5); several are run on the same library and compared side by "
        "side in the tables",
    )
    ins.add_argument(
        "--model",
        type=model_name,
        default="lwr",
        help=f"sensory model for the 'lwr' method: {', '.join(MODELS)} (default lwr)",
    )
    ins.add_argument(
        "--ilc-repetitions",
        type=non_negative_int,
        default=4,
        help="executions with the learned feed-forward term at the 13 cm query (default 4)",
    )
    ins.add_argument("--quick", action="store_true", help="short configuration (for smoke tests)")
    ins.add_argument(
        "--physics",
        choices=["lab", "lab_aluminium", "bore"],
        default="lab",
        help="'lab' (default): a hole of stacked 2 cm plates (ISO 2768-m / ISO 286 tolerances, "
        "chamfer) of the paper's materials (ABS for the LWR-4, wood for the UR5) and a teacher "
        "that slows where the force rises (sim/insertion/plates.py, teacher.py); "
        "'lab_aluminium': the same with aluminium plates (before 2026-12-25); 'bore': the plain "
        "bore and the scripted teacher, for comparison",
    )
    add_recording(ins)
    ins.add_argument(
        "--grow",
        action="store_true",
        help="also measure the learning curve of a library that grows from its own successful "
        "executions (LWR-4 round peg; sim/insertion/growth.py; written to OUT/growth)",
    )
    ins.add_argument(
        "--video",
        action="store_true",
        help="also write insertion_ROBOT_PEG_13cm.mp4 per condition: the generalized skill at "
        "13 cm (needs the 'video' extra; offscreen OpenGL, EGL or OSMesa, chosen by itself)",
    )
    common(ins)
    ins.set_defaults(func=func)


def add_pushing(sub: Any, func: Callable) -> None:
    """Add the ``pushing`` sub-command (runs ``func(args)``)."""
    push = sub.add_parser(
        "pushing",
        help="the pushing experiment of Girgin and Ugur (Table I, Figs. 3-6)",
        description="Four conditions (default/misplaced box x without/with force coupling), the "
        "wrist-angle generalization A/B -> C, and an optional sweep over the gain K1.",
    )
    push.add_argument(
        "--env",
        choices=["planar", "baxter", "mujoco"],
        default="planar",
        help="pymunk, MuJoCo Baxter, or MuJoCo with an arm of your own (--robot PATH.xml)",
    )
    push.add_argument(
        "--robot",
        action="append",
        type=robot_list,
        metavar="PATH.xml",
        help="with --env mujoco: the MJCF file of a 6- or 7-joint arm (with --tool; asm "
        "attaches a closed-gripper block there instead of the peg and puts the table below "
        "its home pose; default: none, needed with --env mujoco)",
    )
    push.add_argument("--runs", type=count, default=3, help="executions per condition")
    push.add_argument(
        "--K1",
        type=gain,
        default=None,
        help="joint-space gain, K1 = value·I (rad per N·m of J^T F); default: calibrated so that "
        "a missing expected push force moves the gripper 5 cm (the paper used 10)",
    )
    push.add_argument(
        "--mapping",
        choices=["transpose", "damped_pinv"],
        default="transpose",
        help="J^T as in Girgin and Ugur, eq. 5, or the damped pseudo-inverse (a documented "
        "departure)",
    )
    push.add_argument(
        "--K2",
        type=gain_list,
        default=[1.0],
        help="wrench gain (dimensionless; paper: 1): one value, K2 = value·I, or one per kept "
        "channel Fx,Fy,Mz, e.g. 1,0,0 to couple on Fx alone",
    )
    push.add_argument(
        "--model",
        type=model_name,
        default="hmm-gmr",
        help=f"sensory model for F_des: {', '.join(MODELS)} (default hmm-gmr)",
    )
    push.add_argument(
        "--sweep-K1",
        type=gain_list,
        default=None,
        help="comma-separated K1 values: also plot final error against gain (default: no sweep)",
    )
    push.add_argument(
        "--gain-offset",
        type=distance,
        default=None,
        help="without --K1: the gripper displacement (m) the calibrated K1 gives for a missing "
        "expected push force (default 0.05)",
    )
    push.add_argument(
        "--no-generalization",
        action="store_true",
        help="skip the wrist-angle generalization A/B -> C",
    )
    push.add_argument(
        "--wrench-source",
        choices=["joint_torque", "wrist_sensor"],
        default=None,
        help="--env baxter or mujoco: F from the joint torques (default) or a wrist F/T sensor",
    )
    push.add_argument("--quick", action="store_true", help="short configuration (for smoke tests)")
    push.add_argument(
        "--physics",
        choices=["default", "as_built"],
        default="default",
        help="'default' (default): the stiff default arm and box; with --env baxter, "
        "'as_built' gives series-elastic joints, the closed gripper pushing with its side and "
        "a battery box (sim/pushing/series_elastic.py, box.py)",
    )
    push.add_argument(
        "--video",
        action="store_true",
        help="also write pushing_misplaced.mp4 and pushing_default.mp4: without and with "
        "force coupling side by side, seen from above (needs the 'video' extra)",
    )
    add_robot_file_options(push)
    common(push)
    push.set_defaults(func=func)
