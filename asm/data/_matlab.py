"""MATLAB ``.mat`` files as recordings, through a mapping of variable names.

A ``.mat`` file holds named variables. The readers take the names of the variables that
hold the time stamps, the wrench, the pose or the joint angles (``t="time"``,
``wrench="ft"``, ...); a name may be a dotted path into a struct (``"trial.force"``), or a
list of names whose columns are joined in order. Samples are rows: a variable is
``(T, k)`` (a ``(T, 1)`` or ``(1, T)`` vector is one column); MATLAB's ``(k, T)`` layout is
refused with its shape (transpose it when saving, ``x.'``), never guessed.

Several trials in one file (:meth:`DemonstrationLibrary.from_mat`) are a **struct array**
(``trials(i).force``) or a **cell array of structs** (``trials{i}.force``): ``trials=``
names it, and the other names are fields of each trial.

Versions 4 to 7 are read with :func:`scipy.io.loadmat` (scipy is a core dependency);
version 7.3 files are HDF5 and are read with h5py (the ``hdf5`` extra): numeric arrays
(stored transposed, as MATLAB is column-major), structs (groups), struct arrays and cell
arrays (datasets of object references). Only the variables named are loaded. Bounds: the
file's size must not exceed ``max_bytes``; for v4 to v7, so must the declared size of the
numeric top-level variables read (:func:`scipy.io.whosmat`; the content of a compressed
struct or cell is not declared before loading); for v7.3, the declared size of every
dataset read (checked before it is read).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from asm.data._csv_read import check_max_bytes
from asm.data._mapped import assemble, attr_text, check_key, join_columns, resolve_params
from asm.data._robomimic import h5py_module
from asm.persistence import MAX_ARCHIVE_BYTES, FileFormatError, check_path

__all__ = ["read_mat", "read_mat_library"]

_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


class _Mat:
    """The variables of a ``.mat`` file, loaded on demand, as dicts, lists and arrays."""

    def __init__(self, path: Path, max_bytes: int) -> None:
        self.path = path
        self.name = repr(os.fspath(path))
        self.max_bytes = max_bytes
        size = path.stat().st_size
        if size > max_bytes:
            raise FileFormatError(
                f"{self.name} is too large to load: {size} bytes, more than "
                f"max_bytes={max_bytes}; pass a larger max_bytes to read a file you trust"
            )
        with open(path, "rb") as fh:
            head = fh.read(520)
        self.v73 = head[:10] == b"MATLAB 7.3" or head[512:520] == _HDF5_SIGNATURE
        self._cache: dict[str, Any] = {}
        self._whos: dict[str, tuple[Any, str]] | None = None
        self._read = 0

    # -------------------------------------------------------------- top-level variables
    def variable(self, name: str) -> Any:
        if name not in self._cache:
            self._cache[name] = self._load_v73(name) if self.v73 else self._load_v5(name)
        return self._cache[name]

    def _load_v5(self, name: str) -> Any:
        import scipy.io

        if self._whos is None:
            try:
                self._whos = {n: (shape, c) for n, shape, c in scipy.io.whosmat(self.path)}
            except Exception as exc:  # scipy raises ValueError, TypeError, ... on bad bytes
                raise FileFormatError(f"{self.name} is damaged or not a .mat file: {exc}") from None
        info = self._whos
        if name not in info:
            raise FileFormatError(
                f"{self.name}: no variable {name!r}; the file has {sorted(info)[:40]}"
            )
        shape, cls = info[name]
        if cls not in ("struct", "cell", "char", "object", "sparse", "function_handle"):
            self._count(int(np.prod(shape, dtype=np.int64)) * 8, name)
        try:
            data = scipy.io.loadmat(self.path, variable_names=[name], simplify_cells=True)
        except Exception as exc:
            raise FileFormatError(f"{self.name} is damaged: cannot read {name!r}: {exc}") from None
        return data[name]

    def _count(self, nbytes: int, what: str) -> None:
        self._read += nbytes
        if self._read > self.max_bytes:
            raise FileFormatError(
                f"{self.name}: the variables read are too large to load: more than "
                f"max_bytes={self.max_bytes} bytes at {what!r}; pass a larger max_bytes"
            )

    def _load_v73(self, name: str) -> Any:
        h5py = h5py_module("reading a MATLAB v7.3 .mat file")
        try:
            f = h5py.File(self.path, "r")
        except OSError as exc:
            raise FileFormatError(
                f"{self.name} is damaged or not a v7.3 .mat file: {exc}"
            ) from None
        with f:
            names = [k for k in f if k != "#refs#"]
            if name not in names:
                raise FileFormatError(
                    f"{self.name}: no variable {name!r}; the file has {sorted(names)[:40]}"
                )
            return self._h5(f, f[name], name, h5py)

    def _h5(self, f: Any, obj: Any, what: str, h5py: Any) -> Any:
        """Convert a v7.3 object to what ``loadmat(simplify_cells=True)`` gives."""
        cls = attr_text(obj.attrs.get("MATLAB_class", b"")) or ""
        if isinstance(obj, h5py.Group):
            fields = {k: obj[k] for k in obj}
            refs = [
                isinstance(v, h5py.Dataset)
                and v.dtype == h5py.ref_dtype
                and attr_text(v.attrs.get("MATLAB_class", b"")) != "cell"  # a cell-valued field
                for v in fields.values()
            ]
            if fields and all(refs) and cls == "struct":  # a struct array: a field per array
                n = {v.size for v in fields.values()}
                if len(n) != 1:
                    raise FileFormatError(f"{self.name}: {what!r}: struct array fields differ")
                count = n.pop()
                return [
                    {
                        k: self._h5(f, f[v[()].reshape(-1, order="F")[i]], f"{what}.{k}", h5py)
                        for k, v in fields.items()
                    }
                    for i in range(count)
                ]
            return {k: self._h5(f, v, f"{what}.{k}", h5py) for k, v in fields.items()}
        if obj.dtype == h5py.ref_dtype:  # a cell array
            refs = obj[()].reshape(-1, order="F")
            return [self._h5(f, f[r], f"{what}{{{i + 1}}}", h5py) for i, r in enumerate(refs)]
        if obj.attrs.get("MATLAB_empty", 0):
            return np.zeros((0,))
        self._count(int(np.prod(obj.shape, dtype=np.int64)) * obj.dtype.itemsize, what)
        value = obj[()]
        if cls == "char":
            return "".join(map(chr, np.asarray(value).T.reshape(-1)))
        arr = np.asarray(value).T  # MATLAB is column-major: h5py shows the dimensions reversed
        out = np.squeeze(arr)
        return out.item() if out.ndim == 0 else out


def _lookup(mat: _Mat, root: Any, path: str, where: str) -> Any:
    """Return the value at a dotted ``path``: a variable (``root`` None) or a trial's field."""
    parts = path.split(".")
    if root is None:
        value = mat.variable(parts[0])
        done = parts[0]
        parts = parts[1:]
    else:
        value, done = root, ""
    for p in parts:
        if not isinstance(value, dict):
            raise FileFormatError(
                f"{where}: {path!r}: {done!r} is not a struct (cannot take field {p!r})"
            )
        if p not in value:
            raise FileFormatError(
                f"{where}: {path!r}: no field {p!r}"
                + (f" in {done!r}" if done else "")
                + f"; fields are {sorted(value)[:40]}"
            )
        value = value[p]
        done = f"{done}.{p}" if done else p
    return value


