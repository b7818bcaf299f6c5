"""``asm import``: CSV, LeRobot, robomimic and MATLAB recordings into a saved library.

``asm import FILE_OR_FOLDER --format {csv,lerobot,robomimic,mat} --out LIB.npz`` reads the
recordings with the API's readers (:meth:`asm.data.Demonstration.from_csv`,
:meth:`asm.data.DemonstrationLibrary.from_lerobot`, ``from_robomimic``, ``from_mat``) and
saves them as one :class:`~asm.data.DemonstrationLibrary`. The mapping options say where
the data are: ``--wrench KEY``, ``--pose KEY``, ``--joints KEY`` (repeat one to join the
columns of several keys), ``--time KEY`` or ``--rate HZ``, ``--column SRC=DST`` (CSV),
``--unit NAME=UNIT`` (a CSV column's unit, or a quantity's: ``length=mm``), and the task
parameters: ``--param NAME=VALUE`` (every recording), ``--param-from NAME`` (each
recording's own metadata: episode fields, demo attributes, trial fields, a ``.mat``
variable) or ``--params-csv FILE`` (a table with a column ``episode``, ``demo``, ``trial``
(1-based) or ``file`` (a CSV file's name without extension) and one column per parameter).

Errors are one line ``asm import: error: OPTION: ...`` with exit code 2 and no traceback,
naming the option (``FILE_OR_FOLDER``, ``--out``, ``--wrench``, ``--unit``, ...). ``--out``
is checked before anything is read; the library is written whole (``library.save`` writes
through :func:`asm.atomic.atomic_write`): a failure leaves a file already there unchanged.
The LeRobot reader needs the ``lerobot`` extra, robomimic and v7.3 ``.mat`` files the
``hdf5`` extra; without them the error names the extra.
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

__all__ = ["FORMATS", "add_import", "check_output"]

FORMATS = ("csv", "lerobot", "robomimic", "mat")

#: the reader arguments that errors name, and their options here
_FLAGS = {
    "path": "FILE_OR_FOLDER",
    "paths": "FILE_OR_FOLDER",
    "root": "FILE_OR_FOLDER",
    "wrench": "--wrench",
    "pose": "--pose",
    "joints": "--joints",
    "pose, joints": "--pose/--joints",
    "wrench, pose, joints": "--wrench/--pose/--joints",
    "rate": "--rate",
    "time": "--time",
    "t": "--time",
    "t, rate": "--time/--rate",
    "rate, time": "--rate/--time",
    "columns": "--column",
    "units": "--unit",
    "params": "--param-from/--params-csv",
    "episodes": "--episodes",
    "demos": "--demos",
    "filter_key": "--filter-key",
    "demos, filter_key": "--demos/--filter-key",
    "trials": "--trials",
    "channel_names": "--channel-names",
    "channels": "--channels",
    "ignore": "--ignore",
    "quaternion": "--quaternion",
    "max_bytes": "--max-bytes",
}


def _pair(what: str, number: bool = False) -> Any:
    def parse(text: str) -> tuple[str, Any]:
        name, sep, value = text.partition("=")
        name, value = name.strip(), value.strip()
        if number:
            try:
                parsed: Any = float(value)
            except ValueError:
                parsed = math.nan
            ok = math.isfinite(parsed)
        else:
            parsed, ok = value, bool(value)
        if not sep or not name or not ok:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
        return name, parsed

    return parse


def _names(text: str) -> list[str]:
    items = [v.strip() for v in text.split(",")]
    if not items or not all(items):
        raise argparse.ArgumentTypeError(f"expected comma-separated names, got {text!r}")
    return items


def _episodes(text: str) -> list[int]:
    try:
        values = [int(v) for v in text.split(",")]
    except ValueError:
        values = [-1]
    if any(v < 0 for v in values):
        raise argparse.ArgumentTypeError(
            f"expected comma-separated episode indices (integers >= 0), got {text!r}"
        )
    return values


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive sample rate in Hz, got {text!r}")
    return value


def _bytes(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive number of bytes, got {text!r}")
    return value


def _message(exc: BaseException, source: str) -> str:
    """One line for a reader's error: the option it concerns, and the file."""
    if isinstance(exc, OSError) and exc.strerror:
        message = f"FILE_OR_FOLDER: cannot read {exc.filename or source!r}: {exc.strerror}"
    else:
        message = str(exc)
    name, sep, rest = message.partition(": ")
    key = re.sub(r"\[.*$", "", name)
    if sep and key in _FLAGS:
        message = f"{_FLAGS[key]}: {rest}" if name == key else f"{_FLAGS[key]} ({name}): {rest}"
    elif not message.startswith(("FILE_OR_FOLDER", "--")):
        message = f"FILE_OR_FOLDER: {message}"
    if source not in message:
        message += f" (in {source!r})"
    return " ".join(message.split("\n"))


