"""The lab's insertion physics: the options for a stacked-plate hole and a compliant grip.

Kramberger et al. 2016 vary the hole depth in 2 cm steps; a lab builds such a hole from a
stack of plates (:mod:`sim.insertion.plate_stack`: seams, bore offsets, ISO tolerances) of
the paper's materials (:mod:`sim.insertion.plate_materials`: the friction of each peg-on-plate
pair and its sources), and holds the peg in a gripper in which it can tilt
(:mod:`sim.insertion.compliant_grip`). This module holds the options that switch them on
(:class:`PhysicsOptions`, the presets :data:`LAB`, :data:`LAB_ALUMINIUM`, :data:`PRESETS`,
the swept ranges), the environment built with them (:class:`PhysicsInsertionEnv`,
:func:`make_env`) and re-exports the names of those three modules. Every option is off by
default: ``PhysicsOptions()`` is the plain bore of :mod:`sim.insertion.holes` and the rigid
tool of ``models/lwr4.xml`` / ``models/ur5.xml``.

- The fixture's lateral stiffness (``fixture_stiffness``, N/m, the hole block's mounting,
  :class:`sim.insertion.env.InsertionEnv`): default 2e4 N/m, an **assumption** inside the
  range Wilson and Pham measured for peg-and-hole pairs of rubber, plastic, wood and
  aluminium (10-100 N/mm, i.e. 1e4-1e5 N/m: L. Y. J. Wilson, Q.-C. Pham, "Robotic assembly
  across multiple contact stiffnesses with robust force controllers", arXiv:2003.03047,
  2020); swept over that range (:data:`FIXTURE_STIFFNESS_SWEEP`).
- The environment differences of issue 19 (items 7, 8), off by default: ``hole_offset``
  (m, the hole displaced laterally from where the library was demonstrated, as in the
  iterative learning of Abu-Dakka et al. 2015) and ``command_latency_s`` (s, the UR5's
  command path; no document gives its value: swept, :data:`COMMAND_LATENCY_SWEEP`).
- The grip's rotational stiffness has no source either: swept,
  :data:`GRIP_STIFFNESS_SWEEP`.

Measured (``tests/test_plates.py``, LWR-4, 8 cm plate stack, tool tilted 20 mrad about x,
descending at 1 cm/s). Aluminium plates (mu 0.265): the rigid peg wedges (two-point contact)
and is stopped by the 150 N force limit 3.4 cm in (3.5 cm with a 1000 N·m/rad grip); in a
200 or 50 N·m/rad grip it tilts back and reaches 6 cm (axial peaks 145 and 119 N). ABS plates
(the paper's, mu 0.36): every grip wedges, stopped at 3.3 (rigid), 3.4 (1000), 3.5 (200) and
3.7 cm (50 N·m/rad). At 5 mrad every grip passes on either material.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import mujoco

from asm.checks import check_scalar
from sim.insertion.command_latency import check_latency
from sim.insertion.compliant_grip import (
    GRIP_STIFFNESS_SWEEP,
    MAX_GRIP_STIFFNESS,
    add_compliant_grip,
)
from sim.insertion.env import InsertionEnv
from sim.insertion.env_arguments import check_hole_offset, check_seed
from sim.insertion.holes import SOLREF
from sim.insertion.plate_materials import (
    FRICTION_PAIRS,
    FRICTION_SOURCES,
    PAPER_MATERIALS,
    pair_friction,
)
from sim.insertion.plate_stack import (
    MAX_PLATES,
    MIN_TOP_PLATE,
    PLATE_THICKNESS,
    POSITION_TOLERANCE,
    THICKNESS_TOLERANCE,
    PlateLayout,
    add_plate_hole,
    plate_layout,
)
from sim.insertion.scene import (
    FIXTURE_STIFFNESS,
    MAX_FIXTURE_STIFFNESS,
    check_choice,
)

__all__ = [
    "BOTTOM_TIMECONST_SWEEP",
    "COMMAND_LATENCY_SWEEP",
    "FIXTURE_STIFFNESS_SWEEP",
    "FRICTION_PAIRS",
    "FRICTION_SOURCES",
    "GRIP_STIFFNESS_SWEEP",
    "HOLE_OFFSET_SWEEP",
    "LAB",
    "LAB_ALUMINIUM",
    "LANDING_SPEED_SWEEP",
    "MAX_GRIP_STIFFNESS",
    "MAX_PLATES",
    "MAX_VARIABILITY",
    "MIN_TOP_PLATE",
    "PAPER_MATERIALS",
    "PLATE_THICKNESS",
    "POSITION_TOLERANCE",
    "PRESETS",
    "PRESS_TIME_SWEEP",
    "THICKNESS_TOLERANCE",
    "PhysicsInsertionEnv",
    "PhysicsOptions",
    "PlateLayout",
    "add_compliant_grip",
    "add_plate_hole",
    "make_env",
    "pair_friction",
    "plate_layout",
]

#: the fixture stiffness the sensitivity study sweeps (N/m): the 10-100 N/mm that Wilson and
#: Pham (arXiv:2003.03047, 2020) measured over rubber, plastic, wood and aluminium pairs
FIXTURE_STIFFNESS_SWEEP = (1.0e4, 2.0e4, 5.0e4, 1.0e5)
#: the UR5 command latencies the sensitivity study sweeps (s): 0-40 ms (issue 19, item 8;
#: 0-2 periods of the 50 Hz loop; users measured 34-35 ms with servoj, no driver documents it)
COMMAND_LATENCY_SWEEP = (0.0, 0.01, 0.02, 0.03, 0.04)
#: the reactive teacher's landing speeds the sensitivity study sweeps (fraction of its pace)
LANDING_SPEED_SWEEP = (1.0, 0.5, 0.25, 0.1)
#: the reactive teacher's nominal dwells on the bottom the sensitivity study sweeps (s)
PRESS_TIME_SWEEP = (0.1, 0.2, 0.5, 1.0)
#: the bottom's contact time constants the sensitivity study sweeps (s; MuJoCo solref[0])
BOTTOM_TIMECONST_SWEEP = (0.002, 0.005, 0.01, 0.02)
#: hole offsets (m, along world x) for the K5 setting: from none to the 2 mm entry chamfer
#: (beyond it a peg aimed at the demonstrated pose lands on the top face); Abu-Dakka et al.
#: 2015's own displacement could not be found in the searchable sources (an assumption, swept)
HOLE_OFFSET_SWEEP = (0.0, 0.0005, 0.001, 0.002)
#: the reactive teacher's nominal dwell on the bottom (s; an assumption): the nominal of
#: ``sim.insertion.teacher.SPREADS["press_time"]`` (that module imports this one; a test
#: checks the two agree)
REACTIVE_PRESS_TIME = 0.2
#: largest scale of the reactive teacher's spreads (10 x the lab's)
MAX_VARIABILITY = 10.0


@dataclass(frozen=True)
class PhysicsOptions:
    """Optional physics of the insertion (all off by default: the plain bore, rigid grip).

    Parameters
    ----------
    fixture : {"bore", "plates"}, default="bore"
        The plain bore of :func:`sim.insertion.holes.add_hole`, or stacked plates.
    fixture_seed : int, default=0
        Seeds the plates' thickness errors and offsets.
    plate_thickness, thickness_tolerance, position_tolerance : float
        See :func:`plate_layout` (m).
    plate_material : {"matched", "aluminium", "wood", "plastic"}, default="matched"
        Material of the plates; the friction is the pair's with the peg's material.
        ``"matched"``: the peg's own material, as in Kramberger et al. 2016 (ABS plates for
        the LWR-4's ABS peg, wooden plates for the UR5's wooden peg).
    friction_where : float, default=0.5
        Position in the pair's handbook range (0 ... 1), see :func:`pair_friction`.
    grip_stiffness : float or None, default=None
        Rotational stiffness of the grip (N·m/rad); ``None``: the peg is rigid in the tool.
    grip_damping_ratio : float, default=0.7
    teacher : {"scripted", "reactive"}, default="scripted"
        The demonstrator: :mod:`sim.insertion.demonstrator` or :mod:`sim.insertion.teacher`.
    variability : float, default=1.0
        Scale of the reactive teacher's trial-to-trial spreads (0: none).
    fixture_stiffness : float or None, default=2e4
        Lateral stiffness of the hole block's mounting (N/m, ``InsertionEnv``'s argument):
        an assumption inside the 1e4-1e5 N/m of Wilson and Pham 2020, swept
        (:data:`FIXTURE_STIFFNESS_SWEEP`); ``None``: rigid. An explicit ``fixture_stiffness``
        keyword of :func:`make_env` takes precedence.
    hole_offset : (float, float), default=(0, 0)
        Lateral displacement of the hole from its demonstrated pose (m, world x and y, each
        up to 1 cm), see :class:`sim.insertion.env.InsertionEnv`.
    command_latency_s : float, default=0
        Command latency of the robot's control path (s, a multiple of 1 ms, up to 0.5 s),
        see :class:`sim.insertion.env.InsertionEnv`; swept (:data:`COMMAND_LATENCY_SWEEP`).
    landing_speed : float, default=1.0
        The reactive teacher's pace left at the bottom, as a fraction of its pace, in
        [0.05, 1]; 1: it does not brake (an assumption, :mod:`sim.insertion.teacher`).
        Swept (:data:`LANDING_SPEED_SWEEP`). Needs ``teacher="reactive"``.
    press_time : float, default=0.2
        The reactive teacher's nominal dwell on the bottom (s, 0.05 ... 2; the default is an
        assumption, :data:`sim.insertion.teacher.SPREADS`). Swept (:data:`PRESS_TIME_SWEEP`).
        Another value needs ``teacher="reactive"``.
    bottom_timeconst : float, default=0.002
        Time constant of the hole bottom's contact (MuJoCo ``solref[0]``, s, 0.001 ... 0.05;
        the default is every fixture box's, :data:`sim.insertion.holes.SOLREF`): larger is
        a softer base. MuJoCo's contact stiffness per unit effective mass goes as
        ``1 / (timeconst^2 dampratio^2)``, so 0.005 s is about 6x and 0.02 s 100x softer.
        Swept (:data:`BOTTOM_TIMECONST_SWEEP`).

    Examples
    --------
    >>> from sim.insertion.plates import LAB, PhysicsOptions
    >>> print(PhysicsOptions().fixture, LAB.fixture, LAB.teacher)
    bore plates reactive
    >>> print(LAB.with_(grip_stiffness=200.0).grip_stiffness, PhysicsOptions.coerce("lab") == LAB)
    200.0 True
    """

    fixture: str = "bore"
    fixture_seed: int = 0
    plate_thickness: float = PLATE_THICKNESS
    thickness_tolerance: float = THICKNESS_TOLERANCE
    position_tolerance: float = POSITION_TOLERANCE
    plate_material: str = "matched"
    friction_where: float = 0.5
    grip_stiffness: float | None = None
    grip_damping_ratio: float = 0.7
    teacher: str = "scripted"
    variability: float = 1.0
    fixture_stiffness: float | None = FIXTURE_STIFFNESS
    hole_offset: tuple[float, float] = (0.0, 0.0)
    command_latency_s: float = 0.0
    landing_speed: float = 1.0
    press_time: float = REACTIVE_PRESS_TIME
    bottom_timeconst: float = SOLREF[0]

    def __post_init__(self) -> None:
        """Validate every field (TypeError / ValueError naming the field).

        Ranges: those of :func:`plate_layout` for the plate fields, ``plate_material`` one
        of the handbook pairs' plates, ``friction_where`` in [0, 1], ``grip_stiffness`` in
        (0, :data:`MAX_GRIP_STIFFNESS`] or None, ``grip_damping_ratio`` in [0, 10],
        ``variability`` in [0, :data:`MAX_VARIABILITY`], ``fixture_seed`` a non-negative int,
        ``fixture_stiffness`` in (0, ``MAX_FIXTURE_STIFFNESS``] or None, ``hole_offset``
        two finite numbers each up to ``MAX_HOLE_OFFSET`` (stored as a tuple of floats),
        ``command_latency_s`` a multiple of 1 ms in [0, ``MAX_COMMAND_LATENCY``].
        """
        check_choice("fixture", self.fixture, ("bore", "plates"))
        check_choice("teacher", self.teacher, ("scripted", "reactive"))
        plates = ("matched", *sorted({k[1] for k in FRICTION_PAIRS}))
        check_choice("plate_material", self.plate_material, plates)
        if self.fixture_stiffness is not None:
            check_scalar(self.fixture_stiffness, "fixture_stiffness", high=MAX_FIXTURE_STIFFNESS)
        object.__setattr__(self, "hole_offset", check_hole_offset(self.hole_offset))
        check_latency(self.command_latency_s)
        check_seed(self.fixture_seed, "fixture_seed")
        check_scalar(self.plate_thickness, "plate_thickness", low=0.005, high=0.1, low_open=False)
        tol = 0.1 * float(self.plate_thickness)
        check_scalar(self.thickness_tolerance, "thickness_tolerance", high=tol, low_open=False)
        check_scalar(self.position_tolerance, "position_tolerance", high=2e-3, low_open=False)
        check_scalar(self.friction_where, "friction_where", high=1.0, low_open=False)
        check_scalar(self.variability, "variability", high=MAX_VARIABILITY, low_open=False)
        check_scalar(self.grip_damping_ratio, "grip_damping_ratio", high=10.0, low_open=False)
        if self.grip_stiffness is not None:
            check_scalar(self.grip_stiffness, "grip_stiffness", high=MAX_GRIP_STIFFNESS)
        check_scalar(self.landing_speed, "landing_speed", low=0.05, high=1.0, low_open=False)
        check_scalar(self.press_time, "press_time", low=0.05, high=2.0, low_open=False)
        changed = self.landing_speed != 1.0 or self.press_time != REACTIVE_PRESS_TIME
        if self.teacher != "reactive" and changed:
            raise ValueError(
                "landing_speed, press_time: the reactive teacher's (teacher='reactive'); "
                f"got teacher={self.teacher!r} with landing_speed={self.landing_speed!r}, "
                f"press_time={self.press_time!r}"
            )
        check_scalar(
            self.bottom_timeconst, "bottom_timeconst", low=0.001, high=0.05, low_open=False
        )

    @property
    def is_default(self) -> bool:
        """True when the environment is the unchanged default one."""
        return (
            self.fixture == "bore"
            and self.grip_stiffness is None
            and self.fixture_stiffness == FIXTURE_STIFFNESS
            and self.hole_offset == (0.0, 0.0)
            and self.command_latency_s == 0.0
            and self.bottom_timeconst == SOLREF[0]
        )

    def plate_material_for(self, peg_material: str) -> str:
        """Return the plates' material for a peg of ``peg_material`` (``"matched"``: the same)."""
        return peg_material if self.plate_material == "matched" else self.plate_material

    def with_(self, **changes: Any) -> PhysicsOptions:
        """Return a copy with ``changes`` (field names as keywords)."""
        return replace(self, **changes)

    @classmethod
    def coerce(cls, physics: PhysicsOptions | dict | str | None) -> PhysicsOptions:
        """Accept ``None`` (the plain bore), a name of :data:`PRESETS`, a dict or an instance."""
        if physics is None:
            return cls()
        if isinstance(physics, cls):
            return physics
        if isinstance(physics, str):
            if physics not in PRESETS:
                raise ValueError(f"physics: expected one of {sorted(PRESETS)}, got {physics!r}")
            return PRESETS[physics]
        if isinstance(physics, dict):
            unknown = sorted(set(physics) - set(cls.__dataclass_fields__), key=str)
            if unknown:
                raise TypeError(
                    f"physics: unknown PhysicsOptions field(s) {unknown}; expected some of "
                    f"{sorted(cls.__dataclass_fields__)}"
                )
            return cls(**physics)
        raise ValueError(
            f"physics: expected PhysicsOptions, a preset name, a dict or None, got {physics!r}"
        )