def _samples(where: str, key: str, value: Any) -> Any:
    """Return a variable as a numeric array (a ``(1, T)`` row as a vector), naming a non-number."""
    arr = np.asarray(value)
    if arr.dtype == object or arr.dtype.kind not in "biuf":
        raise FileFormatError(
            f"{where}: {key!r}: expected a numeric array, got "
            f"{type(value).__name__ if arr.dtype == object else arr.dtype}"
        )
    if arr.ndim == 2 and arr.shape[0] == 1:
        arr = arr[0]
    return arr


def _rate(rate: Any) -> float:
    if isinstance(rate, bool) or not isinstance(rate, int | float | np.integer | np.floating):
        raise TypeError(f"rate: expected a sample rate in Hz (a number), got {rate!r}")
    if not (np.isfinite(rate) and rate > 0):
        raise ValueError(f"rate: expected a finite positive sample rate in Hz, got {rate!r}")
    return float(rate)


def _one(
    demo_cls: type,
    mat: _Mat,
    root: Any,
    where: str,
    *,
    t: str | None,
    rate: float | None,
    roles: dict[str, list[str] | None],
    quaternion: str,
    units: Mapping[str, str] | None,
    channel_names: Sequence[str] | None,
    params: dict[str, float],
    param_units: Mapping[str, str] | None,
    metadata: Mapping[str, Any] | None,
) -> Any:
    got = {}
    for role, keys in roles.items():
        if keys is None:
            continue
        arrays = [_samples(where, k, _lookup(mat, root, k, where)) for k in keys]
        got[role] = ("+".join(keys), join_columns(where, keys, arrays, role))
    if t is not None:
        times = _samples(where, t, _lookup(mat, root, t, where))
        time_key = repr(t)
        n = int(np.asarray(times).shape[0]) if np.ndim(times) else 0
    else:
        assert rate is not None
        n = next(iter(got.values()))[1].shape[0]
        times = np.arange(n, dtype=np.float64) / rate
        time_key = f"rate {rate:g} Hz"
    for role, (key, arr) in got.items():
        if arr.shape[0] != n and arr.shape[1] == n:
            raise FileFormatError(
                f"{where}: {role} {key!r}: shape {arr.shape} holds the {n} samples in columns; "
                f"the reader expects one row per sample (save the transpose, x.')"
            )
    meta = {"source": "mat", **({"sample_rate_hz": rate} if rate is not None else {})}
    meta.update(metadata or {})
    return assemble(
        demo_cls,
        where,
        t=np.asarray(times, dtype=np.float64),
        time_key=time_key,
        wrench=got.get("wrench"),
        pose=got.get("pose"),
        joints=got.get("joints"),
        quaternion=quaternion,
        units=units,
        channel_names=channel_names,
        params=params,
        param_units=param_units,
        metadata=meta,
        seconds=t is None,
    )


