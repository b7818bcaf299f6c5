"""Your own robot on the command line: ``--robot PATH.xml --tool NAME`` and ``asm robot check``.

``--robot`` takes a shipped arm's name (``lwr4``, ``ur5``) or the path of an MJCF file
(anything ending in ``.xml``); a file needs ``--tool`` (the site or body at its flange) and
takes ``--home`` (a keyframe name) and ``--control-rate`` (Hz). :func:`resolve_robots` turns
them into descriptions (:meth:`sim.robots.arms.RobotDescription.from_mjcf`), passed by value
to the experiment's workers. ``asm robot check PATH.xml --tool NAME`` prints what asm found
in the file and exits non-zero with the reason when the arm cannot be used.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

__all__ = [
    "SHIPPED",
    "add_robot",
    "add_robot_file_options",
    "check_report",
    "resolve_robots",
    "robot_list",
    "robots_manifest",
]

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


def _describe(path: str, args: argparse.Namespace):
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
    return [n if n in SHIPPED else _describe(n, args) for n in names]


def robots_manifest(robots) -> list[dict[str, Any]]:
    """Each robot's description and derived gains, as recorded in ``manifest.json``."""
    from sim.robots.arms import get_robot
    from sim.robots.gains import admittance_gains, cartesian_report

    out = []
    for robot in dict.fromkeys(robots):
        desc = get_robot(robot)
        gains = admittance_gains(desc)
        entry = desc.summary()
        entry["admittance"] = {k: v for k, v in gains.items() if k != "integral_gain"}
        entry["admittance"]["integral_gain"] = list(gains["integral_gain"])
        entry["cartesian"] = cartesian_report(desc)
        out.append(entry)
    return out


def check_report(desc) -> dict[str, Any]:
    """Return what ``asm robot check`` prints: joints, drive, tool, home, reach, gains."""
    from sim.robots.arms import preinsertion_configuration

    entry = robots_manifest([desc])[0]
    entry["actuation"] = desc.drive
    entry["preinsertion_rad"] = [round(float(v), 6) for v in preinsertion_configuration(desc)]
    entry["limits_rad"] = [
        [float(lo), float(hi)] for lo, hi in zip(desc.lower, desc.upper, strict=True)
    ]
    entry["max_torque_Nm"] = [float(v) for v in desc.max_torque]
    return entry


_DRIVES = {
    "position": "its own position actuators",
    "servo": "asm's joint servo (the file has torque motors or no actuators)",
}


def _text(rep: dict[str, Any]) -> str:
    adm, cart = rep["admittance"], rep["cartesian"]
    rule, over = adm["rule"], adm["overrides"]
    lines = [
        f"robot {rep['name']}: {rep['model_file']}",
        f"  joints ({len(rep['joint_names'])}, base to tool): {', '.join(rep['joint_names'])}",
        f"  driven by: {_DRIVES[rep['drive']]}",
        f"  servo kp (N·m/rad): {_nums(rep.get('servo_kp_Nm_per_rad'))}",
        f"  servo kv (N·m·s/rad): {_nums(rep.get('servo_kv_Nms_per_rad'))}",
        f"  torque limits (N·m): {_nums(rep['max_torque_Nm'])}",
        f"  tool frame: {rep['tool']}   control rate: {rep['control_rate_Hz']:g} Hz",
        f"  home (rad): {_nums(rep['home_rad'])}",
        f"  hole entry (m): {_nums(rep['hole_entry_m'])}; reached with q (rad): "
        f"{_nums(rep['preinsertion_rad'])}",
        f"  Cartesian stiffness of the servo at the tool (N/m, x y z): "
        f"{_nums(cart['stiffness_N_per_m'], '.3g')}",
        f"  effective mass at the tool (kg, x y z): {_nums(cart['effective_mass_kg'], '.3g')}",
        f"  admittance: K {adm['stiffness']:g} N/m, D {adm['damping']:g} N·s/m, "
        f"K_rot {adm['rot_stiffness']:g} N·m/rad, D_rot {adm['rot_damping']:g} N·m·s/rad "
        f"(rule: D {rule['damping']:g}, D_rot {rule['rot_damping']:g}"
        + (
            f"; overrides {', '.join(k for k in over if k != 'reason')}: {over.get('reason', '')}"
            if over
            else ""
        )
        + f"), alpha_s {adm['alpha_s']:g} 1/N²",
    ]
    return "\n".join(lines)


def _nums(values, fmt: str = ".4g") -> str:
    if values is None:
        return "-"
    return " ".join(format(float(v), fmt) for v in values)


def _cmd_robot_check(args: argparse.Namespace) -> int:
    from sim.robots.arms import get_robot

    try:
        desc = get_robot(args.path) if args.path in SHIPPED else _describe(args.path, args)
        rep = check_report(desc)
    except (ValueError, FileNotFoundError, TypeError) as exc:
        print(f"asm robot check: {args.path} cannot be used: {exc}", file=sys.stderr)
        return 1
    out = getattr(args, "stdout", sys.stdout)
    if args.json:
        from sim.cli_json import document

        doc = document("robot", {"robot": [rep]}, [], None)
        out.write(json.dumps(doc, indent=1, allow_nan=False) + "\n")
    elif not args.quiet:
        out.write(_text(rep) + "\nusable: yes\n")
    return 0


def add_robot(sub: Any) -> None:
    """Add ``asm robot check PATH.xml --tool NAME``."""
    p = sub.add_parser(
        "robot",
        help="check an arm file of your own (asm robot check PATH.xml --tool NAME)",
        description="What asm reads from an arm's MJCF file.",
    )
    verbs = p.add_subparsers(dest="verb", required=True, metavar="VERB")
    chk = verbs.add_parser(
        "check",
        help="print the joints, drive, tool frame, home, reach over the hole, derived gains "
        "and Cartesian stiffness; exit 1 with the reason if the arm cannot be used",
    )
    chk.add_argument("path", help="an MJCF file (or a shipped arm's name: lwr4, ur5)")
    add_robot_file_options(chk)
    chk.add_argument("--quiet", action="store_true", help="print nothing but errors")
    chk.add_argument("--json", action="store_true", help="print the report as one JSON document")
    chk.set_defaults(func=_cmd_robot_check, out=None)
