"""Descriptions of the simulated robots (KUKA LWR 4, UR5): joints, limits, placements.

The numbers and their sources are in ``models/README_lwr4.md`` and ``models/README_ur5.md``;
the home configuration is the robot file's ``home`` keyframe (Menagerie's habit). Both
insertion arms' files (``lwr4.xml``, ``ur5.xml``; not the Baxter arm's) have named joints
and position actuators (same names), a flange site, a ``tool`` body below the wrist
force/torque sensor (site ``ft_sensor``, sensors ``ft_force`` / ``ft_torque``) holding the peg
(geom ``peg``), and the site ``tcp`` at the peg tip.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim.models import model_path

__all__ = [
    "ROBOTS",
    "RobotDescription",
    "forward_kinematics",
    "get_robot",
    "home_configuration",
    "preinsertion_configuration",
]


@dataclass(frozen=True)
class RobotDescription:
    """Static description of one robot.

    Attributes
    ----------
    name : str
    model_file : str
        File in ``models/``.
    joint_names : tuple of str
        Joint (and actuator) names in kinematic order.
    lower, upper : ndarray of shape (n,)
        Joint position limits (rad).
    max_speed : ndarray of shape (n,)
        Joint speed limits (rad/s).
    max_torque : ndarray of shape (n,)
        Joint torque limits (N·m).
    home : ndarray of shape (n,)
        A configuration with the tool pointing down in front of the robot (rad); the seed of
        the pre-insertion IK. Read from the keyframe ``home`` of ``model_file`` (a fresh
        array per access).
    hole_entry : ndarray of shape (3,)
        Default world position of the hole's entry-plane centre (m).
    flange_site : str
    control_rate : float
        Default control rate (Hz): 1000 for the LWR 4 (FRI in the paper), 50 for the UR5
        (its ROS driver in the paper).
    peg_length : float
        Flange to peg tip (m).

    Examples
    --------
    >>> from sim.robots.arms import RobotDescription, get_robot
    >>> robot = get_robot("ur5")
    >>> print(isinstance(robot, RobotDescription), robot.joint_names[:2], robot.control_rate)
    True ('ur5_shoulder_pan', 'ur5_shoulder_lift') 50.0
    """

    name: str
    model_file: str
    joint_names: tuple[str, ...]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    max_speed: NDArray[np.float64]
    max_torque: NDArray[np.float64]
    hole_entry: NDArray[np.float64]
    flange_site: str
    control_rate: float
    peg_length: float
    material: str = "plastic"
    extra: dict = field(default_factory=dict)

    @property
    def n_joints(self) -> int:
        """Number of arm joints."""
        return len(self.joint_names)

    @property
    def home(self) -> NDArray[np.float64]:
        """The ``home`` keyframe's joint positions (rad), shape (n,)."""
        return home_configuration(self.name)


_DEG = np.pi / 180.0

ROBOTS: dict[str, RobotDescription] = {
    "lwr4": RobotDescription(
        name="lwr4",
        model_file="lwr4.xml",
        joint_names=tuple(f"lwr4_a{i}" for i in range(1, 8)),
        lower=np.array([-170, -120, -170, -120, -170, -120, -170]) * _DEG,
        upper=np.array([170, 120, 170, 120, 170, 120, 170]) * _DEG,
        max_speed=np.array([110, 110, 128, 128, 204, 184, 184]) * _DEG,
        max_torque=np.array([176, 176, 100, 100, 100, 38, 38], dtype=float),
        hole_entry=np.array([0.55, 0.0, 0.25]),
        flange_site="lwr4_flange",
        control_rate=1000.0,
        peg_length=0.25,
        material="plastic",
    ),
    "ur5": RobotDescription(
        name="ur5",
        model_file="ur5.xml",
        joint_names=(
            "ur5_shoulder_pan",
            "ur5_shoulder_lift",
            "ur5_elbow",
            "ur5_wrist_1",
            "ur5_wrist_2",
            "ur5_wrist_3",
        ),
        lower=np.full(6, -2.0 * np.pi),
        upper=np.full(6, 2.0 * np.pi),
        max_speed=np.full(6, 180.0 * _DEG),
        max_torque=np.array([150, 150, 150, 28, 28, 28], dtype=float),
        hole_entry=np.array([0.5, -0.11, 0.15]),
        flange_site="ur5_flange",
        control_rate=50.0,
        peg_length=0.255,
        material="wood",
    ),
}


def get_robot(robot: str | RobotDescription) -> RobotDescription:
    """Look a robot up by name (``"lwr4"`` or ``"ur5"``).

    Examples
    --------
    >>> from sim.robots.arms import get_robot
    >>> robot = get_robot("lwr4")
    >>> print(robot.name, robot.n_joints, robot.model_file)
    lwr4 7 lwr4.xml
    """
    if isinstance(robot, RobotDescription):
        return robot
    if not isinstance(robot, str) or robot not in ROBOTS:
        raise ValueError(f"robot: expected one of {sorted(ROBOTS)}, got {robot!r}")
    return ROBOTS[robot]


