"""Self-motion compensation: subtract a smoothed free-motion reference run."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from asm._checks import check_scalar
from asm._recording_types import RecordingBase
from asm.preprocessing._common import (
    _history,
    _interp_rows,
    _need_wrench,
    _over_library,
)
from asm.preprocessing._filters import MAX_WINDOW_S, _moving_average

if TYPE_CHECKING:
    from asm.data import Demonstration
    from asm.preprocessing._common import Demo


def subtract_reference(
    demo: Demo,
    reference: Demonstration,
    window_s: float = 0.030,
    *,
    align: str = "progress",
) -> Demo:
    """Self-motion compensation: subtract a free-motion reference run (Girgin and Ugur, §III-B).

    The robot's own motion disturbs the force/torque sensor (up to 2 N in Girgin and Ugur,
    §III-B). The same trajectory is executed without contact; both wrenches are smoothed by
    :func:`moving_average` (30 ms by default) and the smoothed reference is subtracted from
    the smoothed recording: ``F_comp = MA(F_demo) - MA(F_ref)`` at matching points.

    Alignment: the smoothed reference is linearly interpolated at the recording's samples,
    on the progress axis (``align="progress"``, default: the reference's ``s`` at the
    recording's ``s``, which matches the two runs of one DMP even when their durations
    differ) or on time since start (``align="time"``: ``t - t[0]``; the reference must last
    at least as long as the recording).

    Parameters
    ----------
    demo : Demonstration or DemonstrationLibrary
        Recording(s) with contact.
    reference : Demonstration
        The free-motion run, with the same channel names.
    window_s : float, default=0.030
        Moving-average window in seconds.
    align : {"progress", "time"}, default="progress"

    Returns
    -------
    Demonstration or DemonstrationLibrary
        The recording(s) with the compensated wrench; motion unchanged.

    References
    ----------
    Girgin and Ugur, §III-B: the self-motion compensation (measurements averaged with a
    moving window of 30 ms and subtracted from the same trajectory run without contact).

    Examples
    --------
    >>> import numpy as np
    >>> from asm.data import Demonstration
    >>> t = np.linspace(0.0, 2.0, 201)  # 100 Hz
    >>> fz = np.where((t > 0.5) & (t < 1.5), 10.0, 0.0)  # one 1 s contact of 10 N
    >>> W = np.column_stack([np.zeros((201, 2)), fz, np.zeros((201, 3))])
    >>> demo = Demonstration(t, np.zeros((201, 1)), W)
    >>> from asm.preprocessing import subtract_reference
    >>> free = Demonstration(t, np.zeros((201, 1)), W * 0.0 + 1.0)  # the same motion, no contact
    >>> print(np.round(subtract_reference(demo, free).wrench[100], 2))
    [-1. -1.  9. -1. -1. -1.]
    """
    w = check_scalar(window_s, "window_s", high=MAX_WINDOW_S, unit="s")
    if align not in ("progress", "time"):
        raise ValueError(f"align: expected 'progress' or 'time', got {align!r}")
    if not isinstance(reference, RecordingBase):
        raise ValueError(f"reference: expected a Demonstration, got {type(reference).__name__}")
    ref_w = _need_wrench(reference, "subtract_reference (reference)")
    ref_sm = _moving_average(ref_w, np.asarray(reference.t), w)
    if align == "progress":
        ref_axis = np.asarray(reference.progress)
    else:
        ref_axis = np.asarray(reference.t - reference.t[0])

    def one(d: Demonstration) -> Demonstration:
        y = _need_wrench(d, "subtract_reference")
        if d.channel_names != reference.channel_names:
            raise ValueError(
                f"reference: channels {reference.channel_names} differ from the recording's "
                f"{d.channel_names}"
            )
        if align == "progress":
            axis = np.asarray(d.progress)
        else:
            axis = np.asarray(d.t - d.t[0])
            if axis[-1] > ref_axis[-1] * (1 + 1e-12):
                raise ValueError(
                    f"reference: lasts {reference.duration:.6g} s, shorter than the recording "
                    f"({d.duration:.6g} s); use align='progress' or a longer reference"
                )
        _, _, ref_at = _interp_rows(ref_axis, ref_sm, np.minimum(axis, ref_axis[-1]))
        out = _moving_average(y, np.asarray(d.t), w) - ref_at
        record = {"op": "subtract_reference", "window_s": w, "align": align}
        return d.replace(wrench=out, metadata=_history(d, record))

    return _over_library(demo, one)
