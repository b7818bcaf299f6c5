"""The insertion's physics between two control ticks (dm_control's habit: Physics apart from Task).

:class:`InsertionPhysics` owns the MuJoCo model and data and everything that happens per
physics step -- the joint servos' interpolated targets, the contact culling
(:class:`sim.culling.ContactCuller`), ``mj_step``, the fault screens
(:class:`sim.faults.PhysicsGuard`, *before* and after each step), the force/torque sensor
(:class:`sim.wrench.WrenchSensor`), the safety limits at every physics sub-step, and the
observation. :class:`sim.insertion.env.InsertionEnv` is the task on top of it: the
parameters, the pre-insertion pose, the Cartesian command through the IK, and the recording.
Its base classes: the delay line of the command latency
(:class:`sim.insertion.command_latency.CommandDelayLine`) and the episode log with the
protocol's accessors (:class:`sim.insertion.episode_log.InsertionEpisodeLog`).

Two implementations of one control tick at 1 kHz: the NumPy one (:meth:`_advance`) and the
numba kernels of :mod:`sim.insertion.kernels` (:meth:`_advance_compiled`); they perform the
same operations in the same order and raise the same errors with the same messages. Below
1 kHz the sub-steps run in NumPy, and with numba (``compiled=None``, first-order filter)
each sub-step's fault screen, filter update and limit screens are one compiled call
(:func:`sim.insertion.kernels.substep_screen`) that only flags: the NumPy checks run where
it flags, so the simulation, the stops, their messages and their sub-step are bit for bit
those of the NumPy sub-steps (``tests/test_insertion_kernels.py``).

Fault model (every path):

- a :class:`SimulationFault` from the physics *latches*: ``_fault`` keeps the reason and
  every further step is refused (with a ``SimulationFault``) until ``reset()``, as a
  protective stop is; MuJoCo is never asked to step a poisoned state, which can crash the
  interpreter;
- a state written into ``data`` that MuJoCo cannot step (non-finite or ``|qpos| > 1e10``,
  ``|qvel| > 1e3``) is refused before ``mj_step`` by
  :meth:`sim.faults.PhysicsGuard.check_before_step`;
- force, torque, joint position, joint speed and workspace limits are checked after every
  physics step, also between the ticks of a slow control rate (a conservative pre-filter
  on the raw reading, then the exact test);
- the clock: ``model.opt.timestep`` must stay the physics step the environment was built
  for (:data:`sim.insertion.scene.PHYSICS_DT`; checked at construction, at reset and before
  every control period, one attribute read), and every period must advance ``data.time``
  (a ``data.time`` poked to NaN, -inf or 1e300 would not move): either is a latched
  :class:`SimulationFault` naming ``timestep`` or ``data.time``, so a loop waiting on
  ``env.t`` cannot hang.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from numpy.typing import NDArray

import sim.insertion.kernels as _kernels
from sim.culling import ContactCuller
from sim.faults import PhysicsGuard, SafetyLimits, SafetyStop, SimulationFault
from sim.insertion.command_latency import MAX_COMMAND_LATENCY, CommandDelayLine
from sim.insertion.episode_log import InsertionEpisodeLog
from sim.insertion.observation import InsertionObservation
from sim.insertion.scene import check_timestep
from sim.wrench import WrenchSensor

__all__ = ["MAX_COMMAND_LATENCY", "MAX_INITIAL_PENETRATION", "InsertionPhysics"]

#: deepest contact penetration accepted at reset (m); deeper: the peg starts inside a wall
MAX_INITIAL_PENETRATION = 1e-3

_count_nonzero = np.count_nonzero
_pre_step, _post_step = _kernels.pre_step, _kernels.post_step  # None without numba
_substep_screen = _kernels.substep_screen
_GUARD, _SCREEN, _OUT_Q = _kernels.GUARD, _kernels.SCREEN, _kernels.OUT_Q
_WRENCH, _STATE = _kernels.WRENCH, _kernels.STATE


class InsertionPhysics(CommandDelayLine, InsertionEpisodeLog):
    """Per-physics-step mechanics of the insertion (base of ``InsertionEnv``).

    Not used on its own: :class:`sim.insertion.env.InsertionEnv` calls
    :meth:`_setup_physics` and :meth:`_setup_kernels` from its constructor.

    Attributes
    ----------
    model : mujoco.MjModel
    data : mujoco.MjData
        The simulation (poke it as MuJoCo users do; a state that cannot be stepped is
        refused with :class:`SimulationFault`, never stepped).
    guard : sim.faults.PhysicsGuard
    wrench_sensor : sim.wrench.WrenchSensor
    safety : sim.faults.SafetyLimits
    stop_reason : str or None
        Why the robot stopped since the last reset (protective stop, an initial state that
        violates a limit, a latched simulation fault), else None.
    """

    # ------------------------------------------------------------------ setup
    def _setup_physics(
        self,
        model: mujoco.MjModel,
        joint_names: list[str],
        n_sub: int,
        sensor: WrenchSensor,
        safety: SafetyLimits,
        culling: bool,
        entry_z0: float,
    ) -> None:
        """Create the data, the guard and the buffers of the per-step work."""
        self.model = m = model
        try:
            self._timestep = check_timestep(m)  # the step everything below is computed for
        except SimulationFault as exc:
            raise ValueError(f"model: {exc.reason}") from None
        self._opt = m.opt  # read before every period (one attribute read)
        self.data = d = mujoco.MjData(m)
        self.joint_names = list(joint_names)
        self.n_joints = n = len(self.joint_names)
        self._n_sub = int(n_sub)
        qidx = np.array([m.joint(j).qposadr[0] for j in self.joint_names])
        didx = np.array([m.joint(j).dofadr[0] for j in self.joint_names])
        aidx = np.array([m.actuator(j).id for j in self.joint_names])
        if not all(np.array_equal(a, np.arange(n)) for a in (qidx, didx, aidx)):
            raise RuntimeError("robot model: expected the arm's joints/actuators first, in order")
        self._qidx, self._didx = qidx, didx
        self._tcp = m.site("tcp").id
        self.wrench_sensor = sensor
        self._ft_site = sensor.site_id
        self._sadr_f = sensor.adr
        self._filt = sensor.filtered  # the same array, updated in place
        self._ft_update = sensor.update
        self._compensate = sensor.compensate
        self._tool_mass = sensor.tool_mass
        self.guard = PhysicsGuard(m, d)
        self._culler = ContactCuller(m, d) if culling else None
        self._cull_on = self._culler is not None
        self._poses_fresh = False
        self.safety = lim = safety
        self._quat = np.zeros(4)
        self._prev_quat = np.array([1.0, 0.0, 0.0, 0.0])  # hemisphere of the last pose
        g = float(np.linalg.norm(sensor.gravity))
        self._force_prefilter = lim.max_force - self._tool_mass * g
        # |M_tip| <= |tau_s| + |r| |f_s| + (|c| + |r|) m |g| (sim.wrench): a conservative
        # per-sub-step pre-filter of the torque limit on the raw reading
        rn, cn = float(np.linalg.norm(sensor.tip_offset)), float(np.linalg.norm(sensor.tool_com))
        self._torque_prefilter = (
            (lim.max_torque - (cn + rn) * self._tool_mass * g) * (1.0 - 1e-9) - 1e-12,
            rn,
        )
        # the kernels' bounds of [q, |qd|, tcp position] (numba path)
        self._state_lo = np.concatenate([lim.joint_lower, np.full(n, -np.inf), lim.workspace_lower])
        self._state_hi = np.concatenate([lim.joint_upper, lim.max_joint_speed, lim.workspace_upper])
        # the NumPy path's bounds of [q, qd, tcp position], the first 2n + 3 entries of the
        # observation's buffer [q, qd, tcp pose] (|qd| > v  <=>  qd > v or qd < -v, exactly)
        self._x_lo = np.concatenate([lim.joint_lower, -lim.max_joint_speed, lim.workspace_lower])
        self._x_hi = np.concatenate([lim.joint_upper, lim.max_joint_speed, lim.workspace_upper])
        self._x_len = 2 * n + 3
        lo, hi = self._x_lo, self._x_hi  # and their parts, for the sub-steps
        self._x_parts = (lo[:n], hi[:n], lo[n : 2 * n], hi[n : 2 * n], lo[2 * n :], hi[2 * n :])
        self._x_last = np.zeros(2 * n + 3)  # [q, qd, tcp position] of the last observation
        # conservative pre-filter of the wrench limits on |F|^2, |M|^2 (the authoritative
        # test is SafetyLimits.violation, run whenever the pre-filter fires)
        self._f2_pre = lim.max_force**2 * (1.0 - 1e-6)
        self._m2_pre = lim.max_torque**2 * (1.0 - 1e-6)
        self._lo_list = lim.joint_lower.tolist()
        self._hi_list = lim.joint_upper.tolist()
        self._entry_z0 = float(entry_z0)
        # (6, nv) Jacobian buffer: its row blocks are the contiguous (3, nv) outputs
        self._jac6 = np.zeros((6, m.nv))
        self._jac6p = self._jac6[:3]
        self._jac6r = self._jac6[3:]
        # persistent views into the MjData buffers (MuJoCo never reallocates them)
        self._v_qpos = d.qpos[:n]
        self._v_qvel = d.qvel[:n]
        self._v_ctrl = d.ctrl[:n]
        self._v_ft = d.sensordata[self._sadr_f : self._sadr_f + 6]
        self._v_tcp_xpos = d.site_xpos[self._tcp]
        self._v_tcp_xmat = d.site_xmat[self._tcp]
        self._v_ft_xmat = d.site_xmat[self._ft_site]
        self.stop_reason: str | None = None
        self._fault: str | None = None
        self._log: list[InsertionObservation] = []
        self._t0 = 0.0
        self.obs: InsertionObservation | None = None
        self._setup_latency(0)

    def _setup_kernels(self, compiled: bool | None) -> None:
        """Choose the compiled or the NumPy per-tick path and allocate the kernels' buffers."""
        if compiled not in (None, True, False):
            raise ValueError(f"compiled: expected None, True or False, got {compiled!r}")
        self._k_qpos = self.ik.kernel_views()[0]  # the IK's qpos view (None: not contiguous)
        fits = self._n_sub == 1 and self.wrench_sensor.first_order and self._k_qpos is not None
        fits = fits and getattr(self, "_delay", 0) == 0  # the kernels have no command delay
        if compiled and not _kernels.AVAILABLE:
            raise ValueError(
                'compiled: numba is not installed (pip install ".[fast]"), or ASM_NO_NUMBA is set'
            )
        if compiled and not fits:
            raise ValueError(
                "compiled: the kernels cover 1 kHz control with the first-order F/T filter and "
                f"no command latency; this environment runs at {self.control_rate:g} Hz with "
                f"{self.ft_filter!r} and a latency of {getattr(self, '_delay', 0)} ms"
            )
        self.compiled = bool(_kernels.AVAILABLE and fits and compiled is not False)
        # below 1 kHz (NumPy path): the sub-steps' screens in one compiled call, unless the
        # NumPy implementation is asked for
        sensor = self.wrench_sensor
        self._k_screen = None
        if _kernels.AVAILABLE and compiled is None and self._n_sub > 1 and sensor.first_order:
            fpre, (tq, r_tip) = self._force_prefilter**2, self._torque_prefilter
            self._k_screen = _kernels.substep_constants(
                self.guard.max_qvel2, float(sensor.alpha), fpre - 1e-9 * abs(fpre),
                tq - 1e-9 * abs(tq), r_tip, self._x_lo, self._x_hi,
            )  # fmt: skip
        if not self.compiled:
            return
        self._k_work = np.zeros(_kernels.WORK_SIZE)  # kernel scratch
        self._k_out_size = _kernels.out_size(self.n_joints)
        self._k_pre, self._k_post, self._k_kc_post = _kernel_arguments(self)

    # ------------------------------------------------------------------ state
    @property
    def t(self) -> float:
        """Time since reset (s)."""
        return float(self.data.time - self._t0)

    @property
    def q(self) -> NDArray[np.float64]:
        """Current joint positions (rad), shape (n,)."""
        return self.data.qpos[: self.n_joints].copy()

    @property
    def q_command(self) -> NDArray[np.float64]:
        """Current joint position targets of the servos (rad), shape (n,)."""
        return self._q_cmd.copy()

    @property
    def in_contact(self) -> bool:
        """Whether the peg touched the fixture in the last physics step."""
        return bool(self.data.ncon > 0)

    @property
    def n_culled(self) -> int:
        """Hole segments the contact culling switched off for the last physics step."""
        return 0 if self._culler is None else self._culler.n_culled

    def _refuse_if_faulted(self) -> None:
        """Raise :class:`SimulationFault` while a fault is latched (until reset)."""
        if self._fault is not None:
            raise SimulationFault(
                f"a simulation fault is latched ({self._fault}); call reset()", self.t
            )

    def _latch(self, exc: SimulationFault) -> None:
        """Remember a physics fault: further steps are refused until reset."""
        self._fault = exc.reason
        if self.stop_reason is None:
            self.stop_reason = f"simulation fault: {exc.reason}"

    def _clock_fault(self, t_prev: float | None = None, t_new: float | None = None) -> None:
        """Raise the :class:`SimulationFault` of a changed timestep, or of a step that left time.

        Without times: ``model.opt.timestep`` is checked (:func:`sim.insertion.scene.
        check_timestep`); with them, the period from ``t_prev`` to ``t_new`` (s since reset)
        did not advance the clock.
        """
        check_timestep(self.model, self._timestep)
        if t_prev is not None:
            raise SimulationFault(
                f"data.time = {float(self.data.time)!r} s did not advance over the step "
                f"(t = {t_prev!r} -> {t_new!r} s since reset; expected +{self.control_dt:g} s): "
                "a non-finite or absurd data.time; call reset()",
                None,
            )

    def _stop(self, reason: str) -> None:
        self.stop_reason = reason
        d = self.data
        d.ctrl[: self.n_joints] = d.qpos[: self.n_joints]  # brake: hold where it is
        self._q_cmd = d.qpos[: self.n_joints].copy()
        if self._delay:
            self._delay_fill(self._q_cmd)  # the brakes drop the targets in flight
        obs = self._observe()
        if self._log and self._log[-1].t == obs.t:
            self._log[-1] = obs  # same instant: keep the one carrying the stop reason
        else:
            self._log.append(obs)
        raise SafetyStop(reason, self.t)

    def _penetration(self) -> str | None:
        """Describe a contact deeper than MAX_INITIAL_PENETRATION at the current state."""
        d = self.data
        depth = max((-float(c.dist) for c in d.contact[: d.ncon]), default=0.0)
        if depth > MAX_INITIAL_PENETRATION:
            return (
                f"the peg penetrates the fixture by {depth * 1e3:.2f} mm (more than "
                f"{MAX_INITIAL_PENETRATION * 1e3:g} mm): it starts inside a wall"
            )
        return None

    # ------------------------------------------------------------------ one tick
    def _advance(self, q_new: NDArray) -> InsertionObservation:
        """Run one control period towards the joint targets ``q_new`` (NumPy path)."""
        if self.stop_reason is not None:
            raise SafetyStop(f"robot is stopped ({self.stop_reason}); call reset()", self.t)
        if self._opt.timestep != self._timestep:
            self._clock_fault()
        self.guard.check_before_step()
        prev = self.obs
        for v, lo_i, hi_i in zip(q_new.tolist(), self._lo_list, self._hi_list, strict=True):
            if v < lo_i or v > hi_i:
                self._stop_command(q_new)
        q_prev = self._q_cmd
        self._q_cmd = q_new
        if self._n_sub == 1:  # fast path (1 kHz control): the tick-level checks below cover it
            self._v_ctrl[:] = self._delayed(q_new) if self._delay else q_new
            if self._cull_on:
                self._culler.update(self._poses_fresh)
            mujoco.mj_step(self.model, self.data)
            self._poses_fresh = False
            self.guard.check()
            self._ft_update(self._v_ft)
        else:
            self._substeps(q_prev, q_new)
        obs = self._observe()
        if prev is not None and not obs.t > prev.t:  # False for a NaN time too
            self._clock_fault(prev.t, obs.t)
        self._log.append(obs)
        # the limits on the observation that ends the period: a conservative screen, then
        # the exact test (SafetyLimits.violation)
        x = self._x_last
        f2, m2 = self.wrench_sensor.fm2
        if (
            f2 > self._f2_pre
            or m2 > self._m2_pre
            or _count_nonzero(x < self._x_lo)
            or _count_nonzero(x > self._x_hi)
        ):
            reason = self.safety.violation(
                wrench=obs.wrench, q=obs.q, qd=obs.qd, tcp=obs.tcp_pose[:3]
            )
            if reason is not None:
                self._stop(reason)
        return obs

    def _stop_command(self, q_new: NDArray) -> None:
        """Stop for a joint command outside the joint limits (raises SafetyStop)."""
        lo, hi = self.safety.joint_lower, self.safety.joint_upper
        i = int(np.flatnonzero((q_new < lo) | (q_new > hi))[0])
        self._stop(
            f"commanded {self.joint_names[i]} = {q_new[i]:.4f} rad outside the joint limits "
            f"[{lo[i]:.4f}, {hi[i]:.4f}] rad"
        )

    def _substeps(self, q_prev: NDArray, q_new: NDArray) -> None:
        """Run the physics steps of a period below 1 kHz, every limit checked in each."""
        m, d = self.model, self.data
        n, n_sub = self.n_joints, self._n_sub
        ctrl = d.ctrl
        # the interpolated targets of every sub-step, q_prev + (k + 1) dq
        dq = (q_new - q_prev) / n_sub
        targets = np.arange(1.0, n_sub + 1.0)[:, None] * dq
        targets += q_prev
        cull = self._culler.update if self._cull_on else None
        kc = self._k_screen
        guard, screen = self.guard, _substep_screen
        args = (d.qvel, d.qpos, self._v_ft, self._filt, self._v_tcp_xpos, kc)
        delayed = self._delayed if self._delay else None
        for k in range(n_sub):
            ctrl[:n] = targets[k] if delayed is None else delayed(targets[k])
            if cull is not None:
                cull(self._poses_fresh)
            mujoco.mj_step(m, d)
            self._poses_fresh = False
            # the compiled screen flags a fault or a limit that may be violated, and the NumPy
            # checks decide; without it (kc None) every NumPy check runs
            flags = (
                _GUARD | _WRENCH | _STATE
                if kc is None
                else screen(guard.warnings, guard.counts, *args)
            )
            if flags:
                self._screen_substep(flags)

    def _screen_substep(self, flags: int) -> None:
        """Run the NumPy sub-step checks selected by ``flags`` (``GUARD``: all of them).

        ``GUARD``: the fault check and the filter update, then every limit screen; else the
        compiled screen has updated the filter, and ``WRENCH`` / ``STATE`` select the wrench
        pre-filter and the exact tests, or the exact joint and workspace test.
        """
        lim, filt = self.safety, self._filt
        if flags & _GUARD:
            self.guard.check()  # raises SimulationFault, or a false alarm of the screen
            self._ft_update(self._v_ft)
            flags = _WRENCH | _STATE
        if flags & _WRENCH:
            f, tq = filt[:3], filt[3:]
            tq_bound, r_tip = self._torque_prefilter
            f2 = float(f.dot(f))
            if (
                f2 > self._force_prefilter**2
                or math.sqrt(float(tq.dot(tq))) + r_tip * math.sqrt(f2) > tq_bound
            ):
                w, _ = self._compensate(self._v_ft_xmat, filt)
                reason = lim.violation(wrench=w)
                if reason is not None:
                    self._stop(reason)
        if flags & _STATE:
            # joints and the tool centre point (its pose of this step's start, from mj_step)
            vq, vv, tcp = self._v_qpos, self._v_qvel, self._v_tcp_xpos
            jl, ju, vmin, vmax, wl, wu = self._x_parts
            if (
                _count_nonzero(vq < jl)
                or _count_nonzero(vq > ju)
                or _count_nonzero(vv > vmax)
                or _count_nonzero(vv < vmin)
                or _count_nonzero(tcp < wl)
                or _count_nonzero(tcp > wu)
            ):
                reason = lim.violation(q=vq, qd=vv, tcp=tcp)
                if reason is not None:
                    self._stop(reason)

    def _advance_compiled(self, pose: NDArray) -> InsertionObservation | None:
        """One control period towards a pose with the numba kernels (1 kHz).

        Returns None when the kernel found an error: the caller re-runs the NumPy check that
        raises it (the same messages on both paths).
        """
        m, d, ik = self.model, self.data, self.ik
        if self._opt.timestep != self._timestep:
            self._clock_fault()
        q_cmd = self._q_cmd
        self._k_qpos[:] = q_cmd  # the IK's qpos view (contiguous on this path)
        mujoco.mj_kinematics(ik.model, ik.data)
        q_new = np.empty(self.n_joints)
        code, n_off = _pre_step(pose, d.qpos, d.qvel, q_cmd, q_new, *self._k_pre)
        if code:
            if code == 1 or code == 2:
                return None
            if code == 4:
                return self._advance(q_cmd)  # raises "stopped", or the state's fault
            return self._advance(q_new)  # code 3: records the joint-limit stop
        if self.stop_reason is not None:
            return self._advance(q_new)  # refuses to move
        if n_off >= 0:
            self._culler.set_by_kernel(n_off)
        self._q_cmd = q_new
        self._v_ctrl[:] = q_new
        mujoco.mj_step(m, d)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_jacSite(m, d, self._jac6p, self._jac6r, self._tcp)
        self._poses_fresh = True
        guard = self.guard  # the fault screen, filter, wrench and observation
        out = np.empty(self._k_out_size)
        flags = _post_step(guard.warnings, guard.counts, *self._k_post, out, self._k_kc_post)
        if flags & _GUARD:
            guard.check()  # raises SimulationFault, or clears a false alarm of the screen
        n, oq = self.n_joints, _OUT_Q
        obs = InsertionObservation(
            float(d.time - self._t0),
            out[oq : oq + n],
            out[oq + n : oq + 2 * n],
            out[0:7],
            out[7:13],
            out[13:19],
            out[19:25],
            out[oq + 2 * n :].reshape(6, n),
            self._entry_z0 - float(out[2]),
            self.stop_reason,
        )
        prev = self.obs
        if prev is not None and not obs.t > prev.t:  # False for a NaN time too
            self._clock_fault(prev.t, obs.t)
        self.obs = obs
        self._log.append(obs)
        if flags & _SCREEN:
            reason = self.safety.violation(
                wrench=obs.wrench, q=obs.q, qd=obs.qd, tcp=obs.tcp_pose[:3]
            )
            if reason is not None:
                self._stop(reason)
        return obs

    def _observe(self) -> InsertionObservation:
        m, d = self.model, self.data
        n = self.n_joints
        mujoco.mj_kinematics(m, d)
        self._poses_fresh = True
        mujoco.mj_comPos(m, d)
        mujoco.mj_jacSite(m, d, self._jac6p, self._jac6r, self._tcp)
        jac = self._jac6[:, :n].copy()
        # one buffer [q (n), qd (n), tcp pose (7)]: its first 2n + 3 entries are screened
        buf = np.empty(2 * n + 7)
        q, qd, pose = buf[:n], buf[n : 2 * n], buf[2 * n :]
        q[:] = self._v_qpos
        qd[:] = self._v_qvel
        pose[:3] = self._v_tcp_xpos
        self._x_last = buf[: self._x_len]
        quat = self._quat
        mujoco.mju_mat2Quat(quat, self._v_tcp_xmat)
        qw, qx, qy, qz = quat.tolist()
        pw, px, py, pz = self._prev_quat.tolist()
        if qw * pw + qx * px + qy * py + qz * pz < 0.0:  # keep the hemisphere
            qw, qx, qy, qz = -qw, -qx, -qy, -qz
        pose[3:] = self._prev_quat[:] = (qw, qx, qy, qz)
        w, ww = self._compensate(self._v_ft_xmat, self._filt)
        obs = InsertionObservation(
            float(d.time - self._t0),
            q,
            qd,
            pose,
            jac.dot(qd),
            w,
            ww,
            jac,
            self._entry_z0 - float(pose[2]),
            self.stop_reason,
        )
        self.obs = obs
        return obs


