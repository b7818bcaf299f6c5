"""The insertion experiment's configuration: its depths, conditions and knobs.

Shared by :mod:`sim.insertion.experiment` (which re-exports it), :mod:`sim.insertion.runs`
and the scorers, so that the runs need no import of the experiment that dispatches them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from asm.phase import ALPHA_S_DEFAULT

__all__ = ["EVAL_DEPTHS", "FIG_DEPTH", "LIBRARY_DEPTHS", "ROBOTS_PEGS", "ExperimentConfig"]

LIBRARY_DEPTHS = tuple(round(0.16 + d, 4) for d in (0.0, -0.02, -0.04, -0.06, -0.08, -0.10, -0.12))
EVAL_DEPTHS = tuple(round(0.16 + d, 4) for d in (-0.01, -0.03, -0.05, -0.07, -0.09, -0.11))
ROBOTS_PEGS = (("lwr4", "round"), ("lwr4", "square"), ("ur5", "round"))
FIG_DEPTH = 0.13


@dataclass
class ExperimentConfig:
    """Knobs of the experiment (defaults: the full protocol).

    Examples
    --------
    >>> from sim.insertion.config import ExperimentConfig
    >>> config = ExperimentConfig()
    >>> print(config.library_depths, config.eval_depths[:2], config.methods)
    (0.16, 0.14, 0.12, 0.1, 0.08, 0.06, 0.04) (0.15, 0.13) ('lwr', 'nearest')
    """

    robots_pegs: tuple = ROBOTS_PEGS
    library_depths: tuple = LIBRARY_DEPTHS
    eval_depths: tuple = EVAL_DEPTHS
    methods: tuple = ("lwr", "nearest")
    schemes: tuple = ("cartesian_admittance",)
    alpha_s: float = ALPHA_S_DEFAULT
    ilc_depth: float = FIG_DEPTH
    ilc_repetitions: int = 4
    ilc_gain: float = 0.5
    ilc_n_basis: int = 20
    ilc_forgetting: float = 0.1
    fig_depth: float = FIG_DEPTH
    seed: int = 0
    joint_k1: float = 0.05
    dmp_alpha_z: float = 200.0
    dmp_n_basis: int = 50
    physics: Any = None
    recording: str | None = None
