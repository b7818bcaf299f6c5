"""``asm import-bag``: ROS 1 / ROS 2 bags into a saved :class:`asm.data.DemonstrationLibrary`.

One bag is one recording (:func:`asm.rosbag.read_rosbag`); the task parameters of each bag
are given as ``--param name=value`` (the same for every bag) or ``--params-csv`` (one row per
bag). Needs the ``ros`` extra (``pip install ".[ros]"``).

Errors are one line ``asm import-bag: error: OPTION: ...`` with exit code 2 and no
traceback, naming the option (``BAG``, ``-o/--output``, ``--wrench-topic``, ``--rate``, ...):
a bag missing, unreadable or malformed, any ``OSError`` reading a bag or ``--params-csv``,
running out of memory, and any ``OSError`` of the output. ``-o`` is checked before any bag
is read (a ``.npz`` name, not a folder, in an existing folder where a file can be created:
not read-only, the name not too long); the library is written whole (:func:`asm.save`
writes through :func:`asm.atomic.atomic_write`), so a full disk leaves a file already there
unchanged and no partial file.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import re
import tempfile
from pathlib import Path
from typing import Any

from sim.cli.options import CLIError
from sim.cli.output import report_library

__all__ = ["add_import_bag"]


def _param(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    try:
        number = float(value)
    except ValueError:
        number = math.nan
    if not sep or not name or not math.isfinite(number):
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE with a finite number, got {text!r}")
    return name, number


def _read_params_csv(path: str) -> list[dict[str, str]]:
    """Return the rows of ``--params-csv``; an error reading it is a :class:`CLIError`."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            return list(csv.DictReader(f))
    except OSError as exc:
        raise CLIError(f"--params-csv: cannot read {path!r}: {exc.strerror or exc}") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise CLIError(f"--params-csv: {path!r} is not a UTF-8 CSV file: {exc}") from None


def _params_per_bag(args: argparse.Namespace) -> list[dict[str, float]]:
    common = dict(args.param)
    if args.params_csv is None:
        return [dict(common) for _ in args.bags]
    rows = _read_params_csv(args.params_csv)
    by_bag: dict[str, dict[str, str]] = {}
    for row in rows:
        name = row.get("bag") or ""
        if name in by_bag:
            raise CLIError(f"--params-csv: two rows with bag={name!r}; expected one row per bag")
        by_bag[name] = row
    out = []
    for bag in args.bags:
        row = by_bag.get(bag, by_bag.get(Path(bag).name))
        if row is None:
            raise CLIError(f"--params-csv: no row with bag={bag!r} (column 'bag' names each bag)")
        values = {}
        for key, text in row.items():
            if key == "bag":
                continue
            try:
                values[key] = float(text)
            except (TypeError, ValueError):
                values[key] = math.nan
            if key is None or not math.isfinite(values[key]):
                raise CLIError(
                    f"--params-csv: {key}={text!r} for {bag!r} is not a finite number"
                    + (" (the row has more cells than the header)" if key is None else "")
                )
        out.append({**common, **values})
    return out


#: the arguments of :func:`asm.rosbag.read_rosbag` that errors name, and their options here
_FLAGS = {
    "path": "BAG",
    "wrench_topic": "--wrench-topic",
    "pose_topic": "--pose-topic",
    "joint_topic": "--joint-topic",
    "joint_names": "--joint-names",
    "rate": "--rate",
    "max_gap": "--max-gap",
    "params": "--param/--params-csv",
    "tf_frames": "--tf-frames",
    "tf_topics": "--tf-topics",
    "time_source": "--time-source",
    "marker_topic": "--marker-topic",
}


def _bag_error(bag: str, exc: Exception) -> str:
    """One line for a bag that cannot be read: the option it concerns, and the bag."""
    if isinstance(exc, OSError) and exc.strerror:
        message = f"path: cannot read {exc.filename or bag!r}: {exc.strerror}"
    else:
        message = str(exc)
    name, sep, rest = message.partition(": ")
    if sep and name in _FLAGS:
        rest = rest.replace("max_gap=None", "--max-gap none").replace("max_gap =", "--max-gap")
        rest = rest.replace("or rate=None to keep", "or no --rate to keep")
        rest = rest.replace("or leave rate=None to keep", "or no --rate to keep")
        rest = re.sub(r"time_source='(\w+)'", r"--time-source \1", rest)
        message = f"{_FLAGS[name]}: {rest}"
    if bag not in message:
        message += f" (in {bag!r})"
    return message


