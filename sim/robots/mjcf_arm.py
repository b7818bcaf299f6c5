"""Loading an arm somebody else wrote: an MJCF file read, asm's tool attached with MjSpec.

:func:`describe_mjcf` reads what asm needs from an arm file written for other tools (the
MuJoCo Menagerie's, a framework's own): the hinge chain from the base to a named tool frame,
how its joints are driven, their limits and a home pose. :func:`build_arm_spec` makes the
arm asm simulates from that file, in memory (the file is never edited):

- **the drive.** With position actuators on the arm's joints (``<position>``, or
  ``<general>`` with an affine bias ``-kp q - kv q̇``, the Menagerie's habit), their gains
  and force ranges are kept. With torque motors, or no actuator, asm's joint servo replaces
  them: a position servo ``kp = M_ii ω²``, ``kv = 2 ζ ω M_ii`` on each joint, with the
  joint-space inertia ``M_ii`` at the home pose, ``ω = 2π`` :data:`SERVO_BANDWIDTH`,
  ``ζ = 1`` (independent joint control, Siciliano, Sciavicco, Villani and Oriolo 2009,
  *Robotics: Modelling, Planning and Control*, §8.3; the bandwidth is an assumption). The
  actuators are re-created in the arm's joint order and named after the joints; actuator
  names in the file are never assumed.
- **the tool.** A body ``tool`` at the tool frame holds the force/torque sensor site
  ``ft_sensor``, its housing, the peg (geom ``peg``) and the site ``tcp`` at the peg tip,
  the same tool the shipped arms carry (``models/lwr4.xml``).
- **gravity compensation** on the arm's bodies (not on the tool: the sensor weighs it).
- **contacts**: only the peg collides; the arm's own geoms are made visual.
- **the physics step** of the insertion scene, and the shipped files' integrator and cone.

Meshes and other assets resolve relative to the file (MuJoCo's own rule).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "ASM_TOOL_NAMES",
    "DEFAULT_MAX_SPEED",
    "SERVO_BANDWIDTH",
    "TOOL_LENGTH",
    "arm_actuation",
    "build_arm_spec",
    "describe_mjcf",
    "load_spec",
    "refuse_names",
]

#: bandwidth of asm's joint servo (Hz) for arms driven by torque motors (an assumption:
#: below the 1 kHz step's Nyquist rate by a factor of 25, and near the LWR-4 file's servo,
#: kv / kp = 13 ms, i.e. a critically damped ω of 150 rad/s = 24 Hz)
SERVO_BANDWIDTH = 20.0
#: joint speed limit (rad/s) where the file gives none (MJCF has no speed limit): 180°/s,
#: the UR5's (an assumption for other arms; pass ``max_speed=`` to give the datasheet's)
DEFAULT_MAX_SPEED = math.pi
#: flange to peg tip (m) of asm's tool, as on the shipped LWR-4
TOOL_LENGTH = 0.25
#: the names asm adds; a file that already uses one is refused
ASM_TOOL_NAMES = {
    "body": ("tool",),
    "site": ("ft_sensor", "tcp"),
    "geom": ("peg", "ft_body"),
    "sensor": ("ft_force", "ft_torque"),
}
_PHYSICS_DT = 0.001  # the insertion scene's step (sim.insertion.scene.PHYSICS_DT)


def load_spec(path: str | Path) -> mujoco.MjSpec:
    """Read an MJCF file into a :class:`mujoco.MjSpec` (assets relative to the file).

    Raises
    ------
    FileNotFoundError
        If ``path`` is not a file.
    ValueError
        If MuJoCo cannot read or compile it (the message is MuJoCo's, with the path).
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"robot: no MJCF file at {str(p)!r}")
    try:
        spec = mujoco.MjSpec.from_file(str(p.resolve()))
        spec.compile()
    except Exception as exc:  # mujoco raises ValueError with the parser's message
        raise ValueError(f"robot: MuJoCo cannot load {str(p)!r}: {exc}") from None
    return spec


def _tool_frame(m: mujoco.MjModel, tool: str) -> tuple[str, int]:
    """Return ("site" or "body", the body id holding the frame)."""
    if not isinstance(tool, str) or not tool:
        raise TypeError(f"tool: expected the name of a site or body of the arm, got {tool!r}")
    sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, tool)
    if sid >= 0:
        return "site", int(m.site_bodyid[sid])
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, tool)
    if bid > 0:
        return "body", bid
    sites = [m.site(i).name for i in range(m.nsite)]
    bodies = [m.body(i).name for i in range(1, m.nbody)]
    raise ValueError(
        f"tool: no site or body named {tool!r} in the file (sites: {sites}; bodies: {bodies})"
    )


