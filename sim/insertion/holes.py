"""Hole fixtures for peg-in-hole, built from parameters with :class:`mujoco.MjSpec`.

A round hole is a ring of ``n_segments`` box geoms (a regular polygon whose *inscribed*
circle is the bore), a square hole is four boxes. Each hole has a 45° entry chamfer (a second
ring of tilted boxes), a top ring and a closed bottom. Every box lies entirely on the outer
side of its own inner face plane, so no box can poke into the bore (the bore is the
intersection of those half-spaces); :func:`measure_bore` checks it numerically with rays.

Hole frame: origin at the centre of the entry plane (the top face of the fixture), axes
aligned with the world, the bore along -z; the bottom is at ``z = -depth``.

Contact settings (checked by ``tests/test_holes.py``): ``solref = 0.002 1``,
``solimp = 0.95 0.99 0.0005 0.5 2``, elliptic cone, ``impratio = 10``, 1 ms step.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "MATERIALS",
    "HoleSpec",
    "add_hole",
    "configure_contacts",
    "measure_bore",
    "peg_rig_spec",
]

#: Per-material hole clearance (diametral, m) and Coulomb friction coefficient of the plain
#: bore (``physics="bore"``, kept for comparison). Clearances from Kramberger et al. 2016,
#: §IV (0.3 mm ABS, 1.2 mm wood). Friction: **assumptions** kept from before issue 19 so the
#: plain-bore results stay comparable; both lie in or near the cited ranges of
#: :data:`sim.insertion.plates.FRICTION_PAIRS`, which the lab's plates use: ABS on ABS 0.3
#: (inside the assumed bracket 0.20-0.52), wood on wood 0.4 (above chestnut's kinetic
#: 0.28-0.39 and inside its static 0.36-0.55, Villar-García et al., International
#: Agrophysics 34(1):65-77, 2020).
MATERIALS: dict[str, dict[str, float]] = {
    "plastic": {"clearance": 0.3e-3, "friction": 0.3},
    "wood": {"clearance": 1.2e-3, "friction": 0.4},
}

SOLREF = (0.002, 1.0)
SOLIMP = (0.95, 0.99, 0.0005, 0.5, 2.0)
#: geom group of hole fixtures (used to restrict ray casts to the hole)
HOLE_GROUP = 4


@dataclass(frozen=True)
class HoleSpec:
    """Parameters of a hole fixture.

    Parameters
    ----------
    shape : {"round", "square"}
    peg_size : float
        Peg diameter (round) or side length (square), m.
    depth : float
        Hole depth from the entry plane to the bottom, m (0.02 ... 0.25).
    clearance : float
        Diametral clearance (hole size minus peg size), m.
    friction : float
        Coulomb friction coefficient of the hole surfaces.
    chamfer : float, default=0.002
        Width (and height) of the 45° entry chamfer, m.
    n_segments : int, default=32
        Box segments of a round bore.
    wall : float, default=0.015
        Wall thickness, m.
    bottom : float, default=0.01
        Bottom plate thickness, m.

    Examples
    --------
    >>> from sim.insertion.holes import HoleSpec
    >>> hole = HoleSpec("round", peg_size=0.03, depth=0.13, clearance=0.3e-3, friction=0.3)
    >>> print(hole.shape, hole.depth, round(hole.clearance * 1e3, 1), hole.chamfer)
    round 0.13 0.3 0.002
    """

    shape: str
    peg_size: float
    depth: float
    clearance: float
    friction: float
    chamfer: float = 0.002
    n_segments: int = 32
    wall: float = 0.015
    bottom: float = 0.01

    def __post_init__(self) -> None:
        """Validate the fields (ValueError naming the field)."""
        if self.shape not in ("round", "square"):
            raise ValueError(f"shape: expected 'round' or 'square', got {self.shape!r}")
        for name in ("peg_size", "depth", "friction", "chamfer", "wall", "bottom"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name}: expected a positive finite number, got {v!r}")
        if not (np.isfinite(self.clearance) and self.clearance >= 0):
            raise ValueError(f"clearance: expected a finite number >= 0 m, got {self.clearance!r}")
        if not 0.02 <= self.depth <= 0.25:
            raise ValueError(f"depth: expected 0.02 ... 0.25 m, got {self.depth!r}")
        if self.chamfer >= self.wall:
            raise ValueError(f"chamfer: expected < wall ({self.wall} m), got {self.chamfer!r}")
        if self.shape == "round" and self.n_segments < 8:
            raise ValueError(f"n_segments: expected >= 8, got {self.n_segments!r}")

    @property
    def bore_half(self) -> float:
        """Bore radius (round) or half width (square), m."""
        return 0.5 * (self.peg_size + self.clearance)


def _quat_from_axes(x: NDArray, y: NDArray, z: NDArray) -> NDArray:
    mat = np.column_stack([x, y, z]).ravel()
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, mat)
    return q


def _rim_boxes(
    radial: NDArray, tangent: NDArray, k: float, a: float, c: float, t: float
) -> tuple[tuple[NDArray, NDArray, tuple[float, float, float]], ...]:
    """Return the chamfer and the top ring of one face of the bore, as boxes.

    Parameters
    ----------
    radial, tangent : ndarray of shape (3,)
        The face's outward normal and its tangent (:func:`_faces`).
    k : float
        Half width of the face per unit of distance from the axis.
    a, c, t : float
        Bore half width, chamfer and wall thickness (m).

    Returns
    -------
    tuple
        ``(centre, quat, half_sizes)`` of the chamfer (a 45° face from ``(a, -c)`` to
        ``(a + c, 0)`` in (radial, z), 6 mm thick into the material), then of the top ring
        (inner face at ``a + c``, z in ``[-c, 0]``), in the fixture frame (m).
    """
    up = np.array([0.0, 0.0, 1.0])
    thick = 0.006  # chamfer box thickness normal to its face
    along = (radial + up) / np.sqrt(2.0)  # up the slope, outwards
    normal = (radial - up) / np.sqrt(2.0)  # into the material
    face_mid = radial * (a + 0.5 * c) - up * 0.5 * c
    chamfer = (
        face_mid + normal * 0.5 * thick,
        _quat_from_axes(normal, tangent, along),
        (0.5 * thick, (a + c + thick) * k, 0.5 * c * np.sqrt(2.0)),
    )
    rt = t - c
    top = (
        radial * (a + c + 0.5 * rt) - up * 0.5 * c,
        _quat_from_axes(radial, tangent, up),
        (0.5 * rt, (a + t) * k, 0.5 * c),
    )
    return chamfer, top


def _add_box(
    body: mujoco.MjsBody,
    name: str,
    centre: NDArray,
    quat: NDArray,
    half: tuple[float, float, float],
    *,
    friction: float,
    rgba: list[float],
    priority: int = 0,
) -> None:
    """Add one box of a fixture to ``body``.

    The box collides with the peg only (``contype`` 0, ``conaffinity`` 1), with sliding
    friction ``friction``, torsional 0.005 and rolling 1e-4 (``condim`` 4) and the solver
    parameters :data:`SOLREF`, :data:`SOLIMP`; ``centre`` (m) and ``quat`` (w, x, y, z) in the
    body frame, ``half`` its half sizes (m); ``priority`` as MuJoCo's geom priority.
    """
    body.add_geom(
        name=name,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=list(half),
        pos=centre.tolist(),
        quat=quat.tolist(),
        contype=0,
        conaffinity=1,
        condim=4,
        priority=priority,
        friction=[friction, 0.005, 0.0001],
        solref=list(SOLREF),
        solimp=list(SOLIMP),
        group=HOLE_GROUP,
        rgba=rgba,
    )


def _faces(spec: HoleSpec) -> list[tuple[NDArray, NDArray, float]]:
    """(inward-facing normal n pointing *out of* the bore, tangent, half width of the face)."""
    a = spec.bore_half
    if spec.shape == "round":
        n = spec.n_segments
        out = []
        for i in range(n):
            phi = 2.0 * np.pi * i / n
            radial = np.array([np.cos(phi), np.sin(phi), 0.0])
            tangent = np.array([-np.sin(phi), np.cos(phi), 0.0])
            out.append((radial, tangent, np.tan(np.pi / n)))
        return out
    out = []
    for phi in (0.0, 0.5 * np.pi, np.pi, 1.5 * np.pi):
        radial = np.array([np.cos(phi), np.sin(phi), 0.0]).round(15)
        tangent = np.array([-np.sin(phi), np.cos(phi), 0.0]).round(15)
        out.append((radial, tangent, 1.0))  # half width scales with the radius (square)
    del a
    return out


def add_hole(
    spec: mujoco.MjSpec,
    hole: HoleSpec,
    pos: ArrayLike = (0.0, 0.0, 0.0),
    name: str = "hole",
) -> mujoco.MjsBody:
    """Add a static hole fixture to ``spec``'s world body.

    Parameters
    ----------
    spec : mujoco.MjSpec
        Model being built (edited in place).
    hole : HoleSpec
        Geometry and material.
    pos : array-like of shape (3,), default=(0, 0, 0)
        World position of the centre of the entry plane, m.
    name : str, default="hole"
        Name of the fixture body; geoms are named ``{name}_wall{i}`` etc.

    Returns
    -------
    mujoco.MjsBody
        The fixture body.

    Examples
    --------
    >>> import mujoco
    >>> from sim.insertion.holes import HoleSpec, add_hole, configure_contacts
    >>> spec = mujoco.MjSpec()
    >>> configure_contacts(spec)
    >>> body = add_hole(spec, HoleSpec("round", 0.03, 0.06, 0.3e-3, 0.3))
    >>> model = spec.compile()
    >>> print(body.name, model.ngeom > 30, model.opt.impratio)
    hole True 10.0
    """
    pos = np.asarray(pos, dtype=np.float64)
    if pos.shape != (3,) or not np.all(np.isfinite(pos)):
        raise ValueError(f"pos: expected 3 finite numbers (m), got {pos!r}")
    body = spec.worldbody.add_body(name=name, pos=pos.tolist())
    a, c, t, depth = hole.bore_half, hole.chamfer, hole.wall, hole.depth
    rgba = [0.55, 0.4, 0.25, 1.0] if hole.friction > 0.35 else [0.2, 0.5, 0.9, 1.0]
    box = partial(_add_box, body, friction=hole.friction, rgba=rgba)

    up = np.array([0.0, 0.0, 1.0])
    for i, (radial, tangent, k) in enumerate(_faces(hole)):
        # wall: inner face at distance a, from the bottom plate up to the chamfer
        z_lo, z_hi = -depth - 0.5 * hole.bottom, -c
        half_w = (a + t) * k
        centre = radial * (a + 0.5 * t) + up * 0.5 * (z_lo + z_hi)
        box(
            f"{name}_wall{i}",
            centre,
            _quat_from_axes(radial, tangent, up),
            (0.5 * t, half_w, 0.5 * (z_hi - z_lo)),
        )
        chamfer, top = _rim_boxes(radial, tangent, k, a, c, t)
        box(f"{name}_chamfer{i}", *chamfer)
        box(f"{name}_top{i}", *top)
    half_bottom = a + t
    box(
        f"{name}_bottom",
        np.array([0.0, 0.0, -depth - 0.5 * hole.bottom]),
        np.array([1.0, 0.0, 0.0, 0.0]),
        (half_bottom, half_bottom, 0.5 * hole.bottom),
    )
    return body


def configure_contacts(spec: mujoco.MjSpec) -> None:
    """Solver options that resolve sub-millimetre clearances (``tests/test_holes.py``)."""
    opt = spec.option
    opt.timestep = 0.001
    opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    opt.impratio = 10.0


def measure_bore(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    hole_pos: ArrayLike,
    z_levels: ArrayLike,
    n_dirs: int = 720,
) -> NDArray[np.float64]:
    """Distance from the bore axis to the nearest hole surface, by ray casting.

    Parameters
    ----------
    model, data : compiled model and data after ``mj_forward``.
    hole_pos : array-like of shape (3,)
        World position of the entry-plane centre, m.
    z_levels : array-like of shape (L,)
        Heights relative to the entry plane (negative inside the hole), m.
    n_dirs : int, default=720
        Horizontal ray directions per level.

    Returns
    -------
    ndarray of shape (L, n_dirs)
        Hit distance per level and direction, m (``inf`` where nothing was hit).
    """
    hole_pos = np.asarray(hole_pos, dtype=np.float64)
    groups = np.zeros(6, dtype=np.uint8)
    groups[HOLE_GROUP] = 1
    out = np.full((len(np.atleast_1d(z_levels)), n_dirs), np.inf)
    geomid = np.zeros(1, dtype=np.int32)
    for li, z in enumerate(np.atleast_1d(z_levels)):
        origin = hole_pos + np.array([0.0, 0.0, float(z)])
        for k in range(n_dirs):
            phi = 2.0 * np.pi * k / n_dirs
            vec = np.array([np.cos(phi), np.sin(phi), 0.0])
            dist = mujoco.mj_ray(model, data, origin, vec, groups, 1, -1, geomid)
            if dist >= 0:
                out[li, k] = dist
    return out


def peg_rig_spec(
    hole: HoleSpec,
    *,
    peg_size: float | None = None,
    peg_length: float = 0.2,
    peg_mass: float = 0.2,
    kp: float = 2e4,
    kv: float = 300.0,
    capsule: bool = True,
    z_damping: float = 5.0,
) -> mujoco.MjSpec:
    """Build a peg on three servoed slides (x, y, z) above a hole at the origin, for tests.

    The peg (geom ``peg``, tip site ``tip`` at the peg's lowest point) starts with its tip
    1 cm above the entry plane. Actuators ``x``, ``y`` are position servos (``kp``, ``kv``),
    ``z`` is a force actuator (N) so a test can push with a known axial force. A force
    sensor ``peg_force`` at the slide body's attachment reads the axial load.

    Parameters
    ----------
    hole : HoleSpec
    peg_size : float, optional
        Peg diameter / side (m); default ``hole.peg_size``.
    peg_length, peg_mass : float
        m and kg.
    kp, kv : float
        Lateral servo gains (N/m, N·s/m).
    capsule : bool, default=True
        Round peg as a capsule (exact against boxes) instead of a cylinder.
    z_damping : float, default=5.0
        Viscous damping of the axial slide (N·s/m); large values give a slow, steady slide.

    Examples
    --------
    >>> from sim.insertion.holes import HoleSpec, peg_rig_spec
    >>> model = peg_rig_spec(HoleSpec("square", 0.03, 0.06, 0.3e-3, 0.3)).compile()
    >>> print(model.nbody > 2, round(model.opt.timestep, 4))
    True 0.001
    """
    s = peg_size if peg_size is not None else hole.peg_size
    spec = mujoco.MjSpec()
    configure_contacts(spec)
    add_hole(spec, hole)
    r = 0.5 * s
    carriage = spec.worldbody.add_body(name="peg", pos=[0.0, 0.0, 0.01 + 0.5 * peg_length])
    for axis, nm in ((1, 0, 0), "x"), ((0, 1, 0), "y"), ((0, 0, 1), "z"):
        damping = z_damping if nm == "z" else 5.0
        carriage.add_joint(
            name=nm, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=list(axis), damping=damping
        )
    common = dict(
        name="peg",
        contype=1,
        conaffinity=0,
        condim=4,
        friction=[hole.friction, 0.005, 0.0001],
        solref=list(SOLREF),
        solimp=list(SOLIMP),
        mass=peg_mass,
    )
    if hole.shape == "square":
        carriage.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[r, r, 0.5 * peg_length], **common)
    elif capsule:
        carriage.add_geom(
            type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[r, 0.5 * peg_length - r, 0.0], **common
        )
    else:
        carriage.add_geom(
            type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[r, 0.5 * peg_length, 0.0], **common
        )
    carriage.add_site(name="tip", pos=[0.0, 0.0, -0.5 * peg_length])
    for nm in ("x", "y"):
        spec.add_actuator(
            name=nm,
            target=nm,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gaintype=mujoco.mjtGain.mjGAIN_FIXED,
            biastype=mujoco.mjtBias.mjBIAS_AFFINE,
            gainprm=[kp] + [0.0] * 9,
            biasprm=[0.0, -kp, -kv] + [0.0] * 7,
        )
    spec.add_actuator(
        name="z",
        target="z",
        trntype=mujoco.mjtTrn.mjTRN_JOINT,
        gaintype=mujoco.mjtGain.mjGAIN_FIXED,
        gainprm=[1.0] + [0.0] * 9,
    )
    return spec
