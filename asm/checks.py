"""Argument checks: finite numbers in a range, integers, seeds, flags, choices, magnitudes.

One place for the "finite number in a documented range" check that the DMP, the canonical
system, the coupling term, the admittance law, the iterative learner and the simulations
(``sim``) apply where their parameters are set, so every message has the same form: it names
the argument, the expected range and what was given. Every check returns the value in its
checked type (``float``, ``int``, ``bool``, ``str``, array) and raises a ``ValueError`` (a
``TypeError`` for :func:`check_choice` and :func:`check_flag` given the wrong type) that
names the argument.

Examples
--------
>>> from asm.checks import check_scalar
>>> check_scalar(0.5, "tau", unit="s")
0.5
>>> check_scalar(-1.0, "tau", unit="s")
Traceback (most recent call last):
    ...
ValueError: tau: expected a finite number in (0, inf) s, got -1.0

The data bounds of the sensory models and of loaded files:

>>> from asm.checks import MAGNITUDE_MAX, WEIGHT_MAX
>>> MAGNITUDE_MAX, WEIGHT_MAX
(1e+150, 1e+200)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = [
    "MAGNITUDE_MAX",
    "WEIGHT_MAX",
    "check_choice",
    "check_flag",
    "check_int",
    "check_magnitude",
    "check_radius",
    "check_scalar",
    "check_seed",
]

#: Largest magnitude of a data value that the sensory models fit and that a loaded state may
#: hold: task parameters, sensor readings, mixture means, stored profiles, DMP goals and
#: starts (in their SI units). Squares and products of two such values stay finite
#: (1e300 < 1.8e308), so every model computes with them without overflow.
MAGNITUDE_MAX = 1e150

#: Largest magnitude of a loaded derived coefficient: the RBF weights of LWR-RBF and of a
#: DMP's forcing term, Gram matrix entries. Fitting data bounded by :data:`MAGNITUDE_MAX`
#: gives coefficients far below it, and a normalised average of such weights (a profile, a
#: forcing term) times gains of at most 1e4 stays finite.
WEIGHT_MAX = 1e200


def _interval(low: float, high: float, low_open: bool, high_open: bool) -> str:
    return f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"


def check_scalar(
    value: Any,
    name: str,
    *,
    low: float = 0.0,
    high: float = math.inf,
    low_open: bool = True,
    high_open: bool = False,
    unit: str = "",
) -> float:
    """Return ``value`` as a float after checking it is finite and inside a range.

    Parameters
    ----------
    value : Any
        The value to check (a real number; bool and strings are rejected).
    name : str
        Argument name used in the error message.
    low, high : float, default=(0, inf)
        Bounds of the accepted range.
    low_open, high_open : bool, default=(True, False)
        Whether ``low`` (``high``) itself is excluded.
    unit : str, default=""
        Unit shown in the message (e.g. ``"s"``).

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If ``value`` is not a real number, not finite or outside the range; the message names
        ``name``, the range and the value.

    Examples
    --------
    >>> check_scalar(2, "alpha_s", low=0.0, high=10.0)
    2.0
    >>> check_scalar(float("nan"), "k", low=0.0, low_open=False)
    Traceback (most recent call last):
        ...
    ValueError: k: expected a finite number in [0, inf), got nan
    """
    where = _interval(low, high, low_open, math.isinf(high) or high_open)
    what = f"{name}: expected a finite number in {where}{' ' + unit if unit else ''}"
    if isinstance(value, bool | str | bytes):
        raise ValueError(f"{what}, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError) as exc:
        raise ValueError(f"{what}, got {value!r}") from exc
    if not math.isfinite(v) or (
        (v <= low if low_open else v < low) or (v >= high if high_open else v > high)
    ):
        raise ValueError(f"{what}, got {v!r}")
    return v


def check_int(value: Any, name: str, *, low: int, high: int) -> int:
    """Return ``value`` as an int after checking it is an integer in ``[low, high]``.

    Parameters
    ----------
    value : Any
        An ``int`` or numpy integer (bool and floats are rejected).
    name : str
        Argument name used in the error message.
    low, high : int
        Inclusive bounds.

    Returns
    -------
    int

    Raises
    ------
    ValueError
        If ``value`` is not an integer or outside ``[low, high]``.

    Examples
    --------
    >>> check_int(10, "n_states", low=1, high=100)
    10
    >>> check_int(2.0, "n_states", low=1, high=100)
    Traceback (most recent call last):
        ...
    ValueError: n_states: expected an integer in [1, 100], got 2.0
    """
    ok = not isinstance(value, bool) and isinstance(value, int | np.integer)
    if not ok or not low <= value <= high:
        raise ValueError(f"{name}: expected an integer in [{low}, {high}], got {value!r}")
    return int(value)


def check_magnitude(a: Any, name: str, *, bound: float = MAGNITUDE_MAX) -> np.ndarray:
    """Return ``a`` after checking that every value has magnitude at most ``bound``.

    Parameters
    ----------
    a : array-like of float
        Finite values (already checked for NaN and inf by the caller).
    name : str
        Argument or field name used in the error message.
    bound : float, default=MAGNITUDE_MAX
        Largest admissible ``|value|``.

    Returns
    -------
    ndarray
        ``a`` as an array (not copied).

    Raises
    ------
    ValueError
        ``"<name>: expected values of magnitude <= <bound>, got <largest>"``.

    Examples
    --------
    >>> check_magnitude([1.0, -2.0], "y")
    array([ 1., -2.])
    >>> check_magnitude([1e200], "y")
    Traceback (most recent call last):
        ...
    ValueError: y: expected values of magnitude <= 1e+150, got 1e+200
    """
    arr = np.asarray(a)
    if arr.size:
        big = float(np.max(np.abs(arr)))
        if not big <= bound:  # also NaN
            raise ValueError(f"{name}: expected values of magnitude <= {bound:g}, got {big:.6g}")
    return arr


def check_radius(radius: np.ndarray, name: str = "bandwidth") -> np.ndarray:
    """Return length scales after checking each is at least ``1 / MAGNITUDE_MAX``.

    A kernel radius or a distance scale divides parameter offsets; a scale below
    ``1 / MAGNITUDE_MAX`` (1e-150) makes the reciprocal overflow for offsets within the data
    bound. ``inf`` (a parameter with a single value) is accepted.

    Parameters
    ----------
    radius : array-like of float
        Length scales, one per task parameter (in the task parameters' units).
    name : str, default="bandwidth"
        Argument name used in the error message.

    Returns
    -------
    ndarray of float64
        ``radius`` as a float array.

    Raises
    ------
    ValueError
        Naming ``name`` and the smallest scale.

    Examples
    --------
    >>> check_radius([0.05, float("inf")])
    array([0.05,  inf])
    """
    r = np.asarray(radius, dtype=np.float64)
    if r.size and not np.min(r) >= 1.0 / MAGNITUDE_MAX:
        raise ValueError(
            f"{name}: expected length scales of at least {1.0 / MAGNITUDE_MAX:g} (in the task "
            f"parameters' units; closer values cannot be told apart), got {float(np.min(r)):g}"
        )
    return r


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of the strings ``choices``.

    Parameters
    ----------
    name : str
        Argument name used in the error message (note: the first argument, unlike
        :func:`check_scalar`).
    value : Any
        The value to check.
    choices : tuple of str
        The accepted strings.

    Returns
    -------
    str

    Raises
    ------
    TypeError
        ``value`` is not a string (naming ``name``).
    ValueError
        It is not one of ``choices`` (naming ``name``).

    Examples
    --------
    >>> check_choice("peg", "round", ("round", "square"))
    'round'
    >>> check_choice("peg", "hex", ("round", "square"))
    Traceback (most recent call last):
        ...
    ValueError: peg: expected one of ['round', 'square'], got 'hex'
    """
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected one of {list(choices)} (a str), got {value!r}")
    if value not in choices:
        raise ValueError(f"{name}: expected one of {list(choices)}, got {value!r}")
    return value


def check_flag(name: str, value: Any, *, allow_none: bool = False) -> bool | None:
    """Return ``value`` as a bool (``True``/``False``, numpy bools; ``None`` if allowed).

    Parameters
    ----------
    name : str
        Argument name used in the error message (the first argument, as in
        :func:`check_choice`).
    value : Any
        The value to check.
    allow_none : bool, default=False
        Whether ``None`` is accepted (and returned).

    Returns
    -------
    bool or None

    Raises
    ------
    TypeError
        Anything else (a string, a number, an array: truthy or ambiguous), naming ``name``.

    Examples
    --------
    >>> check_flag("compiled", True)
    True
    >>> check_flag("compiled", 1)
    Traceback (most recent call last):
        ...
    TypeError: compiled: expected True or False, got int 1
    """
    if value is None and allow_none:
        return None
    if not isinstance(value, bool | np.bool_):
        expected = "True, False or None" if allow_none else "True or False"
        raise TypeError(f"{name}: expected {expected}, got {type(value).__name__} {value!r}")
    return bool(value)


def check_seed(value: Any, name: str = "seed", *, allow_none: bool = False) -> int | None:
    """Return ``value`` as a non-negative int (``None`` if allowed).

    Parameters
    ----------
    value : Any
        An ``int`` or numpy integer, at least 0.
    name : str, default="seed"
        Argument name used in the error message.
    allow_none : bool, default=False
        Whether ``None`` is accepted (and returned).

    Returns
    -------
    int or None

    Raises
    ------
    ValueError
        Naming ``name``: a bool, a float, a negative number, anything but an integer.

    Examples
    --------
    >>> check_seed(3)
    3
    >>> check_seed(-1)
    Traceback (most recent call last):
        ...
    ValueError: seed: expected a non-negative integer, got -1
    """
    if value is None and allow_none:
        return None
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer) or value < 0:
        extra = " or None" if allow_none else ""
        raise ValueError(f"{name}: expected a non-negative integer{extra}, got {value!r}")
    return int(value)
