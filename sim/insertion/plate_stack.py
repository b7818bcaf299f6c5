"""The stacked-plate hole: where the plates of a stack are, and the fixture built from them.

Kramberger et al. 2016 vary the hole depth in 2 cm steps (library 16 + [0, -2, ..., -12] cm,
evaluation at the odd centimetres). A lab makes such a hole from plates bored one by one and
stacked on a closed base plate, so the bore has *seams* (where two plates meet) and each
plate's bore sits a little off its neighbours' (machining and assembly tolerance).
:func:`plate_layout` draws the stack, :func:`add_plate_hole` builds it; the plates' friction
is :mod:`sim.insertion.plate_materials`', the option that switches it on
:class:`sim.insertion.plates.PhysicsOptions` (``fixture="plates"``).

The stack for a depth ``d`` (m)
-------------------------------
- ``ceil(d / t)`` plates of nominal thickness ``t`` = 2 cm (the paper's depth step); the
  top plate (plate 0, the one with the 45° entry chamfer of ``HoleSpec.chamfer``) takes
  what is left, ``d - (n - 1) t`` -- 1 cm at the odd-centimetre evaluation depths -- so the
  bottom lies exactly at ``-d`` whatever the plates' thickness errors (a remainder under
  5 mm is not a plate of its own: the top plate is thicker instead). Plates are numbered
  from the entry down; the same plate ``k`` (same thickness error, same offset) is used at
  every depth, as the same physical plates are restacked.
- Thickness of plate ``k >= 1``: ``t + e_k``, ``e_k`` uniform in ``[-thickness_tolerance,
  +thickness_tolerance]``; default 0.2 mm, ISO 2768-1 class "m" (medium) general tolerance
  for linear dimensions over 6-30 mm. The seams are where the thicknesses add up to.
- Lateral offset of plate ``k >= 1``'s bore from plate 0's (the datum): uniform in a disc
  of radius ``position_tolerance``; default 12 µm, the largest radial play of a 6 mm dowel
  pin in an H7/g6 fit (ISO 286-2: H7 0/+12 µm, g6 -4/-12 µm; plates located on two dowels
  and bored to the same drawing). Offsets and thicknesses follow from ``fixture_seed``
  alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from sim.insertion.holes import HoleSpec, _add_box, _quat_from_axes, _rim_boxes

__all__ = [
    "MAX_PLATES",
    "MIN_TOP_PLATE",
    "PLATE_THICKNESS",
    "POSITION_TOLERANCE",
    "THICKNESS_TOLERANCE",
    "PlateLayout",
    "add_plate_hole",
    "plate_layout",
]

#: nominal plate thickness (m): the depth step of Kramberger et al. 2016
PLATE_THICKNESS = 0.02
#: ISO 2768-1 class m, linear dimensions 6-30 mm: +-0.2 mm (m)
THICKNESS_TOLERANCE = 0.2e-3
#: ISO 286-2 H7/g6 at 6 mm: largest radial play of a dowel pin, 24 µm / 2 (m)
POSITION_TOLERANCE = 12e-6
#: most plates a stack may have (0.25 m at 2 cm)
MAX_PLATES = 13
#: thinnest top plate (m): a thinner remainder is added to the plate below instead
MIN_TOP_PLATE = 0.005


@dataclass(frozen=True)
class PlateLayout:
    """Where the plates of a stack are (from :func:`plate_layout`).

    Attributes
    ----------
    tops : ndarray of shape (n,)
        Height of each plate's top face relative to the entry plane, m (0 for plate 0).
    bottoms : ndarray of shape (n,)
        Height of each plate's bottom face, m (the last one is ``-depth``).
    offsets : ndarray of shape (n, 2)
        Lateral offset of each plate's bore axis (world x, y) from plate 0's, m.

    Examples
    --------
    >>> from sim.insertion.plate_stack import PlateLayout, plate_layout
    >>> layout = plate_layout(0.06, fixture_seed=1)
    >>> print(isinstance(layout, PlateLayout), layout.offsets.shape)
    True (3, 2)
    """

    tops: NDArray[np.float64]
    bottoms: NDArray[np.float64]
    offsets: NDArray[np.float64]

    @property
    def n_plates(self) -> int:
        """Number of plates in the stack."""
        return int(self.tops.size)

    @property
    def seams(self) -> NDArray[np.float64]:
        """Heights of the seams between plates, m, from the entry down, shape (n - 1,)."""
        return self.bottoms[:-1].copy()


def plate_layout(
    depth: float,
    fixture_seed: int = 0,
    *,
    plate_thickness: float = PLATE_THICKNESS,
    thickness_tolerance: float = THICKNESS_TOLERANCE,
    position_tolerance: float = POSITION_TOLERANCE,
) -> PlateLayout:
    """Seam heights and bore offsets of the plate stack for a hole of depth ``depth``.

    Parameters
    ----------
    depth : float
        Hole depth, m (0.02 ... 0.25).
    fixture_seed : int, default=0
        Seeds the plates' thickness errors and offsets (one set of plates per seed, reused
        at every depth).
    plate_thickness : float, default=0.02
        Nominal plate thickness, m.
    thickness_tolerance : float, default=0.2e-3
        Half width of the uniform thickness error, m (ISO 2768-1 m).
    position_tolerance : float, default=12e-6
        Radius of the disc the bore offsets are drawn from, m (ISO 286-2 H7/g6 dowel play).

    Returns
    -------
    PlateLayout

    Examples
    --------
    >>> import numpy as np
    >>> from sim.insertion.plate_stack import plate_layout
    >>> layout = plate_layout(0.13, fixture_seed=0)  # 6 plates of 20 mm and a 10 mm top plate
    >>> print(len(layout.tops), np.round(layout.bottoms[-1], 3))
    7 -0.13
    """
    if not (math.isfinite(depth) and 0.02 - 1e-12 <= depth <= 0.25):
        raise ValueError(f"depth: expected 0.02 ... 0.25 m, got {depth!r}")
    if not (math.isfinite(plate_thickness) and 0.005 <= plate_thickness <= 0.1):
        raise ValueError(f"plate_thickness: expected 0.005 ... 0.1 m, got {plate_thickness!r}")
    if not (
        math.isfinite(thickness_tolerance) and 0 <= thickness_tolerance <= 0.1 * plate_thickness
    ):
        raise ValueError(
            f"thickness_tolerance: expected 0 ... {0.1 * plate_thickness:g} m, "
            f"got {thickness_tolerance!r}"
        )
    if not (math.isfinite(position_tolerance) and 0 <= position_tolerance <= 2e-3):
        raise ValueError(f"position_tolerance: expected 0 ... 2e-3 m, got {position_tolerance!r}")
    n = math.ceil(depth / plate_thickness - 1e-9)
    if n > 1 and depth - (n - 1) * plate_thickness < MIN_TOP_PLATE:
        n -= 1  # no sliver on top: the top plate is thicker instead
    rng = np.random.default_rng([int(fixture_seed), 2016])
    err = rng.uniform(-thickness_tolerance, thickness_tolerance, MAX_PLATES)
    radius = position_tolerance * np.sqrt(rng.uniform(0.0, 1.0, MAX_PLATES))
    angle = rng.uniform(0.0, 2.0 * np.pi, MAX_PLATES)
    offsets = np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])
    offsets[0] = 0.0  # plate 0 is the datum
    thick = plate_thickness + err[:n]
    thick[0] = depth - float(np.sum(thick[1:]))  # the top plate takes the rest
    bottoms = -np.cumsum(thick)
    bottoms[-1] = -depth
    tops = np.concatenate([[0.0], bottoms[:-1]])
    return PlateLayout(tops=tops, bottoms=bottoms, offsets=offsets[:n].copy())


def _faces(hole: HoleSpec) -> list[tuple[NDArray, NDArray, float]]:
    """Outward normal, tangent and half-width factor of each bore face (axes to 15 digits)."""
    n = hole.n_segments if hole.shape == "round" else 4
    out = []
    for i in range(n):
        phi = 2.0 * np.pi * i / n
        radial = np.array([np.cos(phi), np.sin(phi), 0.0]).round(15)
        tangent = np.array([-np.sin(phi), np.cos(phi), 0.0]).round(15)
        out.append((radial, tangent, np.tan(np.pi / n) if hole.shape == "round" else 1.0))
    return out


def add_plate_hole(
    spec: mujoco.MjSpec,
    hole: HoleSpec,
    layout: PlateLayout,
    pos: ArrayLike = (0.0, 0.0, 0.0),
    friction: float | None = None,
    name: str = "hole",
) -> mujoco.MjsBody:
    """Add a hole made of stacked plates (and a closed base plate) to ``spec``'s world body.

    Each plate is a ring of box geoms like :func:`sim.insertion.holes.add_hole`'s, shifted by
    its offset and spanning its own height; plate 0 also has the entry chamfer and top ring.

    Parameters
    ----------
    spec : mujoco.MjSpec
        Model being built (edited in place).
    hole : HoleSpec
        Bore geometry (``depth`` must match the layout's).
    layout : PlateLayout
        From :func:`plate_layout`.
    pos : array-like of shape (3,), default=(0, 0, 0)
        World position of the entry-plane centre, m.
    friction : float, optional
        Coulomb coefficient of the plates (priority 1: the pair's); default ``hole.friction``.
    name : str, default="hole"
        Fixture body; geoms ``{name}_p{k}_wall{i}``, ``{name}_chamfer{i}``, ``{name}_top{i}``,
        ``{name}_bottom``.

    Returns
    -------
    mujoco.MjsBody
    """
    if abs(layout.bottoms[-1] + hole.depth) > 1e-9:
        raise ValueError(f"layout: its bottom {-layout.bottoms[-1]} m != hole.depth {hole.depth} m")
    pos = np.asarray(pos, dtype=np.float64)
    if pos.shape != (3,) or not np.all(np.isfinite(pos)):
        raise ValueError(f"pos: expected 3 finite numbers (m), got {pos!r}")
    mu = hole.friction if friction is None else float(friction)
    if not (math.isfinite(mu) and mu > 0):
        raise ValueError(f"friction: expected a positive number, got {friction!r}")
    body = spec.worldbody.add_body(name=name, pos=pos.tolist())
    a, c, t = hole.bore_half, hole.chamfer, hole.wall
    up = np.array([0.0, 0.0, 1.0])

    box = partial(_add_box, body, friction=mu, rgba=[0.75, 0.75, 0.78, 1.0], priority=1)

    for i, (radial, tangent, k) in enumerate(_faces(hole)):
        q_wall = _quat_from_axes(radial, tangent, up)
        for p in range(layout.n_plates):
            z_hi = -c if p == 0 else layout.tops[p]
            z_lo = layout.bottoms[p] - (0.5 * hole.bottom if p == layout.n_plates - 1 else 0.0)
            off = np.array([*layout.offsets[p], 0.0])
            centre = off + radial * (a + 0.5 * t) + up * 0.5 * (z_lo + z_hi)
            box(f"{name}_p{p}_wall{i}", centre, q_wall, (0.5 * t, (a + t) * k, 0.5 * (z_hi - z_lo)))
        chamfer, top = _rim_boxes(radial, tangent, k, a, c, t)
        box(f"{name}_chamfer{i}", *chamfer)
        box(f"{name}_top{i}", *top)
    half = a + t + float(np.max(np.abs(layout.offsets), initial=0.0))
    box(
        f"{name}_bottom",
        np.array([0.0, 0.0, -hole.depth - 0.5 * hole.bottom]),
        np.array([1.0, 0.0, 0.0, 0.0]),
        (half, half, 0.5 * hole.bottom),
    )
    return body