def check_output(text: str) -> Path:
    """Return the ``--out`` file: a ``.npz`` name in a folder where a file can be created."""
    out = Path(text)
    if out.suffix != ".npz":
        raise CLIError(f"--out: expected a .npz file name, got {text!r}")
    try:
        if out.is_dir():
            raise CLIError(f"--out: {text!r} is a folder; expected a .npz file name")
        if not out.parent.is_dir():
            raise CLIError(f"--out: no folder {str(out.parent)!r}")
        fd, probe = tempfile.mkstemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise CLIError(f"--out: cannot write {text!r}: {exc.strerror or exc}") from None
    return out


def _params_table(path: str, column: str) -> dict[str, dict[str, float]]:
    """``--params-csv``: id (the ``column``'s text) -> {name: value}."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.DictReader(fh))
    except OSError as exc:
        raise CLIError(f"--params-csv: cannot read {path!r}: {exc.strerror or exc}") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise CLIError(f"--params-csv: {path!r} is not a UTF-8 CSV file: {exc}") from None
    out: dict[str, dict[str, float]] = {}
    for i, row in enumerate(rows, start=2):
        if column not in row or not row[column]:
            raise CLIError(
                f"--params-csv: {path!r} line {i}: expected a column {column!r} naming the "
                f"recording, got columns {list(row)}"
            )
        ident = row[column].strip()
        if ident in out:
            raise CLIError(f"--params-csv: {path!r}: two rows with {column}={ident!r}")
        values = {}
        for key, text in row.items():
            if key == column:
                continue
            try:
                values[key] = float(text)
            except (TypeError, ValueError):
                values[key] = math.nan
            if key is None or not math.isfinite(values[key]):
                raise CLIError(
                    f"--params-csv: {path!r} line {i}: {key}={text!r} is not a finite number"
                )
        out[ident] = values
    return out


def _params(args: argparse.Namespace) -> Any:
    """Return ``params=`` names (``--param-from``); refuse two ways of giving parameters."""
    given = sum(bool(x) for x in (args.param, args.param_from, args.params_csv))
    if given > 1:
        raise CLIError("--param/--param-from/--params-csv: give one way of naming the parameters")
    if args.param_from:
        return list(args.param_from)
    return None


def _common(args: argparse.Namespace) -> dict[str, Any]:
    kw: dict[str, Any] = {}
    for role in ("wrench", "pose", "joints"):
        keys = getattr(args, role)
        if keys:
            kw[role] = keys[0] if len(keys) == 1 else list(keys)
    if args.quaternion != "wxyz":
        kw["quaternion"] = args.quaternion
    if args.unit:
        kw["units"] = dict(args.unit)
    if args.channel_names:
        kw["channel_names"] = args.channel_names
    if args.max_bytes is not None:
        kw["max_bytes"] = args.max_bytes
    return kw


def _only(args: argparse.Namespace, allowed: set[str]) -> None:
    flags = {
        "column": "--column",
        "ignore": "--ignore",
        "channels": "--channels",
        "episodes": "--episodes",
        "demos": "--demos",
        "filter_key": "--filter-key",
        "trials": "--trials",
    }
    for dest, flag in flags.items():
        if getattr(args, dest) and dest not in allowed:
            raise CLIError(f"{flag}: not an option of --format {args.format}")


def _read(args: argparse.Namespace) -> Any:
    """Read the input; ``--param`` values are given to every recording read."""
    from asm.data import DemonstrationLibrary

    library = _read_input(args)
    if args.param and args.format != "csv":
        common = dict(args.param)
        library = DemonstrationLibrary([d.replace(params={**d.params, **common}) for d in library])
    return library


def _read_input(args: argparse.Namespace) -> Any:
    from asm.data import Demonstration, DemonstrationLibrary

    src = args.source
    fmt = args.format
    kw = _common(args)
    table_column = {"csv": "file", "lerobot": "episode", "robomimic": "demo", "mat": "trial"}
    table = _params_table(args.params_csv, table_column[fmt]) if args.params_csv else None
    params = _params(args)
    common = dict(args.param) if args.param else None
    if fmt == "csv":
        _only(args, {"column", "ignore", "channels"})
        if "pose" in kw or "joints" in kw or "wrench" in kw or args.quaternion != "wxyz":
            raise CLIError(
                "--wrench/--pose/--joints/--quaternion: a CSV file names its columns; map them "
                "with --column SRC=DST (e.g. --column force_x=Fx)"
            )
        if args.param_from:
            raise CLIError("--param-from: a CSV file has no per-recording metadata; use --param")
        csv_kw: dict[str, Any] = {
            "columns": dict(args.column) if args.column else None,
            "time": args.time,
            "rate": args.rate,
            "units": kw.get("units"),
            "channels": args.channels,
            "ignore": args.ignore or (),
        }
        if args.channel_names:
            raise CLIError("--channel-names: a CSV file's columns name its channels")
        if "max_bytes" in kw:
            csv_kw["max_bytes"] = kw["max_bytes"]
        if Path(src).is_dir():
            files = sorted(Path(src).glob("*.csv"))
            per = None
            if table is not None:
                per = {f.stem: _row(table, f.stem, "file") for f in files}
            elif common is not None:
                per = [dict(common) for _ in files]
            return DemonstrationLibrary.from_csv(src, params=per, **csv_kw)
        p = _row(table, Path(src).stem, "file") if table is not None else common
        return DemonstrationLibrary([Demonstration.from_csv(src, params=p, **csv_kw)])
    if args.column or args.ignore or args.channels:
        raise CLIError("--column/--ignore/--channels: options of --format csv only")
    if fmt == "lerobot":
        _only(args, {"episodes"})
        if args.rate is not None:
            raise CLIError("--rate: a LeRobot dataset has its fps; use --time none for fps")
        if "wrench" not in kw:
            raise CLIError("--wrench: required (the feature of the wrench)")
        time = "timestamp" if args.time is None else (None if args.time == "none" else args.time)
        lib_kw = {"episodes": args.episodes, "time": time}
        return DemonstrationLibrary.from_lerobot(
            src, params=_table_or(params, table, int), **lib_kw, **kw
        )
    if fmt == "robomimic":
        _only(args, {"demos", "filter_key"})
        if "wrench" not in kw:
            raise CLIError("--wrench: required (the dataset of the wrench, e.g. obs/ft)")
        return DemonstrationLibrary.from_robomimic(
            src,
            params=_table_or(params, table, str),
            demos=args.demos,
            filter_key=args.filter_key,
            rate=args.rate,
            time=args.time,
            **kw,
        )
    _only(args, {"trials"})
    if args.trials:
        return DemonstrationLibrary.from_mat(
            src,
            trials=args.trials,
            t=args.time,
            rate=args.rate,
            params=_table_or(params, table, lambda s: int(s) - 1),
            **kw,
        )
    if table is not None:
        raise CLIError("--params-csv: for --format mat without --trials, use --param/--param-from")
    return DemonstrationLibrary(
        [Demonstration.from_mat(src, t=args.time, rate=args.rate, params=params, **kw)]
    )


def _row(table: dict[str, dict[str, float]], ident: str, column: str) -> dict[str, float]:
    if ident not in table:
        raise CLIError(f"--params-csv: no row with {column}={ident!r}")
    return table[ident]


def _table_or(params: Any, table: Any, key: Any) -> Any:
    """``params=`` for a library reader: names, or a table keyed by record id."""
    if params is not None:
        return params
    if table is not None:
        try:
            return {key(k): v for k, v in table.items()}
        except ValueError:
            raise CLIError(
                f"--params-csv: the ids {list(table)[:5]} are not of the right kind (episode "
                f"indices, demo names or 1-based trial numbers)"
            ) from None
    return None


def _cmd_import(args: argparse.Namespace) -> int:
    out = check_output(args.out)
    src = args.source
    if not Path(src).exists():
        raise CLIError(f"FILE_OR_FOLDER: no such file or folder {src!r}")
    try:
        library = _read(args)
    except CLIError:
        raise
    except ImportError as exc:
        raise CLIError(f"--format {args.format}: {exc}") from None
    except (ValueError, TypeError, OSError) as exc:
        raise CLIError(_message(exc, src)) from None
    except MemoryError:
        raise CLIError(f"FILE_OR_FOLDER: out of memory reading {src!r}") from None
    try:
        library.save(out)
    except OSError as exc:
        raise CLIError(
            f"--out: cannot write {args.out!r}: {exc.strerror or exc} (nothing written; a file "
            "already there is unchanged)"
        ) from None
    n = len(library)
    message = f"wrote {out} ({n} recording{'s' if n != 1 else ''} from {src}, {args.format})"
    report_library(args, Path(out), library, message)
    return 0


def _add_key_options(p: argparse.ArgumentParser) -> None:
    """Add the mapping of the input's keys: roles, time, rate, columns, units, parameters."""
    for role, what in (
        ("wrench", "the wrench [Fx..Mz] (N, N·m) or 3 forces"),
        ("pose", "the pose [x, y, z, qw, qx, qy, qz] (m)"),
        ("joints", "the joint angles (rad)"),
    ):
        p.add_argument(
            f"--{role}",
            action="append",
            default=[],
            metavar="KEY",
            help=f"feature / dataset / variable holding {what}; repeat to join several",
        )
    p.add_argument(
        "--time",
        default=None,
        metavar="KEY",
        help="time stamps: a CSV column, a LeRobot feature (default timestamp; 'none' for "
        "frame_index / fps), a robomimic dataset, a .mat variable",
    )
    p.add_argument(
        "--rate",
        type=_positive,
        default=None,
        metavar="HZ",
        help="fixed sample rate (Hz; default: times from --time)",
    )
    p.add_argument(
        "--column",
        type=_pair("SRC=DST (a CSV column's name -> asm's)"),
        action="append",
        default=[],
        metavar="SRC=DST",
        help="CSV: rename a column to asm's name, e.g. force_x=Fx; repeatable",
    )
    p.add_argument(
        "--unit",
        type=_pair("NAME=UNIT (e.g. time_ms=ms, length=mm)"),
        action="append",
        default=[],
        metavar="NAME=UNIT",
        help="a unit the input holds, converted to SI: CSV column=unit, else quantity=unit "
        "(time, length, angle, force, torque); repeatable; never guessed",
    )
    p.add_argument(
        "--param",
        type=_pair("NAME=VALUE with a finite number", number=True),
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="task parameter of every recording, e.g. depth=0.13; repeatable",
    )
    p.add_argument(
        "--param-from",
        action="append",
        default=[],
        metavar="NAME",
        help="task parameter read from each recording's metadata (episode field, demo "
        "attribute, trial field, .mat variable); repeatable",
    )
    p.add_argument(
        "--params-csv",
        default=None,
        metavar="FILE",
        help="CSV table of task parameters: a column episode / demo / trial (1-based) / file, "
        "and one column per parameter (default: none)",
    )


