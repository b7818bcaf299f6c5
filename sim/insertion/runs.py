"""The single runs the insertion experiment is made of (each one picklable task for joblib).

An execution of a skill at one depth with one reference force model (:func:`run_one`), the
iterative-learning repetitions at one depth (:func:`ilc_run`), a held-out demonstration by
the library's teacher (:func:`heldout_demo`) and a rendered execution (:func:`video_run`);
:func:`default_adapter` is the admittance law each robot runs with (Kramberger et al. 2016,
§III-C). :mod:`sim.insertion.experiment` builds the tasks and the tables.
"""

from __future__ import annotations

from pathlib import Path

from asm.admittance import AdmittanceAdapter
from asm.coupling import ForceCoupling
from asm.ilc import IterativeOffsetLearner
from sim.insertion.config import ExperimentConfig
from sim.insertion.execution import ExecutionResult, execute
from sim.insertion.schemes import CartesianAdmittance, ExecutionScheme, JointCoupling
from sim.robots.arms import robot_name
from sim.robots.gains import LATERAL_INTEGRAL_GAIN, admittance_gains
from sim.study import run_parallel, seed_list  # the shared study machinery, re-exported

__all__ = [
    "LATERAL_INTEGRAL_GAIN",
    "default_adapter",
    "dispatch",
    "heldout_demo",
    "ilc_run",
    "run_one",
    "run_parallel",
    "seed_list",
    "video_run",
]


def default_adapter(robot) -> AdmittanceAdapter:
    """Return the admittance law a robot runs with: the gains of its description.

    The gains follow one rule from the robot's control rate (:mod:`sim.robots.gains`:
    a time constant of at least 0.2 s and a damper above the sampled loop's stability bound
    against the contact), with the description's overrides (the UR5's rotational damper).
    LWR-4 at 1 kHz: spring 3000 N/m, damper 600 N·s/m (0.2 s); rotation 100 N·m/rad,
    20 N·m·s/rad. UR5 at 50 Hz: 3000 N/m and 1500 N·s/m (0.5 s), rotation 100 N·m/rad and
    40 N·m·s/rad -- the UR5 adapts more slowly, as in the paper.

    Both add an integral term in the lateral directions (world x, y: across the bore),
    ``LATERAL_INTEGRAL_GAIN`` = 1e-3 m/(N·s): against the bore's wall the spring alone leaves
    a steady error ``k delta`` (the offset must push the path through the clearance and the
    fixture's and servos' compliance), measured 0.5-0.6 N per axis while sliding; the
    integral removes it (sliding-phase error of the LWR-4 at 13 cm 0.64 -> 0.28 N). Not
    along the bore: there, while sliding, the axial force is friction, which no offset
    along the axis can change, and an integrator would only wind up.

    Parameters
    ----------
    robot : str or sim.robots.arms.RobotDescription

    Examples
    --------
    >>> from sim.insertion.runs import default_adapter
    >>> lwr, ur5 = default_adapter("lwr4"), default_adapter("ur5")
    >>> print(lwr.time_constant()[0], ur5.time_constant()[0])  # s: slower at the UR5's 50 Hz
    0.2 0.5
    """
    g = admittance_gains(robot)
    return AdmittanceAdapter(
        stiffness=g["stiffness"],
        damping=g["damping"],
        rot_stiffness=g["rot_stiffness"],
        rot_damping=g["rot_damping"],
        integral_gain=g["integral_gain"],
    )


def _skill(movement, model, depth: float):
    from asm.skill import Skill

    return Skill(movement, model, [depth])


def _scheme(name: str, robot: str, cfg: ExperimentConfig, adapter, feedforward) -> ExecutionScheme:
    """Build the scheme of a run: the robot's admittance law, or the joint coupling."""
    if name == "joint_coupling":
        return JointCoupling(coupling=ForceCoupling(K1=cfg.joint_k1, K2=1.0))
    return CartesianAdmittance(
        adapter=adapter if adapter is not None else default_adapter(robot), feedforward=feedforward
    )


