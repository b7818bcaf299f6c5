"""robomimic HDF5 files as a library, one recording per demonstration (``data/demo_N``).

robomimic stores a dataset as one HDF5 file::

    data/                    attrs: total, env_args (JSON: env_name, env_kwargs.control_freq)
        demo_0/              attrs: num_samples (and any others)
            actions          (N, A)
            obs/<key>        (N, ...)   e.g. robot0_eef_pos (N, 3), robot0_eef_quat (N, 4),
                                        robot0_joint_pos (N, 7)
            next_obs/<key>, rewards, dones, states
        demo_1/ ...
    mask/<filter key>        names of the demos of a split (e.g. train, valid)

The keys given to the reader are paths inside a demo's group (``"obs/robot0_eef_pos"``,
``"actions"``). robomimic has no time stamps: the samples are at a fixed rate, given as
``rate=`` (Hz) or read from ``env_args``' ``env_kwargs.control_freq`` when the file has it.
robosuite writes quaternions as ``(x, y, z, w)``: pass ``quaternion="xyzw"``.

Only h5py is used (the ``hdf5`` extra). Only the datasets asked for are read, and their
declared size (shape times item size) is bounded by ``max_bytes`` before reading.
A dataset with a string attribute ``units`` (or ``unit``) that holds one quantity (joint
angles, time stamps, a 3-column position, the 3 columns of roll, pitch, yaw after it, force
or torque) must declare the unit the caller says the file holds (``units=``, default SI): a
disagreement is a unit mismatch.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from asm.data._csv_read import check_max_bytes
from asm.data._mapped import assemble, attr_text, check_roles, join_columns, resolve_params
from asm.data._units import SI_UNIT, check_unit, quantity_units
from asm.persistence import MAX_ARCHIVE_BYTES, FileFormatError, check_path

__all__ = ["h5py_module", "read_robomimic"]

_DEMO = re.compile(r"demo_(\d+)")


def h5py_module(what: str) -> Any:
    """Import h5py, or raise an ImportError naming the ``hdf5`` extra and ``what`` needs it."""
    try:
        import h5py
    except ImportError as exc:
        raise ImportError(
            f"{what} needs h5py, the 'hdf5' extra: pip install 'asm[hdf5]' ({exc})"
        ) from exc
    return h5py


def _scalar_attrs(attrs: Any) -> dict[str, Any]:
    """Return the numeric scalar attributes of an HDF5 object (task parameters, perhaps)."""
    out = {}
    for k, v in attrs.items():
        arr = np.asarray(v)
        if arr.size == 1 and arr.dtype.kind in "iuf":
            out[k] = arr.reshape(()).item()
    return out


def _keys_of(group: Any, h5py: Any, limit: int = 40) -> list[str]:
    names: list[str] = []

    def visit(name: str, obj: Any) -> None:
        if isinstance(obj, h5py.Dataset) and len(names) < limit:
            names.append(name)

    group.visititems(visit)
    return names


def _declared_unit(source: str, key: str, ds: Any, quantity: str, told: str | None) -> None:
    """Refuse a dataset whose ``units`` attribute disagrees with the unit the caller gave."""
    declared = None
    for attr in ("units", "unit"):
        if attr in ds.attrs:
            declared = attr_text(ds.attrs[attr])
    if declared is None:
        return
    expected = told if told is not None else SI_UNIT[quantity]
    try:
        got_q, got_f = check_unit(declared, f"{source}: {key!r} attribute 'units'")
        exp_f = check_unit(expected, "units")[1]
    except ValueError as exc:
        raise FileFormatError(str(exc)) from None
    if got_q != quantity or got_f != exp_f:
        raise FileFormatError(
            f"{source}: {key!r}: unit mismatch: the file declares units {declared!r}; expected "
            f"{expected!r} ({quantity}"
            + (", as units= says" if told is not None else ", asm's unit; pass units=")
            + ")"
        )


def _demo_names(source: str, f: Any, data: Any, demos: Any, filter_key: Any) -> list[str]:
    present = sorted(
        (k for k in data if _DEMO.fullmatch(k)), key=lambda k: int(_DEMO.fullmatch(k).group(1))
    )
    if demos is not None and filter_key is not None:
        raise ValueError("demos, filter_key: give at most one")
    if filter_key is not None:
        if not isinstance(filter_key, str):
            raise TypeError(f"filter_key: expected a name under mask/, got {filter_key!r}")
        mask = f.get("mask")
        if mask is None or filter_key not in mask:
            have = sorted(mask) if mask is not None else []
            raise FileFormatError(
                f"{source}: no filter key 'mask/{filter_key}'; the file has {have}"
            )
        names = [attr_text(v) for v in np.asarray(mask[filter_key][()]).reshape(-1)]
        if any(n is None for n in names):
            raise FileFormatError(f"{source}: 'mask/{filter_key}': expected demo names (strings)")
        demos = names
    if demos is None:
        if not present:
            raise FileFormatError(f"{source}: no demos (groups 'data/demo_N') in 'data'")
        return present
    if isinstance(demos, str | bytes) or not isinstance(demos, Sequence):
        raise TypeError(f"demos: expected a list of demo names (e.g. ['demo_0']), got {demos!r}")
    chosen = list(demos)
    missing = [d for d in chosen if d not in present]
    if missing:
        raise FileFormatError(
            f"{source}: no demo(s) {missing[:10]} in 'data'; it has {present[:10]}"
            + (" ..." if len(present) > 10 else "")
        )
    return chosen


def _rate(source: str, data: Any, rate: Any) -> tuple[float | None, str]:
    if rate is not None:
        if isinstance(rate, bool) or not isinstance(rate, int | float | np.integer | np.floating):
            raise TypeError(f"rate: expected a sample rate in Hz (a number), got {rate!r}")
        if not (np.isfinite(rate) and rate > 0):
            raise ValueError(f"rate: expected a finite positive sample rate in Hz, got {rate!r}")
        return float(rate), "rate="
    text = attr_text(data.attrs.get("env_args"))
    freq = None
    if text is not None:
        try:
            freq = json.loads(text).get("env_kwargs", {}).get("control_freq")
        except (ValueError, AttributeError):
            raise FileFormatError(
                f"{source}: attribute 'data/env_args' is not a JSON object"
            ) from None
    if isinstance(freq, bool) or not isinstance(freq, int | float) or not freq > 0:
        raise FileFormatError(
            f"{source}: no sample rate: 'data' attribute env_args has no positive "
            f"env_kwargs.control_freq; pass rate= (Hz) or time= (a key of time stamps)"
        )
    return float(freq), "env_args control_freq"


def read_robomimic(
    cls: type,
    demo_cls: type,
    path: str | os.PathLike,
    *,
    wrench: str | Sequence[str],
    pose: str | Sequence[str] | None = None,
    joints: str | Sequence[str] | None = None,
    params: Any = None,
    param_names: Sequence[str] | None = None,
    param_units: Mapping[str, str] | None = None,
    demos: Sequence[str] | None = None,
    filter_key: str | None = None,
    rate: float | None = None,
    time: str | None = None,
    quaternion: str = "wxyz",
    units: Mapping[str, str] | None = None,
    channel_names: Sequence[str] | None = None,
    max_bytes: int = MAX_ARCHIVE_BYTES,
) -> Any:
    """Read a robomimic HDF5 file as a library, one recording per demo.

    See :meth:`asm.data.DemonstrationLibrary.from_robomimic` for the parameters.
    ``cls`` is the library's class, ``demo_cls`` the recordings'.
    """
    check_max_bytes(max_bytes)
    path = check_path(path)
    roles = _roles(wrench, pose, joints, rate, time, units)
    told = dict(units or {})
    h5py = h5py_module("from_robomimic")
    if not Path(path).is_file():
        raise FileNotFoundError(f"path: no such file {os.fspath(path)!r}")
    name = repr(os.fspath(path))
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise FileFormatError(f"{name} is damaged or not an HDF5 file: {exc}") from None
    with f:
        data = f.get("data")
        if not isinstance(data, h5py.Group):
            raise FileFormatError(f"{name}: no group 'data' (robomimic keeps the demos there)")
        names = _demo_names(name, f, data, demos, filter_key)
        hz, rate_from = (None, "") if time is not None else _rate(name, data, rate)
        env = _env_name(data)
        keys = [k for k in roles.values() if k is not None]
        _check_sizes(name, data, names, keys, time, max_bytes, h5py)
        records = [_read_demo(name, d, data[d], roles, time, (hz, rate_from), told) for d in names]
    per_demo = resolve_params(
        params, [r[0] for r in records], [r[5] for r in records], [r[1] for r in records],
        what="demo",
    )  # fmt: skip
    out = []
    for (d, where, t, time_key, got, _), p in zip(records, per_demo, strict=True):
        meta: dict[str, Any] = {"source": "robomimic", "demo": d}
        if hz is not None:
            meta["sample_rate_hz"] = hz
        if env is not None:
            meta["env_name"] = str(env)
        out.append(
            assemble(
                demo_cls,
                where,
                t=t,
                time_key=time_key,
                wrench=got.get("wrench"),
                pose=got.get("pose"),
                joints=got.get("joints"),
                quaternion=quaternion,
                units=units,
                channel_names=channel_names,
                params=p,
                param_units=param_units,
                metadata=meta,
                seconds=hz is not None,
            )
        )
    return cls(out, param_names)


def _roles(
    wrench: Any, pose: Any, joints: Any, rate: Any, time: Any, units: Any
) -> dict[str, list[str] | None]:
    """Check the reader's key arguments before the file is opened; return the keys by role.

    Returns
    -------
    dict
        ``"wrench"``, ``"pose"``, ``"joints"`` -> the list of keys (``None`` when not given).

    Raises
    ------
    TypeError, ValueError
        Naming the argument: a key that is not a string or list of strings, both ``pose``
        and ``joints``, both ``rate`` and ``time``, a ``time`` that is not a key, or
        ``units`` of an unknown quantity or unit.
    """
    roles = check_roles(wrench, pose, joints)
    if time is not None and rate is not None:
        raise ValueError("rate, time: give one (a fixed rate, or the key of the time stamps)")
    if time is not None and not isinstance(time, str):
        raise TypeError(f"time: expected the key of the time stamps, got {time!r}")
    quantity_units(units, ("time", "length", "angle", "force", "torque"))  # checked early
    return roles


def _env_name(data: Any) -> Any:
    """Return the ``env_name`` of the ``data`` group's ``env_args`` JSON, ``None`` if absent."""
    env_text = attr_text(data.attrs.get("env_args"))
    if env_text is None:
        return None
    try:
        return json.loads(env_text).get("env_name")
    except (ValueError, AttributeError):
        return None


