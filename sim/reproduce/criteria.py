"""The fixed criteria of the reproduction table and the row they fill.

Each criterion is a pure function of the measured numbers (no simulation): it returns True
when the paper's observation is reproduced. The thresholds are the module constants below,
fixed before any run (issue 12); they are never adjusted to turn a row green.

References
----------
Kramberger et al. 2016, §IV, Figs. 7-10 (K1-K4); Abu-Dakka et al. 2015 (K5, the iterative
learning of the feed-forward term Kramberger et al. 2016, §III-C build on); Girgin and Ugur,
§III-F, Figs. 3, 5 and §III-G, Fig. 6 (G1-G5).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

__all__ = [
    "G1_EARLY_FRACTION",
    "G1_MIN_SHARE",
    "G3_MAX_ERROR_M",
    "G3_TOLERANCE_M",
    "G4_MAX_FRACTION",
    "G4_MIN_QUIET_SHARE",
    "K1_MAX_RATIO",
    "K2_MAX_RATIO",
    "K3_MIN_RATIO",
    "K4_MIN_SHARE",
    "ObservationRow",
    "g1_reproduced",
    "g2_reproduced",
    "g3_reproduced",
    "g4_reproduced",
    "g5_reproduced",
    "k1_reproduced",
    "k2_reproduced",
    "k3_reproduced",
    "k4_reproduced",
    "k5_reproduced",
]

#: K1: mean RMS(generalized - measured) / mean RMS(generalized - nearest), at most
K1_MAX_RATIO = 0.5
#: K2: offline prediction RMSE of the generalized / the nearest profile, at most
K2_MAX_RATIO = 0.8
#: K3: duration with the nearest / with the generalized forces, at least
K3_MIN_RATIO = 1.1
#: K4: share of the UR5's nearest-force executions ending in a protective stop, at least
K4_MIN_SHARE = 0.5
#: G1: share of misplaced runs without coupling whose box slips early, at least
G1_MIN_SHARE = 2.0 / 3.0
#: G1: "early" = a slip at a progress t / tau of at most this (the first half of the push)
G1_EARLY_FRACTION = 0.5
#: G3: final error with coupling may exceed the one without by at most this (m)
G3_TOLERANCE_M = 0.01
#: G3: both controllers reach the target: each mean final error at most this (m; issue 19)
G3_MAX_ERROR_M = 0.01
#: G4: every onset at a progress t / tau of at most this
G4_MAX_FRACTION = 0.6
#: G4: the detector stays silent (no onset) in at least this share of the default-box runs,
#: where Girgin and Ugur's forces follow the prediction (Fig. 3; issue 19)
G4_MIN_QUIET_SHARE = 2.0 / 3.0


@dataclass
class ObservationRow:
    """One observation of the papers, its measure and whether the simulation reproduces it.

    Attributes
    ----------
    id : str
        ``"K1"`` ... ``"K5"`` (Kramberger et al. 2016), ``"G1"`` ... ``"G5"`` (Girgin and Ugur).
    paper, figure : str
        The paper and the figure or section the observation is taken from.
    observation : str
        What the paper observes, in words.
    measure : str
        How ``value`` and ``spread`` are computed (units, what the spread is).
    value, spread : float or None
        The measured number and its spread over seeds (None when it could not be measured,
        e.g. no onset found).
    criterion : str
        The fixed criterion, in words.
    reproduced : bool
        Whether the criterion holds.
    details : dict
        Further numbers (per setup, per condition), JSON-serialisable.

    Examples
    --------
    >>> from sim.reproduce.criteria import ObservationRow
    >>> from sim.reproduce.table import rows_to_json
    >>> row = ObservationRow("K1", "Kramberger 2016", "Fig. 7", "forces track the generalized ones",
    ...                      "RMS ratio", 0.62, 0.07, "<= 0.5", False)
    >>> print(row.id, row.reproduced, rows_to_json([row])[0]["value"])
    K1 False 0.62
    """

    id: str
    paper: str
    figure: str
    observation: str
    measure: str
    value: float | None
    spread: float | None
    criterion: str
    reproduced: bool
    details: dict[str, Any] = field(default_factory=dict)


def _finite(v: float | None) -> bool:
    return v is not None and math.isfinite(float(v))


def _all_setups(per_setup: Mapping[str, float | None], test) -> bool:
    if not per_setup:
        return False
    return all(_finite(v) and bool(test(float(v))) for v in per_setup.values())


def k1_reproduced(ratio_per_setup: Mapping[str, float | None]) -> bool:
    """K1: RMS(generalized - measured) / RMS(generalized - nearest) <= 0.5 in every setup.

    Parameters
    ----------
    ratio_per_setup : mapping of str to float
        The ratio (dimensionless) per robot/peg setup; a missing (None/NaN) one fails.

    Examples
    --------
    >>> from sim.reproduce.criteria import k1_reproduced
    >>> k1_reproduced({"lwr4 round": 0.4, "ur5 round": 0.45}), k1_reproduced({"lwr4 round": 0.6})
    (True, False)
    """
    return _all_setups(ratio_per_setup, lambda r: r <= K1_MAX_RATIO)


def k2_reproduced(ratio_per_setup: Mapping[str, float | None]) -> bool:
    """K2: prediction RMSE generalized / nearest <= 0.8 in every setup (ratio per setup).

    Examples
    --------
    >>> from sim.reproduce.criteria import k2_reproduced
    >>> k2_reproduced({"lwr4 round": 0.7, "ur5 round": 0.75}), k2_reproduced({"lwr4 round": 0.9})
    (True, False)
    """
    return _all_setups(ratio_per_setup, lambda r: r <= K2_MAX_RATIO)


def k3_reproduced(ratio_per_setup: Mapping[str, float | None]) -> bool:
    """K3: duration nearest / generalized >= 1.1 in every (LWR-4) setup given.

    Examples
    --------
    >>> from sim.reproduce.criteria import k3_reproduced
    >>> k3_reproduced({"lwr4 round": 1.3, "lwr4 square": 1.2}), k3_reproduced({"lwr4 round": 1.0})
    (True, False)
    """
    return _all_setups(ratio_per_setup, lambda r: r >= K3_MIN_RATIO)


def k4_reproduced(nearest_stop_share: float | None, generalized_stops: int) -> bool:
    """K4: protective stops in >= half of the UR5 nearest executions, none for generalized.

    Parameters
    ----------
    nearest_stop_share : float
        Stopped / all UR5 executions with the nearest forces, in [0, 1].
    generalized_stops : int
        Number of UR5 executions with the generalized forces that stopped.

    Examples
    --------
    >>> from sim.reproduce.criteria import k4_reproduced
    >>> k4_reproduced(0.6, generalized_stops=0), k4_reproduced(0.6, generalized_stops=1)
    (True, False)
    """
    return (
        _finite(nearest_stop_share)
        and float(nearest_stop_share) >= K4_MIN_SHARE
        and int(generalized_stops) == 0
    )


def k5_reproduced(last_over_first: Mapping[str, Sequence[float | None]]) -> bool:
    """K5: force error and duration both lower at the last repetition than at the first.

    Parameters
    ----------
    last_over_first : mapping of str to (float, float)
        Per setup, (force RMSE last / first, duration last / first) of the iterative
        learning repetitions; both must be < 1 in every setup.

    Examples
    --------
    >>> from sim.reproduce.criteria import k5_reproduced
    >>> k5_reproduced({"lwr4 round": (0.5, 0.9)}), k5_reproduced({"lwr4 round": (0.5, 1.1)})
    (True, False)
    """
    if not last_over_first:
        return False
    return all(
        all(_finite(v) and float(v) < 1.0 for v in pair) for pair in last_over_first.values()
    )


def g1_reproduced(slip_fractions: Sequence[float | None]) -> bool:
    """G1: the box slips within the first half of the push in >= 2/3 of the runs.

    Parameters
    ----------
    slip_fractions : sequence of float or None
        Per misplaced run without coupling, the slip time as a fraction ``t / tau`` of the
        push (None: no slip). Slips after ``G1_EARLY_FRACTION`` count as not early.

    Examples
    --------
    >>> from sim.reproduce.criteria import g1_reproduced
    >>> g1_reproduced([0.2, 0.3, 0.8]), g1_reproduced([0.9, 0.8, 0.2])
    (True, False)
    """
    n = len(slip_fractions)
    if n == 0:
        return False
    early = sum(1 for f in slip_fractions if _finite(f) and float(f) <= G1_EARLY_FRACTION)
    return early / n >= G1_MIN_SHARE - 1e-12


def g2_reproduced(
    slips: Iterable[bool], stops: Iterable[bool], error_with: float, error_without: float
) -> bool:
    """G2: with coupling no run slips or stops and the mean final error is below the other's.

    Parameters
    ----------
    slips, stops : iterable of bool
        Per misplaced run with coupling: whether the box slipped, whether a protective stop
        (or a simulation fault) ended the run.
    error_with, error_without : float
        Mean final box position error (m) with and without coupling.

    Examples
    --------
    >>> from sim.reproduce.criteria import g2_reproduced
    >>> g2_reproduced([False, False], [False, False], error_with=0.01, error_without=0.05)
    True
    """
    return (
        not any(slips)
        and not any(stops)
        and _finite(error_with)
        and _finite(error_without)
        and float(error_with) < float(error_without)
    )


def g3_reproduced(error_with: float, error_without: float) -> bool:
    """G3: default box, both controllers reach the target, coupling no worse by > 1 cm.

    Both mean final box errors are at most :data:`G3_MAX_ERROR_M` (1 cm), *and* the one
    with coupling is at most the one without plus :data:`G3_TOLERANCE_M` (1 cm). Errors in m.

    Examples
    --------
    >>> from sim.reproduce.criteria import g3_reproduced
    >>> g3_reproduced(error_with=0.006, error_without=0.004), g3_reproduced(0.03, 0.004)
    (True, False)
    """
    return (
        _finite(error_with)
        and _finite(error_without)
        and float(error_with) <= G3_MAX_ERROR_M
        and float(error_without) <= G3_MAX_ERROR_M
        and float(error_with) <= float(error_without) + G3_TOLERANCE_M
    )


def g4_reproduced(
    onset_fractions: Sequence[float | None], default_onsets: Sequence[bool] | None
) -> bool:
    """G4: an onset in every misplaced run, each early, and silence where the box is placed.

    Parameters
    ----------
    onset_fractions : sequence of float or None
        Per misplaced run with coupling, the onset time as a fraction ``t / tau`` of the push
        (None: none found). Every run needs one, each at most :data:`G4_MAX_FRACTION`.
    default_onsets : sequence of bool or None
        Per default-box run, whether the detector found an onset. At most
        ``1 - G4_MIN_QUIET_SHARE`` of them may have one. ``None`` (not measured, e.g. a
        sweep of misplaced runs only) fails the criterion: half of it cannot be checked.

    Examples
    --------
    >>> from sim.reproduce.criteria import g4_reproduced
    >>> g4_reproduced([0.2, 0.3], default_onsets=[False, False]), g4_reproduced([0.2, None], None)
    (True, False)
    """
    if not onset_fractions or not all(_finite(f) for f in onset_fractions):
        return False
    if not all(float(f) <= G4_MAX_FRACTION for f in onset_fractions):
        return False
    if default_onsets is None or len(default_onsets) == 0:
        return False
    quiet = sum(1 for o in default_onsets if not o) / len(default_onsets)
    return quiet >= G4_MIN_QUIET_SHARE - 1e-12


def g5_reproduced(rmse_interpolated: float, rmse_a: float, rmse_b: float) -> bool:
    """G5: the interpolated model's RMSE at C below both single models' (N).

    Examples
    --------
    >>> from sim.reproduce.criteria import g5_reproduced
    >>> g5_reproduced(rmse_interpolated=1.2, rmse_a=2.0, rmse_b=1.5), g5_reproduced(1.8, 2.0, 1.5)
    (True, False)
    """
    vals = (rmse_interpolated, rmse_a, rmse_b)
    return all(_finite(v) for v in vals) and rmse_interpolated < min(rmse_a, rmse_b)
