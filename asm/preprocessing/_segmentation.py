"""Contact segmentation: drop the approach before the contact onset."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from asm._checks import check_scalar
from asm.preprocessing._channels import _resolve_channels
from asm.preprocessing._common import _history, _need_wrench, _over_library

if TYPE_CHECKING:
    from asm.data import Demonstration
    from asm.preprocessing._common import Demo


def segment_contact(
    demo: Demo,
    threshold: float,
    channels: Sequence[str | int] = (0, 1, 2),
    *,
    keep_before_s: float = 0.0,
    baseline_s: float = 0.0,
) -> Demo:
    """Drop the approach: keep the recording from the first sample whose force exceeds a threshold.

    The onset is the first sample where the Euclidean norm of the selected channels (by
    default the forces Fx, Fy, Fz) is strictly greater than ``threshold``. The result starts
    there (or ``keep_before_s`` earlier) and its time is re-zeroed, so ``t[0] = 0`` and the
    progress ``s`` of the result runs over the contact phase only. Recorded velocities and
    accelerations are cut alike; derived ones are derived anew from the cut motion.

    Parameters
    ----------
    demo : Demonstration or DemonstrationLibrary
    threshold : float
        Contact threshold in the channels' unit (N for forces), positive.
    channels : sequence of str or int, default=(0, 1, 2)
        Channels whose norm is compared (names or indices).
    keep_before_s : float, default=0.0
        Seconds of the approach to keep before the onset (>= 0; samples at least that close
        to the onset are kept).
    baseline_s : float, default=0.0
        When positive, the mean of the selected channels over the first ``baseline_s``
        seconds (a sensor offset, measured before contact) is subtracted before the norm is
        compared with the threshold: for detection only, the returned wrench is unchanged.

    Returns
    -------
    Demonstration or DemonstrationLibrary
        The contact phase. ``metadata["preprocessing"][-1]`` holds the onset time
        ``onset_t`` and the removed time offset ``t_shift`` (original seconds).

    Raises
    ------
    ValueError
        If the threshold is never exceeded, or fewer than two samples would remain.

    References
    ----------
    Kramberger et al. 2016, §III-A: the peg-in-hole recordings are "segmented according to
    the contact between the peg and the base object, discarding the approach movement".

    Examples
    --------
    >>> from asm import preprocessing, synthetic
    >>> demo = synthetic.make_insertion_like_demonstrations([0.1], n_samples=100)[0]  # 2 -> 17 N
    >>> print(round(demo.duration, 2), round(preprocessing.segment_contact(demo, 5.0).duration, 2))
    3.0 2.85
    """
    thr = check_scalar(threshold, "threshold", unit="N")
    keep = check_scalar(keep_before_s, "keep_before_s", low_open=False, unit="s")
    base = check_scalar(baseline_s, "baseline_s", low_open=False, unit="s")

    def one(d: Demonstration) -> Demonstration:
        w = _need_wrench(d, "segment_contact")
        cols = _resolve_channels(d, channels, "channels")
        sel = w[:, cols]
        if base > 0:
            n_base = int(np.searchsorted(d.t, d.t[0] + base * (1 + 1e-9), side="right"))
            sel = sel - sel[:n_base].mean(axis=0)
        norm = np.linalg.norm(sel, axis=1)
        above = np.flatnonzero(norm > thr)
        if above.size == 0:
            raise ValueError(
                f"threshold: the norm of channels {[d.channel_names[c] for c in cols]} never "
                f"exceeds {thr:g} (largest value {norm.max():.6g}); no contact found"
            )
        onset = int(above[0])
        # inclusive, with a relative slack so that a sample exactly keep_before_s earlier stays
        start = int(np.searchsorted(d.t, d.t[onset] - keep * (1 + 1e-9), side="left"))
        if d.n_samples - start < 2:
            raise ValueError(
                f"threshold: contact starts at the last sample (t = {d.t[onset]:.6g} s); "
                f"fewer than 2 samples would remain"
            )
        shift = float(d.t[start])
        sl = slice(start, None)
        record = {
            "op": "segment_contact",
            "threshold": thr,
            "channels": [d.channel_names[c] for c in cols],
            "onset_t": float(d.t[onset]),
            "t_shift": shift,
            "baseline_s": base,
        }
        return d.replace(
            t=d.t[sl] - shift,
            motion=d.motion[sl] if d.motion.shape[1] else None,
            wrench=w[sl],
            velocities=d.velocities[sl] if d.has_velocities else None,
            accelerations=d.accelerations[sl] if d.has_accelerations else None,
            metadata=_history(d, record),
        )

    return _over_library(demo, one)