def _check_output(text: str) -> Path:
    """Return the ``-o`` file: a ``.npz`` name, not a folder, in a folder that takes files.

    A temporary file like the writer's is made and removed, so that an unwritable folder, a
    read-only file system or a name too long is reported before any bag is read.
    """
    output = Path(text)
    if output.suffix != ".npz":
        raise CLIError(f"-o/--output: expected a .npz file name, got {text!r}")
    try:
        if output.is_dir():
            raise CLIError(f"-o/--output: {text!r} is a folder; expected a .npz file name")
        if not output.parent.is_dir():
            raise CLIError(f"-o/--output: no folder {str(output.parent)!r}")
        fd, probe = tempfile.mkstemp(prefix=f".{output.name}.", suffix=".tmp", dir=output.parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise CLIError(f"-o/--output: cannot write {text!r}: {exc.strerror or exc}") from None
    return output


def _write_whole(library: Any, output: Path, text: str) -> None:
    """Save ``library`` to ``output`` whole: ``output`` is replaced in one rename, or unchanged.

    :meth:`~asm.data.DemonstrationLibrary.save` (:func:`asm.save`) writes through
    :func:`asm.atomic.atomic_write`: a failure (a full disk, ...) removes its temporary file
    and leaves a file already at ``output`` as it was; here it becomes one line naming
    ``-o``.
    """
    try:
        library.save(output)
    except OSError as exc:
        raise CLIError(
            f"-o/--output: cannot write {text!r}: {exc.strerror or exc} (nothing written; a "
            "file already there is unchanged)"
        ) from None


def _read_bags(args: argparse.Namespace, params: list[dict[str, float]]) -> Any:
    """Return the library of the bags; an error is a :class:`CLIError` naming option and bag."""
    from asm.data import DemonstrationLibrary
    from asm.rosbag import read_rosbag

    kwargs: dict[str, Any] = {
        "wrench_topic": args.wrench_topic,
        "pose_topic": args.pose_topic,
        "joint_topic": args.joint_topic,
        "rate": args.rate,
        "max_gap": args.max_gap,
        "joint_names": args.joint_names,
        "tf_frames": None if args.tf_frames is None else tuple(args.tf_frames),
        "tf_topics": tuple(args.tf_topics),
        "time_source": args.time_source,
        "marker_topic": args.marker_topic,
    }
    if args.joint_names is not None and args.joint_topic is None:
        raise CLIError("--joint-names: given without --joint-topic")
    demos = []
    for bag, q in zip(args.bags, params, strict=True):
        try:
            demos.append(read_rosbag(bag, params=q, **kwargs))
        except ImportError as exc:  # the optional rosbags package: one line, not a traceback
            raise CLIError(f"import-bag: {exc}") from None
        except (ValueError, OSError) as exc:
            raise CLIError(_bag_error(bag, exc)) from None
        except MemoryError:
            raise CLIError(
                f"BAG: out of memory reading {bag!r} (with --rate, a lower rate needs less)"
            ) from None
    try:
        return DemonstrationLibrary(demos)
    except ValueError as exc:
        raise CLIError(f"BAG: the recordings do not form one library: {exc}") from None


def _cmd_import_bag(args: argparse.Namespace) -> int:
    output = _check_output(args.output)
    params = _params_per_bag(args)
    library = _read_bags(args, params)
    _write_whole(library, output, args.output)
    n, m = len(library), len(args.bags)
    message = f"wrote {output} ({n} recording{'s' * (n != 1)} from {m} bag{'s' * (m != 1)})"
    report_library(args, Path(output), library, message)
    return 0


def _rate(text: str) -> float:
    from asm.rosbag import MAX_RATE

    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and 0.0 < value <= MAX_RATE):
        raise argparse.ArgumentTypeError(f"expected a rate in (0, {MAX_RATE:g}] Hz, got {text!r}")
    return value


def _max_gap(text: str) -> float | None:
    if text.strip().lower() == "none":
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0.0):
        raise argparse.ArgumentTypeError(
            f"expected a positive time in seconds, or 'none' to accept any gap, got {text!r}"
        )
    return value


def _names(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",")]
    if not names or not all(names) or len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(
            f"expected unique comma-separated joint names, e.g. j1,j2,j3, got {text!r}"
        )
    return names


