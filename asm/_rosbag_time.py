"""Time in a bag: header or receive time, per-topic checks, one common time grid.

Where each topic's times come from (:func:`_choose_time`), the checks of a topic's series
(order, frame ids, finite values, unit quaternions, gaps), and the alignment of all topics
onto the wrench stamps or a uniform grid over their overlap (linear interpolation, slerp for
orientations). The rules are in the module notes of :mod:`asm.rosbag` (Time).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation, Slerp

from asm._rosbag_messages import _NS, _fmt_stamp, _Series

__all__ = ["DEFAULT_MAX_GAP", "MAX_RATE", "MAX_RESAMPLED_SAMPLES", "TIME_SOURCES"]

#: Where the time of a message comes from (the ``time_source`` argument).
TIME_SOURCES = ("auto", "header", "receive")
#: Default largest admissible time between two consecutive messages of a topic, seconds.
DEFAULT_MAX_GAP = 0.1
#: Highest resampling ``rate``, Hz (force/torque sensors stream at up to a few kHz).
MAX_RATE = 1e5
#: Most samples of a recording resampled at ``rate`` (16.7 min at 1 kHz; about 110 MB for a
#: Cartesian recording, whose 14 float64 columns take 112 bytes a sample).
MAX_RESAMPLED_SAMPLES = 1_000_000


def _choose_time(s: _Series, time_source: str) -> None:
    """Time the series by its header stamps or the bag's receive time (``s.source``)."""
    unstamped = s.msgtype == "geometry_msgs/msg/Wrench"
    if unstamped and time_source == "header":
        raise ValueError(
            f"time_source: {s.topic!r} holds {s.msgtype}, which has no header stamp; expected "
            "time_source='auto' or 'receive' (the bag's receive time)"
        )
    zeros = sum(1 for x in s.stamps if x == 0)
    if time_source == "receive" or unstamped or (s.stamps and zeros == len(s.stamps)):
        if time_source == "header":
            raise ValueError(
                f"time_source: every header stamp on {s.topic!r} is 0; expected "
                "time_source='auto' or 'receive' to use the bag's receive time"
            )
        s.stamps = list(s.received)
        s.source = "receive"
    elif zeros:
        k = next(i for i, x in enumerate(s.stamps) if x == 0)
        raise ValueError(
            f"{s.arg}: {zeros} of the {len(s.stamps)} header stamps on {s.topic!r} are 0 (the "
            f"first in message {k}), the others are not; expected all or none (pass "
            "time_source='receive' to use the bag's receive time for the whole topic)"
        )


