"""``asm split``: cut long logs into trials and save them as one library.

One long recording (a ``Demonstration`` ``.npz``, e.g. from ``asm import-bag`` of a bag with
several trials, or ``asm import``) or every recording of a library ``.npz`` is cut by contact
(onset *and* release, robust to acceleration transients: the filtered force magnitude with a
hysteresis and minimum durations, :func:`asm.preprocessing.contact_intervals`), by time
windows, or by a marker channel (:func:`asm.preprocessing.split_trials`), and the trials are
saved as one ``DemonstrationLibrary`` (:func:`asm.preprocessing.library_from_log`). Each
trial's ``metadata["preprocessing"]`` says where it was cut.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from asm.preprocessing import DEFAULT_MIN_CONTACT_S, DEFAULT_MIN_GAP_S
from sim.cli.import_files import check_output
from sim.cli.options import CLIError
from sim.cli.output import report_library

__all__ = ["add_split"]


def _windows(text: str) -> list[tuple[float, float]]:
    """Parse ``START:STOP,START:STOP,...`` (s)."""
    out = []
    for part in text.split(","):
        start, sep, stop = part.partition(":")
        try:
            if not sep:
                raise ValueError
            out.append((float(start), float(stop)))
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected START:STOP pairs in seconds, comma-separated, got {part!r}"
            ) from None
    return out


def _params(text: str) -> tuple[str, list[float]]:
    """Parse ``NAME=V1,V2,...``: one value of the task parameter per trial."""
    name, sep, values = text.partition("=")
    try:
        if not (sep and name.strip()):
            raise ValueError
        return name.strip(), [float(v) for v in values.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected NAME=V1,V2,... (one value per trial), got {text!r}"
        ) from None


def _load(path: str) -> list[Any]:
    """Return the recordings of ``path``: one ``Demonstration`` or a library's."""
    from asm import persistence
    from asm.data import Demonstration, DemonstrationLibrary

    try:
        obj = persistence.load(path)
    except (ValueError, OSError) as exc:
        raise CLIError(f"LOG: {exc}") from None
    if isinstance(obj, DemonstrationLibrary):
        return list(obj)
    if isinstance(obj, Demonstration):
        return [obj]
    raise CLIError(f"LOG: {path!r} holds a {type(obj).__name__}; expected a recording or a library")


def _how(args: argparse.Namespace) -> dict[str, Any]:
    """Return the ``split_trials`` keywords of the parsed options."""
    given = [k for k in ("contact", "windows", "marker") if getattr(args, k) is not None]
    if len(given) != 1:
        raise CLIError(
            "--contact, --windows, --marker: give exactly one way to cut, got "
            + (", ".join(f"--{k}" for k in given) or "none")
        )
    value = getattr(args, given[0])
    if given[0] == "marker" and value.isdigit():
        value = int(value)  # a channel index
    kw: dict[str, Any] = {given[0]: value}
    if args.contact is not None:
        kw.update(
            release=args.release,
            min_contact_s=args.min_contact,
            min_gap_s=args.min_gap,
            keep_before_s=args.keep_before,
            keep_after_s=args.keep_after,
        )
    elif any(
        v != d
        for v, d in (
            (args.release, None),
            (args.min_contact, _DEFAULT_MIN_CONTACT),
            (args.min_gap, _DEFAULT_MIN_GAP),
            (args.keep_before, 0.0),
            (args.keep_after, 0.0),
        )
    ):
        raise CLIError(
            "--release, --min-contact, --min-gap, --keep-before, --keep-after: only with --contact"
        )
    if args.params is not None:
        name, values = args.params
        kw["params"] = [{name: v} for v in values]
    return kw


def _cmd_split(args: argparse.Namespace) -> int:
    from asm.preprocessing import library_from_log

    out = check_output(args.out)
    if not Path(args.log).is_file():
        raise CLIError(f"LOG: no such file {args.log!r}")
    logs = _load(args.log)
    kw = _how(args)
    try:
        library = library_from_log(logs, **kw)
    except ValueError as exc:
        message = str(exc)
        name, sep, rest = message.partition(": ")
        flag = {
            "windows": "--windows",
            "marker": "--marker",
            "contact": "--contact",
            "params": "--params",
        }
        key = name.split("[")[0] if sep else ""
        raise CLIError(f"{flag[key]}: {rest}" if key in flag else f"LOG: {message}") from None
    try:
        library.save(out)
    except OSError as exc:
        raise CLIError(f"--out: cannot write {args.out!r}: {exc.strerror or exc}") from None
    n = len(library)
    how = next(k for k in ("contact", "windows", "marker") if k in kw)
    message = f"wrote {out} ({n} trial{'s' if n != 1 else ''} of {args.log}, cut by {how})"
    report_library(args, Path(out), library, message)
    return 0


#: the contact detector's defaults (:mod:`asm.preprocessing`)
_DEFAULT_MIN_CONTACT = DEFAULT_MIN_CONTACT_S
_DEFAULT_MIN_GAP = DEFAULT_MIN_GAP_S


def add_split(subparsers: Any) -> None:
    """Add the ``split`` sub-command to the ``asm`` parser's sub-parsers.

    Parameters
    ----------
    subparsers : argparse sub-parsers action
        What ``ArgumentParser.add_subparsers`` returned.
    """
    p = subparsers.add_parser(
        "split",
        help="cut long logs into trials (by contact, time windows or a marker) into a library",
        description="Cuts a recording .npz (or every recording of a library .npz) into trials "
        "and saves them as one library: by contact (the filtered force magnitude above "
        "--contact N, held for --min-contact s, released below --release N: onset and "
        "release, robust to acceleration transients), by --windows, or by a --marker channel "
        "(asm.preprocessing.split_trials).",
    )
    p.add_argument("log", metavar="LOG", help="a recording or library .npz saved by asm")
    p.add_argument("--out", "-o", required=True, help="library file to write (.npz)")
    p.add_argument(
        "--contact",
        type=float,
        help="cut by contact: onset threshold of the filtered force magnitude (N; default none)",
    )
    p.add_argument(
        "--release",
        type=float,
        help="release threshold (N; default half of --contact)",
    )
    p.add_argument(
        "--min-contact",
        type=float,
        default=_DEFAULT_MIN_CONTACT,
        help=f"shortest contact kept (s; default {DEFAULT_MIN_CONTACT_S:g})",
    )
    p.add_argument(
        "--min-gap",
        type=float,
        default=_DEFAULT_MIN_GAP,
        help=f"shortest gap between two contacts (s; default {DEFAULT_MIN_GAP_S:g})",
    )
    p.add_argument(
        "--keep-before", type=float, default=0.0, help="seconds kept before an onset (default 0)"
    )
    p.add_argument(
        "--keep-after", type=float, default=0.0, help="seconds kept after a release (default 0)"
    )
    p.add_argument(
        "--windows",
        type=_windows,
        help="cut by time: START:STOP,... in the log's seconds (default none)",
    )
    p.add_argument(
        "--marker",
        help="cut by a channel (name or index) holding a trial label per sample (default none)",
    )
    p.add_argument(
        "--params",
        type=_params,
        help="task parameter of the trials, NAME=V1,V2,... one value per trial (default none)",
    )
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    p.add_argument(
        "--json",
        action="store_true",
        help="print one JSON document on stdout and nothing else: the file written and one "
        "row per trial (sim.cli.json_schema.SCHEMAS)",
    )
    p.set_defaults(func=_cmd_split)
