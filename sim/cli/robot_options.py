"""Options for your own robot on the command line: ``--robot PATH.xml --tool NAME``.

``--robot`` takes a shipped arm's name (``lwr4``, ``ur5``) or the path of an MJCF file
(anything ending in ``.xml``); a file needs ``--tool`` (the site or body at its flange) and
takes ``--home`` (a keyframe name) and ``--control-rate`` (Hz). :func:`resolve_robots` turns
them into descriptions (:meth:`sim.robots.arms.RobotDescription.from_mjcf`), passed by value
to the experiment's workers. The parsers import this module only; ``asm robot check`` is
:mod:`sim.cli.robot`.
"""

from __future__ import annotations

import argparse

__all__ = ["SHIPPED", "add_robot_file_options", "describe_file", "resolve_robots", "robot_list"]

#: the shipped arms' names (written out: the parser does not import the simulation)
SHIPPED = ("lwr4", "ur5")


def robot_list(text: str) -> list[str]:
    """Option type of ``--robot``: comma-separated shipped names or ``.xml`` paths."""
    names = [v.strip() for v in text.split(",") if v.strip()]
    bad = [v for v in names if v not in SHIPPED and not v.lower().endswith(".xml")]
    if not names or bad:
        raise argparse.ArgumentTypeError(
            f"invalid choice: {(bad or [text])[0]!r} (choose from {', '.join(SHIPPED)}, or the "
            "path of an MJCF file ending in .xml with --tool; several comma-separated)"
        )
    return names


def add_robot_file_options(p: argparse.ArgumentParser) -> None:
    """Add ``--tool``, ``--home`` and ``--control-rate`` for ``--robot PATH.xml``."""
    p.add_argument(
        "--tool",
        default=None,
        help="with --robot PATH.xml: the site or body at the arm's flange, its z axis out of "
        "the flange (e.g. the Menagerie's attachment_site); asm attaches its peg there "
        "(default: none; needed with a file)",
    )
    p.add_argument(
        "--home",
        default="home",
        help="with --robot PATH.xml: the keyframe of the home pose, the tool pointing down "
        "(default: home)",
    )
    p.add_argument(
        "--control-rate",
        type=float,
        default=1000.0,
        metavar="HZ",
        help="with --robot PATH.xml: the arm's control rate in Hz, a divisor of 1000 "
        "(default: 1000)",
    )


def describe_file(path: str, args: argparse.Namespace):
    """Describe the arm of ``--robot PATH.xml`` (``--tool``, ``--home``, ``--control-rate``)."""
    from sim.robots.arms import RobotDescription

    if not getattr(args, "tool", None):
        raise ValueError(f"--tool: needed with --robot {path} (the site or body at its flange)")
    return RobotDescription.from_mjcf(
        path, tool=args.tool, home=args.home, control_rate=args.control_rate
    )


def resolve_robots(names: list[str] | None, args: argparse.Namespace) -> list | None:
    """Turn ``--robot`` values into robots: shipped names stay, files become descriptions.

    Raises
    ------
    ValueError
        Naming the option when a file cannot be used (missing tool, unreachable home...).
    """
    if not names:
        return None
    return [n if n in SHIPPED else describe_file(n, args) for n in names]
