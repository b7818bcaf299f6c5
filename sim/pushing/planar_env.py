"""Planar pushing in pymunk: the pushing task of Girgin and Ugur (§III) seen from above.

A three-joint planar arm (shoulder, elbow, wrist; all axes vertical,
:class:`~sim.pushing.planar_arm.PlanarArm`) carries a closed gripper that pushes a 5 kg box
(8 × 8 cm footprint) across a table with its side (:mod:`sim.pushing.planar_scene`). The arm
is position controlled and stiff, like a robot in joint position mode: each control tick a
joint servo turns the commanded joint target (and optional feed-forward velocity) into a
joint velocity (saturated at the joint speed limits) and the joints integrate it. The gripper
hangs on the arm's flange through a stiff spring-damper (3 kN/m, 30 N·m/rad, damping ratio
0.7), standing for Baxter's series-elastic compliance; its wrench is read from that spring
like a wrist force/torque sensor, filtered (5 ms) and noisy (0.2 N)
(:mod:`sim.pushing.planar_sensor`). ``wrist_stiffness=None`` makes the gripper a rigid
kinematic body, its wrench read from the contact impulses (impacts give force spikes of
hundreds of newtons there).

Faults, protective stops and bounds
-----------------------------------
- A non-finite state, a box faster than 3 m/s or a gripper-box penetration above 5 mm raise
  :class:`sim.faults.SimulationFault`; a contact force above 120 N, a joint outside its
  limits or a following error above 0.3 rad raise :class:`sim.faults.SafetyStop`, each with
  the reason and the time. Either latches :attr:`PlanarPushingEnv.stop_reason`: every
  further step raises the same exception type until :meth:`PlanarPushingEnv.reset`
  (:mod:`sim.protocol`).
- The force limit is checked at every physics sub-step (the spring or contact force between,
  the filtered reading at the last); the joints move on a straight line within a tick, so
  their limits are checked at its end, and the servo never exceeds the speed limits.
- The arguments' bounds (:mod:`sim.pushing.planar_arguments`): each error (``TypeError`` or
  ``ValueError``) names the argument. A non-finite or absurd joint target
  (:mod:`sim.pushing.bounds`) is a :class:`ValueError` that leaves the environment as it
  was.
- The clock: ``control_dt`` and ``substeps`` (the physics timestep ``control_dt /
  substeps``) are read-only after construction
  (:class:`~sim.pushing.planar_arguments.PlanarClock`), and a tick that does not advance the
  time raises a latched :class:`sim.faults.SimulationFault`, so a loop waiting on ``t``
  cannot hang.
- :meth:`PlanarPushingEnv.reset` does not raise for a gripper that starts inside the box
  (more than 1 mm): it sets ``stop_reason``, the observation's ``stop_reason`` names the
  overlap, and the next step is refused with :class:`~sim.faults.SafetyStop`.

Frames and units
----------------
World frame = robot base frame seen from above: ``x`` frontal (away from the robot), ``y`` to
the robot's left, yaw counter-clockwise. Metres, radians, seconds, newtons. The end-effector
frame sits at the centre of the gripper's pushing face, its ``x`` axis the face normal (the
pushing direction): ``ee_pose = (x, y, phi)``, ``phi = q1 + q2 + q3 + hand_offset``. The
wrench ``[Fx, Fy, Mz]`` is what the box exerts on the gripper, world frame, the moment about
the end-effector point; the Jacobian has the matching rows ``[vx, vy, wz]``, so ``J.T @
wrench`` are the joint torques the contact causes, and :class:`asm.coupling.ForceCoupling`
uses both directly. Table friction and the gripper: :mod:`sim.pushing.planar_scene`.

Where each physical value comes from (issue 19, item 3): :data:`VALUE_SOURCES` lists every
friction, spring and noise value of the defaults with its source, or "assumption";
:data:`SWEEP_RANGES` the range a sensitivity study should vary each assumption over (the
table: :mod:`sim.pushing.planar_arguments`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim.faults import SafetyStop, SimulationFault
from sim.pushing.bounds import (
    MAX_JOINT_SPEED_TARGET,
    MAX_JOINT_TARGET,
    check_seed,
    joint_targets3,
    reseed,
)
from sim.pushing.path import PushPath
from sim.pushing.planar_arguments import (
    ARG_RANGES,
    MAX_WRIST_OMEGA_H,
    MAX_WRIST_STIFFNESS,
    SWEEP_RANGES,
    VALUE_SOURCES,
    PlanarClock,
    check_home_and_limits,
    check_planar_args,
)
from sim.pushing.planar_arm import PlanarArm
from sim.pushing.planar_log import PlanarEpisodeLog, PlanarObservation
from sim.pushing.planar_path import (
    NOMINAL_BOX_POSE,
    default_push_path,
    nominal_box_target,
    tangent_final_wrist_angle,
)
from sim.pushing.planar_scene import GRAVITY, PlanarScene
from sim.pushing.planar_sensor import PlanarWristSensor

__all__ = [
    "ARG_RANGES",
    "GRAVITY",
    "MAX_WRIST_OMEGA_H",
    "MAX_WRIST_STIFFNESS",
    "NOMINAL_BOX_POSE",
    "SWEEP_RANGES",
    "VALUE_SOURCES",
    "PlanarArm",
    "PlanarObservation",
    "PlanarPushingEnv",
    "PushPath",
    "default_push_path",
    "nominal_box_target",
    "tangent_final_wrist_angle",
]

#: Gripper-box overlap at reset regarded as a violation (m).
MAX_INITIAL_PENETRATION = 0.001

#: Arguments of the constructor that check_planar_args does not check (checked apart).
_NOT_CHECKED = frozenset({"self", "seed", "arm", "q_home"})


class PlanarPushingEnv(PlanarClock, PlanarEpisodeLog):
    """A planar arm pushing a box across a table (pymunk), seeded, with safety limits.

    Parameters
    ----------
    misplacement : float, default=0.0
        How much further from the robot (along +x, the frontal direction) the box is placed
        than in the taught scene (m). Girgin and Ugur's "misplaced" condition is 0.05.
    box_yaw : float, default=0.0
        Extra yaw of the box at placement (rad).
    seed : int, default=0
        Seeds the placement noise and the sensor noise.
    control_dt : float, default=0.001
        Control period (s), at most 0.1 s; physics runs ``substeps`` steps per tick, each at
        most 2 ms.
    placement_noise : float, default=0.002
        Standard deviation of the box placement in x and y (m), drawn at each reset.
    yaw_noise : float, default=0.01
        Standard deviation of the box yaw at placement (rad).
    wrench_noise : float, default=0.2
        Standard deviation of white sensor noise on Fx, Fy (N) and, scaled by 0.02 m, on Mz.
    sensor_tau : float, default=0.005
        Time constant of the sensor's low-pass filter (s), at most 1 s; 0 disables it.
    box_mass, box_side : float
        5 kg and 0.08 m (Girgin and Ugur, §III-A).
    mu_table, mu_contact : float, default=0.3, 0.5
        Box-table and gripper-box friction coefficients.
    gripper_width, gripper_depth : float
        Pushing face width 0.04 m (the closed gripper's side), depth 0.02 m.
    support : {"points", "center"}, default="points"
        Table-friction model (see the module notes).
    substeps : int, default=1
        Physics steps per control tick, in [1, 1000].
    iterations : int, default=10
        pymunk solver iterations, in [1, 1000].
    servo_gain : float, default=200.0
        Joint servo position gain (1/s): ``qd = qd_target + servo_gain * (q_target - q)``,
        saturated at the joint speed limits (actuator saturation; flagged in the observation).
    max_force : float, default=120.0
        Protective stop threshold on the contact force magnitude (N).
    max_tracking_error : float, default=0.3
        Protective stop threshold on ``|q_target - q|`` per joint (rad), the following error
        fault of a position-controlled robot.
    max_penetration : float, default=0.005
        Gripper-box penetration regarded as a physics blow-up (m).
    max_box_speed : float, default=3.0
        Box speed regarded as a physics blow-up (m/s).
    wrist_stiffness : (float, float) or None, default=(3000.0, 30.0)
        Translational (N/m) and rotational (N·m/rad) stiffness between the arm's flange and
        the gripper, standing for the series-elastic compliance of Baxter's joints; the
        gripper is then a dynamic body (``gripper_mass``, ``gripper_inertia``) on a spring
        with damping ratio 0.7, and the wrench is read from the spring like a wrist
        force/torque sensor. ``None``: a rigid, kinematic gripper whose wrench comes from the
        contact impulses (impacts then give force spikes of hundreds of newtons).
    gripper_mass : float, default=0.5
        Mass of the compliant gripper (kg).
    gripper_inertia : float, default=2e-3
        Moment of inertia of the compliant gripper about the pushing-face centre (kg·m²).
    arm : PlanarArm, optional
        Arm kinematics and limits.
    q_home : array-like of shape (3,), optional
        Start joints; default: the first sample of :func:`default_push_path`.

    Examples
    --------
    >>> from sim.pushing.planar_env import PlanarPushingEnv
    >>> env = PlanarPushingEnv(misplacement=0.02, seed=0)  # the box 2 cm off its taught place
    >>> obs = env.reset()
    >>> for _ in range(100):  # 0.1 s holding the start posture
    ...     obs = env.step(obs.q)
    >>> print(round(obs.t, 3), env.control_dt, env.stop_reason)
    0.1 0.001 None
    """

    n_joints = 3
    joint_names = ("shoulder", "elbow", "wrist")
    wrench_names = ("Fx", "Fy", "Mz")

    def __init__(
        self,
        misplacement: float = 0.0,
        box_yaw: float = 0.0,
        seed: int = 0,
        control_dt: float = 0.001,
        *,
        placement_noise: float = 0.002,
        yaw_noise: float = 0.01,
        wrench_noise: float = 0.2,
        sensor_tau: float = 0.005,
        box_mass: float = 5.0,
        box_side: float = 0.08,
        mu_table: float = 0.3,
        mu_contact: float = 0.5,
        gripper_width: float = 0.04,
        gripper_depth: float = 0.02,
        support: str = "points",
        substeps: int = 1,
        iterations: int = 10,
        servo_gain: float = 200.0,
        max_force: float = 120.0,
        max_tracking_error: float = 0.3,
        max_penetration: float = 0.005,
        max_box_speed: float = 3.0,
        wrist_stiffness: tuple[float, float] | None = (3000.0, 30.0),
        gripper_mass: float = 0.5,
        gripper_inertia: float = 2e-3,
        arm: PlanarArm | None = None,
        q_home: ArrayLike | None = None,
    ) -> None:
        a = check_planar_args(**{k: v for k, v in locals().items() if k not in _NOT_CHECKED})
        self.misplacement = a["misplacement"]
        self.box_yaw = a["box_yaw"]
        self.seed = check_seed(seed)
        self._dt = a["control_dt"]  # the clock: read-only (see control_dt)
        self._substeps = a["substeps"]
        self.placement_noise = a["placement_noise"]
        self.yaw_noise = a["yaw_noise"]
        self.wrench_noise = a["wrench_noise"]
        self.sensor_tau = a["sensor_tau"]
        self.box_mass = a["box_mass"]
        self.box_side = a["box_side"]
        self.mu_table = a["mu_table"]
        self.mu_contact = a["mu_contact"]
        self.gripper_width = a["gripper_width"]
        self.gripper_depth = a["gripper_depth"]
        self.support = a["support"]
        self.iterations = a["iterations"]
        self.servo_gain = a["servo_gain"]
        self.max_tracking_error = a["max_tracking_error"]
        self.max_penetration = a["max_penetration"]
        self.max_box_speed = a["max_box_speed"]
        self.wrist_stiffness = wrist_stiffness = a["wrist_stiffness"]
        self.gripper_mass = a["gripper_mass"]
        self.gripper_inertia = a["gripper_inertia"]
        max_force = a["max_force"]
        if arm is not None and not isinstance(arm, PlanarArm):
            raise TypeError(f"arm: expected a PlanarArm or None, got {arm!r}")
        self.arm = arm or PlanarArm()
        self.q_home, self.safety = check_home_and_limits(
            self.arm, q_home, max_force, self.joint_names
        )
        self._max_speed = tuple(float(v) for v in self.arm.max_speed)
        self._rng = np.random.default_rng(self.seed)
        self._scene: PlanarScene | None = None
        # with the compliant wrist the penetration check probes the contact every 10 ticks
        self._probe_every = 10
        self.box_start_pose = np.array(NOMINAL_BOX_POSE)
        self._rows: list[tuple[float, ...]] = []
        self._rows_cache: NDArray[np.float64] | None = None
        self.stop_reason: str | None = None

    # ---------------------------------------------------------------- API
    def reset(self, q0: ArrayLike | None = None, *, seed: int | None = None) -> PlanarObservation:
        """Place the box (nominal + misplacement + seeded noise) and the arm at ``q0``.

        Parameters
        ----------
        q0 : array-like of shape (3,), optional
            Start joint angles (rad); default ``q_home``.
        seed : int, optional
            Reseed first: the episode is then the first of a new environment with this seed.

        Returns
        -------
        PlanarObservation
            Its ``stop_reason`` (and :attr:`stop_reason`) names a gripper-box overlap of
            the initial state (see the module notes), else None.
        """
        if q0 is None:
            q = self.q_home.copy()
        else:
            q = np.array(joint_targets3(q0, "q0", MAX_JOINT_TARGET, "joint angles (rad)"))
        reason = self.safety.violation(q=q)
        if reason is not None:
            raise ValueError(f"q0: {reason}")
        reseed(self._rng, seed)
        x0, y0, yaw0 = NOMINAL_BOX_POSE
        noise = self._rng.normal(size=3) * (
            self.placement_noise,
            self.placement_noise,
            self.yaw_noise,
        )
        self.box_start_pose = np.array(
            [x0 + self.misplacement + noise[0], y0 + noise[1], yaw0 + self.box_yaw + noise[2]]
        )
        self._scene = PlanarScene(self, self.box_start_pose, self.arm.fk_fast(*q))
        self._fk = (self.arm.fk_fast, self.arm.fk_jac)
        self._q = [float(v) for v in q]
        self._qd = [0.0, 0.0, 0.0]
        self._t = 0.0
        self._tick = 0
        self._sensor = PlanarWristSensor(
            self.wrench_noise, self.sensor_tau, self.control_dt, self._rng
        )
        self._wf = self._sensor.wf  # the filtered wrench (updated in place)
        self._kin = self.arm.fk_jac(*self._q)
        self._contact = self._saturated = False
        self._rows = []
        self._rows_cache = None
        pen = self._scene.penetration()
        self.stop_reason, self._latched = None, SafetyStop
        if pen > MAX_INITIAL_PENETRATION:
            self.stop_reason = (
                f"initial state: the gripper overlaps the box by {pen * 1e3:.1f} mm "
                f"(more than {MAX_INITIAL_PENETRATION * 1e3:g} mm)"
            )
        obs = self._observe(False, False)
        self._record(obs)
        return obs

    def step(self, q_target: ArrayLike, qd_target: ArrayLike | None = None) -> PlanarObservation:
        """Advance one control tick with the joint servo tracking ``q_target``.

        Parameters
        ----------
        q_target : array-like of shape (3,)
            Commanded joint angles (rad), finite, ``|q| <= MAX_JOINT_TARGET``.
        qd_target : array-like of shape (3,), optional
            Feed-forward joint velocities (rad/s), finite, ``|qd| <= MAX_JOINT_SPEED_TARGET``.

        Raises
        ------
        ValueError
            If a command is not 3 finite numbers within the bounds; nothing was changed.
        RuntimeError
            Before the first :meth:`reset`.
        SafetyStop
            Force threshold, joint limit or following error exceeded; or the episode is
            stopped (a stop, or a violating reset) and was not reset.
        SimulationFault
            Non-finite state, excessive penetration or a box speed blow-up; or such a fault
            is latched.
        """
        self.step_fast(q_target, qd_target)
        return self._observe(self._contact, self._saturated)

    def step_fast(self, q_target: ArrayLike, qd_target: ArrayLike | None = None) -> None:
        """:meth:`step` without building the observation (the control-loop fast path).

        Same checks, physics and log as :meth:`step`; :meth:`wrench_now`,
        :meth:`jacobian_now` and :meth:`history` read the new state (:mod:`sim.protocol`).
        """
        if self._scene is None:
            raise RuntimeError("step: call reset() first")
        if self.stop_reason is not None:
            raise self._latched(
                f"the episode stopped ({self.stop_reason}); call reset() before stepping",
                self._t,
            )
        t0, t1, t2 = joint_targets3(q_target, "q_target", MAX_JOINT_TARGET, "joint angles (rad)")
        if qd_target is None:
            d0 = d1 = d2 = 0.0
        else:
            d0, d1, d2 = joint_targets3(
                qd_target, "qd_target", MAX_JOINT_SPEED_TARGET, "joint velocities (rad/s)"
            )
        try:
            self._tick_physics(t0, t1, t2, d0, d1, d2)
        except (SafetyStop, SimulationFault) as exc:
            self.stop_reason, self._latched = exc.reason, type(exc)
            raise

    def _tick_physics(self, t0: float, t1: float, t2: float, d0: float, d1: float, d2: float):
        q = self._q
        dt = self._dt
        kp = self.servo_gain
        t_now = self._t
        saturated = False
        max_err = self.max_tracking_error
        q0, q1, q2 = q
        e0, e1, e2 = t0 - q0, t1 - q1, t2 - q2
        if abs(e0) > max_err or abs(e1) > max_err or abs(e2) > max_err:
            for i, e in enumerate((e0, e1, e2)):
                if abs(e) > max_err:
                    raise SafetyStop(
                        f"{self.joint_names[i]} following error {abs(e):.3f} rad exceeds "
                        f"{max_err:.3f} rad",
                        t_now,
                    )
        # joint servo, saturated at the speed limits
        vmax0, vmax1, vmax2 = self._max_speed
        qd0 = d0 + kp * e0
        if qd0 > vmax0:
            qd0, saturated = vmax0, True
        elif qd0 < -vmax0:
            qd0, saturated = -vmax0, True
        qd1 = d1 + kp * e1
        if qd1 > vmax1:
            qd1, saturated = vmax1, True
        elif qd1 < -vmax1:
            qd1, saturated = -vmax1, True
        qd2 = d2 + kp * e2
        if qd2 > vmax2:
            qd2, saturated = vmax2, True
        elif qd2 < -vmax2:
            qd2, saturated = -vmax2, True
        scene = self._scene
        self._tick += 1
        probe = scene.compliant is False or self._tick % self._probe_every == 0
        impulse_x, impulse_y, moment, penetration, kin = scene.advance(
            self._fk,
            (q0, q1, q2),
            (qd0, qd1, qd2),
            dt,
            self._substeps,
            self._kin[:3],
            probe,
            self.safety.max_force,
            t_now,
        )
        t_new = t_now + dt
        if not t_new > t_now:  # False for a NaN or infinite time too
            raise SimulationFault(
                f"time {t_now!r} s did not advance over the tick (expected +{dt:g} s): a "
                "non-finite or absurd clock; call reset()",
                t_now,
            )
        q = [q0 + qd0 * dt, q1 + qd1 * dt, q2 + qd2 * dt]
        # the last sub-step's kinematics are those of the new joints when dt * n / n == dt
        self._kin = kin if kin is not None else self.arm.fk_jac(q[0], q[1], q[2])
        self._q, self._qd = q, [qd0, qd1, qd2]
        self._t = t_new
        contact = scene.n_contacts > 0
        self._contact = contact
        self._saturated = saturated
        self._sensor.update(impulse_x / dt, impulse_y / dt, moment / dt)
        self._check_and_record(penetration, t_new, contact)

    def _check_and_record(self, penetration: float, t_new: float, contact: bool) -> None:
        """Finiteness, blow-up and safety checks of the new state, then its log row."""
        scene = self._scene
        bpx, bpy, ba, bvx, bvy = scene.box_state()
        q, wf = self._q, self._wf
        # x * 0.0 is 0 for a finite x and nan for inf or nan
        if (
            bpx * 0.0
            + bpy * 0.0
            + ba * 0.0
            + bvx * 0.0
            + bvy * 0.0
            + q[0] * 0.0
            + q[1] * 0.0
            + q[2] * 0.0
            + wf[0] * 0.0
            + wf[1] * 0.0
            + wf[2] * 0.0
        ) != 0.0:
            raise SimulationFault("non-finite box, arm or wrench state", t_new)
        lo, hi = self.arm.joint_lower, self.arm.joint_upper
        q0, q1, q2 = q
        if (
            math.hypot(bvx, bvy) > self.max_box_speed
            or penetration > self.max_penetration
            or math.hypot(wf[0], wf[1]) > self.safety.max_force
            or not (lo[0] <= q0 <= hi[0] and lo[1] <= q1 <= hi[1] and lo[2] <= q2 <= hi[2])
        ):
            self._check(penetration, bvx, bvy)  # raises with the reason
        gx, gy, ga = scene.grip_pose()
        self._rows.append(
            (t_new, q0, q1, q2, wf[0], wf[1], wf[2], bpx, bpy, ba, gx, gy, ga, contact)
        )

    def _check(self, penetration: float, bvx: float, bvy: float) -> None:
        """Box speed, penetration, force and joint-limit checks (finiteness: in the tick)."""
        t = self._t
        speed = math.hypot(bvx, bvy)
        if speed > self.max_box_speed:
            raise SimulationFault(
                f"box speed {speed:.3g} m/s exceeds {self.max_box_speed:g} m/s (physics blow-up)",
                t,
            )
        if penetration > self.max_penetration:
            raise SimulationFault(
                f"gripper-box penetration {penetration * 1e3:.2f} mm exceeds "
                f"{self.max_penetration * 1e3:.2f} mm",
                t,
            )
        reason = self.safety.violation(wrench=self._wf[:2], q=np.array(self._q))
        if reason is not None:
            raise SafetyStop(reason, t)

    def _observe(self, contact: bool, saturated: bool) -> PlanarObservation:
        box = self._scene.box
        grip = self._scene.grip
        bp = box.position
        gp = grip.position
        return PlanarObservation(
            t=self._t,
            q=np.array(self._q),
            qd=np.array(self._qd),
            ee_pose=np.array((gp.x, gp.y, grip.angle)),
            wrench=np.array(self._wf),
            jacobian=self.jacobian_now(),
            box_pose=np.array((bp.x, bp.y, box.angle)),
            contact=contact,
            stop_reason=self.stop_reason,
            saturated=saturated,
        )

    def _record(self, o: PlanarObservation) -> None:
        q, w, b, e = o.q, o.wrench, o.box_pose, o.ee_pose
        self._rows.append((o.t, *q, *w, *b, *e, o.contact))

    # ---------------------------------------------------------------- accessors
    def wrench_now(self) -> NDArray[np.float64]:
        """Return the filtered wrench ``[Fx, Fy, Mz]`` (3,) of the latest tick (fresh array)."""
        return np.array(self._wf)

    def jacobian_now(self) -> NDArray[np.float64]:
        """Return the Jacobian (3, 3) of the current joints (fresh, as in the observation)."""
        x, y, _, s23, s3, c23, c3 = self._kin
        return np.array((-y, -s23, -s3, x, c23, c3, 1.0, 1.0, 1.0)).reshape(3, 3)

    @property
    def box_pose(self) -> NDArray[np.float64]:
        """Current box pose ``(x, y, yaw)`` (m, rad)."""
        if self._scene is None:
            raise RuntimeError("box_pose: call reset() first")
        b = self._scene.box
        return np.array([b.position.x, b.position.y, b.angle])

    @property
    def box_target_pose(self) -> NDArray[np.float64]:
        """Box pose at the end of the nominal taught push (m, rad)."""
        return nominal_box_target()

    def fk(self, q: ArrayLike) -> NDArray[np.float64]:
        """End-effector pose ``(x, y, phi)`` of joints ``q``."""
        return self.arm.fk(q)

    def ik(self, pose: ArrayLike, **kw: Any) -> NDArray[np.float64]:
        """Joint trajectory (T, 3) for end-effector poses (T, 3) (see :meth:`PlanarArm.ik`)."""
        return self.arm.ik(pose, **kw)

    def default_push_path(
        self, final_wrist_angle: float = 0.7, duration: float = 4.0
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return the taught push of this arm ``(t, q)`` (see :func:`default_push_path`)."""
        return tuple(
            default_push_path(
                final_wrist_angle, duration=duration, control_dt=self.control_dt, arm=self.arm
            )
        )

    def remove_box(self) -> None:
        """Take the box off the table (the free-motion run of Girgin and Ugur, §III-B)."""
        if self._scene is None:
            raise RuntimeError("remove_box: call reset() first")
        self._scene.remove_box()
