"""The 5 kg box of Girgin and Ugur with 20 batteries inside: its mass distribution.

Girgin and Ugur, §III-A: "a 5 kg box with 9.5cm height and 8x8cm^2 surface area"; §III-F:
"inhomogeneities in the shape and the weight of the box (it includes 20 batteries inside)".
The paper gives neither the battery type nor the layout. The numbers used here:

- Cell: IEC LR6 ("AA") alkaline, 14.5 mm diameter, 50.5 mm long, 23 g (Energizer E91
  product datasheet: 14.5 mm max diameter, 50.5 mm max height, 23 g typical weight). It is
  the common size of which 20 fit the box's 8 x 8 x 9.5 cm in one upright layer: 20 LR20
  ("D", 34.2 x 61.5 mm) or LR14 ("C", 26.2 x 50 mm) cells do not fit.
- Layout: one upright layer of 4 x 5 cells (58 x 72.5 mm) standing on the box floor, the
  cluster shifted inside the interior by ``shift`` (a fraction of its free play, in
  [-1, 1] along the box's x and y): the swept / seeded centre-of-mass variable.
- The paper's numbers do not close: 20 AA cells weigh 0.46 kg, and no common cell that
  fits 20 times in 0.61 L reaches 5 kg (that would need 250 g per 30 cm^3 cell, 8.2 g/cm^3,
  while alkaline cells have about 2.8 g/cm^3). The rest of the 5 kg (4.54 kg with AA
  cells: the box, packing and whatever else it holds) is modelled as uniform over the box.
  ``cell_mass`` is a documented range: 23 g (AA, as built) to 250 g (the 20 cells carry all
  of the 5 kg: the most inhomogeneous box the stated numbers allow).

:func:`battery_box_inertia` gives the closed form (centre of mass and inertia about it);
:func:`add_batteries` puts the cells into a MuJoCo spec as massive, non-colliding
cylinders, so that MuJoCo computes the box body's inertia from its geoms;
``tests/test_series_elastic.py`` checks the two agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

__all__ = [
    "AA_DIAMETER",
    "AA_LENGTH",
    "AA_MASS",
    "BOX_HALF",
    "BOX_TOTAL_MASS",
    "BatteryLayout",
    "add_batteries",
    "battery_box_inertia",
    "cell_centres",
]

#: IEC LR6 (AA) cell: diameter (m), length (m), mass (kg); Energizer E91 datasheet.
AA_DIAMETER, AA_LENGTH, AA_MASS = 0.0145, 0.0505, 0.023
#: Half extents of the box (m) and its total mass (kg): Girgin and Ugur, §III-A.
BOX_HALF = np.array([0.04, 0.04, 0.0475])
BOX_TOTAL_MASS = 5.0
#: Wall thickness of the box (m): 3 mm single-wall corrugated board (a C-flute board is
#: 3.6-4 mm, a B-flute 2.5-3 mm); it bounds the cells' free play only.
WALL = 0.003


@dataclass(frozen=True)
class BatteryLayout:
    """20 cells in one upright 4 x 5 layer on the box floor.

    Parameters
    ----------
    shift : tuple of float, default=(0.0, 0.0)
        Position of the cell cluster in its free play along the box's x and y, each in
        [-1, 1] (0: centred; +-1: against a wall).
    cell_mass : float, default=0.023
        Mass of one cell (kg), in [0.023, 0.25] (see the module notes).
    n_x, n_y : int, default=4, 5
        Cells along the box's x and y (``n_x n_y = 20``).

    Examples
    --------
    >>> from sim.pushing.box import BatteryLayout, battery_box_inertia, cell_centres
    >>> layout = BatteryLayout()
    >>> print(cell_centres(layout).shape, round(20 * layout.cell_mass, 3))
    (20, 3) 0.46
    """

    shift: tuple[float, float] = (0.0, 0.0)
    cell_mass: float = AA_MASS
    n_x: int = 4
    n_y: int = 5

    def __post_init__(self) -> None:
        """Check the shift, the cell mass and that the layer fits (each error names its field)."""
        from asm.checks import check_int, check_scalar

        shift = self.shift
        if isinstance(shift, str | bytes) or np.ndim(shift) != 1 or len(shift) != 2:
            raise ValueError(f"shift: expected two fractions in [-1, 1], got {shift!r}")
        for v in shift:
            check_scalar(v, "shift", low=-1.0, high=1.0, low_open=False)
        check_scalar(
            self.cell_mass, "cell_mass", low=AA_MASS - 1e-12, high=0.25, low_open=False, unit="kg"
        )
        check_int(self.n_x, "n_x", low=1, high=20)
        check_int(self.n_y, "n_y", low=1, high=20)
        if self.n_x * self.n_y != 20:
            raise ValueError(f"n_x, n_y: expected 20 cells, got {self.n_x} x {self.n_y}")
        if max(self.free_play) < 0 or min(self.free_play) < 0:
            raise ValueError(f"n_x, n_y: {self.n_x} x {self.n_y} cells do not fit the box")

    @property
    def free_play(self) -> NDArray[np.float64]:
        """Half the room (m) the cluster can move along the box's x and y."""
        inner = 2 * (BOX_HALF[:2] - WALL)
        size = AA_DIAMETER * np.array([self.n_x, self.n_y])
        return 0.5 * (inner - size)

    @property
    def rest_mass(self) -> float:
        """The part of the 5 kg that is not the cells (kg), uniform over the box."""
        return BOX_TOTAL_MASS - 20 * self.cell_mass


