"""Descriptions of the simulated robots (KUKA LWR 4, UR5): joints, limits, placements.

The numbers and their sources are in ``models/README_lwr4.md`` and ``models/README_ur5.md``;
the home configuration is the robot file's ``home`` keyframe (Menagerie's habit). Both
insertion arms' files (``lwr4.xml``, ``ur5.xml``; not the Baxter arm's) have named joints
and position actuators (same names), a flange site, a ``tool`` body below the wrist
force/torque sensor (site ``ft_sensor``, sensors ``ft_force`` / ``ft_torque``) holding the peg
(geom ``peg``), and the site ``tcp`` at the peg tip.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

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
    "robot_name",
]


@dataclass(frozen=True, eq=False)
class RobotDescription:
    """Static description of one robot: data, passed by value (it pickles whole).

    The shipped arms (:data:`ROBOTS`) are descriptions like any user's; an arm somebody
    else wrote comes in through :meth:`from_mjcf`. Every part of :mod:`sim.insertion` takes
    the description itself (or a shipped arm's name): nothing is looked up by name in a
    worker process.

    Attributes
    ----------
    name : str
        The robot's name in tables and file names.
    model_file : str
        File in ``models/`` (shipped arms), or the absolute path of a user's MJCF file.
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
    material : str
        The peg's material (:mod:`sim.insertion.materials`).
    tool : str or None
        The site or body of a user's file that asm attaches its tool to; ``None`` for the
        shipped files, which carry the tool themselves.
    tool_kind : {"site", "body"}
    home_q : tuple of float or None
        The home pose (rad); ``None``: the file's keyframe ``home``.
    drive : {"position", "servo"}
        The file's own position actuators, or asm's joint servo (arms with torque motors).
    servo_kp, servo_kv : tuple of float or None
        The joint servo's gains (N·m/rad, N·m·s/rad) of a user's arm.
    protective_force, protective_torque : float
        The protective stop's force (N) and torque (N·m) at the wrist sensor.
    recording : {"replayed", "guided", ...}
        How the paper's demonstrations of this robot are recorded (Kramberger et al. 2016,
        §III-A: the LWR-4's by replay on its stiff control, the UR5's while guided).
    servo_lag : float
        kv / kp of the stiffest-lagging joint servo (s), the replay's ramp lag.
    admittance : dict or None
        Admittance gains that override the rule of :mod:`sim.robots.gains` (keys of
        :class:`asm.admittance.AdmittanceAdapter`), with the reason under ``"reason"``.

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
    tool: str | None = None
    tool_kind: str = "site"
    home_q: tuple[float, ...] | None = None
    drive: str = "position"
    servo_kp: tuple[float, ...] | None = None
    servo_kv: tuple[float, ...] | None = None
    protective_force: float = 150.0
    protective_torque: float = 20.0
    recording: str = "guided"
    servo_lag: float = 0.0
    admittance: dict | None = None

    @property
    def n_joints(self) -> int:
        """Number of arm joints."""
        return len(self.joint_names)

    @property
    def home(self) -> NDArray[np.float64]:
        """The home pose's joint positions (rad), shape (n,)."""
        if self.home_q is not None:
            return np.array(self.home_q, dtype=np.float64)
        return home_configuration(self)

    @property
    def model_path(self) -> Path:
        """Absolute path of the robot file."""
        p = Path(self.model_file)
        return p if p.is_absolute() else model_path(self.model_file)

    @property
    def key(self) -> tuple:
        """A hashable identity of the built model (the file, tool, joints and drive)."""
        return (
            str(self.model_path),
            self.tool,
            self.joint_names,
            self.drive,
            self.servo_kp,
            self.servo_kv,
        )

    def build_spec(self) -> mujoco.MjSpec:
        """Return a fresh :class:`mujoco.MjSpec` of the arm with asm's tool (peg, sensor, tcp)."""
        if self.tool is None:
            return mujoco.MjSpec.from_file(str(self.model_path))
        from sim.robots.mjcf_arm import build_arm_spec

        return build_arm_spec(self)

    def summary(self) -> dict[str, Any]:
        """Return what the description holds, as JSON-ready values (for a run's manifest)."""
        out: dict[str, Any] = {
            "name": self.name,
            "model_file": str(self.model_file),
            "joint_names": list(self.joint_names),
            "tool": self.tool,
            "drive": self.drive,
            "control_rate_Hz": self.control_rate,
            "home_rad": [round(float(v), 6) for v in self.home],
            "hole_entry_m": [float(v) for v in self.hole_entry],
        }
        kp, kv = self.joint_servo()
        out["servo_kp_Nm_per_rad"] = [float(v) for v in kp]
        out["servo_kv_Nms_per_rad"] = [float(v) for v in kv]
        return out

    def joint_servo(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return the joint servo's ``kp`` (N·m/rad) and ``kv`` (N·m·s/rad), shape (n,) each.

        A user's arm: its description's gains; a shipped file: its position actuators'.
        """
        if self.servo_kp is not None:
            return np.array(self.servo_kp), np.array(self.servo_kv)
        m = _kin_model(self)
        n = self.n_joints
        gear2 = m.actuator_gear[:n, 0] ** 2
        return m.actuator_gainprm[:n, 0] * gear2, -m.actuator_biasprm[:n, 2] * gear2

    @classmethod
    def from_mjcf(
        cls,
        path: str | Path,
        *,
        tool: str,
        joints: Any = None,
        home: Any = None,
        control_rate: float = 1000.0,
        **overrides: Any,
    ) -> RobotDescription:
        """Describe an arm somebody else wrote, from its MJCF file (never edited).

        Parameters
        ----------
        path : str or Path
            The arm's MJCF file; meshes and assets resolve relative to it.
        tool : str
            The site or body at the flange whose z axis points out of it (Menagerie's
            ``attachment_site``); asm's tool (sensor, peg, tcp) is attached there.
        joints : sequence of str, optional
            The arm's hinge joints, base to tool; default: the hinge chain to ``tool``.
        home : str or array-like of shape (n,), optional
            A keyframe name (default ``"home"``) or joint angles (rad): the seed of the
            pre-insertion IK, with the tool roughly pointing down.
        control_rate : float, default=1000.0
            The control rate (Hz), a divisor of the 1 kHz physics rate.
        **overrides
            ``name`` (default: the file's stem), ``max_speed`` (rad/s, default
            :data:`sim.robots.mjcf_arm.DEFAULT_MAX_SPEED`), ``max_torque`` (N·m; default
            the file's force ranges), ``hole_entry`` (m; default below the tool at the home
            pose), ``drive`` (``"servo"`` to replace the file's position actuators by
            asm's servo), ``servo_kp``/``servo_kv``, ``protective_force``,
            ``protective_torque``, ``material``, ``recording``, ``admittance``.

        Returns
        -------
        RobotDescription

        Raises
        ------
        FileNotFoundError, ValueError, TypeError
            Naming what is missing: the file, the tool frame, a chain of at least six hinge
            joints, a home pose inside the limits, a pose the IK reaches above the hole,
            torque limits, or an unknown override.

        Examples
        --------
        >>> from sim.robots.arms import RobotDescription
        >>> arm = RobotDescription.from_mjcf("panda.xml", tool="attachment_site")  # doctest: +SKIP
        >>> print(arm.name, arm.n_joints, arm.drive)  # doctest: +SKIP
        panda 7 position
        """
        from sim.robots.mjcf_from_file import describe_from_mjcf

        desc, hole = describe_from_mjcf(cls, path, tool, joints, home, control_rate, overrides)
        return _place_hole(desc, hole)

    def with_(self, **changes: Any) -> RobotDescription:
        """Return a copy with some fields changed (:func:`dataclasses.replace`)."""
        return replace(self, **changes)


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
        recording="replayed",
        servo_lag=400.0 / 30000.0,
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
        recording="guided",
        servo_lag=400.0 / 20000.0,
        admittance={
            "rot_damping": 40.0,
            "reason": "chosen on the 13 cm and 5 cm queries against the 15 Hz F/T filter (the "
            "rule's rotational damper, the translational time constant 0.5 s, gives 50)",
        },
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
        raise ValueError(
            f"robot: expected one of {sorted(ROBOTS)} or a RobotDescription "
            f"(RobotDescription.from_mjcf for an arm file), got {robot!r}"
        )
    return ROBOTS[robot]


def robot_name(robot: str | RobotDescription) -> str:
    """Return the name of a robot given by name or description (the ``robot`` column of tables)."""
    return get_robot(robot).name


#: the peg tip's height above the entry plane at the pre-insertion pose (m), as in the env
_START_HEIGHT = 0.005


def _place_hole(desc: RobotDescription, entry: NDArray[np.float64] | None) -> RobotDescription:
    """Put the hole below the tool at the home pose (or at ``entry``); check the reach."""
    if entry is None:
        tip, _ = forward_kinematics(desc, desc.home, site="tcp")
        entry = tip - np.array([0.0, 0.0, _START_HEIGHT])
    desc = desc.with_(hole_entry=np.round(entry, 4))
    try:
        preinsertion_configuration(desc)
    except ValueError as exc:
        raise ValueError(
            f"home: from the home pose the IK cannot put the peg tip {_START_HEIGHT * 1e3:.0f} "
            f"mm above the hole at {desc.hole_entry.tolist()} m, pointing down ({exc}); pass "
            "home= (a pose with the tool pointing down) or hole_entry="
        ) from None
    return desc


_KIN_MODELS: dict[tuple, mujoco.MjModel] = {}


def _kin_model(robot: str | RobotDescription) -> mujoco.MjModel:
    """Return the robot's compiled model (arm and tool, no scene), built once per process."""
    desc = get_robot(robot)
    model = _KIN_MODELS.get(desc.key)
    if model is None:
        model = _KIN_MODELS[desc.key] = desc.build_spec().compile()
    return model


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
    if desc.home_q is not None:
        return np.array(desc.home_q, dtype=np.float64)
    m = _kin_model(desc)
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
    m = _kin_model(desc)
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
    m = _kin_model(desc)
    qidx = [int(m.joint(n).qposadr[0]) for n in desc.joint_names]
    didx = [int(m.joint(n).dofadr[0]) for n in desc.joint_names]
    ik = DLSInverseKinematics(m, "tcp", didx, qidx, damping=1e-3)
    target = np.array([entry[0], entry[1], entry[2] + float(height), 1.0, 0.0, 0.0, 0.0])
    q, res = ik.solve(desc.home, target, lower=desc.lower, upper=desc.upper)
    if res > 1e-8:
        raise ValueError(f"hole_entry: pre-insertion pose unreachable (IK residual {res:.3g})")
    return q
