"""The mutable state of a DMP's step-wise execution and the parts of ``step`` it owns.

The run is built by :func:`new_run`; :func:`_set_dt` loads the (cached) step plan of an
interval after checking ``dt``; :func:`_stopped_map` folds phase stopping into
the step. :func:`prepare_step` (the DMPs' ``_prepare``, called by ``step`` in
:mod:`asm.dmp._base`) checks every input that could poison the state before it changes
anything, so a rejected step raises :class:`ValueError` naming the argument and leaves the
state exactly as it was.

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
from asm.dmp._validation import COUPLING_MAX, _check_coupling

_F64 = np.dtype(np.float64)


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


def prepare_step(self, dt, coupling, phase_error, slowdown):
    """Check the inputs of ``step`` and load its interval into the run.

    A method of the DMPs, bound as their ``_prepare`` (defined here with the run it loads),
    so that a step makes one call for it.

    Parameters
    ----------
    self : DMP or CartesianDMP
        A fitted DMP; its run is started (``self.reset()``) when there is none.
    dt, coupling, phase_error, slowdown
        The arguments of ``step`` (their checks and bounds are documented there).

    Returns
    -------
    run : _Run
        The run, with the coupling term loaded into ``W4`` and the plan of ``dt``.
    P : ndarray of shape (4, 5)
        The one-step map of one sub-step.
    k : float
        The phase decay per sub-step.
    inv : float
        The velocity scaling (``1 / fac`` when the map is the nominal one over ``h / fac``).
    fac : float
        The total slow-down, ``slowdown * (1 + alpha_s ||e||^2)``.

    Raises
    ------
    ValueError
        Naming the argument, before any change of state (a rejected step changes nothing).
    """
    # every check comes before the first change of state (a rejected step changes nothing)
    r = self._run
    if r is None:
        r = self._running()
    if coupling is not None:
        if type(coupling) is not np.ndarray or coupling.dtype is not _F64:
            coupling = _check_coupling(coupling, r.shape)  # any other type: converted
        if coupling.shape != r.shape:
            raise ValueError(f"coupling: expected shape {r.shape}, got {coupling.shape}")
        # one sum of magnitudes: NaN or inf anywhere fails the comparison, and the bound
        # keeps every later product finite (cheaper than np.isfinite and np.abs)
        if not sum(map(abs, coupling.tolist())) <= COUPLING_MAX:
            raise ValueError(
                "coupling: expected finite values (found NaN or inf, or magnitudes summing "
                f"beyond COUPLING_MAX = {COUPLING_MAX:g})"
            )
    if type(slowdown) is not float:
        slowdown = check_scalar(slowdown, "slowdown")  # ints, numpy scalars; else named
    fac = slowdown
    if fac != 1.0 and not 0.0 < fac < math.inf:
        raise ValueError(f"slowdown: expected a finite positive factor, got {slowdown!r}")
    if phase_error is not None:
        try:
            if type(phase_error) is not np.ndarray:
                phase_error = np.asarray(phase_error, dtype=np.float64)
            if phase_error.ndim != 1:
                raise ValueError(f"phase_error: expected shape (k,), got {phase_error.shape}")
            e2 = float(np.dot(phase_error, phase_error))
        except (TypeError, ValueError, OverflowError) as exc:
            if str(exc).startswith("phase_error"):
                raise
            raise ValueError(
                f"phase_error: expected a real vector of shape (k,), got {phase_error!r}"
            ) from exc
        fac *= 1.0 + r.alpha_s * e2
        if not fac < math.inf:  # also NaN
            raise ValueError("phase_error: expected a finite error (and 1 + alpha_s ||e||^2)")
    if not isinstance(dt, float) or dt != r.dt:
        _set_dt(r, dt)  # validates dt (and its sub-step count) before any change
    if coupling is None:
        if r.coupled:
            r.W4[:] = r.abg
            r.coupled = False
    else:
        np.add(r.abg, coupling, out=r.W4)
        r.coupled = True
    if fac == 1.0:
        return r, r.P, r.k, 1.0, fac
    P, k, inv = _stopped_map(r, fac)
    return r, P, k, inv, fac
