"""Any 6- or 7-DoF arm pushes the 5 kg box along Baxter's curved path (Girgin and Ugur, §III).

:class:`MujocoPushingEnv` is :class:`~sim.pushing.baxter_env.BaxterPushingEnv`'s experiment on
an arm of your own: a :class:`~sim.robots.arms.RobotDescription` (e.g.
:meth:`RobotDescription.from_mjcf(path, tool=...) <sim.robots.arms.RobotDescription.from_mjcf>`)
beside the table with the box, pushing with the side of a closed-gripper block attached at
its tool frame (:mod:`sim.pushing.mujoco_scene`; the arm's file is never edited), the push
taught along the same arc and solved by the IK for that arm (:mod:`sim.pushing.mujoco_path`).
The stepping, limits, faults, observations and log are Baxter's
(:class:`~sim.pushing.mujoco_core.MujocoPushCore`), the wrench the same joint-torque or
wrist-sensor estimate (:mod:`sim.pushing.baxter_wrench`), so the pushing experiment
(:func:`sim.pushing.experiment.run_pushing_experiment` with ``env="mujoco"`` and
``robot=desc``) and Girgin and Ugur's joint-space coupling run on it unchanged.

Frames: the world frame of Baxter's scene (x forward, away from the arm's base; z up); the
arm is turned about the vertical so that its tool at the home pose lies along +x from its
base. Wrenches ``[Fx, Fy, Fz, Mx, My, Mz]`` in the world frame, moments about the
end-effector site ``push_ee``, exerted by the environment on the end effector; Jacobians
world-frame ``[linear; angular]`` (6, n) at that site.

Measured (2026-12-25, 2 shared cores, 3 runs per condition, seeds 100-102; final box position
error to the target, cm, mean ± std) on two MuJoCo Menagerie files (``franka_emika_panda/
panda_nohand.xml`` and ``universal_robots_ur5e/ur5e.xml``, tool ``attachment_site``, their
home keyframes, the files' own position servos; their meshes were placeholders: every body
has an explicit inertial and only the pushing block collides), with ``asm pushing --env mujoco
--robot FILE --tool attachment_site --jobs 2`` (Girgin and Ugur's ``J^T``, K1 calibrated) and
``... --mapping damped_pinv --K2 1,0,0 --K1 K`` (Fx alone, K = 3x the calibrated gain, the
setting closest to the paper on Baxter):

=====================  ==================  ==================  ===============  ===============
condition              Panda J^T, K1 3.44  UR5e J^T, K1 5.95   Panda pinv 2.16  UR5e pinv 2.21
=====================  ==================  ==================  ===============  ===============
Default-No-Force       0.84 ± 0.09         0.71 ± 0.08         0.84 ± 0.09      0.71 ± 0.08
Default-With-Force     0.50 ± 0.15         0.60 ± 0.15         0.95 ± 0.08      1.05 ± 0.08
Misplaced-No-Force     6.40 ± 1.25         6.26 ± 1.39         6.40 ± 1.25      6.26 ± 1.39
Misplaced-With-Force   14.78 ± 0.42 (3/3   13.26 ± 0.60 (2/3   1.98 ± 1.02      2.64 ± 0.72
                       slipped)            slipped)            (-69 %)          (-58 %)
=====================  ==================  ==================  ===============  ===============

As on Baxter, ``J^T`` turns the table-plane force error into vertical motion and tilt on these
arms and loses the misplaced box; the damped pseudo-inverse on Fx alone brings it within
2-3 cm (at the calibrated gain, K1 0.72 / 0.74: 2.89 ± 1.72 / 3.47 ± 1.31 cm, -55 % /
-45 %). Generalization to the wrist angle C (force RMSE): interpolated GMR 1.31 / 1.15 N,
LWR-RBF 1.27 / 1.12 N, A alone 2.04 / 1.89 N, B alone 1.36 / 1.29 N (Panda / UR5e).

Baxter's own arm file through this environment (``RobotDescription.from_mjcf(model_path(
"baxter_arm.xml"), tool="right_hand", home=<push_rest, right_w2 = 0>)``: this env's block,
table and turned arm, not the shipped scene) gives the shipped
:class:`~sim.pushing.baxter_env.BaxterPushingEnv`'s picture: ``J^T`` at the calibrated K1
0.63 default 0.49 / 0.74, misplaced 6.64 / 6.96 cm without / with coupling (shipped: 0.31 /
0.50, 6.04 / 10.06 with protective stops); the damped pseudo-inverse on Fx at K1 1.73 (3x
calibrated) default 0.46, misplaced 3.42 ± 0.76 cm (shipped, K1 1.84: 0.30, 3.15 ± 1.16).

Examples
--------
>>> from sim.pushing.mujoco_env import MujocoPushingEnv
>>> from sim.robots.arms import RobotDescription
>>> arm = RobotDescription.from_mjcf("panda.xml", tool="attachment_site")  # doctest: +SKIP
>>> env = MujocoPushingEnv(arm)  # doctest: +SKIP
>>> print(env.n_joints, env.control_dt)  # doctest: +SKIP
7 0.001
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim.faults import PhysicsGuard, SafetyLimits
from sim.pushing.baxter_path import NOMINAL_WRIST_ANGLE
from sim.pushing.baxter_scene import BOX_HALF_EXTENTS
from sim.pushing.baxter_wrench import BaxterWrenchSensor
from sim.pushing.mujoco_core import MujocoPushCore
from sim.pushing.mujoco_path import arm_push_path, push_ik, rest_posture
from sim.pushing.mujoco_scene import push_safety_limits, push_scene

__all__ = ["MujocoPushingEnv"]


def _check_robot(robot):
    from sim.robots.arms import RobotDescription

    if not isinstance(robot, RobotDescription):
        raise TypeError(
            "robot: expected a sim.robots.arms.RobotDescription (RobotDescription.from_mjcf("
            f"path, tool=...)), got {robot!r}"
        )
    if robot.n_joints not in (6, 7):
        raise ValueError(f"robot: expected an arm of 6 or 7 joints, got {robot.n_joints}")
    return robot


class MujocoPushingEnv(MujocoPushCore):
    """An arm of your own pushing the 5 kg box on a table, stepped at a fixed control rate.

    Parameters
    ----------
    robot : RobotDescription
        A 6- or 7-joint arm file's description (:meth:`RobotDescription.from_mjcf
        <sim.robots.arms.RobotDescription.from_mjcf>`); passed by value (it pickles).
    misplacement, box_yaw, seed, wrench_source
        As :class:`~sim.pushing.baxter_env.BaxterPushingEnv`.
    control_dt : float, optional
        Control period (s), a whole multiple of the 1 ms physics step, at most 0.1 s;
        default ``1 / robot.control_rate``.
    compensation, wrench_noise, sensor_tau, placement_noise, yaw_noise, with_box
        As :class:`~sim.pushing.baxter_env.BaxterPushingEnv`.
    safety : SafetyLimits, optional
        Default :func:`sim.pushing.mujoco_scene.push_safety_limits`: 150 N, 30 N·m, the
        joint limits (+0.02 rad), the description's joint speed limits and a workspace box
        above the table.

    Attributes
    ----------
    robot : RobotDescription
    n_joints : int
        6 or 7.
    joint_names : tuple of str
    scene : sim.pushing.mujoco_scene.PushScene
        Where the table and the push are.
    q_home : ndarray of shape (n,)
        Start configuration: the first joint configuration of the taught push.
    box_start_pose : ndarray of shape (3,)
        Box start ``(x, y, yaw)`` of the current episode.
    """

    #: Final wrist angle of the taught push (rad, Baxter's units: :mod:`sim.pushing.mujoco_path`)
    nominal_wrist_angle = NOMINAL_WRIST_ANGLE

    def __init__(
        self,
        robot,
        misplacement: float = 0.0,
        box_yaw: float = 0.0,
        seed: int = 0,
        wrench_source: str = "joint_torque",
        control_dt: float | None = None,
        *,
        compensation: str = "gravity",
        wrench_noise: float = 0.2,
        sensor_tau: float = 0.005,
        placement_noise: float = 0.002,
        yaw_noise: float = 0.01,
        with_box: bool = True,
        safety: SafetyLimits | None = None,
    ) -> None:
        self.robot = robot = _check_robot(robot)
        if control_dt is None:
            control_dt = 1.0 / robot.control_rate
        opts = self._checked_options(
            misplacement, box_yaw, seed, wrench_source, control_dt, compensation, wrench_noise,
            sensor_tau, placement_noise, yaw_noise, with_box, safety,
        )  # fmt: skip
        self.n_joints = robot.n_joints
        self.joint_names = tuple(robot.joint_names)
        self.physics = None
        model, self.scene = push_scene(robot)
        self._store_options(model, opts, lambda: push_safety_limits(robot, self.scene))
        m = self.model
        self._ik = push_ik(m, robot)
        self._sensor = BaxterWrenchSensor(
            m,
            self.data,
            self.wrench_source,
            self.compensation,
            self.wrench_noise,
            self.sensor_tau,
            self.control_dt,
            self._rng,
            self.scene.tool_mass,
            n_joints=self.n_joints,
            names=("push_ft_sensor", "push_ee", "push_tool", "push_ft_force", "push_ft_torque"),
        )
        self._bind_scene(
            ee_site="push_ee",
            finger_geom="push_fingers",
            first_joint=self.joint_names[0],
            effort_limits=np.asarray(robot.max_torque, dtype=np.float64),
            lower=np.asarray(robot.lower, dtype=np.float64),
            upper=np.asarray(robot.upper, dtype=np.float64),
            table_top=self.scene.table_top,
            box_half_height=BOX_HALF_EXTENTS[2],
        )
        path = arm_push_path(m, robot, self.scene)
        self.q_home = path.q[0].copy()
        self.default_box_pose = path.box_start.copy()
        self.target_pose = path.box_goal.copy()
        self.guard = PhysicsGuard(m, self.data)
        self._obs = None
        self.reset()

    def ik(self, targets: ArrayLike, q_seed: ArrayLike | None = None) -> NDArray[np.float64]:
        """Joint trajectory reaching end-effector targets (the arm's damped least squares IK).

        Parameters
        ----------
        targets : array of shape (T, 3) or (T, 7)
            Positions (m; the orientation of ``q_seed`` is held) or poses
            ``[x, y, z, qw, qx, qy, qz]``, world frame, at the end-effector site.
        q_seed : array of shape (n,), optional
            Where the first waypoint's solve starts (default ``q_home``).

        Returns
        -------
        ndarray of shape (T, n)
        """
        seed = self.q_home if q_seed is None else q_seed
        return self._ik.solve_path(targets, seed, q_rest=rest_posture(self.robot))

    def fk(self, q: ArrayLike) -> NDArray[np.float64]:
        """Return the end-effector pose(s) ``[x, y, z, qw, qx, qy, qz]`` at joints ``q`` (n,)."""
        return self._ik.fk(q)

    def default_push_path(
        self, final_wrist_angle: float = NOMINAL_WRIST_ANGLE, duration: float = 4.0
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return the taught push at this environment's control period: ``(t (T,), q (T, n))``.

        See :func:`sim.pushing.mujoco_path.arm_push_path`; the joint path is solved every
        10 ms and resampled with a cubic spline.
        """
        path = arm_push_path(self.model, self.robot, self.scene, final_wrist_angle, duration)
        return path.resample(self.control_dt)
