"""Rethink Baxter right arm: published parameters, forward kinematics, its IK solver.

The numbers are those of Rethink's ``baxter_arm.urdf`` (BSD; the file is not in this
repository, ``models/README_baxter.md`` gives its source); the MJCF model
``models/baxter_arm.xml`` is built from them and ``tests/test_baxter_model.py`` checks it
against the URDF chain and the equivalent DH table (Ju et al., 2015). Forward kinematics and
Jacobians are computed by MuJoCo on a private ``MjData``, so they never disturb a running
simulation; :func:`dls_ik` gives the arm's damped-least-squares IK (the general solver of
:mod:`sim.ik`).
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim.ik import DLSInverseKinematics
from sim.models import model_path

__all__ = [
    "BASE_HEIGHT",
    "EFFORT_LIMITS",
    "JOINT_LOWER",
    "JOINT_NAMES",
    "JOINT_UPPER",
    "LINK_MASSES",
    "SPEED_LIMITS",
    "URDF_JOINT_ORIGINS",
    "BaxterKinematics",
    "dls_ik",
    "quat_to_yaw",
    "yaw_down_quat",
]

#: Joint names of the right arm, base to wrist.
JOINT_NAMES: tuple[str, ...] = (
    "right_s0",
    "right_s1",
    "right_e0",
    "right_e1",
    "right_w0",
    "right_w1",
    "right_w2",
)
#: Joint position limits (rad).
JOINT_LOWER = np.array([-1.70168, -2.147, -3.05418, -0.05, -3.059, -1.5708, -3.059])
JOINT_UPPER = np.array([1.70168, 1.047, 3.05418, 2.618, 3.059, 2.094, 3.059])
#: Joint effort limits (N·m).
EFFORT_LIMITS = np.array([50.0, 100.0, 50.0, 50.0, 15.0, 15.0, 15.0])
#: Joint speed limits (rad/s).
SPEED_LIMITS = np.array([1.5, 1.5, 1.5, 1.5, 4.0, 4.0, 4.0])
#: Masses of the links moved by each joint, then the hand (kg).
LINK_MASSES = np.array([5.70044, 3.22698, 4.31272, 2.07206, 2.24665, 1.60979, 0.35093, 0.191])
#: URDF joint origins (xyz in m, rpy in rad): arm mount, s0 ... w2, hand.
URDF_JOINT_ORIGINS: tuple[tuple[tuple[float, float, float], tuple[float, float, float]], ...] = (
    ((0.024645, -0.219645, 0.118588), (0.0, 0.0, -np.pi / 4)),
    ((0.055695, 0.0, 0.011038), (0.0, 0.0, 0.0)),
    ((0.069, 0.0, 0.27035), (-np.pi / 2, 0.0, 0.0)),
    ((0.102, 0.0, 0.0), (np.pi / 2, 0.0, np.pi / 2)),
    ((0.069, 0.0, 0.26242), (-np.pi / 2, -np.pi / 2, 0.0)),
    ((0.10359, 0.0, 0.0), (np.pi / 2, 0.0, np.pi / 2)),
    ((0.01, 0.0, 0.2707), (-np.pi / 2, -np.pi / 2, 0.0)),
    ((0.115975, 0.0, 0.0), (np.pi / 2, 0.0, np.pi / 2)),
    ((0.0, 0.0, 0.11355), (0.0, 0.0, 0.0)),
)
#: Height of Baxter's base (torso) frame above the floor in the models (m).
BASE_HEIGHT = 0.93


def yaw_down_quat(yaw: ArrayLike) -> NDArray[np.float64]:
    """Orientation of a tool pointing straight down whose x axis has heading ``yaw``.

    Parameters
    ----------
    yaw : float or array of shape (T,)
        Heading of the tool x axis in the world xy plane (rad, from world x towards y).

    Returns
    -------
    ndarray of shape (4,) or (T, 4)
        Unit quaternions (w, x, y, z): ``R = Rz(yaw) · Rx(pi)`` (tool z = world -z).

    Examples
    --------
    >>> import numpy as np
    >>> from sim.robots.baxter import yaw_down_quat
    >>> np.round(yaw_down_quat(0.0), 6)  # x along the world's x, z pointing down
    array([0., 1., 0., 0.])
    """
    yaw = np.asarray(yaw, dtype=np.float64)
    h = 0.5 * yaw
    # Rz(yaw) * Rx(pi) = (cos h, 0, 0, sin h) * (0, 1, 0, 0)
    q = np.stack([np.zeros_like(h), np.cos(h), np.sin(h), np.zeros_like(h)], axis=-1)
    return q


def quat_to_yaw(quat: ArrayLike) -> NDArray[np.float64]:
    """Heading of the x axis of the frames given by unit quaternions (w, x, y, z) (rad).

    Examples
    --------
    >>> import numpy as np
    >>> from sim.robots.baxter import quat_to_yaw, yaw_down_quat
    >>> np.round(quat_to_yaw(yaw_down_quat([0.0, 0.5, -1.0])), 6)
    array([ 0. ,  0.5, -1. ])
    """
    q = np.asarray(quat, dtype=np.float64)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.arctan2(2.0 * (x * y + w * z), 1.0 - 2.0 * (y * y + z * z))


class BaxterKinematics:
    """Forward kinematics and Jacobians of the Baxter right arm on a MuJoCo model.

    Parameters
    ----------
    model : mujoco.MjModel, optional
        A model holding the arm (default: ``models/baxter_arm.xml``). The arm's joints must
        be the model's first seven degrees of freedom.
    site : str, default="right_ee"
        The end-effector site.

    Examples
    --------
    >>> import numpy as np
    >>> from sim.pushing.baxter_scene import rest_posture
    >>> from sim.robots.baxter import BaxterKinematics
    >>> kin = BaxterKinematics()
    >>> q = np.nan_to_num(rest_posture())  # right_w2 (no preference, NaN) at 0
    >>> pose = kin.fk(q)  # [x, y, z, qw, qx, qy, qz] of the end effector
    >>> print(pose.shape, round(float(np.linalg.norm(pose[3:])), 6))
    (7,) 1.0
    """

    def __init__(self, model: mujoco.MjModel | None = None, site: str = "right_ee") -> None:
        if model is None:
            model = mujoco.MjModel.from_xml_path(str(model_path("baxter_arm.xml")))
        self.model = model
        self.data = mujoco.MjData(model)
        try:
            self.site_id = model.site(site).id
        except KeyError as exc:
            raise ValueError(f"site: no site {site!r} in the model") from exc
        self.qadr = np.array([model.joint(n).qposadr[0] for n in JOINT_NAMES])
        self.dadr = np.array([model.joint(n).dofadr[0] for n in JOINT_NAMES])
        if not np.array_equal(self.dadr, np.arange(7)):
            raise ValueError("model: the arm's joints must be its first seven dofs")
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))

    def _set(self, q: NDArray[np.float64]) -> None:
        self.data.qpos[self.qadr] = q
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)

    def fk(self, q: ArrayLike) -> NDArray[np.float64]:
        """End-effector pose at joint angles ``q``.

        Parameters
        ----------
        q : array of shape (7,) or (T, 7)
            Joint angles (rad).

        Returns
        -------
        ndarray of shape (7,) or (T, 7)
            World-frame pose ``[x, y, z, qw, qx, qy, qz]`` (m, unit quaternion).
        """
        q = np.asarray(q, dtype=np.float64)
        single = q.ndim == 1
        Q = np.atleast_2d(q)
        if Q.ndim != 2 or Q.shape[1] != 7:
            raise ValueError(f"q: expected shape (7,) or (T, 7), got {q.shape}")
        out = np.empty((Q.shape[0], 7))
        for i, qi in enumerate(Q):
            self._set(qi)
            out[i, :3] = self.data.site_xpos[self.site_id]
            mujoco.mju_mat2Quat(out[i, 3:], self.data.site_xmat[self.site_id])
        return out[0] if single else out

    def jacobian(self, q: ArrayLike) -> NDArray[np.float64]:
        """World-frame Jacobian (6, 7) of the end-effector site, rows ``[linear; angular]``."""
        q = np.asarray(q, dtype=np.float64)
        if q.shape != (7,):
            raise ValueError(f"q: expected shape (7,), got {q.shape}")
        self._set(q)
        return self._jac()

    def _jac(self) -> NDArray[np.float64]:
        mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, self.site_id)
        return np.vstack([self._jacp[:, :7], self._jacr[:, :7]])


def dls_ik(model: mujoco.MjModel | None = None, site: str = "right_ee") -> DLSInverseKinematics:
    """Return the damped-least-squares IK of the right arm, within Baxter's joint limits.

    Parameters
    ----------
    model : mujoco.MjModel, optional
        A model holding the arm (default: ``models/baxter_arm.xml``).
    site : str, default="right_ee"
        The controlled site.

    Returns
    -------
    sim.ik.DLSInverseKinematics
        Over the seven joints :data:`JOINT_NAMES`; :meth:`~sim.ik.DLSInverseKinematics.solve_path`
        solves a path of end-effector poses (the pushing demonstrator's taught path).

    Examples
    --------
    >>> from sim.robots.baxter import dls_ik
    >>> ik = dls_ik()
    >>> print(type(ik).__name__)
    DLSInverseKinematics
    """
    if model is None:
        model = mujoco.MjModel.from_xml_path(str(model_path("baxter_arm.xml")))
    return DLSInverseKinematics.for_joints(
        model, site, JOINT_NAMES, lower=JOINT_LOWER, upper=JOINT_UPPER
    )
