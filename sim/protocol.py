"""The interface every simulated environment of ``sim`` offers (insertion and pushing).

An environment is a robot plus a scene, stepped at a fixed control period. Controllers,
demonstrators and the execution loops of :mod:`sim.insertion` and :mod:`sim.pushing` only
need the members below, so they run on any of :class:`sim.insertion.env.InsertionEnv`,
:class:`sim.pushing.baxter_env.BaxterPushingEnv` and
:class:`sim.pushing.planar_env.PlanarPushingEnv`.

Two ways to advance one control period
--------------------------------------
``step(*action) -> Observation``
    The general call: advances physics by ``control_dt`` and returns a fresh observation
    (copies of the state, safe to keep).
``step_fast(*action) -> None``
    The **fast step** for demonstrators and tight control loops. It runs *exactly the same
    physics, checks and logging as* ``step`` (the same floating-point operations in the same
    order, the same errors and protective stops, the same entry in the history), but does not
    build the observation object. What a loop needs afterwards it reads with the cheap
    accessors ``wrench_now()`` (the filtered wrench ``step`` would have put in
    ``obs.wrench``), ``jacobian_now()`` (``obs.jacobian``) and, once at the end,
    ``history()``. A run of ``step_fast`` calls therefore gives bit-identical trajectories
    to the same run of ``step`` calls (each environment tests this).

Errors, the same in every environment
-------------------------------------
- :class:`sim.faults.SafetyStop`: a safety limit (force, torque, joint position or speed,
  workspace) was violated; the reason is kept in ``stop_reason`` and every further step is
  refused with ``SafetyStop`` until ``reset()``.
- :class:`sim.faults.SimulationFault`: the physics became invalid (non-finite or absurd
  state, MuJoCo warning). A fault **latches** like a protective stop: every further step is
  refused with ``SimulationFault`` until ``reset()`` (stepping a poisoned MuJoCo state can
  crash the interpreter, so it is never attempted).
- ``ValueError``: a malformed argument (wrong shape, non-finite or absurd target, period out
  of its documented bounds), naming the argument; the call changes no state.

Adopting it
-----------
Nothing needs to be inherited: :class:`Environment` and :class:`Observation` are structural
(:class:`typing.Protocol`, ``runtime_checkable``), so ``isinstance(env, Environment)`` is true
for any object with these members. (``isinstance`` checks that the members exist, not their
signatures; the tests of each environment check the behaviour.)
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

__all__ = ["Environment", "Observation"]


@runtime_checkable
class Observation(Protocol):
    """What every environment's observation (a dataclass) carries, at least.

    Attributes
    ----------
    t : float
        Time since the last ``reset()`` (s).
    wrench : ndarray of shape (k,)
        The filtered force/torque reading the controllers use (N, N·m); ``k = 6``
        (``[Fx, Fy, Fz, Mx, My, Mz]``) for the MuJoCo arms, ``k = 3`` (``[Fx, Fy, Mz]``) for the
        planar pusher. Each environment documents its frame and sign.
    stop_reason : str or None
        Why the robot stopped (protective stop or fault) at or before this observation,
        else None.

    Examples
    --------
    >>> from sim.protocol import Observation
    >>> from sim.pushing.planar_env import PlanarPushingEnv
    >>> obs = PlanarPushingEnv().reset()
    >>> print(isinstance(obs, Observation), obs.t, obs.wrench.shape, obs.stop_reason)
    True 0.0 (3,) None
    """

    t: float
    wrench: NDArray[np.float64]
    stop_reason: str | None


@runtime_checkable
class Environment(Protocol):
    """A robot environment stepped at a fixed control period.

    Attributes
    ----------
    control_dt : float
        The control period (s): the time one ``step``/``step_fast`` advances.
    stop_reason : str or None
        Why the robot stopped (protective stop or latched fault) since the last ``reset()``,
        else None.

    Examples
    --------
    >>> from sim.protocol import Environment
    >>> from sim.pushing.planar_env import PlanarPushingEnv
    >>> isinstance(PlanarPushingEnv(), Environment)
    True
    """

    control_dt: float
    stop_reason: str | None

    def reset(self, *args: Any, **kwargs: Any) -> Observation:
        """Put the scene in its initial state and return the first observation.

        An initial state that already violates a limit is reported here, not at the first
        step (each environment documents how: raise, or ``stop_reason`` set).
        """
        ...

    def step(self, *action: Any) -> Observation:
        """Advance one control period under ``action`` and return the observation.

        Raises
        ------
        SafetyStop
            A limit was violated (or the robot is stopped).
        SimulationFault
            The physics became invalid (or a fault is latched).
        ValueError
            A malformed action (naming the argument; no state changed).
        """
        ...

    def step_fast(self, *action: Any) -> None:
        """Advance one control period exactly as :meth:`step` does, without an observation.

        Read the results with :meth:`wrench_now`, :meth:`jacobian_now` and :meth:`history`.
        """
        ...

    def wrench_now(self) -> NDArray[np.float64]:
        """Return the filtered wrench after the last step, shape (k,) (a fresh array, N, N·m)."""
        ...

    def jacobian_now(self) -> NDArray[np.float64]:
        """Return the controlled point's Jacobian after the last step, shape (6, n) or (3, n)."""
        ...

    def history(self) -> NDArray[np.float64]:
        """Return time and wrench since ``reset()``, shape (T, 1 + k).

        Row 0 is the reset, then one row per completed control period; columns
        ``[t (s), wrench (k)]``.
        """
        ...
