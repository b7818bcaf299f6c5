"""Resampling of recordings: linear interpolation, slerp for orientations."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm._checks import check_scalar
from asm.preprocessing._common import _history, _interp_rows, _over_library
from asm.quaternion import slerp

if TYPE_CHECKING:
    from asm.data import Demonstration
    from asm.preprocessing._common import Demo

#: Most samples one resampled recording may have (about 1.2 GB for a Cartesian recording
#: with a wrench; 2.8 h at 1 kHz).
MAX_SAMPLES = 10_000_000


def _new_times(
    d: Demonstration,
    rate: float | None,
    n_samples: int | None,
    t_arg: NDArray[np.float64] | None,
) -> tuple[NDArray[np.float64], dict[str, Any]]:
    """Return the new time stamps of one recording and the history record that says how."""
    t0, t1 = float(d.t[0]), float(d.t[-1])
    if rate is not None:
        k = math.floor(d.duration * rate + 1e-9)
        if k + 1 > MAX_SAMPLES:
            raise ValueError(
                f"rate: {rate:g} Hz gives {k + 1} samples over {d.duration:g} s, more than "
                f"MAX_SAMPLES = {MAX_SAMPLES}"
            )
        if k < 1:
            raise ValueError(f"rate: {rate:g} Hz gives fewer than 2 samples over {d.duration:g} s")
        t_new = t0 + np.arange(k + 1) / rate
        t_new[-1] = min(t_new[-1], t1)
        record: dict[str, Any] = {"op": "resample", "rate_hz": rate}
    elif n_samples is not None:
        t_new = np.linspace(t0, t1, int(n_samples))
        record = {"op": "resample", "n_samples": int(n_samples)}
    else:
        t_new = t_arg
        if t_new.ndim != 1 or t_new.shape[0] < 2:
            raise ValueError(f"t: expected a 1-D array of >= 2 time stamps, got {t_new.shape}")
        if not np.all(np.isfinite(t_new)):
            raise ValueError("t: expected finite time stamps, got NaN or inf")
        if not np.all(np.diff(t_new) > 0):
            raise ValueError("t: time stamps must be strictly increasing")
        if t_new[0] < t0 or t_new[-1] > t1:
            raise ValueError(
                f"t: new time stamps [{t_new[0]:.9g}, {t_new[-1]:.9g}] s leave the "
                f"recording's [{t0:.9g}, {t1:.9g}] s; resample does not extrapolate"
            )
        record = {"op": "resample", "t": "given", "n_samples": int(t_new.shape[0])}
    return t_new, record


def resample(
    demo: Demo,
    rate: float | None = None,
    *,
    t: ArrayLike | None = None,
    n_samples: int | None = None,
) -> Demo:
    """Resample a recording at a fixed rate or at given time stamps.

    Joint angles, positions, the wrench and recorded velocities/accelerations are
    interpolated linearly; orientations by spherical linear interpolation (slerp) between
    the neighbouring samples, which is exact for a rotation at constant rate between them.
    Nothing is extrapolated.

    Parameters
    ----------
    demo : Demonstration or DemonstrationLibrary
        The recording(s).
    rate : float, optional
        Sampling rate in Hz. The new time stamps are ``t[0] + k / rate`` for every
        ``k >= 0`` with ``k / rate <= duration`` (to within 1e-9 of a sample). When the
        duration is not a multiple of ``1 / rate``, the last partial interval is not
        covered and the returned recording is shorter by less than ``1 / rate``.
    t : array-like of shape (T_new,), optional
        New time stamps in seconds, strictly increasing, inside ``[t[0], t[-1]]``.
    n_samples : int, optional
        Number of evenly spaced samples from ``t[0]`` to ``t[-1]`` (both included).

    Exactly one of ``rate``, ``t`` and ``n_samples`` must be given; the result has at most
    :data:`MAX_SAMPLES` samples.

    Returns
    -------
    Demonstration or DemonstrationLibrary
        The resampled recording(s); derived velocities/accelerations are derived anew.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.data import Demonstration
    >>> t = np.linspace(0.0, 2.0, 201)  # 100 Hz
    >>> fz = np.where((t > 0.5) & (t < 1.5), 10.0, 0.0)  # one 1 s contact of 10 N
    >>> W = np.column_stack([np.zeros((201, 2)), fz, np.zeros((201, 3))])
    >>> demo = Demonstration(t, np.zeros((201, 1)), W)
    >>> from asm.preprocessing import resample
    >>> print(len(resample(demo, rate=10.0).t), len(resample(demo, n_samples=5).t))
    21 5
    """
    given = [x is not None for x in (rate, t, n_samples)]
    if sum(given) != 1:
        raise ValueError("rate, t, n_samples: give exactly one of them")
    if rate is not None:
        rate = check_scalar(rate, "rate", unit="Hz")
    if n_samples is not None and (
        isinstance(n_samples, bool)
        or not isinstance(n_samples, (int, np.integer))
        or not 2 <= n_samples <= MAX_SAMPLES
    ):
        raise ValueError(f"n_samples: expected an integer in [2, {MAX_SAMPLES}], got {n_samples!r}")
    t_arg = None if t is None else np.asarray(t, dtype=np.float64)

    def one(d: Demonstration) -> Demonstration:
        t_new, record = _new_times(d, rate, n_samples, t_arg)
        idx, u, motion = _interp_rows(d.t, np.asarray(d.motion), t_new)
        if d.kind == "cartesian":
            q = np.asarray(d.quaternions)
            motion[:, 3:] = slerp(q[idx], q[idx + 1], u)
        wrench = None if d.wrench is None else _interp_rows(d.t, np.asarray(d.wrench), t_new)[2]
        vel = acc = None
        if d.has_velocities:
            vel = _interp_rows(d.t, np.asarray(d.velocities), t_new)[2]
        if d.has_accelerations:
            acc = _interp_rows(d.t, np.asarray(d.accelerations), t_new)[2]
        return d.replace(
            t=t_new,
            motion=motion if d.motion.shape[1] else None,
            wrench=wrench,
            velocities=vel,
            accelerations=acc,
            metadata=_history(d, record),
        )

    return _over_library(demo, one)