LAB = PhysicsOptions(fixture="plates", teacher="reactive")
"""The lab's insertion: the stacked-plate hole (ISO 2768-m thickness, ISO 286 H7/g6 offsets,
chamfer) of the paper's materials (ABS plates for the LWR-4's ABS peg, wooden plates for the
UR5's wooden peg, ``plate_material="matched"``; friction of :data:`FRICTION_PAIRS`) and the
teacher that slows where the force rises, rigid grip. The
default of the insertion experiment (:func:`sim.insertion.experiment.run_insertion_experiment`,
``asm insertion``, ``asm reproduce``) and the base point of :mod:`sim.insertion.sensitivity`."""

LAB_ALUMINIUM = LAB.with_(plate_material="aluminium")
"""The lab's insertion as it was before issue 19: the same plates made of aluminium (the
friction of a plastic or wooden peg on metal), kept for comparison."""

PRESETS: dict[str, PhysicsOptions] = {
    "lab": LAB,
    "lab_aluminium": LAB_ALUMINIUM,
    "bore": PhysicsOptions(),
}
"""Named physics (``physics="lab"`` / ``"lab_aluminium"`` / ``"bore"``; ``--physics`` of ``asm
insertion``): ``"bore"`` is the plain bore with the scripted teacher, kept for comparison;
``"lab_aluminium"`` the lab's plates in aluminium (the default before issue 19)."""