def _kernel_arguments(env: InsertionPhysics) -> tuple[tuple, tuple, NDArray[np.float64]]:
    """Return the kernels' arguments that never change (persistent views, buffers, constants).

    Returns
    -------
    pre : tuple
        :func:`sim.insertion.kernels.pre_step`'s arguments after ``q_new``.
    post : tuple
        :func:`sim.insertion.kernels.post_step`'s arguments between the warning counters
        and ``out``.
    kc_post : ndarray
        Its constants (:func:`sim.insertion.kernels.post_constants`).
    """
    ik, d, lim, n, sensor = env.ik, env.data, env.safety, env.n_joints, env.wrench_sensor
    if env._culler is not None:  # persistent views into MjData, and the planes
        args = env._culler.kernel_args()
        views, planes = args[:4], args[4:]
    else:  # placeholders of the same types
        views = (np.zeros(3), np.zeros(9), np.zeros(3), np.zeros(9))
        planes = (0.0, 0.0, np.zeros((2, 0)), np.zeros(0), np.zeros(0, dtype=np.intp))
    guard = env.guard
    kc_pre = _kernels.pre_constants(
        ik.damping2, ik.max_step, env._cull_on, planes[0], planes[1], guard.max_qpos2,
        guard.max_qvel2, lim.joint_lower, lim.joint_upper, planes[2], planes[3],
    )  # fmt: skip
    kc_post = _kernels.post_constants(
        guard.max_qvel2, float(sensor.alpha), sensor.tool_mass, env._f2_pre,
        env._m2_pre, n, sensor.gravity, sensor.tool_com, sensor.tip_offset,
        env._state_lo, env._state_hi,
    )  # fmt: skip
    _, xpos, xmat = ik.kernel_views()
    pre = (xpos, xmat, env._jac6, env._k_work, kc_pre, *views)
    pre += (planes[4], env.model.geom_conaffinity)
    post = (d.qvel, d.qpos, env._v_ft, env._filt, env._v_tcp_xpos)
    post += (env._v_tcp_xmat, env._v_ft_xmat, env._prev_quat, env._jac6)
    return pre, post, kc_post
