"""The columns of a CSV recording: their names, and a recording built from them.

:func:`csv_columns` names the columns :func:`asm.data._csv.write_csv` writes; the reader
takes time (``t``, ``time``), joint (``q<i>``, ``dq<i>``, ``ddq<i>``) or pose
(``x .. qz``, ``dx .. dwz``) columns by these names and wrench channels by theirs
(:func:`demo_from_columns`), after renaming (``columns=``, :func:`column_map`) and unit
conversion (``units=``, :func:`convert_units`). A pose may give its orientation as
``roll, pitch, yaw`` (rad, or the unit ``units=`` names; extrinsic x-y-z as in ROS, see
:mod:`asm.data._orientation`) instead of ``qw, qx, qy, qz``: it is converted to the
quaternion.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from asm.data._orientation import RPY_CONVENTION, rpy_to_quaternion
from asm.data._units import check_unit, factor
from asm.data._validation import CART_POSE, DEFAULT_CHANNELS

if TYPE_CHECKING:
    from asm.data._recording import Demonstration

__all__ = [
    "CART_ACC",
    "CART_VEL",
    "JOINT_COLUMN",
    "RESERVED",
    "column_map",
    "convert_units",
    "csv_columns",
    "demo_from_columns",
]

CART_VEL = ("dx", "dy", "dz", "wx", "wy", "wz")
CART_ACC = ("ddx", "ddy", "ddz", "dwx", "dwy", "dwz")
_WRENCH_CSV = {n.lower(): n for n in (*DEFAULT_CHANNELS, "Tx", "Ty", "Tz")}
#: lower-case column names the reader takes as time or motion, never as a sensor channel
RESERVED = frozenset({"t", "time", *(n.lower() for n in (*CART_POSE, *CART_VEL, *CART_ACC))})
#: names of the joint columns (angles, velocities, accelerations), lower case
JOINT_COLUMN = re.compile(r"(dd|d)?q\d+")
#: an orientation the reader converts to the quaternion when ``qw .. qz`` are absent
RPY_COLUMNS = ("roll", "pitch", "yaw")


def csv_columns(demo: Demonstration) -> list[str]:
    """Column names :func:`~asm.data._csv.write_csv` writes for ``demo`` (the format read)."""
    if demo.kind == "joint":
        n = demo.motion.shape[1]
        cols = ["t", *(f"q{i}" for i in range(n))]
        vel = [f"dq{i}" for i in range(n)]
        acc = [f"ddq{i}" for i in range(n)]
    else:
        cols = ["t", *CART_POSE]
        vel, acc = list(CART_VEL), list(CART_ACC)
    if demo.has_velocities:
        cols += vel
    if demo.has_accelerations:
        cols += acc
    return cols + list(demo.channel_names)


def _indexed(lower: list[str], prefix: str) -> list[tuple[int, int]]:
    """(index in the file, number) for columns named ``<prefix><integer>``."""
    pat = re.compile(rf"^{prefix}(\d+)$")
    out = []
    for j, h in enumerate(lower):
        m = pat.match(h)
        if m:
            out.append((int(m.group(1)), j))
    return sorted(out)


class _Columns:
    """The header's names (lower case) and which of them a reader has used."""

    def __init__(self, header: list[str], ignore: Sequence[str]) -> None:
        self.header = header
        self.lower = [h.lower() for h in header]
        ignore_l = {n.lower() for n in ignore}
        self.used = {j for j, h in enumerate(self.lower) if h in ignore_l}

    def take(self, name: str) -> int | None:
        if name in self.lower:
            j = self.lower.index(name)
            self.used.add(j)
            return j
        return None

    def consecutive(self, cols: list[tuple[int, int]], what: str) -> list[int]:
        idx = [i for i, _ in cols]
        if idx and (idx[0] not in (0, 1) or idx != list(range(idx[0], idx[0] + len(idx)))):
            raise ValueError(f"{what} columns must be numbered consecutively from 0 or 1: {idx}")
        self.used.update(j for _, j in cols)
        return [j for _, j in cols]


def _motion_columns(
    cols: _Columns, data: NDArray, kind: str
) -> tuple[NDArray | None, NDArray | None, NDArray | None]:
    """Motion, velocities and accelerations (``None`` when absent) of a ``kind`` recording."""
    lower = cols.lower
    velocities = accelerations = None
    if kind == "joint":
        qj = cols.consecutive(_indexed(lower, "q"), "joint angle (q<i>)")
        motion = data[:, qj] if qj else None
        vj = cols.consecutive(_indexed(lower, "dq"), "joint velocity (dq<i>)")
        aj = cols.consecutive(_indexed(lower, "ddq"), "joint acceleration (ddq<i>)")
        if vj:
            velocities = data[:, vj]
        if aj:
            accelerations = data[:, aj]
    elif kind == "cartesian":
        motion = _pose_columns(cols, data)
        for names, slot in ((CART_VEL, "v"), (CART_ACC, "a")):
            present = [n for n in names if n in lower]
            if present and len(present) != len(names):
                raise ValueError(f"incomplete columns {present}; expected all of {list(names)}")
            if present:
                block = data[:, [cols.take(n) for n in names]]
                if slot == "v":
                    velocities = block
                else:
                    accelerations = block
    else:
        raise ValueError(f"kind: expected 'joint' or 'cartesian', got {kind!r}")
    return motion, velocities, accelerations