def cell_centres(layout: BatteryLayout) -> NDArray[np.float64]:
    """Centres (20, 3) of the cells in the box frame (m; origin at the box centre, z up).

    Examples
    --------
    >>> import numpy as np
    >>> from sim.pushing.box import BatteryLayout, cell_centres
    >>> np.round(cell_centres(BatteryLayout()).mean(axis=0)[:2], 6) + 0.0  # centred
    array([0., 0.])
    """
    d = AA_DIAMETER
    gx = (np.arange(layout.n_x) - 0.5 * (layout.n_x - 1)) * d
    gy = (np.arange(layout.n_y) - 0.5 * (layout.n_y - 1)) * d
    off = np.asarray(layout.shift, float) * layout.free_play
    X, Y = np.meshgrid(gx + off[0], gy + off[1], indexing="ij")
    z = -BOX_HALF[2] + WALL + 0.5 * AA_LENGTH
    return np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, z)])


def battery_box_inertia(
    layout: BatteryLayout,
) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Closed-form mass, centre of mass and inertia of the box with its cells.

    The rest mass is a uniform solid box (``m (b^2 + c^2) / 12`` ...), each cell a solid
    cylinder along z (``m r^2 / 2`` about its axis, ``m (3 r^2 + h^2) / 12`` across),
    moved to the common centre of mass by the parallel-axis theorem.

    Parameters
    ----------
    layout : BatteryLayout

    Returns
    -------
    mass : float
        5 kg.
    com : ndarray of shape (3,)
        Centre of mass in the box frame (m).
    inertia : ndarray of shape (3, 3)
        Inertia tensor about the centre of mass, box axes (kg m^2).

    Examples
    --------
    >>> import numpy as np
    >>> from sim.pushing.box import BatteryLayout, battery_box_inertia
    >>> mass, com, inertia = battery_box_inertia(BatteryLayout(shift=(1.0, 0.0)))  # cells at +x
    >>> print(round(mass, 3), np.round(com * 1e3, 1) + 0.0, inertia.shape)  # kg, mm
    5.0 [ 0.7  0.  -1.8] (3, 3)
    """
    c = cell_centres(layout)
    mr, mc = layout.rest_mass, layout.cell_mass
    mass = mr + 20 * mc
    com = mc * c.sum(axis=0) / mass
    a, b, h = 2 * BOX_HALF
    inertia = np.diag(mr / 12 * np.array([b * b + h * h, a * a + h * h, a * a + b * b]))
    inertia += mr * _shift_term(-com)
    r, L = 0.5 * AA_DIAMETER, AA_LENGTH
    i_cell = np.diag(mc * np.array([(3 * r * r + L * L) / 12, (3 * r * r + L * L) / 12, r * r / 2]))
    for p in c:
        inertia += i_cell + mc * _shift_term(p - com)
    return float(mass), com, inertia


def _shift_term(d: NDArray[np.float64]) -> NDArray[np.float64]:
    """Parallel-axis term ``|d|^2 I - d d^T`` (m^2) of a unit mass at offset ``d``."""
    return float(d @ d) * np.eye(3) - np.outer(d, d)


def add_batteries(spec: mujoco.MjSpec, layout: BatteryLayout, body: str = "box") -> None:
    """Put the cells into the box body of ``spec`` and give its geom the rest mass.

    The cells are cylinders with their mass, ``contype = conaffinity = 0`` (they add inertia
    only; the box geom keeps all contacts), in the visual group 2.

    Parameters
    ----------
    spec : mujoco.MjSpec
        The pushing scene's spec (edited in place).
    layout : BatteryLayout
    body : str, default="box"
        Name of the box body, whose geom ``box_geom`` is the outer box.

    Examples
    --------
    >>> import mujoco
    >>> from sim.models import model_path
    >>> from sim.pushing.box import BatteryLayout, add_batteries
    >>> spec = mujoco.MjSpec.from_file(str(model_path("baxter_push_scene.xml")))
    >>> add_batteries(spec, BatteryLayout())
    >>> print(spec.compile().ngeom)
    42
    """
    b = spec.body(body)
    if b is None:
        raise ValueError(f"body: no body {body!r} in the spec")
    g = spec.geom("box_geom")
    g.mass = layout.rest_mass
    for i, p in enumerate(cell_centres(layout)):
        cell = b.add_geom()
        cell.name = f"box_cell_{i}"
        cell.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        cell.size = [0.5 * AA_DIAMETER, 0.5 * AA_LENGTH, 0.0]
        cell.pos = p
        cell.mass = layout.cell_mass
        cell.contype = 0
        cell.conaffinity = 0
        cell.group = 2
        cell.rgba = [0.85, 0.75, 0.2, 1.0]