def _check_sizes(
    name: str,
    data: Any,
    names: list[str],
    key_lists: list[list[str]],
    time: str | None,
    max_bytes: int,
    h5py: Any,
) -> None:
    """Bound the declared bytes of the datasets to be read before reading any of them.

    Parameters
    ----------
    name : str
        The file, quoted, for the messages.
    data : h5py.Group
        The file's ``data`` group.
    names : list of str
        The demos to read.
    key_lists : list of list of str
        The keys given, by role (paths inside a demo's group).
    time : str or None
        The key of the time stamps, if given.
    max_bytes : int
        Largest total (shape times item size) over all demos.
    h5py : module

    Raises
    ------
    FileFormatError
        If a key names no dataset, a dataset does not hold numbers, or the total exceeds
        ``max_bytes``.
    """
    total = 0
    for d in names:
        group = data[d]
        for keys in [*key_lists, [time] if time else []]:
            for key in keys:
                ds = group.get(key)
                where = f"{name} {d}"
                if not isinstance(ds, h5py.Dataset):
                    raise FileFormatError(
                        f"{where}: no dataset {key!r} (keys are paths inside data/{d}); it "
                        f"has {_keys_of(group, h5py)}"
                    )
                if ds.dtype.kind not in "biuf":
                    raise FileFormatError(
                        f"{where}: {key!r}: expected numbers, got dtype {ds.dtype}"
                    )
                total += int(np.prod(ds.shape, dtype=np.int64)) * ds.dtype.itemsize
        if total > max_bytes:
            raise FileFormatError(
                f"{name}: the datasets read are too large to load: more than "
                f"max_bytes={max_bytes} bytes; pass a larger max_bytes"
            )