def _check_series(
    s: _Series, path: Path, unit_tol: float
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Stamps and values of one topic as arrays; empty, unordered or bad values raise.

    ``unit_tol`` bounds ``| |q| - 1 |`` of a pose's quaternions (the recordings' own,
    :data:`asm.data.QUATERNION_NORM_TOL`, passed in: this module is below :mod:`asm.data`).
    """
    if len(s.stamps) < 2:
        raise ValueError(
            f"{s.arg}: topic {s.topic!r} in {path} has {len(s.stamps)} usable "
            "message(s), need at least 2"
        )
    if len(s.frames) > 1:
        raise ValueError(f"{s.arg}: header.frame_id changes within {s.topic!r}: {sorted(s.frames)}")
    if len(s.children) > 1:
        raise ValueError(
            f"{s.arg}: child_frame_id changes within {s.topic!r}: {sorted(s.children)}; "
            "expected the pose of one frame"
        )
    stamps = np.asarray(s.stamps, dtype=np.int64)
    bad = np.flatnonzero(np.diff(stamps) <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        raise ValueError(
            f"{s.arg}: header stamps on {s.topic!r} do not strictly increase: message "
            f"{k} has stamp {_fmt_stamp(stamps[k])} s after {_fmt_stamp(stamps[k - 1])} s"
        )
    rows = np.asarray(s.rows, dtype=float)
    if not np.all(np.isfinite(rows)):
        k = int(np.flatnonzero(~np.all(np.isfinite(rows), axis=1))[0])
        raise ValueError(f"{s.arg}: message {k} on {s.topic!r} holds NaN or inf")
    if s.role == "pose":
        norm = np.linalg.norm(rows[:, 3:], axis=1)
        off = np.flatnonzero(np.abs(norm - 1.0) > unit_tol)
        if off.size:
            k = int(off[0])
            raise ValueError(
                f"pose_topic: orientation of message {k} on {s.topic!r} has norm {norm[k]:.6g}, "
                f"expected a unit quaternion (tolerance {unit_tol})"
            )
    return stamps, rows


def _check_gaps(
    s: _Series, stamps: NDArray[np.int64], origin: int, last: int, max_gap: float | None
) -> None:
    """Raise when consecutive messages within ``[origin, last]`` are over ``max_gap`` apart."""
    if max_gap is None:
        return
    used = (stamps[1:] > origin) & (stamps[:-1] < last)
    dt = np.diff(stamps) / _NS
    over = np.flatnonzero(used & (dt > max_gap))
    if over.size:
        k = int(over[0])
        a, b = int(stamps[k]), int(stamps[k + 1])
        raise ValueError(
            f"max_gap: no message on {s.topic!r} for {dt[k]:.6g} s between t = "
            f"{(a - origin) / _NS:.6g} s and t = {(b - origin) / _NS:.6g} s of the recording "
            f"(stamps {_fmt_stamp(a)} to {_fmt_stamp(b)}), more than max_gap = {max_gap:g} s; "
            "pass a larger max_gap or max_gap=None to accept it"
        )


def _target(
    series: Sequence[_Series], stamps: Sequence[NDArray[np.int64]], rate: float | None
) -> tuple[int, int, NDArray[np.float64], NDArray[np.int64] | None]:
    """First and last stamp (ns), recording times (s) and, on wrench stamps, its rows used.

    ``series[0]`` / ``stamps[0]`` is the wrench (see :func:`_make_series`).
    """
    lo = max(int(s[0]) for s in stamps)
    hi = min(int(s[-1]) for s in stamps)
    spans = "; ".join(
        f"{x.topic!r} from {_fmt_stamp(s[0])} to {_fmt_stamp(s[-1])} s"
        for x, s in zip(series, stamps, strict=True)
    )
    if hi <= lo:
        raise ValueError(f"the topics do not overlap in time (header stamps: {spans})")
    if rate is None:
        keep = np.flatnonzero((stamps[0] >= lo) & (stamps[0] <= hi))
        if keep.size < 2:
            raise ValueError(
                f"the overlap of the topics holds {keep.size} wrench sample(s), need at least "
                f"2 (header stamps: {spans})"
            )
        origin = int(stamps[0][keep[0]])
        return origin, int(stamps[0][keep[-1]]), (stamps[0][keep] - origin) / _NS, keep
    n = math.floor((hi - lo) / _NS * rate + 1e-9) + 1
    if n > MAX_RESAMPLED_SAMPLES:
        raise ValueError(
            f"rate: the overlap of the topics lasts {(hi - lo) / _NS:.6g} s; at {rate:g} Hz "
            f"that is {n} samples, more than MAX_RESAMPLED_SAMPLES = {MAX_RESAMPLED_SAMPLES}; "
            "expected a rate of at most "
            f"{(MAX_RESAMPLED_SAMPLES - 1) / ((hi - lo) / _NS):.6g} Hz, or rate=None to keep "
            "the wrench stamps"
        )
    if n < 2:
        raise ValueError(
            f"rate: the overlap of the topics lasts {(hi - lo) / _NS:.6g} s, shorter than "
            f"one sample at {rate:g} Hz (header stamps: {spans})"
        )
    return lo, lo + round((n - 1) / rate * _NS), np.arange(n) / rate, None


def _resample(
    rows: NDArray[np.float64], x: NDArray[np.float64], t: NDArray[np.float64], quats: bool
) -> NDArray[np.float64]:
    """Linear interpolation of each column at ``t``; slerp of columns 3:7 when ``quats``."""
    out = np.column_stack([np.interp(t, x, rows[:, j]) for j in range(rows.shape[1])])
    if quats:
        wxyz = rows[:, 3:7]
        rot = Rotation.from_quat(np.column_stack([wxyz[:, 1:], wxyz[:, :1]]))
        xyzw = Slerp(x, rot)(np.clip(t, x[0], x[-1])).as_quat()
        out[:, 3:7] = np.column_stack([xyzw[:, 3:], xyzw[:, :3]])
    return out


def _align(
    series: Sequence[_Series],
    checked: Sequence[tuple[NDArray[np.int64], NDArray[np.float64]]],
    rate: float | None,
    max_gap: float | None,
) -> tuple[int, NDArray[np.float64], dict[str, NDArray[np.float64]]]:
    """Origin stamp (ns), recording times (s) and each role's values on them."""
    stamps = [c[0] for c in checked]
    origin, last, t, keep = _target(series, stamps, rate)
    for s, st in zip(series, stamps, strict=True):
        _check_gaps(s, st, origin, last, max_gap)
    aligned = {}
    for s, (st, rows) in zip(series, checked, strict=True):
        if s.role == "wrench" and keep is not None:
            aligned[s.role] = rows[keep]
        else:
            values = _resample(rows, (st - origin) / _NS, t, s.role == "pose")
            if not np.all(np.isfinite(values)):  # the slopes of values near 1e308 overflow
                raise ValueError(
                    f"{s.arg}: the values on {s.topic!r} (up to {np.max(np.abs(rows)):.3g} in "
                    "magnitude) overflow when interpolated onto the common time grid; expected "
                    "values a float64 can interpolate (well below 1e308)"
                )
            aligned[s.role] = values
    return origin, t, aligned