def _chain(m: mujoco.MjModel, body: int) -> list[int]:
    """Joint ids on the path from the world to ``body``, base first."""
    path = []
    while body > 0:
        path.append(body)
        body = int(m.body_parentid[body])
    joints = []
    for b in reversed(path):
        start, n = int(m.body_jntadr[b]), int(m.body_jntnum[b])
        joints.extend(range(start, start + n) if start >= 0 else [])
    return joints


def _arm_joints(m: mujoco.MjModel, tool_body: int, joints) -> list[int]:
    """Return the arm's hinge joints, base to tool: the whole chain, or the named ones checked."""
    chain = _chain(m, tool_body)
    if joints is None:
        kinds = {int(m.jnt_type[j]) for j in chain}
        if kinds - {int(mujoco.mjtJoint.mjJNT_HINGE)}:
            bad = [m.joint(j).name for j in chain if m.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE]
            raise ValueError(
                f"joints: the chain from the base to the tool has joints other than hinges "
                f"({bad}); name the arm's hinge joints with joints="
            )
        ids = chain
    else:
        names = [joints] if isinstance(joints, str) else list(joints)
        ids = []
        for name in names:
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, str(name))
            if jid < 0:
                raise ValueError(f"joints: no joint named {name!r} in the file")
            if m.jnt_type[jid] != mujoco.mjtJoint.mjJNT_HINGE:
                raise ValueError(f"joints: {name!r} is not a hinge joint")
            ids.append(jid)
        pos = [chain.index(j) if j in chain else -1 for j in ids]
        if -1 in pos or pos != sorted(pos) or len(set(ids)) != len(ids):
            raise ValueError(
                f"joints: {names} do not form a chain from the base to the tool "
                f"(the chain is {[m.joint(j).name for j in chain]})"
            )
    if len(ids) < 6:
        raise ValueError(
            f"joints: the arm needs at least 6 hinge joints to hold the peg's pose, the chain "
            f"to the tool has {len(ids)} ({[m.joint(j).name for j in ids]})"
        )
    qadr = [int(m.jnt_qposadr[j]) for j in ids]
    if qadr != list(range(len(ids))):
        raise ValueError(
            "joints: the arm's joints must be the first joints of the file, base to tool "
            f"(their qpos addresses are {qadr})"
        )
    return ids


def arm_actuation(m: mujoco.MjModel, joint_ids: list[int]) -> list[dict[str, Any]]:
    """How each arm joint is driven in the file, found by transmission (not by name).

    Returns
    -------
    list of dict
        One per joint: ``kind`` ("position", "motor" or "none"), ``kp`` (N·m/rad), ``kv``
        (N·m·s/rad), ``torque`` (the largest torque it can apply, N·m, or ``nan``) and
        ``actuator`` (its name in the file, or its index when unnamed).
    """
    out = []
    for j in joint_ids:
        found: dict[str, Any] = {"kind": "none", "kp": math.nan, "kv": math.nan}
        found["torque"] = math.nan
        for a in range(m.nu):
            if m.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT or m.actuator_trnid[a, 0] != j:
                continue
            gain, bias = m.actuator_gainprm[a], m.actuator_biasprm[a]
            gear = float(m.actuator_gear[a, 0])
            fixed = m.actuator_gaintype[a] == mujoco.mjtGain.mjGAIN_FIXED
            affine = m.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_AFFINE
            torque = math.nan
            if m.actuator_forcelimited[a]:
                torque = float(np.max(np.abs(m.actuator_forcerange[a])))
            name = m.actuator(a).name or str(a)
            if fixed and affine and gain[0] > 0 and math.isclose(bias[1], -gain[0]):
                found = {"kind": "position", "kp": float(gain[0] * gear**2)}
                found.update(kv=float(-bias[2] * gear**2), torque=torque, actuator=name)
            elif fixed and m.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_NONE:
                if math.isnan(torque) and m.actuator_ctrllimited[a]:
                    torque = float(np.max(np.abs(m.actuator_ctrlrange[a])) * gain[0] * abs(gear))
                found = {"kind": "motor", "kp": math.nan, "kv": math.nan}
                found.update(torque=torque, actuator=name)
        if math.isnan(found["torque"]) and m.jnt_actfrclimited[j]:
            found["torque"] = float(np.max(np.abs(m.jnt_actfrcrange[j])))
        out.append(found)
    return out


