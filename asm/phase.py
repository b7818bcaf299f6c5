"""The canonical system of a DMP: the phase variable and phase stopping.

Kramberger et al. 2016, Appendix, eq. 18 (Ijspeert et al. 2013), kept as a differential
equation so that execution can be slowed down while the robot is in trouble::

    tau * dx/dt = -alpha_x * x / ((1 + alpha_s * ||e||^2) * slowdown)

``x`` starts at 1 and decays towards 0; ``e`` is an error vector (e.g. the force error,
Kramberger et al. / Ude et al. phase stopping) and ``slowdown >= 1`` an optional extra factor
(1 = nominal speed, 2 = half speed). Without error the closed form is
``x(t) = exp(-alpha_x * t / tau)``. The movement's *progress* ``s = -ln(x) / alpha_x`` equals
``t / tau`` on the nominal schedule; it is the last column of the estimator tables.

:class:`asm.dmp.DMP` applies the same factor to its transformation system by default
(``phase_stopping="time"``: ``tau`` replaced by ``(1 + alpha_s ||e||^2) * slowdown * tau``), so
the whole movement waits on its path rather than only the forcing term freezing.

References
----------
Kramberger et al. 2016, Appendix, eq. 18 (canonical system with phase stopping).

Examples
--------
>>> from asm.phase import ALPHA_S_DEFAULT, ALPHA_S_MAX, ALPHA_X_MAX, TAU_MAX, TAU_MIN
>>> print(ALPHA_S_DEFAULT, ALPHA_X_MAX, ALPHA_S_MAX, TAU_MIN, TAU_MAX)
0.03 100.0 1000000000000.0 1e-06 1000000.0
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm._checks import check_scalar

__all__ = [
    "ALPHA_S_DEFAULT",
    "ALPHA_S_MAX",
    "ALPHA_X_MAX",
    "TAU_MAX",
    "TAU_MIN",
    "CanonicalSystem",
    "check_tau",
]

#: Largest accepted decay constant ``alpha_x`` (``x(tau) = exp(-100)``).
ALPHA_X_MAX = 100.0
#: Largest accepted phase-stopping gain ``alpha_s`` (1 / unit(e)^2).
ALPHA_S_MAX = 1e12
#: The phase-stopping gain ``alpha_s`` of the executions (the insertion experiments, the
#: closed-loop scorer, the demonstration, ``sim.insertion.execution.execute``), in 1/N^2:
#: with the force error ``e`` in N the phase rate is divided by ``1 + 0.03 ||e||^2`` (a 10 N
#: disagreement slows it four times). The canonical system and the DMPs themselves default to
#: 0 (no phase stopping unless asked for).
ALPHA_S_DEFAULT = 0.03
#: Accepted range of a duration ``tau`` (s).
TAU_MIN, TAU_MAX = 1e-6, 1e6


def check_tau(tau: float, name: str = "tau") -> float:
    """Return the duration ``tau`` (s) as a float, checked to lie in [1e-6, 1e6] s.

    Examples
    --------
    >>> from asm.phase import check_tau
    >>> check_tau(2)
    2.0
    >>> check_tau(0.0)
    Traceback (most recent call last):
        ...
    ValueError: tau: expected a finite number in [1e-06, 1e+06] ...
    """
    return check_scalar(tau, name, low=TAU_MIN, high=TAU_MAX, low_open=False, unit="s")


def _phase_value(x: float, name: str = "x") -> float:
    """Return the phase ``x`` as a float, checked to lie in [0, 1] (ValueError naming it)."""
    return check_scalar(x, name, low=0.0, high=1.0, low_open=False)


def _real_array(a: ArrayLike, name: str, what: str) -> NDArray[np.float64]:
    """Return ``a`` as a float64 array, or raise ValueError naming ``name`` (no NaN check)."""
    if isinstance(a, str | bytes) or a is None:
        raise ValueError(f"{name}: expected {what}, got {a!r}")
    try:
        complex_input = np.iscomplexobj(a)  # converts a ragged list too: it raises here
        if not complex_input:
            return np.asarray(a, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{name}: expected {what}, got {a!r}") from exc
    raise ValueError(f"{name}: expected {what}, got {a!r}")


class CanonicalSystem:
    """Phase ``x`` of a discrete DMP with phase stopping.

    Parameters
    ----------
    alpha_x : float, default=4.605170185988091
        Decay constant (1), in (0, 100]. The default, ``ln(100)``, gives ``x(tau) = 0.01``.
    alpha_s : float, default=0.0
        Phase-stopping gain (1 / unit(e)^2), in [0, 1e12]: the rate is divided by
        ``1 + alpha_s ||e||^2``.

    Raises
    ------
    ValueError
        If a parameter is not finite or outside its range (checked on construction and by
        every method, so a later assignment is caught too); the message names it.

    Notes
    -----
    :meth:`step` integrates the ODE over one interval with the error and slow-down held
    constant over the interval, for which the exponential update is exact; hence with a
    constant error the phase follows ``exp(-alpha_x t / (tau (1 + alpha_s ||e||^2)))``
    exactly. A duration ``tau`` must lie in [1e-6, 1e6] s.

    References
    ----------
    Kramberger et al. 2016, Appendix, eq. 18.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.phase import CanonicalSystem
    >>> cs = CanonicalSystem(alpha_s=1.0)
    >>> print(np.round(cs.phase([0.0, 1.0, 2.0], tau=2.0), 3))
    [1.   0.1  0.01]
    >>> print(round(float(cs.progress(0.1)), 3), cs.rate_factor(error=[3.0]))
    0.5 10.0
    """

    def __init__(self, alpha_x: float = math.log(100.0), alpha_s: float = 0.0) -> None:
        self.alpha_x = alpha_x
        self.alpha_s = alpha_s
        self._validate()

    def _validate(self) -> tuple[float, float]:
        return (
            check_scalar(self.alpha_x, "alpha_x", high=ALPHA_X_MAX),
            check_scalar(self.alpha_s, "alpha_s", high=ALPHA_S_MAX, low_open=False),
        )

    def phase(self, t: ArrayLike, tau: float) -> NDArray[np.float64]:
        """Nominal phase (no phase stopping) at times ``t`` (s) for duration ``tau`` (s).

        ``t`` must be finite real numbers (any shape); ValueError naming ``t`` or ``tau``.
        """
        alpha_x, _ = self._validate()
        tau = check_tau(tau)
        t = _real_array(t, "t", "finite times (s)")
        if not np.isfinite(t).all():
            raise ValueError("t: expected finite times (found NaN or inf)")
        with np.errstate(over="ignore"):  # t far before 0 overflows to inf: not a phase
            x = np.exp(-alpha_x * t / tau)
        if not np.isfinite(x).all():
            raise ValueError(f"t: expected times >= -{TAU_MAX:g} tau (the phase overflows)")
        return x

    def progress(self, x: ArrayLike) -> NDArray[np.float64]:
        """Progress ``s = -ln(x) / alpha_x`` in [0, 1], clipped at 1 after the nominal end."""
        alpha_x, _ = self._validate()
        x = _real_array(x, "x", "phase values in (0, 1]")
        if np.any(~np.isfinite(x)) or np.any(x <= 0.0) or np.any(x > 1.0):
            raise ValueError("x: expected phase values in (0, 1]")
        return np.minimum(-np.log(x) / alpha_x, 1.0)

    def rate_factor(self, error: ArrayLike | None = None, slowdown: float = 1.0) -> float:
        """Return the divisor ``(1 + alpha_s ||e||^2) * slowdown`` of the nominal phase rate."""
        _, alpha_s = self._validate()
        slowdown = check_scalar(slowdown, "slowdown")
        if error is None:
            return slowdown
        e = _real_array(error, "error", "a real error vector").ravel()
        if not np.all(np.isfinite(e)):
            raise ValueError("error: expected a finite error vector")
        with np.errstate(over="ignore"):
            factor = (1.0 + alpha_s * float(e @ e)) * slowdown
        if not math.isfinite(factor):
            raise ValueError("error: the slow-down (1 + alpha_s ||e||^2) * slowdown overflows")
        return factor

    def derivative(
        self, x: float, tau: float, error: ArrayLike | None = None, slowdown: float = 1.0
    ) -> float:
        """``dx/dt`` (1/s) of the phase-stopped canonical system at the phase ``x`` in [0, 1]."""
        alpha_x, _ = self._validate()
        x = _phase_value(x)
        tau = check_tau(tau)
        return -alpha_x * x / (tau * self.rate_factor(error, slowdown))

    def step(
        self,
        x: float,
        dt: float,
        tau: float,
        error: ArrayLike | None = None,
        slowdown: float = 1.0,
    ) -> float:
        """Advance the phase by ``dt`` seconds (exact for error held over the interval).

        Parameters
        ----------
        x : float
            Current phase in [0, 1] (0: the end of an infinitely long execution).
        dt : float
            Interval (s), > 0.
        tau : float
            Temporal scaling (s), > 0.
        error : array-like, optional
            Error vector ``e`` for phase stopping.
        slowdown : float, default=1.0
            Extra divisor of the rate (> 0).

        Returns
        -------
        float
            The phase after ``dt``.

        Raises
        ------
        ValueError
            If an argument is not a finite real number (vector for ``error``) in its range:
            the message names it.
        """
        alpha_x, _ = self._validate()
        x = _phase_value(x)
        dt = check_scalar(dt, "dt", unit="s")
        tau = check_tau(tau)
        return x * math.exp(-alpha_x * dt / (tau * self.rate_factor(error, slowdown)))

    def __repr__(self) -> str:
        """Return the constructor call with the current parameters."""
        return f"CanonicalSystem(alpha_x={self.alpha_x!r}, alpha_s={self.alpha_s!r})"
