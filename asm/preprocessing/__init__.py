"""Preprocessing of recordings: resampling, filtering, contact segmentation, compensation.

Every function takes a :class:`~asm.data.Demonstration` (or a
:class:`~asm.data.DemonstrationLibrary`, processed recording by recording) and returns a new
one; nothing is modified in place. Each step appends a record ``{"op": name, ...}`` to the
list ``metadata["preprocessing"]`` of the result, so a recording carries its history.

- :func:`resample` to a common rate (linear interpolation; slerp for quaternions);
- :func:`lowpass`: zero-phase Butterworth filtering of the wrench;
- :func:`segment_contact`: drop the approach before the contact onset (Kramberger et al.
  2016, §III-A: "segmented according to the contact between the peg and the base object,
  discarding the approach movement");
- :func:`moving_average` and :func:`subtract_reference`: the self-motion compensation of
  Girgin and Ugur, §III-B (both runs averaged with a 30 ms moving window, the free-motion run
  subtracted);
- :func:`drop_channels` / :func:`select_channels` (Girgin and Ugur, §III-C, drop Fz, Tx, Ty);
- :func:`to_frame`: the wrench in the sensor, tool or base frame, the lever arm included in
  the moments (:func:`transform_wrench`, :func:`wrench_frame`);
- :func:`split_trials`, :func:`trim`, :func:`library_from_log`: trials out of long logs, by
  time windows, a marker or contact (:func:`contact_intervals`, :func:`detect_contacts`: a
  hysteresis on the low-pass filtered force magnitude with minimum durations).

Examples
--------
>>> from asm import preprocessing as pp
>>> print(pp.DEFAULT_CUTOFF_HZ, pp.DEFAULT_MIN_CONTACT_S, pp.DEFAULT_MIN_GAP_S, pp.UNIFORM_RTOL)
5.0 0.2 0.1 0.001
>>> print(pp.WRENCH_FRAMES)
('sensor', 'tool', 'base')
"""

from __future__ import annotations

from asm.preprocessing._channels import drop_channels, select_channels
from asm.preprocessing._contacts import (
    DEFAULT_CUTOFF_HZ,
    DEFAULT_MIN_CONTACT_S,
    DEFAULT_MIN_GAP_S,
    contact_intervals,
    detect_contacts,
)
from asm.preprocessing._filters import UNIFORM_RTOL, lowpass, moving_average
from asm.preprocessing._frames import WRENCH_FRAMES, to_frame, transform_wrench, wrench_frame
from asm.preprocessing._reference import subtract_reference
from asm.preprocessing._resample import resample
from asm.preprocessing._segmentation import segment_contact
from asm.preprocessing._trials import library_from_log, split_trials, trim

__all__ = [
    "DEFAULT_CUTOFF_HZ",
    "DEFAULT_MIN_CONTACT_S",
    "DEFAULT_MIN_GAP_S",
    "UNIFORM_RTOL",
    "WRENCH_FRAMES",
    "contact_intervals",
    "detect_contacts",
    "drop_channels",
    "library_from_log",
    "lowpass",
    "moving_average",
    "resample",
    "segment_contact",
    "select_channels",
    "split_trials",
    "subtract_reference",
    "to_frame",
    "transform_wrench",
    "trim",
    "wrench_frame",
]
