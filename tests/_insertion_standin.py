"""A MuJoCo-free stand-in for InsertionEnv and Skill, with contact forces in closed form.

The "robot" is an ideal position servo (the tool centre point is where it was commanded) or,
for the joint scheme, three prismatic joints ``q = (x, y, z)`` with the Jacobian ``[I; 0]``.
The tool points down (tool frame rotated 180 deg about world x), so tool-frame and world-frame
wrenches differ in sign on y and z and the rotation of eqs. 14-15 is exercised.

Contact (wrench of the environment on the tool, world frame): viscous friction along the bore
``Fz = b (-vz)`` while the peg is inside (z < 0), a linear spring at the bottom
``Fz += k_bottom (z_bottom - z)`` below ``z_bottom = -depth``, and a centring spring
``Fx = -k_lat x`` inside the bore.

:func:`linear_execution` builds an execution result by hand (no simulation at all).
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from asm.admittance import quat_to_matrix
from asm.dmp import CartesianDMP
from sim.faults import SafetyStop
from sim.insertion.execution import ExecutionResult

Q_DOWN = np.array([0.0, 1.0, 0.0, 0.0])  # 180 deg about x: tool z points down
R_DOWN = quat_to_matrix(Q_DOWN)


class StandInEnv:
    def __init__(
        self,
        depth=0.05,
        control_dt=1e-3,
        k_bottom=2e4,
        b_bore=200.0,
        k_lat=0.0,
        max_force=np.inf,
        start=(0.0, 0.0, 0.02),
    ):
        self.depth = depth
        self.control_dt = control_dt
        self.k_bottom = k_bottom
        self.b_bore = b_bore
        self.k_lat = k_lat
        self.max_force = max_force
        self.start = np.asarray(start, dtype=float)
        self.hole_entry_pose = np.array([0, 0, 0, *Q_DOWN])

    # --- contact model
    def _wrench_world(self, p, v):
        f = np.zeros(6)
        if p[2] < 0:
            f[2] += self.b_bore * (-v[2])
            f[0] += -self.k_lat * p[0]
        zb = -self.depth
        if p[2] < zb:
            f[2] += self.k_bottom * (zb - p[2])
        return f

    def _obs(self):
        ww = self._wrench_world(self.p, self.v)
        wt = np.concatenate([R_DOWN.T @ ww[:3], R_DOWN.T @ ww[3:]])
        J = np.zeros((6, 3))
        J[:3, :3] = np.eye(3)
        return SimpleNamespace(
            t=self.t,
            q=self.p.copy(),
            qd=self.v.copy(),
            tcp_pose=np.concatenate([self.p, Q_DOWN]),
            tcp_velocity=np.concatenate([self.v, [0, 0, 0]]),
            wrench=wt,
            wrench_world=ww,
            jacobian=J,
            insertion_depth=max(0.0, -self.p[2]),
            stop_reason=None,
        )

    def reset(self):
        self.t = 0.0
        self.p = self.start.copy()
        self.v = np.zeros(3)
        self.q = self.p.copy()
        return self._obs()

    def _move(self, p_new):
        self.v = (p_new - self.p) / self.control_dt
        self.p = p_new
        self.q = self.p.copy()
        self.t += self.control_dt
        obs = self._obs()
        f = float(np.linalg.norm(obs.wrench[:3]))
        if f > self.max_force:
            raise SafetyStop(f"force {f:.1f} N exceeds the limit {self.max_force:.1f} N", self.t)
        return obs

    def step(self, pose):
        return self._move(np.asarray(pose[:3], dtype=float).copy())

    def step_joints(self, q):
        return self._move(np.asarray(q, dtype=float).copy())

    def inverse_kinematics(self, pose, q_init):
        return np.asarray(pose[:3], dtype=float).copy()


def straight_down_dmp(z0=0.02, z1=-0.05, tau=1.0, n=400):
    t = np.linspace(0.0, tau, n)
    u = t / tau
    z = z0 + (z1 - z0) * (10 * u**3 - 15 * u**4 + 6 * u**5)
    pose = np.zeros((n, 7))
    pose[:, 2] = z
    pose[:, 3:] = Q_DOWN
    return CartesianDMP(n_basis=30).fit(t, pose)


class StandInSkill:
    """Movement + expected wrench (tool frame) given as a function of progress."""

    def __init__(self, dmp, expected, depth):
        self.dmp = dmp
        self._expected = expected
        self.params = {"depth": depth}

    def expected_wrench(self, s):
        return self._expected(s)


def linear_execution(expected, measured, *, final_depth, pose=None, **fields) -> ExecutionResult:
    """A hand-made execution over ``t`` in [0, 1] s: progress = ideal progress = ``t``.

    Parameters
    ----------
    expected, measured : ndarray of shape (n, 6)
        The reference and the measured wrench (N, N·m), one row per sample.
    final_depth : float
        Depth at ``t = 1`` (m); the depth grows linearly from 0.
    pose : array-like of shape (7,), optional
        Commanded = measured pose throughout (zeros by default); the offsets are zero.
    **fields
        The other :class:`ExecutionResult` fields (``target_depth`` and ``depth_reached`` at
        least); ``tau``, ``duration`` default to 1 s, ``success`` to True, ``stop_reason`` to
        None, ``protective_stop`` to False.
    """
    n = len(expected)
    t = np.linspace(0.0, 1.0, n)
    poses = np.tile(np.zeros(7) if pose is None else np.asarray(pose, dtype=float), (n, 1))
    defaults = {
        "tau": 1.0,
        "duration": 1.0,
        "success": True,
        "stop_reason": None,
        "protective_stop": False,
    }
    return ExecutionResult(
        scheme="cartesian_admittance",
        t=t,
        progress=t,
        ideal_progress=t,
        expected_wrench=expected,
        measured_wrench=measured,
        offsets=np.zeros((n, 6)),
        adapter_offsets=np.zeros((n, 6)),
        pose_command=poses,
        tcp_pose=poses,
        depth=final_depth * t,
        **{**defaults, **fields},
    )
