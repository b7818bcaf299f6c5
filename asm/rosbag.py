"""Recordings from ROS bags: ROS 1 ``.bag`` files and ROS 2 sqlite3 or MCAP bags.

:func:`read_rosbag` turns one bag into a :class:`~asm.data.Demonstration`;
:func:`read_rosbags` turns several into a :class:`~asm.data.DemonstrationLibrary`. The bags
are read with the pure-Python `rosbags <https://pypi.org/project/rosbags/>`_ library (no ROS
installation needed), an optional dependency: ``pip install ".[ros]"``. ``asm`` itself imports
without it; only calling the readers needs it.

Topics read
-----------
Wrench (required)
    ``geometry_msgs/msg/WrenchStamped`` (ROS 1: ``geometry_msgs/WrenchStamped``), or an
    unstamped ``geometry_msgs/msg/Wrench`` (timed by the bag's receive time, see Time): the
    channels ``Fx, Fy, Fz, Mx, My, Mz`` (N, N·m) from ``force`` and ``torque``.
Pose (optional), one of
    - ``pose_topic`` holding ``geometry_msgs/msg/PoseStamped`` (``pose``),
      ``geometry_msgs/msg/TransformStamped`` (``transform``; its ``child_frame_id`` is kept),
      ``nav_msgs/msg/Odometry`` (``pose.pose``; the twist and covariance are not kept) or
      ``geometry_msgs/msg/PoseWithCovarianceStamped`` (``pose.pose``);
    - ``tf_frames=(parent, child)``: the pose of ``child`` in ``parent`` from the transform
      tree of ``tf2_msgs/msg/TFMessage`` on ``/tf`` (dynamic) and ``/tf_static`` (static,
      valid for the whole bag). The chain goes from ``child`` up to the common ancestor and
      down to ``parent`` (``T_parent_child = T_ancestor_parent^-1 T_ancestor_child``); the
      dynamic transforms of the chain are interpolated (linearly, slerp) onto the stamps of
      the one with most messages. A chain of static transforms only is refused (a fixed
      transform belongs in :func:`asm.preprocessing.to_frame`).

    Either makes a Cartesian recording, motion ``[x, y, z, qw, qx, qy, qz]`` (m, unit
    quaternion). ROS stores quaternions as ``(x, y, z, w)``; they are reordered to the
    ``(w, x, y, z)`` of :mod:`asm.data`.
Joints (optional)
    ``sensor_msgs/msg/JointState``: a joint-space recording, motion ``position`` of the
    selected joints (rad). Messages that carry none of the selected joints are skipped (another
    publisher on the same topic, e.g. a gripper); a message carrying only some of them is an
    error.
Markers (optional)
    ``marker_topic``: any message type; the times of its messages (recording time, s) are
    kept in ``metadata["markers_t"]``, the trial starts for
    :meth:`~asm.data.Demonstration.split` (``marker=``).

Time
----
Time stamps are the message header stamps (``sec + nanosec * 1e-9``) by default. Where a
publisher leaves every ``header.stamp`` at 0, or the message has no header (``Wrench``), the
bag's receive time of each message is used instead, and ``metadata["time_source"]`` says so
per topic (``"header"`` or ``"receive"``): never silently. A topic whose stamps are partly 0
is refused. ``time_source="header"`` refuses zero stamps, ``"receive"`` uses the receive time
everywhere. Each topic's times must strictly increase. All topics are aligned onto
one time grid over the interval where every topic has data (the overlap): the wrench stamps
inside it (default), or a uniform grid at ``rate`` Hz starting at the overlap's start
(``rate`` at most :data:`MAX_RATE` = 1e5 Hz, the grid at most :data:`MAX_RESAMPLED_SAMPLES`
= 10⁶ samples: a longer grid is refused before anything is allocated).
Positions, forces and joint angles are interpolated linearly, orientations by slerp
(:class:`scipy.spatial.transform.Slerp`). The recording's time starts at 0; the absolute
stamp of ``t = 0`` is kept in ``metadata["stamp_origin_ns"]`` (integer nanoseconds).

Metadata
--------
``{"source": path, "format": "rosbag1" | "rosbag2", "topics": {role: topic},
"types": {role: message type}, "frames": {role: header.frame_id}, "stamp_origin_ns": int,
"alignment": "wrench" | {"rate": Hz}, "time_source": {role: "header" | "receive"}}`` with
roles ``"wrench"``, ``"pose"``, ``"joints"`` (``frames["wrench"]`` is ``""`` for an
unstamped ``Wrench``); ``"child_frames": {"pose": child_frame_id}`` for a
``TransformStamped``, ``Odometry`` or ``/tf`` pose; ``"tf": {"parent", "child", "chain":
[frames from parent to child], "static": ["a -> b", ...], "grid": "a -> b"}`` for a ``/tf``
pose; joint-space recordings add ``"joint_names"``, and ``"skipped_messages": {"joints": n}``
counts joint messages that held none of the selected joints; ``"markers_t"`` with
``marker_topic``. The wrench frame of :mod:`asm.preprocessing` (``"wrench_frame"``) is not
set: a bag's wrench is in the sensor frame, ``frames["wrench"]``.

Modules
-------
The reader is split by concern into private modules: :mod:`asm._rosbag_messages` (message
types and their decoding), :mod:`asm._rosbag_tf` (the transform tree), :mod:`asm._rosbag_time`
(time sources, checks, alignment), :mod:`asm._rosbag_bag` (opening a bag, collecting its
messages), :mod:`asm._rosbag_arguments` (the argument checks), :mod:`asm.data._rosbag_read` (one
bag into arrays, several into recordings: below :mod:`asm.data`, so that
:meth:`asm.data.Demonstration.from_rosbag` needs no import of this module). This module holds
the public readers and re-exports the constants.

Examples
--------
>>> from asm import rosbag
>>> print(rosbag.WRENCH_TYPE, rosbag.WRENCH_TYPES[1:])
geometry_msgs/msg/WrenchStamped ('geometry_msgs/msg/Wrench',)
>>> print(rosbag.POSE_TYPE, len(rosbag.POSE_TYPES), rosbag.JOINT_TYPE)
geometry_msgs/msg/PoseStamped 4 sensor_msgs/msg/JointState
>>> print(rosbag.TF_TOPICS, rosbag.TF_TYPES)
('/tf', '/tf_static') ('tf2_msgs/msg/TFMessage', 'tf/msg/tfMessage')
>>> print(rosbag.TIME_SOURCES, rosbag.DEFAULT_MAX_GAP)
('auto', 'header', 'receive') 0.1
>>> print(rosbag.MAX_RATE, rosbag.MAX_RESAMPLED_SAMPLES)
100000.0 1000000
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from pathlib import Path
from typing import Any

from asm._rosbag_messages import (
    JOINT_TYPE,
    POSE_TYPE,
    POSE_TYPES,
    TF_TYPES,
    WRENCH_TYPE,
    WRENCH_TYPES,
)
from asm._rosbag_tf import TF_TOPICS
from asm._rosbag_time import (
    DEFAULT_MAX_GAP,
    MAX_RATE,
    MAX_RESAMPLED_SAMPLES,
    TIME_SOURCES,
)
from asm.data import Demonstration, DemonstrationLibrary
from asm.data._rosbag_read import read_bag, read_bags

__all__ = [
    "DEFAULT_MAX_GAP",
    "JOINT_TYPE",
    "MAX_RATE",
    "MAX_RESAMPLED_SAMPLES",
    "POSE_TYPE",
    "POSE_TYPES",
    "TF_TOPICS",
    "TF_TYPES",
    "TIME_SOURCES",
    "WRENCH_TYPE",
    "WRENCH_TYPES",
    "read_rosbag",
    "read_rosbags",
]


def read_rosbag(
    path: str | PathLike[str],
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
) -> Demonstration:
    """Read one recording from a ROS 1 or ROS 2 bag (topics, time, metadata: module notes).

    Parameters
    ----------
    path : str or os.PathLike
        A ROS 1 ``.bag`` file, a ROS 2 bag directory (``metadata.yaml`` plus sqlite3 ``.db3``
        or ``.mcap`` files) or a single ROS 2 ``.db3`` / ``.mcap`` file.
    wrench_topic : str
        Topic of ``geometry_msgs/WrenchStamped`` (or unstamped ``geometry_msgs/Wrench``, timed
        by the receive time) messages: the channels ``Fx, Fy, Fz, Mx, My, Mz`` in N and N·m.
    pose_topic, joint_topic : str, optional
        Topic of one of :data:`POSE_TYPES` (a Cartesian recording: motion ``(T, 7)``, metres
        and a (w, x, y, z) unit quaternion) or of ``sensor_msgs/JointState`` (a joint-space
        recording: motion ``(T, n)`` in rad). Give at most one of ``pose_topic``,
        ``joint_topic`` and ``tf_frames``; with none, ``motion`` has shape ``(T, 0)``.
    params : dict of str to float, optional
        Task parameters of the run, e.g. ``{"depth": 0.13}``.
    rate : float, optional
        Rate of a uniform time grid over the overlap of the topics, Hz (up to :data:`MAX_RATE`,
        at most :data:`MAX_RESAMPLED_SAMPLES` samples); default the wrench stamps in it.
    joint_names : sequence of str, optional
        Joints to keep, in this column order (``joint_topic`` only). Default: the names of
        the first message, in its order.
    max_gap : float or None, default=0.1
        Largest admissible time (s) between consecutive messages of a topic in the
        recording; ``None`` accepts any gap.
    tf_frames : (str, str), optional
        ``(parent, child)``: the pose of ``child`` in ``parent`` from the transform tree of
        ``tf_topics`` (module notes, Pose): a Cartesian recording.
    tf_topics : sequence of str, default=("/tf", "/tf_static")
        The dynamic transforms' topic (required in the bag) and the static ones' (if there).
    time_source : {"auto", "header", "receive"}, default="auto"
        Header stamps, or per topic the receive time where every stamp is 0 or there is no
        header (``"auto"``); header stamps only; receive times only (module notes, Time).
    marker_topic : str, optional
        A topic of any type whose messages mark trial starts: their times (s) are kept in
        ``metadata["markers_t"]``, for ``demo.split(marker=demo.metadata["markers_t"])``.

    Returns
    -------
    Demonstration
        Times ``t`` (s, from 0), the aligned motion and wrench ``(T, 6)``, ``params``, metadata.

    Raises
    ------
    ImportError
        If the optional dependency rosbags is not installed (``pip install ".[ros]"``).
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        If an argument is invalid; a topic is not in the bag (the message lists its topics
        and types) or holds another type; a topic has fewer than two messages, changing
        frame ids, non-finite values, non-unit quaternions, stamps that do not strictly
        increase, a joint named twice in a message, or two messages over ``max_gap`` apart;
        ``rate`` exceeds :data:`MAX_RATE` or :data:`MAX_RESAMPLED_SAMPLES`; the topics do not
        overlap; or the bag cannot be read.

    Examples
    --------
    >>> from asm.rosbag import read_rosbag
    >>> demo = read_rosbag(
    ...     "insertion_01.bag", wrench_topic="/ft_sensor", pose_topic="/tool_pose",
    ...     params={"depth": 0.13}, rate=100.0,
    ... )  # doctest: +SKIP
    >>> demo.kind, demo.channel_names[:3], demo.metadata["frames"]  # doctest: +SKIP
    ('cartesian', ('Fx', 'Fy', 'Fz'), {'wrench': 'ft_link', 'pose': 'base_link'})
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
    return Demonstration(t, motion, wrench, params=params, **kw)


