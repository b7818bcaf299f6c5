"""The taught push of the Baxter pushing scene (Girgin and Ugur, §III-A and §III-G).

The end effector pushes the box forward (+x, away from the robot) along an arc in the table
plane, the gripper pointing down, its pushing face turning with the path; the joint
trajectory is solved by damped least squares (:meth:`sim.ik.DLSInverseKinematics.solve_path`)
with the scene's ``push_rest`` keyframe as the preferred posture.
"""

from __future__ import annotations

from functools import lru_cache

import mujoco
import numpy as np
from numpy.typing import NDArray

from sim.ik import DLSInverseKinematics
from sim.models import model_path
from sim.pushing.baxter_scene import (
    BOX_HALF_EXTENTS,
    EE_HEIGHT,
    FACE_OFFSET,
    SCENE,
    TABLE_TOP,
    rest_posture,
)
from sim.pushing.bounds import MAX_DURATION, check_period, check_real
from sim.pushing.path import PushPath, min_jerk
from sim.robots.baxter import dls_ik, yaw_down_quat

__all__ = ["NOMINAL_WRIST_ANGLE", "default_push_path"]

# Geometry of the taught push (all in the table plane, world frame).
_EE_START = np.array([0.50, -0.55])  # end-effector start (m)
_HEADING0 = 0.0  # initial push direction: +x, away from the robot (the frontal direction)
_PUSH_LENGTH = 0.25  # arc length travelled by the end effector (m)
_TURN = 0.8  # total change of the push direction (rad), counter-clockwise: curving left
_GAP = 0.02  # initial gap between the pushing face and the box (m)
#: Final wrist angle (right_w2) of the taught push, rad (Pos. C of Girgin and Ugur, §III-G).
NOMINAL_WRIST_ANGLE = 0.45


def _planar_path(
    n: int, yaw_offset: float, start: NDArray[np.float64] = _EE_START
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Arc of the end effector, its gripper yaw and the push directions (progress ``n``).

    ``start`` is the end effector's start in the table plane (m; Baxter's by default).
    """
    s = min_jerk(np.linspace(0.0, 1.0, n))
    ell = _PUSH_LENGTH * s
    heading = _HEADING0 + _TURN * s
    radius = _PUSH_LENGTH / _TURN
    x = start[0] + radius * (np.sin(heading) - np.sin(_HEADING0))
    y = start[1] - radius * (np.cos(heading) - np.cos(_HEADING0))
    if abs(_TURN) < 1e-9:  # straight push (not used by default)
        x = start[0] + ell * np.cos(_HEADING0)
        y = start[1] + ell * np.sin(_HEADING0)
    # the gripper's x axis is the push direction rotated by +pi/2, so that its y axis (the
    # pushing face's normal: with the tool pointing down, hand y = yaw - pi/2) is the push
    # direction;
    # raising right_w2 turns the gripper clockwise seen from above (its axis points down),
    # so the wrist offset enters the yaw with a minus sign and grows smoothly along the path
    yaw = heading + 0.5 * np.pi - yaw_offset * s
    return np.column_stack([x, y, yaw]), heading, s


@lru_cache(maxsize=1)
def _kinematics() -> DLSInverseKinematics:
    model = mujoco.MjModel.from_xml_path(str(model_path(SCENE)))
    return dls_ik(model)


def _solve_path(
    planar: NDArray[np.float64], ee_height: float = EE_HEIGHT
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    kin = _kinematics()
    rest = rest_posture()
    poses = np.column_stack(
        [planar[:, :2], np.full(len(planar), TABLE_TOP + ee_height), yaw_down_quat(planar[:, 2])]
    )
    q0 = kin.solve_path(poses[:1], np.nan_to_num(rest), q_rest=rest, max_iter=2000)
    q = kin.solve_path(poses, q0[0], q_rest=rest)
    return poses, q


@lru_cache(maxsize=16)
def _cached_path(
    final_wrist_angle: float, n: int, ee_height: float = EE_HEIGHT
) -> tuple[NDArray[np.float64], ...]:
    offset = 0.0
    for _ in range(4):
        planar, heading, _ = _planar_path(n, offset)
        poses, q = _solve_path(planar, ee_height)
        miss = final_wrist_angle - q[-1, 6]
        if abs(miss) < 1e-4:
            break
        offset += miss
    return planar, heading, poses, q


def default_push_path(
    final_wrist_angle: float = NOMINAL_WRIST_ANGLE,
    duration: float = 4.0,
    dt: float = 0.01,
    *,
    ee_height: float = EE_HEIGHT,
) -> PushPath:
    """Return the taught curved push of the box, ending at a chosen wrist angle.

    The end effector starts 2 cm behind the box (the pushing face towards it), pushes it
    forward (+x, away from the robot) along an arc of 25 cm that turns 1.2 rad to the left
    (radius 0.21 m), with a minimum-jerk time law, the gripper pointing down and its face
    turning with the path. The final wrist angle (``right_w2``) is set by turning the
    gripper about its vertical axis progressively along the path (Girgin and Ugur, §III-G,
    vary the final wrist orientation: 0.7 rad (A), 0.2 rad (B), 0.45 rad (C, the taught
    push)).

    Parameters
    ----------
    final_wrist_angle : float, default=0.45
        ``right_w2`` at the end of the push (rad), within [0.0, 0.9].
    duration : float, default=4.0
        Duration of the push (s), at most :data:`sim.pushing.bounds.MAX_DURATION`.
    dt : float, default=0.01
        Sampling period of the returned path (s).
    ee_height : float, default=0.05
        Height of the end-effector site above the table (m), in [0.03, 0.15]; the default
        puts the finger tips 1 cm above it (the as-built gripper:
        :attr:`sim.pushing.series_elastic.AsBuilt.ee_height`).

    Returns
    -------
    PushPath
    """
    final_wrist_angle = check_real(final_wrist_angle, "final_wrist_angle", 0.0, 0.9, unit="rad")
    duration = check_period("duration", duration, MAX_DURATION)
    if not (np.isfinite(dt) and 0 < dt <= duration / 10):
        raise ValueError(f"dt: expected 0 < dt <= duration / 10, got {dt}")
    if not (np.isfinite(ee_height) and 0.03 <= ee_height <= 0.15):
        raise ValueError(f"ee_height: expected a height in [0.03, 0.15] m, got {ee_height!r}")
    n = round(duration / dt) + 1
    planar, heading, poses, q = _cached_path(
        round(final_wrist_angle, 9), n, round(float(ee_height), 9)
    )
    n0 = np.array([np.cos(heading[0]), np.sin(heading[0])])
    n1 = np.array([np.cos(heading[-1]), np.sin(heading[-1])])
    reach = BOX_HALF_EXTENTS[0] + FACE_OFFSET
    box_start = np.r_[planar[0, :2] + (reach + _GAP) * n0, heading[0] - _HEADING0]
    box_goal = np.r_[planar[-1, :2] + reach * n1, planar[-1, 2] - planar[0, 2]]
    return PushPath(
        t=np.linspace(0.0, duration, n),
        planar=planar.copy(),
        ee_poses=poses.copy(),
        q=q.copy(),
        box_start=box_start,
        box_goal=box_goal,
        final_wrist_angle=float(q[-1, 6]),
        metadata={"push_length_m": _PUSH_LENGTH, "turn_rad": _TURN, "gap_m": _GAP},
    )
