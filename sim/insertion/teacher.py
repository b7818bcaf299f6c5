"""A teacher that reacts to what it feels: it slows down where the push force rises.

The scripted teacher of :mod:`sim.insertion.scripted_teacher` slows down over a fixed zone above
the bottom it knows is there. A person guiding a peg does not: they push at a pace of their
own and ease off when the peg resists, and stop when it stops. This teacher keeps the
scripted one's compliant hand (lateral and rotational admittance,
:class:`sim.insertion.scripted_teacher.CompliantHand`) and replaces its axial behaviour by a
force-reactive speed law,

    v = v_trial (1 + w sin(2 pi f t + phi)) * clip(1 - F_ax / F_comfort, r_min, 1),

with ``F_ax = max(Fz, 0)`` the measured axial resistance (N, environment on peg, filtered;
friction along the bore and the bottom both push it up) and ``F_comfort`` a stated
comfortable push force: at ``F_ax = F_comfort / 2`` the hand moves at half its pace; above
``F_comfort`` it yields (the axial admittance of the scripted hand). It takes the bottom to
be where the peg stalls under a push: ``F_ax`` above half the press force while the tool has
moved less than 0.1 mm in the last 50 ms, within 2 mm of the depth it built the hole to. A
stall higher up (a jam) makes it back off 1 mm and push again (at most ``max_retries``).
The approach is segmented away as in the paper (:func:`sim.insertion.demonstrator.demonstrate`:
the recording starts where the peg engages the bore).

Trial-to-trial variability (stated numbers; *assumptions*, no measurement of human teachers
of this task was found: :mod:`sim.insertion.sensitivity` sweeps a common scale ``variability``
over them, 1 = the values below):

==========================  ==========  ===========================================
quantity                    nominal     spread per demonstration (x variability)
==========================  ==========  ===========================================
descent pace ``speed``      0.04 m/s    10 % (normal, clipped at +-30 %)
pace modulation ``w``       5 %         uniform 0 ... 10 %, 0.4-1.0 Hz
lateral aim error           1.0 mm      30 % of its radius, 0.15 rad of its direction
lateral wobble              0.2 mm      amplitude 0 ... 0.4 mm, 0.3-1.0 Hz
press on the bottom         10 N        15 %
press time                  0.2 s       10 %
tilt in the hand            1.5 mrad    50 %
comfortable push force      15 N        none (a fixed assumption)
==========================  ==========  ===========================================

The landing and the dwell (issue of the papers' protocol: the two values that decide the
force spike at the bottom, which the generalization must blend between depths). No
measurement of how fast a person guiding a peg meets a bottom they cannot see, or how long
they rest on it, was found. What is known about braking before a contact: people reaching
for an object decelerate so that the time to contact ``tau = gap / closing speed`` falls at
a nearly constant rate (Lee, "A theory of visual control of braking based on information
about time-to-collision", *Perception* 5(4):437-459, 1976; for reaching, Zaal and Bootsma,
*J. Motor Behavior* 27(3):193-207, 1995, and Hopkins, Churchill, Vogt and Rönnqvist,
*J. Motor Behavior* 36(1):3-12, 2004, who find it with and without sight of the target).
``d tau / dt = -1/2`` is constant deceleration, a stop just at the contact. So:

- ``landing_speed`` (:class:`sim.insertion.plates.PhysicsOptions`): the fraction of its
  pace the teacher still has when it meets the bottom. Below 1 it brakes over the last
  :data:`LANDING_ZONE` (5 mm, an assumption) above the depth it built the hole to, at
  constant deceleration (Lee's ``-1/2``: ``v = v_trial sqrt(gap / zone)``), floored at
  ``landing_speed`` (the depth it knows is the nominal one: the plates' thickness errors
  move the real bottom). The default 1 (no braking) is an **assumption**, the one the
  experiments always used; :mod:`sim.insertion.sensitivity` sweeps it.
- ``press_time``: the nominal dwell on the bottom (0.2 s below, an **assumption**), swept.

The nominal pace, press force and hand stiffness (4000 N/m) are the middles of the scripted
teacher's habit ranges, so the two teachers differ in the speed law, not in their pace. The
session's habits (the side the aim errs to, the tilt's direction) follow from ``habit_rng``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sim.insertion.scripted_teacher import CompliantHand, TeacherStyle

__all__ = [
    "COMFORT_FORCE",
    "LANDING_ZONE",
    "ReactiveHand",
    "ReactiveStyle",
    "landing_scale",
    "reactive_speed",
    "sample_reactive_style",
]

#: comfortable axial push force of the teacher (N; an assumption)
COMFORT_FORCE = 15.0
#: height above the known bottom over which a braking teacher decelerates (m; an assumption)
LANDING_ZONE = 0.005
#: slowest pace as a fraction of the nominal one
MIN_SPEED_FRACTION = 0.1
#: (nominal, relative spread) of the per-demonstration quantities (see the module)
SPREADS = {
    "speed": (0.04, 0.10),
    "offset": (1.0e-3, 0.30),
    "press_force": (10.0, 0.15),
    "press_time": (0.2, 0.10),
    "tilt": (1.5e-3, 0.50),
}
#: lateral wobble amplitude (m) at variability 1: uniform 0 ... 2 x this
LATERAL_WOBBLE = 0.2e-3
#: pace modulation (relative) at variability 1: uniform 0 ... 2 x this
SPEED_WOBBLE = 0.05


def reactive_speed(
    fz: float | np.ndarray,
    speed: float,
    comfort_force: float = COMFORT_FORCE,
    min_fraction: float = MIN_SPEED_FRACTION,
) -> float | np.ndarray:
    """Return the teacher's descent speed for a measured axial force.

    Parameters
    ----------
    fz : float or ndarray
        Axial force, environment on peg (N; positive resists the descent).
    speed : float
        The pace without resistance (m/s).
    comfort_force : float, default=15.0
        Force at which the pace would reach zero (N).
    min_fraction : float, default=0.1
        Slowest pace as a fraction of ``speed``.

    Returns
    -------
    float or ndarray
        ``speed * clip(1 - max(fz, 0) / comfort_force, min_fraction, 1)`` (m/s).

    Examples
    --------
    >>> from sim.insertion.teacher import reactive_speed
    >>> [round(reactive_speed(fz, speed=0.04), 4) for fz in (0.0, 7.5, 15.0, 30.0)]
    [0.04, 0.02, 0.004, 0.004]
    """
    if not comfort_force > 0:
        raise ValueError(f"comfort_force: expected > 0 N, got {comfort_force!r}")
    scale = np.clip(1.0 - np.maximum(fz, 0.0) / comfort_force, min_fraction, 1.0)
    return speed * scale if np.ndim(scale) else speed * float(scale)


@dataclass(frozen=True)
class ReactiveStyle(TeacherStyle):
    """A :class:`TeacherStyle` with the reactive teacher's own fields.

    Attributes
    ----------
    comfort_force : float
        Comfortable push force (N).
    lateral_wobble : float
        Amplitude of a slow lateral sway of the aim (m).
    lateral_freq, lateral_phase : float
        Its frequency (Hz) and phase (rad).
    lateral_dir : tuple of float
        Its direction (unit vector, world x/y).
    max_retries : int
        Back-offs allowed after a jam.
    landing_speed : float
        Fraction of the pace left at the bottom it knows (1: no braking, see the module).

    Examples
    --------
    >>> from sim.insertion.teacher import ReactiveStyle
    >>> style = ReactiveStyle()
    >>> print(style.speed, style.press_force)
    0.04 10.0
    """

    comfort_force: float = COMFORT_FORCE
    lateral_wobble: float = 0.0
    lateral_freq: float = 0.5
    lateral_phase: float = 0.0
    lateral_dir: tuple[float, float] = (1.0, 0.0)
    max_retries: int = 3
    landing_speed: float = 1.0


def _spread(
    rng: np.random.Generator, key: str, variability: float, nominal: float | None = None
) -> float:
    base, rel = SPREADS[key]
    base = base if nominal is None else nominal
    return float(base * np.clip(1.0 + variability * rel * rng.normal(), 0.3, 1.7))


def landing_scale(gap: float, landing_speed: float, zone: float = LANDING_ZONE) -> float:
    """Return the braking teacher's pace factor at ``gap`` above the bottom it knows.

    Parameters
    ----------
    gap : float
        Height of the tool above the known bottom (m; at or below 0: on it).
    landing_speed : float
        Fraction of the pace left at the bottom, in (0, 1]; 1: no braking.
    zone : float, default=LANDING_ZONE
        Height over which it brakes (m).

    Returns
    -------
    float
        ``max(sqrt(gap / zone), landing_speed)`` inside the zone, 1 above it: constant
        deceleration to the bottom (Lee 1976's ``d tau / dt = -1/2``), floored.

    Examples
    --------
    >>> from sim.insertion.teacher import landing_scale
    >>> [round(landing_scale(gap, landing_speed=0.25), 3) for gap in (0.01, 0.005, 0.0025, 0.0)]
    [1.0, 1.0, 0.707, 0.25]
    """
    if landing_speed >= 1.0 or gap >= zone:
        return 1.0
    return max(math.sqrt(max(gap, 0.0) / zone), landing_speed)


def sample_reactive_style(
    rng: np.random.Generator,
    depth: float,
    habit_rng: np.random.Generator | None = None,
    variability: float = 1.0,
    *,
    landing_speed: float = 1.0,
    press_time: float | None = None,
) -> ReactiveStyle:
    """Draw one demonstration's style (the module's table, spreads times ``variability``).

    Parameters
    ----------
    rng : numpy.random.Generator
        Per-demonstration variability.
    depth : float
        Hole depth (m; unused by the draw, kept for the signature of ``sample_style``).
    habit_rng : numpy.random.Generator, optional
        The session's habits (aim and tilt directions); default ``rng``.
    variability : float, default=1.0
        Scale of every spread (0: every demonstration at the nominal values).
    landing_speed : float, default=1.0
        Fraction of the pace left at the bottom (:func:`landing_scale`; 1: no braking).
    press_time : float, optional
        Nominal dwell on the bottom (s); default the module's 0.2 s. Its spread is the
        table's either way (the same random draws: only the nominal changes).

    Returns
    -------
    ReactiveStyle

    Examples
    --------
    >>> import numpy as np
    >>> from sim.insertion.teacher import ReactiveStyle, sample_reactive_style
    >>> style = sample_reactive_style(np.random.default_rng(0), depth=0.13)
    >>> print(isinstance(style, ReactiveStyle), 0.02 < style.speed < 0.06)
    True True
    """
    if not (math.isfinite(variability) and variability >= 0):
        raise ValueError(f"variability: expected >= 0, got {variability!r}")
    del depth
    h = rng if habit_rng is None else habit_rng
    ang0, tang0, lat0 = h.uniform(0.0, 2.0 * np.pi, 3)
    v = variability
    ang = ang0 + v * 0.15 * rng.normal()
    r = _spread(rng, "offset", v)
    tmag = _spread(rng, "tilt", v)
    tang = tang0 + v * 0.3 * rng.normal()
    lat = lat0 + v * 0.3 * rng.normal()
    return ReactiveStyle(
        speed=_spread(rng, "speed", v),
        speed_wobble=float(rng.uniform(0.0, 2.0 * SPEED_WOBBLE * v)),
        wobble_freq=float(rng.uniform(0.4, 1.0)),
        wobble_phase=float(rng.uniform(0.0, 2.0 * np.pi)),
        offset=(float(r * np.cos(ang)), float(r * np.sin(ang))),
        tilt=(float(tmag * np.cos(tang)), float(tmag * np.sin(tang))),
        hand_stiffness=4000.0,
        press_force=_spread(rng, "press_force", v),
        press_time=_spread(rng, "press_time", v, press_time),
        slow_zone=0.0,
        drift=0.0,
        comfort_force=COMFORT_FORCE,
        lateral_wobble=float(rng.uniform(0.0, 2.0 * LATERAL_WOBBLE * v)),
        lateral_freq=float(rng.uniform(0.3, 1.0)),
        lateral_phase=float(rng.uniform(0.0, 2.0 * np.pi)),
        lateral_dir=(float(np.cos(lat)), float(np.sin(lat))),
        landing_speed=float(landing_speed),
    )


class ReactiveHand(CompliantHand):
    """The scripted teacher's compliant hand with the force-reactive axial law.

    Parameters
    ----------
    st : ReactiveStyle
    env : InsertionEnv (or any object with ``control_dt`` and ``hole_entry_pose``)
    obs : the reset observation
    depth : float
        The depth the teacher built the hole to (m).
    """

    STALL_WINDOW = 0.05  # s
    STALL_TRAVEL = 1e-4  # m
    BOTTOM_BAND = 0.002  # m
    BACKOFF = 0.001  # m

    def __init__(self, st: ReactiveStyle, env, obs, depth: float) -> None:
        super().__init__(st, env, obs, depth)
        self._z_hist: list[float] = []
        self.retries = 0
        self.speeds: list[float] = []  # commanded pace per period in the bore (m/s)

    def _lateral(self, obs, fx: float, fy: float) -> None:
        st = self.st
        sway = st.lateral_wobble * math.sin(
            2 * math.pi * st.lateral_freq * obs.t + st.lateral_phase
        )
        ax, ay = self.aim0
        dx, dy = st.lateral_dir
        self.aim0 = (ax + dx * sway, ay + dy * sway)
        super()._lateral(obs, fx, fy)
        self.aim0 = (ax, ay)

    def _axial(self, obs, fz: float) -> bool:
        st, dt, cmd = self.st, self.dt, self.cmd
        if self.phase == "approach":
            return super()._axial(obs, fz)
        if self.phase == "insert":
            wob = math.sin(2 * math.pi * st.wobble_freq * obs.t + st.wobble_phase)
            v = float(
                reactive_speed(fz, st.speed * (1.0 + st.speed_wobble * wob), st.comfort_force)
            )
            if st.landing_speed < 1.0:
                v *= landing_scale(float(obs.tcp_pose[2]) - self.bottom_z, st.landing_speed)
            self.speeds.append(v)
            cmd[2] += min(-v * dt + self.C_AX * max(fz - st.comfort_force, 0.0) * dt, 0.0)
            z = float(obs.tcp_pose[2])
            self._z_hist.append(z)
            n = max(round(self.STALL_WINDOW / dt), 1)
            stalled = len(self._z_hist) > n and self._z_hist[-n - 1] - z < self.STALL_TRAVEL
            if stalled and fz > 0.5 * st.press_force:
                if z - self.bottom_z < self.BOTTOM_BAND:
                    self.phase, self.t_phase = "press", obs.t
                elif self.retries < st.max_retries:
                    self.retries += 1
                    cmd[2] = z + self.BACKOFF
                    self._z_hist.clear()
                else:
                    raise RuntimeError(
                        f"reactive teacher: jammed {z - self.bottom_z:.4f} m above the "
                        f"bottom after {self.retries} back-offs"
                    )
            return False
        return super()._axial(obs, fz)
