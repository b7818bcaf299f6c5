"""The pushing experiment of Girgin and Ugur (Table I, Figs. 3, 5, 6) on the planar or Baxter env.

``asm pushing --env planar --out DIR`` (:mod:`sim.cli`) runs :func:`run_pushing_experiment`:

- Table I: default / misplaced (5 cm frontal) x without / with force coupling, ``runs`` each;
  per run the box's final position and orientation error relative to the target (the mean
  final box pose of the demonstrations), the path deviation (mean distance of the box path
  from the demonstrated box path), and whether the box slipped away from the gripper (no
  contact over the last half of the push while the box is more than 2 cm from the target);
- Fig. 3: predicted vs measured force in the misplaced conditions; Fig. 5: box paths;
- generalization (§III-G): force models at two final wrist angles A and B (Baxter: Girgin
  and Ugur's 0.7 and 0.2 rad; planar: 0.7 and 1.2 rad,
  :data:`~sim.pushing.generalization.GENERALIZATION_WRISTS`),
  ``InterpolatedGMRRegressor`` (and ``LWRRBFRegressor`` over the wrist angle) predicts the
  midpoint C (0.45 / 0.95 rad); three executions at C are measured; RMSE of each prediction
  (Fig. 6);
- optionally a K1 sweep (:func:`sweep_gain`).

Outputs: ``pushing_table.csv`` / ``.md`` (mean ± std per condition), ``pushing_runs.csv`` /
``.md`` (one row per run), ``pushing_generalization.csv`` / ``.md``, ``pushing_gain_sweep.*``
(with ``--sweep-K1``), ``pushing_table_K1_10.*`` (when K1 is calibrated),
``fig3_force_deviation.png``, ``fig5_box_paths.png``, ``fig6_generalization.png``; with
``video=True`` (``asm pushing --video``) ``pushing_misplaced.mp4`` and ``pushing_default.mp4``.

Commands and what was measured (2 cores shared with other jobs)
------------------------------------------------------------------
Planar: ``asm pushing --env planar --out DIR --sweep-K1 0.5 1 2 4 10 30
100`` (about 55 s wall). Baxter: ``asm pushing --env baxter --out DIR
--sweep-K1 0.1 0.3 1 3 10`` (Girgin and Ugur's J^T, ~90 s) and ``... --env baxter --mapping
damped_pinv --gain-offset 0.2 --out DIR --sweep-K1 0.3 1 2.5 5 10`` (~90 s). 3 runs per
condition, seeds 100-102; final box position error to the target (mean ± std).

The scene (:func:`sim.pushing.planar_env.default_push_path`): the push starts frontally
(+x) and curves left, the face turning less than the path (final wrist 0.7 rad), so the box
slides along the face while it turns. The misplaced box lies 5 cm further along +x, i.e.
along the initial push direction: without coupling the gripper reaches it late, when the
path has already turned, hits it off-centre and the box turns away from the path. With the
coupling the expected reaction force (-x on the gripper) is missing from the onset of the
push, ``J^T (F - F_des)`` drives the gripper forward (+x) while its lateral motion stalls
(Fig. 3, row 3: "x increases following the predicted trajectory, y remains the same", as in
Girgin and Ugur, Fig. 3c-d) and the gripper engages the box ~0.4 s earlier, squarely, so the box
follows the taught curve. K1 defaults to :func:`calibrated_gain` (the gain at which a
fully missing expected force displaces the gripper by the 5 cm misplacement: K1 = 3.94 on
the planar arm, 0.69 on Baxter with J^T, 0.61 with the damped pseudo-inverse); the K1 = 10
table is written as well.

Planar (pymunk), K1 = 3.94 (calibrated), K2 = 1, J^T (eq. 5):

=====================  ===============  ===========  =======
condition              final pos (cm)   yaw (deg)    slipped
=====================  ===============  ===========  =======
Default-No-Force       0.38 ± 0.18      0.1 ± 0.0    0/3
Default-With-Force     0.36 ± 0.14      0.2 ± 0.1    0/3
Misplaced-No-Force     4.67 ± 1.64      23.4 ± 6.8   0/3
Misplaced-With-Force   0.40 ± 0.17      0.3 ± 0.2    0/3
=====================  ===============  ===========  =======

The misplaced error falls by 91 % and the default is unchanged. K1 = 10: default 2.36 ±
2.93 cm (one run of three 6.5 cm: the gripper bounces the box), misplaced 0.41 cm. Sweep
(misplaced / default with coupling, cm): K1 0.5: 3.33 / 0.36, 1: 2.29 / 0.34, 2: 1.08 /
0.31, 4: 0.40 / 0.36, 10: 0.41 / 2.36, 30: 4.15 / 3.36, 100: 10.6 / 4.6 — falling, a
plateau around 4-10, then rising as the stiff catch-up bounces the box. The box is not lost
entirely without coupling here (it ends 2.4-6.3 cm off, turned 23° wrong); with the face
exactly on the path tangent the late gripper still catches it squarely (misplaced error
< 1 cm without coupling, and the coupling only adds overshoot), and with the earlier
lateral push (+y, misplacement across the push) the box slipped off the face's end in
both conditions (17 cm) because a missing force along the push moves the gripper along
the push, not across it.

Baxter (MuJoCo), Girgin and Ugur's J^T, K1 = 0.69 (calibrated): Default-No-Force 0.31 ± 0.04,
Default-With-Force 0.51 ± 0.12 (as ``asm pushing --env baxter`` prints it on 2026-12-25),
Misplaced-No-Force 6.04 ± 1.36, Misplaced-With-Force 10.06 ± 0.89 cm (3/3 protective
stops); K1 = 10: default 8.57, misplaced 6.98 cm. Sweep
(misplaced / default): K1 0.1: 6.3 / 0.34, 0.3: 7.0 / 0.37, 1: 10.8 / 1.3, 3: 5.0 / 3.5,
10: 7.0 / 8.6. On the 7-DoF arm ``J J^T e`` of a table-plane error has vertical and tilt
components: the gripper lifts or presses a finger into the box/table (torque stops).
With the documented departure ``mapping="damped_pinv"`` (``J^T (J J^T + 1e-3 I)^-1``, zero
error on Fz, Mx, My), K1 = 2.45 (calibrated with a 0.2 m offset): Default-With-Force 0.14 ±
0.04 cm (better than without), Misplaced-With-Force 4.19 ± 2.49 cm (-31 %, 1/3 stop);
sweep: K1 0.3: 7.2 / 0.35, 1: 7.8 / 0.26, 2.5: 4.5 / 0.09, 5: 4.6 / 0.83, 10: 10.2 / 8.4.
**The >= 50 % reduction is not reached on Baxter.** Seen in the runs: once the misplaced
box is caught, the force needed to slide it (mu (m g + Fz) = 18-19 N) is about |F_des|,
so the coupling has no restoring component and the gripper and box run ahead of the taught
path together; when the box then slides off the turning face, the missing expected force
drives the gripper on past it. Also tried on Baxter (1-3 runs each, none reached 50 %):
final wrist 0.45, 0.2, 0.9 rad (0.9, damped_pinv at 4x the calibrated gain: -36..-42 %,
1/3 stops), the planar scene's geometry (turn 1.4 rad over 22.4 cm, 1 cm gap: default
1.9 cm without coupling, misplaced -24..-46 % at 3-6x the calibrated gain, with stops),
the wrist F/T sensor instead of the joint torques (no better). Closest: the damped pinv on
Fx alone (``K2=[1.0, 0.0, 0.0]``), K1 = 1.84 (3x calibrated), ``run_pushing_experiment(
"baxter", K1=1.84, K2=[1.0, 0.0, 0.0], mapping="damped_pinv")``: default 0.30 ± 0.01 cm,
misplaced 3.15 ± 1.16 cm (-48 %, no stops). Swept on 2026-12-16 (``asm pushing --env baxter
--mapping damped_pinv --K2 1,0,0 --sweep-K1 ...``, 3 runs each, misplaced with coupling, cm):
Fx alone K1 1.2: 3.44, 2.5: 3.22, 3.5: 3.75, 5: 5.03 (a plateau, not a trend towards 3.0);
Fx and Fy (``K2 = 1,1,0``) K1 0.6: 7.88, 1.2: 7.65, 1.84: 5.98, 2.5: 4.11; ``K2 = 1,0.5,0``
6.08 / 5.50 / 4.17 / 3.64; Girgin and Ugur's J^T on Fx alone K1 0.2: 5.52, 0.5: 6.12, 1: 8.68, 2:
8.20 (the default condition 10.4 cm at K1 = 2). With coupling the box ends 29-37° turned
(17.7° without): caught off-centre as the taught path curves, it turns on the face.

Generalization (§III-G), force RMSE (Fx, Fy) at C, 3 measured executions: planar (A = 0.7,
B = 1.2, C = 0.95 rad, see :func:`run_generalization`): interpolated GMR 0.80 N, LWR-RBF
over the wrist angle 0.67 N, A's model alone 1.78 N, B's alone 2.06 N. Baxter (0.7 / 0.2 /
0.45 rad): interpolated GMR 1.23 N, LWR-RBF 0.88 N, A alone 1.64 N, B alone 1.63 N.

Examples
--------
>>> from sim.pushing.experiment import run_pushing_experiment
>>> result = run_pushing_experiment(quick=True, out=None, quiet=True)  # doctest: +SKIP
>>> sorted(result)  # doctest: +SKIP
['K1', 'mapping', 'paper_gain_rows', 'rows', 'summary']
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sim.pushing.demonstrator import (
    PushingSkill,
    build_pushing_skill,
    execute_push,
    make_env,
)
from sim.pushing.figures import plot_gain_sweep, write_figures, write_videos
from sim.pushing.generalization import run_generalization
from sim.pushing.tables import CONDITIONS, markdown_table, run_metrics, summarize, write_table

__all__ = [
    "calibrated_gain",
    "run_conditions",
    "run_generalization",
    "run_pushing_experiment",
    "summarize",
    "sweep_gain",
    "with_physics",
    "with_robot",
]

MISPLACEMENT = 0.05


def _check_K2(K2: Any, skill: PushingSkill) -> None:
    """Fail before any execution if ``K2`` does not fit the skill's kept wrench channels.

    The coupling validates its gains on construction; with every channel kept it has no
    channel list to check the size against, so the check names the kept channels here.
    """
    from asm.coupling import ForceCoupling

    ForceCoupling(K2=K2, channels=skill.channel_index)


def _coupling(skill: PushingSkill, K1: Any, K2: Any, n_rows: int, mapping: str = "transpose"):
    from asm.coupling import ForceCoupling

    ch = None if len(skill.channel_index) == n_rows else skill.channel_index
    return ForceCoupling(K1=K1, K2=K2, channels=ch, mapping=mapping)


def calibrated_gain(
    skill: PushingSkill,
    env: str = "planar",
    *,
    offset: float = MISPLACEMENT,
    mapping: str = "transpose",
    env_kwargs: dict[str, Any] | None = None,
) -> float:
    """Return the K1 at which a missing expected push force moves the gripper by ``offset`` (m).

    The coupling term enters the DMP's transformation system like a joint-space force, so
    its static effect is a joint offset ``dq = zeta / (alpha_z beta_z)``, i.e. a task-space
    offset ``dx = J zeta / (alpha_z beta_z)``; for Girgin and Ugur's ``zeta = K1 J^T K2 e``
    (K2 = I) that is ``K1 J J^T e / (alpha_z beta_z)``. With the expected wrench ``F_des``
    missing entirely (``e = -F_des``) at the onset of the push (the first progress at which
    the expected force reaches half its peak), at the demonstrated joints there, this
    gives ``K1 = offset alpha_z beta_z / |J_t J^T e|``, ``J_t`` the translational rows
    (with ``mapping="damped_pinv"``, ``|J_t zeta| / K1`` is used the same way). The default
    ``offset`` is the 5 cm misplacement. Girgin and Ugur's K1 = 10 was for their robot's
    units and DMP; this makes the gain comparable across robots and push durations.

    References
    ----------
    Girgin and Ugur, §II-B, eq. 5 (the coupling term whose static effect is inverted here)
    and eq. 6 (the DMP transformation system it enters); §III-C sets K1 = 10 I.
    """
    if not (np.isfinite(offset) and offset > 0):
        raise ValueError(f"offset: expected a positive distance (m), got {offset!r}")
    prof = skill.profile()
    s = np.linspace(0.0, 1.0, 201)
    fd = np.array([prof(v) for v in s])
    trans_sel = [j for j, c in enumerate(skill.channels) if c in ("Fx", "Fy", "Fz")]
    mag = np.linalg.norm(fd[:, trans_sel], axis=1)
    k = int(np.flatnonzero(mag >= 0.5 * mag.max())[0])
    rec = skill.raw[0].recording
    q = rec.motion[int(np.argmin(np.abs(np.asarray(rec.progress) - s[k])))]
    J = np.asarray(make_env(env, **(env_kwargs or {})).reset(q)["jacobian"])
    full = rec.channel_names
    cp = _coupling(skill, 1.0, 1.0, J.shape[0], mapping)
    zeta = cp(J, np.zeros(J.shape[0]), fd[k])
    trans = [j for j, c in enumerate(full) if c in ("Fx", "Fy", "Fz")]
    dx = (J @ zeta)[trans]
    az, bz = skill.dmp.gains_
    ab = az * bz
    return float(offset * ab / np.linalg.norm(dx))


def _profile_fn(model: Any, params: Any):
    return model.profile(params if model.n_params_ else None)


def with_physics(env_kwargs: dict[str, Any] | None, physics: Any) -> dict[str, Any]:
    """Return ``env_kwargs`` (a new dict) with ``physics`` added unless it is None.

    ``physics`` is :class:`~sim.pushing.baxter_env.BaxterPushingEnv`'s option (None: the
    scene as shipped; ``"as_built"``: :mod:`sim.pushing.series_elastic`).

    Examples
    --------
    >>> from sim.pushing.experiment import with_physics
    >>> with_physics({"seed": 1}, "as_built"), with_physics(None, None)
    ({'seed': 1, 'physics': 'as_built'}, {})
    """
    kw = dict(env_kwargs or {})
    if physics is not None:
        if "physics" in kw and kw["physics"] is not physics:
            raise ValueError("physics: given both as a keyword and in env_kwargs")
        kw["physics"] = physics
    return kw


def run_conditions(
    skill: PushingSkill,
    env: str = "planar",
    *,
    runs: int = 3,
    K1: Any = 10.0,
    K2: Any = 1.0,
    sensory_model: Any = None,
    misplacement: float = MISPLACEMENT,
    seed: int = 100,
    quiet: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    compensate_online: bool = True,
    n_jobs: int = 1,
    conditions: Sequence[str] | None = None,
    mapping: str = "transpose",
    physics: Any = None,
) -> tuple[list[dict[str, Any]], dict[str, list[Any]]]:
    """Table I: the four conditions x ``runs``.

    With ``compensate_online`` the free-motion wrench of the demonstrations' reference run
    is subtracted from the measured wrench before the coupling term (the model ``F_des`` was
    fitted on compensated data, Girgin and Ugur, §III-B).

    ``n_jobs`` > 1 runs the executions in parallel processes (joblib); ``conditions``
    restricts the run to the named conditions (default: all four); ``mapping`` is the
    :class:`asm.coupling.ForceCoupling` mapping (``"transpose"``: Girgin and Ugur, eq. 5);
    ``physics`` (Baxter only: None, ``"as_built"`` or a
    :class:`~sim.pushing.series_elastic.AsBuilt`) is passed to every environment
    (:func:`with_physics`).

    Returns the rows (one per run) and the execution results per condition.
    """
    from tqdm import tqdm

    names = [c for c, *_ in CONDITIONS]
    if conditions is not None and not set(conditions) <= set(names):
        raise ValueError(f"conditions: expected names from {names}, got {list(conditions)}")
    model = sensory_model if sensory_model is not None else skill.model
    prof = _profile_fn(model, [skill.final_wrist_angle])
    sm = skill.self_motion() if compensate_online else None
    jobs = [
        (c, m, f, r)
        for c, m, f in CONDITIONS
        if conditions is None or c in conditions
        for r in range(runs)
    ]
    kw = with_physics(env_kwargs, physics)
    args = (skill, env, prof, sm, K1, K2, mapping, misplacement, seed, kw)
    if n_jobs == 1:
        outs = [
            _one_run(*args, *job) for job in tqdm(jobs, desc="Table I", disable=quiet, leave=False)
        ]
    else:
        from joblib import Parallel, delayed

        outs = Parallel(n_jobs=n_jobs)(delayed(_one_run)(*args, *job) for job in jobs)
    rows, results = [], {}
    for (name, *_), (row, res) in zip(jobs, outs, strict=True):
        rows.append(row)
        results.setdefault(name, []).append(res)
    return rows, results


def _one_run(
    skill, env, prof, sm, K1, K2, mapping, misplacement, seed, env_kwargs, name, mis, force, r
):
    e = make_env(env, misplacement=misplacement if mis else 0.0, seed=seed + r, **env_kwargs)
    cp = _coupling(skill, K1, K2, 3 if env == "planar" else 6, mapping) if force else None
    res = execute_push(e, skill.dmp, profile=prof, coupling=cp, self_motion=sm if force else None)
    row = {"condition": name, "run": r, "K1": float(np.mean(K1)), **run_metrics(res, skill)}
    return row, res


def sweep_gain(
    K1_values: Sequence[float],
    env: str = "planar",
    *,
    skill: PushingSkill | None = None,
    runs: int = 3,
    K2: Any = 1.0,
    out: str | os.PathLike | None = None,
    quiet: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    mapping: str = "transpose",
) -> list[dict[str, Any]]:
    """Measure the final box error against the coupling gain K1 (Girgin and Ugur, §III-F).

    Runs the two with-force conditions for every K1 and writes ``pushing_gain_sweep.png``
    (and a CSV) into ``out`` when given. Returns one row per (K1, condition).
    """
    sk = skill or build_pushing_skill(env, env_kwargs=env_kwargs)
    _check_K2(K2, sk)
    base, _ = run_conditions(
        sk,
        env,
        runs=runs,
        K2=K2,
        env_kwargs=env_kwargs,
        conditions=("Default-No-Force", "Misplaced-No-Force"),
    )
    rows = []
    for K1 in K1_values:
        rs, _ = run_conditions(
            sk,
            env,
            runs=runs,
            K1=K1,
            K2=K2,
            quiet=quiet,
            env_kwargs=env_kwargs,
            conditions=("Default-With-Force", "Misplaced-With-Force"),
            mapping=mapping,
        )
        for name in ("Default-With-Force", "Misplaced-With-Force"):
            e = [r["final_pos_error_m"] for r in rs if r["condition"] == name]
            rows.append(
                {
                    "K1": float(K1),
                    "condition": name,
                    "mean_error_m": float(np.mean(e)),
                    "std_error_m": float(np.std(e)),
                }
            )
    plot_gain_sweep(rows, base, env, mapping, K2, out)
    return rows


def run_pushing_experiment(
    env: str = "planar",
    runs: int = 3,
    K1: Any = None,
    K2: Any = 1.0,
    sensory_model: Any = None,
    out: str | os.PathLike | None = None,
    n_jobs: int = 1,
    quick: bool = False,
    *,
    generalization: bool = True,
    K1_sweep: Sequence[float] | None = None,
    quiet: bool = False,
    seed: int = 0,
    env_kwargs: dict[str, Any] | None = None,
    mapping: str = "transpose",
    gain_offset: float = MISPLACEMENT,
    video: bool = False,
    physics: Any = None,
    robot: Any = None,
) -> dict[str, Any]:
    """Run the whole pushing experiment and write tables and figures to ``out``.

    Parameters
    ----------
    env : {"planar", "baxter", "mujoco"}
    runs : int, default=3
        Runs per condition.
    K1, K2 : float or array
        Coupling gains (Girgin and Ugur: 10 I and I). ``K1=None`` (default) uses
        :func:`calibrated_gain` and additionally runs the two with-force conditions at the
        paper's K1 = 10 (``pushing_table_K1_10.*``).
    mapping : {"transpose", "damped_pinv"}, default="transpose"
        :class:`asm.coupling.ForceCoupling` mapping; ``"transpose"`` is Girgin and Ugur, eq. 5.
    gain_offset : float, default=0.05
        ``offset`` of :func:`calibrated_gain` (m) when ``K1`` is None.
    sensory_model : estimator, optional
        Fitted or unfitted sensory model used for ``F_des`` instead of the default
        HMM-GMR (it is fitted on the demonstrations when unfitted).
    out : path or None, default=None
        Output folder of the tables and figures; nothing written when None.
    n_jobs : int, default=1
        Parallel processes for the Table I executions (joblib); the demonstrations and the
        generalization run sequentially.
    quick : bool, default=False
        Short configuration (1 run per condition, no generalization) for tests.
    generalization : bool, default=True
    K1_sweep : sequence of float, optional
        Also run :func:`sweep_gain` over these gains.
    quiet : bool, default=False
    video : bool, default=False
        Also write ``pushing_misplaced.mp4`` and ``pushing_default.mp4`` to ``out``: the first
        run of each condition without and with force coupling side by side, seen from above
        (:func:`sim.video.push_video`; needs the ``video`` extra, no OpenGL).
    physics : None, "as_built" or AsBuilt, optional
        Baxter only: every environment's scene variant (:mod:`sim.pushing.series_elastic`).
    robot : RobotDescription, optional
        With ``env="mujoco"`` (needed there): the arm of :mod:`sim.pushing.mujoco_env`.
    """
    _check_experiment(env, runs, video, out, physics)
    env_kwargs = with_robot(with_physics(env_kwargs, physics), env, robot)
    t0 = time.perf_counter()
    runs, generalization = (1, False) if quick else (runs, generalization)
    skill = build_pushing_skill(env, seed=seed, env_kwargs=env_kwargs)
    _check_K2(K2, skill)
    model = None if sensory_model is None else _fitted(sensory_model, skill)
    K1, paper_rows, rows, results = _table_one(
        skill, env, runs, K1, K2, model, quiet, env_kwargs, n_jobs, mapping, gain_offset
    )
    summary = summarize(rows)
    gen_rows, gen_curves = [], None
    if generalization:
        gen_rows, gen_curves = run_generalization(
            env, skill_a=skill, quiet=quiet, seed=seed, env_kwargs=env_kwargs
        )
    sweep = None
    if out is not None:
        o = Path(out)
        _write_outputs(o, rows, summary, paper_rows, gen_rows)
        write_figures(o, skill, results, gen_curves, env)
        if video:
            write_videos(o, skill, results, env, env_kwargs, quiet)
    if K1_sweep:
        kw = {"runs": runs, "K2": K2, "out": out, "quiet": quiet, "env_kwargs": env_kwargs}
        sweep = sweep_gain(K1_sweep, env, skill=skill, mapping=mapping, **kw)
    elapsed = time.perf_counter() - t0
    if not quiet:
        _print_results(summary, paper_rows, gen_rows, elapsed)
    return dict(
        K1=K1,
        mapping=mapping,
        rows=rows,
        summary=summary,
        paper_gain_rows=paper_rows,
        generalization=gen_rows,
        sweep=sweep,
        skill=skill,
        results=results,
        elapsed_s=elapsed,
    )


def _fitted(sensory_model: Any, skill: PushingSkill) -> Any:
    """Return ``sensory_model``, fitted on the skill's demonstrations if it is not yet."""
    from sklearn.utils.validation import check_is_fitted

    try:
        check_is_fitted(sensory_model)
    except Exception:
        from asm.table import stack_table

        X, y = stack_table(
            [np.empty(0)] * len(skill.demos),
            [d.progress for d in skill.demos],
            [d.wrench for d in skill.demos],
        )
        sensory_model.fit(X, y)
    return sensory_model


