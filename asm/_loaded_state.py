"""Checks of a loaded state, for the ``_from_state`` methods of the state protocol.

A class's ``_from_state`` fetches its arrays with :func:`require_array` (finite numbers of a
given dimension) or :func:`require_bounded` (also at most :data:`asm._checks.MAGNITUDE_MAX`
in magnitude, as ``fit`` bounds its input), its counts with :func:`require_int` (integers up
to :data:`MAX_COUNT`), checks knots with :func:`require_nondecreasing`, and stores nested
objects with :func:`nest_state` / :func:`unnest_state`. The hyper-parameters of an estimator
are stored by :func:`json_params` under the key ``"params"`` and rebuilt by
:func:`estimator_from_meta`: the one format of every estimator of :mod:`asm` (the sensory
models, :class:`~asm.generalization.MovementGeneralizer`). Each check raises a ``ValueError``
naming the field (``path: ...``), which :func:`asm.persistence.load` turns into a
:class:`~asm.persistence.FileFormatError` naming the file. The names are re-exported by
:mod:`asm.persistence`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from asm._checks import MAGNITUDE_MAX, check_magnitude

__all__ = [
    "MAX_COUNT",
    "estimator_from_meta",
    "json_params",
    "nest_state",
    "object_from_state",
    "object_state",
    "require_array",
    "require_bounded",
    "require_int",
    "require_nondecreasing",
    "unnest_state",
]

#: Largest count (of recordings, features, channels, iterations) that loaded metadata may
#: declare; the arrays must then match it.
MAX_COUNT = 2**31 - 1


def require_int(
    meta: dict, key: str, *, low: int = 0, high: int = MAX_COUNT, default: Any = None
) -> int:
    """Fetch an integer in ``[low, high]`` from loaded metadata, or raise ``ValueError``.

    ``default`` (when not ``None``) is used if ``key`` is absent. Booleans, floats and
    integers outside the range are refused with a message naming the field.

    Examples
    --------
    >>> from asm.persistence import MAX_COUNT, require_int
    >>> require_int({"n": 3}, "n", low=1), MAX_COUNT
    (3, 2147483647)
    >>> require_int({"n": 2.5}, "n")
    Traceback (most recent call last):
        ...
    ValueError: path: field 'n' must be an integer in [0, ...
    """
    v = meta.get(key, default) if isinstance(meta, dict) else None
    if isinstance(v, bool) or not isinstance(v, int) or not low <= v <= high:
        big = isinstance(v, int) and abs(v) >= 10**20
        shown = f"an integer of {len(str(abs(v)))} digits" if big else repr(v)
        raise ValueError(f"path: field {key!r} must be an integer in [{low}, {high}], got {shown}")
    return v


def json_params(est: Any, *, skip: tuple[str, ...] = ()) -> dict[str, Any]:
    """Return the hyper-parameters of an estimator as plain JSON data (a state's ``"params"``).

    NumPy scalars become Python numbers, arrays lists; a random-number generator
    (``RandomState``, ``Generator``) is stored as ``None`` (its state is not persisted).

    Parameters
    ----------
    est : estimator
        A scikit-learn estimator (``get_params(deep=False)``).
    skip : tuple of str
        Hyper-parameters that are not stored (e.g. an object rebuilt from other state).

    Raises
    ------
    ValueError
        If a hyper-parameter is not plain data (naming it).

    Examples
    --------
    >>> import numpy as np
    >>> from asm import LWRRBFRegressor
    >>> from asm.persistence import json_params
    >>> json_params(LWRRBFRegressor(n_basis=np.int64(20)))["n_basis"]
    20
    """
    out: dict[str, Any] = {}
    for k, v in est.get_params(deep=False).items():
        if k in skip:
            continue
        if isinstance(v, np.random.RandomState | np.random.Generator):
            v = None
        elif isinstance(v, np.ndarray):
            v = v.tolist()
        elif isinstance(v, np.bool_ | np.integer | np.floating):
            v = v.item()
        if not _plain(v):
            raise ValueError(
                f"obj: hyper-parameter {k}={v!r} is not plain data (a number, string, list or "
                f"None) and cannot be saved"
            )
        out[k] = v
    return out


def _plain(v: Any) -> bool:
    if v is None or isinstance(v, bool | int | float | str):
        return True
    if isinstance(v, list | tuple):
        return all(_plain(x) for x in v)
    return False


def estimator_from_meta(cls: type, meta: Any) -> Any:
    """Build an unfitted estimator from the ``"params"`` of a saved state, or raise.

    Raises
    ------
    ValueError
        Naming the class: the state lacks its hyper-parameters, or they are not the class's.

    Examples
    --------
    >>> from asm import NearestDemoRegressor
    >>> from asm.persistence import estimator_from_meta, json_params
    >>> meta = {"params": json_params(NearestDemoRegressor(ties="upper"))}
    >>> estimator_from_meta(NearestDemoRegressor, meta)
    NearestDemoRegressor(ties='upper')
    """
    if not isinstance(meta, dict) or not isinstance(meta.get("params"), dict):
        raise ValueError(f"path: {cls.__name__} state lacks its hyper-parameters")
    try:
        return cls(**meta["params"])
    except TypeError as exc:
        raise ValueError(f"path: invalid {cls.__name__} hyper-parameters: {exc}") from exc


def object_state(obj: Any) -> tuple[dict[str, np.ndarray], dict]:
    """Return the state ``(arrays, meta)`` of a nested object (its state protocol).

    With :func:`object_from_state`, how a class stores an object it holds (interpolated
    GMR's sub-models, a generalizer's template DMP) without calling the object's private
    methods itself; nest the arrays with :func:`nest_state`.
    """
    return obj._get_state()


def object_from_state(cls: type, arrays: dict[str, np.ndarray], meta: dict) -> Any:
    """Rebuild a nested object of class ``cls`` from its state (its state protocol)."""
    return cls._from_state(arrays, meta)


def nest_state(prefix: str, arrays: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Prefix the array names of a nested object's state with ``prefix + '/'``.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.persistence import nest_state
    >>> sorted(nest_state("template", {"w": np.zeros(3)}))
    ['template/w']
    """
    return {f"{prefix}/{k}": v for k, v in arrays.items()}


def unnest_state(prefix: str, arrays: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Select and strip the arrays stored under ``prefix + '/'``.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.persistence import unnest_state
    >>> sorted(unnest_state("template", {"template/w": np.zeros(3), "other": np.ones(1)}))
    ['w']
    """
    head = prefix + "/"
    return {k[len(head) :]: v for k, v in arrays.items() if k.startswith(head)}


def require_array(
    arrays: dict[str, np.ndarray], name: str, *, ndim: int | None = None
) -> np.ndarray:
    """Fetch a finite numeric array from loaded state, or raise ``ValueError``.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.persistence import require_array
    >>> require_array({"w": np.array([1.0, 2.0])}, "w", ndim=1)
    array([1., 2.])
    >>> require_array({"w": np.array([np.nan])}, "w")
    Traceback (most recent call last):
        ...
    ValueError: path: array 'w' holds NaN or inf
    """
    if name not in arrays:
        raise ValueError(f"path: archive lacks the array {name!r}")
    a = np.asarray(arrays[name])
    if not (np.issubdtype(a.dtype, np.number) or a.dtype == bool):
        raise ValueError(f"path: array {name!r} has dtype {a.dtype}; expected numbers")
    if ndim is not None and a.ndim != ndim:
        raise ValueError(f"path: array {name!r} has {a.ndim} dimension(s); expected {ndim}")
    if np.issubdtype(a.dtype, np.floating) and not np.all(np.isfinite(a)):
        raise ValueError(f"path: array {name!r} holds NaN or inf")
    return a


def require_bounded(
    arrays: dict[str, np.ndarray],
    name: str,
    shape: tuple[int, ...] | None = None,
    *,
    ndim: int | None = None,
    bound: float | None = None,
) -> np.ndarray:
    """Fetch a finite float array whose values are at most ``bound`` in magnitude, or raise.

    Loaded states are held to the bounds fitting respects (default
    :data:`asm._checks.MAGNITUDE_MAX`), so a state edited to hold, e.g., a mixture mean of
    1e300 is refused on loading instead of predicting NaN later.

    Parameters
    ----------
    arrays : dict
        The loaded arrays.
    name : str
        The field.
    shape : tuple of int, optional
        Required exact shape.
    ndim : int, optional
        Required number of dimensions (when ``shape`` is not given).
    bound : float, optional
        Largest admissible magnitude; default :data:`asm._checks.MAGNITUDE_MAX`.

    Returns
    -------
    ndarray of float64

    Examples
    --------
    >>> import numpy as np
    >>> from asm.persistence import require_bounded
    >>> require_bounded({"w": np.ones(2)}, "w", (2,), bound=10.0)
    array([1., 1.])
    >>> require_bounded({"w": np.full(2, 1e3)}, "w", (2,), bound=10.0)
    Traceback (most recent call last):
        ...
    ValueError: path: array 'w': expected values of magnitude <= ...
    """
    a = require_array(arrays, name, ndim=len(shape) if shape is not None else ndim)
    a = a.astype(np.float64)
    if shape is not None and a.shape != shape:
        raise ValueError(f"path: array {name!r} has shape {a.shape}; expected {shape}")
    check_magnitude(a, f"path: array {name!r}", bound=MAGNITUDE_MAX if bound is None else bound)
    return a


def require_nondecreasing(
    a: np.ndarray, name: str, *, segments: np.ndarray | None = None
) -> np.ndarray:
    """Check that a loaded 1-D array (e.g. progress knots) never decreases, or raise.

    Parameters
    ----------
    a : ndarray of shape (n,)
        The array, already fetched with :func:`require_array`.
    name : str
        Its field name, for the message.
    segments : ndarray of shape (k + 1,), optional
        Offsets ``0 = o[0] < ... < o[k] = n`` of independent runs (e.g. one recording each);
        the array may go back only where a new run starts. Default: one run.

    Returns
    -------
    ndarray
        ``a`` unchanged.

    Raises
    ------
    ValueError
        Naming the field and the first decreasing index.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.persistence import require_nondecreasing
    >>> require_nondecreasing(np.array([0.0, 0.5, 1.0]), "s")
    array([0. , 0.5, 1. ])
    >>> require_nondecreasing(np.array([0.0, 1.0, 0.5]), "s")
    Traceback (most recent call last):
        ...
    ValueError: path: field 's' decreases at index 2 (expected ...
    """
    drop = np.diff(a) < 0
    if segments is not None:
        starts = np.asarray(segments)[1:-1]
        drop[starts[(starts >= 1) & (starts <= drop.size)] - 1] = False
    if np.any(drop):
        k = int(np.flatnonzero(drop)[0]) + 1
        raise ValueError(f"path: field {name!r} decreases at index {k} (expected monotonic)")
    return a