def _add_reader_options(p: argparse.ArgumentParser) -> None:
    """Add the options of one reader or another (quaternion order, selections, limits)."""
    p.add_argument(
        "--quaternion",
        choices=("wxyz", "xyzw", "rpy"),
        default="wxyz",
        help="order of the input's quaternion components, or 'rpy': a 6-column pose of x, y, "
        "z, roll, pitch, yaw (extrinsic x-y-z, as in ROS) (default: wxyz)",
    )
    p.add_argument(
        "--channel-names",
        type=_names,
        default=None,
        metavar="A,B,...",
        help="names of the wrench channels (default Fx,Fy,Fz,Mx,My,Mz)",
    )
    p.add_argument(
        "--channels",
        type=_names,
        default=None,
        help="CSV: extra sensor columns (default: none)",
    )
    p.add_argument(
        "--ignore", type=_names, default=None, help="CSV: columns to skip (default: none)"
    )
    p.add_argument(
        "--episodes",
        type=_episodes,
        default=None,
        help="LeRobot: episode indices (default: every episode)",
    )
    p.add_argument(
        "--demos", type=_names, default=None, help="robomimic: demo names (default: every demo)"
    )
    p.add_argument(
        "--filter-key",
        default=None,
        help="robomimic: a split under mask/ (default: none, every demo)",
    )
    p.add_argument(
        "--trials",
        default=None,
        metavar="NAME",
        help=".mat: struct or cell array of trials (default: the file is one recording)",
    )
    p.add_argument(
        "--max-bytes",
        type=_bytes,
        default=None,
        help="largest input read (bytes; default asm.persistence.MAX_ARCHIVE_BYTES, 512 MiB)",
    )