def _write_outputs(
    o: Path,
    rows: list[dict[str, Any]],
    summary: list[dict[str, Any]],
    paper_rows: list[dict[str, Any]],
    gen_rows: list[dict[str, Any]],
) -> None:
    """Write the tables of :func:`run_pushing_experiment` into the folder ``o``."""
    o.mkdir(parents=True, exist_ok=True)
    write_table(rows, o / "pushing_runs")
    write_table(summary, o / "pushing_table")
    if paper_rows:
        write_table(summarize(paper_rows), o / "pushing_table_K1_10")
    if gen_rows:
        write_table(gen_rows, o / "pushing_generalization")


def _print_results(
    summary: list[dict[str, Any]],
    paper_rows: list[dict[str, Any]],
    gen_rows: list[dict[str, Any]],
    elapsed: float,
) -> None:
    for title, rows in (
        ("Table I", summary),
        ("Table I with the paper's K1 = 10", summarize(paper_rows)),
        ("generalization to a new wrist angle", gen_rows),
    ):
        if rows:
            print(f"{title}\n{markdown_table(rows)}\n")
    print(f"elapsed {elapsed:.1f} s")


def _table_one(
    skill: PushingSkill,
    env: str,
    runs: int,
    K1: Any,
    K2: Any,
    model: Any,
    quiet: bool,
    env_kwargs: dict[str, Any] | None,
    n_jobs: int,
    mapping: str,
    gain_offset: float,
) -> tuple[Any, list[dict[str, Any]], list[dict[str, Any]], dict[str, list[Any]]]:
    """Run Table I at ``K1`` (calibrated when None, then also the paper's K1 = 10).

    Returns the gain, the K1 = 10 rows (empty unless calibrated), the rows and the results.
    """
    paper_rows: list[dict[str, Any]] = []
    if K1 is None:
        K1 = calibrated_gain(skill, env, offset=gain_offset, mapping=mapping, env_kwargs=env_kwargs)
        if not quiet:
            print(f"calibrated K1 = {K1:.3g}")
        paper_rows, _ = run_conditions(
            skill,
            env,
            runs=runs,
            K1=10.0,
            K2=K2,
            sensory_model=model,
            env_kwargs=env_kwargs,
            n_jobs=n_jobs,
            conditions=("Default-With-Force", "Misplaced-With-Force"),
            mapping=mapping,
        )
    rows, results = run_conditions(
        skill,
        env,
        runs=runs,
        K1=K1,
        K2=K2,
        sensory_model=model,
        quiet=quiet,
        env_kwargs=env_kwargs,
        n_jobs=n_jobs,
        mapping=mapping,
    )
    return K1, paper_rows, rows, results


