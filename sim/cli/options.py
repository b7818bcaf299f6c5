"""Option types and the argument parser of the ``asm`` command line (:mod:`sim.cli`).

Each option type is an argparse ``type=``: the message of its ``ArgumentTypeError`` follows
the option's flag (``--K1: expected a non-negative gain, got -5``), and argparse reports it
before any command runs. Lists are comma-separated everywhere (``--K2 1,0,0``) and may start
with a negative number (``--K2 -1,0``: a value, not a flag).
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Callable, Sequence
from typing import Any

from asm.registry import canonical_name, model_class
from asm.registry import make_model as registry_make_model

__all__ = [
    "SCHEMES",
    "CLIError",
    "DefaultsFormatter",
    "Parser",
    "check_settings",
    "choice_list",
    "count",
    "distance",
    "float_list",
    "gain",
    "gain_list",
    "make_model",
    "model_list",
    "model_name",
    "noise",
    "non_negative_int",
    "number_list",
    "positive_int",
    "scheme_list",
    "show_default",
    "unrecognized",
]


class CLIError(Exception):
    """A user error reported as one line on stderr (exit code 2)."""


def _int(text: str, what: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text}") from None


def positive_int(text: str) -> int:
    """Parse ``--jobs``: a positive integer, or -1 (all cores)."""
    value = _int(text, "a positive integer (or -1)")
    if value < 1 and value != -1:
        raise argparse.ArgumentTypeError(f"expected a positive integer (or -1), got {text}")
    return value


def count(text: str) -> int:
    """Parse a positive count (e.g. ``--runs``)."""
    value = _int(text, "a positive integer")
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text}")
    return value


def non_negative_int(text: str) -> int:
    """Parse a non-negative integer (e.g. ``--seed``, ``--ilc-repetitions``)."""
    value = _int(text, "a non-negative integer")
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer, got {text}")
    return value


def _real(text: str, what: str, ok: Callable[[float], bool]) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text}") from None
    if not (math.isfinite(value) and ok(value)):
        raise argparse.ArgumentTypeError(f"expected {what}, got {text}")
    return value


def gain(text: str) -> float:
    """Parse a finite, non-negative gain (e.g. ``--K1``)."""
    return _real(text, "a non-negative gain", lambda v: v >= 0)


def distance(text: str) -> float:
    """Parse a finite, positive distance in metres (e.g. ``--gain-offset``)."""
    return _real(text, "a positive distance in metres", lambda v: v > 0)


def noise(text: str) -> float:
    """Parse a finite, non-negative standard deviation (e.g. ``--noise``)."""
    return _real(text, "a non-negative standard deviation", lambda v: v >= 0)


def number_list(what: str, ok: Callable[[float], bool] = lambda v: True):
    """Build an option type for comma-separated numbers (``1,0,0``; negatives allowed)."""

    def parse(text: str) -> list[float]:
        items = [v for v in text.replace(" ", "").split(",") if v]
        try:
            values = [float(v) for v in items]
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected comma-separated numbers ({what}), got {text}"
            ) from None
        if not values or not all(math.isfinite(v) and ok(v) for v in values):
            raise argparse.ArgumentTypeError(
                f"expected comma-separated numbers ({what}), got {text}"
            )
        return values

    return parse


float_list = number_list("finite")
gain_list = number_list("non-negative gains", lambda v: v >= 0)


SCHEMES = ("cartesian_admittance", "joint_coupling")


def model_name(text: str) -> str:
    """Parse a sensory model name (aliases resolved to the canonical :mod:`asm.registry` name)."""
    try:
        return canonical_name(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("name: ")) from None


def choice_list(choices: Sequence[str], unique: bool = False) -> Callable[[str], list[str]]:
    """Build an option type for comma-separated names from ``choices`` (``--robot lwr4,ur5``).

    With ``unique`` a name given twice is kept once (the first time, in the given order).
    """

    def parse(text: str) -> list[str]:
        names = [v.strip() for v in text.split(",") if v.strip()]
        bad = [v for v in names if v not in choices]
        if not names or bad:
            raise argparse.ArgumentTypeError(
                f"invalid choice: {(bad or [text])[0]!r} (choose from {', '.join(choices)}; "
                "several comma-separated)"
            )
        return list(dict.fromkeys(names)) if unique else names

    return parse


#: Option type of ``--scheme``: comma-separated execution schemes, each once, in the given order
scheme_list = choice_list(SCHEMES, unique=True)


def model_list(text: str) -> list[str]:
    """Parse comma-separated sensory model names (each resolved by :func:`model_name`)."""
    names = [v.strip() for v in text.split(",") if v.strip()]
    if not names:
        raise argparse.ArgumentTypeError(f"expected comma-separated model names, got {text!r}")
    return [model_name(v) for v in names]


def _parse_value(text: str) -> Any:
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def make_model(name: str, settings: Sequence[str] = ()) -> Any:
    """Build a sensory model by registry name, with ``key=value`` hyper-parameter settings.

    Settings whose key is not a hyper-parameter of this model are skipped (``--set`` applies
    to every selected model that has the key; :func:`check_settings` refuses a key that no
    selected model has).
    """
    try:
        valid = model_class(name)().get_params()
    except ValueError as exc:
        raise CLIError(f"--model: {str(exc).removeprefix('name: ')}") from exc
    updates: dict[str, Any] = {}
    for item in settings:
        key, sep, value = item.partition("=")
        if not sep:
            raise CLIError(f"--set: expected key=value, got {item!r}")
        if key in valid:
            updates[key] = _parse_value(value)
    return registry_make_model(name, **updates)


def check_settings(models: Sequence[Any], settings: Sequence[str]) -> None:
    """Refuse a ``--set`` key that none of the selected models has."""
    for item in settings:
        key = item.partition("=")[0]
        if not any(key in m.get_params() for m in models):
            raise CLIError(f"--set: no selected model has a parameter {key!r}")


#: a comma-separated list of numbers that starts with a minus sign ("-1,0.5", "-2e-3"): a
#: value, not an option flag
_NEGATIVE_NUMBERS = re.compile(
    r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?(,\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)*,?$"
)


def show_default(value: Any) -> str:
    """Word an option's default for its help: a list comma-separated, as it is typed."""
    if isinstance(value, (list, tuple)):
        return ",".join(show_default(v) for v in value) if value else "none"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


