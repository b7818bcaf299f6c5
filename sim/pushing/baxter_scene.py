"""The Baxter pushing scene: its dimensions, default limits and home posture.

The MuJoCo scene ``models/baxter_push_scene.xml`` (Girgin and Ugur, §III-A: a Baxter arm
pushes a 5 kg box, 8 x 8 cm, 9.5 cm tall, along a curved path on a table). World frame:
floor at z = 0, x forward (away from the robot), z up; Baxter's base frame at z = 0.93 m,
the table top at z = 0.75 m.
"""

from __future__ import annotations

import math
from functools import lru_cache

import mujoco
import numpy as np
from numpy.typing import NDArray

from sim.faults import SafetyLimits
from sim.models import model_path
from sim.robots.baxter import JOINT_LOWER, JOINT_NAMES, JOINT_UPPER, SPEED_LIMITS

__all__ = [
    "BOX_HALF_EXTENTS",
    "BOX_MASS",
    "CONTACT_DISTANCE",
    "EE_HEIGHT",
    "FACE_OFFSET",
    "MU_BOX_TABLE",
    "MU_GRIPPER_BOX",
    "SCENE",
    "TABLE_TOP",
    "TOOL_MASS",
    "box_outline",
    "default_safety_limits",
    "rest_posture",
]

SCENE = "baxter_push_scene.xml"
#: Height of the table top (m).
TABLE_TOP = 0.75
#: Half extents of the box (m): 8 x 8 cm footprint, 9.5 cm tall.
BOX_HALF_EXTENTS = np.array([0.04, 0.04, 0.0475])
#: Mass of the box (kg).
BOX_MASS = 5.0
#: Coulomb friction coefficient box-table.
MU_BOX_TABLE = 0.35
#: Coulomb friction coefficient gripper-box.
MU_GRIPPER_BOX = 1.0
#: Height of the end-effector site above the table while pushing (m): finger tips 1 cm up.
EE_HEIGHT = 0.05
#: Distance from the gripper axis to its pushing face (m).
FACE_OFFSET = 0.01
#: Gripper-box distance below which they count as touching (m).
CONTACT_DISTANCE = 0.001
#: Mass of the hand and gripper below the wrist force/torque sensor (kg).
TOOL_MASS = 0.491
#: Name of the scene's keyframe holding the preferred posture of the pushing IK.
REST_KEY = "push_rest"


@lru_cache(maxsize=1)
def _rest() -> NDArray[np.float64]:
    model = mujoco.MjModel.from_xml_path(str(model_path(SCENE)))
    try:
        key = model.key(REST_KEY)
    except KeyError as exc:  # pragma: no cover - the shipped scene has it
        raise ValueError(f"{SCENE}: no keyframe {REST_KEY!r}") from exc
    q = np.array(key.qpos[:7], dtype=np.float64)
    q[6] = np.nan  # no preference on right_w2 (see the scene's comment)
    return q


def rest_posture() -> NDArray[np.float64]:
    """Return the preferred arm posture of the pushing IK, from the scene's ``push_rest`` keyframe.

    Returns
    -------
    ndarray of shape (7,)
        Joint angles (rad); ``right_w2`` is NaN: no preference, so that turning the gripper
        about its vertical axis is done by ``right_w2`` alone.

    Examples
    --------
    >>> from sim.pushing.baxter_scene import rest_posture
    >>> rest_posture()
    array([ 0.45, -0.45,  0.  ,  1.7 ,  0.  ,  0.6 ,   nan])
    """
    return _rest().copy()


def default_safety_limits() -> SafetyLimits:
    """Return the default protective-stop limits of the Baxter pushing env (a new object).

    150 N, 30 N·m at the end effector, the joint limits widened by 0.02 rad, Baxter's joint
    speed limits, and a workspace box above the table for the end-effector site.

    Examples
    --------
    >>> from sim.pushing.baxter_scene import default_safety_limits
    >>> limits = default_safety_limits()
    >>> print(type(limits).__name__, limits.max_force)
    SafetyLimits 150.0
    """
    margin = 0.02
    return SafetyLimits(
        max_force=150.0,
        max_torque=30.0,
        joint_lower=JOINT_LOWER - margin,
        joint_upper=JOINT_UPPER + margin,
        max_joint_speed=SPEED_LIMITS.copy(),
        workspace_lower=np.array([0.2, -1.0, TABLE_TOP + 0.02]),
        workspace_upper=np.array([1.2, 0.4, TABLE_TOP + 0.8]),
        joint_names=list(JOINT_NAMES),
    )


def limit_vectors(s: SafetyLimits, n: int = 7) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Lower and upper bounds (2 n + 3,) of ``[q (n), |qd| (n), end-effector position (3)]``.

    Infinite where ``s`` sets no limit; one vector comparison screens a state against them.
    ``n`` is the arm's number of joints (Baxter's 7 by default).
    """
    infn = np.full(n, np.inf)
    lo = np.concatenate(
        [
            infn * -1 if s.joint_lower is None else s.joint_lower,
            -infn,
            np.full(3, -np.inf) if s.workspace_lower is None else s.workspace_lower,
        ]
    )
    hi = np.concatenate(
        [
            infn if s.joint_upper is None else s.joint_upper,
            infn if s.max_joint_speed is None else s.max_joint_speed,
            np.full(3, np.inf) if s.workspace_upper is None else s.workspace_upper,
        ]
    )
    return lo, hi


def box_outline(pose: NDArray[np.float64], side: float | None = None) -> NDArray[np.float64]:
    """Return the closed outline of a square box seen from above.

    Parameters
    ----------
    pose : array of shape (3,)
        Box centre and heading ``(x, y, yaw)`` (m, m, rad).
    side : float, optional
        Side length (m); default this scene's 0.08 m.

    Returns
    -------
    ndarray of shape (5, 2)
        The corners (m), the first repeated at the end.

    Examples
    --------
    >>> import numpy as np
    >>> from sim.pushing.baxter_scene import box_outline
    >>> np.round(box_outline(np.array([0.0, 0.0, 0.0]), side=0.2), 3)[:2]  # closed: 5 corners
    array([[-0.1, -0.1],
           [ 0.1, -0.1]])
    """
    c, s = math.cos(pose[2]), math.sin(pose[2])
    h = BOX_HALF_EXTENTS[0] if side is None else 0.5 * side
    corners = np.array([[-h, -h], [h, -h], [h, h], [-h, h], [-h, -h]])
    return pose[:2] + corners @ np.array([[c, s], [-s, c]])