def with_robot(env_kwargs: dict[str, Any], env: str, robot: Any) -> dict[str, Any]:
    """Return ``env_kwargs`` (a new dict) with ``robot`` added for ``env="mujoco"``.

    Raises
    ------
    ValueError
        ``robot`` given for another environment, or ``env="mujoco"`` without a robot.
    """
    kw = dict(env_kwargs)
    if robot is not None:
        if env != "mujoco":
            raise ValueError(f"robot: applies to env='mujoco', got env={env!r}")
        if "robot" in kw and kw["robot"] is not robot:
            raise ValueError("robot: given both as a keyword and in env_kwargs")
        kw["robot"] = robot
    if env == "mujoco" and kw.get("robot") is None:
        raise ValueError("robot: env='mujoco' needs robot= (RobotDescription.from_mjcf(...))")
    return kw


def _check_experiment(env: str, runs: int, video: bool, out: Any, physics: Any = None) -> None:
    """Raise ValueError naming the first invalid argument of :func:`run_pushing_experiment`."""
    if physics is not None and env != "baxter":
        raise ValueError(f"physics: applies to env='baxter', got env={env!r}")
    if video and out is None:
        raise ValueError("video: needs an output folder (out)")
    if env not in ("planar", "baxter", "mujoco"):
        raise ValueError(f"env: expected 'planar', 'baxter' or 'mujoco', got {env!r}")
    if int(runs) != runs or runs < 1:
        raise ValueError(f"runs: expected a positive integer, got {runs!r}")