class DefaultsFormatter(argparse.HelpFormatter):
    """A help formatter that ends each option's help with its default, unless it names one.

    An option whose help already says ``default`` (e.g. ``default: calibrated``) is left as
    it is; a flag (``--quick``) has no default to show; an option whose default is None
    must say in its own words what happens without it (a test walks every sub-parser).
    """

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        flag = action.nargs == 0
        if (
            flag
            or not action.option_strings
            or action.default in (None, argparse.SUPPRESS)
            or "default" in text.lower()
        ):
            return text
        return f"{text} (default {show_default(action.default).replace('%', '%%')})"


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line naming the flag, exit code 2.

    ``--K1: expected a non-negative gain, got -5`` rather than argparse's ``argument --K1:
    invalid ... value``; a value starting with a minus sign (``--K2 -1,0,0``) is a value.
    Options must be spelled in full (``allow_abbrev=False``: ``--seed`` is never taken as
    ``--seeds``), and every option's help shows its default (:class:`DefaultsFormatter`).
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("allow_abbrev", False)
        kwargs.setdefault("formatter_class", DefaultsFormatter)
        #: the flags of the options that take one value (``--K2``, ``-o``), as added
        self._value_flags: set[str] = set()
        super().__init__(*args, **kwargs)

    def add_argument(self, *args: Any, **kwargs: Any) -> argparse.Action:
        """Add an option as :meth:`argparse.ArgumentParser.add_argument` does, noting its flags.

        Returns
        -------
        argparse.Action
            The option, as argparse returns it.
        """
        action = super().add_argument(*args, **kwargs)
        self._note(action)
        return action

    def add_argument_group(self, *args: Any, **kwargs: Any) -> Any:
        """Add a group of options; the options added to it are noted like the parser's own."""
        return self._noting(super().add_argument_group(*args, **kwargs))

    def add_mutually_exclusive_group(self, **kwargs: Any) -> Any:
        """Add a group of exclusive options, noted like the parser's own."""
        return self._noting(super().add_mutually_exclusive_group(**kwargs))

    def _note(self, action: argparse.Action) -> None:
        if action.option_strings and action.nargs in (None, "?", 1):
            self._value_flags.update(action.option_strings)

    def _noting(self, group: Any) -> Any:
        add = group.add_argument

        def add_argument(*args: Any, **kwargs: Any) -> argparse.Action:
            action = add(*args, **kwargs)
            self._note(action)
            return action

        group.add_argument = add_argument
        return group

    def parse_known_args(  # type: ignore[override]
        self, args: Sequence[str] | None = None, namespace: argparse.Namespace | None = None
    ) -> tuple[argparse.Namespace, list[str]]:
        """Parse as argparse does, a value that starts with a minus sign being a value.

        ``--K2 -1,0,0`` is read as ``--K2=-1,0,0``: argparse alone takes ``-1`` and ``-0.5``
        for values but ``-1,0,0`` or ``-2e-3`` for an unknown flag. A flag that takes no
        value (``--quick -1,0``) is left as it is, and so is everything after ``--``.

        Parameters
        ----------
        args : sequence of str, optional
            The arguments (default ``sys.argv[1:]``).
        namespace : argparse.Namespace, optional
            The namespace to fill (default a new one).

        Returns
        -------
        argparse.Namespace
            The parsed options.
        list of str
            The arguments no option took.
        """
        argv = list(sys.argv[1:] if args is None else args)
        return super().parse_known_args(self._values_joined(argv), namespace)

    def _values_joined(self, argv: list[str]) -> list[str]:
        joined: list[str] = []
        for i, arg in enumerate(argv):
            if arg == "--":
                return joined + argv[i:]
            if joined and joined[-1] in self._value_flags and _NEGATIVE_NUMBERS.match(arg):
                joined[-1] = f"{joined[-1]}={arg}"
            else:
                joined.append(arg)
        return joined

    def error(self, message: str):  # type: ignore[override]
        """Print one line ``PROG: error: --FLAG: message`` on stderr and exit with code 2."""
        message = re.sub(r"^argument ([^:]+): ", r"\1: ", message)
        self.exit(2, f"{self.prog}: error: {message}\n")


def unrecognized(extra: Sequence[str], known: Sequence[str] = ()) -> str:
    """Word the error for arguments no option takes.

    A hint follows when they look like a list typed with spaces, or when an unknown flag
    is the start of a ``known`` option (abbreviations are refused: ``--seed`` for
    ``--seeds`` says ``did you mean --seeds?``).
    """
    message = f"unrecognized arguments: {' '.join(extra)}"
    flags = [a.partition("=")[0] for a in extra if a.startswith("--")]
    longer = [k for f in flags for k in known if k.startswith(f) and k != f]
    if longer:
        message += f" (did you mean {' or '.join(dict.fromkeys(longer))}?)"
    number = re.compile(r"[-+]?[\d.][\d.eE+-]*")
    # a stray number is a list's value typed with spaces; not the value of an unknown option
    stray = [
        a
        for i, a in enumerate(extra)
        if number.fullmatch(a) and not (i and extra[i - 1].startswith("-"))
    ]
    if stray:
        message += " (lists are comma-separated, e.g. --K2 1,0,0)"
    return message
