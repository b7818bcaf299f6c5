"""Demonstrate peg-in-hole insertions and record them as Kramberger et al. 2016 did.

There is no kinesthetic teaching in simulation: a teacher plays the human of Kramberger
et al. 2016, §III-A, guiding the peg on top of the robot's stiff position control -- the
scripted one of :mod:`sim.insertion.scripted_teacher` (the plain bore's) or the reactive one
of :mod:`sim.insertion.teacher` (the lab's) -- and :func:`demonstrate` records one insertion,
:func:`record_library` a library over depths.

The recording starts when the peg engages the bore -- the first filtered contact force above
``contact_threshold`` (2 N), found by :func:`asm.preprocessing.contact_intervals` (the detector
that cuts trials out of logs) -- so the approach is segmented away, as in the paper. (The peg's
rounded nose grazes the chamfer first with a fraction of a newton, 5-10 mm and about 0.2 s
before the cylindrical part meets the bore's wall; segmenting at that graze put the wall
impact at a different progress in every demonstration, and the generalized profiles blurred
it. ``segment_at_first_contact=True`` restores it.) The recording holds the tool pose
(position + unit quaternion w, x, y, z), its velocity ``[v; omega]`` and acceleration, and
the filtered wrench in the tool frame (environment on peg, see :mod:`sim.insertion.env`).

Where the wrench comes from (``recording``, Kramberger et al. 2016, Fig. 2 and §III-A): the
LWR-4's is recorded by replay -- the scene is reset, the guided motion replayed on the
robot's position control, and the wrench the robot estimates from its joint torques is
recorded (:mod:`sim.insertion.replay`, :mod:`sim.insertion.joint_torque_wrench`); the
UR5's is read by its wrist force/torque sensor during the guiding (teach mode). Either
robot takes either mode. The replay's recording is segmented at the guided one's tick.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from asm.checks import check_scalar
from asm.preprocessing import contact_intervals
from sim.insertion.env import InsertionEnv
from sim.insertion.plates import PhysicsOptions, make_env
from sim.insertion.replay import WRENCH_SOURCES, replay, resolve_recording
from sim.insertion.scripted_teacher import CompliantHand, TeacherStyle, sample_style
from sim.insertion.teacher import ReactiveHand, sample_reactive_style

__all__ = ["TeacherStyle", "demonstrate", "record_library", "sample_style"]

LIBRARY_DEPTHS = (0.16, 0.14, 0.12, 0.10, 0.08, 0.06, 0.04)


def demonstrate(
    robot: str = "lwr4",
    peg: str = "round",
    depth: float = 0.13,
    seed: int = 0,
    *,
    style: TeacherStyle | None = None,
    habit_seed: int | None = None,
    env: InsertionEnv | None = None,
    contact_threshold: float = 2.0,
    segment_at_first_contact: bool | None = None,
    max_time: float = 15.0,
    return_env: bool = False,
    physics: PhysicsOptions | dict | None = None,
    recording: str | None = None,
    **env_kwargs,
):
    """Perform one compliant insertion and return its recording.

    The wrench is recorded as Kramberger et al. 2016 recorded it, see ``recording``.

    Parameters
    ----------
    robot : {"lwr4", "ur5"}
    peg : {"round", "square"}
    depth : float
        Hole depth (m).
    seed : int
        Seeds the teacher's variability (:func:`sample_style`).
    style : TeacherStyle, optional
        Use these parameters instead of sampling them.
    habit_seed : int, optional
        Seeds the teacher's session habits (:func:`sample_style`); default: ``seed``.
    env : InsertionEnv, optional
        Reuse an environment (its robot/peg/depth win over the arguments).
    contact_threshold : float, default=2.0
        The recording starts at the first filtered contact force above this magnitude (N):
        the peg engaging the bore.
    segment_at_first_contact : bool, optional
        Start instead at the first MuJoCo contact between peg and fixture (or the force
        threshold, whichever comes first): the nose grazing the chamfer. Default: False
        for the scripted teacher; for the reactive one the recording starts at the first
        contact or where the tip passes the entry plane, whichever comes first (it
        presses the peg against the wall with well under 2 N, and with the UR5's 1.2 mm
        clearance its peg may touch no wall before the bottom: the force threshold alone
        would start the recording on the bottom).
    max_time : float, default=15.0
        Give up after this long (s): raises ``RuntimeError``.
    return_env : bool, default=False
        Also return the environment (for inspection).
    physics : sim.insertion.plates.PhysicsOptions or dict, optional
        Optional physics (plate fixture, compliant grip) and the teacher
        (``teacher="reactive"``: :mod:`sim.insertion.teacher`, its spreads scaled by
        ``variability``); default: the plain bore, rigid grip and this module's teacher.
    recording : {"replayed", "replayed_wrist", "guided"} or None, default=None
        ``"replayed"``: after the guided demonstration the scene is reset and the recorded
        motion replayed on the robot's position control; the wrench is the one the robot
        estimates from its joint torques during the replay, segmented at the same tick
        (:func:`sim.insertion.replay.replay`). ``"replayed_wrist"``: the same replay, the
        wrist sensor's wrench during it (the wrench source apart from the replay).
        ``"guided"``: the wrist sensor's wrench
        during the guiding (teach mode). ``None``: the paper's per robot
        (:data:`sim.insertion.replay.PAPER_RECORDING`: replayed for the LWR-4, guided for
        the UR5). With ``return_env`` and ``"replayed"`` the environment holds the replay.
    **env_kwargs
        Passed to :class:`sim.insertion.env.InsertionEnv` (e.g. ``clearance``).

    Returns
    -------
    asm.data.Demonstration
        ``kind="cartesian"``, ``params={"depth": depth}``; metadata adds the teacher's style,
        ``"segmented_at"`` (s after reset where the recording starts), ``"recording"``
        (``"replayed"`` or ``"guided"``), ``"wrench_source"`` (``"joint_torques"`` or
        ``"wrist_sensor"``), ``"guided_peak_force_N"`` (the largest force magnitude the wrist
        sensor read during the guiding, after the segmentation) and, when replayed,
        ``"replay_max_error_m"`` / ``"replay_max_error_rad"`` (the replay's servo error).
    """
    opts = PhysicsOptions.coerce(physics)
    contact_threshold = check_scalar(contact_threshold, "contact_threshold", unit="N")
    env, mode = _env_and_mode(env, (robot, peg, depth, seed), opts, recording, env_kwargs)
    habit = None if habit_seed is None else np.random.default_rng(habit_seed)
    hand_cls, st = _teacher(opts, style, np.random.default_rng(seed), env.depth, habit)
    starts = _start_rule(segment_at_first_contact, hand_cls)
    start_tick = _guide(env, hand_cls, st, starts, contact_threshold, max_time)
    demo = env.recording(start=start_tick)
    t_start = float(env.observations[start_tick].t)
    wrench, meta = _recorded_wrench(env, mode, np.asarray(demo.wrench), start_tick)
    demo = _with_accelerations(demo, t_start, st, wrench, meta)
    return (demo, env) if return_env else demo


def _env_and_mode(
    env: InsertionEnv | None, task: tuple, opts: PhysicsOptions, recording, env_kwargs: dict
) -> tuple[InsertionEnv, str]:
    """Return the environment of a demonstration (``env`` or a new one) and its recording mode.

    ``task`` is ``(robot, peg, depth, seed)`` of :func:`demonstrate`, used for a new
    environment only; a bad ``recording`` is refused before any simulation.
    """
    if env is None:
        robot, peg, depth, seed = task
        resolve_recording(recording, robot)
        env = make_env(robot, peg, depth, seed, opts, **env_kwargs)
    return env, resolve_recording(recording, env.desc)


def _start_rule(segment_at_first_contact: bool | None, hand_cls: type) -> tuple[bool, bool]:
    """Return where the recording may start: ``(at_first_contact, at_entry_plane)``.

    Explained at ``segment_at_first_contact`` of :func:`demonstrate`: by default neither
    for the scripted teacher, both for the reactive one (the force threshold always counts).
    """
    if segment_at_first_contact is None:
        reactive = hand_cls is not CompliantHand
        return reactive, reactive
    return bool(segment_at_first_contact), False


def first_contact_tick(forces: np.ndarray, dt: float, threshold: float) -> int | None:
    """Return the first tick whose force magnitude exceeds ``threshold`` (N), or None.

    The recorder's segmentation "according to the contact between the peg and the base
    object" (Kramberger et al. 2016, §III-A) is the contact detector of
    :func:`asm.preprocessing.contact_intervals` -- the one ``Demonstration.split`` and
    ``DemonstrationLibrary.from_log`` cut trials with -- on the force the wrist sensor
    read at each tick, already low-passed by the sensor's filter: so without a second
    filter, and with no minimum duration (the first tick above the threshold starts the
    recording).

    Parameters
    ----------
    forces : ndarray of shape (n_ticks, 3)
        The filtered force at each control tick (N).
    dt : float
        The control period (s).
    threshold : float
        The onset threshold (N, positive).
    """
    if forces.shape[0] < 2:
        return None
    t = dt * np.arange(forces.shape[0])
    found = contact_intervals(
        t, forces, on=threshold, off=threshold, cutoff_hz=None, min_contact_s=0.0, min_gap_s=0.0
    )
    return int(found[0, 0]) if found.shape[0] else None


def _guide(
    env: InsertionEnv,
    hand_cls: type,
    st,
    starts: tuple[bool, bool],
    contact_threshold: float,
    max_time: float,
) -> int:
    """Reset ``env``, let the teacher's hand guide the peg down, return the tick to segment at.

    The tick is the last control tick before the recording starts (:func:`_start_rule`,
    ``contact_threshold`` in N), 0 if it never did; ``RuntimeError`` after ``max_time`` s.
    """
    at_contact, at_entry = starts
    obs = env.reset()
    hand = hand_cls(st, env, obs, env.depth)
    start_tick = None  # a structural start (first MuJoCo contact, entry plane), if asked for
    forces = []  # the filtered force the sensor reads at each tick (N, world frame)
    tick = 0
    while True:
        forces.append(obs.wrench_world[:3].copy())
        if start_tick is None and (
            (at_contact and env.in_contact) or (at_entry and obs.insertion_depth > 0.0)
        ):
            start_tick = tick
        if hand.update(obs):
            break
        if obs.t > max_time:
            raise RuntimeError(
                f"demonstrate: no insertion within {max_time} s (phase {hand.phase}, "
                f"depth reached {obs.insertion_depth:.4f} m of {env.depth} m)"
            )
        obs = env.step(hand.command())
        tick += 1
    onset = first_contact_tick(np.asarray(forces), env.control_dt, contact_threshold)
    ticks = [k for k in (start_tick, onset) if k is not None]
    start_tick = min(ticks) if ticks else 0
    return max(start_tick - 1, 0)  # keep the last sample before the contact


def _recorded_wrench(
    env: InsertionEnv, mode: str, guided_wrench: np.ndarray, start_tick: int
) -> tuple[np.ndarray | None, dict]:
    """Return the wrench of the recording and its metadata, replaying the motion if asked.

    ``guided_wrench`` (T, 6) is the wrist sensor's during the guiding, from ``start_tick``
    on. ``mode="replayed"``: the scene is reset, the guided tool poses replayed
    (:func:`sim.insertion.replay.replay`) and the wrench estimated from the joint torques
    returned (``"replayed_wrist"``: the wrist sensor's during the replay); ``"guided"``:
    None (the recording's own wrench stays).
    """
    meta = {
        "recording": mode,
        "wrench_source": WRENCH_SOURCES[mode],
        "guided_peak_force_N": float(np.max(np.linalg.norm(guided_wrench[:, :3], axis=1))),
    }
    if mode == "guided":
        return None, meta
    poses = [o.tcp_pose for o in env.observations]
    wrench, info = replay(env, poses, start_tick, source=WRENCH_SOURCES[mode])
    meta.update(
        replay_max_error_m=info["max_error_m"],
        replay_max_error_rad=info["max_error_rad"],
    )
    return wrench, meta


def _teacher(opts: PhysicsOptions, style, rng, depth: float, habit):
    """Return the hand class and the style of one demonstration (scripted or reactive)."""
    if opts.teacher == "reactive" or (style is not None and hasattr(style, "comfort_force")):
        if style is None:
            style = sample_reactive_style(
                rng,
                depth,
                habit,
                opts.variability,
                landing_speed=opts.landing_speed,
                press_time=opts.press_time,
            )
        return ReactiveHand, style
    return CompliantHand, (style if style is not None else sample_style(rng, depth, habit))


def _with_accelerations(demo, t_start: float, st: TeacherStyle, wrench, extra: dict):
    """Rebuild the recording with accelerations (gradient of the recorded velocities).

    ``wrench`` (T, 6) replaces the recording's (None: keep it); ``extra`` joins the
    metadata; ``t_start`` is the time after reset of the first sample (s).
    """
    from asm.data import Demonstration

    t = np.asarray(demo.t)
    vel = np.asarray(demo.velocities)
    acc = np.gradient(vel, t, axis=0)
    meta = dict(demo.metadata)
    meta["segmented_at"] = t_start
    meta["teacher"] = {k: (list(v) if isinstance(v, tuple) else v) for k, v in st.__dict__.items()}
    meta.update(extra)
    return Demonstration(
        t,
        np.asarray(demo.motion),
        np.asarray(demo.wrench) if wrench is None else np.asarray(wrench),
        kind="cartesian",
        params=dict(demo.params),
        param_units={"depth": "m"},
        velocities=vel,
        accelerations=acc,
        metadata=meta,
    )


def _one(robot: str, peg: str, depth: float, seed: int, habit: int, env_kwargs: dict):
    return demonstrate(robot, peg, depth, seed, habit_seed=habit, **env_kwargs)


def _recording_kwargs(recording, env_kwargs: dict) -> dict:
    """``env_kwargs`` with ``recording`` added unless it is the default ``None``."""
    if recording is None:
        return env_kwargs
    return {**env_kwargs, "recording": recording}


def _physics_kwargs(physics, env_kwargs: dict) -> dict:
    """``env_kwargs`` with ``physics`` added unless it is the default (no key then)."""
    if physics is None:
        return env_kwargs
    return {**env_kwargs, "physics": physics}


def record_library(
    robot: str = "lwr4",
    peg: str = "round",
    depths: Sequence[float] = LIBRARY_DEPTHS,
    seed: int = 0,
    n_jobs: int = 1,
    physics: PhysicsOptions | dict | None = None,
    recording: str | None = None,
    **env_kwargs,
):
    """Demonstrate one insertion per depth and collect them in a library.

    Parameters
    ----------
    robot, peg : str
        See :func:`demonstrate`.
    depths : sequence of float, default=(0.16, 0.14, ..., 0.04)
        Hole depths (m), the paper's library 16 + [0, -2, ..., -12] cm.
    seed : int
        The teacher's session habits use ``seed``; demonstration ``i`` varies with seed
        ``seed * 1000 + i``.
    n_jobs : int, default=1
        Parallel workers (joblib processes).
    physics : sim.insertion.plates.PhysicsOptions or dict, optional
        Optional physics and teacher, see :func:`demonstrate`.
    recording : {"replayed", "replayed_wrist", "guided"} or None, default=None
        How the wrench is recorded (:func:`demonstrate`); ``None``: the paper's per robot.
    **env_kwargs
        Passed to the environment.

    Returns
    -------
    asm.data.DemonstrationLibrary

    Examples
    --------
    >>> from sim.insertion.demonstrator import record_library
    >>> library = record_library("lwr4", "round", depths=(0.14, 0.12))  # doctest: +SKIP
    >>> print(len(library), library.param_names)  # doctest: +SKIP
    2 ('depth',)
    """
    from asm.data import DemonstrationLibrary

    resolve_recording(recording, robot)
    depths = [float(d) for d in depths]
    if not depths:
        raise ValueError("depths: expected at least one depth (m)")
    seeds = [int(seed) * 1000 + i for i in range(len(depths))]
    env_kwargs = _recording_kwargs(recording, _physics_kwargs(physics, env_kwargs))
    if n_jobs == 1:
        demos = [
            _one(robot, peg, d, s, seed, env_kwargs) for d, s in zip(depths, seeds, strict=True)
        ]
    else:
        from joblib import Parallel, delayed

        demos = Parallel(n_jobs=n_jobs)(
            delayed(_one)(robot, peg, d, s, seed, env_kwargs)
            for d, s in zip(depths, seeds, strict=True)
        )
    return DemonstrationLibrary(demos)