def run_one(
    robot,
    peg,
    depth,
    method,
    scheme,
    movement,
    model,
    cfg: ExperimentConfig,
    adapter=None,
    feedforward=None,
    seed=0,
) -> ExecutionResult:
    """Execute the skill at one depth with one method's reference force model.

    ``info`` of the result holds ``robot``, ``peg``, ``depth`` (m) and ``method``; the
    scheme is built by :func:`_scheme` (``adapter`` defaults to :func:`default_adapter`);
    the environment has ``cfg.physics`` (:func:`sim.insertion.plates.make_env`).
    """
    from sim.insertion.plates import make_env

    env = make_env(robot, peg, depth, seed, getattr(cfg, "physics", None))
    skill = _skill(movement, model, depth)
    res = execute(
        env,
        skill,
        scheme=_scheme(scheme, robot, cfg, adapter, feedforward),
        alpha_s=cfg.alpha_s,
    )
    res.info.update({"robot": robot_name(robot), "peg": peg, "depth": depth, "method": method})
    return res


def ilc_run(robot, peg, depth, movement, model, cfg: ExperimentConfig) -> list[ExecutionResult]:
    """Repeat the generalized skill at one depth, updating the learned feed-forward each time.

    Kramberger et al. 2016, §III-C: the adapter's offsets of a run become the feed-forward of
    the next (:class:`asm.ilc.IterativeOffsetLearner`); ``info["repetition"]`` counts from 1.
    """
    ilc = IterativeOffsetLearner(
        n_basis=cfg.ilc_n_basis, gain=cfg.ilc_gain, forgetting=cfg.ilc_forgetting
    )
    out = []
    for k in range(cfg.ilc_repetitions):
        res = run_one(
            robot, peg, depth, "lwr", "cartesian_admittance", movement, model, cfg, feedforward=ilc
        )
        res.info["repetition"] = k + 1
        out.append(res)
        if res.progress.size >= 2 and res.progress[-1] > 0:
            ilc.update(res.progress, res.adapter_offsets)
    return out


def video_run(robot, peg, cfg: ExperimentConfig, movement, model, out_dir: Path) -> Path:
    """One more execution of the generalized skill at the figure depth, rendered to MP4."""
    from sim.insertion.plates import make_env
    from sim.video import insertion_video

    depth = cfg.fig_depth
    env = make_env(robot, peg, depth, cfg.seed, getattr(cfg, "physics", None))
    execute(
        env,
        _skill(movement, model, depth),
        alpha_s=cfg.alpha_s,
        adapter=default_adapter(robot),
        record=False,
    )
    name = robot_name(robot)
    return insertion_video(env, out_dir / f"insertion_{name}_{peg}_{100 * depth:.0f}cm.mp4")


def dispatch(kind: str, task: tuple):
    """Run one task of the experiment: ``"exec"``, ``"ilc"`` or ``"heldout"``."""
    if kind == "exec":
        return run_one(*task)
    if kind == "heldout":
        return heldout_demo(*task)
    return ilc_run(*task)


def heldout_demo(
    robot: str, peg: str, depth: float, seed: int, k: int, physics=None, recording=None
):
    """Record a demonstration at an evaluation depth by the library's teacher (same habits).

    The library's demonstration ``i`` uses seed ``seed * 1000 + i``; held-out ones use
    ``seed * 1000 + 500 + k``, so their human-like variability is new. ``physics``: the
    library's optional physics and teacher (:class:`sim.insertion.plates.PhysicsOptions`);
    ``recording``: how its wrench is recorded, as the library's
    (:func:`sim.insertion.demonstrator.demonstrate`; ``None`` the paper's per robot).
    """
    from sim.insertion.demonstrator import demonstrate

    kw = {} if physics is None else {"physics": physics}
    if recording is not None:
        kw["recording"] = recording
    return demonstrate(robot, peg, depth, int(seed) * 1000 + 500 + k, habit_seed=int(seed), **kw)
