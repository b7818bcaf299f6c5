"""The canonical system of a DMP: the phase variable and phase stopping.

Seed 000 eq. 18 (Ijspeert et al. 2013), kept as a differential equation so that execution can
be slowed down while the robot is in trouble::

    tau * dx/dt = -alpha_x * x / ((1 + alpha_s * ||e||^2) * slowdown)

``x`` starts at 1 and decays towards 0; ``e`` is an error vector (e.g. the force error,
Kramberger et al. / Ude et al. phase stopping) and ``slowdown >= 1`` an optional extra factor
(1 = nominal speed, 2 = half speed). Without error the closed form is
``x(t) = exp(-alpha_x * t / tau)``. The movement's *progress* ``s = -ln(x) / alpha_x`` equals
``t / tau`` on the nominal schedule; it is the last column of the estimator tables.

:class:`asm.dmp.DMP` applies the same factor to its transformation system by default
(``phase_stopping="time"``: ``tau`` replaced by ``(1 + alpha_s ||e||^2) * slowdown * tau``), so
the whole movement waits on its path rather than only the forcing term freezing.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["CanonicalSystem"]


def _positive(value: float, name: str, *, strict: bool = True) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected a real number, got {value!r}") from exc
    if not math.isfinite(v) or (v <= 0.0 if strict else v < 0.0):
        kind = "positive" if strict else "non-negative"
        raise ValueError(f"{name}: expected a finite {kind} number, got {value!r}")
    return v


class CanonicalSystem:
    """Phase ``x`` of a discrete DMP with phase stopping.

    Parameters
    ----------
    alpha_x : float, default=4.605170185988091
        Decay constant (1). The default, ``ln(100)``, gives ``x(tau) = 0.01``.
    alpha_s : float, default=0.0
        Phase-stopping gain (1 / unit(e)^2): the rate is divided by ``1 + alpha_s ||e||^2``.

    Notes
    -----
    :meth:`step` integrates the ODE over one interval with the error and slow-down held
    constant over the interval, for which the exponential update is exact; hence with a
    constant error the phase follows ``exp(-alpha_x t / (tau (1 + alpha_s ||e||^2)))``
    exactly.
    """

    def __init__(self, alpha_x: float = math.log(100.0), alpha_s: float = 0.0) -> None:
        self.alpha_x = alpha_x
        self.alpha_s = alpha_s

    def _validate(self) -> tuple[float, float]:
        return _positive(self.alpha_x, "alpha_x"), _positive(self.alpha_s, "alpha_s", strict=False)

    def phase(self, t: ArrayLike, tau: float) -> NDArray[np.float64]:
        """Nominal phase (no phase stopping) at times ``t`` (s) for duration ``tau`` (s)."""
        alpha_x, _ = self._validate()
        tau = _positive(tau, "tau")
        return np.exp(-alpha_x * np.asarray(t, dtype=np.float64) / tau)

    def progress(self, x: ArrayLike) -> NDArray[np.float64]:
        """Progress ``s = -ln(x) / alpha_x`` in [0, 1], clipped at 1 after the nominal end."""
        alpha_x, _ = self._validate()
        x = np.asarray(x, dtype=np.float64)
        if np.any(~np.isfinite(x)) or np.any(x <= 0.0) or np.any(x > 1.0):
            raise ValueError("x: expected phase values in (0, 1]")
        return np.minimum(-np.log(x) / alpha_x, 1.0)

    def rate_factor(self, error: ArrayLike | None = None, slowdown: float = 1.0) -> float:
        """The divisor ``(1 + alpha_s ||e||^2) * slowdown`` of the nominal phase rate."""
        _, alpha_s = self._validate()
        slowdown = _positive(slowdown, "slowdown")
        if error is None:
            return slowdown
        e = np.asarray(error, dtype=np.float64).ravel()
        if not np.all(np.isfinite(e)):
            raise ValueError("error: expected a finite error vector")
        return (1.0 + alpha_s * float(e @ e)) * slowdown

    def derivative(
        self, x: float, tau: float, error: ArrayLike | None = None, slowdown: float = 1.0
    ) -> float:
        """``dx/dt`` (1/s) of the phase-stopped canonical system."""
        alpha_x, _ = self._validate()
        tau = _positive(tau, "tau")
        return -alpha_x * float(x) / (tau * self.rate_factor(error, slowdown))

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
            Current phase in (0, 1].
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
        """
        alpha_x, _ = self._validate()
        dt = _positive(dt, "dt")
        tau = _positive(tau, "tau")
        return float(x) * math.exp(-alpha_x * dt / (tau * self.rate_factor(error, slowdown)))

    def __repr__(self) -> str:
        return f"CanonicalSystem(alpha_x={self.alpha_x!r}, alpha_s={self.alpha_s!r})"