def make_env(
    robot: str = "lwr4",
    peg: str = "round",
    depth: float = 0.13,
    seed: int = 0,
    physics: PhysicsOptions | dict | None = None,
    **env_kwargs: Any,
):
    """Build the insertion environment with optional physics.

    Parameters
    ----------
    robot, peg, depth, seed
        As in :class:`sim.insertion.env.InsertionEnv`.
    physics : PhysicsOptions or dict, optional
        Default (or ``None``): exactly ``InsertionEnv(robot, peg, depth=depth, seed=seed)``.
    **env_kwargs
        Passed to the environment.

    Returns
    -------
    sim.insertion.env.InsertionEnv

    Examples
    --------
    >>> from sim.insertion.plates import LAB, make_env
    >>> env = make_env("lwr4", "round", depth=0.13, physics=LAB)  # doctest: +SKIP
    >>> obs = env.reset()  # doctest: +SKIP
    """
    opts = PhysicsOptions.coerce(physics)
    if opts.is_default:
        return InsertionEnv(robot, peg, depth=depth, seed=seed, **env_kwargs)
    return PhysicsInsertionEnv(robot, peg, depth=depth, seed=seed, physics=opts, **env_kwargs)


class PhysicsInsertionEnv(InsertionEnv):
    """:class:`InsertionEnv` with a plate fixture and/or a compliant grip.

    The scene is built once, by the base class, with this class's fixture options
    (:meth:`_fixture_options`: the plates and their friction, the grip), the bottom's
    contact time constant (:meth:`_tune_model`) and no contact culling with a compliant
    grip (:meth:`_culling_allowed`); the limits, control rate, geometry checks, sensor, IK
    and pre-insertion pose (with its reachability check) are the base class's.
    """

    def __init__(self, robot, peg, *, physics: PhysicsOptions, **kw: Any) -> None:
        self.physics = physics
        kw.setdefault("fixture_stiffness", physics.fixture_stiffness)
        kw.setdefault("hole_offset", physics.hole_offset)
        kw.setdefault("command_latency_s", physics.command_latency_s)
        super().__init__(robot, peg, **kw)

    def _fixture_options(self) -> dict:
        physics = self.physics
        layout = mu = None
        if physics.fixture == "plates":
            layout = plate_layout(
                self.depth,
                physics.fixture_seed,
                plate_thickness=physics.plate_thickness,
                thickness_tolerance=physics.thickness_tolerance,
                position_tolerance=physics.position_tolerance,
            )
            self.plate_material = physics.plate_material_for(self.material)
            mu = pair_friction(self.material, self.plate_material, physics.friction_where)
        else:
            self.plate_material = None
        self.plate_layout, self.plate_friction = layout, mu
        return {
            "plates": layout,
            "plate_friction": mu,
            "grip_stiffness": physics.grip_stiffness,
            "grip_damping_ratio": physics.grip_damping_ratio,
        }

    def _tune_model(self, model: mujoco.MjModel) -> None:
        if self.physics.bottom_timeconst != SOLREF[0]:
            bottom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "hole_bottom")
            if bottom < 0:
                raise RuntimeError("bottom_timeconst: the scene has no geom 'hole_bottom'")
            model.geom_solref[bottom, 0] = self.physics.bottom_timeconst

    def _culling_allowed(self) -> bool:
        return self.physics.grip_stiffness is None
