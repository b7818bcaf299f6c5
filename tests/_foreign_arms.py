"""Arms asm does not ship, written in a test with ``mujoco.MjSpec`` the way other tools write them.

``write_arm(folder, n_joints=7, drive="position")`` writes ``arm.xml`` and a mesh asset
(``meshes/link.obj``) into ``folder``: an LWR-like chain (axes z, -y, z, y, z, -y, z; the
6-joint arm drops the third), with non-asm names everywhere (``j1``..., actuators
``act_1``..., a ``flange`` site), explicit inertials, colliding geoms, and either position
actuators (``<general>`` with an affine bias, as the MuJoCo Menagerie writes them) or
torque motors. Its keyframe ``ready`` points the flange down over the table.
"""

from __future__ import annotations

from pathlib import Path

import mujoco

#: (axis, offset of the joint's body along z from its parent, m)
_LINKS7 = [
    ((0, 0, 1), 0.11),
    ((0, -1, 0), 0.2005),
    ((0, 0, 1), 0.20),
    ((0, 1, 0), 0.20),
    ((0, 0, 1), 0.20),
    ((0, -1, 0), 0.19),
    ((0, 0, 1), 0.0),
]
_LINKS6 = [_LINKS7[0], _LINKS7[1], ((0, 1, 0), 0.40), _LINKS7[4], _LINKS7[5], _LINKS7[6]]
#: a pose with the flange pointing down in front of the base (rad)
READY7 = (0.0, -0.6, 0.0, 1.5, 0.0, -1.0, 0.0)
READY6 = (0.0, -0.6, 1.5, 0.0, -1.0, 0.0)
_MASS = (4.0, 4.0, 3.0, 2.7, 1.7, 1.8, 0.3)
_OBJ = "v 0 0 0\nv 0.02 0 0\nv 0 0.02 0\nv 0 0 0.02\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"


def write_arm(folder: Path, n_joints: int = 7, drive: str = "position") -> Path:
    """Write the arm file and its mesh; return the file's path."""
    folder = Path(folder)
    (folder / "meshes").mkdir(parents=True, exist_ok=True)
    (folder / "meshes" / "link.obj").write_text(_OBJ)
    links = _LINKS7 if n_joints == 7 else _LINKS6
    spec = mujoco.MjSpec()
    spec.modelname = f"foreign_{n_joints}dof"
    spec.meshdir = "meshes"
    spec.modelfiledir = str(folder)
    spec.compiler.degree = False
    spec.option.timestep = 0.002  # not asm's step: asm sets its own
    spec.add_mesh(name="link_mesh", file="link.obj")
    parent = spec.worldbody.add_body(name="base_link")
    parent.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.08, 0.05, 0], pos=[0, 0, 0.05])
    for i, (axis, dz) in enumerate(links):
        body = parent.add_body(name=f"link_{i + 1}", pos=[0, 0, dz])
        body.explicitinertial = True
        body.mass = _MASS[i]
        body.ipos = [0, 0, 0.08]
        body.inertia = [0.02, 0.02, 0.01]
        body.add_joint(
            name=f"j{i + 1}", axis=list(axis), range=[-2.9, 2.9], damping=0.5, armature=0.2
        )
        body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_CAPSULE, fromto=[0, 0, 0.02, 0, 0, 0.15], size=[0.05, 0, 0]
        )
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname="link_mesh", contype=0)
        parent = body
    parent.add_site(name="flange", pos=[0, 0, 0.078])
    for i in range(n_joints):
        act = spec.add_actuator(
            name=f"act_{i + 1}", target=f"j{i + 1}", trntype=mujoco.mjtTrn.mjTRN_JOINT
        )
        if drive == "position":
            kp, kv = (30000.0, 400.0) if i < n_joints - 2 else (8000.0, 60.0)
            act.gaintype = mujoco.mjtGain.mjGAIN_FIXED
            act.biastype = mujoco.mjtBias.mjBIAS_AFFINE
            act.gainprm[0] = kp
            act.biasprm[1], act.biasprm[2] = -kp, -kv
            act.forcerange = [-150.0, 150.0]
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
        else:  # a torque motor: gear 100, control in [-1.5, 1.5]
            act.gear[0] = 100.0
            act.ctrlrange = [-1.5, 1.5]
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    ready = READY7 if n_joints == 7 else READY6
    spec.add_key(name="ready", qpos=list(ready))
    path = folder / "arm.xml"
    path.write_text(spec.to_xml())
    return path
