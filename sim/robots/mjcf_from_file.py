"""`RobotDescription.from_mjcf`: a description of an arm file, checked end to end.

The file is read by :func:`sim.robots.mjcf_arm.describe_mjcf`; this module fills in what the
file does not say (speed limits, servo gains of torque-driven arms, the hole's place below
the tool at the home pose) and checks that the arm can do the task: the IK must put the peg
tip above the hole, pointing down, from the home pose.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from asm.checks import check_scalar
from sim.robots.mjcf_arm import (
    DEFAULT_MAX_SPEED,
    TOOL_LENGTH,
    describe_mjcf,
    load_spec,
    servo_gains,
)

__all__ = ["OVERRIDES", "describe_from_mjcf"]

#: the fields ``from_mjcf`` accepts as overrides
OVERRIDES = (
    "name",
    "max_speed",
    "max_torque",
    "hole_entry",
    "drive",
    "servo_kp",
    "servo_kv",
    "protective_force",
    "protective_torque",
    "material",
    "recording",
    "admittance",
)


def _per_joint(value: Any, n: int, name: str, unit: str) -> np.ndarray:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name}: expected {n} positive finite values ({unit}), got {value!r}")
    return arr


def _servo(info: dict, path: Path, drive: str, ov: dict):
    n = len(info["joint_names"])
    if "servo_kp" in ov or "servo_kv" in ov:
        kp = _per_joint(ov.get("servo_kp"), n, "servo_kp", "N·m/rad")
        kv = _per_joint(ov.get("servo_kv"), n, "servo_kv", "N·m·s/rad")
    elif drive == "position":
        kp = np.array([a["kp"] for a in info["actuation"]], dtype=float)
        kv = np.array([a["kv"] for a in info["actuation"]], dtype=float)
        kv = np.where(np.isfinite(kv) & (kv > 0), kv, 0.0)
    else:
        kp, kv = servo_gains(load_spec(path).compile(), info["home"], n)
    return tuple(float(v) for v in kp), tuple(float(v) for v in kv)


def describe_from_mjcf(cls, path, tool, joints, home, control_rate, overrides: dict):
    """Build the description (see :meth:`RobotDescription.from_mjcf`) and the asked hole entry.

    Returns
    -------
    desc : RobotDescription
        With ``hole_entry`` still zero: :meth:`RobotDescription.from_mjcf` places the hole
        (below the tool at the home pose, or at the returned entry) and checks the reach.
    hole_entry : ndarray of shape (3,) or None
    """
    unknown = sorted(set(overrides) - set(OVERRIDES))
    if unknown:
        raise TypeError(f"from_mjcf: unknown override {unknown[0]!r}; expected one of {OVERRIDES}")
    path = Path(path).resolve() if isinstance(path, (str, Path)) else path
    if not isinstance(path, Path):
        raise TypeError(f"path: expected the path of an MJCF file, got {path!r}")
    info = describe_mjcf(path, tool, joints, home)
    n = len(info["joint_names"])
    rate = check_scalar(control_rate, "control_rate", high=1000.0)
    drive = overrides.get("drive", info["drive"])
    if drive not in ("position", "servo"):
        raise ValueError(f"drive: expected 'position' or 'servo', got {drive!r}")
    if drive == "position" and info["drive"] != "position":
        kinds = [a["kind"] for a in info["actuation"]]
        raise ValueError(
            f"drive: 'position' needs a position actuator on every arm joint; the file has {kinds}"
        )
    torque = np.asarray(overrides.get("max_torque", info["max_torque"]), dtype=float)
    torque = np.broadcast_to(torque, (n,)).copy()
    missing = [info["joint_names"][i] for i in np.flatnonzero(~np.isfinite(torque))]
    if missing:
        raise ValueError(
            f"max_torque: the file gives no torque limit for {missing} (no forcerange, "
            "actfrcrange or limited motor); pass max_torque= (N·m, one per joint)"
        )
    speed = _per_joint(overrides.get("max_speed", DEFAULT_MAX_SPEED), n, "max_speed", "rad/s")
    kp, kv = _servo(info, path, drive, overrides)
    lag = max((v / p for p, v in zip(kp, kv, strict=True) if p > 0), default=0.0)
    fields = {
        "name": str(overrides.get("name", path.stem)),
        "model_file": str(path),
        "joint_names": info["joint_names"],
        "lower": info["lower"],
        "upper": info["upper"],
        "max_speed": speed,
        "max_torque": _per_joint(torque, n, "max_torque", "N·m"),
        "hole_entry": np.zeros(3),
        "flange_site": "ft_sensor",
        "control_rate": float(rate),
        "peg_length": TOOL_LENGTH,
        "tool": str(tool),
        "tool_kind": info["tool_kind"],
        "home_q": tuple(float(v) for v in info["home"]),
        "drive": drive,
        "servo_kp": kp,
        "servo_kv": kv,
        "servo_lag": float(lag),
    }
    for key in ("protective_force", "protective_torque", "material", "recording", "admittance"):
        if key in overrides:
            fields[key] = overrides[key]
    hole = overrides.get("hole_entry")
    if hole is not None:
        hole = np.asarray(hole, dtype=float)
        if hole.shape != (3,) or not np.all(np.isfinite(hole)):
            raise ValueError(f"hole_entry: expected 3 finite coordinates (m), got {hole!r}")
    return cls(**fields), hole
