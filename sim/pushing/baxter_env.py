"""Baxter pushes a 5 kg box along a curved path on a table (Girgin and Ugur, §III).

:class:`BaxterPushingEnv` steps the MuJoCo scene ``models/baxter_push_scene.xml`` at a fixed
control rate: each control tick takes a joint position (and optionally velocity) target,
which the arm's joint position servos track with gravity compensation, within Baxter's
effort limits. Every tick returns a :class:`PushObservation` with the joints, the
end-effector pose and Jacobian, the wrench the environment exerts on the end effector and the
box's planar pose. :func:`default_push_path` gives the taught curved push
(:mod:`sim.pushing.baxter_path`).

Frames and conventions
----------------------
World frame: floor at z = 0, x forward (away from the robot: the "frontal" direction), z up;
Baxter's base frame is at z = 0.93 m, the table top at z = 0.75 m. The end-effector site
``right_ee`` lies on the gripper axis 4 cm above the finger tips; the gripper points down
and pushes with its side (the face whose outward normal is the hand's +y axis). Wrenches are
``[Fx, Fy, Fz, Mx, My, Mz]`` in the world frame, moments about the end-effector site, exerted
BY THE ENVIRONMENT ON THE END EFFECTOR (pushing the box forward, +x, reads Fx < 0). Jacobians are
world-frame ``[linear; angular]`` (6, 7) at the end-effector site. Quaternions are
(w, x, y, z). The wrench sources are described in :mod:`sim.pushing.baxter_wrench`.

The wrench of a tick is computed from the forces of that tick's physics step (the state at
the start of the step), so it lags the returned joint state by one physics step (1 ms), like
a sensor latency.

Faults, limits and bounds
-------------------------
- The arguments' bounds (:mod:`sim.pushing.baxter_arguments`): each error names the
  argument.
- The clock: ``model.opt.timestep`` must stay the scene's physics step (checked at
  construction, :func:`sim.pushing.baxter_arguments.check_clock`, and before every tick, one
  attribute read) and every tick must advance ``data.time`` (a poked NaN, -inf or 1e300
  would not move); otherwise a latched :class:`~sim.faults.SimulationFault` names
  ``model.opt.timestep`` or ``data.time``, so a loop waiting on the time cannot hang.
- A joint target that is not finite or exceeds :data:`~sim.pushing.bounds.MAX_JOINT_TARGET`
  (velocity target: :data:`~sim.pushing.bounds.MAX_JOINT_SPEED_TARGET`) is a
  :class:`ValueError`; the environment is left as it was (no physics step, no latch).
- The protective-stop limits (:func:`default_safety_limits`) are checked at every physics
  sub-step: the joint positions, speeds and the end-effector position at each one, the force
  and torque on the noise-free estimate at the intermediate sub-steps and on the filtered
  reading at the last (with one sub-step per tick, the default, only the latter).
- :class:`~sim.faults.SafetyStop` and :class:`~sim.faults.SimulationFault` latch
  :attr:`BaxterPushingEnv.stop_reason`: every further :meth:`~BaxterPushingEnv.step` raises
  the same exception type until :meth:`~BaxterPushingEnv.reset` (:mod:`sim.protocol`).
- :meth:`~BaxterPushingEnv.reset` does not raise for an initial state that already violates
  a limit (the gripper penetrating the table or the box by more than 1 mm, a force, joint or
  workspace limit): it sets ``stop_reason`` and returns an observation whose ``stop_reason``
  names the violation, and the next step is refused with
  :class:`~sim.faults.SafetyStop`.

Examples
--------
>>> from sim.pushing.baxter_env import BaxterPushingEnv
>>> env = BaxterPushingEnv()  # doctest: +SKIP
>>> obs = env.reset()  # doctest: +SKIP
>>> print(type(obs).__name__, env.control_dt)  # doctest: +SKIP
PushObservation 0.001
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim.faults import PhysicsGuard, SafetyLimits, SafetyStop, SimulationFault
from sim.pushing.baxter_arguments import ARG_RANGES, check_baxter_args, check_clock
from sim.pushing.baxter_log import BaxterEpisodeLog, PushObservation
from sim.pushing.baxter_path import NOMINAL_WRIST_ANGLE, default_push_path
from sim.pushing.baxter_scene import (
    BOX_HALF_EXTENTS,
    BOX_MASS,
    CONTACT_DISTANCE,
    EE_HEIGHT,
    MU_BOX_TABLE,
    MU_GRIPPER_BOX,
    TABLE_TOP,
    TOOL_MASS,
    box_outline,
    default_safety_limits,
    limit_vectors,
    rest_posture,
)
from sim.pushing.baxter_wrench import BaxterWrenchSensor
from sim.pushing.bounds import (
    MAX_CONTROL_DT,
    MAX_JOINT_SPEED_TARGET,
    MAX_JOINT_TARGET,
    check_flag,
    check_period,
    check_seed,
    check_timestep,
    joint_command,
    reseed,
)
from sim.pushing.path import PushPath
from sim.pushing.series_elastic import AsBuilt, load_scene, resolve_physics
from sim.robots.baxter import (
    EFFORT_LIMITS,
    JOINT_LOWER,
    JOINT_NAMES,
    JOINT_UPPER,
    BaxterKinematics,
    dls_ik,
)

__all__ = [
    "ARG_RANGES",
    "BOX_HALF_EXTENTS",
    "BOX_MASS",
    "MU_BOX_TABLE",
    "MU_GRIPPER_BOX",
    "TABLE_TOP",
    "BaxterPushingEnv",
    "PushObservation",
    "PushPath",
    "box_outline",
    "default_push_path",
    "default_safety_limits",
]

#: Penetration of the arm into the table or the box at reset regarded as a violation (m).
MAX_INITIAL_PENETRATION = 0.001


class BaxterPushingEnv(BaxterEpisodeLog):
    """The Baxter right arm pushing a 5 kg box on a table, stepped at a fixed control rate.

    Parameters
    ----------
    misplacement : float, default=0.0
        The box starts this much further away from the robot, in the frontal (+x) direction
        (m; Girgin and Ugur's "misplaced object": 0.05).
    box_yaw : float, default=0.0
        Extra rotation of the box about the vertical at the start (rad).
    seed : int, default=0
        Seeds the box placement noise and the wrench noise.
    wrench_source : {"joint_torque", "wrist_sensor"}, default="joint_torque"
        Where F comes from (see the module notes).
    control_dt : float, default=0.001
        Control period (s), a whole multiple of the 1 ms physics step, at most 0.1 s.
    compensation : {"gravity", "dynamics"}, default="gravity"
        Model torque subtracted with ``wrench_source="joint_torque"`` (``"dynamics"`` is
        only valid there).
    wrench_noise : float, default=0.2
        Standard deviation of white sensor noise on the forces (N) and, scaled by 0.02 m,
        on the moments (N·m), as in ``PlanarPushingEnv``.
    sensor_tau : float, default=0.005
        Time constant of a first-order low-pass filter on the wrench (s), as the robot's
        torque / force signals are filtered (:mod:`sim.pushing.baxter_wrench`); 0 disables
        it, else more than ``control_dt / pi`` and at most 1 s.
    placement_noise : float, default=0.002
        Standard deviation of the box start in x and y (m), drawn at each reset (the paper's
        "slight differences in initial position of the box").
    yaw_noise : float, default=0.01
        Standard deviation of the box start yaw (rad), drawn at each reset.
    with_box : bool, default=True
        ``False`` removes the box from the physics (no contacts, no weight): the free-motion
        run of Girgin and Ugur, §III-B.
    safety : SafetyLimits, optional
        Protective-stop limits checked every tick on the wrench, joints and the end
        effector's position. Default: 150 N, 30 N·m, the joint limits (+0.02 rad), Baxter's
        joint speed limits and a workspace box above the table.
    physics : {None, "default", "as_built"} or AsBuilt, optional
        None / ``"default"``: the scene as shipped; ``"as_built"`` or an ``AsBuilt``: Baxter
        as built (series-elastic joints, ...: :mod:`sim.pushing.series_elastic`).

    Attributes
    ----------
    n_joints : int
        7.
    joint_names : tuple of str
    q_home : ndarray of shape (7,)
        Start configuration: the gripper 2 cm behind the box, its face towards it (the first
        joint configuration of :func:`default_push_path`).
    box_start_pose : ndarray of shape (3,)
        Box start ``(x, y, yaw)`` of the current episode.
    """

    n_joints = 7
    joint_names = JOINT_NAMES
    #: Final wrist angle of the taught push, whose end :attr:`box_target_pose` is (rad).
    nominal_wrist_angle = NOMINAL_WRIST_ANGLE
    wrench_names = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")

    def __init__(
        self,
        misplacement: float = 0.0,
        box_yaw: float = 0.0,
        seed: int = 0,
        wrench_source: str = "joint_torque",
        control_dt: float = 0.001,
        *,
        compensation: str = "gravity",
        wrench_noise: float = 0.2,
        sensor_tau: float = 0.005,
        placement_noise: float = 0.002,
        yaw_noise: float = 0.01,
        with_box: bool = True,
        safety: SafetyLimits | None = None,
        physics: str | AsBuilt | None = None,
    ) -> None:
        (misplacement, box_yaw, wrench_noise, sensor_tau, placement_noise, yaw_noise) = (
            check_baxter_args(
                misplacement,
                box_yaw,
                wrench_source,
                compensation,
                wrench_noise,
                sensor_tau,
                placement_noise,
                yaw_noise,
            )
        )
        seed = check_seed(seed, allow_none=True)
        with_box = check_flag("with_box", with_box)
        if safety is not None and not isinstance(safety, SafetyLimits):
            raise TypeError(f"safety: expected a sim.faults.SafetyLimits or None, got {safety!r}")
        control_dt = check_period("control_dt", control_dt, MAX_CONTROL_DT)
        self.physics = resolve_physics(physics)
        built = self.physics is not None
        self._ee_height = self.physics.ee_height if built else EE_HEIGHT
        self.model = load_scene(self.physics)
        m = self.model
        self._timestep, self._n_sub = check_clock(m, control_dt)
        self._opt = m.opt  # its timestep is read before every tick (one attribute read)
        self.control_dt = control_dt
        self.misplacement = misplacement
        self.box_yaw = box_yaw
        self.seed = seed
        self.wrench_source = wrench_source
        self.compensation = compensation
        self.wrench_noise = wrench_noise
        self.sensor_tau = sensor_tau
        self.placement_noise = placement_noise
        self.yaw_noise = yaw_noise
        self.with_box = with_box
        self.safety = default_safety_limits() if safety is None else safety
        self._rng = np.random.default_rng(seed)
        self.data = mujoco.MjData(m)
        self._bind_model()
        path = default_push_path(ee_height=self._ee_height)
        self.q_home = path.q[0].copy()
        self.default_box_pose = path.box_start.copy()
        self.target_pose = path.box_goal.copy()
        self.guard = PhysicsGuard(m, self.data)
        self._obs: PushObservation | None = None
        self.reset()

    def _bind_model(self) -> None:
        """Look up the scene's ids and allocate the tick's work arrays."""
        m = self.model
        self._kin = BaxterKinematics(m)
        self._ik = dls_ik(m)
        self._sensor = BaxterWrenchSensor(
            m,
            self.data,
            self.wrench_source,
            self.compensation,
            self.wrench_noise,
            self.sensor_tau,
            self.control_dt,
            self._rng,
            TOOL_MASS,
        )
        self._ee = m.site("right_ee").id
        self._box_body = m.body("box").id
        self._box_geom = m.geom("box_geom").id
        self._finger_geom = m.geom("right_gripper_fingers").id
        self._target = m.body("target").mocapid[0]
        self._box_qadr = m.joint("box_free").qposadr[0]
        self._box_dadr = m.joint("box_free").dofadr[0]
        self._box_contype = int(m.geom_contype[self._box_geom])
        self._box_conaffinity = int(m.geom_conaffinity[self._box_geom])
        # bodies moved by the arm's joints (their geoms must not start inside anything)
        arm_root = m.jnt_bodyid[m.joint(JOINT_NAMES[0]).id]
        self._arm_bodies = {b for b in range(m.nbody) if _descends(m, b, arm_root)}
        kp = m.actuator_gainprm[:7, 0].copy()
        kv = -m.actuator_biasprm[:7, 2].copy()
        self._kv_over_kp = kv / kp
        self.effort_limits = EFFORT_LIMITS.copy()
        self._sat_level = self.effort_limits * (1.0 - 1e-9)
        self._abs7 = np.empty(7)
        self._jac = np.zeros((6, m.nv))
        self._lim_lo, self._lim_hi = limit_vectors(self.safety)
        self._lim_x = np.empty(17)

    # ------------------------------------------------------------------ reset / state
    def reset(self, q0: ArrayLike | None = None, *, seed: int | None = None) -> PushObservation:
        """Start a new episode: the arm at ``q0`` (default ``q_home``) at rest, the box placed.

        Parameters
        ----------
        q0 : array of shape (7,), optional
            Initial joint angles (rad), within the joint limits.
        seed : int, optional
            Reseed first: the episode is then the first of a new environment with this seed.

        Returns
        -------
        PushObservation
            Its ``stop_reason`` (and :attr:`stop_reason`) names a limit the initial state
            already violates (see the module notes), else None.
        """
        q0 = self.q_home if q0 is None else joint_command(q0, "q0", 7, MAX_JOINT_TARGET, "rad")
        if np.any(q0 < JOINT_LOWER) or np.any(q0 > JOINT_UPPER):
            raise ValueError("q0: joint angles outside the joint limits")
        reseed(self._rng, seed)
        m, d = self.model, self.data
        self._set_box_physics(self.with_box)
        mujoco.mj_resetData(m, d)
        d.qpos[:7] = q0
        box = self.default_box_pose + np.array([self.misplacement, 0.0, self.box_yaw])
        if self.placement_noise > 0:
            box[:2] += self._rng.normal(0.0, self.placement_noise, 2)
        if self.yaw_noise > 0:
            box[2] += self._rng.normal(0.0, self.yaw_noise)
        self.box_start_pose = box
        a = self._box_qadr
        d.qpos[a : a + 3] = (box[0], box[1], TABLE_TOP + BOX_HALF_EXTENTS[2])
        d.qpos[a + 3 : a + 7] = (math.cos(box[2] / 2), 0.0, 0.0, math.sin(box[2] / 2))
        d.mocap_pos[self._target] = (self.target_pose[0], self.target_pose[1], TABLE_TOP + 5e-4)
        d.mocap_quat[self._target] = (
            math.cos(self.target_pose[2] / 2),
            0.0,
            0.0,
            math.sin(self.target_pose[2] / 2),
        )
        d.ctrl[:7] = q0
        mujoco.mj_forward(m, d)
        self.guard.reset()
        self._log: list[PushObservation] = []
        self._saturated = False
        self._wrench = self._sensor.reset()
        self._latched: type[Exception] = SafetyStop
        self.stop_reason: str | None = self._initial_violation()
        return self._observe()

    def _initial_violation(self) -> str | None:
        """Return the limit the state after reset violates (penetration, force, joints), or None."""
        m, d = self.model, self.data
        for i in range(d.ncon):
            c = d.contact[i]
            b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
            if c.dist < -MAX_INITIAL_PENETRATION and (
                (b1 in self._arm_bodies) != (b2 in self._arm_bodies)
            ):
                return (
                    f"initial penetration {-c.dist * 1e3:.1f} mm of {m.geom(c.geom1).name} "
                    f"into {m.geom(c.geom2).name}"
                )
        try:
            self._check_safety(self._wrench)
        except (SafetyStop, SimulationFault) as exc:
            return f"initial state: {exc.reason}"
        return None

    def _set_box_physics(self, present: bool) -> None:
        m, g = self.model, self._box_geom
        m.geom_contype[g] = self._box_contype if present else 0
        m.geom_conaffinity[g] = self._box_conaffinity if present else 0
        m.body_gravcomp[self._box_body] = 0.0 if present else 1.0
        m.geom_rgba[g, 3] = 1.0 if present else 0.2

    def remove_box(self) -> None:
        """Take the box out of the physics for the rest of the episode.

        No contacts, no weight; it stays where it is, drawn translucent: the free-motion run
        of Girgin and Ugur, §III-B. The next :meth:`reset` puts it back unless
        ``with_box=False``.
        """
        self._set_box_physics(False)
        d = self.data
        d.qvel[self._box_dadr : self._box_dadr + 6] = 0.0
        mujoco.mj_forward(self.model, d)

    def _box_pose(self) -> NDArray[np.float64]:
        a = self._box_qadr
        x, y, _, w, qx, qy, qz = self.data.qpos[a : a + 7].tolist()
        yaw = math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        return np.array([x, y, yaw])

    def _contact_with_box(self) -> bool:
        """Box and gripper fingers closer than 1 mm.

        A contact flag that does not flicker with the micro-separations of a sliding contact.
        """
        return (
            mujoco.mj_geomDistance(
                self.model, self.data, self._finger_geom, self._box_geom, 0.002, None
            )
            < CONTACT_DISTANCE
        )

    def _observe(self) -> PushObservation:
        d = self.data
        ee = np.empty(7)
        ee[:3] = d.site_xpos[self._ee]
        mujoco.mju_mat2Quat(ee[3:], d.site_xmat[self._ee])
        jac = self._jac
        mujoco.mj_jacSite(self.model, d, jac[:3], jac[3:], self._ee)
        obs = PushObservation(
            float(d.time),
            d.qpos[:7].copy(),
            d.qvel[:7].copy(),
            ee,
            self._wrench,
            jac[:, :7].copy(),
            self._box_pose(),
            self._contact_with_box(),
            self.stop_reason,
            self._saturated,
        )
        self._log.append(obs)
        self._obs = obs
        return obs

    # ------------------------------------------------------------------ stepping
    def step(self, q_target: ArrayLike, qd_target: ArrayLike | None = None) -> PushObservation:
        """Advance one control tick towards a joint position (and velocity) target.

        Parameters
        ----------
        q_target : array of shape (7,)
            Joint position target (rad), finite, ``|q| <= MAX_JOINT_TARGET``.
        qd_target : array of shape (7,), optional
            Joint velocity target (rad/s), used as the servo's velocity reference; finite,
            ``|qd| <= MAX_JOINT_SPEED_TARGET``.

        Returns
        -------
        PushObservation

        Raises
        ------
        ValueError
            A target is malformed, non-finite or absurd; nothing was changed.
        SafetyStop
            A force/torque, joint position, joint speed or workspace limit was exceeded; or
            the episode stopped (a stop or a violating reset) and was not reset.
        SimulationFault
            MuJoCo reported a warning or the state blew up; or such a fault is latched.
        """
        self.step_fast(q_target, qd_target)
        return self._obs

    def step_fast(self, q_target: ArrayLike, qd_target: ArrayLike | None = None) -> None:
        """:meth:`step` for a control loop that reads the state through the accessors.

        The same checks, physics and log (the Baxter env builds its observation anyway: it
        is its log); :meth:`wrench_now` and :meth:`jacobian_now` give the new state
        (:mod:`sim.protocol`).
        """
        if self.stop_reason is not None:
            raise self._latched(
                f"the episode stopped ({self.stop_reason}); call reset() before stepping",
                float(self.data.time),
            )
        ctrl = joint_command(q_target, "q_target", 7, MAX_JOINT_TARGET, "rad")
        if qd_target is not None:
            qd = joint_command(qd_target, "qd_target", 7, MAX_JOINT_SPEED_TARGET, "rad/s")
            ctrl = ctrl + self._kv_over_kp * qd
        m, d = self.model, self.data
        try:
            if self._opt.timestep != self._timestep:
                check_timestep(m, self._timestep)  # raises SimulationFault naming it
            d.ctrl[:7] = ctrl
            sat = False
            last = self._n_sub - 1
            for i in range(self._n_sub):
                mujoco.mj_step2(m, d)
                if i == last:
                    # with one physics step per tick, the last observation's Jacobian is
                    # the one at the state this step started from
                    J = self._obs.jacobian if self._n_sub == 1 else None
                    self._wrench = self._sensor.update(J)
                else:  # limits between ticks: on the noise-free instantaneous wrench
                    w_sub = self._sensor.estimate(noise=False)
                if not sat:
                    np.abs(d.qfrc_actuator[:7], out=self._abs7)
                    sat = bool((self._abs7 >= self._sat_level).any())
                mujoco.mj_step1(m, d)
                self.guard.check()
                if i != last:
                    self._check_safety(w_sub)
            self._saturated = sat
            self._check_safety(self._wrench)
            t_prev = self._obs.t
            if not d.time > t_prev:  # False for a NaN time too
                raise SimulationFault(
                    f"data.time = {float(d.time)!r} s did not advance over the tick (from "
                    f"{t_prev!r} s; expected +{self.control_dt:g} s): a non-finite or absurd "
                    "data.time; call reset()",
                    t_prev,
                )
        except (SafetyStop, SimulationFault) as exc:
            self.stop_reason, self._latched = exc.reason, type(exc)
            raise
        self._observe()

    def _check_safety(self, w: NDArray[np.float64]) -> None:
        # cheap screening in one vector comparison; SafetyLimits formats the message
        d, s = self.data, self.safety
        x = self._lim_x
        x[:7] = d.qpos[:7]
        np.abs(d.qvel[:7], out=x[7:14])
        x[14:] = d.site_xpos[self._ee]
        w0, w1, w2, w3, w4, w5 = w.tolist()
        f2 = w0 * w0 + w1 * w1 + w2 * w2
        t2 = w3 * w3 + w4 * w4 + w5 * w5
        if (
            f2 > s.max_force**2
            or t2 > s.max_torque**2
            or not (math.isfinite(f2) and math.isfinite(t2))
            or ((x < self._lim_lo) | (x > self._lim_hi)).any()
        ):
            reason = s.violation(wrench=w, q=x[:7], qd=d.qvel[:7], tcp=x[14:])
            if reason is None:
                raise SimulationFault("non-finite wrench estimate", float(d.time))
            raise SafetyStop(reason, float(d.time))

    # ------------------------------------------------------------------ protocol accessors
    def wrench_now(self) -> NDArray[np.float64]:
        """Return the latest tick's wrench (6,) (N, N·m), the observation's (fresh array)."""
        return self._wrench.copy()

    def jacobian_now(self) -> NDArray[np.float64]:
        """Return the latest tick's end-effector Jacobian (6, 7), the observation's (fresh)."""
        return self._obs.jacobian.copy()

    # ------------------------------------------------------------------ helpers
    def ik(self, targets: ArrayLike, q_seed: ArrayLike | None = None) -> NDArray[np.float64]:
        """Joint trajectory reaching end-effector targets (:func:`sim.robots.baxter.dls_ik`).

        Parameters
        ----------
        targets : array of shape (T, 3) or (T, 7)
            Positions (m; the orientation of ``q_seed`` is held) or poses
            ``[x, y, z, qw, qx, qy, qz]``, world frame, at the end-effector site.
        q_seed : array of shape (7,), optional
            Where the first waypoint's solve starts (default ``q_home``).

        Returns
        -------
        ndarray of shape (T, 7)
        """
        seed = self.q_home if q_seed is None else q_seed
        return self._ik.solve_path(targets, seed, q_rest=rest_posture())

    def fk(self, q: ArrayLike) -> NDArray[np.float64]:
        """End-effector pose(s) ``[x, y, z, qw, qx, qy, qz]`` at joint angles ``q``."""
        return self._kin.fk(q)

    def default_push_path(
        self, final_wrist_angle: float = NOMINAL_WRIST_ANGLE, duration: float = 4.0
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return the taught push at this environment's control period: ``(t (T,), q (T, 7))``.

        See :func:`default_push_path`; the joint path is solved every 10 ms and resampled
        with a cubic spline.
        """
        path = default_push_path(final_wrist_angle, duration=duration, ee_height=self._ee_height)
        return path.resample(self.control_dt)

    @property
    def box_pose(self) -> NDArray[np.float64]:
        """Current box pose ``(x, y, yaw)`` (m, rad)."""
        return self._box_pose()

    @property
    def box_target_pose(self) -> NDArray[np.float64]:
        """Box pose at the end of the nominal taught push (m, rad)."""
        return self.target_pose.copy()


def _descends(m: mujoco.MjModel, body: int, root: int) -> bool:
    """Whether ``body`` is ``root`` or below it in the kinematic tree."""
    while body > 0:
        if body == root:
            return True
        body = int(m.body_parentid[body])
    return False
