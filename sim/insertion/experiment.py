"""The peg-in-hole experiment of Kramberger et al. 2016, §IV, in simulation.

For each robot and peg (LWR-4 round and square plastic pegs with 0.3 mm clearance, UR5 round
wooden peg with 1.2 mm clearance) a library of demonstrations is recorded at the depths
``16 + [0, -2, ..., -12]`` cm. At each held-out depth ``16 + [-1, -3, ..., -11]`` cm the
generalized trajectory (LWR over the library's DMP parameters, Kramberger et al. 2016, eq. 6)
is executed
with the on-line adaptation of §III-C, once with

(a) ``"lwr"``: the LWR-generalized force/torque profile (eqs. 4-13) as the reference, and
(b) ``"nearest"``: the nearest demonstration's force/torque profile (the paper's baseline),

and optionally with any other sensory model (``"gmr"``: one HMM-GMR per library depth,
interpolated, Girgin and Ugur). Reported per depth and method: force-tracking RMSE (reference vs
measured, and LWR-generalized vs measured), peak force, execution time relative to the ideal
duration without phase stopping, depth reached, success and protective stops. The learned
feed-forward term (iterative learning) is shown over repeated executions at a held-out depth.
Figures in the style of Kramberger et al. 2016, Figs. 3-10 are written for the 13 cm query
(:mod:`sim.insertion.figures`); the tables are made by :mod:`sim.insertion.summary`.

Run ``asm insertion --out DIR`` (``--quick`` for a small smoke run; :mod:`sim.cli`).

``physics=`` (default ``"lab"``, :data:`sim.insertion.plates.LAB`: the stacked-plate hole and
the reactive teacher, :mod:`sim.insertion.plates`, :mod:`sim.insertion.teacher`; ``"bore"``:
the plain bore with the scripted teacher; or any :class:`sim.insertion.plates.PhysicsOptions`)
is the physics of the library, the executions and the held-out demonstrations;
:mod:`sim.insertion.sensitivity` sweeps its parameters.

(The figures below were measured with the guided recording -- the wrist sensor during the
guiding, the only recording before 2026-12-25; the default is now the paper's per robot,
:mod:`sim.insertion.replay`.)
Results on the lab physics (full protocol, seed 0, ``asm insertion --jobs 2``, 100 s on 2
shared cores), LWR / nearest: force-tracking RMSE 2.02 / 1.55 N (LWR-4 round), 2.00 / 1.78
(square), 3.74 / 3.44 (UR5); durations 1.043 / 1.018, 1.045 / 1.026, 1.122 / 1.096; the
references 3.2-5.0 N RMS apart; all executions succeed, none stops. The nearest forces are
tracked better and slow the movement less, unlike the paper; offline the generalized profile
predicts a held-out demonstration better (ratio 0.84-0.88). The plain bore's results follow.

Results on the plain bore (``physics="bore"``, full protocol, seed 0, 2 cores, ~21 s with
numba): force-tracking RMSE, each method against its own reference, averaged over the 6
held-out depths, LWR / nearest:

============  =============  =====  ====================  ======================
condition     RMSE (N)       ratio  duration / ideal      ILC RMSE, 4 runs (N)
============  =============  =====  ====================  ======================
LWR-4 round   0.56 / 0.65    0.87   1.010 / 1.013         0.47 -> 0.40
LWR-4 square  0.55 / 0.65    0.84   1.012 / 1.019         0.48 -> 0.40
UR5 round     0.96 / 1.11    0.87   1.040 / 1.050         0.95 -> 0.73
============  =============  =====  ====================  ======================

Every held-out depth lies halfway between two library depths, so "the nearest
demonstration" is a tie at each of them. ``"nearest"`` takes the first recording in the
library's order (16 -> 4 cm: the deeper one, :data:`NEAREST_TIES`); ``"nearest_lower"``
takes the shallower one: ``asm insertion --methods lwr,nearest,nearest_lower`` gives
0.77 / 0.76 / 1.31 N and ratios 0.73 / 0.72 / 0.73 for it (durations 1.016 / 1.018 /
1.047). (Until 2026-12-16 the tie was left to the rounding of the decimal depths, which
picked the shallower recording at 15 and 9 cm and the deeper one elsewhere; the ratios
then read 0.84 / 0.81 / 0.79.)
The generalized forces are tracked better at every one of the 18 (condition, depth) pairs
under either tie rule, and the generalized skill is never slower than the nearest one by
more than 0.1 %; offline, the LWR profile predicts a held-out demonstration better too
(``prediction_ratio`` 0.82-0.86 against the deeper, 0.69-0.74 against the shallower
neighbour). The UR5's peak force stays at 15-17 N under either rule (protective stop at 150
N): the paper's stop with nearest-neighbour forces is not reproduced. Tried for it and not
kept: a latency of 1-3 control periods (20-60 ms, the ROS driver's) on the wrench the UR5's
controller sees degrades the admittance loop for every reference alike (40 ms: tracking RMSE
3-5 N for LWR and the deeper neighbour, 7-8 N for the shallower one, no stop; 60 ms: 45-72 N
peaks for all three, a torque stop for the nearest forces at 13 cm while the LWR execution
there peaked at 61 N). The goal ratio <= 0.5 is *not* reached. What limits it: the nearest
demonstration, 1 cm off the query, differs from the generalized profile by about 1 N RMS
(``reference_gap_nearest_N`` 0.92-0.96, 0.97-1.03 for the shallower neighbour), mostly in
the amplitude of the lateral force against the wall and of the friction it causes (both grow
with the engaged length ``z(s) = depth m(s)``, so 1 cm changes them by ``1 cm / depth``,
7-20 %). Across the bore the admittance law sets the contact force: it tracks the nearest
demonstration's lateral force as well as the generalized one (what remains of the gap in the
nearest method's tracking error is ~0.4 N), so only the features an offset cannot enforce
separate the two -- the friction along the bore and the moment the peg lands on the bottom.
The landing is also the generalized profile's weak spot: LWR interpolates at fixed ``s``,
and the step of ``Fz`` sits at ``s = 1 - (press time) / T``, which moves by 0.02-0.05
between neighbouring shallow depths, so at 5 cm the generalized profile has two half steps
and most of its error is in the last 15 % of the movement.

What changed the numbers (each measured on this experiment, each a physical choice
documented where it is made): the teacher's recordings start where the peg engages the bore
rather than where its rounded nose grazes the chamfer, and its timing (slow-down zone, a
short seating press) is a session habit (:mod:`sim.insertion.demonstrator`); the hole
fixture sits on a lateral spring (:class:`sim.insertion.env.InsertionEnv`,
``fixture_stiffness``), which removed a ~12 Hz oscillation of the stiff arm against a rigid
wall under force feedback; and the admittance law integrates the lateral force error
(:func:`default_adapter`). Together they lowered the tracking RMSE from 1.37/1.60/1.43 N to
0.56/0.55/0.96 N and the ratio from 0.92/0.84/0.86 to 0.84/0.81/0.79 (with the tie rule
of that time). Tried and not kept: a
stronger, more consistent sideways drift of the teacher (a larger gap, but the chatter grew
with the force: ratio 0.82 instead of 0.83 at a higher floor), a 2nd-order Butterworth
sensor filter (tried with the rigid fixture only: the rotational admittance limit-cycled on
the bottom even with 2-3x its damping), a virtual mass in the admittance (oscillates against
the wall), an integral term along the bore (it winds up while the axial force is friction;
it did widen the ratio to 0.76 only by making the nearest method overshoot on the bottom),
and a weaker lateral admittance (ratio 0.77-0.80 with a rising LWR error).

Examples
--------
>>> import tempfile
>>> from sim.insertion.experiment import run_insertion_experiment
>>> rows = run_insertion_experiment(robots_pegs=[("lwr4", "round")], quick=True,
...                                 out=tempfile.mkdtemp(), quiet=True)  # doctest: +SKIP
>>> len(rows), "force_rmse_N" in rows[0]  # doctest: +SKIP
(2, True)
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from asm.phase import ALPHA_S_DEFAULT
from sim.insertion.config import (
    EVAL_DEPTHS,
    FIG_DEPTH,
    LIBRARY_DEPTHS,
    ROBOTS_PEGS,
    ExperimentConfig,
)
from sim.insertion.methods import METHODS, NEAREST_TIES, make_method_model
from sim.insertion.runs import (
    LATERAL_INTEGRAL_GAIN,
    default_adapter,
    dispatch,
    run_parallel,
    video_run,
)
from sim.insertion.schemes import SCHEMES
from sim.insertion.summary import (
    markdown_table,
    prediction_rmse,
    result_row,
    summarize,
    write_table,
)
from sim.robots.arms import robot_name

__all__ = [
    "EVAL_DEPTHS",
    "LATERAL_INTEGRAL_GAIN",
    "LIBRARY_DEPTHS",
    "METHODS",
    "NEAREST_TIES",
    "ExperimentConfig",
    "default_adapter",
    "prediction_rmse",
    "run_insertion_experiment",
    "summarize",
]

CHANNELS = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")


# --------------------------------------------------------------------------------------------
# one robot/peg condition
# --------------------------------------------------------------------------------------------
def _record_library(
    robot: str, peg: str, depths, seed: int, n_jobs: int, physics=None, recording=None
):
    from sim.insertion.demonstrator import record_library

    return record_library(
        robot,
        peg,
        list(depths),
        seed=seed,
        n_jobs=n_jobs,
        physics=physics,
        recording=recording,
    )


def _fit_models(library, methods, sensory_model, cfg: ExperimentConfig):
    """Movement generalization (Kramberger et al. 2016, eq. 6) and one model per method.

    The recordings start at the first contact, i.e. in motion, while a DMP starts at rest:
    the transformation system then lags the demonstration by roughly ``v0 tau / alpha_z``.
    With the default ``alpha_z = 25`` that lag reached 6 mm along the bore and 2 mm
    sideways (more than ten times the 0.15 mm radial clearance); ``alpha_z = 200``
    (``beta_z = alpha_z / 4``, critically damped) keeps it below 1 mm.
    """
    from asm.dmp import CartesianDMP
    from asm.generalization import MovementGeneralizer

    template = CartesianDMP(n_basis=cfg.dmp_n_basis, alpha_z=cfg.dmp_alpha_z)
    movement = MovementGeneralizer(out_of_range="nearest", dmp=template).fit(library)
    X, y, _ = library.to_table()
    models = {}
    for m in methods:
        models[m] = make_method_model(m, sensory_model).fit(X, y)
    return movement, models


# --------------------------------------------------------------------------------------------
# the experiment
# --------------------------------------------------------------------------------------------
def run_insertion_experiment(
    robots_pegs: Sequence[tuple[str, str]] = ROBOTS_PEGS,
    library_depths: Sequence[float] = LIBRARY_DEPTHS,
    eval_depths: Sequence[float] = EVAL_DEPTHS,
    methods: Sequence[str] = ("lwr", "nearest"),
    scheme: str | Sequence[str] = "cartesian_admittance",
    sensory_model: Any = None,
    n_jobs: int = 1,
    out: str | Path | None = None,
    quick: bool = False,
    quiet: bool = False,
    alpha_s: float = ALPHA_S_DEFAULT,
    ilc_repetitions: int = 4,
    ilc_depth: float = FIG_DEPTH,
    figures: bool = True,
    fig_depth: float = FIG_DEPTH,
    heldout: bool = True,
    seed: int = 0,
    video: bool = False,
    physics: Any = "lab",
    recording: str | None = None,
) -> list[dict]:
    """Run the experiment and write the tables and figures.

    Parameters
    ----------
    robots_pegs : sequence of (robot, peg)
        Conditions, e.g. ``(("lwr4", "round"), ("ur5", "round"))``.
    library_depths, eval_depths : sequence of float
        Hole depths of the library and of the evaluation (m).
    methods : sequence of str
        Reference force models (:data:`METHODS`, :mod:`sim.insertion.methods`); ``"lwr"``
        (the generalized forces, or ``sensory_model``) is required.
    scheme : str or sequence of str
        Execution scheme(s): ``"cartesian_admittance"`` and/or ``"joint_coupling"``; several
        give side-by-side rows.
    sensory_model : estimator, optional
        Replaces the ``"lwr"`` method's estimator (any sensory model with ``fit``, ``profile``).
    n_jobs : int, default=1
        joblib workers.
    out : path, optional
        Output folder: ``insertion_{results,summary,ilc}.csv/.md`` and the figures.
    quick : bool, default=False
        A small configuration: the first condition only, library 16/12/8 cm, evaluation at
        13 cm, 2 iterative-learning repetitions.
    quiet : bool, default=False
        No progress bars or printed summary.
    alpha_s : float, default=0.03
        Phase-stopping gain (1/N²): a force error of 5.8 N halves the speed.
    ilc_repetitions, ilc_depth : int, float, default=4, 0.13
        Repetitions (0: none) and held-out depth (m) of the iterative-learning run.
    figures, fig_depth : bool, float, default=True, 0.13
        Write the figures; their query depth (m), one of ``eval_depths`` for Figs. 7-8.
    heldout : bool, default=True
        Also record one demonstration per evaluation depth (same teacher session, new
        variability) and report how well each method's reference itself predicts its forces
        (``prediction_rmse_N``, offline), apart from how well the execution tracks it.
    seed : int, default=0
        Seed of the demonstrator's variability.
    video : bool, default=False
        Also write ``insertion_{robot}_{peg}_{depth}cm.mp4`` to ``out`` per condition: one
        more execution of the generalized skill at ``fig_depth``, rendered offscreen
        (:func:`sim.video.insertion_video`; needs the ``video`` extra and an OpenGL context,
        e.g. ``MUJOCO_GL=egl``).
    physics : {"lab", "bore"}, PhysicsOptions or dict, default="lab"
        Physics of every demonstration and execution (:data:`sim.insertion.plates.PRESETS`):
        ``"lab"`` (:data:`sim.insertion.plates.LAB`) the hole of stacked 2 cm plates with
        their tolerances, chamfer and friction pair, and the reactive teacher; ``"bore"`` the
        plain bore with the scripted teacher (this module's second table); or any
        :class:`sim.insertion.plates.PhysicsOptions` (a compliant grip, other tolerances).
    recording : {"replayed", "guided"} or None, default=None
        How the library's and held-out demonstrations' wrench is recorded
        (:func:`sim.insertion.demonstrator.demonstrate`); ``None``: the paper's per robot
        (§III-A: the LWR-4 replays the motion and estimates it from its joint torques, the
        UR5 reads its wrist sensor). Each row's ``recording`` names its library's mode.

    Returns
    -------
    list of dict
        One row per (condition, scheme, method, depth).
    """
    cfg = ExperimentConfig(
        robots_pegs=tuple(tuple(rp) for rp in robots_pegs),
        library_depths=tuple(library_depths),
        eval_depths=tuple(eval_depths),
        methods=tuple(methods),
        schemes=(scheme,) if isinstance(scheme, str) else tuple(scheme),
        alpha_s=float(alpha_s),
        ilc_depth=float(ilc_depth),
        ilc_repetitions=int(ilc_repetitions),
        fig_depth=float(fig_depth),
        seed=int(seed),
        physics=_physics(physics),
        recording=recording,
    )
    cfg = _checked(cfg, sensory_model, quick)
    out_dir = _output_dir(out, video)
    return _run(cfg, sensory_model, n_jobs, out_dir, quiet, figures, heldout, video)


def _output_dir(out: str | Path | None, video: bool) -> Path | None:
    """Return the output folder (created) or None; a video needs one (``ValueError``)."""
    if video and out is None:
        raise ValueError("video: needs an output folder (out)")
    out_dir = Path(out) if out is not None else None
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
    return out_dir


def _run(cfg: ExperimentConfig, sensory_model, n_jobs, out_dir, quiet, figures, heldout, video):
    """Record, fit, execute and tabulate (the body of :func:`run_insertion_experiment`)."""
    t_start = time.perf_counter()
    # 1. libraries (demonstrations) per condition, 2. models, 3. executions
    libraries = {}
    robots = robots_by_name(cfg.robots_pegs)
    for robot, peg in cfg.robots_pegs:
        libraries[(robot_name(robot), peg)] = _record_library(
            robot, peg, cfg.library_depths, cfg.seed, n_jobs, cfg.physics, cfg.recording
        )
    fitted = {
        rp: _fit_models(lib, cfg.methods, sensory_model, cfg) for rp, lib in libraries.items()
    }
    all_tasks = _tasks(cfg, fitted, heldout, robots)
    results = run_parallel(dispatch, all_tasks, n_jobs, quiet, "insertions")
    exec_results, ilc_results, heldout_demos = _by_kind(all_tasks, results)
    rows, ilc_rows = _tables(fitted, exec_results, ilc_results, heldout_demos)
    for r in (*rows, *ilc_rows):
        r["recording"] = _recording_of(libraries[(r["robot"], r["peg"])])
    summary = summarize(rows, ilc_rows)
    for r in summary:
        r["recording"] = _recording_of(libraries[(r["robot"], r["peg"])])
    wall = time.perf_counter() - t_start
    if out_dir is not None:
        _write_outputs(out_dir, (rows, summary, ilc_rows), wall)
        if figures:
            from sim.insertion import figures as figs

            figs.write_all(out_dir, cfg, libraries, fitted, exec_results, ilc_results)
        if video:
            for (robot, peg), (movement, models) in fitted.items():
                path = video_run(robots[robot], peg, cfg, movement, models["lwr"], out_dir)
                if not quiet:
                    print(f"video: {path}")
    if not quiet:
        print(markdown_table(summary))
        print(f"wall time {wall:.1f} s")
    return rows


def _recording_of(library) -> str:
    """Return the recording mode of a library (``"replayed"``, ``"guided"``, or both)."""
    modes = {d.metadata.get("recording", "guided") for d in library}
    return "/".join(sorted(modes))


def _physics(physics: Any):
    """``None`` for the plain bore (its runs are those of the building blocks), else the options."""
    from sim.insertion.plates import PhysicsOptions

    opts = PhysicsOptions.coerce(physics)
    return None if opts == PhysicsOptions() else opts


def _checked(cfg: ExperimentConfig, sensory_model: Any, quick: bool) -> ExperimentConfig:
    """Check the schemes and methods of a configuration; the quick one if asked for."""
    from sim.insertion.replay import resolve_recording

    for robot, _peg in cfg.robots_pegs:
        resolve_recording(cfg.recording, robot)  # names ``recording`` if it is not a mode
    for sc in cfg.schemes:
        if sc not in SCHEMES:
            raise ValueError(f"scheme: expected values from {SCHEMES}, got {sc!r}")
    if not cfg.methods:
        raise ValueError("methods: expected at least one method")
    for m in cfg.methods:
        make_method_model(m, sensory_model)  # validates the name
    if quick:
        cfg = replace(
            cfg,
            robots_pegs=cfg.robots_pegs[:1],
            library_depths=(0.16, 0.12, 0.08),
            eval_depths=(FIG_DEPTH,),
            ilc_repetitions=min(cfg.ilc_repetitions, 2),
        )
    if "lwr" not in cfg.methods:
        raise ValueError("methods: 'lwr' (the generalized reference) is required")
    return cfg


def _tasks(
    cfg: ExperimentConfig, fitted: dict, heldout: bool, robots: dict
) -> list[tuple[str, tuple]]:
    """All runs of the experiment as ``(kind, arguments)``, in the order of the tables.

    ``"exec"``: one execution per condition, scheme, evaluation depth and method;
    ``"ilc"``: the iterative-learning repetitions (one task per condition);
    ``"heldout"``: a demonstration at each evaluation depth by the same teacher, the
    yardstick of the offline prediction error of each method's force profile.
    """
    tasks = []
    for (name, peg), (movement, models) in fitted.items():
        robot = robots[name]  # the description itself goes to the worker, never its name
        for sc in cfg.schemes:
            for h in cfg.eval_depths:
                for m in cfg.methods:
                    tasks.append(("exec", (robot, peg, h, m, sc, movement, models[m], cfg)))
    if cfg.ilc_repetitions > 0:
        for (name, peg), (movement, models) in fitted.items():
            args = (robots[name], peg, cfg.ilc_depth, movement, models["lwr"], cfg)
            tasks.append(("ilc", args))
    if heldout:
        for name, peg in fitted:
            for k, h in enumerate(cfg.eval_depths):
                args = (robots[name], peg, h, cfg.seed, k, cfg.physics, cfg.recording)
                tasks.append(("heldout", args))
    return tasks


def robots_by_name(robots_pegs) -> dict:
    """Map each robot's name to the robot (name or description) of a run's conditions.

    Raises
    ------
    ValueError
        If two different descriptions share a name (the tables key the rows by name).
    """
    out: dict = {}
    for robot, _peg in robots_pegs:
        name = robot_name(robot)
        if name in out and out[name] is not robot and not isinstance(robot, str):
            raise ValueError(
                f"robots_pegs: two different robots are named {name!r}; give one another name "
                "(RobotDescription.from_mjcf(..., name=...))"
            )
        out.setdefault(name, robot)
    return out


def _by_kind(tasks: list[tuple[str, tuple]], results: list) -> tuple[list, list, dict]:
    """Split the results of :func:`_tasks` into executions, ILC runs and held-out demos."""
    exec_results = [r for kind, r in zip(tasks, results, strict=True) if kind[0] == "exec"]
    ilc_results = [r for kind, r in zip(tasks, results, strict=True) if kind[0] == "ilc"]
    heldout_demos = {
        (robot_name(t[0]), t[1], t[2]): r
        for (kind, t), r in zip(tasks, results, strict=True)
        if kind == "heldout"
    }
    return exec_results, ilc_results, heldout_demos


def _write_outputs(out_dir: Path, tables: tuple[list, list, list], wall: float) -> None:
    """Write the results, summary and ILC tables (CSV + Markdown) and the wall time."""
    rows, summary, ilc_rows = tables
    write_table(rows, out_dir / "insertion_results")
    write_table(summary, out_dir / "insertion_summary")
    if ilc_rows:
        write_table(ilc_rows, out_dir / "insertion_ilc")
    from asm.atomic import write_text

    write_text(out_dir / "insertion_wall_time.txt", f"{wall:.1f} s\n")


def _tables(fitted, exec_results, ilc_results, heldout_demos) -> tuple[list[dict], list[dict]]:
    """Build the rows of the results table and of the iterative-learning table."""
    rows = []
    for res in exec_results:
        models = fitted[(res.info["robot"], res.info["peg"])][1]
        near = models["nearest"].profile([res.info["depth"]]) if "nearest" in models else None
        row = result_row(res, models["lwr"].profile([res.info["depth"]]), near)
        demo = heldout_demos.get((res.info["robot"], res.info["peg"], res.info["depth"]))
        if demo is not None:
            row["prediction_rmse_N"] = prediction_rmse(
                models[res.info["method"]].profile([res.info["depth"]]), demo
            )
        rows.append(row)
    ilc_rows = []
    for runs in ilc_results:
        for res in runs:
            models = fitted[(res.info["robot"], res.info["peg"])][1]
            r = result_row(res, models["lwr"].profile([res.info["depth"]]))
            r["repetition"] = res.info["repetition"]
            ilc_rows.append(r)
    return rows, ilc_rows
