"""Simulated environments, controllers, demonstrators and experiments for :mod:`asm`.

``sim`` depends on :mod:`asm`; :mod:`asm` never imports ``sim``. One package per experiment
(:mod:`sim.insertion`, :mod:`sim.pushing`), the parts they share beside them (robot
descriptions in :mod:`sim.robots`, inverse kinematics in :mod:`sim.ik`, faults and safety
limits in :mod:`sim.faults`, video in :mod:`sim.video`). Public names are loaded lazily so
that ``import sim`` loads neither MuJoCo nor pymunk until an environment is asked for.
"""

from __future__ import annotations

from asm.lazy import lazy_exports

# public name -> module that defines it
_EXPORTS: dict[str, str] = {
    # environments
    "InsertionEnv": "sim.insertion.env",
    "BaxterPushingEnv": "sim.pushing.baxter_env",
    "PlanarPushingEnv": "sim.pushing.planar_env",
    "MujocoPushingEnv": "sim.pushing.mujoco_env",
    # robots: a shipped arm or any MJCF arm file (RobotDescription.from_mjcf)
    "RobotDescription": "sim.robots.arms",
    # faults and limits
    "SimulationFault": "sim.faults",
    "SafetyStop": "sim.faults",
    "SafetyLimits": "sim.faults",
    # demonstrators and execution
    "record_library": "sim.insertion.demonstrator",
    "execute": "sim.insertion.execution",
    "execute_push": "sim.pushing.demonstrator",
    "build_pushing_skill": "sim.pushing.demonstrator",
    # experiment entry points
    "run_insertion_experiment": "sim.insertion.experiment",
    "run_pushing_experiment": "sim.pushing.experiment",
}

__all__ = sorted(_EXPORTS)


__getattr__, __dir__ = lazy_exports("sim", _EXPORTS, globals())
