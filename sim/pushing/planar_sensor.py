"""The wrist force/torque sensor of the planar pushing env: white noise and a low-pass filter.

Each control tick the true wrench ``[Fx, Fy, Mz]`` (N, N·m; the wrist spring's reaction, or
the contact impulses over the tick for a rigid gripper) gets white noise (``noise`` N on the
forces, 0.02 m times that on the moment) and passes a first-order low-pass filter
``w <- w + a (F - w)``, ``a = dt / (tau + dt)``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["PlanarWristSensor"]


class PlanarWristSensor:
    """Noisy, filtered wrench readings at the control rate.

    Parameters
    ----------
    noise : float
        Standard deviation of the force noise (N).
    tau : float
        Filter time constant (s); 0 disables the filter.
    dt : float
        Control period (s).
    rng : numpy.random.Generator
        Noise source (shared with the environment's placement noise).

    Attributes
    ----------
    wf : list of 3 floats
        The latest reading ``[Fx, Fy, Mz]`` (N, N·m).

    Examples
    --------
    >>> import numpy as np
    >>> from sim.pushing.planar_sensor import PlanarWristSensor
    >>> sensor = PlanarWristSensor(noise=0.0, tau=0.005, dt=0.001, rng=np.random.default_rng(0))
    >>> for _ in range(100):  # 0.1 s of a 5 N push along x
    ...     reading = sensor.update(5.0, 0.0, 0.0)
    >>> [round(v, 3) for v in reading]
    [5.0, 0.0, 0.0]
    """

    def __init__(self, noise: float, tau: float, dt: float, rng: np.random.Generator) -> None:
        self.noise = noise
        self.tau = tau
        self.rng = rng
        self._a = dt / (tau + dt)
        self.reset()

    def reset(self) -> None:
        """Zero the reading and drop the buffered noise."""
        self.wf = [0.0, 0.0, 0.0]
        self._buf: list[list[float]] = []
        self._i = 0

    def update(self, fx: float, fy: float, mz: float) -> list[float]:
        """Add noise to the true wrench of a tick, filter it; returns :attr:`wf`."""
        if self.noise > 0:
            if self._i >= len(self._buf):
                self._buf = (
                    self.rng.normal(size=(1024, 3)) * (self.noise, self.noise, 0.02 * self.noise)
                ).tolist()
                self._i = 0
            n0, n1, n2 = self._buf[self._i]
            self._i += 1
            fx += n0
            fy += n1
            mz += n2
        wf = self.wf
        if self.tau > 0:
            a = self._a
            wf[0] += a * (fx - wf[0])
            wf[1] += a * (fy - wf[1])
            wf[2] += a * (mz - wf[2])
        else:
            wf[0], wf[1], wf[2] = fx, fy, mz
        return wf
