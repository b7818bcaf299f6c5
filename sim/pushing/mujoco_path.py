"""The taught push of any arm's pushing scene (Girgin and Ugur, §III-A and §III-G).

The same push as Baxter's (:mod:`sim.pushing.baxter_path`): the end effector pushes the box
forward (+x) along a 25 cm arc that turns 0.8 rad to the left, with a minimum-jerk time
law, the tool pointing down and its pushing face turning with the path, 2 cm behind the
box at the start. It starts where :mod:`sim.pushing.mujoco_scene` puts it (around the end
effector at the arm's home pose) and its joint trajectory is solved by the shared damped
least squares IK (:meth:`sim.ik.DLSInverseKinematics.solve_path`) for that arm, with the
home pose as the preferred posture (no preference on the last joint, which turns the tool
about its axis).

The wrist angle, the task parameter of §III-G, is given in Baxter's units so that one value
means one push on every arm: the final wrist angle ``w`` turns the pushing face by
``0.8 - (w - WRIST_REFERENCE)`` rad over the push, the face turn of Baxter's push whose
``right_w2`` ends at ``w`` (Baxter's face turns with the path when its wrist ends at
:data:`WRIST_REFERENCE`).
"""

from __future__ import annotations

import numpy as np

from sim.ik import DLSInverseKinematics
from sim.pushing.baxter_path import _GAP, _HEADING0, _PUSH_LENGTH, _TURN, _planar_path
from sim.pushing.baxter_scene import BOX_HALF_EXTENTS, EE_HEIGHT, FACE_OFFSET
from sim.pushing.bounds import MAX_DURATION, check_period, check_real
from sim.pushing.path import PushPath
from sim.robots.baxter import yaw_down_quat

__all__ = ["WRIST_REFERENCE", "arm_push_path", "push_ik", "rest_posture"]

#: Baxter's final right_w2 (rad) at which its pushing face turns exactly with the path
#: (measured on ``baxter_path.default_push_path``: the face turns 1.2879 - w rad)
WRIST_REFERENCE = 0.4879

_PATHS: dict[tuple, PushPath] = {}


def rest_posture(desc) -> np.ndarray:
    """Return the pushing IK's preferred posture (n,): the home pose, the last joint free (NaN)."""
    q = np.array(desc.home, dtype=np.float64)
    q[-1] = np.nan
    return q


def push_ik(model, desc) -> DLSInverseKinematics:
    """Return the damped least squares IK of the site ``push_ee`` over the arm's joints."""
    return DLSInverseKinematics.for_joints(
        model, "push_ee", desc.joint_names, lower=desc.lower, upper=desc.upper
    )


def _solve(model, desc, n: int, w: float, start: np.ndarray, height: float) -> PushPath:
    planar, heading, _ = _planar_path(n, w - WRIST_REFERENCE, start)
    poses = np.column_stack([planar[:, :2], np.full(n, height), yaw_down_quat(planar[:, 2])])
    ik = push_ik(model, desc)
    rest = rest_posture(desc)
    try:
        q0 = ik.solve_path(poses[:1], desc.home, q_rest=rest, max_iter=2000)
        q = ik.solve_path(poses, q0[0], q_rest=rest)
    except ValueError as exc:
        raise ValueError(
            f"robot: {desc.name}'s IK cannot follow the taught push from its home pose ({exc})"
        ) from None
    n0 = np.array([np.cos(heading[0]), np.sin(heading[0])])
    n1 = np.array([np.cos(heading[-1]), np.sin(heading[-1])])
    reach = BOX_HALF_EXTENTS[0] + FACE_OFFSET
    return PushPath(
        t=np.zeros(n),  # set by the caller
        planar=planar,
        ee_poses=poses,
        q=q,
        box_start=np.r_[planar[0, :2] + (reach + _GAP) * n0, heading[0] - _HEADING0],
        box_goal=np.r_[planar[-1, :2] + reach * n1, planar[-1, 2] - planar[0, 2]],
        final_wrist_angle=float(w),
        metadata={"push_length_m": _PUSH_LENGTH, "turn_rad": _TURN, "gap_m": _GAP},
    )


def arm_push_path(
    model,
    desc,
    scene,
    final_wrist_angle: float = 0.45,
    duration: float = 4.0,
    dt: float = 0.01,
) -> PushPath:
    """Return an arm's taught curved push, its face turned for a final wrist angle.

    Parameters
    ----------
    model : mujoco.MjModel
        The arm's pushing scene (:func:`sim.pushing.mujoco_scene.push_scene`).
    desc : sim.robots.arms.RobotDescription
    scene : sim.pushing.mujoco_scene.PushScene
    final_wrist_angle : float, default=0.45
        The wrist angle in Baxter's units (rad), within [0.0, 0.9] (see the module notes).
    duration : float, default=4.0
        Duration of the push (s), at most :data:`sim.pushing.bounds.MAX_DURATION`.
    dt : float, default=0.01
        Sampling period of the returned path (s).

    Returns
    -------
    PushPath
        Its ``q`` has shape (T, n) (rad); ``ee_poses`` are the end-effector site's world
        poses ``[x, y, z, qw, qx, qy, qz]``; ``final_wrist_angle`` is the asked angle.

    Raises
    ------
    ValueError
        Naming the argument, or the robot when its IK cannot follow the push.
    """
    w = check_real(final_wrist_angle, "final_wrist_angle", 0.0, 0.9, unit="rad")
    duration = check_period("duration", duration, MAX_DURATION)
    if not (np.isfinite(dt) and 0 < dt <= duration / 10):
        raise ValueError(f"dt: expected 0 < dt <= duration / 10, got {dt}")
    from sim.pushing.mujoco_scene import scene_key

    n = round(duration / dt) + 1
    key = (scene_key(desc), round(w, 9), n)
    path = _PATHS.get(key)
    if path is None:
        height = float(scene.table_top + EE_HEIGHT)
        path = _PATHS[key] = _solve(model, desc, n, w, np.asarray(scene.ee_start), height)
    return PushPath(
        t=np.linspace(0.0, duration, n),
        planar=path.planar.copy(),
        ee_poses=path.ee_poses.copy(),
        q=path.q.copy(),
        box_start=path.box_start.copy(),
        box_goal=path.box_goal.copy(),
        final_wrist_angle=path.final_wrist_angle,
        metadata=dict(path.metadata),
    )
