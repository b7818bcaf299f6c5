"""The mutable state of a DMP's step-wise execution and the parts of ``step`` it owns.

The run is built by :func:`new_run`; :func:`_set_dt` loads the (cached) step plan of an
interval after checking ``dt``; :func:`_stopped_map` folds phase stopping into
the step. ``step`` itself (in :mod:`asm.dmp._base`) checks every input that
could poison the state before it changes anything, so a rejected step raises
:class:`ValueError` naming the argument and leaves the state exactly as it was.

References
----------
Kramberger et al. 2016, Appendix, eq. 18 (phase stopping); Girgin and Ugur, §II-B, eq. 6 (the
coupling term in the transformation system).
"""

from __future__ import annotations

import math

import numpy as np

from asm._checks import check_scalar
from asm.dmp._discretisation import _discretisation


class _Run:
    """Mutable state of a step-wise execution."""

    __slots__ = (
        "P",
        "Q",
        "W",
        "W3",
        "W4",
        "Wext",
        "ab_tau2",
        "abg",
        "alpha_s",
        "az",
        "bz",
        "coupled",
        "decay",
        "dt",
        "dy",
        "dyd",
        "goal",
        "h",
        "k",
        "m",
        "n",
        "phase_only",
        "plan",
        "plans",
        "q",
        "shape",
        "t",
        "tau",
        "v",
        "x",
    )

    # W3 and W4 are views of rows of W (written in place by the step); copying or pickling
    # must rebuild them as views, or a copied run would integrate a stale forcing row.
    def __getstate__(self) -> dict:
        """Return the slots, without the two row views of ``W``."""
        return {
            k: getattr(self, k)
            for k in self.__slots__
            if k not in ("W3", "W4") and hasattr(self, k)
        }

    def __setstate__(self, state: dict) -> None:
        """Restore the slots and rebind ``W3``/``W4`` as views of ``W``."""
        for k, v in state.items():
            setattr(self, k, v)
        if "W" in state:
            self.W3 = self.W[3]
            self.W4 = self.W[4]


def new_run(dmp, y_state, g, tau, abg) -> _Run:
    """Return the state of a new step-wise execution of the fitted ``dmp`` (at rest, x = 1)."""
    n = dmp.weights_.shape[1]
    r = _Run()
    r.n = n
    r.shape = (n,)
    r.tau = tau
    r.goal = g
    r.abg = np.array(abg, dtype=np.float64)
    r.x = 1.0
    r.t = 0.0
    r.dt = None
    r.plans = dmp._plan_cache
    r.alpha_s = dmp._as
    r.az, r.bz = dmp._az, dmp._bz
    r.phase_only = dmp._mode == "phase"
    r.ab_tau2 = dmp._az * dmp._bz / tau**2
    r.Q = dmp._Q
    r.Wext = np.ascontiguousarray(np.hstack((dmp.weights_, np.ones((dmp._nb, 1)))))
    r.v = np.array([1.0, 1.0, 1.0])
    r.W = np.zeros((5, n))
    r.W[0] = y_state
    r.W[2] = dmp._forcing(np.ones(1))[0]
    r.W[4] = r.abg
    r.W3 = r.W[3]
    r.W4 = r.W[4]
    r.coupled = False
    r.dy = None
    r.dyd = None
    r.q = None
    return r


def _set_dt(r: _Run, dt: float) -> None:
    """Load the step plan for the interval ``dt`` (checked) into the run."""
    dt = check_scalar(dt, "dt", unit="s")
    if r.dt is not None and abs(dt - r.dt) <= 1e-9 * r.dt:
        return  # rounding jitter of the same interval: keep the plan
    plan = r.plans.get(dt, r.tau)
    r.P, r.m, r.decay, r.h, r.dt = plan.P, plan.m, plan.decay, plan.h, dt
    r.plan = plan
    r.k = math.exp(-plan.decay)


def _stopped_map(r: _Run, fac: float):
    """Return the one-step map, phase decay and velocity scaling for the speed divisor ``fac``.

    ``phase_stopping="phase"`` slows the canonical system only; ``"time"`` integrates the
    nominal map over ``h / fac`` (its Taylor series in the interval) and rescales the outputs
    by ``1 / fac``, or recomputes the map for the duration ``fac * tau``.
    """
    k = math.exp(-r.decay / fac)
    if r.phase_only:
        return r.P, k, 1.0
    ser = r.plan.series()
    if ser is not None:  # nominal map over h / fac; outputs rescaled by the caller
        return ser[0].dot((r.h / fac) ** ser[1]).reshape(4, 5), k, 1.0 / fac
    return _discretisation(r.h, r.tau * fac, r.az, r.bz), k, 1.0
