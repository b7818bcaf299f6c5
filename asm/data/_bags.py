"""Reading ROS bags as recordings: the ``from_rosbag`` / ``from_rosbags`` class methods.

The reading of :mod:`asm.data._rosbag_read` (which imports the optional ``rosbags`` package only
when called), bound to :class:`asm.data.Demonstration`; the library's ``from_rosbags`` is in
:mod:`asm.data._library_files`. Neither imports :mod:`asm.rosbag` (which imports this package).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

from asm._rosbag_tf import TF_TOPICS
from asm._rosbag_time import DEFAULT_MAX_GAP
from asm.data._rosbag_read import read_bag

__all__ = ["demonstration_from_rosbag"]


def demonstration_from_rosbag(
    cls: type,
    path: str | os.PathLike,
    *,
    wrench_topic: str,
    pose_topic: str | None = None,
    joint_topic: str | None = None,
    params: Mapping[str, float] | None = None,
    rate: float | None = None,
    joint_names: Sequence[str] | None = None,
    max_gap: float | None = DEFAULT_MAX_GAP,
    tf_frames: tuple[str, str] | None = None,
    tf_topics: Sequence[str] = TF_TOPICS,
    time_source: str = "auto",
    marker_topic: str | None = None,
) -> Any:
    """Read one recording from a ROS 1 or ROS 2 bag (needs the ``ros`` extra).

    The topics are aligned on the wrench stamps, or on a uniform grid at ``rate`` (Hz);
    see :func:`asm.rosbag.read_rosbag` for the formats, the alignment and the errors.

    Parameters
    ----------
    path : str or os.PathLike
        A ROS 1 ``.bag`` file, or a ROS 2 bag folder (sqlite3 or MCAP) or storage file.
    wrench_topic : str
        Topic of ``geometry_msgs/WrenchStamped`` (or unstamped ``Wrench``) messages (N, N·m).
    pose_topic, joint_topic : str, optional
        ``geometry_msgs/PoseStamped``, ``TransformStamped``, ``PoseWithCovarianceStamped`` or
        ``nav_msgs/Odometry`` (a Cartesian recording) or ``sensor_msgs/JointState`` (a
        joint-space one); at most one (or ``tf_frames=(parent, child)`` for a ``/tf``
        lookup).
    params : dict of str to float, optional
        Task parameters of the recording, e.g. ``{"depth": 0.13}``.
    rate : float, optional
        Resample onto this rate (Hz) instead of the wrench stamps.
    joint_names, max_gap, tf_frames, tf_topics, time_source, marker_topic
        As in :func:`asm.rosbag.read_rosbag` (``max_gap`` in s; ``time_source`` ``"auto"``,
        ``"header"`` or ``"receive"``).

    Returns
    -------
    Demonstration
    """
    t, motion, wrench, kw = read_bag(
        path,
        wrench_topic=wrench_topic,
        pose_topic=pose_topic,
        joint_topic=joint_topic,
        rate=rate,
        joint_names=joint_names,
        max_gap=max_gap,
        tf_frames=tf_frames,
        tf_topics=tf_topics,
        time_source=time_source,
        marker_topic=marker_topic,
    )
    return cls(t, motion, wrench, params=params, **kw)
