"""One bag into arrays, several bags into recordings: the reading behind :mod:`asm.rosbag`.

:func:`read_bag` returns the arrays and metadata of one bag, :func:`read_bags` builds one
recording per bag with the reader it is given. :meth:`asm.data.Demonstration.from_rosbag` and
:func:`asm.rosbag.read_rosbag` both call them: the parsing (``asm._rosbag_*``) is below
:mod:`asm.data`, the public module :mod:`asm.rosbag` above it, and neither imports the other's
side.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from pathlib import Path
from typing import Any

from asm._rosbag_arguments import (
    _check_joint_names,
    _check_path,
    _check_positive,
    _check_rate,
    _check_tf,
    _check_time_source,
    _check_topic,
    _make_series,
)
from asm._rosbag_bag import _import_rosbags, _markers, _read_series
from asm._rosbag_messages import _Series
from asm._rosbag_time import _align, _check_series
from asm.data._validation import QUATERNION_NORM_TOL

__all__ = ["read_bag", "read_bags"]


def _metadata(
    p: Path,
    series: Sequence[_Series],
    origin: int,
    rate: float | None,
    names: list[str] | None,
    tf_info: dict[str, Any] | None,
) -> dict[str, Any]:
    """Build the recording's metadata (see the module notes)."""
    metadata: dict[str, Any] = {
        "source": str(p),
        "format": "rosbag1" if p.suffix == ".bag" else "rosbag2",
        "topics": {s.role: s.topic for s in series},
        "types": {s.role: s.msgtype for s in series},
        "frames": {s.role: next(iter(s.frames)) for s in series},
        "stamp_origin_ns": origin,
        "alignment": "wrench" if rate is None else {"rate": rate},
        "time_source": {s.role: s.source for s in series},
    }
    children = {s.role: next(iter(s.children)) for s in series if len(s.children) == 1}
    if children:
        metadata["child_frames"] = children
    if any(s.role == "joints" for s in series):
        metadata["joint_names"] = list(names or [])
    if any(s.skipped for s in series):
        metadata["skipped_messages"] = {s.role: s.skipped for s in series if s.skipped}
    if tf_info is not None:
        metadata["tf"] = tf_info
    return metadata


def read_bag(
    path: str | PathLike[str],
    *,
    wrench_topic: str,
    pose_topic: str | None,
    joint_topic: str | None,
    rate: float | None,
    joint_names: Sequence[str] | None,
    max_gap: float | None,
    tf_frames: tuple[str, str] | None,
    tf_topics: Sequence[str],
    time_source: str,
    marker_topic: str | None,
) -> tuple[Any, Any, Any, dict[str, Any]]:
    """Read one bag: ``t`` (T,) s, motion (T, 7) or (T, n), wrench (T, 6) and keywords.

    The arguments, checks and errors are those of :func:`asm.rosbag.read_rosbag`; the
    keywords are ``kind`` and ``metadata`` of :class:`asm.data.Demonstration`.
    """
    rosbags = _import_rosbags()
    p = _check_path(path)
    frames, tf_topics = _check_tf(tf_frames, tf_topics)
    series = _make_series(wrench_topic, pose_topic, joint_topic, frames)
    rate = _check_rate(rate)
    max_gap = _check_positive(max_gap, "max_gap", allow_none=True)
    time_source = _check_time_source(time_source)
    marker_topic = _check_topic(marker_topic, "marker_topic")
    names = _check_joint_names(joint_names, joint_topic)
    series, names, tf_info = _read_series(rosbags, p, series, names, frames, tf_topics, time_source)
    origin, t, aligned = _align(
        series, [_check_series(s, p, QUATERNION_NORM_TOL) for s in series], rate, max_gap
    )
    metadata = _metadata(p, series, origin, rate, names, tf_info)
    if marker_topic is not None:
        metadata["topics"]["marker"] = marker_topic
        metadata["markers_t"] = _markers(rosbags, p, marker_topic, time_source, origin)
    kind = "cartesian" if "pose" in aligned else "joint"
    motion = aligned.get("pose", aligned.get("joints"))
    return t, motion, aligned["wrench"], {"kind": kind, "metadata": metadata}


def read_bags(
    read: Callable[..., Any],
    paths: Sequence[str | PathLike[str]],
    params: Sequence[Mapping[str, float] | None]
    | Callable[[Path], Mapping[str, float] | None]
    | None,
    param_names: Sequence[str] | None,
    kwargs: dict[str, Any],
) -> list[Any]:
    """Return ``read(path, params=p, **kwargs)`` of every bag, in order.

    The checks of ``paths``, ``params`` and ``param_names`` and the errors naming the bag are
    those documented in :func:`asm.rosbag.read_rosbags`.
    """
    if "params" in kwargs or "path" in kwargs:
        raise ValueError("kwargs: 'path' and 'params' are arguments of read_rosbags itself")
    if isinstance(paths, str | PathLike) or not isinstance(paths, Sequence):
        raise ValueError(f"paths: expected a sequence of bag paths, got {paths!r}")
    if len(paths) == 0:
        raise ValueError("paths: expected at least one bag, got none")
    if param_names is not None and (
        isinstance(param_names, str)
        or not isinstance(param_names, Sequence)
        or not all(isinstance(n, str) for n in param_names)
    ):
        raise ValueError(
            f"param_names: expected a sequence of task parameter names (str), got {param_names!r}"
        )
    if params is None:
        per_bag: list[Mapping[str, float] | None] = [None] * len(paths)
    elif callable(params):
        per_bag = [params(Path(x)) for x in paths]
    elif isinstance(params, Mapping) or not isinstance(params, Sequence):
        raise ValueError(
            "params: expected one dict per bag (a list), a callable path -> dict or None, "
            f"got {type(params).__name__}"
        )
    elif len(params) != len(paths):
        raise ValueError(f"params: expected {len(paths)} dicts (one per bag), got {len(params)}")
    else:
        per_bag = list(params)
    demos = []
    for i, (x, q) in enumerate(zip(paths, per_bag, strict=True)):
        try:
            demos.append(read(x, params=q, **kwargs))
        except FileNotFoundError as exc:
            raise FileNotFoundError(f"paths[{i}] = {str(x)!r}: {exc}") from exc
        except ValueError as exc:
            raise ValueError(f"paths[{i}] = {str(x)!r}: {exc}") from exc
    return demos