@cache
def _kin_model(name: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(model_path(get_robot(name).model_file)))


def home_configuration(robot: str | RobotDescription) -> NDArray[np.float64]:
    """Joint positions of the robot file's ``home`` keyframe (rad), shape (n_joints,).

    Parameters
    ----------
    robot : {"lwr4", "ur5"} or RobotDescription

    Returns
    -------
    ndarray of shape (n_joints,)

    Raises
    ------
    ValueError
        If the robot file has no keyframe named ``home``.

    Examples
    --------
    >>> from sim.robots.arms import home_configuration
    >>> home_configuration("ur5")
    array([ 0.    , -1.6   , -1.6   , -1.5   ,  1.5708, -1.5708])
    """
    desc = get_robot(robot)
    m = _kin_model(desc.name)
    try:
        key = m.key("home")
    except KeyError:
        raise ValueError(f"robot: {desc.model_file} has no keyframe named 'home'") from None
    qadr = [int(m.joint(n).qposadr[0]) for n in desc.joint_names]
    return np.array(key.qpos[qadr], dtype=np.float64)


def forward_kinematics(
    robot: str | RobotDescription, q: ArrayLike, site: str = "flange"
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Pose of a site at joint positions ``q``, computed by MuJoCo.

    Parameters
    ----------
    robot : {"lwr4", "ur5"} or RobotDescription
    q : array-like of shape (n_joints,)
        Joint positions (rad).
    site : str, default="flange"
        ``"flange"`` (the robot's tool flange), ``"tcp"`` (the peg tip), ``"ft_sensor"`` or
        any site name of the robot file.

    Returns
    -------
    position : ndarray of shape (3,)
        World position (m); the robot base is at the world origin.
    rotation : ndarray of shape (3, 3)
        World orientation of the site frame.

    Examples
    --------
    >>> import numpy as np
    >>> from sim.robots.arms import forward_kinematics, home_configuration
    >>> p, R = forward_kinematics("lwr4", home_configuration("lwr4"), site="tcp")
    >>> print(p.shape, R.shape, round(float(np.linalg.det(R)), 6))
    (3,) (3, 3) 1.0
    """
    desc = get_robot(robot)
    if not isinstance(site, str):  # mj_name2id crashes the interpreter on None
        raise TypeError(f"site: expected a site name (str), got {site!r}")
    try:
        q = np.asarray(q, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise TypeError(f"q: expected {desc.n_joints} joint angles (rad), got {q!r}") from exc
    if q.shape != (desc.n_joints,) or not np.all(np.isfinite(q)):
        raise ValueError(f"q: expected {desc.n_joints} finite joint angles (rad), got {q!r}")
    m = _kin_model(desc.name)
    d = mujoco.MjData(m)
    for name, v in zip(desc.joint_names, q, strict=True):
        d.joint(name).qpos[0] = v
    mujoco.mj_kinematics(m, d)
    sname = desc.flange_site if site == "flange" else site
    sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, sname)
    if sid < 0:
        raise ValueError(f"site: no site named {sname!r} in {desc.model_file}")
    return d.site_xpos[sid].copy(), d.site_xmat[sid].reshape(3, 3).copy()


def preinsertion_configuration(
    robot: str | RobotDescription,
    hole_entry: ArrayLike | None = None,
    height: float = 0.005,
) -> NDArray[np.float64]:
    """Joint positions with the peg tip ``height`` above the hole entry, pointing down.

    Solved by damped least squares from the robot's ``home`` configuration; the tool frame
    (site ``tcp``) is then aligned with the world (identity orientation).

    Parameters
    ----------
    robot : {"lwr4", "ur5"} or RobotDescription
    hole_entry : array-like of shape (3,), optional
        World position of the entry-plane centre (m); default ``robot.hole_entry``.
    height : float, default=0.005
        Peg tip above the entry plane (m).

    Returns
    -------
    ndarray of shape (n_joints,)

    Examples
    --------
    >>> from sim.robots.arms import preinsertion_configuration
    >>> preinsertion_configuration("lwr4").shape
    (7,)
    """
    from sim.ik import DLSInverseKinematics

    desc = get_robot(robot)
    entry = desc.hole_entry if hole_entry is None else np.asarray(hole_entry, dtype=np.float64)
    if entry.shape != (3,) or not np.all(np.isfinite(entry)):
        raise ValueError(f"hole_entry: expected 3 finite coordinates (m), got {hole_entry!r}")
    m = _kin_model(desc.name)
    qidx = [int(m.joint(n).qposadr[0]) for n in desc.joint_names]
    didx = [int(m.joint(n).dofadr[0]) for n in desc.joint_names]
    ik = DLSInverseKinematics(m, "tcp", didx, qidx, damping=1e-3)
    target = np.array([entry[0], entry[1], entry[2] + float(height), 1.0, 0.0, 0.0, 0.0])
    q, res = ik.solve(desc.home, target, lower=desc.lower, upper=desc.upper)
    if res > 1e-8:
        raise ValueError(f"hole_entry: pre-insertion pose unreachable (IK residual {res:.3g})")
    return q