def read_rosbags(
    paths: Sequence[str | PathLike[str]],
    *,
    params: Sequence[Mapping[str, float] | None]
    | Callable[[Path], Mapping[str, float] | None]
    | None,
    param_names: Sequence[str] | None = None,
    **kwargs: Any,
) -> DemonstrationLibrary:
    """Read several bags, one recording each, into a library.

    Parameters
    ----------
    paths : sequence of str or os.PathLike
        The bags, in library order (see :func:`read_rosbag` for the formats).
    params : sequence of dict, callable or None
        Task parameters: one dict per bag (same length as ``paths``), or a function of the
        bag's :class:`~pathlib.Path` returning the dict, or ``None`` for no parameters.
    param_names : sequence of str, optional
        Task parameters of the library's table, passed to
        :class:`~asm.data.DemonstrationLibrary`.
    **kwargs
        Passed to :func:`read_rosbag` for every bag: ``wrench_topic`` (required),
        ``pose_topic``, ``joint_topic``, ``rate``, ``joint_names``, ``max_gap``,
        ``tf_frames``, ``tf_topics``, ``time_source``, ``marker_topic``.

    Returns
    -------
    DemonstrationLibrary
        One recording per bag, in the order of ``paths``.

    Raises
    ------
    ImportError
        If the optional dependency rosbags is not installed.
    FileNotFoundError
        If a bag does not exist.
    ValueError
        If ``paths`` is empty or a single path, ``params`` has the wrong length or type, a
        bag cannot be read (see :func:`read_rosbag`; the message names the bag), or the
        recordings do not form a library (mixed kinds or channels).

    Examples
    --------
    >>> from asm.rosbag import read_rosbags
    >>> lib = read_rosbags(
    ...     ["run_010.bag", "run_013.bag"], params=[{"depth": 0.10}, {"depth": 0.13}],
    ...     wrench_topic="/ft_sensor", pose_topic="/tool_pose", rate=100.0,
    ... )  # doctest: +SKIP
    >>> len(lib), lib.param_names  # doctest: +SKIP
    (2, ('depth',))
    """
    demos = read_bags(read_rosbag, paths, params, param_names, kwargs)
    return DemonstrationLibrary(demos, param_names=param_names)