def _setup(path: Any, t: Any, rate: Any, wrench: Any, pose: Any, joints: Any, max_bytes: Any):
    check_max_bytes(max_bytes)
    path = check_path(path)
    if not path.is_file():
        raise FileNotFoundError(f"path: no such file {os.fspath(path)!r}")
    if (t is None) == (rate is None):
        raise ValueError("t, rate: give one (the time stamps' variable, or a sample rate in Hz)")
    if t is not None and (not isinstance(t, str) or not t):
        raise TypeError(f"t: expected a variable name, got {t!r}")
    roles = {
        "wrench": check_key(wrench, "wrench"),
        "pose": check_key(pose, "pose"),
        "joints": check_key(joints, "joints"),
    }
    if roles["pose"] is not None and roles["joints"] is not None:
        raise ValueError("pose, joints: give at most one (a Cartesian or a joint recording)")
    if all(v is None for v in roles.values()):
        raise ValueError("wrench, pose, joints: name at least one variable")
    return path, (None if rate is None else _rate(rate)), roles


def read_mat(
    cls: type,
    path: str | os.PathLike,
    *,
    t: str | None = None,
    rate: float | None = None,
    wrench: str | Sequence[str] | None = None,
    pose: str | Sequence[str] | None = None,
    joints: str | Sequence[str] | None = None,
    params: Any = None,
    param_units: Mapping[str, str] | None = None,
    quaternion: str = "wxyz",
    units: Mapping[str, str] | None = None,
    channel_names: Sequence[str] | None = None,
    metadata: Mapping[str, Any] | None = None,
    max_bytes: int = MAX_ARCHIVE_BYTES,
) -> Any:
    """One recording from a ``.mat`` file (see :meth:`asm.data.Demonstration.from_mat`)."""
    path, hz, roles = _setup(path, t, rate, wrench, pose, joints, max_bytes)
    mat = _Mat(path, max_bytes)
    where = mat.name
    if params is None or isinstance(params, Mapping):
        p = resolve_params(None if not params else [params], [0], [{}], [where], what="file")[0]
    else:
        names = check_key(params, "params")
        assert names is not None
        values = {n: _lookup(mat, None, n, where) for n in names}
        p = resolve_params(names, [0], [values], [where], what="file")[0]
    return _one(
        cls,
        mat,
        None,
        where,
        t=t,
        rate=hz,
        roles=roles,
        quaternion=quaternion,
        units=units,
        channel_names=channel_names,
        params=p,
        param_units=param_units,
        metadata=metadata,
    )


def read_mat_library(
    cls: type,
    demo_cls: type,
    path: str | os.PathLike,
    *,
    trials: str,
    t: str | None = None,
    rate: float | None = None,
    wrench: str | Sequence[str] | None = None,
    pose: str | Sequence[str] | None = None,
    joints: str | Sequence[str] | None = None,
    params: Any = None,
    param_names: Sequence[str] | None = None,
    param_units: Mapping[str, str] | None = None,
    quaternion: str = "wxyz",
    units: Mapping[str, str] | None = None,
    channel_names: Sequence[str] | None = None,
    max_bytes: int = MAX_ARCHIVE_BYTES,
) -> Any:
    """Read the trials of a struct or cell array (``DemonstrationLibrary.from_mat``).

    ``cls`` is the library's class, ``demo_cls`` the recordings'.
    """
    if not isinstance(trials, str) or not trials:
        raise TypeError(f"trials: expected the name of a struct or cell array, got {trials!r}")
    path, hz, roles = _setup(path, t, rate, wrench, pose, joints, max_bytes)
    mat = _Mat(path, max_bytes)
    value = _lookup(mat, None, trials, mat.name)
    if isinstance(value, dict):
        value = [value]  # a 1x1 struct array is one struct
    elif isinstance(value, np.ndarray) and value.dtype == object:
        value = list(value.reshape(-1))
    if not isinstance(value, list) or not value:
        raise FileFormatError(
            f"{mat.name}: {trials!r}: expected a struct array or a cell array of structs "
            f"(one per trial), got {type(value).__name__}"
        )
    for i, v in enumerate(value):
        if not isinstance(v, dict):
            raise FileFormatError(
                f"{mat.name}: {trials}{{{i + 1}}}: expected a struct (a trial), got "
                f"{type(v).__name__}"
            )
    ids = list(range(len(value)))
    sources = [f"{mat.name} {trials}({i + 1})" for i in ids]
    available = [{k: v for k, v in tr.items() if np.ndim(v) == 0} for tr in value]
    per_trial = resolve_params(params, ids, available, sources, what="trial")
    demos = [
        _one(
            demo_cls,
            mat,
            tr,
            src,
            t=t,
            rate=hz,
            roles=roles,
            quaternion=quaternion,
            units=units,
            channel_names=channel_names,
            params=p,
            param_units=param_units,
            metadata={"trial": i + 1},
        )
        for i, (tr, src, p) in enumerate(zip(value, sources, per_trial, strict=True))
    ]
    return cls(demos, param_names)
