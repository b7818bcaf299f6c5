"""Upper bounds of the pushing environments' periods, durations and commands.

Every period, duration and count a caller passes is checked against these at once, so an
absurd value (``control_dt=1e300``) is rejected with a message naming the argument instead of
running for ever; joint commands are checked every tick, so a non-finite or absurd target is a
:class:`ValueError` that leaves the environment as it was.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm.checks import check_choice, check_flag, check_scalar, check_seed
from sim.faults import check_timestep

__all__ = [
    "MAX_CONTROL_DT",
    "MAX_DURATION",
    "MAX_JOINT_SPEED_TARGET",
    "MAX_JOINT_TARGET",
    "MAX_PHYSICS_DT",
    "MAX_SUBSTEPS",
    "check_choice",
    "check_flag",
    "check_period",
    "check_real",
    "check_seed",
    "check_targets",
    "check_timestep",
    "joint_command",
    "joint_targets3",
]

_F64 = np.dtype(np.float64)

#: Longest control period (s): 100 physics steps of 1 ms.
MAX_CONTROL_DT = 0.1
#: Longest physics step of the pymunk scene (s).
MAX_PHYSICS_DT = 0.002
#: Most physics steps per control tick.
MAX_SUBSTEPS = 1000
#: Longest push or settling time (s).
MAX_DURATION = 600.0
#: Largest joint position target (rad, absolute value): two turns.
MAX_JOINT_TARGET = 4.0 * math.pi
#: Largest joint velocity target (rad/s, absolute value).
MAX_JOINT_SPEED_TARGET = 100.0


def check_period(name: str, value: float, upper: float, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a float if it is a finite time in (0, upper] (or [0, upper]).

    Parameters
    ----------
    name : str
        Argument name for the message.
    value : float
        The period or duration (s).
    upper : float
        Its documented upper bound (s).
    allow_zero : bool, default=False
        Accept 0.

    Raises
    ------
    ValueError
        Naming ``name``, the value and the admissible range.

    Examples
    --------
    >>> from sim.pushing.bounds import check_period
    >>> check_period("control_dt", 0.001, upper=0.1)
    0.001
    >>> check_period("control_dt", 0.0, upper=0.1)
    Traceback (most recent call last):
        ...
    ValueError: control_dt: expected a time in (0, 0.1] s, got 0.0
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a time in s, got {value!r}") from None
    lo_ok = v >= 0 if allow_zero else v > 0
    if not (math.isfinite(v) and lo_ok and v <= upper):
        bracket = "[0" if allow_zero else "(0"
        raise ValueError(f"{name}: expected a time in {bracket}, {upper:g}] s, got {value!r}")
    return v


def check_real(
    value: Any,
    name: str,
    low: float,
    high: float,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> float:
    """Return ``value`` as a float if it is a finite real number in ``[low, high]``.

    Parameters
    ----------
    value : Any
        A real number (bool, str, None, complex and arrays are refused).
    name : str
        Argument name for the message.
    low, high : float
        Bounds of the accepted range.
    low_open, high_open : bool, default=False
        Exclude ``low`` (``high``) itself.
    unit : str, default=""
        Unit shown in the message.

    Raises
    ------
    ValueError
        Naming ``name``, the range and the value (also for a value of the wrong type).

    Examples
    --------
    >>> from sim.pushing.bounds import check_real
    >>> check_real(0.5, "box_mass", 0.1, 50.0, unit="kg")
    0.5
    >>> check_real(100.0, "box_mass", 0.1, 50.0, unit="kg")
    Traceback (most recent call last):
        ...
    ValueError: box_mass: expected a finite number in [0.1, 50] ...
    """
    return check_scalar(
        value, name, low=low, high=high, low_open=low_open, high_open=high_open, unit=unit
    )


def check_targets(name: str, values: tuple[float, ...], bound: float, unit: str) -> None:
    """Raise ValueError naming ``name`` unless every value is finite and ``|v| <= bound``.

    Examples
    --------
    >>> from sim.pushing.bounds import check_targets
    >>> check_targets("q_target", (0.1, -0.2, 0.3), bound=10.0, unit="rad")
    >>> check_targets("q_target", (0.1, float("nan"), 0.3), bound=10.0, unit="rad")
    Traceback (most recent call last):
        ...
    ValueError: q_target: expected finite values with |value| <= ...
    """
    for v in values:
        if not (-bound <= v <= bound):  # False for NaN
            raise ValueError(
                f"{name}: expected finite values with |value| <= {bound:g} {unit}, "
                f"got {list(values)}"
            )


def joint_command(
    value: ArrayLike, name: str, n: int, bound: float, unit: str
) -> NDArray[np.float64]:
    """Return ``value`` as an (n,) float64 command, checked finite and within ``bound``.

    Raises
    ------
    ValueError
        Naming ``name`` if the shape is not (n,) or a value is non-finite or beyond ``bound``.

    Examples
    --------
    >>> from sim.pushing.bounds import joint_command
    >>> joint_command([0.0, 0.5], "q_target", 2, 3.0, "rad")
    array([0. , 0.5])
    """
    a = value
    if type(a) is not np.ndarray or a.dtype != np.float64:
        try:
            a = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: expected {n} numbers ({unit}), got {value!r}") from None
    if a.shape != (n,):
        raise ValueError(f"{name}: expected shape ({n},), got {a.shape}")
    check_targets(name, tuple(a.tolist()), bound, unit)
    return a


def joint_targets3(
    value: ArrayLike, name: str, bound: float, what: str
) -> tuple[float, float, float]:
    """Return three floats of a joint command, each finite and within ``bound``.

    Raises
    ------
    ValueError
        Naming ``name`` for a wrong shape, a non-finite value or one beyond ``bound``.

    Examples
    --------
    >>> from sim.pushing.bounds import joint_targets3
    >>> joint_targets3([0.1, 0.2, 0.3], "q_target", 10.0, "joint angles (rad)")
    (0.1, 0.2, 0.3)
    """
    if type(value) is np.ndarray and value.dtype == _F64 and value.shape == (3,):
        v0, v1, v2 = value.tolist()  # the control loop's case
        if -bound <= v0 <= bound and -bound <= v1 <= bound and -bound <= v2 <= bound:
            return v0, v1, v2
    try:
        a = value if isinstance(value, np.ndarray) else np.asarray(value, float)
    except (TypeError, ValueError):
        a = np.empty(0)
    if a.shape == (3,) and a.dtype.kind in "fiu":
        if a.dtype == _F64:
            v0, v1, v2 = a.tolist()
        else:
            v0, v1, v2 = float(a[0]), float(a[1]), float(a[2])
        if -bound <= v0 <= bound and -bound <= v1 <= bound and -bound <= v2 <= bound:
            return v0, v1, v2
    raise ValueError(f"{name}: expected 3 finite {what} within ±{bound:g}, got {value!r}")


def reseed(rng: np.random.Generator, seed: int | None) -> None:
    """Reseed ``rng`` in place (whoever holds it keeps the same generator); None: no change.

    Parameters
    ----------
    rng : numpy.random.Generator
        An environment's generator (shared with its wrench sensor).
    seed : int or None
        The new seed (a non-negative integer): the state becomes that of
        ``numpy.random.default_rng(seed)``.

    Raises
    ------
    ValueError
        ``seed`` is not a non-negative integer (naming ``seed``); ``rng`` is unchanged.
    """
    if seed is not None:
        seed = check_seed(seed)
        rng.bit_generator.state = np.random.default_rng(seed).bit_generator.state