def _keyframe_home(m: mujoco.MjModel, home, joint_ids: list[int]) -> NDArray[np.float64]:
    n = len(joint_ids)
    if home is None or isinstance(home, str):
        key = "home" if home is None else home
        kid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, key)
        if kid < 0:
            keys = [m.key(i).name for i in range(m.nkey)]
            raise ValueError(
                f"home: the file has no keyframe named {key!r} (its keyframes: {keys}); pass "
                f"home=<keyframe name> or {n} joint angles (rad)"
            )
        return np.array([m.key_qpos[kid, m.jnt_qposadr[j]] for j in joint_ids], dtype=float)
    try:
        q = np.asarray(home, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise TypeError(
            f"home: expected a keyframe name or {n} joint angles, got {home!r}"
        ) from exc
    if q.shape != (n,) or not np.all(np.isfinite(q)):
        raise ValueError(f"home: expected {n} finite joint angles (rad), got {home!r}")
    return q


def describe_mjcf(path: str | Path, tool: str, joints=None, home=None) -> dict[str, Any]:
    """Read what asm needs from an arm file: its chain, drive, limits and home pose.

    Parameters
    ----------
    path : str or Path
        The MJCF file.
    tool : str
        The site or body the tool is attached to (its z axis points out of the flange).
    joints : sequence of str, optional
        The arm's hinge joints, base to tool; default: every joint on the chain.
    home : str or array-like of shape (n,), optional
        A keyframe name (default ``"home"``) or joint angles (rad).

    Returns
    -------
    dict
        ``joint_names``, ``lower``, ``upper`` (rad), ``max_torque`` (N·m, ``nan`` where the
        file gives none), ``actuation`` (:func:`arm_actuation`), ``drive`` ("position" when
        every joint has a position actuator, else "servo"), ``tool_kind``, ``home`` (rad).

    Raises
    ------
    ValueError
        Naming what is missing: no such tool frame, joints that do not form a chain, a home
        pose outside the joint limits.
    """
    m = load_spec(path).compile()
    kind, body = _tool_frame(m, tool)
    ids = _arm_joints(m, body, joints)
    names = tuple(m.joint(j).name for j in ids)
    if not all(names):
        raise ValueError(f"joints: every arm joint must have a name, got {list(names)}")
    lim = m.jnt_limited[ids].astype(bool)
    lower = np.where(lim, m.jnt_range[ids, 0], -2.0 * math.pi)
    upper = np.where(lim, m.jnt_range[ids, 1], 2.0 * math.pi)
    q = _keyframe_home(m, home, ids)
    out = np.flatnonzero((q < lower - 1e-9) | (q > upper + 1e-9))
    if out.size:
        i = int(out[0])
        raise ValueError(
            f"home: {names[i]} = {q[i]:.4f} rad is outside its limits "
            f"[{lower[i]:.4f}, {upper[i]:.4f}]"
        )
    act = arm_actuation(m, ids)
    drive = "position" if all(a["kind"] == "position" for a in act) else "servo"
    torque = np.array([a["torque"] for a in act], dtype=float)
    return {
        "joint_names": names,
        "lower": lower.astype(float),
        "upper": upper.astype(float),
        "max_torque": torque,
        "actuation": act,
        "drive": drive,
        "tool_kind": kind,
        "home": q,
    }


def _tool_parent(spec: mujoco.MjSpec, tool: str, kind: str) -> tuple[Any, list, list]:
    """Return the body holding the tool frame and the frame's position and quaternion in it."""
    if kind == "site":
        site = spec.site(tool)
        return site.parent, list(site.pos), list(site.quat)
    return spec.body(tool), [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]


def _add_tool(spec: mujoco.MjSpec, tool: str, kind: str) -> None:
    """Attach asm's tool (sensor site, housing, peg, tcp) at the tool frame."""
    parent, pos, quat = _tool_parent(spec, tool, kind)
    body = parent.add_body(name="tool", pos=pos, quat=quat)
    body.add_site(name="ft_sensor", quat=[0.0, 0.0, 1.0, 0.0], size=[0.01, 0.0, 0.0])
    body.add_geom(
        name="ft_body",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        fromto=[0.0, 0.0, 0.0, 0.0, 0.0, 0.03],
        size=[0.035, 0.0, 0.0],
        mass=0.25,
        contype=0,
        conaffinity=0,
        rgba=[0.2, 0.2, 0.2, 1.0],
    )
    body.add_geom(
        name="peg",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0.0, 0.0, 0.045, 0.0, 0.0, TOOL_LENGTH - 0.015],
        size=[0.015, 0.0, 0.0],
        mass=0.16,
        contype=1,
        conaffinity=0,
        group=3,
        condim=4,
        friction=[0.3, 0.005, 0.0001],
        solref=[0.002, 1.0],
        solimp=[0.95, 0.99, 0.0005, 0.5, 2.0],
        rgba=[0.8, 0.8, 0.85, 1.0],
    )
    body.add_site(name="tcp", pos=[0.0, 0.0, TOOL_LENGTH], quat=[0.0, 0.0, 1.0, 0.0])
    for stype, sname in (
        (mujoco.mjtSensor.mjSENS_FORCE, "ft_force"),
        (mujoco.mjtSensor.mjSENS_TORQUE, "ft_torque"),
    ):
        spec.add_sensor(
            name=sname, type=stype, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="ft_sensor"
        )