def add_import(subparsers: Any) -> None:
    """Add the ``import`` sub-command to the ``asm`` parser's sub-parsers.

    Parameters
    ----------
    subparsers : argparse sub-parsers action
        What ``ArgumentParser.add_subparsers`` returned.
    """
    p = subparsers.add_parser(
        "import",
        help="read CSV, LeRobot, robomimic or MATLAB recordings into a library .npz",
        description="Reads recordings written by other tools through a mapping of their "
        "keys (--wrench, --pose, --joints, --time/--rate, --column, --unit) and saves them as "
        "one DemonstrationLibrary. LeRobot needs pip install '.[lerobot]'; robomimic and "
        "MATLAB v7.3 need '.[hdf5]'.",
    )
    p.add_argument(
        "source",
        metavar="FILE_OR_FOLDER",
        help="a CSV file or folder of CSV files, a LeRobot dataset folder, a robomimic .hdf5, "
        "a .mat file",
    )
    p.add_argument("--format", required=True, choices=FORMATS, help="the input's format")
    p.add_argument("--out", "-o", required=True, help="library file to write (.npz)")
    _add_key_options(p)
    _add_reader_options(p)
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.add_argument(
        "--json",
        action="store_true",
        help="print one JSON document on stdout and nothing else: the file written and one "
        "row per recording (samples, duration, task parameters; sim.cli.json_schema.SCHEMAS)",
    )
    p.set_defaults(func=_cmd_import)