def _pose_columns(cols: _Columns, data: NDArray) -> NDArray:
    """``[x, y, z, qw, qx, qy, qz]`` from those columns, or from ``x, y, z, roll, pitch, yaw``."""
    lower = cols.lower
    missing = [n for n in CART_POSE if n not in lower]
    if missing and all(n in lower for n in CART_POSE[:3]) and all(n in lower for n in RPY_COLUMNS):
        if any(n in lower for n in CART_POSE[3:]):
            raise ValueError(
                f"cartesian recording has roll, pitch, yaw and only some of the quaternion "
                f"columns {[n for n in CART_POSE[3:] if n in lower]}; give one orientation"
            )
        pos = data[:, [cols.take(n) for n in CART_POSE[:3]]]
        return np.hstack([pos, rpy_to_quaternion(data[:, [cols.take(n) for n in RPY_COLUMNS]])])
    if missing:
        raise ValueError(
            f"cartesian recording lacks pose column(s) {missing} (or give the orientation as "
            f"roll, pitch, yaw in rad: {RPY_CONVENTION})"
        )
    return data[:, [cols.take(n) for n in CART_POSE]]


def demo_from_columns(
    cls: type[Demonstration],
    head: dict,
    header: list[str],
    data: NDArray,
    *,
    kind: str | None,
    params: Mapping[str, float] | None,
    param_units: Mapping[str, str] | None,
    metadata: Mapping[str, Any] | None,
    channels: Sequence[str] | None,
    ignore: Sequence[str],
    time_column: int | None = None,
    rate: float | None = None,
    source_names: Sequence[str] | None = None,
) -> Demonstration:
    """Build a recording from the named columns of a CSV file (see ``from_csv``).

    ``time_column`` is the index of the time column when ``time=`` named it; ``rate`` (Hz)
    makes the time stamps ``k / rate`` of a file without one; ``source_names`` are the
    file's own column names (before ``columns=`` renamed them), for the messages.
    """
    cols = _Columns(header, ignore)
    lower = cols.lower
    file_names = list(source_names) if source_names is not None else header
    if rate is not None:
        present = [
            header[j] for j, h in enumerate(lower) if h in ("t", "time") and j not in cols.used
        ]
        if present:
            raise ValueError(
                f"rate: the file has a time column {present[0]!r}; rate= is for a file "
                f"without one (or skip the column with ignore=)"
            )
        jt = None
        t = np.arange(data.shape[0], dtype=np.float64) / rate
    else:
        if time_column is not None:
            jt = time_column
            cols.used.add(jt)
        else:
            jt = cols.take("t")
            if jt is None:
                jt = cols.take("time")
        if jt is None:
            raise ValueError(
                f"no time column ('t' or 'time') among {header}; name it with time= (or "
                f"columns=), or give the sample rate with rate= (Hz)"
            )
        t = data[:, jt]
        _check_time_column(t, file_names[jt])
    if kind is None:
        kind = head.get("kind")
    if kind is None:
        has_pose = any(n in lower for n in CART_POSE)
        if _indexed(lower, "q") and has_pose:
            raise ValueError("cannot infer kind: both joint (q<i>) and pose columns; pass kind=")
        kind = "cartesian" if has_pose else "joint"
    motion, velocities, accelerations = _motion_columns(cols, data, kind)
    w_idx = [j for j, h in enumerate(lower) if h in _WRENCH_CSV and j not in cols.used]
    w_names = [_WRENCH_CSV[lower[j]] for j in w_idx]
    cols.used.update(w_idx)
    for c in channels or ():
        j = cols.take(c.lower())
        if j is None:
            raise ValueError(f"channels: column {c!r} not in the header {header}")
        w_idx.append(j)
        w_names.append(header[j])
    unknown = [header[j] for j in range(len(header)) if j not in cols.used]
    if unknown:
        raise ValueError(
            f"unknown column(s) {unknown}; name extra sensor columns in channels= or skip them "
            f"with ignore="
        )
    ignored = {j for j, h in enumerate(lower) if h in {n.lower() for n in ignore}}
    for j in sorted(cols.used - ignored - {jt}):
        bad = ~np.isfinite(data[:, j])
        if bad.any():
            r = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"column {file_names[j]!r}: expected finite numbers, got "
                f"{float(data[r, j])!r} in data row {r} (counting from 0 after the header)"
            )
    return cls(
        t,
        motion,
        data[:, w_idx] if w_idx else None,
        kind=kind,
        params=params if params is not None else head.get("params"),
        param_units=param_units if param_units is not None else head.get("param_units"),
        velocities=velocities,
        accelerations=accelerations,
        channel_names=w_names if w_idx else None,
        metadata=metadata if metadata is not None else head.get("metadata"),
    )


