"""Variance-aware admittance on the peg-in-hole task (Kramberger et al. 2016, §III-C).

The admittance law of eqs. 14-15 with gains that follow the sensory model's uncertainty
(:class:`asm.admittance.AdmittanceAdapter`, options ``variance_scaling`` and ``deadband_k``):
:class:`VarianceAwareAdmittance` is an execution scheme (:mod:`sim.insertion.schemes`) that
passes the predicted standard deviation at the current progress to every adapter step. The
LWR model has no uncertainty of its own; :func:`asm.skill.wrench_std` estimates it from the
library (the tricube-weighted spread of the neighbouring demonstrations around the
generalized profile).

:func:`run_insertion_variance` executes the generalized skill at held-out depths, one
library per seed, with each variant of :data:`VARIANTS`; one row per execution.
``sigma_ref`` of the scaling is, per channel, the mean predicted standard deviation over
the movement at the query (so the gain is halved where the model is as unsure as it is on
average, and the full gain is approached where it is sure); the torque channels use their
own mean (N·m), and a channel whose mean is below 1e-6 keeps its gain (``sigma_ref`` 1e-6
floor, then ``sigma / sigma_ref`` is that channel's own relative spread).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from asm.admittance import AdmittanceAdapter
from asm.phase import ALPHA_S_DEFAULT
from sim.insertion.schemes import CartesianAdmittance

__all__ = [
    "DEADBAND_K",
    "EVAL_DEPTHS",
    "VARIANTS",
    "VarianceAwareAdmittance",
    "run_insertion_variance",
    "variant_adapter",
]

#: The variants compared: constant gains (the experiment's), the inverse-variance scaling,
#: the k-sigma dead-band (per channel).
VARIANTS = ("constant", "inverse", "deadband")

#: Width of the dead-band in standard deviations.
DEADBAND_K = 1.0

#: Floor of ``sigma_ref`` (N, N·m) for channels the model is (almost) certain of.
SIGMA_REF_FLOOR = 1e-6


class VarianceAwareAdmittance(CartesianAdmittance):
    """:class:`CartesianAdmittance` whose adapter receives ``sigma(s)`` at every step.

    Parameters
    ----------
    adapter : AdmittanceAdapter
        The admittance law, with ``variance_scaling`` and/or ``deadband_k`` set (or neither:
        then ``sigma`` is ignored and the scheme is :class:`CartesianAdmittance`).
    std : callable
        ``sigma(s)`` -> ndarray of shape (6,): the predicted standard deviation of the
        tool-frame wrench (N, N·m) at progress ``s`` (e.g. :func:`asm.skill.wrench_std`).

    Examples
    --------
    >>> from asm import AdmittanceAdapter
    >>> from sim.insertion.variance import VarianceAwareAdmittance
    >>> adapter = AdmittanceAdapter(variance_scaling="inverse")
    >>> scheme = VarianceAwareAdmittance(adapter, std=lambda s: [1.0] * 6)  # sigma(s): 1 N, 1 N m
    >>> scheme.name
    'cartesian_admittance'
    """

    name = "cartesian_admittance"

    def __init__(self, adapter: AdmittanceAdapter, std: Callable[[float], Any]) -> None:
        super().__init__(adapter=adapter, std=std)


def variant_adapter(robot: str, variant: str, std: Callable[[Any], Any]) -> AdmittanceAdapter:
    """Return the robot's admittance law (:func:`sim.insertion.runs.default_adapter`) for a variant.

    Parameters
    ----------
    robot : {"lwr4", "ur5"}
    variant : {"constant", "inverse", "deadband"}
        :data:`VARIANTS`.
    std : callable
        ``sigma(s)`` of the skill; ``sigma_ref`` is its mean over ``s`` (module notes).

    Returns
    -------
    AdmittanceAdapter

    Examples
    --------
    >>> from sim.insertion.variance import variant_adapter
    >>> adapter = variant_adapter("lwr4", "inverse", std=lambda s: [1.0] * 6)
    >>> print(adapter.variance_scaling)
    inverse
    """
    from sim.insertion.runs import default_adapter

    if variant not in VARIANTS:
        raise ValueError(f"variant: expected one of {VARIANTS}, got {variant!r}")
    base = default_adapter(robot)
    if variant == "constant":
        return base
    ref = np.maximum(np.asarray(std(np.linspace(0.0, 1.0, 201))).mean(axis=0), SIGMA_REF_FLOOR)
    extra = (
        {"variance_scaling": "inverse", "sigma_ref": ref}
        if variant == "inverse"
        else {"deadband_k": DEADBAND_K}
    )
    return AdmittanceAdapter(
        stiffness=base.k[:3],
        damping=base.d[:3],
        mass=base.m[:3],
        rot_stiffness=base.k[3:],
        rot_damping=base.d[3:],
        rot_mass=base.m[3:],
        integral_gain=base.ki[:3],
        rot_integral_gain=base.ki[3:],
        wrench_on=base.wrench_on,
        max_offset=base.max_offset,
        **extra,
    )


def variant_run(
    robot: str,
    peg: str,
    depth: float,
    variant: str,
    movement: Any,
    model: Any,
    library: Any,
    seed: int,
    alpha_s: float = ALPHA_S_DEFAULT,
) -> dict[str, Any]:
    """Execute the skill at one depth with one variant; return its row.

    Returns
    -------
    dict
        ``experiment`` ("insertion"), ``seed``, ``variant``, ``depth_cm``, ``force_rmse_N``
        (against its own reference), ``relative_duration``, ``peak_force_N``, ``success``,
        ``protective_stop``, ``stopped`` (any early end), ``mean_sigma_N`` (mean predicted
        force standard deviation along the movement).
    """
    from asm.skill import Skill, wrench_std
    from sim.insertion.execution import execute
    from sim.insertion.plates import make_env

    skill = Skill(movement, model, [depth])
    std = wrench_std(model, [depth], library=library)
    adapter = variant_adapter(robot, variant, std)
    scheme = (
        CartesianAdmittance(adapter=adapter)
        if variant == "constant"
        else VarianceAwareAdmittance(adapter, std)
    )
    env = make_env(robot, peg, depth, seed)
    res = execute(env, skill, scheme=scheme, alpha_s=alpha_s, record=False)
    s = res.summary()
    return {
        "experiment": "insertion",
        "seed": int(seed),
        "variant": variant,
        "depth_cm": round(100 * depth, 2),
        "force_rmse_N": s["force_rmse_N"],
        "relative_duration": s["relative_duration"],
        "peak_force_N": s["peak_force_N"],
        "success": bool(s["success"]),
        "protective_stop": bool(s["protective_stop"]),
        "stopped": bool(s["stop_reason"]),
        "mean_sigma_N": float(np.mean(np.asarray(std(np.linspace(0, 1, 201)))[:, :3])),
    }


def fit_skill_models(library: Any) -> tuple[Any, Any]:
    """Fit the experiment's movement generalization and LWR model on a library.

    The same choices as :mod:`sim.insertion.experiment` (Cartesian DMP with 50 basis
    functions and ``alpha_z = 200``, LWR-RBF with ``out_of_range="nearest"``).
    """
    from asm.dmp import CartesianDMP
    from asm.generalization import MovementGeneralizer
    from sim.insertion.methods import make_method_model

    template = CartesianDMP(n_basis=50, alpha_z=200.0)
    movement = MovementGeneralizer(out_of_range="nearest", dmp=template).fit(library)
    X, y, _ = library.to_table()
    return movement, make_method_model("lwr").fit(X, y)


def _seed_runs(
    robot: str,
    peg: str,
    seed: int,
    library_depths: Sequence[float],
    depths: Sequence[float],
    variants: Sequence[str],
) -> list[dict[str, Any]]:
    from sim.insertion.demonstrator import record_library

    lib = record_library(robot, peg, list(library_depths), seed=int(seed))
    movement, model = fit_skill_models(lib)
    return [
        variant_run(robot, peg, h, v, movement, model, lib, int(seed))
        for h in depths
        for v in variants
    ]


#: held-out depths of :func:`run_insertion_variance` (m)
EVAL_DEPTHS = (0.13, 0.09)


def run_insertion_variance(
    seeds: int | Sequence[int] = 5,
    *,
    robot: str = "lwr4",
    peg: str = "round",
    library_depths: Sequence[float] = (0.16, 0.12, 0.08),
    eval_depths: Sequence[float] = EVAL_DEPTHS,
    variants: Sequence[str] = VARIANTS,
    n_jobs: int = 1,
    depths: Sequence[float] | None = None,
) -> list[dict[str, Any]]:
    """Execute the generalized skill with each gain variant, one library per seed.

    Parameters
    ----------
    seeds : int or sequence of int, default=5
        Number of seeds (0, 1, ...) or the seeds: the demonstrator's variability and
        habits of the library (:func:`sim.insertion.demonstrator.record_library`) and the
        environment's seed of the executions.
    robot, peg : str, default="lwr4", "round"
    library_depths : sequence of float, default=(0.16, 0.12, 0.08)
        Library depths (m).
    eval_depths : sequence of float, default=(0.13, 0.09)
        Held-out execution depths (m).
    variants : sequence of str, default=VARIANTS
    n_jobs : int, default=1
        joblib workers (one task per seed).
    depths : sequence of float, optional
        The former name of ``eval_depths`` (``FutureWarning``).

    Returns
    -------
    list of dict
        One row per (seed, depth, variant), see :func:`variant_run`.
    """
    from sim.insertion.runs import run_parallel, seed_list
    from sim.study import renamed

    eval_depths = renamed(depths, eval_depths, "depths", "eval_depths", EVAL_DEPTHS)
    seeds = seed_list(seeds)
    for v in variants:
        if v not in VARIANTS:
            raise ValueError(f"variants: expected values from {VARIANTS}, got {v!r}")
    tasks = [(robot, peg, s, library_depths, eval_depths, tuple(variants)) for s in seeds]
    out = run_parallel(_seed_runs, tasks, n_jobs, True, "variance")
    return [row for rows in out for row in rows]
