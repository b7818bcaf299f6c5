"""The scripted, compliant teacher of the plain bore: its style, its draw and its hand.

The teacher plays the human of Kramberger et al. 2016, §III-A: it guides the peg through an
admittance law on top of the robot's stiff position control (the hand yields to the forces
it feels), with seeded, human-like variability:

- the hand aims at a point slightly off the hole axis (a lateral misjudgement ``offset``, m)
  and holds the peg with a small tilt (``tilt``, rad); the hand is compliant around that aim
  (lateral stiffness ``hand_stiffness``, N/m; rotational compliance), so the peg finds the
  hole on the chamfer and then rides along one side of the bore with friction;
- it descends at a speed that varies smoothly (``speed``, m/s, modulated by a slow random
  sinusoid), slows where the bore resists (axial admittance), may pause briefly, slows down
  in the last ``slow_zone`` before the bottom it knows is there, and
- presses lightly on the bottom (``press_force``, N, force-controlled) for ``press_time`` s.

:class:`CompliantHand` is also the hand of the reactive teacher (:mod:`sim.insertion.teacher`),
which replaces its axial law; :func:`sim.insertion.demonstrator.demonstrate` runs either.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["CompliantHand", "TeacherStyle", "sample_style"]

DRIFT_HABIT = (0.008, 0.018)
DRIFT_SPREAD = 0.1
PAUSE_PROBABILITY = 0.1
SPEED_SPREAD = 0.04
WOBBLE_RANGE = (0.03, 0.08)
PRESS_TIME_HABIT = (0.15, 0.22)


@dataclass(frozen=True)
class TeacherStyle:
    """Parameters of one demonstration (drawn by :func:`sample_style`).

    Attributes
    ----------
    speed : float
        Nominal descent speed in the bore (m/s).
    speed_wobble : float
        Relative amplitude of the slow speed modulation.
    wobble_freq, wobble_phase : float
        Its frequency (Hz) and phase (rad).
    offset : ndarray of shape (2,)
        Lateral aim error of the hand (m, world x/y).
    tilt : ndarray of shape (2,)
        Tilt of the hand about world x/y (rad).
    hand_stiffness : float
        Lateral stiffness of the hand around its aim (N/m).
    press_force : float
        Force pressed on the bottom (N).
    press_time : float
        Time held on the bottom (s).
    pause_at : float
        Insertion depth at which the teacher pauses (m; negative: no pause).
    pause_time : float
        Length of the pause (s).
    slow_zone : float
        Distance above the bottom over which the teacher slows down (m).
    drift : float
        The hand pushes along a line tilted by this angle (rad) from the hole axis, towards
        its aim offset: the aim moves sideways by ``drift`` per metre of insertion, so the
        peg is pressed harder against the wall, and the friction along the bore grows, the
        deeper it goes.

    Examples
    --------
    >>> from sim.insertion.scripted_teacher import TeacherStyle
    >>> style = TeacherStyle()
    >>> print(style.speed, style.press_force, style.hand_stiffness)
    0.04 10.0 4000.0
    """

    speed: float = 0.04
    speed_wobble: float = 0.1
    wobble_freq: float = 0.7
    wobble_phase: float = 0.0
    offset: tuple[float, float] = (0.001, 0.0)
    tilt: tuple[float, float] = (0.0, 0.0)
    hand_stiffness: float = 4000.0
    press_force: float = 10.0
    press_time: float = 0.4
    pause_at: float = -1.0
    pause_time: float = 0.0
    slow_zone: float = 0.02
    drift: float = 0.0


def sample_style(
    rng: np.random.Generator, depth: float, habit_rng: np.random.Generator | None = None
) -> TeacherStyle:
    """Human-like variability of one demonstration at hole depth ``depth`` (m).

    A teacher has habits that persist over a session (the side it misjudges the hole to, how
    far, how it tilts the peg, its pace, where it starts to slow down before the bottom, how
    hard and how long it presses), drawn from ``habit_rng``, and varies a little from one
    demonstration to the next (drawn from ``rng``): the paper's library needs recordings that
    change smoothly with the query. The timing habits matter most: the progress ``s`` at
    which the peg lands on the bottom (the step of ``Fz`` from friction to the press) is
    ``1 - (press time) / T``; when the slow-down zone and the press time were drawn afresh
    for every demonstration (and a pause in 30 % of them), that step jumped back and forth
    between neighbouring depths and the generalized profile blurred it into two half steps.
    Now they are habits with a few per cent of per-demonstration spread (speed 4 %, speed
    modulation 3-8 %, pauses in 10 % of the demonstrations), and the press on the bottom
    is a short seating push (0.15-0.22 s; it was 0.3-0.45 s): between the 4 and 6 cm
    demonstrations that step moved by 0.05 in ``s``, and the generalized profile at 5 cm,
    two half steps, was tracked worse than the nearest demonstration's single step.

    Parameters
    ----------
    rng : numpy.random.Generator
        Per-demonstration variability.
    depth : float
        Hole depth (m), for the position of an optional pause.
    habit_rng : numpy.random.Generator, optional
        The session's habits; default: drawn from ``rng`` too.

    Examples
    --------
    >>> import numpy as np
    >>> from sim.insertion.scripted_teacher import TeacherStyle, sample_style
    >>> style = sample_style(np.random.default_rng(0), depth=0.13)
    >>> print(isinstance(style, TeacherStyle), 0.02 < style.speed < 0.06)
    True True
    """
    h = rng if habit_rng is None else habit_rng
    ang0 = h.uniform(0.0, 2.0 * np.pi)
    r0 = h.uniform(0.7e-3, 1.3e-3)
    tang0 = h.uniform(0.0, 2.0 * np.pi)
    tmag0 = h.uniform(0.0, 0.003)
    v0 = h.uniform(0.035, 0.05)
    f0 = h.uniform(8.0, 12.0)
    k0 = h.uniform(3000.0, 5000.0)
    drift0 = h.uniform(DRIFT_HABIT[0], DRIFT_HABIT[1])
    sz0 = h.uniform(0.015, 0.022)
    tp0 = h.uniform(*PRESS_TIME_HABIT)
    ang = ang0 + rng.normal(0.0, 0.15)
    r = r0 * float(np.clip(1.0 + rng.normal(0.0, 0.1), 0.7, 1.3))
    tang = tang0 + rng.normal(0.0, 0.3)
    tmag = tmag0 * float(np.clip(1.0 + rng.normal(0.0, 0.2), 0.5, 1.5))
    pause = rng.random() < PAUSE_PROBABILITY
    return TeacherStyle(
        speed=float(v0 * np.clip(1.0 + rng.normal(0.0, SPEED_SPREAD), 0.8, 1.2)),
        speed_wobble=float(rng.uniform(*WOBBLE_RANGE)),
        wobble_freq=float(rng.uniform(0.4, 1.0)),
        wobble_phase=float(rng.uniform(0.0, 2.0 * np.pi)),
        offset=(float(r * np.cos(ang)), float(r * np.sin(ang))),
        tilt=(float(tmag * np.cos(tang)), float(tmag * np.sin(tang))),
        hand_stiffness=float(k0 * np.clip(1.0 + rng.normal(0.0, 0.05), 0.85, 1.15)),
        press_force=float(f0 * np.clip(1.0 + rng.normal(0.0, 0.08), 0.8, 1.2)),
        press_time=float(tp0 * np.clip(1.0 + rng.normal(0.0, 0.05), 0.85, 1.15)),
        pause_at=float(rng.uniform(0.3, 0.7) * depth) if pause else -1.0,
        pause_time=float(rng.uniform(0.1, 0.2)) if pause else 0.0,
        slow_zone=float(sz0 * np.clip(1.0 + rng.normal(0.0, 0.03), 0.9, 1.1)),
        drift=float(drift0 * np.clip(1.0 + rng.normal(0.0, DRIFT_SPREAD), 0.7, 1.3)),
    )


def _quat_from_rotvec(v: np.ndarray) -> np.ndarray:
    """Return the unit quaternion ``exp(v / 2)`` of a rotation vector ``v`` (rad), (w, x, y, z).

    Kept instead of :func:`asm.quaternion.qexp` (``qexp(v / 2)`` agrees to 1e-17): its
    operation order, ``sin(|v|/2) v / |v|``, is part of the seeded library -- with ``qexp``
    the held-out demonstrations of the experiment change at round-off and so its tables.
    """
    a = float(np.linalg.norm(v))
    if a < 1e-15:
        return np.array([1.0, 0.5 * v[0], 0.5 * v[1], 0.5 * v[2]]) / np.sqrt(
            1.0 + 0.25 * float(v @ v)
        )
    return np.concatenate([[np.cos(0.5 * a)], np.sin(0.5 * a) * v / a])


class CompliantHand:
    """The teacher's compliant hand on top of the robot's position control.

    Lateral admittance around a drifting aim, rotational admittance around the tilted hand
    and the axial phases approach -> insert -> press; :meth:`update` advances the command by
    one control period from an observation.
    """

    C_LAT = 0.0003  # m/(N s): lateral yield rate (loop rate c_lat * servo stiffness < 100/s)
    C_ROT = 0.01  # rad/(N m s): loop rate c_rot * wrist stiffness (~8e3 N m/rad) < 100/s
    K_TILT = 3.0  # 1/s
    C_AX = 0.0015  # m/(N s): axial yield rate while sliding
    C_PRESS = 0.0003  # m/(N s): force control on the bottom
    APPROACH_SPEED = 0.02  # m/s

    def __init__(self, st: TeacherStyle, env, obs, depth: float) -> None:
        self.st = st
        self.dt = env.control_dt
        entry = env.hole_entry_pose[:3]
        self.bottom_z = entry[2] - depth
        aim0 = entry[:2] + np.asarray(st.offset)
        off = np.asarray(st.offset, dtype=np.float64)
        drift_dir = off / max(float(np.linalg.norm(off)), 1e-12)
        q_bias = _quat_from_rotvec(np.array([st.tilt[0], st.tilt[1], 0.0]))
        self.cmd = obs.tcp_pose.copy()
        self.cmd_q = tuple(self.cmd[3:].tolist())
        # 1/s: pull to the aim -> stiffness K = k_aim / c_lat
        self.k_aim = st.hand_stiffness * self.C_LAT
        self.phase = "approach"
        self.t_phase = 0.0
        self.paused_done = st.pause_at < 0
        self.pause_left = st.pause_time
        self.q_bias = tuple(q_bias.tolist())
        self.aim0 = tuple(aim0.tolist())
        self.drift_dir = tuple(drift_dir.tolist())

    def update(self, obs) -> bool:
        """Advance the command by one period from ``obs``; True when the press is over."""
        fx, fy, fz, mx, my, mz = obs.wrench_world.tolist()
        self._lateral(obs, fx, fy)
        self._rotate(mx, my, mz)
        return self._axial(obs, fz)

    def _lateral(self, obs, fx: float, fy: float) -> None:
        # lateral hand compliance around the (drifting) aim
        st, dt, cmd = self.st, self.dt, self.cmd
        aim0x, aim0y = self.aim0
        dirx, diry = self.drift_dir
        shift = st.drift * max(obs.insertion_depth, 0.0)
        cmd[0] += dt * (self.C_LAT * fx + self.k_aim * (aim0x + dirx * shift - cmd[0]))
        cmd[1] += dt * (self.C_LAT * fy + self.k_aim * (aim0y + diry * shift - cmd[1]))

    def _rotate(self, mx: float, my: float, mz: float) -> None:
        # rotational compliance around the tilted hand: omega = c_rot M + k_tilt log(qb q*)
        dt, c_rot, k_tilt = self.dt, self.C_ROT, self.K_TILT
        qb_w, qb_x, qb_y, qb_z = self.q_bias
        cw, cx, cy, cz = self.cmd_q
        ew = qb_w * cw + qb_x * cx + qb_y * cy + qb_z * cz  # q_bias * conj(cmd_q)
        ex = -qb_w * cx + qb_x * cw - qb_y * cz + qb_z * cy
        ey = -qb_w * cy + qb_x * cz + qb_y * cw - qb_z * cx
        ez = -qb_w * cz - qb_x * cy + qb_y * cx + qb_z * cw
        sgn = 2.0 * k_tilt if ew >= 0 else -2.0 * k_tilt
        ox = c_rot * mx + sgn * ex
        oy = c_rot * my + sgn * ey
        oz = c_rot * mz + sgn * ez
        # cmd_q <- exp(omega dt / 2) * cmd_q (first order; renormalised)
        hx, hy, hz = 0.5 * dt * ox, 0.5 * dt * oy, 0.5 * dt * oz
        nw = cw - hx * cx - hy * cy - hz * cz
        nx = cx + hx * cw + hy * cz - hz * cy
        ny = cy - hx * cz + hy * cw + hz * cx
        nz = cz + hx * cy - hy * cx + hz * cw
        inv = 1.0 / math.sqrt(nw * nw + nx * nx + ny * ny + nz * nz)
        self.cmd_q = (nw * inv, nx * inv, ny * inv, nz * inv)

    def _axial(self, obs, fz: float) -> bool:
        st, dt, cmd, c_ax = self.st, self.dt, self.cmd, self.C_AX
        t = obs.t
        remaining = obs.tcp_pose[2] - self.bottom_z
        if self.phase == "approach":
            # the hand yields to the chamfer's reaction as well
            cmd[2] += min(-self.APPROACH_SPEED * dt + c_ax * max(fz - 12.0, 0.0) * dt, 0.0)
            if obs.insertion_depth > 0.004:
                self.phase = "insert"
        if self.phase == "insert":
            wob = math.sin(2 * math.pi * st.wobble_freq * t + st.wobble_phase)
            v = st.speed * (1.0 + st.speed_wobble * wob)
            if remaining < st.slow_zone:
                v *= max(0.12, remaining / st.slow_zone)
            if not self.paused_done and obs.insertion_depth >= st.pause_at:
                v = 0.0
                self.pause_left -= dt
                if self.pause_left <= 0:
                    self.paused_done = True
            # the hand yields to the axial resistance
            dz = -v * dt + c_ax * max(fz - 6.0, 0.0) * dt  # pushes through friction
            cmd[2] += min(dz, 0.0)
            if fz > 0.5 * st.press_force and remaining < 0.0005:
                self.phase = "press"
                self.t_phase = t
        elif self.phase == "press":
            cmd[2] += dt * self.C_PRESS * (fz - st.press_force)
            if t - self.t_phase >= st.press_time:
                return True
        return False

    def command(self):
        """Return the pose command ``[x, y, z, qw, qx, qy, qz]`` (the hand's own array)."""
        self.cmd[3:] = self.cmd_q
        return self.cmd
