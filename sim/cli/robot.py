"""``asm robot check PATH.xml --tool NAME``, and the robots recorded in a run's manifest.

``asm robot check`` prints what asm found in an arm file (joints, drive, tool frame, home,
reach over the hole, derived gains, Cartesian stiffness) and exits 1 with the reason when the
arm cannot be used. The ``--robot``/``--tool`` options are :mod:`sim.cli.robot_options`.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from sim.cli.robot_options import SHIPPED, add_robot_file_options, describe_file

__all__ = ["add_robot", "check_report", "robots_manifest"]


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
        desc = get_robot(args.path) if args.path in SHIPPED else describe_file(args.path, args)
        rep = check_report(desc)
    except (ValueError, FileNotFoundError, TypeError) as exc:
        print(f"asm robot check: {args.path} cannot be used: {exc}", file=sys.stderr)
        return 1
    out = getattr(args, "stdout", sys.stdout)
    if args.json:
        from sim.cli.json_schema import document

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
