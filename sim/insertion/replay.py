"""Record the wrench as Kramberger et al. 2016 recorded it: replay the guided motion.

Kramberger et al. 2016, Fig. 2: "The robot motion is first recorded and then reproduced to
record also forces and torques"; §III-A: robots that "use joint torques to estimate the end
effector forces and torques" would measure the demonstrator's hand too, so "net forces and
torques are obtained with repeating the demonstrated motion, in exactly the same
configuration of the workcell"; §IV-A: the LWR-4 ran "at maximal Cartesian stiffness".

:func:`replay` does this on an :class:`sim.insertion.env.InsertionEnv`: after the guided
demonstration the scene is reset (the same pre-insertion pose), the recorded tool poses are
commanded one per control period through the environment's own position control -- the
damped-least-squares IK on the joint servos (``models/lwr4.xml``: kp 30000 N·m/rad,
kv 400 N·m·s/rad on axes 1-5, 8000 / 60 on the wrist), the stiffest controller the
simulated robot has and the one every execution of a skill runs on -- and the wrench the
robot estimates from its joint torques (:mod:`sim.insertion.joint_torque_wrench`) is
recorded. At the pre-insertion pose those servos give the tool a Cartesian stiffness of
42-96 kN/m in translation and 5-27 kN·m/rad in rotation (LWR-4; UR5 21-65 kN/m,
2.9-4.0 kN·m/rad; the eigenvalues of ``(J Kp^-1 J^T)^-1``). What the LWR-4's "maximal
Cartesian stiffness" is in numbers the paper does not say, and no KUKA document for the
LWR-4 giving it was found: 5000 N/m and 300 N·m/rad, the values third-party examples for
KUKA's LBR iiwa use as "high stiffness", would be an assumption. The replay therefore uses
the stiffest control the simulated robot has, the one its executions run on, rather than
an emulated impedance at an unsourced number.

The servo error of the replay: a joint PD servo following a ramp lags it by ``e = v kv /
kp`` (the damping torque balances the spring at constant speed): 13.3 ms on axes 1-5, so
at the teacher's 4 cm/s about 0.53 mm along the motion, plus one control period for the
IK. The replayed tool therefore runs up to about 0.6 mm behind the guided one while
moving and catches up when it stops; across the bore the walls hold it. At rest one static
error remains: the tool below the wrist is not gravity-compensated in the simulated arm
(``models/lwr4.xml``, ``ur5.xml``: the servos carry its 0.41 / 0.40 kg), so the guided
poses already sit one servo deflection ``m g / K`` below their commands (about 65 µm on
the LWR-4) and the replay, commanding them, sits one more below. On the bottom this
deflection makes the replay rest about the tool's weight on the base (3.5 N of its 4 N at
4 cm) -- as every execution of a skill does on the same controller, so the library's
forces are those the executions meet. (A load-compensated LWR-4 would press with about
0 N there; changing that belongs to the robot model, not to the replay.)

Motion and wrench of the replayed recording: the motion is the guided one (what the
teacher demonstrated, the DMP's data); the wrench is the replay's estimate at the same
control ticks, segmented at the same tick as the guided recording (the peg meeting the
base object, :func:`sim.insertion.demonstrator.demonstrate`); the approach is discarded.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sim.faults import SafetyStop
from sim.insertion.joint_torque_wrench import JointTorqueWrench
from sim.robots.arms import ROBOTS, RobotDescription

__all__ = [
    "PAPER_RECORDING",
    "RECORDINGS",
    "SERVO_LAG",
    "WRENCH_SOURCES",
    "replay",
    "resolve_recording",
]

#: the ways of recording a demonstration's wrench: replayed with the joint-torque estimate
#: (the paper's LWR-4), replayed with the wrist sensor (the wrench source apart from the
#: replay, for the sensitivity study), guided with the wrist sensor (the paper's UR5)
RECORDINGS = ("replayed", "replayed_wrist", "guided")
#: where each recording's wrench comes from
WRENCH_SOURCES = {
    "replayed": "joint_torques",
    "replayed_wrist": "wrist_sensor",
    "guided": "wrist_sensor",
}
#: Kramberger et al. 2016, §III-A, §IV: the LWR-4 replays and estimates from its joint
#: torques; the UR5 is guided in teach mode with its wrist F/T sensor (ATI Gamma SI-130-10)
PAPER_RECORDING = {name: desc.recording for name, desc in ROBOTS.items()}
#: ramp lag kv / kp of the stiffest-lagging joint servo per robot (s): models/lwr4.xml
#: 400 / 30000, models/ur5.xml 400 / 20000
SERVO_LAG = {name: desc.servo_lag for name, desc in ROBOTS.items()}


def resolve_recording(recording: str | None, robot: str | RobotDescription) -> str:
    """Return the recording mode of a robot: ``recording``, or the paper's for ``None``.

    Parameters
    ----------
    recording : {"replayed", "replayed_wrist", "guided"} or None
        ``None``: :data:`PAPER_RECORDING` (replayed for the LWR-4, guided for the UR5).
    robot : str or RobotDescription
        The robot (a name: the shipped arm's; another name: guided).

    Raises
    ------
    ValueError
        Naming ``recording`` for any other value.

    Examples
    --------
    >>> from sim.insertion.replay import resolve_recording
    >>> resolve_recording(None, "lwr4"), resolve_recording(None, "ur5")  # the paper's
    ('replayed', 'guided')
    >>> resolve_recording("guided", "lwr4")
    'guided'
    """
    if recording is None:
        if isinstance(robot, str):
            return PAPER_RECORDING.get(robot, "guided")
        return robot.recording
    if not isinstance(recording, str) or recording not in RECORDINGS:
        raise ValueError(
            f"recording: expected one of {RECORDINGS} or None (the paper's per robot), "
            f"got {recording!r}"
        )
    return recording


def replay(env, poses: Sequence[np.ndarray], start: int, source: str = "joint_torques"):
    """Reset ``env``, command ``poses`` one per control period, record the wrench.

    Parameters
    ----------
    env : sim.insertion.env.InsertionEnv
        The environment of the guided demonstration (reset here).
    poses : sequence of ndarray of shape (7,)
        The guided recording's tool poses from its reset on (the first is the reset pose,
        not commanded).
    start : int
        The segmentation tick: the returned arrays start there.
    source : {"joint_torques", "wrist_sensor"}, default="joint_torques"
        The robot's estimate from its joint torques (the LWR-4's,
        :mod:`sim.insertion.joint_torque_wrench`), or the wrist F/T sensor's filtered
        reading during the replay (``obs.wrench``).

    Returns
    -------
    wrench : ndarray of shape (T - start, 6)
        The filtered wrench (N, N·m), tool frame, environment on peg, moments about the tip.
    info : dict
        ``"max_error_m"``: the largest distance between the replayed and the commanded tool
        positions after ``start`` (m); ``"max_error_rad"``: the largest angle between the
        orientations (rad); ``"poses"``: the replayed tool poses, (T - start, 7).

    Raises
    ------
    RuntimeError
        If the replay is stopped (a protective stop), naming ``recording``.
    """
    if source not in ("joint_torques", "wrist_sensor"):
        raise ValueError(f"source: expected 'joint_torques' or 'wrist_sensor', got {source!r}")
    obs = env.reset()
    est = JointTorqueWrench(env) if source == "joint_torques" else None
    wrench = [est.reset(obs.jacobian) if est else obs.wrench.copy()]
    replayed = [obs.tcp_pose.copy()]
    try:
        for p in poses[1:]:
            obs = env.step(p)
            wrench.append(est.update(obs.jacobian) if est else obs.wrench.copy())
            replayed.append(obs.tcp_pose.copy())
    except SafetyStop as exc:
        raise RuntimeError(
            f"recording='replayed': the replay of the guided motion stopped at "
            f"{env.t:.3f} s ({env.stop_reason or exc})"
        ) from exc
    cmd = np.asarray(poses)[start:]
    got = np.asarray(replayed)[start:]
    dots = np.clip(np.abs(np.sum(cmd[:, 3:] * got[:, 3:], axis=1)), 0.0, 1.0)
    info = {
        "max_error_m": float(np.max(np.linalg.norm(got[:, :3] - cmd[:, :3], axis=1))),
        "max_error_rad": float(np.max(2.0 * np.arccos(dots))),
        "poses": got,
    }
    return np.asarray(wrench)[start:], info
