r"""Alignment on events: registration of a library's recordings over progress.

A sensory model indexed by progress ``s = t / tau`` blends what its recordings do at the
same ``s``. When an event moves in ``s`` with the task parameters -- the peg landing on the
bottom of the hole falls at ``s = 0.916`` at 12 cm and ``0.937`` at 14 cm in the insertion
audit -- the generalized profile holds two half steps, a ramp no real landing produces.

Registration removes that phase variation: each recording ``i`` gets a monotone warp
``u = w_i(s)`` so that what happens at the same moment of the task happens at the same
``u``, and a model fitted over ``u`` keeps each event's shape (a step stays a step). The
package, one concept per module:

============================================  ==============================================
:mod:`asm.registration._events`               the events: :func:`detect_force_rise` (the
                                              landing), :func:`detect_contact_onset`,
                                              :func:`detect_contact_release`,
                                              :func:`detect_position_landing`,
                                              :func:`library_event_phases`, :data:`EVENTS`
:mod:`asm.registration._landmarks`            the landmark warp (Ramsay and Silverman,
                                              *Functional Data Analysis*, 2nd ed., Springer
                                              2005, ch. 7, §7.3): :func:`landmark_warp`,
                                              :func:`landmark_register`
:mod:`asm.registration._dtw`                  the alternative without events, dynamic time
                                              warping of the force magnitudes (the optional
                                              extra ``dtw``, dtw-python): :func:`dtw_warp`,
                                              :func:`dtw_register`
:mod:`asm.registration._regressor`            the sensory model on registered progress,
                                              with the events learned over the task
                                              parameters: :class:`RegisteredRegressor`
                                              (``"lwr-registered"``), :data:`WARPS`,
                                              :class:`RegistrationWarning`
============================================  ==============================================

The landing detector (:func:`detect_force_rise`) uses the **axial force rise**, not the
position: the estimator table holds progress and the wrench only (no pose), and the force
rise is the feature the sensory model must reproduce. In the LWR-4's replayed recordings
(wrench estimated from joint torques, low-pass filtered) the force rises about 40 ms after
the tool first comes within 1 mm of its final position (17 ms after 0.1 mm), so a position
landmark would align the recordings' poses but leave the force steps apart.
:func:`detect_position_landing` (the first sample within a tolerance of the final position
along an axis, default the tool ``z``) is offered for recordings that hold a pose
(:func:`library_event_phases`).

Examples
--------
The events a registered model can be asked for (``RegisteredRegressor(event=...)``), and
how it generalizes their phases (``warp=...``):

>>> from asm.registration import EVENTS, WARPS
>>> EVENTS
('force_rise', 'onset', 'release', 'dtw')
>>> WARPS
('latest', 'lwr', 'linear')
"""

from asm.registration._dtw import dtw_register, dtw_warp
from asm.registration._events import (
    EVENTS,
    detect_contact_onset,
    detect_contact_release,
    detect_force_rise,
    detect_position_landing,
    library_event_phases,
)
from asm.registration._landmarks import landmark_register, landmark_warp
from asm.registration._regressor import WARPS, RegisteredRegressor, RegistrationWarning

__all__ = [
    "EVENTS",
    "WARPS",
    "RegisteredRegressor",
    "RegistrationWarning",
    "detect_contact_onset",
    "detect_contact_release",
    "detect_force_rise",
    "detect_position_landing",
    "dtw_register",
    "dtw_warp",
    "landmark_register",
    "landmark_warp",
    "library_event_phases",
]

# Saved models name the class by this module (as before the split, when this package was
# one module): asm.load resolves "asm.registration.RegisteredRegressor".
RegisteredRegressor.__module__ = __name__
RegistrationWarning.__module__ = __name__
