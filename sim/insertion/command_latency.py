"""The insertion's command latency: its bound, its check, and the delay line of joint targets.

A command reaches the servos ``command_latency_s`` after it is sent (``InsertionEnv``'s
argument; a multiple of the 1 ms physics step up to :data:`MAX_COMMAND_LATENCY`): every
joint target, interpolated per physics step, goes through a ring buffer of that many
physics steps (:class:`CommandDelayLine`, a base class of
:class:`sim.insertion.physics.InsertionPhysics`). No document gives the UR5 driver's
latency: 0 by default, swept by the sensitivity study
(:data:`sim.insertion.plates.COMMAND_LATENCY_SWEEP`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from sim.insertion.scene import PHYSICS_DT, bounded

__all__ = ["MAX_COMMAND_LATENCY", "CommandDelayLine", "check_latency"]

#: longest command latency (s): 25 periods of the UR5's 50 Hz loop, beyond the 0-40 ms the
#: sensitivity study sweeps (no driver documents a latency: an assumption, swept)
MAX_COMMAND_LATENCY = 0.5


def check_latency(command_latency_s: Any) -> tuple[float, int]:
    """Validate a command latency: a multiple of the physics step in ``[0, MAX_COMMAND_LATENCY]``.

    Returns
    -------
    latency : float
        s.
    steps : int
        Physics steps of delay.

    Raises
    ------
    ValueError
        Naming ``command_latency_s``.

    Examples
    --------
    >>> from sim.insertion.command_latency import check_latency
    >>> check_latency(0.004), check_latency(0.0)
    ((0.004, 4), (0.0, 0))
    """
    lat = bounded("command_latency_s", command_latency_s, 0.0, MAX_COMMAND_LATENCY)
    steps = round(lat / PHYSICS_DT)
    if abs(steps * PHYSICS_DT - lat) > 1e-9:
        raise ValueError(
            f"command_latency_s: expected a multiple of the {PHYSICS_DT:g} s physics step, "
            f"got {command_latency_s!r}"
        )
    return float(lat), int(steps)


class CommandDelayLine:
    """The joint targets in flight between the controller and the servos (a base class).

    The environment provides ``n_joints``; ``_delay`` (physics steps of delay, 0 for none)
    is read by the per-step code, which calls :meth:`_delayed` only when it is not 0.
    """

    n_joints: int

    def _setup_latency(self, delay_steps: int) -> None:
        """Delay every joint target by ``delay_steps`` physics steps (the command latency).

        The servos' target at physics step ``j`` is the undelayed (interpolated) target of
        step ``j - delay_steps``; before the first command it is the pose held at reset. A
        ring buffer of shape (delay_steps, n) holds the targets in flight; ``0`` is no delay.
        """
        self._delay = int(delay_steps)
        self._dbuf = np.zeros((max(self._delay, 1), self.n_joints))
        self._dpos = 0

    def _delay_fill(self, q: NDArray) -> None:
        """Fill the targets in flight with ``q`` (at reset, and when the brakes hold)."""
        self._dbuf[:] = q
        self._dpos = 0

    def _delayed(self, q: NDArray) -> NDArray:
        """Queue the target ``q`` (n,) and return the one commanded ``delay_steps`` ago."""
        buf, i = self._dbuf, self._dpos
        out = buf[i].copy()
        buf[i] = q
        self._dpos = (i + 1) % self._delay
        return out
