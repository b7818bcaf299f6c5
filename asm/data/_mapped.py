"""Recordings assembled from arrays found in a file by key (the LeRobot, robomimic, MATLAB readers).

A reader finds, in a file, the arrays named by the caller (``wrench=KEY``, ``pose=KEY``,
``joints=KEY``; a key may also be a list of keys whose columns are joined in order, e.g. a
position and a quaternion stored apart) and hands them to :func:`assemble` with the file's
name. :func:`assemble` checks each array against what asm holds and names the file, the key
and what was expected when it is not:

- every array has one row per sample (``(T, k)``; a 1-D array is one column) and the same
  ``T`` as the time stamps;
- no NaN or infinity (the first bad row is named);
- time stamps strictly increasing (the first sample that is not is named);
- a pose has 7 columns ``[x, y, z, qw, qx, qy, qz]`` (``quaternion="xyzw"`` reads
  ``[x, y, z, qx, qy, qz, qw]``, robosuite's order, and reorders it), with unit quaternions;
  or, with ``quaternion="rpy"``, 6 columns ``[x, y, z, roll, pitch, yaw]`` (rad, or
  ``units["angle"]``; extrinsic x-y-z as in ROS, :mod:`asm.data._orientation`), converted
  to the quaternion;
- a wrench of 6 columns is ``[Fx, Fy, Fz, Mx, My, Mz]``, of 3 columns ``[Fx, Fy, Fz]``;
  other widths need ``channel_names`` and take no unit conversion.

Units are converted only as told (``units={"length": "mm", ...}``, see :mod:`asm.data._units`).
Problems of the file's content raise :class:`~asm.persistence.FileFormatError`; problems of
the arguments raise ``ValueError`` / ``TypeError`` naming the argument.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from asm.data._orientation import RPY_CONVENTION, rpy_to_quaternion
from asm.data._units import quantity_units
from asm.data._validation import DEFAULT_CHANNELS, QUATERNION_NORM_TOL
from asm.persistence import FileFormatError

__all__ = [
    "QUANTITIES",
    "assemble",
    "attr_text",
    "check_key",
    "check_quaternion_order",
    "check_roles",
    "join_columns",
]

#: quantities the key-mapped readers convert (``units=`` keys)
QUANTITIES = ("time", "length", "angle", "force", "torque")

_FORCE_NAMES = ("Fx", "Fy", "Fz")


def check_key(value: Any, name: str, *, required: bool = False) -> list[str] | None:
    """Return a key argument as a list of keys (``None`` when not given and not required).

    Raises
    ------
    TypeError
        If it is neither a string nor a sequence of strings.
    ValueError
        If it is required and missing, or empty.
    """
    if value is None:
        if required:
            raise ValueError(f"{name}: required (the key of the array in the file)")
        return None
    keys = [value] if isinstance(value, str) else value
    if isinstance(keys, bytes | Mapping) or not isinstance(keys, Sequence):
        raise TypeError(f"{name}: expected a key (str) or a list of keys, got {value!r}")
    keys = list(keys)
    if not keys or not all(isinstance(k, str) and k for k in keys):
        raise ValueError(f"{name}: expected non-empty key strings, got {value!r}")
    return keys


def check_roles(wrench: Any, pose: Any, joints: Any) -> dict[str, list[str] | None]:
    """Return the readers' key arguments as lists of keys by role, checked.

    Returns
    -------
    dict
        ``"wrench"`` (required), ``"pose"``, ``"joints"`` -> the list of keys, or ``None``.

    Raises
    ------
    TypeError, ValueError
        As :func:`check_key`, naming the argument; a ``ValueError`` when both ``pose`` and
        ``joints`` are given.
    """
    roles = {
        "wrench": check_key(wrench, "wrench", required=True),
        "pose": check_key(pose, "pose"),
        "joints": check_key(joints, "joints"),
    }
    if roles["pose"] is not None and roles["joints"] is not None:
        raise ValueError("pose, joints: give at most one (a Cartesian or a joint recording)")
    return roles


def check_quaternion_order(order: Any) -> str:
    """Return ``"wxyz"``, ``"xyzw"`` or ``"rpy"``; anything else is a ``ValueError``.

    ``"rpy"``: the pose holds roll, pitch, yaw instead of a quaternion (extrinsic x-y-z, as
    in ROS; :mod:`asm.data._orientation`). The message names ``quaternion``.
    """
    if not isinstance(order, str) or order not in ("wxyz", "xyzw", "rpy"):
        raise ValueError(
            f"quaternion: expected 'wxyz' (asm's order), 'xyzw' (robosuite's, ROS's) or 'rpy' "
            f"(roll, pitch, yaw: {RPY_CONVENTION}), got {order!r}"
        )
    return order


def as_columns(source: str, key: str, value: Any) -> NDArray[np.float64]:
    """Return ``value`` as a float ``(T, k)`` array; a FileFormatError names file and key."""
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):  # ragged nested sequences
        arr = np.asarray(value, dtype=object)
    if arr.dtype.kind not in "biuf":
        raise FileFormatError(
            f"{source}: {key!r}: expected a numeric array, got {type(value).__name__} of dtype "
            f"{arr.dtype}"
        )
    arr = arr.astype(np.float64)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2:
        raise FileFormatError(
            f"{source}: {key!r}: expected a (T, k) array (one row per sample), got shape "
            f"{arr.shape}"
        )
    return arr


def join_columns(source: str, keys: list[str], arrays: list[Any], role: str) -> NDArray:
    """Join the columns of the arrays of ``keys`` (same number of rows) into one array."""
    blocks = [as_columns(source, k, a) for k, a in zip(keys, arrays, strict=True)]
    rows = {b.shape[0] for b in blocks}
    if len(rows) > 1:
        shapes = ", ".join(f"{k!r} {b.shape}" for k, b in zip(keys, blocks, strict=True))
        raise FileFormatError(
            f"{source}: {role}: the arrays joined must have the same number of rows (samples), "
            f"got {shapes}"
        )
    return blocks[0] if len(blocks) == 1 else np.hstack(blocks)


def _finite(source: str, what: str, arr: NDArray) -> None:
    bad = ~np.isfinite(arr)
    if bad.any():
        row = int(np.flatnonzero(bad.any(axis=1) if arr.ndim == 2 else bad)[0])
        value = float(arr[row] if arr.ndim == 1 else arr[row][bad[row]][0])
        raise FileFormatError(
            f"{source}: {what}: expected finite values, got {value!r} in sample {row}"
        )


def _rows(source: str, what: str, arr: NDArray, T: int, width: int | None, layout: str) -> None:
    if arr.shape[0] != T:
        raise FileFormatError(
            f"{source}: {what}: expected {T} rows (one per sample, as the time stamps), got "
            f"shape {arr.shape}"
        )
    if width is not None and arr.shape[1] != width:
        raise FileFormatError(
            f"{source}: {what}: expected {width} columns {layout}, got shape {arr.shape}"
        )


def time_stamps(source: str, what: str, t: NDArray) -> NDArray[np.float64]:
    """Check time stamps (finite, 1-D, at least 2, strictly increasing), naming the key."""
    t = np.asarray(t, dtype=np.float64)
    if t.ndim == 2 and 1 in t.shape:
        t = t.reshape(-1)
    if t.ndim != 1:
        raise FileFormatError(f"{source}: {what}: expected a 1-D array of times, got {t.shape}")
    if t.shape[0] < 2:
        raise FileFormatError(f"{source}: {what}: expected at least 2 samples, got {t.shape[0]}")
    _finite(source, what, t)
    dt = np.diff(t)
    if not np.all(dt > 0):
        k = int(np.flatnonzero(dt <= 0)[0])
        raise FileFormatError(
            f"{source}: {what}: time must be strictly increasing; sample {k + 1} "
            f"({float(t[k + 1])!r}) is not after sample {k} ({float(t[k])!r})"
        )
    return t


def assemble(
    cls: type,
    source: str,
    *,
    t: NDArray,
    time_key: str,
    wrench: tuple[str, NDArray] | None,
    pose: tuple[str, NDArray] | None,
    joints: tuple[str, NDArray] | None,
    quaternion: str = "wxyz",
    units: Mapping[str, str] | None = None,
    channel_names: Sequence[str] | None = None,
    params: Mapping[str, float] | None = None,
    param_units: Mapping[str, str] | None = None,
    metadata: Mapping[str, Any] | None = None,
    seconds: bool = False,
) -> Any:
    """Build a :class:`~asm.data.Demonstration` from arrays found in ``source`` by key.

    Parameters
    ----------
    cls : type
        :class:`~asm.data.Demonstration`.
    source : str
        The file (and, e.g., the episode), quoted, for the messages.
    t : ndarray of shape (T,)
        Time stamps in the file's time unit (``units["time"]``, default s).
    time_key : str
        What ``t`` came from (a key, or ``"rate 20 Hz"``), for the messages.
    wrench, pose, joints : (str, ndarray) or None
        The keys (joined with ``+``) and the arrays, ``(T, c)``, ``(T, 7)`` (``(T, 6)``
        with ``quaternion="rpy"``), ``(T, n)``; at most one of ``pose`` and ``joints``.
    quaternion : {"wxyz", "xyzw", "rpy"}, default="wxyz"
        Order of the pose's quaternion components in the file; ``"rpy"``: roll, pitch, yaw
        instead (rad, or ``units["angle"]``; extrinsic x-y-z as in ROS).
    units : dict of str to str, optional
        Units the file holds, by quantity (``time``, ``length``, ``angle``, ``force``,
        ``torque``), converted to SI.
    channel_names : sequence of str, optional
        Names of the wrench columns; default ``Fx .. Mz`` (6 columns) or ``Fx, Fy, Fz`` (3).
    params, param_units, metadata
        As in :class:`~asm.data.Demonstration`.
    seconds : bool, default=False
        ``t`` is already in seconds (made from a sample rate): ``units["time"]`` does not
        apply to it.

    Returns
    -------
    Demonstration
    """
    f = quantity_units(units, QUANTITIES)
    quaternion = check_quaternion_order(quaternion)
    if pose is not None and joints is not None:
        raise ValueError("pose, joints: give at most one (a Cartesian or a joint recording)")
    t = time_stamps(source, time_key, t) * (1.0 if seconds else f.get("time", 1.0))
    T = t.shape[0]
    motion = None
    kind = "joint"
    if pose is not None:
        motion = _pose_motion(source, pose, T, quaternion, f)
        kind = "cartesian"
    elif joints is not None:
        key, arr = joints
        what = f"joints {key!r}"
        _rows(source, what, arr, T, None, "")
        _finite(source, what, arr)
        motion = arr * f.get("angle", 1.0)
    w = None
    names = None
    if wrench is not None:
        w, names = _wrench_channels(source, wrench, T, channel_names, f)
    elif channel_names is not None:
        raise ValueError("channel_names: given without wrench=")
    meta = dict(metadata or {})
    if units:
        meta.setdefault("source_units", dict(units))
    try:
        return cls(
            t,
            motion,
            w,
            kind=kind,
            params=params,
            param_units=param_units,
            channel_names=names,
            metadata=meta,
        )
    except ValueError as exc:
        raise ValueError(f"{source}: {exc}") from exc


def _pose_motion(
    source: str, pose: tuple[str, NDArray], T: int, quaternion: str, f: Mapping[str, float]
) -> NDArray[np.float64]:
    """Check a pose array and return it as asm's ``[x, y, z, qw, qx, qy, qz]`` in metres.

    A pose of roll, pitch, yaw (``quaternion="rpy"``) is converted by
    :func:`asm.data._orientation.rpy_to_quaternion` after its angles are converted to rad.

    Parameters
    ----------
    source : str
        The file (and record), for the messages.
    pose : (str, ndarray)
        The key(s) and the ``(T, 7)`` array.
    T : int
        The number of samples (time stamps).
    quaternion : {"wxyz", "xyzw", "rpy"}
        Order of the quaternion components in the file, or roll, pitch, yaw.
    f : dict of str to float
        Factors to SI by quantity (:func:`asm.data._units.quantity_units`).

    Raises
    ------
    FileFormatError
        If the array has the wrong shape, holds NaN or infinity, or its quaternions are not
        of unit norm (to within :data:`QUATERNION_NORM_TOL`).
    """
    key, arr = pose
    what = f"pose {key!r}"
    if quaternion == "rpy":
        layout = f"[x, y, z, roll, pitch, yaw] (roll, pitch, yaw: {RPY_CONVENTION})"
        _rows(source, what, arr, T, 6, layout)
        _finite(source, what, arr)
        motion = np.empty((T, 7))
        motion[:, :3] = arr[:, :3] * f.get("length", 1.0)
        motion[:, 3:] = rpy_to_quaternion(arr[:, 3:] * f.get("angle", 1.0))
        return motion
    layout = "[x, y, z, qw, qx, qy, qz]" if quaternion == "wxyz" else "[x, y, z, qx, qy, qz, qw]"
    _rows(source, what, arr, T, 7, layout)
    _finite(source, what, arr)
    motion = arr.copy()
    motion[:, :3] *= f.get("length", 1.0)
    if quaternion == "xyzw":
        motion[:, 3:] = arr[:, [6, 3, 4, 5]]
    norms = np.linalg.norm(motion[:, 3:], axis=1)
    off = np.abs(norms - 1.0) > QUATERNION_NORM_TOL
    if off.any():
        k = int(np.flatnonzero(off)[0])
        raise FileFormatError(
            f"{source}: {what}: expected unit quaternions in columns 3..6 ({layout}); "
            f"sample {k} has norm {float(norms[k])!r} (a position in columns 3..6, or another "
            f"layout?)"
        )
    return motion


def _wrench_channels(
    source: str,
    wrench: tuple[str, NDArray],
    T: int,
    channel_names: Sequence[str] | None,
    f: Mapping[str, float],
) -> tuple[NDArray[np.float64], list[str]]:
    """Check a wrench array; return it in SI (3 or 6 columns) and its channel names.

    Parameters
    ----------
    source : str
        The file (and record), for the messages.
    wrench : (str, ndarray)
        The key(s) and the ``(T, c)`` array.
    T : int
        The number of samples (time stamps).
    channel_names : sequence of str, optional
        Names of the columns; default ``Fx .. Mz`` (6 columns) or ``Fx, Fy, Fz`` (3).
    f : dict of str to float
        Factors to SI by quantity (:func:`asm.data._units.quantity_units`).

    Raises
    ------
    FileFormatError
        If the array has the wrong number of rows, holds NaN or infinity, or has neither 3
        nor 6 columns and no ``channel_names``.
    ValueError
        If force or torque units are given for a wrench of other than 3 or 6 columns.
    """
    key, arr = wrench
    what = f"wrench {key!r}"
    _rows(source, what, arr, T, None, "")
    _finite(source, what, arr)
    c = arr.shape[1]
    w = arr.copy()
    if channel_names is not None:
        names = list(channel_names)
    elif c == 6:
        names = list(DEFAULT_CHANNELS)
    elif c == 3:
        names = list(_FORCE_NAMES)
    else:
        raise FileFormatError(
            f"{source}: {what}: expected 6 columns [Fx, Fy, Fz, Mx, My, Mz] or 3 [Fx, Fy, "
            f"Fz], got shape {arr.shape}; pass channel_names to read other sensor columns"
        )
    if c in (3, 6):
        w[:, :3] *= f.get("force", 1.0)
        if c == 6:
            w[:, 3:] *= f.get("torque", 1.0)
    elif "force" in f or "torque" in f:
        raise ValueError(
            f"units: force/torque units apply to a wrench of 3 or 6 columns; {what} has {c}"
        )
    return w, names


def source_name(path: str | os.PathLike, part: str | None = None) -> str:
    """``'file'`` or ``'file' part``: how the messages name where an array came from."""
    text = repr(os.fspath(path))
    return f"{text} {part}" if part else text


def resolve_params(
    params: Any,
    ids: Sequence[Any],
    available: Sequence[Mapping[str, Any]],
    sources: Sequence[str],
    *,
    what: str,
) -> list[dict[str, float]]:
    """Task parameters of each record (episode, demo, trial) a reader read.

    Parameters
    ----------
    params : None, list of str, dict of id -> dict, or list of dict
        ``None``: none. A list of names: read from each record's own metadata (``available``).
        A dict keyed by record id (episode index, demo name, trial number): a table given
        by the caller. A list of dicts: one per record, in the order read.
    ids : sequence
        The records' ids, in the order read.
    available : sequence of dict
        Each record's scalar metadata (episode metadata, HDF5 attributes, struct fields).
    sources : sequence of str
        Each record's source (file and record), for the messages.
    what : str
        What a record is ("episode", "demo", "trial"), for the messages.

    Raises
    ------
    TypeError
        If ``params`` is none of the above.
    ValueError
        If a table lacks a record, a list has the wrong length, or a named value is missing
        from a record's metadata (a FileFormatError) or not a finite number.
    """
    n = len(ids)
    if params is None:
        return [{} for _ in range(n)]
    if isinstance(params, str | bytes):
        raise TypeError(
            f"params: expected a list of names (read from each {what}'s metadata), a dict of "
            f"{what} -> dict, or a list of dicts; got the string {params!r} (use [{params!r}])"
        )
    if isinstance(params, Mapping):
        missing = [i for i in ids if i not in params]
        if missing:
            raise ValueError(
                f"params: no task parameters for {what}(s) {missing[:10]} (the table has "
                f"{list(params)[:10]})"
            )
        return [_number_dict(params[i], f"params[{i!r}]") for i in ids]
    if not isinstance(params, Sequence):
        raise TypeError(f"params: expected a list or a dict, got {type(params).__name__}")
    items = list(params)
    if items and all(isinstance(p, str) for p in items):
        out = []
        for meta, src in zip(available, sources, strict=True):
            missing = [k for k in items if k not in meta]
            if missing:
                raise FileFormatError(
                    f"{src}: no task parameter(s) {missing} in the {what}'s metadata; it has "
                    f"{sorted(meta)[:20]}"
                )
            out.append(_number_dict({k: meta[k] for k in items}, f"{src}: params"))
        return out
    if len(items) != n:
        raise ValueError(f"params: expected {n} dicts (one per {what} read), got {len(items)}")
    return [_number_dict(p, f"params[{k}]") for k, p in enumerate(items)]


def _number_dict(value: Any, name: str) -> dict[str, float]:
    if not isinstance(value, Mapping):
        raise TypeError(f"{name}: expected a dict of name -> number, got {type(value).__name__}")
    out = {}
    for k, v in value.items():
        v = np.asarray(v)
        if v.size != 1 or v.dtype.kind not in "iuf":
            raise ValueError(f"{name}: {k!r} must be one number, got {value[k]!r}")
        x = float(v.reshape(()))
        if not np.isfinite(x):
            raise ValueError(f"{name}: {k!r} must be finite, got {x!r}")
        out[str(k)] = x
    return out


def attr_text(value: Any) -> str | None:
    """Return an HDF5 attribute as text (bytes decoded), ``None`` when it is not text."""
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.ndarray) and value.shape == () and value.dtype.kind in "SUO":
        return attr_text(value[()])
    return value if isinstance(value, str) else None