def _check_time_column(t: NDArray, name: str) -> None:
    """Refuse a time column with NaN or infinity, or not strictly increasing, naming it."""
    bad = ~np.isfinite(t)
    if bad.any():
        r = int(np.flatnonzero(bad)[0])
        raise ValueError(
            f"time column {name!r}: expected finite numbers, got {float(t[r])!r} in data row {r}"
        )
    dt = np.diff(t)
    if t.shape[0] >= 2 and not np.all(dt > 0):
        r = int(np.flatnonzero(dt <= 0)[0]) + 1
        raise ValueError(
            f"time column {name!r}: must be strictly increasing; data row {r} ({float(t[r])!r}) is "
            f"not after data row {r - 1} ({float(t[r - 1])!r})"
        )


def column_map(value: Any, header: list[str]) -> list[str]:
    """Apply ``columns=`` (file name -> asm name) to ``header``; return the renamed header."""
    if not isinstance(value, Mapping):
        raise TypeError(
            f"columns: expected a dict of the file's column name -> asm's name (e.g. "
            f"{{'force_x': 'Fx'}}), got {type(value).__name__}"
        )
    lower = [h.lower() for h in header]
    out = list(header)
    for src, dst in value.items():
        if not isinstance(src, str) or not isinstance(dst, str) or not dst.strip():
            raise TypeError(f"columns: expected names (strings), got {src!r}: {dst!r}")
        if src.lower() not in lower:
            raise ValueError(f"columns: {src!r} is not a column of the file; it has {header}")
        out[lower.index(src.lower())] = dst.strip()
    seen: dict[str, str] = {}
    for orig, new in zip(header, out, strict=True):
        if new.lower() in seen:
            raise ValueError(
                f"columns: {orig!r} -> {new!r} gives a name the file's column "
                f"{seen[new.lower()]!r} also has after renaming; map or ignore one of them"
            )
        seen[new.lower()] = orig
    return out


def _column_quantity(name: str) -> str | bool | None:
    """Return the quantity an asm column holds: ``None`` for none, ``True`` for any (channels)."""
    low = name.lower()
    fixed = {
        **dict.fromkeys(("t", "time"), "time"),
        **dict.fromkeys(("x", "y", "z"), "length"),
        **dict.fromkeys(("qw", "qx", "qy", "qz"), None),
        **dict.fromkeys(RPY_COLUMNS, "angle"),
        **dict.fromkeys(("dx", "dy", "dz"), "velocity"),
        **dict.fromkeys(("wx", "wy", "wz"), "angular velocity"),
        **dict.fromkeys(("ddx", "ddy", "ddz"), "acceleration"),
        **dict.fromkeys(("dwx", "dwy", "dwz"), "angular acceleration"),
        **dict.fromkeys(("fx", "fy", "fz"), "force"),
        **dict.fromkeys(("mx", "my", "mz", "tx", "ty", "tz"), "torque"),
    }
    if low in fixed:
        return fixed[low]
    m = JOINT_COLUMN.fullmatch(low)
    if m:
        return {None: "angle", "d": "angular velocity", "dd": "angular acceleration"}[m.group(1)]
    return True


def convert_units(
    value: Any, file_header: list[str], header: list[str], data: NDArray, time_column: int | None
) -> dict[str, str]:
    """Convert the columns named in ``units=`` to SI in ``data``; return asm name -> unit."""
    if not isinstance(value, Mapping):
        raise TypeError(
            f"units: expected a dict of the file's column name -> unit (e.g. {{'t': 'ms'}}), "
            f"got {type(value).__name__}"
        )
    lower = [h.lower() for h in file_header]
    done: dict[str, str] = {}
    for col, unit in value.items():
        if not isinstance(col, str) or col.lower() not in lower:
            raise ValueError(f"units: {col!r} is not a column of the file; it has {file_header}")
        j = lower.index(col.lower())
        q = "time" if j == time_column else _column_quantity(header[j])
        name = f"units[{col!r}] (column {header[j]!r})"
        f = check_unit(unit, name)[1] if q is True else factor(unit, q, name)
        data[:, j] *= f
        done[header[j]] = unit
    return done
