"""The taught curved push of the planar pushing env (Girgin and Ugur, §III-A, §III-G).

The gripper starts behind the nominal box, closes the gap and pushes the box frontally
(+x, away from the robot), its path curving left along an arc; the wrist offset sets the
final wrist angle. All poses in the world frame seen from above (m, rad).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from sim.pushing.bounds import MAX_CONTROL_DT, MAX_DURATION, check_period, check_real
from sim.pushing.path import PushPath
from sim.pushing.planar_arm import PlanarArm

__all__ = [
    "NOMINAL_BOX_POSE",
    "default_push_path",
    "nominal_box_target",
    "tangent_final_wrist_angle",
]

# Nominal scene (world frame, metres): where the box is placed for the taught push.
NOMINAL_BOX_POSE = (0.50, -0.25, math.pi / 2)


def default_push_path(
    final_wrist_angle: float = 0.7,
    *,
    duration: float = 4.0,
    control_dt: float = 0.001,
    arm: PlanarArm | None = None,
) -> PushPath:
    """Return the curved push taught once (scripted kinesthetic teaching), in joint space.

    The gripper starts 1 cm behind the nominal box at (0.50, -0.25) m, closes the gap and
    pushes the box frontally (+x, away from the robot), its path curving left (towards +y,
    the robot's midline) along an arc of radius 0.16 m that turns 1.4 rad (80°; path length
    0.224 m), in ``duration`` seconds with a minimum-jerk time law. The face normal follows
    the path tangent before the wrist offset: the wrist joint would end at 1.46 rad on this
    path; ``final_wrist_angle`` adds a wrist offset growing with the same time law to
    ``final_wrist_angle - 1.46`` at the end (Girgin and Ugur, §III-G, set different final
    wrist angles for different final positions). With the default 0.7 rad the face therefore turns
    0.64 rad while the path turns 1.4 rad: an oblique curved push, the box sliding along the
    face and turning 0.64 rad, ending at about (0.67, -0.22) m. This scene makes the missing
    expected reaction force of a box misplaced 5 cm further frontally (along the initial push
    direction) point at the box: the force coupling advances the gripper onto the box before
    the path has turned away from it (see ``sim.pushing.experiment``). With the face exactly
    tangent to the path (wrist 1.46 rad) the late gripper still catches the misplaced box
    squarely and the coupling has nothing to fix (measured: misplaced error < 1 cm without).

    Parameters
    ----------
    final_wrist_angle : float, default=0.7
        Wrist joint angle at the end of the push (rad).
    duration : float, default=4.0
        Duration of the push (s), at most :data:`sim.pushing.bounds.MAX_DURATION`.
    control_dt : float, default=0.001
        Sample period (s), at most :data:`sim.pushing.bounds.MAX_CONTROL_DT` and
        ``duration / 10``.
    arm : PlanarArm, optional
        Arm kinematics (default :class:`PlanarArm`).

    Returns
    -------
    PushPath
        ``t`` from 0 to ``duration`` (s), ``q`` (T, 3) joint angles (rad), ``planar`` and
        ``ee_poses`` the end-effector poses ``(x, y, phi)`` of ``q``, ``box_start`` the
        nominal box pose, ``box_goal`` where the box would end flush against the face;
        unpacks as ``t, q = path``.

    Examples
    --------
    >>> from sim.pushing.planar_path import default_push_path
    >>> path = default_push_path()
    >>> print(path.q.shape, path.t[-1], path.final_wrist_angle)
    (4001, 3) 4.0 0.7
    """
    arm = arm or PlanarArm()
    final_wrist_angle = check_real(
        final_wrist_angle, "final_wrist_angle", -2.0 * np.pi, 2.0 * np.pi, unit="rad"
    )
    duration = check_period("duration", duration, MAX_DURATION)
    control_dt = check_period("control_dt", control_dt, min(MAX_CONTROL_DT, duration / 10))
    n = round(duration / control_dt) + 1
    t = np.linspace(0.0, duration, n)
    u = t / duration
    s_law = 10 * u**3 - 15 * u**4 + 6 * u**5
    ee = _push_ee_path(s_law)
    q = arm.ik(ee)
    offset = float(final_wrist_angle) - q[-1, 2]
    q[:, 2] += offset * s_law
    ee = arm.fk(q)
    phi0, phi1 = float(ee[0, 2]), float(ee[-1, 2])
    half = 0.5 * _BOX_SIDE
    box_goal = np.array(
        [
            ee[-1, 0] + half * math.cos(phi1),
            ee[-1, 1] + half * math.sin(phi1),
            NOMINAL_BOX_POSE[2] + phi1 - phi0,
        ]
    )
    return PushPath(
        t=t,
        planar=ee,
        ee_poses=ee.copy(),
        q=q,
        box_start=np.array(NOMINAL_BOX_POSE),
        box_goal=box_goal,
        final_wrist_angle=float(q[-1, 2]),
        metadata={"radius_m": _RADIUS, "turn_rad": _TURN, "gap_m": _GAP},
    )


# Geometry of the taught path (box centre path), see default_push_path.
_HEADING0 = 0.0  # initial push direction (rad, world frame): +x, frontal
_STRAIGHT = 0.0
_RADIUS = 0.16
_TURN = 1.4  # signed (rad): positive turns left (towards +y, the robot's midline)
_GAP = 0.01  # initial gap between gripper face and box (m)
_BOX_SIDE = 0.08


def _box_centre_path(s_arc: NDArray[np.float64]) -> NDArray[np.float64]:
    """Nominal box centre path (x, y, heading) at arc length ``s_arc`` (m) from the start."""
    x0, y0, _ = NOMINAL_BOX_POSE
    s = np.asarray(s_arc, dtype=np.float64)
    h0 = _HEADING0
    sign = 1.0 if _TURN >= 0 else -1.0
    lin = np.minimum(s, _STRAIGHT)
    theta = sign * np.clip((s - _STRAIGHT) / _RADIUS, 0.0, abs(_TURN) / 1.0)
    # straight part
    px = x0 + lin * math.cos(h0)
    py = y0 + lin * math.sin(h0)
    # arc part: centre to the left (sign > 0) or right of the straight segment's end
    cx = px - sign * _RADIUS * math.sin(h0)
    cy = py + sign * _RADIUS * math.cos(h0)
    ax = cx + sign * _RADIUS * np.sin(h0 + theta)
    ay = cy - sign * _RADIUS * np.cos(h0 + theta)
    out = np.empty((*s.shape, 3))
    out[..., 0] = ax
    out[..., 1] = ay
    out[..., 2] = h0 + theta
    return out


def _push_ee_path(progress: NDArray[np.float64]) -> NDArray[np.float64]:
    """End-effector poses for path progress in [0, 1]: first close the gap, then push."""
    total = _GAP + _STRAIGHT + _RADIUS * abs(_TURN)
    sigma = np.asarray(progress, dtype=np.float64) * total
    box = _box_centre_path(np.clip(sigma - _GAP, 0.0, None))
    back = 0.5 * _BOX_SIDE + np.clip(_GAP - sigma, 0.0, None)
    ee = np.empty_like(box)
    ee[:, 0] = box[:, 0] - back * np.cos(box[:, 2])
    ee[:, 1] = box[:, 1] - back * np.sin(box[:, 2])
    ee[:, 2] = box[:, 2]
    return ee


def tangent_final_wrist_angle(arm: PlanarArm | None = None) -> float:
    """Return the final wrist angle (rad) at which the face normal stays on the path tangent.

    :func:`default_push_path` with this angle pushes the box along the nominal arc, to
    :func:`nominal_box_target` (about 1.46 rad for the default arm).

    Examples
    --------
    >>> from sim.pushing.planar_path import tangent_final_wrist_angle
    >>> round(tangent_final_wrist_angle(), 3)
    1.457
    """
    arm = arm or PlanarArm()
    return float(arm.ik(_push_ee_path(np.array([1.0])))[0, 2])


def nominal_box_target() -> NDArray[np.float64]:
    """Return the box pose ``(x, y, yaw)`` at the end of the nominal arc (m, rad).

    Reached when the face follows the path tangent (:func:`tangent_final_wrist_angle`);
    the default taught push (wrist 0.7 rad) is oblique and ends elsewhere.

    Examples
    --------
    >>> import numpy as np
    >>> from sim.pushing.planar_path import nominal_box_target
    >>> np.round(nominal_box_target(), 3)  # x, y (m), yaw (rad)
    array([ 0.658, -0.117,  1.4  ])
    """
    return _box_centre_path(np.array(_STRAIGHT + _RADIUS * abs(_TURN)))