def _read_demo(
    name: str,
    d: str,
    group: Any,
    roles: dict[str, list[str] | None],
    time: str | None,
    rate: tuple[float | None, str],
    told: dict[str, str],
) -> tuple[str, str, np.ndarray, str, dict[str, tuple[str, np.ndarray]], dict[str, Any]]:
    """Read one demo's arrays by role and its time stamps.

    Parameters
    ----------
    name : str
        The file, quoted, for the messages.
    d : str
        The demo's name (``demo_N``).
    group : h5py.Group
        Its group.
    roles : dict
        The keys by role (:func:`_roles`).
    time : str or None
        The key of the time stamps; else the samples are at the rate.
    rate : (float or None, str)
        The sample rate (Hz) and where it came from (``None`` when ``time`` is given).
    told : dict of str to str
        The units the caller says the file holds, by quantity.

    Returns
    -------
    tuple
        ``(demo, source, t, time_key, arrays by role as (keys, array), scalar attributes)``.

    Raises
    ------
    FileFormatError
        If a dataset declares a unit other than the one told, the arrays joined differ in
        rows, or ``num_samples`` disagrees with the rows.
    """
    where = f"{name} {d}"
    got = {}
    for role, keys in roles.items():
        if keys is None:
            continue
        arrays = [group[k][()] for k in keys]
        offset = 0
        for k, a in zip(keys, arrays, strict=True):
            width = 1 if np.ndim(a) == 1 else (np.shape(a)[1] if np.ndim(a) == 2 else 0)
            q = None
            if role == "joints":
                q = "angle"
            elif role == "pose" and offset == 0 and width == 3:
                q = "length"
            elif role == "pose" and offset == 3 and width == 3:  # roll, pitch, yaw
                q = "angle"
            elif role == "wrench" and width == 3 and offset in (0, 3):
                q = "force" if offset == 0 else "torque"
            if q is not None:
                _declared_unit(where, k, group[k], q, told.get(q))
            offset += width
        got[role] = ("+".join(keys), join_columns(where, keys, arrays, role))
    n = next(iter(got.values()))[1].shape[0]
    declared = group.attrs.get("num_samples")
    if declared is not None and int(np.asarray(declared).reshape(-1)[0]) != n:
        raise FileFormatError(
            f"{where}: attribute num_samples is {int(np.asarray(declared).reshape(-1)[0])}"
            f", the datasets have {n} rows"
        )
    hz, rate_from = rate
    if time is not None:
        _declared_unit(where, time, group[time], "time", told.get("time"))
        t = np.asarray(group[time][()], dtype=np.float64)
        time_key = repr(time)
    else:
        assert hz is not None
        t = np.arange(n, dtype=np.float64) / hz
        time_key = f"rate {hz:g} Hz ({rate_from})"
    return d, where, t, time_key, got, _scalar_attrs(group.attrs)