def _topics(text: str) -> list[str]:
    topics = [n.strip() for n in text.split(",")]
    if not 1 <= len(topics) <= 2 or not all(topics):
        raise argparse.ArgumentTypeError(
            f"expected DYNAMIC[,STATIC] topic names, e.g. /tf,/tf_static, got {text!r}"
        )
    return topics


def _add_topic_options(p: argparse.ArgumentParser) -> None:
    """Add the options naming the motion's topic (pose, joints or a /tf lookup)."""
    motion = p.add_mutually_exclusive_group()
    motion.add_argument(
        "--pose-topic",
        default=None,
        help="geometry_msgs/PoseStamped, TransformStamped, PoseWithCovarianceStamped or "
        "nav_msgs/Odometry topic (default: no pose)",
    )
    motion.add_argument(
        "--joint-topic", default=None, help="sensor_msgs/JointState topic (default: none)"
    )
    motion.add_argument(
        "--tf-frames",
        nargs=2,
        default=None,
        metavar=("PARENT", "CHILD"),
        help="the pose of CHILD in PARENT, looked up in /tf and /tf_static (default: none)",
    )
    p.add_argument(
        "--joint-names",
        type=_names,
        default=None,
        metavar="J1,J2,...",
        help="joints to keep, in this column order (with --joint-topic; default: those of the "
        "first message)",
    )
    p.add_argument(
        "--tf-topics",
        type=_topics,
        default=["/tf", "/tf_static"],
        metavar="DYNAMIC[,STATIC]",
        help="topics of the transform tree for --tf-frames (default /tf,/tf_static)",
    )


def _add_time_options(p: argparse.ArgumentParser) -> None:
    """Add the options about message times, trial markers and resampling."""
    p.add_argument(
        "--time-source",
        choices=["auto", "header", "receive"],
        default="auto",
        help="message times: 'auto' (default) header stamps, the bag's receive time on a topic "
        "whose stamps are all 0 or that has no header; 'header' only header stamps; "
        "'receive' the receive time everywhere (kept in the metadata)",
    )
    p.add_argument(
        "--marker-topic",
        default=None,
        help="topic whose messages mark trial starts (times kept in metadata['markers_t']; "
        "default: none)",
    )
    p.add_argument(
        "--rate",
        type=_rate,
        default=None,
        help="resample onto this rate (Hz, at most 1e5; default: onto the wrench stamps)",
    )
    p.add_argument(
        "--max-gap",
        type=_max_gap,
        default=0.1,
        metavar="SECONDS",
        help="largest admissible time between two messages of a topic (s), or 'none' (default 0.1)",
    )


def add_import_bag(sub: Any) -> None:
    """Add the ``import-bag`` sub-command to the ``asm`` parser's sub-parsers ``sub``.

    Parameters
    ----------
    sub : argparse sub-parsers action
        What ``ArgumentParser.add_subparsers`` returned.
    """
    p = sub.add_parser(
        "import-bag",
        help="read ROS 1/ROS 2 bags (one recording each) into a library .npz",
        description="Reads geometry_msgs/WrenchStamped or Wrench (and a pose: PoseStamped, "
        "TransformStamped, nav_msgs/Odometry, PoseWithCovarianceStamped or a /tf lookup; or "
        "sensor_msgs/JointState) from each bag, aligns them on the wrench stamps (or --rate), "
        "and saves the recordings as one DemonstrationLibrary. Needs pip install '.[ros]'.",
    )
    p.add_argument(
        "bags",
        nargs="+",
        metavar="BAG",
        help="bag files (.bag) or ROS 2 bag folders / .db3 / .mcap",
    )
    p.add_argument(
        "--out",
        "-o",
        "--output",
        dest="output",
        required=True,
        help="library file to write (.npz; --out as in every command, -o for short)",
    )
    p.add_argument(
        "--wrench-topic",
        required=True,
        help="geometry_msgs/WrenchStamped topic (or unstamped Wrench, timed by the receive time)",
    )
    _add_topic_options(p)
    _add_time_options(p)
    p.add_argument(
        "--param",
        type=_param,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="task parameter of every bag, e.g. depth=0.13 (m); repeatable",
    )
    p.add_argument(
        "--params-csv",
        default=None,
        help="CSV with a column 'bag' and one column per task parameter, one row per bag "
        "(default: none)",
    )
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.add_argument(
        "--json",
        action="store_true",
        help="print one JSON document on stdout and nothing else: the file written and one "
        "row per recording (samples, duration, task parameters; sim.cli.json_schema.SCHEMAS)",
    )
    p.set_defaults(func=_cmd_import_bag)
