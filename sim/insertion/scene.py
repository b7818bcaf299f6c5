"""The insertion scene: robot + peg + hole fixture + floor + light, compiled with MjSpec.

The robot file (``models/lwr4.xml`` or ``models/ur5.xml``, with its ``home`` keyframe) is
loaded as a :class:`mujoco.MjSpec`; the peg geom is resized to the requested shape and
diameter, the hole fixture of :mod:`sim.insertion.holes` is added at the entry position, on
an optional lateral spring mounting, and the floor and light complete the scene (Menagerie's
robot.xml + scene.xml split, done in Python so any depth, clearance and friction can be
built from parameters).
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from asm.checks import check_choice, check_flag, check_scalar
from sim.faults import SimulationFault
from sim.faults import check_timestep as _check_timestep
from sim.insertion.compliant_grip import add_compliant_grip
from sim.insertion.holes import HoleSpec, add_hole, configure_contacts
from sim.insertion.plate_stack import PlateLayout, add_plate_hole
from sim.robots.arms import RobotDescription, get_robot

__all__ = [
    "FIXTURE_STIFFNESS",
    "MAX_DEPTH",
    "MAX_FIXTURE_STIFFNESS",
    "MAX_FRICTION",
    "MAX_PEG",
    "PHYSICS_DT",
    "bounded",
    "build_insertion_model",
    "check_choice",
    "check_flag",
    "check_positive",
    "check_timestep",
]

#: physics time step of the insertion scene (s)
PHYSICS_DT = 0.001
#: default lateral stiffness of the hole fixture's mounting (N/m), see InsertionEnv
FIXTURE_STIFFNESS = 2.0e4
#: largest hole depth (m)
MAX_DEPTH = 0.5
#: largest peg diameter or side (m)
MAX_PEG = 0.2
#: largest Coulomb friction coefficient
MAX_FRICTION = 10.0
#: stiffest lateral fixture mounting (N/m), 50 x the default. The fixture (0.17 kg) on its
#: slides is stepped at 1 ms: measured with the LWR-4 pressing 2 cm into the bore with a
#: 0.5 mm lateral dither, 1e6 N/m is stable (peak force 3.5 N; 2e6: 20 N), while 3e6 and
#: above end in a protective stop on a spurious force or joint-speed spike (5e6: 537 N)
MAX_FIXTURE_STIFFNESS = 1.0e6


def build_insertion_model(
    robot: str | RobotDescription,
    peg: str,
    depth: float,
    clearance: float,
    peg_diameter: float,
    friction: float,
    hole_entry: ArrayLike,
    chamfer: float = 0.002,
    n_segments: int = 32,
    fixture_stiffness: float | None = None,
    fixture_damping_ratio: float = 0.7,
    *,
    plates: PlateLayout | None = None,
    plate_friction: float | None = None,
    grip_stiffness: float | None = None,
    grip_damping_ratio: float = 0.7,
) -> tuple[mujoco.MjModel, HoleSpec]:
    """Compile robot + peg + hole into one model (MjSpec).

    Parameters
    ----------
    robot : {"lwr4", "ur5"} or RobotDescription
    peg : {"round", "square"}
    depth, clearance, peg_diameter : float
        Hole depth, diametral clearance and peg diameter / side (m).
    friction : float
        Coulomb friction of peg and hole.
    hole_entry : array-like of shape (3,)
        World position of the entry-plane centre (m).
    chamfer : float
        45° chamfer width (m).
    n_segments : int
        Box segments of a round bore.
    fixture_stiffness : float, optional
        Lateral stiffness of the fixture's mounting (N/m, world x and y): the hole body
        gets two slide joints with this spring. ``None``: rigidly fixed.
    fixture_damping_ratio : float, default=0.7
        Damping ratio of that mounting.
    plates, plate_friction : PlateLayout, float, optional
        Stacked plates (:func:`sim.insertion.plate_stack.add_plate_hole`) with that friction
        instead of the plain bore (default).
    grip_stiffness, grip_damping_ratio : float, optional
        A compliant grip (N·m/rad, :func:`sim.insertion.compliant_grip.add_compliant_grip`).

    Returns
    -------
    model : mujoco.MjModel
    hole : HoleSpec
    """
    desc = get_robot(robot)
    spec = desc.build_spec()
    configure_contacts(spec)
    _shape_peg(spec, peg, peg_diameter, friction)
    hole = HoleSpec(
        shape=peg,
        peg_size=peg_diameter,
        depth=depth,
        clearance=clearance,
        friction=friction,
        chamfer=chamfer,
        n_segments=n_segments,
    )
    body = _add_fixture(
        spec,
        hole,
        np.asarray(hole_entry, dtype=np.float64),
        plates,
        plate_friction,
        (grip_stiffness, grip_damping_ratio),
    )
    if fixture_stiffness is not None:
        _mount(spec, body, float(fixture_stiffness), fixture_damping_ratio)
    _add_floor_and_light(spec)
    model = spec.compile()
    try:
        check_timestep(model)
    except SimulationFault as exc:  # the compiled scene is ours: a wrong step is a build error
        raise ValueError(str(exc)) from None
    return model, hole


def _shape_peg(spec: mujoco.MjSpec, peg: str, peg_diameter: float, friction: float) -> None:
    """Resize the robot file's peg geom to a round (capsule) or square peg of that diameter.

    The peg keeps its length along the tool's z axis; its friction becomes ``friction``.
    """
    g = spec.geom("peg")
    z0 = float(min(g.fromto[2], g.fromto[5]) - g.size[0])
    z1 = float(max(g.fromto[2], g.fromto[5]) + g.size[0])
    r = 0.5 * peg_diameter
    if peg == "round":
        # capsule: exact against boxes and 2-4x faster than a cylinder (SIMULATION.md)
        g.fromto = [0.0, 0.0, z0 + r, 0.0, 0.0, z1 - r]
        g.size = [r, 0.0, 0.0]
    elif peg == "square":
        g.type = mujoco.mjtGeom.mjGEOM_BOX
        g.fromto = [np.nan] * 6
        g.pos = [0.0, 0.0, 0.5 * (z0 + z1)]
        g.size = [r, r, 0.5 * (z1 - z0)]
    else:
        raise ValueError(f"peg: expected 'round' or 'square', got {peg!r}")
    g.friction = [friction, 0.005, 0.0001]


def _add_floor_and_light(spec: mujoco.MjSpec) -> None:
    """Add the floor (a plane without contacts) and the light above the scene."""
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[2.0, 2.0, 0.05],
        contype=0,
        conaffinity=0,
        rgba=[0.9, 0.9, 0.9, 1.0],
    )
    spec.worldbody.add_light(pos=[0.0, 0.0, 3.0], dir=[0.0, 0.0, -1.0])


def _add_fixture(spec, hole: HoleSpec, entry, plates, plate_friction, grip) -> mujoco.MjsBody:
    """Add the plain bore or the plate stack, and the compliant grip if asked for."""
    if plates is None:
        body = add_hole(spec, hole, pos=entry)
    else:
        body = add_plate_hole(spec, hole, plates, pos=entry, friction=plate_friction)
    if grip[0] is not None:
        add_compliant_grip(spec, grip[0], grip[1])
    return body


def _mount(spec, body, stiffness: float, damping_ratio: float) -> None:
    """Put the fixture body on two lateral slides with a spring (world x, y)."""
    for axis, jname in (([1.0, 0.0, 0.0], "fixture_x"), ([0.0, 1.0, 0.0], "fixture_y")):
        body.add_joint(name=jname, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis, stiffness=stiffness)
    model = spec.compile()
    mass = float(model.body_subtreemass[model.body(body.name).id])
    damping = 2.0 * damping_ratio * math.sqrt(stiffness * mass)
    for jname in ("fixture_x", "fixture_y"):
        spec.joint(jname).damping = [damping, 0.0, 0.0]


def check_positive(name: str, value: Any) -> float:
    """Return ``float(value)``, checked positive and finite (ValueError naming ``name``).

    Examples
    --------
    >>> from sim.insertion.scene import check_positive
    >>> check_positive("depth", 0.13)
    0.13
    >>> check_positive("depth", -1.0)
    Traceback (most recent call last):
        ...
    ValueError: depth: expected a finite number in (0, inf), got ...
    """
    return check_scalar(value, name)


def bounded(name: str, value: Any, lo: float, hi: float, *, low_open: bool = False) -> float:
    """Return ``float(value)``, checked finite and in ``[lo, hi]`` (``(lo, hi]`` with low_open).

    Examples
    --------
    >>> from sim.insertion.scene import bounded
    >>> bounded("friction", 0.3, 0.0, 2.0)
    0.3
    >>> bounded("friction", 3.0, 0.0, 2.0)
    Traceback (most recent call last):
        ...
    ValueError: friction: expected a finite number in [0, 2], got ...
    """
    return check_scalar(value, name, low=lo, high=hi, low_open=low_open)


def check_timestep(model: mujoco.MjModel, expected: float = PHYSICS_DT) -> float:
    """Check the insertion scene's physics step (:func:`sim.faults.check_timestep`, 1 ms).

    Examples
    --------
    >>> from sim.insertion.scene import check_timestep
    >>> from sim.pushing.series_elastic import load_scene
    >>> check_timestep(load_scene(None))
    0.001
    """
    return _check_timestep(model, expected)
