"""Peg-in-hole environment in MuJoCo: a position-controlled arm holding a peg above a hole.

Frames and conventions
----------------------
- World: z up, the robot base at the origin. The hole's entry-plane centre is at
  ``hole_entry_pose[:3]``; the bore runs along world -z.
- Tool frame (site ``tcp``): origin at the peg tip, z axis along the peg from the tip back
  towards the flange. At the nominal pre-insertion pose it is aligned with the world, i.e.
  the orientation is the identity quaternion (1, 0, 0, 0) and ``hole_entry_pose`` is
  ``[x, y, z, 1, 0, 0, 0]``.
- Poses are ``[x, y, z, qw, qx, qy, qz]`` (m, unit quaternion w, x, y, z), world frame.
- Wrench ``[Fx, Fy, Fz, Mx, My, Mz]`` (N, N·m): exerted **by the environment on the peg**,
  moments about the tool centre point (peg tip), low-pass filtered, the weight of everything
  below the F/T sensor removed. ``obs.wrench`` is in the tool frame, ``obs.wrench_world`` in
  the world frame. Pressing the peg on the hole's bottom gives ``Fz > 0``; friction opposing a
  downward slide also gives ``Fz > 0``.

Fixture: the hole block sits on a lateral spring (``fixture_stiffness``, 2e4 N/m by default,
two slide joints after the arm's joints), as a block clamped on a table does; ``None`` makes
it rigid.

Control: :meth:`InsertionEnv.step` takes a tool pose target for one control period; damped
least squares IK turns it into joint position targets for the robot's high-gain joint servos
(MuJoCo position actuators). The pose error is taken at the *commanded* joint positions (so
a target inside an obstacle yields a contact force set by the servo stiffness, as on a
position-controlled robot); at 1 kHz one DLS iteration per period uses the Jacobian of the
last observation, at lower rates three iterations on the commanded configuration. Physics
runs at 1 ms; at control rates below 1 kHz the joint targets are interpolated linearly over
the period, as a robot controller interpolates streamed targets. The F/T reading is
filtered at the physics rate (first order, 15 Hz by default).

Speed (LWR-4, 1 kHz): ``mj_step`` about 19 µs per tick in the bore with the contact culling
(44 µs without); the rest of a tick about 16 µs with the numba kernels of
:mod:`sim.insertion.kernels` (default when numba is installed, ``pip install ".[fast]"``),
about 50 µs in NumPy (``compiled=False``); see ``tests/benchmarks/bench_insertion_sim.py``.

Faults and limits (details in :mod:`sim.insertion.physics`): a
:class:`sim.faults.SimulationFault` -- a physics blow-up, or a state written into
``env.data`` that MuJoCo cannot step -- latches until :meth:`InsertionEnv.reset`; force,
torque, joint and workspace limits are checked after every physics step and raise
:class:`sim.faults.SafetyStop` (reason in ``env.stop_reason``; the arm holds, further steps
raise until reset); :meth:`InsertionEnv.reset` reports an initial state that violates one.

Bounds: every argument is checked at construction (``ValueError`` naming it, ``TypeError``
for a name that is not a str or a flag that is not a bool; the bounds and the checks:
:mod:`sim.insertion.env_arguments`), a pose target at every step (finite, ``|x|, |y|, |z|
<= MAX_POSITION``, 10 m).

Structure: :mod:`sim.insertion.scene` (model), :mod:`sim.insertion.env_arguments` (the
arguments' bounds and checks), :mod:`sim.insertion.physics` (the physics steps, base class of
:class:`InsertionEnv`, the task; its bases :mod:`sim.insertion.command_latency` and
:mod:`sim.insertion.episode_log`, the log and the recording), :mod:`sim.wrench`,
:mod:`sim.culling`, :mod:`sim.ik`; :class:`InsertionEnv` satisfies
:class:`sim.protocol.Environment`.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm.checks import check_scalar
from sim.faults import SimulationFault
from sim.ik import DLSInverseKinematics
from sim.insertion.command_latency import MAX_COMMAND_LATENCY, check_latency
from sim.insertion.env_arguments import (
    MAX_CONTROL_DT,
    MAX_FORCE,
    MAX_HOLE_OFFSET,
    MAX_OFFSET_STD,
    MAX_START_HEIGHT,
    MAX_TILT_STD,
    MAX_TORQUE,
    check_control_rate,
    check_hole_offset,
    check_seed,
    check_task_geometry,
    insertion_safety_limits,
)
from sim.insertion.kernels import MAX_POSITION
from sim.insertion.observation import InsertionObservation
from sim.insertion.physics import InsertionPhysics
from sim.insertion.scene import (
    FIXTURE_STIFFNESS,
    MAX_FIXTURE_STIFFNESS,
    PHYSICS_DT,
    bounded,
    build_insertion_model,
    check_choice,
    check_flag,
)
from sim.robots.arms import RobotDescription, get_robot
from sim.wrench import WrenchSensor

_add_reduce = np.add.reduce  # ndarray.sum without the Python-level wrapper

__all__ = [
    "MAX_COMMAND_LATENCY",
    "MAX_CONTROL_DT",
    "MAX_FORCE",
    "MAX_HOLE_OFFSET",
    "MAX_OFFSET_STD",
    "MAX_POSITION",
    "MAX_START_HEIGHT",
    "MAX_TILT_STD",
    "MAX_TORQUE",
    "InsertionEnv",
    "InsertionObservation",
    "build_insertion_model",
    "check_hole_offset",
    "check_latency",
]


class InsertionEnv(InsertionPhysics):
    """Peg-in-hole with a position-controlled KUKA LWR 4 or UR5.

    Parameters
    ----------
    robot : {"lwr4", "ur5"} or RobotDescription, default="lwr4"
        A shipped arm's name, or a description (:meth:`RobotDescription.from_mjcf` for an
        arm file of your own), taken by value.
    peg : {"round", "square"}, default="round"
    depth : float, default=0.13
        Hole depth (m).
    clearance : float, optional
        Diametral clearance (m). Default: the robot's material in the paper (plastic 0.3 mm
        for the LWR 4, wood 1.2 mm for the UR5).
    seed : int, default=0
        Seeds the pre-insertion variability (``init_offset_std``, ``init_tilt_std``).
    peg_diameter : float, default=0.03
        Peg diameter or side length (m; the paper does not give it).
    control_rate : float, optional
        Control rate (Hz, must divide 1000): default 1000 for the LWR 4 (FRI), 50 for the
        UR5 (ROS driver).
    max_force, max_torque : float, optional
        Protective-stop thresholds on the filtered wrench magnitude (N, N·m); default the
        description's (150 N and 20 N·m for the shipped arms).
    material : {"plastic", "wood"}, optional
        Friction (and default clearance) of peg and hole; default per robot.
    friction : float, optional
        Overrides the material's friction coefficient.
    start_height : float, default=0.005
        Peg tip above the entry plane at reset (m).
    init_offset_std, init_tilt_std : float, default=0.0
        Standard deviations of a random lateral offset (m) and tilt (rad) of the reset pose.
    ft_cutoff : float, default=15.0
        Cut-off of the low-pass filter on the force/torque sensor, run at the physics rate
        (Hz; the real sensors are filtered too).
    ft_filter : {"first_order", "butterworth2"}, default="first_order"
        First-order low-pass, or a 2nd-order Butterworth: the stiff arm sliding along the
        bore excites ~50 Hz friction chatter, which the Butterworth attenuates 8x more at
        15 Hz, at the price of more phase lag in force feedback loops (an admittance loop
        on the hole's bottom tuned for the first-order filter can go unstable with it).
    workspace_margin : float, default=0.15
        Half width of the workspace box around the hole (m); it reaches from 5 mm below the
        hole's bottom to 0.35 m above the entry.
    ik_damping : float, default=1e-3
        DLS damping.
    hole_entry : array-like of shape (3,), optional
        World position of the hole's entry-plane centre (m); default per robot.
    fixture_stiffness : float or None, default=2e4
        Lateral stiffness of the hole fixture's mounting (N/m, world x and y; damping ratio
        0.7); ``None`` fixes the fixture rigidly to the world. A block clamped on a table
        yields some tenths of a millimetre under the 5-15 N a teacher presses sideways; with
        that compliance the contact force follows the tool position smoothly (a recorded
        path carries its forces), instead of being set by micrometres of contact
        penetration against the servo stiffness. Measured on the insertion experiment: it
        halved the force-tracking RMSE of the adaptive execution (LWR-4 round 1.16 -> 0.73 N,
        square 1.61 -> 0.69 N, UR5 1.61 -> 1.05 N) by calming the arm's ~12 Hz lateral
        oscillation against a rigid wall under force feedback.
    contact_culling : bool, default=True
        Round holes only: skip the collision checks with the hole segments the peg cannot
        reach (:class:`sim.culling.ContactCuller`; halves ``mj_step`` in the bore, the
        simulation is identical). ``env.n_culled``: segments skipped in the last step.
    compiled : bool or None, default=None
        Run the per-tick work between physics steps (pose check, IK step, culling, fault
        and limit screens, filter, wrench, observation) as the numba kernels of
        :mod:`sim.insertion.kernels` (``pip install ".[fast]"``): ``None`` uses them when
        numba is installed and the configuration has them (1 kHz control, first-order
        filter), ``True`` requires them, ``False`` uses the NumPy implementation. The two
        agree to round-off; errors and stops are raised by the same code with the same
        messages. ``env.compiled`` tells which one runs.
    hole_offset : array-like of shape (2,), default=(0, 0)
        Lateral displacement (world x, y; m) of the hole from its demonstrated pose
        ``hole_entry``, each component up to :data:`MAX_HOLE_OFFSET`: the fixture is built at
        ``hole_entry + (dx, dy, 0)`` (``hole_entry_actual``) while ``hole_entry_pose`` -- where
        the robot, its pre-insertion pose and its workspace box believe the hole is -- stays
        at the demonstrated pose. A library recorded at the nominal pose and executed with an
        offset meets the environment difference the iterative learning of Abu-Dakka et al.
        2015 (Autonomous Robots 39(2)) adapts to: a hole that is not where it was
        demonstrated.
    command_latency_s : float, default=0.0
        Delay (s, a multiple of the 1 ms physics step, up to :data:`MAX_COMMAND_LATENCY`)
        between a command and the servos receiving it: every joint target (interpolated
        per physics step) reaches the servos ``command_latency_s`` late, so a latency of
        ``k`` control periods delays the commanded pose by exactly ``k`` periods. For the
        UR5 on its 50 Hz ROS-Industrial driver no document states a latency: 0 by default,
        swept 0-40 ms by the sensitivity study (users measured 34-35 ms between a streamed
        joint target and the robot's motion with ``servoj``: Universal_Robots_Client_Library
        issue #86, Universal_Robots_ROS2_Driver issue #1311). A latency > 0 runs the NumPy
        per-tick path (the numba kernels have no delay line).

    Examples
    --------
    >>> from sim.insertion.env import InsertionEnv
    >>> env = InsertionEnv("lwr4", "round", depth=0.13)  # doctest: +SKIP
    >>> obs = env.reset()  # doctest: +SKIP
    >>> obs = env.step(obs.tcp_pose)  # doctest: +SKIP
    >>> print(obs.wrench.shape, env.control_dt, env.stop_reason)  # doctest: +SKIP
    (6,) 0.001 None
    """

    def __init__(
        self,
        robot: str | RobotDescription = "lwr4",
        peg: str = "round",
        depth: float = 0.13,
        clearance: float | None = None,
        seed: int = 0,
        peg_diameter: float = 0.03,
        control_rate: float | None = None,
        max_force: float | None = None,
        max_torque: float | None = None,
        *,
        material: str | None = None,
        friction: float | None = None,
        start_height: float = 0.005,
        init_offset_std: float = 0.0,
        init_tilt_std: float = 0.0,
        ft_cutoff: float = 15.0,
        ft_filter: str = "first_order",
        workspace_margin: float = 0.15,
        ik_damping: float = 1e-3,
        hole_entry: ArrayLike | None = None,
        contact_culling: bool = True,
        fixture_stiffness: float | None = FIXTURE_STIFFNESS,
        compiled: bool | None = None,
        hole_offset: ArrayLike = (0.0, 0.0),
        command_latency_s: float = 0.0,
    ) -> None:
        if not isinstance(robot, (str, RobotDescription)):
            raise TypeError(
                "robot: expected a robot name ('lwr4' or 'ur5') or a RobotDescription, "
                f"got {robot!r}"
            )
        desc = get_robot(robot)
        max_force = desc.protective_force if max_force is None else max_force
        max_torque = desc.protective_torque if max_torque is None else max_torque
        self.robot = desc.name
        self.desc = desc
        self.peg = check_choice("peg", peg, ("round", "square"))
        ft_filter = check_choice("ft_filter", ft_filter, ("first_order", "butterworth2"))
        ft_cutoff = check_scalar(ft_cutoff, "ft_cutoff", high=0.5 / PHYSICS_DT, high_open=True)
        contact_culling = check_flag("contact_culling", contact_culling)
        compiled = check_flag("compiled", compiled, allow_none=True)
        geometry = (depth, clearance, peg_diameter, material, friction, hole_entry)
        (self.depth, self.material, self.peg_diameter, self.clearance, self.friction, entry) = (
            check_task_geometry(desc, *geometry)
        )
        self.hole_entry_pose = np.array([*entry, 1.0, 0.0, 0.0, 0.0])
        self.hole_offset = check_hole_offset(hole_offset)
        self.hole_entry_actual = entry + np.array([*self.hole_offset, 0.0])
        self.command_latency_s, delay_steps = check_latency(command_latency_s)
        self.control_rate, self._n_sub = check_control_rate(desc.control_rate, control_rate)
        self.control_dt = self._n_sub * PHYSICS_DT
        self.seed = check_seed(seed)
        self.start_height = bounded("start_height", start_height, -self.depth, MAX_START_HEIGHT)
        self.init_offset_std = bounded("init_offset_std", init_offset_std, 0.0, MAX_OFFSET_STD)
        self.init_tilt_std = bounded("init_tilt_std", init_tilt_std, 0.0, MAX_TILT_STD)
        if fixture_stiffness is not None:
            fixture_stiffness = bounded(
                "fixture_stiffness", fixture_stiffness, 0.0, MAX_FIXTURE_STIFFNESS, low_open=True
            )
        self.fixture_stiffness = fixture_stiffness
        model, self.hole = build_insertion_model(
            desc,
            peg,
            self.depth,
            self.clearance,
            self.peg_diameter,
            self.friction,
            self.hole_entry_actual,
            fixture_stiffness=fixture_stiffness,
            **self._fixture_options(),
        )
        self._tune_model(model)
        sensor = WrenchSensor.from_model(model, PHYSICS_DT, ft_cutoff, ft_filter)
        self.ft_filter = ft_filter
        safety = insertion_safety_limits(
            desc, entry, self.depth, workspace_margin, max_force, max_torque
        )
        self._setup_physics(
            model,
            list(desc.joint_names),
            self._n_sub,
            sensor,
            safety,
            bool(contact_culling and peg == "round" and self._culling_allowed()),
            entry[2],
        )
        self._setup_latency(delay_steps)
        self._setup_preinsertion(model, bounded("ik_damping", ik_damping, 0.0, 1.0))
        self._rng = np.random.default_rng(self.seed)
        self._setup_kernels(compiled)

    def _setup_preinsertion(self, model: mujoco.MjModel, damping: float) -> None:
        """Build the IK and solve the nominal pre-insertion pose from the home pose."""
        desc = self.desc
        self.ik = DLSInverseKinematics(model, "tcp", self._didx, self._qidx, damping=damping)
        self._ik_iters = 1 if self._n_sub == 1 else 3
        nominal = self.hole_entry_pose.copy()
        nominal[2] += self.start_height
        q0, res = self.ik.solve(desc.home, nominal, lower=desc.lower, upper=desc.upper)
        if res > 1e-8:
            raise ValueError(f"hole_entry: pre-insertion pose unreachable (IK residual {res:.3g})")
        self.q_preinsertion = q0
        self._q_cmd = q0.copy()

    # ------------------------------------------------ the scene's options (subclasses)
    def _fixture_options(self) -> dict:
        """Keyword arguments of the fixture for ``build_insertion_model`` (the plain bore)."""
        return {}

    def _tune_model(self, model: mujoco.MjModel) -> None:
        """Change the compiled scene before the physics is set up on it (nothing here)."""

    def _culling_allowed(self) -> bool:
        """Whether the scene allows the contact culling of a round peg (yes here)."""
        return True

    # ------------------------------------------------------------------ helpers
    def inverse_kinematics(
        self, pose: ArrayLike, q_init: ArrayLike | None = None, tol: float = 1e-10
    ) -> NDArray[np.float64]:
        """Joint positions putting the tool centre point at ``pose`` (no physics step).

        Parameters
        ----------
        pose : array-like of shape (7,)
            Target tool pose (m, unit quaternion w, x, y, z).
        q_init : array-like of shape (n,), optional
            Start of the iteration (default: the current command).
        tol : float
            Pose-error norm to stop at, in (0, 1].

        Returns
        -------
        ndarray of shape (n,)
        """
        target = self._check_pose(pose)
        tol = check_scalar(tol, "tol", high=1.0)
        try:
            q0 = self._q_cmd if q_init is None else np.asarray(q_init, dtype=np.float64)
        except (TypeError, ValueError, OverflowError):
            q0 = np.empty(0)
        if q0.shape != (self.n_joints,) or not np.all(np.isfinite(q0)):
            raise ValueError(
                f"q_init: expected {self.n_joints} finite joint positions (rad), got {q_init!r}"
            )
        q, _ = self.ik.solve(q0, target, tol=tol, max_iter=100)
        return q

    def _check_pose(self, pose: ArrayLike) -> NDArray[np.float64]:
        p = np.array(pose, dtype=np.float64)
        if p.shape != (7,):
            raise ValueError(f"pose_target: expected shape (7,) [x,y,z,qw,qx,qy,qz], got {p.shape}")
        if not math.isfinite(_add_reduce(p)):  # NaN and +-inf propagate into the sum
            raise ValueError(f"pose_target: expected finite values, got non-finite {p.tolist()}")
        x, y, z = p.tolist()[:3]
        if not (abs(x) <= MAX_POSITION and abs(y) <= MAX_POSITION) or abs(z) > MAX_POSITION:
            raise ValueError(
                f"pose_target: expected a position within {MAX_POSITION:g} m of the robot base "
                f"along each axis, got {p[:3].tolist()} m"
            )
        q = p[3:]
        n2 = q.dot(q)
        if abs(n2 - 1.0) > 2e-3:
            raise ValueError(
                f"pose_target: quaternion must have unit norm, got norm {math.sqrt(n2):.6f}"
            )
        q /= math.sqrt(n2)
        return p

    # ------------------------------------------------------------------ API
    def reset(self, seed: int | None = None) -> InsertionObservation:
        """Put the arm at the pre-insertion pose (peg tip ``start_height`` above the entry).

        The servos then take the tool's weight for 0.1 s. An initial state that violates a
        limit -- the peg penetrating the fixture by more than 1 mm (e.g. started inside a
        wall), or a force, torque, joint or workspace limit after the settling -- is
        reported here: the robot is stopped (brakes on), ``stop_reason`` and the returned
        observation's ``stop_reason`` start with ``"initial state: "``, and every
        :meth:`step` raises :class:`SafetyStop` until the next reset. (A settling that
        blows the physics up raises :class:`SimulationFault`, latched.)

        Parameters
        ----------
        seed : int, optional
            Reseed the pre-insertion variability.

        Returns
        -------
        InsertionObservation
        """
        if seed is not None:
            self._rng = np.random.default_rng(check_seed(seed))
        try:
            return self._reset()
        except SimulationFault as exc:
            self._latch(exc)
            raise

    def _reset(self) -> InsertionObservation:
        m, d = self.model, self.data
        self._clock_fault()  # a changed model.opt.timestep: refused before the settling steps
        mujoco.mj_resetData(m, d)
        q = self.q_preinsertion.copy()
        if self.init_offset_std > 0 or self.init_tilt_std > 0:
            pose = self.hole_entry_pose.copy()
            pose[2] += self.start_height
            pose[:2] += self._rng.normal(0.0, self.init_offset_std, 2)
            tilt = np.zeros(3)
            tilt[:2] = self._rng.normal(0.0, self.init_tilt_std, 2)
            ang = float(np.linalg.norm(tilt))
            if ang > 0:
                pose[3] = np.cos(0.5 * ang)
                pose[4:] = np.sin(0.5 * ang) * tilt / ang
            q, _ = self.ik.solve(q, pose, tol=1e-10, max_iter=200)
        d.qpos[: self.n_joints] = q
        d.ctrl[: self.n_joints] = q
        self._q_cmd = q.copy()
        if self._delay:
            self._delay_fill(q)  # nothing in flight: the servos hold the reset pose
        if self._cull_on:
            self._culler.enable_all()  # every contact seen by the penetration check
        mujoco.mj_forward(m, d)
        self._poses_fresh = True
        self.guard.reset()
        self.stop_reason = None
        self._fault = None
        self.wrench_sensor.reset(d.sensordata[self._sadr_f : self._sadr_f + 6])
        reason = self._penetration()
        if reason is None:  # let the servos take the (uncompensated) tool weight
            if self._cull_on:
                self._culler.update(self._poses_fresh, force=True)
            for _ in range(100):
                if self._cull_on:
                    self._culler.update(self._poses_fresh)
                mujoco.mj_step(m, d)
                self._poses_fresh = False
                self.guard.check()
                self._ft_update(self._v_ft)
        self._t0 = float(d.time)
        self._log = []
        self._prev_quat[:] = (1.0, 0.0, 0.0, 0.0)
        obs = self._observe()
        self._log.append(obs)
        if reason is None:
            reason = self.safety.violation(
                wrench=obs.wrench, q=obs.q, qd=obs.qd, tcp=obs.tcp_pose[:3]
            )
        if reason is not None:
            self.stop_reason = obs.stop_reason = f"initial state: {reason}"
            d.ctrl[: self.n_joints] = d.qpos[: self.n_joints]  # brake: hold where it is
            self._q_cmd = d.qpos[: self.n_joints].copy()
            if self._delay:
                self._delay_fill(self._q_cmd)
        return obs

    def step(self, pose_target: ArrayLike) -> InsertionObservation:
        """Move towards a tool pose for one control period.

        Parameters
        ----------
        pose_target : array-like of shape (7,)
            World-frame tool-centre-point (peg tip) pose ``[x, y, z, qw, qx, qy, qz]``;
            finite, ``|x|, |y|, |z| <= MAX_POSITION`` (10 m), unit quaternion.

        Returns
        -------
        InsertionObservation

        Raises
        ------
        ValueError
            A malformed, non-finite or absurd target (no state changed).
        SafetyStop
            A safety limit was violated (reason in ``env.stop_reason``), or the robot is
            stopped.
        SimulationFault
            A physics blow-up or a state in ``env.data`` that cannot be stepped; latched:
            every further step raises it until :meth:`reset`.
        """
        if self._fault is not None:
            self._refuse_if_faulted()
        try:
            if self.compiled:  # the numba kernels (same order of operations and checks)
                pose = pose_target
                if type(pose) is not np.ndarray or pose.dtype != np.float64 or pose.shape != (7,):
                    pose = np.asarray(pose_target, dtype=np.float64)
                    if pose.shape != (7,):
                        self._check_pose(pose)  # raises the shape error
                obs = self._advance_compiled(pose)
                if obs is None:
                    self._check_pose(pose)  # raises the error of the NumPy path
                    raise RuntimeError("pose_target: the kernels rejected a pose NumPy accepts")
                return obs
            target = self._check_pose(pose_target)
            if self._ik_iters == 1 and self.obs is not None:
                # one DLS step per 1 ms tick, with the Jacobian of the last observation
                q_new = self.ik.step_with_jacobian(self._q_cmd, target, self.obs.jacobian)
            else:
                q_new = self.ik.step(self._q_cmd, target, self._ik_iters)
            return self._advance(q_new)
        except SimulationFault as exc:
            self._latch(exc)
            raise

    def step_fast(self, pose_target: ArrayLike) -> None:
        """Advance like :meth:`step` without returning the observation (the protocol's fast step).

        Exactly the same physics, checks, errors and log entry as :meth:`step` (here the
        observation *is* the log entry, so it costs the same); read the results with
        :meth:`wrench_now`, :meth:`jacobian_now` and :meth:`history`.
        """
        self.step(pose_target)

    def step_joints(self, q_target: ArrayLike) -> InsertionObservation:
        """Command joint position targets directly for one control period.

        Parameters
        ----------
        q_target : array-like of shape (n_joints,)
            Finite joint position targets (rad); outside the joint limits is a protective
            stop.

        Raises
        ------
        ValueError, SafetyStop, SimulationFault
            As :meth:`step`.
        """
        self._refuse_if_faulted()
        q = np.array(q_target, dtype=np.float64)
        if q.shape != (self.n_joints,):
            raise ValueError(f"q_target: expected shape ({self.n_joints},), got {q.shape}")
        if not np.all(np.isfinite(q)):
            raise ValueError(f"q_target: expected finite values, got non-finite {q.tolist()}")
        try:
            return self._advance(q)
        except SimulationFault as exc:
            self._latch(exc)
            raise
