"""The stepping of the MuJoCo pushing envs: reset, control ticks, limits, observations.

:class:`MujocoPushCore` is the part that :class:`sim.pushing.baxter_env.BaxterPushingEnv` and
:class:`sim.pushing.mujoco_env.MujocoPushingEnv` share: an arm of ``n`` joints (the model's
first ``n`` dofs, driven by position servos with gravity compensation routed through the
actuators) beside a table with a box on a free joint. The environments build the scene and
bind it (:meth:`MujocoPushCore._bind_scene`); the frames, conventions, faults and limits are
those of :mod:`sim.pushing.baxter_env`'s notes.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim.faults import SafetyLimits, SafetyStop, SimulationFault
from sim.pushing.baxter_arguments import check_baxter_args, check_clock
from sim.pushing.baxter_log import BaxterEpisodeLog, PushObservation
from sim.pushing.baxter_scene import CONTACT_DISTANCE, limit_vectors
from sim.pushing.bounds import (
    MAX_CONTROL_DT,
    MAX_JOINT_SPEED_TARGET,
    MAX_JOINT_TARGET,
    check_flag,
    check_period,
    check_seed,
    check_timestep,
    joint_command,
    reseed,
)

__all__ = ["MAX_INITIAL_PENETRATION", "MujocoPushCore"]

#: Penetration of the arm into the table or the box at reset regarded as a violation (m).
MAX_INITIAL_PENETRATION = 0.001


class MujocoPushCore(BaxterEpisodeLog):
    """Reset, stepping, limits and observations of a MuJoCo pushing env (a base class).

    A subclass builds ``model``, ``data``, the sensor and the settings, then calls
    :meth:`_bind_scene`; it provides ``ik``, ``fk`` and ``default_push_path``.
    """

    n_joints: int
    wrench_names = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
    #: the settings every MuJoCo pushing env keeps as attributes (:meth:`_store_options`)
    _OPTIONS = (
        "control_dt",
        "misplacement",
        "box_yaw",
        "seed",
        "wrench_source",
        "compensation",
        "wrench_noise",
        "sensor_tau",
        "placement_noise",
        "yaw_noise",
        "with_box",
    )

    @staticmethod
    def _checked_options(
        misplacement, box_yaw, seed, wrench_source, control_dt, compensation, wrench_noise,
        sensor_tau, placement_noise, yaw_noise, with_box, safety,
    ) -> dict:  # fmt: skip
        """Check the shared constructor arguments (before any scene is built); return them."""
        (misplacement, box_yaw, wrench_noise, sensor_tau, placement_noise, yaw_noise) = (
            check_baxter_args(
                misplacement,
                box_yaw,
                wrench_source,
                compensation,
                wrench_noise,
                sensor_tau,
                placement_noise,
                yaw_noise,
            )
        )
        seed = check_seed(seed, allow_none=True)
        with_box = check_flag("with_box", with_box)
        if safety is not None and not isinstance(safety, SafetyLimits):
            raise TypeError(f"safety: expected a sim.faults.SafetyLimits or None, got {safety!r}")
        control_dt = check_period("control_dt", control_dt, MAX_CONTROL_DT)
        return {
            "control_dt": control_dt,
            "misplacement": misplacement,
            "box_yaw": box_yaw,
            "seed": seed,
            "wrench_source": wrench_source,
            "compensation": compensation,
            "wrench_noise": wrench_noise,
            "sensor_tau": sensor_tau,
            "placement_noise": placement_noise,
            "yaw_noise": yaw_noise,
            "with_box": with_box,
            "safety": safety,
        }

    def _store_options(self, model: mujoco.MjModel, opts: dict, default_safety) -> None:
        """Keep the model, its clock, the checked settings, the safety limits, rng and data.

        ``default_safety()`` gives the limits when ``opts["safety"]`` is None.
        """
        self.model = model
        self._timestep, self._n_sub = check_clock(model, opts["control_dt"])
        self._opt = model.opt  # its timestep is read before every tick (one attribute read)
        for name in self._OPTIONS:
            setattr(self, name, opts[name])
        self.safety = default_safety() if opts["safety"] is None else opts["safety"]
        self._rng = np.random.default_rng(opts["seed"])
        self.data = mujoco.MjData(model)

    def _bind_scene(
        self,
        *,
        ee_site: str,
        finger_geom: str,
        first_joint: str,
        effort_limits: NDArray[np.float64],
        lower: NDArray[np.float64],
        upper: NDArray[np.float64],
        table_top: float,
        box_half_height: float,
    ) -> None:
        """Look up the scene's ids and allocate the tick's work arrays.

        Parameters
        ----------
        ee_site, finger_geom, first_joint : str
            The end-effector site, the pushing geom and the arm's first joint.
        effort_limits : ndarray of shape (n,)
            Joint torque limits (N·m); a tick at them is flagged ``saturated``.
        lower, upper : ndarray of shape (n,)
            Joint limits of ``reset(q0)`` (rad).
        table_top : float
            Height of the table top (m).
        box_half_height : float
            Half the box's height (m).
        """
        m, n = self.model, self.n_joints
        self._ee = m.site(ee_site).id
        self._box_body = m.body("box").id
        self._box_geom = m.geom("box_geom").id
        self._finger_geom = m.geom(finger_geom).id
        self._target = m.body("target").mocapid[0]
        self._box_qadr = m.joint("box_free").qposadr[0]
        self._box_dadr = m.joint("box_free").dofadr[0]
        self._box_contype = int(m.geom_contype[self._box_geom])
        self._box_conaffinity = int(m.geom_conaffinity[self._box_geom])
        # bodies moved by the arm's joints (their geoms must not start inside anything)
        arm_root = m.jnt_bodyid[m.joint(first_joint).id]
        self._arm_bodies = {b for b in range(m.nbody) if _descends(m, b, arm_root)}
        kp = m.actuator_gainprm[:n, 0].copy()
        kv = -m.actuator_biasprm[:n, 2].copy()
        self._kv_over_kp = kv / kp
        self.effort_limits = np.array(effort_limits, dtype=np.float64)
        self._sat_level = self.effort_limits * (1.0 - 1e-9)
        self._q_lower, self._q_upper = np.asarray(lower), np.asarray(upper)
        self._table_top, self._box_half_height = float(table_top), float(box_half_height)
        self._absn = np.empty(n)
        self._jac = np.zeros((6, m.nv))
        self._lim_lo, self._lim_hi = limit_vectors(self.safety, n)
        self._lim_x = np.empty(2 * n + 3)

    # ------------------------------------------------------------------ reset / state
    def reset(self, q0: ArrayLike | None = None, *, seed: int | None = None) -> PushObservation:
        """Start a new episode: the arm at ``q0`` (default ``q_home``) at rest, the box placed.

        Parameters
        ----------
        q0 : array of shape (n,), optional
            Initial joint angles (rad), within the joint limits.
        seed : int, optional
            Reseed first: the episode is then the first of a new environment with this seed.

        Returns
        -------
        PushObservation
            Its ``stop_reason`` (and :attr:`stop_reason`) names a limit the initial state
            already violates (see the module notes), else None.
        """
        n = self.n_joints
        q0 = self.q_home if q0 is None else joint_command(q0, "q0", n, MAX_JOINT_TARGET, "rad")
        if np.any(q0 < self._q_lower) or np.any(q0 > self._q_upper):
            raise ValueError("q0: joint angles outside the joint limits")
        reseed(self._rng, seed)
        m, d = self.model, self.data
        self._set_box_physics(self.with_box)
        mujoco.mj_resetData(m, d)
        d.qpos[:n] = q0
        box = self.default_box_pose + np.array([self.misplacement, 0.0, self.box_yaw])
        if self.placement_noise > 0:
            box[:2] += self._rng.normal(0.0, self.placement_noise, 2)
        if self.yaw_noise > 0:
            box[2] += self._rng.normal(0.0, self.yaw_noise)
        self.box_start_pose = box
        a = self._box_qadr
        d.qpos[a : a + 3] = (box[0], box[1], self._table_top + self._box_half_height)
        d.qpos[a + 3 : a + 7] = (math.cos(box[2] / 2), 0.0, 0.0, math.sin(box[2] / 2))
        d.mocap_pos[self._target] = (
            self.target_pose[0],
            self.target_pose[1],
            self._table_top + 5e-4,
        )
        d.mocap_quat[self._target] = (
            math.cos(self.target_pose[2] / 2),
            0.0,
            0.0,
            math.sin(self.target_pose[2] / 2),
        )
        d.ctrl[:n] = q0
        mujoco.mj_forward(m, d)
        self.guard.reset()
        self._log: list[PushObservation] = []
        self._saturated = False
        self._wrench = self._sensor.reset()
        self._latched: type[Exception] = SafetyStop
        self.stop_reason: str | None = self._initial_violation()
        return self._observe()

    def _initial_violation(self) -> str | None:
        """Return the limit the state after reset violates (penetration, force, joints), or None."""
        m, d = self.model, self.data
        for i in range(d.ncon):
            c = d.contact[i]
            b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
            if c.dist < -MAX_INITIAL_PENETRATION and (
                (b1 in self._arm_bodies) != (b2 in self._arm_bodies)
            ):
                return (
                    f"initial penetration {-c.dist * 1e3:.1f} mm of {m.geom(c.geom1).name} "
                    f"into {m.geom(c.geom2).name}"
                )
        try:
            self._check_safety(self._wrench)
        except (SafetyStop, SimulationFault) as exc:
            return f"initial state: {exc.reason}"
        return None

    def _set_box_physics(self, present: bool) -> None:
        m, g = self.model, self._box_geom
        m.geom_contype[g] = self._box_contype if present else 0
        m.geom_conaffinity[g] = self._box_conaffinity if present else 0
        m.body_gravcomp[self._box_body] = 0.0 if present else 1.0
        m.geom_rgba[g, 3] = 1.0 if present else 0.2

    def remove_box(self) -> None:
        """Take the box out of the physics for the rest of the episode.

        No contacts, no weight; it stays where it is, drawn translucent: the free-motion run
        of Girgin and Ugur, §III-B. The next :meth:`reset` puts it back unless
        ``with_box=False``.
        """
        self._set_box_physics(False)
        d = self.data
        d.qvel[self._box_dadr : self._box_dadr + 6] = 0.0
        mujoco.mj_forward(self.model, d)

    def _box_pose(self) -> NDArray[np.float64]:
        a = self._box_qadr
        x, y, _, w, qx, qy, qz = self.data.qpos[a : a + 7].tolist()
        yaw = math.atan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        return np.array([x, y, yaw])

    def _contact_with_box(self) -> bool:
        """Box and gripper fingers closer than 1 mm.

        A contact flag that does not flicker with the micro-separations of a sliding contact.
        """
        return (
            mujoco.mj_geomDistance(
                self.model, self.data, self._finger_geom, self._box_geom, 0.002, None
            )
            < CONTACT_DISTANCE
        )

    def _observe(self) -> PushObservation:
        d = self.data
        ee = np.empty(7)
        ee[:3] = d.site_xpos[self._ee]
        mujoco.mju_mat2Quat(ee[3:], d.site_xmat[self._ee])
        jac = self._jac
        mujoco.mj_jacSite(self.model, d, jac[:3], jac[3:], self._ee)
        obs = PushObservation(
            float(d.time),
            d.qpos[: self.n_joints].copy(),
            d.qvel[: self.n_joints].copy(),
            ee,
            self._wrench,
            jac[:, : self.n_joints].copy(),
            self._box_pose(),
            self._contact_with_box(),
            self.stop_reason,
            self._saturated,
        )
        self._log.append(obs)
        self._obs = obs
        return obs

    # ------------------------------------------------------------------ stepping
    def step(self, q_target: ArrayLike, qd_target: ArrayLike | None = None) -> PushObservation:
        """Advance one control tick towards a joint position (and velocity) target.

        Parameters
        ----------
        q_target : array of shape (n,)
            Joint position target (rad), finite, ``|q| <= MAX_JOINT_TARGET``.
        qd_target : array of shape (n,), optional
            Joint velocity target (rad/s), used as the servo's velocity reference; finite,
            ``|qd| <= MAX_JOINT_SPEED_TARGET``.

        Returns
        -------
        PushObservation

        Raises
        ------
        ValueError
            A target is malformed, non-finite or absurd; nothing was changed.
        SafetyStop
            A force/torque, joint position, joint speed or workspace limit was exceeded; or
            the episode stopped (a stop or a violating reset) and was not reset.
        SimulationFault
            MuJoCo reported a warning or the state blew up; or such a fault is latched.
        """
        self.step_fast(q_target, qd_target)
        return self._obs

    def step_fast(self, q_target: ArrayLike, qd_target: ArrayLike | None = None) -> None:
        """:meth:`step` for a control loop that reads the state through the accessors.

        The same checks, physics and log (the Baxter env builds its observation anyway: it
        is its log); :meth:`wrench_now` and :meth:`jacobian_now` give the new state
        (:mod:`sim.protocol`).
        """
        if self.stop_reason is not None:
            raise self._latched(
                f"the episode stopped ({self.stop_reason}); call reset() before stepping",
                float(self.data.time),
            )
        n = self.n_joints
        ctrl = joint_command(q_target, "q_target", n, MAX_JOINT_TARGET, "rad")
        if qd_target is not None:
            qd = joint_command(qd_target, "qd_target", n, MAX_JOINT_SPEED_TARGET, "rad/s")
            ctrl = ctrl + self._kv_over_kp * qd
        m, d = self.model, self.data
        try:
            if self._opt.timestep != self._timestep:
                check_timestep(m, self._timestep)  # raises SimulationFault naming it
            d.ctrl[:n] = ctrl
            sat = False
            last = self._n_sub - 1
            for i in range(self._n_sub):
                mujoco.mj_step2(m, d)
                if i == last:
                    # with one physics step per tick, the last observation's Jacobian is
                    # the one at the state this step started from
                    J = self._obs.jacobian if self._n_sub == 1 else None
                    self._wrench = self._sensor.update(J)
                else:  # limits between ticks: on the noise-free instantaneous wrench
                    w_sub = self._sensor.estimate(noise=False)
                if not sat:
                    np.abs(d.qfrc_actuator[:n], out=self._absn)
                    sat = bool((self._absn >= self._sat_level).any())
                mujoco.mj_step1(m, d)
                self.guard.check()
                if i != last:
                    self._check_safety(w_sub)
            self._saturated = sat
            self._check_safety(self._wrench)
            t_prev = self._obs.t
            if not d.time > t_prev:  # False for a NaN time too
                raise SimulationFault(
                    f"data.time = {float(d.time)!r} s did not advance over the tick (from "
                    f"{t_prev!r} s; expected +{self.control_dt:g} s): a non-finite or absurd "
                    "data.time; call reset()",
                    t_prev,
                )
        except (SafetyStop, SimulationFault) as exc:
            self.stop_reason, self._latched = exc.reason, type(exc)
            raise
        self._observe()

    def _check_safety(self, w: NDArray[np.float64]) -> None:
        # cheap screening in one vector comparison; SafetyLimits formats the message
        d, s = self.data, self.safety
        x, n = self._lim_x, self.n_joints
        x[:n] = d.qpos[:n]
        np.abs(d.qvel[:n], out=x[n : 2 * n])
        x[2 * n :] = d.site_xpos[self._ee]
        w0, w1, w2, w3, w4, w5 = w.tolist()
        f2 = w0 * w0 + w1 * w1 + w2 * w2
        t2 = w3 * w3 + w4 * w4 + w5 * w5
        if (
            f2 > s.max_force**2
            or t2 > s.max_torque**2
            or not (math.isfinite(f2) and math.isfinite(t2))
            or ((x < self._lim_lo) | (x > self._lim_hi)).any()
        ):
            reason = s.violation(wrench=w, q=x[:n], qd=d.qvel[:n], tcp=x[2 * n :])
            if reason is None:
                raise SimulationFault("non-finite wrench estimate", float(d.time))
            raise SafetyStop(reason, float(d.time))

    # ------------------------------------------------------------------ protocol accessors
    def wrench_now(self) -> NDArray[np.float64]:
        """Return the latest tick's wrench (6,) (N, N·m), the observation's (fresh array)."""
        return self._wrench.copy()

    def jacobian_now(self) -> NDArray[np.float64]:
        """Return the latest tick's end-effector Jacobian (6, n), the observation's (fresh)."""
        return self._obs.jacobian.copy()

    @property
    def box_pose(self) -> NDArray[np.float64]:
        """Current box pose ``(x, y, yaw)`` (m, rad)."""
        return self._box_pose()

    @property
    def box_target_pose(self) -> NDArray[np.float64]:
        """Box pose at the end of the nominal taught push (m, rad)."""
        return self.target_pose.copy()


def _descends(m: mujoco.MjModel, body: int, root: int) -> bool:
    """Whether ``body`` is ``root`` or below it in the kinematic tree."""
    while body > 0:
        if body == root:
            return True
        body = int(m.body_parentid[body])
    return False
