"""Generalization of the force model to a novel final wrist angle (Girgin and Ugur, §III-G).

Force models at two final wrist angles A and B, ``InterpolatedGMRRegressor`` (and
``LWRRBFRegressor`` over the wrist angle) predicting the midpoint C, three measured executions
at C, and the RMSE of each prediction (Fig. 6).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sim.pushing.demonstrator import PushingSkill, build_pushing_skill

__all__ = ["GENERALIZATION_WRISTS", "run_generalization"]

#: final wrist angles (A, B, C) of the generalization experiment per environment (rad)
#: (``"mujoco"``, an arm of your own: Baxter's, in Baxter's units, :mod:`sim.pushing.mujoco_path`)
GENERALIZATION_WRISTS = {
    "planar": (0.7, 1.2, 0.95),
    "baxter": (0.7, 0.2, 0.45),
    "mujoco": (0.7, 0.2, 0.45),
}


def run_generalization(
    env: str = "planar",
    *,
    wrist_a: float | None = None,
    wrist_b: float | None = None,
    wrist_c: float | None = None,
    n_demos: int = 3,
    seed: int = 0,
    skill_a: PushingSkill | None = None,
    quiet: bool = True,
    env_kwargs: dict[str, Any] | None = None,
    duration: float | None = None,
) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Fit models at A and B, predict C, measure three executions at C (Girgin and Ugur, §III-G).

    The DMP of A is executed with the wrist goal changed (the same DMP, Girgin and Ugur set
    different wrist angles for different final positions); the force models at A, B are
    HMM-GMRs; ``InterpolatedGMRRegressor`` and ``LWRRBFRegressor`` over ``[wrist, s]`` predict C.

    The wrist angles default to :data:`GENERALIZATION_WRISTS` of the environment: Girgin
    and Ugur's 0.7 / 0.2 / 0.45 rad on Baxter; 0.7 / 1.2 / 0.95 rad on the planar arm, whose
    oblique push changes its force profile nonlinearly below 0.7 rad (measured with 0.2 /
    0.45 rad: interpolation 2.53 N, A alone 1.57 N, B alone 4.04 N).

    References
    ----------
    Girgin and Ugur, §II-E (interpolation between force models) and §III-G, Fig. 6: models
    at two final wrist positions interpolated to predict a novel one.
    """
    da, db, dc = GENERALIZATION_WRISTS[env]
    wrist_a = da if wrist_a is None else wrist_a
    wrist_b = db if wrist_b is None else wrist_b
    wrist_c = dc if wrist_c is None else wrist_c
    from asm.registry import make_preset
    from asm.table import stack_table

    kw = env_kwargs or {}
    skills = {}
    for name, w in (("A", wrist_a), ("B", wrist_b), ("C", wrist_c)):
        if name == "A" and skill_a is not None and skill_a.final_wrist_angle == w:
            skills[name] = skill_a
        else:
            skills[name] = build_pushing_skill(
                env,
                final_wrist_angle=w,
                n_demos=n_demos,
                seed=seed + 10 * ord(name),
                env_kwargs=kw,
                duration=duration,
            )
    ab = skills["A"].demos + skills["B"].demos
    X, y = stack_table(
        [d.param_vector(["wrist"]) for d in ab], [d.progress for d in ab], [d.wrench for d in ab]
    )
    # the ':interior' presets (asm.registry.PRESETS): C lies between A and B
    interp = make_preset("interp-gmr:interior").fit(X, y)
    lwr = make_preset("lwr:interior").fit(X, y)
    measured = skills["C"].demos
    preds = {
        "interpolated GMR (A,B -> C)": lambda s: interp.profile([wrist_c])(s),
        "LWR-RBF over wrist (A,B -> C)": lambda s: lwr.profile([wrist_c])(s),
        "model A alone": lambda s: skills["A"].model.profile(None)(s),
        "model B alone": lambda s: skills["B"].model.profile(None)(s),
    }
    rows = []
    curves = {"s": measured[0].progress}
    for label, p in preds.items():
        errs = []
        for d in measured:
            yp = np.asarray(p(d.progress))
            errs.append(np.sqrt(np.mean((yp - d.wrench) ** 2, axis=0)))
        e = np.mean(errs, axis=0)
        row = {"model": label}
        for c, v in zip(measured[0].channel_names, e, strict=True):
            row[f"rmse_{c}"] = float(v)
        row["rmse_force_N"] = float(np.sqrt(np.mean(e[:2] ** 2)))
        rows.append(row)
        curves[label] = np.asarray(p(curves["s"]))
    curves["measured"] = [d for d in measured]
    curves["wrists"] = (wrist_a, wrist_b, wrist_c)
    curves["A"] = skills["A"].model.profile(None)(curves["s"])
    curves["B"] = skills["B"].model.profile(None)(curves["s"])
    return rows, curves