#: the spec's element lists by kind, for :func:`refuse_names`
_ELEMENTS = {
    "body": "bodies",
    "site": "sites",
    "geom": "geoms",
    "sensor": "sensors",
    "joint": "joints",
    "light": "lights",
}


def refuse_names(spec: mujoco.MjSpec, names: dict[str, tuple[str, ...]], whose: str) -> None:
    """Refuse a file that already uses a name asm is about to add.

    Parameters
    ----------
    spec : mujoco.MjSpec
        The user's arm, as read.
    names : dict of str to tuple of str
        Element kind (``"body"``, ``"site"``, ``"geom"``, ``"sensor"``, ``"joint"``,
        ``"light"``) to the names asm adds.
    whose : str
        What the names are, for the message (e.g. ``"a name asm gives to its tool"``).

    Raises
    ------
    ValueError
        Naming the kind and the first name the file already uses.
    """
    for kind, wanted in names.items():
        have = {e.name for e in getattr(spec, _ELEMENTS[kind])}
        clash = sorted(set(wanted) & have)
        if clash:
            raise ValueError(
                f"robot: the file already has a {kind} named {clash[0]!r}, {whose}; rename it "
                "in a copy of the file"
            )


def servo_gains(
    m: mujoco.MjModel, q: NDArray[np.float64], n: int, bandwidth: float = SERVO_BANDWIDTH
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Asm's joint servo for ``n`` joints at ``q``: ``kp = M_ii ω²``, ``kv = 2 ω M_ii``.

    ``M_ii`` is the diagonal of the joint-space inertia (kg·m², armature included) at
    ``q``; ``ω = 2π bandwidth`` (critically damped, Siciliano et al. 2009, §8.3).
    """
    d = mujoco.MjData(m)
    d.qpos[:n] = q
    mujoco.mj_forward(m, d)
    full = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, full)
    mii = np.diag(full)[:n].copy()
    w = 2.0 * math.pi * float(bandwidth)
    return mii * w * w, 2.0 * w * mii


def build_arm_spec(desc, attach_tool: Callable[..., None] | None = None) -> mujoco.MjSpec:
    """Build the arm asm simulates from the description's file, in memory.

    Parameters
    ----------
    desc : sim.robots.arms.RobotDescription
        A description from :meth:`~sim.robots.arms.RobotDescription.from_mjcf`.
    attach_tool : callable, optional
        ``attach_tool(spec, parent, pos, quat)`` attaches another tool than asm's peg (the
        pushing experiment's gripper block, :mod:`sim.pushing.mujoco_scene`) to the tool
        frame: ``parent`` is the :class:`mujoco.MjsBody` holding the frame, ``pos`` (m) and
        ``quat`` (w, x, y, z) the frame in it. It checks its own names. Default: asm's
        insertion tool (sensor, peg, tcp).

    Returns
    -------
    mujoco.MjSpec
        Compiles to the arm with the tool, position servos named after the joints, in
        the joints' order, gravity compensation and the insertion scene's step.
    """
    spec = load_spec(desc.model_path)
    if attach_tool is None:
        refuse_names(spec, ASM_TOOL_NAMES, "a name asm gives to its tool")
    spec.option.timestep = _PHYSICS_DT
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    for g in spec.geoms:
        g.contype, g.conaffinity = 0, 0
    for key in list(spec.keys):
        spec.delete(key)
    for act in list(spec.actuators):
        spec.delete(act)
    first = spec.joint(desc.joint_names[0]).parent
    stack = [first]
    while stack:
        b = stack.pop()
        b.gravcomp = 1.0
        stack.extend(b.bodies)
    if attach_tool is None:
        _add_tool(spec, desc.tool, desc.tool_kind)
    else:
        attach_tool(spec, *_tool_parent(spec, desc.tool, desc.tool_kind))
    kp, kv = np.asarray(desc.servo_kp, float), np.asarray(desc.servo_kv, float)
    for i, jname in enumerate(desc.joint_names):
        act = spec.add_actuator(name=jname, target=jname, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=float(kp[i]), kv=float(kv[i]))
        act.ctrlrange = [float(desc.lower[i]), float(desc.upper[i])]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-float(desc.max_torque[i]), float(desc.max_torque[i])]
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    home = np.asarray(desc.home, float)
    model = spec.compile()
    qpos = model.qpos0.copy()
    qpos[: len(home)] = home
    spec.add_key(name="home", qpos=qpos.tolist(), ctrl=home.tolist())
    return spec
