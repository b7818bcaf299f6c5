"""A scripted, compliant teacher that demonstrates peg-in-hole insertions.

There is no kinesthetic teaching in simulation: the teacher plays the human of Kramberger
et al. 2016, §III-A: it guides the peg through an admittance law
on top of the robot's stiff position control (the hand yields to the forces it feels), with
seeded, human-like variability:

- the hand aims at a point slightly off the hole axis (a lateral misjudgement ``offset``, m)
  and holds the peg with a small tilt (``tilt``, rad); the hand is compliant around that aim
  (lateral stiffness ``hand_stiffness``, N/m; rotational compliance), so the peg finds the
  hole on the chamfer and then rides along one side of the bore with friction;
- it descends at a speed that varies smoothly (``speed``, m/s, modulated by a slow random
  sinusoid), slows where the bore resists (axial admittance), may pause briefly, slows down
  in the last ``slow_zone`` before the bottom it knows is there, and
- presses lightly on the bottom (``press_force``, N, force-controlled) for ``press_time`` s.

The recording starts when the peg engages the bore -- the first filtered contact force above
``contact_threshold`` (2 N) -- so the approach is segmented away, as in the paper. (The peg's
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

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from sim.insertion.env import InsertionEnv
from sim.insertion.plates import PhysicsOptions, make_env
from sim.insertion.replay import WRENCH_SOURCES, replay, resolve_recording

__all__ = ["TeacherStyle", "demonstrate", "record_library", "sample_style"]

LIBRARY_DEPTHS = (0.16, 0.14, 0.12, 0.10, 0.08, 0.06, 0.04)
DRIFT_HABIT = (0.008, 0.018)
DRIFT_SPREAD = 0.1
PAUSE_PROBABILITY = 0.1
SPEED_SPREAD = 0.04
WOBBLE_RANGE = (0.03, 0.08)
PRESS_TIME_HABIT = (0.15, 0.22)


@dataclass(frozen=True)
class TeacherStyle:
    """Parameters of one demonstration (drawn by :func:`sample_style`).

    Attributes
    ----------
    speed : float
        Nominal descent speed in the bore (m/s).
    speed_wobble : float
        Relative amplitude of the slow speed modulation.
    wobble_freq, wobble_phase : float
        Its frequency (Hz) and phase (rad).
    offset : ndarray of shape (2,)
        Lateral aim error of the hand (m, world x/y).
    tilt : ndarray of shape (2,)
        Tilt of the hand about world x/y (rad).
    hand_stiffness : float
        Lateral stiffness of the hand around its aim (N/m).
    press_force : float
        Force pressed on the bottom (N).
    press_time : float
        Time held on the bottom (s).
    pause_at : float
        Insertion depth at which the teacher pauses (m; negative: no pause).
    pause_time : float
        Length of the pause (s).
    slow_zone : float
        Distance above the bottom over which the teacher slows down (m).
    drift : float
        The hand pushes along a line tilted by this angle (rad) from the hole axis, towards
        its aim offset: the aim moves sideways by ``drift`` per metre of insertion, so the
        peg is pressed harder against the wall, and the friction along the bore grows, the
        deeper it goes.
    """

    speed: float = 0.04
    speed_wobble: float = 0.1
    wobble_freq: float = 0.7
    wobble_phase: float = 0.0
    offset: tuple[float, float] = (0.001, 0.0)
    tilt: tuple[float, float] = (0.0, 0.0)
    hand_stiffness: float = 4000.0
    press_force: float = 10.0
    press_time: float = 0.4
    pause_at: float = -1.0
    pause_time: float = 0.0
    slow_zone: float = 0.02
    drift: float = 0.0


def sample_style(
    rng: np.random.Generator, depth: float, habit_rng: np.random.Generator | None = None
) -> TeacherStyle:
    """Human-like variability of one demonstration at hole depth ``depth`` (m).

    A teacher has habits that persist over a session (the side it misjudges the hole to, how
    far, how it tilts the peg, its pace, where it starts to slow down before the bottom, how
    hard and how long it presses), drawn from ``habit_rng``, and varies a little from one
    demonstration to the next (drawn from ``rng``): the paper's library needs recordings that
    change smoothly with the query. The timing habits matter most: the progress ``s`` at
    which the peg lands on the bottom (the step of ``Fz`` from friction to the press) is
    ``1 - (press time) / T``; when the slow-down zone and the press time were drawn afresh
    for every demonstration (and a pause in 30 % of them), that step jumped back and forth
    between neighbouring depths and the generalized profile blurred it into two half steps.
    Now they are habits with a few per cent of per-demonstration spread (speed 4 %, speed
    modulation 3-8 %, pauses in 10 % of the demonstrations), and the press on the bottom
    is a short seating push (0.15-0.22 s; it was 0.3-0.45 s): between the 4 and 6 cm
    demonstrations that step moved by 0.05 in ``s``, and the generalized profile at 5 cm,
    two half steps, was tracked worse than the nearest demonstration's single step.

    Parameters
    ----------
    rng : numpy.random.Generator
        Per-demonstration variability.
    depth : float
        Hole depth (m), for the position of an optional pause.
    habit_rng : numpy.random.Generator, optional
        The session's habits; default: drawn from ``rng`` too.
    """
    h = rng if habit_rng is None else habit_rng
    ang0 = h.uniform(0.0, 2.0 * np.pi)
    r0 = h.uniform(0.7e-3, 1.3e-3)
    tang0 = h.uniform(0.0, 2.0 * np.pi)
    tmag0 = h.uniform(0.0, 0.003)
    v0 = h.uniform(0.035, 0.05)
    f0 = h.uniform(8.0, 12.0)
    k0 = h.uniform(3000.0, 5000.0)
    drift0 = h.uniform(DRIFT_HABIT[0], DRIFT_HABIT[1])
    sz0 = h.uniform(0.015, 0.022)
    tp0 = h.uniform(*PRESS_TIME_HABIT)
    ang = ang0 + rng.normal(0.0, 0.15)
    r = r0 * float(np.clip(1.0 + rng.normal(0.0, 0.1), 0.7, 1.3))
    tang = tang0 + rng.normal(0.0, 0.3)
    tmag = tmag0 * float(np.clip(1.0 + rng.normal(0.0, 0.2), 0.5, 1.5))
    pause = rng.random() < PAUSE_PROBABILITY
    return TeacherStyle(
        speed=float(v0 * np.clip(1.0 + rng.normal(0.0, SPEED_SPREAD), 0.8, 1.2)),
        speed_wobble=float(rng.uniform(*WOBBLE_RANGE)),
        wobble_freq=float(rng.uniform(0.4, 1.0)),
        wobble_phase=float(rng.uniform(0.0, 2.0 * np.pi)),
        offset=(float(r * np.cos(ang)), float(r * np.sin(ang))),
        tilt=(float(tmag * np.cos(tang)), float(tmag * np.sin(tang))),
        hand_stiffness=float(k0 * np.clip(1.0 + rng.normal(0.0, 0.05), 0.85, 1.15)),
        press_force=float(f0 * np.clip(1.0 + rng.normal(0.0, 0.08), 0.8, 1.2)),
        press_time=float(tp0 * np.clip(1.0 + rng.normal(0.0, 0.05), 0.85, 1.15)),
        pause_at=float(rng.uniform(0.3, 0.7) * depth) if pause else -1.0,
        pause_time=float(rng.uniform(0.1, 0.2)) if pause else 0.0,
        slow_zone=float(sz0 * np.clip(1.0 + rng.normal(0.0, 0.03), 0.9, 1.1)),
        drift=float(drift0 * np.clip(1.0 + rng.normal(0.0, DRIFT_SPREAD), 0.7, 1.3)),
    )


def _quat_from_rotvec(v: np.ndarray) -> np.ndarray:
    """Return the unit quaternion ``exp(v / 2)`` of a rotation vector ``v`` (rad), (w, x, y, z).

    Kept instead of :func:`asm.quaternion.qexp` (``qexp(v / 2)`` agrees to 1e-17): its
    operation order, ``sin(|v|/2) v / |v|``, is part of the seeded library -- with ``qexp``
    the held-out demonstrations of the experiment change at round-off and so its tables.
    """
    a = float(np.linalg.norm(v))
    if a < 1e-15:
        return np.array([1.0, 0.5 * v[0], 0.5 * v[1], 0.5 * v[2]]) / np.sqrt(
            1.0 + 0.25 * float(v @ v)
        )
    return np.concatenate([[np.cos(0.5 * a)], np.sin(0.5 * a) * v / a])


class _Hand:
    """The teacher's compliant hand on top of the robot's position control.

    Lateral admittance around a drifting aim, rotational admittance around the tilted hand
    and the axial phases approach -> insert -> press; :meth:`update` advances the command by
    one control period from an observation.
    """

    C_LAT = 0.0003  # m/(N s): lateral yield rate (loop rate c_lat * servo stiffness < 100/s)
    C_ROT = 0.01  # rad/(N m s): loop rate c_rot * wrist stiffness (~8e3 N m/rad) < 100/s
    K_TILT = 3.0  # 1/s
    C_AX = 0.0015  # m/(N s): axial yield rate while sliding
    C_PRESS = 0.0003  # m/(N s): force control on the bottom
    APPROACH_SPEED = 0.02  # m/s

    def __init__(self, st: TeacherStyle, env: InsertionEnv, obs, depth: float) -> None:
        self.st = st
        self.dt = env.control_dt
        entry = env.hole_entry_pose[:3]
        self.bottom_z = entry[2] - depth
        aim0 = entry[:2] + np.asarray(st.offset)
        off = np.asarray(st.offset, dtype=np.float64)
        drift_dir = off / max(float(np.linalg.norm(off)), 1e-12)
        q_bias = _quat_from_rotvec(np.array([st.tilt[0], st.tilt[1], 0.0]))
        self.cmd = obs.tcp_pose.copy()
        self.cmd_q = tuple(self.cmd[3:].tolist())
        # 1/s: pull to the aim -> stiffness K = k_aim / c_lat
        self.k_aim = st.hand_stiffness * self.C_LAT
        self.phase = "approach"
        self.t_phase = 0.0
        self.paused_done = st.pause_at < 0
        self.pause_left = st.pause_time
        self.q_bias = tuple(q_bias.tolist())
        self.aim0 = tuple(aim0.tolist())
        self.drift_dir = tuple(drift_dir.tolist())

    def update(self, obs) -> bool:
        """Advance the command by one period from ``obs``; True when the press is over."""
        fx, fy, fz, mx, my, mz = obs.wrench_world.tolist()
        self._lateral(obs, fx, fy)
        self._rotate(mx, my, mz)
        return self._axial(obs, fz)

    def _lateral(self, obs, fx: float, fy: float) -> None:
        # lateral hand compliance around the (drifting) aim
        st, dt, cmd = self.st, self.dt, self.cmd
        aim0x, aim0y = self.aim0
        dirx, diry = self.drift_dir
        shift = st.drift * max(obs.insertion_depth, 0.0)
        cmd[0] += dt * (self.C_LAT * fx + self.k_aim * (aim0x + dirx * shift - cmd[0]))
        cmd[1] += dt * (self.C_LAT * fy + self.k_aim * (aim0y + diry * shift - cmd[1]))

    def _rotate(self, mx: float, my: float, mz: float) -> None:
        # rotational compliance around the tilted hand: omega = c_rot M + k_tilt log(qb q*)
        dt, c_rot, k_tilt = self.dt, self.C_ROT, self.K_TILT
        qb_w, qb_x, qb_y, qb_z = self.q_bias
        cw, cx, cy, cz = self.cmd_q
        ew = qb_w * cw + qb_x * cx + qb_y * cy + qb_z * cz  # q_bias * conj(cmd_q)
        ex = -qb_w * cx + qb_x * cw - qb_y * cz + qb_z * cy
        ey = -qb_w * cy + qb_x * cz + qb_y * cw - qb_z * cx
        ez = -qb_w * cz - qb_x * cy + qb_y * cx + qb_z * cw
        sgn = 2.0 * k_tilt if ew >= 0 else -2.0 * k_tilt
        ox = c_rot * mx + sgn * ex
        oy = c_rot * my + sgn * ey
        oz = c_rot * mz + sgn * ez
        # cmd_q <- exp(omega dt / 2) * cmd_q (first order; renormalised)
        hx, hy, hz = 0.5 * dt * ox, 0.5 * dt * oy, 0.5 * dt * oz
        nw = cw - hx * cx - hy * cy - hz * cz
        nx = cx + hx * cw + hy * cz - hz * cy
        ny = cy - hx * cz + hy * cw + hz * cx
        nz = cz + hx * cy - hy * cx + hz * cw
        inv = 1.0 / math.sqrt(nw * nw + nx * nx + ny * ny + nz * nz)
        self.cmd_q = (nw * inv, nx * inv, ny * inv, nz * inv)

    def _axial(self, obs, fz: float) -> bool:
        st, dt, cmd, c_ax = self.st, self.dt, self.cmd, self.C_AX
        t = obs.t
        remaining = obs.tcp_pose[2] - self.bottom_z
        if self.phase == "approach":
            # the hand yields to the chamfer's reaction as well
            cmd[2] += min(-self.APPROACH_SPEED * dt + c_ax * max(fz - 12.0, 0.0) * dt, 0.0)
            if obs.insertion_depth > 0.004:
                self.phase = "insert"
        if self.phase == "insert":
            wob = math.sin(2 * math.pi * st.wobble_freq * t + st.wobble_phase)
            v = st.speed * (1.0 + st.speed_wobble * wob)
            if remaining < st.slow_zone:
                v *= max(0.12, remaining / st.slow_zone)
            if not self.paused_done and obs.insertion_depth >= st.pause_at:
                v = 0.0
                self.pause_left -= dt
                if self.pause_left <= 0:
                    self.paused_done = True
            # the hand yields to the axial resistance
            dz = -v * dt + c_ax * max(fz - 6.0, 0.0) * dt  # pushes through friction
            cmd[2] += min(dz, 0.0)
            if fz > 0.5 * st.press_force and remaining < 0.0005:
                self.phase = "press"
                self.t_phase = t
        elif self.phase == "press":
            cmd[2] += dt * self.C_PRESS * (fz - st.press_force)
            if t - self.t_phase >= st.press_time:
                return True
        return False

    def command(self):
        """Return the pose command ``[x, y, z, qw, qx, qy, qz]`` (the hand's own array)."""
        self.cmd[3:] = self.cmd_q
        return self.cmd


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
    return env, resolve_recording(recording, env.robot)


def _start_rule(segment_at_first_contact: bool | None, hand_cls: type) -> tuple[bool, bool]:
    """Return where the recording may start: ``(at_first_contact, at_entry_plane)``.

    Explained at ``segment_at_first_contact`` of :func:`demonstrate`: by default neither
    for the scripted teacher, both for the reactive one (the force threshold always counts).
    """
    if segment_at_first_contact is None:
        reactive = hand_cls is not _Hand
        return reactive, reactive
    return bool(segment_at_first_contact), False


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
    start_tick = None
    tick = 0
    while True:
        fx, fy, fz = obs.wrench_world[:3].tolist()
        if start_tick is None and (
            (at_contact and env.in_contact)
            or (at_entry and obs.insertion_depth > 0.0)
            or math.sqrt(fx * fx + fy * fy + fz * fz) > contact_threshold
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
    if start_tick is None:
        start_tick = 0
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
        from sim.insertion.teacher import ReactiveHand, sample_reactive_style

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
    return _Hand, (style if style is not None else sample_style(rng, depth, habit))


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
