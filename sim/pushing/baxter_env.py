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

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim.faults import PhysicsGuard, SafetyLimits
from sim.pushing.baxter_arguments import ARG_RANGES
from sim.pushing.baxter_log import PushObservation
from sim.pushing.baxter_path import NOMINAL_WRIST_ANGLE, default_push_path
from sim.pushing.baxter_scene import (
    BOX_HALF_EXTENTS,
    BOX_MASS,
    EE_HEIGHT,
    MU_BOX_TABLE,
    MU_GRIPPER_BOX,
    TABLE_TOP,
    TOOL_MASS,
    box_outline,
    default_safety_limits,
    rest_posture,
)
from sim.pushing.baxter_wrench import BaxterWrenchSensor
from sim.pushing.mujoco_core import MAX_INITIAL_PENETRATION, MujocoPushCore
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
    "MAX_INITIAL_PENETRATION",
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


class BaxterPushingEnv(MujocoPushCore):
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
        opts = self._checked_options(
            misplacement, box_yaw, seed, wrench_source, control_dt, compensation, wrench_noise,
            sensor_tau, placement_noise, yaw_noise, with_box, safety,
        )  # fmt: skip
        self.physics = resolve_physics(physics)
        built = self.physics is not None
        self._ee_height = self.physics.ee_height if built else EE_HEIGHT
        self._store_options(load_scene(self.physics), opts, default_safety_limits)
        m = self.model
        self._bind_model()
        path = default_push_path(ee_height=self._ee_height)
        self.q_home = path.q[0].copy()
        self.default_box_pose = path.box_start.copy()
        self.target_pose = path.box_goal.copy()
        self.guard = PhysicsGuard(m, self.data)
        self._obs: PushObservation | None = None
        self.reset()

    def _bind_model(self) -> None:
        """Build the kinematics and the sensor; look up the scene's ids (:meth:`_bind_scene`)."""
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
        self._bind_scene(
            ee_site="right_ee",
            finger_geom="right_gripper_fingers",
            first_joint=JOINT_NAMES[0],
            effort_limits=EFFORT_LIMITS.copy(),
            lower=JOINT_LOWER,
            upper=JOINT_UPPER,
            table_top=TABLE_TOP,
            box_half_height=BOX_HALF_EXTENTS[2],
        )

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
