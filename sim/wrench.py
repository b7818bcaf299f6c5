"""One wrist force/torque sensor: low-pass filter, gravity/tool compensation, frame change.

A simulated F/T sensor in MuJoCo (a ``force`` and a ``torque`` sensor on one site, the
``site`` between the flange and the tool) reads the force and moment that the parent (the
flange) exerts on the tool, in the sensor's frame, moments about the sensor origin. What a
controller wants is the **wrench the environment exerts on the tool**, without the tool's own
weight, with moments about the tool centre point (e.g. the peg tip), in the tool frame and in
the world frame, and smoothed as a real sensor's output is. :class:`WrenchSensor` does these
three things, in this order, per physics step:

1. :meth:`WrenchSensor.update` filters the raw 6-vector ``s = [f_s, tau_s]`` (first-order
   low-pass ``y += alpha (s - y)`` with ``alpha = dt / (dt + 1 / (2 pi f_c))``, or a
   2nd-order Butterworth biquad, direct form II transposed);
2. :meth:`WrenchSensor.compensate` removes the tool's weight and moves the moments to the
   tool centre point. With ``R`` the sensor frame's world orientation, ``g`` gravity, ``m``
   the mass below the sensor, ``c`` its centre of mass and ``r`` the sensor origin, both
   relative to the tool centre point / sensor in the sensor frame::

       m g_s = m R^T g                                   (weight, sensor frame)
       F     = -f_s - m g_s                              (environment on the tool)
       M     = -tau_s - c x (m g_s) + r x F              (about the tool centre point)

   and returns ``[F; M]`` in the sensor (= tool) frame and ``[R F; R M]`` in the world frame.

The sensor site and the tool-centre-point site must share an orientation (the tool frame).
The NumPy arithmetic here is the reference; the numba kernels of
:mod:`sim.insertion.kernels` repeat it operation by operation.

Adopting it in an environment::

    sensor = WrenchSensor.from_model(model, dt=model.opt.timestep, cutoff=15.0)
    raw = data.sensordata[sensor.adr : sensor.adr + 6]    # a persistent view
    sensor.reset(raw)                                      # after mj_forward
    ...                                                    # every physics step:
    mujoco.mj_step(model, data); sensor.update(raw)
    w_tool, w_world = sensor.compensate(data.site_xmat[sensor.site_id])
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.signal import butter

from asm.checks import check_scalar

__all__ = ["FILTERS", "WrenchSensor"]

#: the filter kinds of :class:`WrenchSensor`
FILTERS = ("first_order", "butterworth2")


#: Bounds of the sensor's constructor arguments: a tool below a wrist sensor weighs at most
#: MAX_TOOL_MASS kg, its centre of mass and the tool centre point lie within MAX_OFFSET m of
#: the sensor, and gravity is at most MAX_GRAVITY m/s² per axis (Earth: 9.81).
MAX_TOOL_MASS, MAX_OFFSET, MAX_GRAVITY = 1e3, 10.0, 100.0


def _vector3(name: str, value: ArrayLike, bound: float, unit: str) -> NDArray[np.float64]:
    what = f"{name}: expected 3 finite numbers of magnitude <= {bound:g} {unit}, got {value!r}"
    if isinstance(value, str | bytes):
        raise TypeError(what)
    try:
        v = np.array(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise TypeError(what) from exc
    if v.shape != (3,) or not np.all(np.abs(v) <= bound):  # also NaN
        raise ValueError(what)
    return v


class WrenchSensor:
    """A filtered, gravity-compensated wrist force/torque sensor.

    Parameters
    ----------
    dt : float
        Sampling period of the raw readings (s), i.e. the physics time step; in (0, 1] s.
    cutoff : float, default=15.0
        Filter cut-off (Hz), ``0 < cutoff < 0.5 / dt`` (the environments' ``ft_cutoff``).
    kind : {"first_order", "butterworth2"}, default="first_order"
        First-order low-pass, or 2nd-order Butterworth (more attenuation above the cut-off,
        more phase lag).
    tool_mass : float, default=0.0
        Mass below the sensor (kg), in ``[0, MAX_TOOL_MASS]``.
    tool_com : array-like of shape (3,), default=(0, 0, 0)
        Its centre of mass relative to the sensor origin, sensor frame (m), each component
        of magnitude at most :data:`MAX_OFFSET`.
    tip_offset : array-like of shape (3,), default=(0, 0, 0)
        Sensor origin relative to the tool centre point, sensor frame (m), likewise.
    gravity : array-like of shape (3,), default=(0, 0, -9.81)
        World gravity (m/s²), each component of magnitude at most :data:`MAX_GRAVITY`.

    Raises
    ------
    TypeError
        An argument of the wrong type (named).
    ValueError
        An argument outside its range (named, with the range).

    Attributes
    ----------
    filtered : ndarray of shape (6,)
        The filter's output, the filtered raw reading (updated in place: the array object
        never changes, so views of it stay valid).
    fm2 : tuple of float
        ``(|F|^2, |M|^2)`` of the last :meth:`compensate` (N², N²·m²).
    adr, site_id : int
        Set by :meth:`from_model`: address of the 6 raw values in ``data.sensordata`` and
        the sensor site's id (-1 otherwise).

    References
    ----------
    Kramberger et al. 2016, §IV: the measured wrench, expressed in the tool frame, drives
    the force-adaptive execution (eqs. 14-15); Girgin and Ugur, §III-B: the filtered wrist
    force/torque is the sensory signal of the skill memory.

    Examples
    --------
    >>> import numpy as np
    >>> from sim.wrench import WrenchSensor
    >>> sensor = WrenchSensor(dt=0.001, cutoff=15.0)
    >>> sensor.reset(np.zeros(6))
    >>> for _ in range(200):  # 0.2 s of a 10 N step along z
    ...     sensor.update(np.array([0.0, 0.0, 10.0, 0.0, 0.0, 0.0]))
    >>> np.round(sensor.filtered, 2)
    array([ 0.,  0., 10.,  0.,  0.,  0.])
    """

    def __init__(
        self,
        dt: float,
        cutoff: float = 15.0,
        kind: str = "first_order",
        *,
        tool_mass: float = 0.0,
        tool_com: ArrayLike = (0.0, 0.0, 0.0),
        tip_offset: ArrayLike = (0.0, 0.0, 0.0),
        gravity: ArrayLike = (0.0, 0.0, -9.81),
    ) -> None:
        dt = check_scalar(dt, "dt", high=1.0, unit="s")
        fc = check_scalar(cutoff, "cutoff (ft_cutoff)", high=0.5 / dt, high_open=True, unit="Hz")
        if not isinstance(kind, str):
            raise TypeError(f"kind (ft_filter): expected a str, got {kind!r}")
        if kind == "butterworth2":
            b, a = butter(2, fc, fs=1.0 / dt)
        elif kind == "first_order":
            # y_k = y_{k-1} + alpha (x_k - y_{k-1}), as a biquad
            alpha = dt / (dt + 1.0 / (2.0 * np.pi * fc))
            b, a = (alpha, 0.0, 0.0), (1.0, alpha - 1.0, 0.0)
        else:
            raise ValueError(
                f"kind (ft_filter): expected 'first_order' or 'butterworth2', got {kind!r}"
            )
        mass = check_scalar(tool_mass, "tool_mass", high=MAX_TOOL_MASS, low_open=False, unit="kg")
        self.dt = dt
        self.cutoff = fc
        self.kind = kind
        self.tool_mass = mass
        self.tool_com = _vector3("tool_com", tool_com, MAX_OFFSET, "m")
        self.tip_offset = _vector3("tip_offset", tip_offset, MAX_OFFSET, "m")
        self.gravity = _vector3("gravity", gravity, MAX_GRAVITY, "m/s^2")
        self.adr = -1
        self.site_id = -1
        self.first_order = kind == "first_order"
        self.b = tuple(float(v) for v in b)
        self.a = tuple(float(v) for v in a[1:])
        self.alpha = self.b[0]
        self.filtered = np.zeros(6)
        self._z1 = np.zeros(6)  # biquad states (direct form II transposed)
        self._z2 = np.zeros(6)
        self._tmp = np.zeros(6)
        self._g_list = [float(v) for v in self.gravity]
        self._com_list = [float(v) for v in self.tool_com]
        self._rtip_list = [float(v) for v in self.tip_offset]
        self.fm2 = (0.0, 0.0)

    @classmethod
    def from_model(
        cls,
        model: mujoco.MjModel,
        dt: float | None = None,
        cutoff: float = 15.0,
        kind: str = "first_order",
        *,
        sensor_site: str = "ft_sensor",
        tcp_site: str = "tcp",
        tool_body: str = "tool",
        force_sensor: str = "ft_force",
        torque_sensor: str = "ft_torque",
    ) -> WrenchSensor:
        """Build the sensor of a MuJoCo model: tool mass, centre of mass and tip offset.

        The geometry is read at ``qpos0`` (a rigid tool: the offsets are constant).

        Parameters
        ----------
        model : mujoco.MjModel
        dt : float, optional
            Sampling period (s); default ``model.opt.timestep``.
        cutoff, kind
            As in the class.
        sensor_site, tcp_site : str
            Sites of the sensor and of the tool centre point (same orientation).
        tool_body : str
            The body below the sensor (its subtree is the compensated load).
        force_sensor, torque_sensor : str
            The two MuJoCo sensors; the torque must follow the force in ``sensordata``.

        Returns
        -------
        WrenchSensor
        """
        try:
            sid, tcp = model.site(sensor_site).id, model.site(tcp_site).id
            tool = model.body(tool_body).id
            adr_f = int(model.sensor(force_sensor).adr[0])
            adr_t = int(model.sensor(torque_sensor).adr[0])
        except KeyError as exc:
            raise ValueError(f"model: {exc.args[0]}") from None
        if adr_t != adr_f + 3:
            raise ValueError(f"model: expected {torque_sensor} right after {force_sensor}")
        d0 = mujoco.MjData(model)
        mujoco.mj_kinematics(model, d0)
        mujoco.mj_comPos(model, d0)
        rs = d0.site_xmat[sid].reshape(3, 3)
        rt = d0.site_xmat[tcp].reshape(3, 3)
        if not np.allclose(rs, rt, atol=1e-9):
            raise ValueError(f"model: {sensor_site} and {tcp_site} must share an orientation")
        ps = d0.site_xpos[sid]
        sensor = cls(
            float(model.opt.timestep) if dt is None else dt,
            cutoff,
            kind,
            tool_mass=float(model.body_subtreemass[tool]),
            tool_com=rs.T @ (d0.subtree_com[tool] - ps),
            tip_offset=rs.T @ (ps - d0.site_xpos[tcp]),
            gravity=np.array(model.opt.gravity, dtype=np.float64),
        )
        sensor.adr = adr_f
        sensor.site_id = int(sid)
        return sensor

    def reset(self, raw: NDArray[np.float64]) -> None:
        """Start the filter at steady state on the raw reading ``raw`` (6,)."""
        _, b1, b2 = self.b
        a1, a2 = self.a
        self.filtered[:] = raw
        self._z2[:] = (b2 - a2) * raw
        self._z1[:] = (b1 - a1) * raw + self._z2

    def update(self, raw: NDArray[np.float64]) -> None:
        """Filter one raw reading ``raw`` (6,) into :attr:`filtered`."""
        if self.first_order:
            t = self._tmp
            np.subtract(raw, self.filtered, out=t)
            t *= self.alpha
            self.filtered += t
            return
        b0, b1, b2 = self.b
        a1, a2 = self.a
        y = self.filtered
        np.multiply(raw, b0, out=y)
        y += self._z1
        t = self._tmp
        # z1 = b1 x - a1 y + z2 ; z2 = b2 x - a2 y
        np.multiply(raw, b1, out=self._z1)
        np.multiply(y, a1, out=t)
        self._z1 -= t
        self._z1 += self._z2
        np.multiply(raw, b2, out=self._z2)
        np.multiply(y, a2, out=t)
        self._z2 -= t

    def compensate(
        self, xmat: NDArray[np.float64], reading: NDArray[np.float64] | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Environment-on-tool wrench, weight removed, moments about the tool centre point.

        Parameters
        ----------
        xmat : ndarray of shape (9,)
            World orientation of the sensor frame, row-major (``data.site_xmat[site_id]``).
        reading : ndarray of shape (6,), optional
            The sensor reading to compensate; default :attr:`filtered`.

        Returns
        -------
        tool : ndarray of shape (6,)
            ``[F; M]`` in the tool frame (N, N·m).
        world : ndarray of shape (6,)
            The same in the world frame.
        """
        raw = self.filtered if reading is None else reading
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = xmat.tolist()
        g0, g1, g2 = self._g_list
        mt = self.tool_mass
        gx = (r00 * g0 + r10 * g1 + r20 * g2) * mt  # m g in the tool frame (R^T g)
        gy = (r01 * g0 + r11 * g1 + r21 * g2) * mt
        gz = (r02 * g0 + r12 * g1 + r22 * g2) * mt
        cx, cy, cz = self._com_list
        rx, ry, rz = self._rtip_list
        s0, s1, s2, s3, s4, s5 = raw.tolist()
        # force of the parent on the tool is R f_s (world): F_env = -f_s - m g (tool frame)
        fx = -s0 - gx
        fy = -s1 - gy
        fz = -s2 - gz
        # moment about the sensor: -tau_s - c x (m g); shifted to the tip: + r x F
        mx = -s3 - (cy * gz - cz * gy) + (ry * fz - rz * fy)
        my = -s4 - (cz * gx - cx * gz) + (rz * fx - rx * fz)
        mz = -s5 - (cx * gy - cy * gx) + (rx * fy - ry * fx)
        both = np.array(
            [
                fx,
                fy,
                fz,
                mx,
                my,
                mz,
                r00 * fx + r01 * fy + r02 * fz,
                r10 * fx + r11 * fy + r12 * fz,
                r20 * fx + r21 * fy + r22 * fz,
                r00 * mx + r01 * my + r02 * mz,
                r10 * mx + r11 * my + r12 * mz,
                r20 * mx + r21 * my + r22 * mz,
            ]
        )
        # |F|^2 and |M|^2 for a cheap limit pre-filter
        self.fm2 = (fx * fx + fy * fy + fz * fz, mx * mx + my * my + mz * mz)
        return both[:6], both[6:]
