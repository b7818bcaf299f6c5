"""The wrench the Baxter pushing env reports: joint-torque or wrist-sensor estimate, filtered.

``"joint_torque"`` (Baxter's series-elastic joints measure the torque they transmit, here
``qfrc_actuator``): ``tau_ext = tau_model - tau_measured`` and
``F = pinv(J^T) tau_ext = (J J^T)^-1 J tau_ext``. With ``compensation="gravity"`` (the robot's
own estimate) ``tau_model`` is the gravity torque ``g(q)``, so the arm's own accelerations
leak into F as "self-motion" forces (Girgin and Ugur, §III-B: up to 2 N on the real robot,
removed there by subtracting a free-motion run); with ``compensation="dynamics"`` it is the
full rigid-body model ``M(q) qdd + c(q, qd) + g(q)`` at the measured acceleration.
``"wrist_sensor"``: a 6-axis force/torque sensor between the wrist and the hand, with the
static weight of the hand and gripper removed as a calibrated sensor would; the tool's
inertial forces remain.

White noise (``noise`` N on the forces, 0.02 m times that on the moments) and a first-order
low-pass filter (time constant ``tau``, sampled every control period) follow. The filter and
the wrist sensor's tool compensation are those of :class:`sim.wrench.WrenchSensor`.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import NDArray

from sim.wrench import WrenchSensor

__all__ = ["BaxterWrenchSensor"]


class BaxterWrenchSensor:
    """Wrench on the end effector from the forces of the last computed physics step.

    Parameters
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
        The scene (the arm's joints are its first ``n_joints`` dofs).
    source : {"joint_torque", "wrist_sensor"}
    compensation : {"gravity", "dynamics"}
    noise : float
        Standard deviation of the force noise (N).
    tau : float
        Filter time constant (s): 0 (no filter) or more than ``control_dt / pi`` (its cut-off
        ``1 / (2 pi tau)`` below the Nyquist frequency of the control rate).
    control_dt : float
        Sampling period of the filter (s).
    rng : numpy.random.Generator
        Noise source (shared with the environment's other random draws).
    tool_mass : float
        Mass below the wrist sensor (kg), removed from its reading; checked against the
        model's tool body subtree.
    n_joints : int, default=7
        The arm's joints (the first dofs of the model).
    names : tuple of 5 str, optional
        The sensor site, the end-effector site, the tool body and the force and torque
        sensors (default: Baxter's ``right_ft_sensor``, ``right_ee``, ``right_hand``,
        ``right_wrist_force``, ``right_wrist_torque``).

    References
    ----------
    Girgin and Ugur, §III-B: the wrench measured on the Baxter arm is the sensory signal of
    the pushing skill; self-motion forces of the gravity-only estimate are removed there by a
    free-motion run.

    Attributes
    ----------
    wrench : ndarray of shape (6,)
        The latest filtered reading ``[Fx, Fy, Fz, Mx, My, Mz]`` (N, N·m), world frame,
        moments about the end-effector site; a fresh array at every update.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        source: str,
        compensation: str,
        noise: float,
        tau: float,
        control_dt: float,
        rng: np.random.Generator,
        tool_mass: float,
        *,
        n_joints: int = 7,
        names: tuple[str, str, str, str, str] = (
            "right_ft_sensor",
            "right_ee",
            "right_hand",
            "right_wrist_force",
            "right_wrist_torque",
        ),
    ) -> None:
        self.model, self.data = model, data
        self._n = int(n_joints)
        sensor_site, tcp_site, tool_body, force_sensor, torque_sensor = names
        self.source, self.compensation = source, compensation
        self.rng = rng
        self._filtering = tau > 0
        if self._filtering and tau * math.pi <= control_dt:
            raise ValueError(
                f"sensor_tau: expected 0 or more than control_dt / pi = "
                f"{control_dt / math.pi:.3g} s (a filter sampled every control period), "
                f"got {tau!r}"
            )
        # the filter (alpha = dt / (dt + tau)) and the wrist sensor's tool compensation
        cutoff = 1.0 / (2.0 * math.pi * tau) if self._filtering else 0.25 / control_dt
        self._ft = WrenchSensor.from_model(
            model,
            dt=control_dt,
            cutoff=cutoff,
            sensor_site=sensor_site,
            tcp_site=tcp_site,
            tool_body=tool_body,
            force_sensor=force_sensor,
            torque_sensor=torque_sensor,
        )
        if abs(self._ft.tool_mass - tool_mass) > 1e-9:
            raise ValueError(
                f"model: the hand weighs {self._ft.tool_mass} kg, expected {tool_mass} kg"
            )
        self._raw = data.sensordata[self._ft.adr : self._ft.adr + 6]  # a persistent view
        self._ft_xmat = data.site_xmat[self._ft.site_id]
        self._noisy = noise > 0
        self._noise_scale = noise * np.array([1.0, 1.0, 1.0, 0.02, 0.02, 0.02])
        self._ee = model.site(tcp_site).id
        self._jac = np.zeros((6, model.nv))
        self._jjt = np.zeros((6, 6))
        self._eye6 = 1e-9 * np.eye(6)
        self._M = np.zeros((model.nv, model.nv))
        self.wrench = np.zeros(6)

    def jacobian(self) -> NDArray[np.float64]:
        """World-frame Jacobian (6, n) ``[linear; angular]`` of the end-effector site (fresh)."""
        jac = self._jac
        mujoco.mj_jacSite(self.model, self.data, jac[:3], jac[3:], self._ee)
        return jac[:, : self._n].copy()

    def estimate(
        self, J: NDArray[np.float64] | None = None, noise: bool = True
    ) -> NDArray[np.float64]:
        """Unfiltered wrench (6,) of the last physics step (a fresh array).

        Parameters
        ----------
        J : ndarray of shape (6, n), optional
            End-effector Jacobian at the state that step started from, if known.
        noise : bool, default=True
            Add the sensor noise (draws from ``rng``).
        """
        m, d = self.model, self.data
        if self.source == "joint_torque":
            n = self._n
            tau_meas = d.qfrc_actuator[:n]
            if self.compensation == "gravity":
                tau_ext = d.qfrc_gravcomp[:n] - tau_meas
            else:
                mujoco.mj_fullM(m, d, self._M)
                tau_model = self._M[:n] @ d.qacc + d.qfrc_bias[:n] - d.qfrc_passive[:n]
                tau_ext = tau_model - tau_meas
            if J is None:
                J = self.jacobian()
            # least squares F = (J J^T)^-1 J tau_ext, by MuJoCo's small dense Cholesky
            jjt = self._jjt
            np.matmul(J, J.T, out=jjt)
            jjt += self._eye6
            mujoco.mju_cholFactor(jjt, 0.0)
            F = np.empty(6)
            mujoco.mju_cholSolve(F, jjt, J @ tau_ext)
        else:  # the wrist F/T sensor, tool weight removed, moments about the ee site
            _, F = self._ft.compensate(self._ft_xmat, self._raw)
        if noise and self._noisy:
            n = self.rng.standard_normal(6)
            n *= self._noise_scale
            F += n  # F is a fresh array
        return F

    def reset(self) -> NDArray[np.float64]:
        """Start the filter at the current (noisy) estimate; returns it."""
        self.wrench = self.estimate()
        self._ft.reset(self.wrench)
        return self.wrench

    def update(self, J: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """Filter a new estimate, ``w <- w + alpha (F - w)``; returns ``w`` (a fresh array)."""
        F = self.estimate(J)
        if self._filtering:
            self._ft.update(F)
            F = self._ft.filtered.copy()
        self.wrench = F
        return F
