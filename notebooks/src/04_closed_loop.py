# %% [markdown]
# # Closed loop: model selection by execution, variance-aware gains, a library that grows
#
# Offline RMSE of a force profile is a proxy: what matters is how the skill behaves when it
# runs with that profile. This notebook
#
# 1. cross-validates sensory models over held-out hole depths **scored by executing the
#    peg-in-hole skill** (Kramberger et al. 2016, §IV) in simulation, beside the usual offline
#    score, and compares the two rankings (Spearman's rho); then the same for the box push
#    of Girgin and Ugur over held-out wrist angles;
# 2. compares constant coupling/admittance gains with gains that follow the model's predicted
#    standard deviation, and with a dead-band of k·σ;
# 3. lets the library grow from its own successful executions and draws the learning curve.
#
# `ASM_QUICK=1` (set by the test suite) runs everything on small settings; the numbers quoted
# in the module docstrings of `sim/insertion/scoring.py`, `sim/pushing/model_selection.py`,
# `sim/variance_study.py` and `sim/insertion/growth.py` come from the full settings (several
# seeds).

# %%
import os
import tempfile

import matplotlib.pyplot as plt
import numpy as np
from sklearn.model_selection import LeaveOneGroupOut, cross_validate

from asm.registry import make_model
from sim.insertion.growth import run_growth
from sim.insertion.scoring import InsertionScorer, closed_loop_model_selection
from sim.pushing.model_selection import pushing_model_selection
from sim.variance_study import run_variance_comparison

QUICK = bool(os.environ.get("ASM_QUICK"))
OUT = os.environ.get("ASM_NOTEBOOK_OUT") or tempfile.mkdtemp(prefix="asm_closed_loop_")
LIBRARY = (0.16, 0.12, 0.08) if QUICK else (0.16, 0.14, 0.12, 0.10, 0.08, 0.06, 0.04)
print("output folder:", OUT)

# %% [markdown]
# ## 1. A scikit-learn scorer that executes the skill
#
# `InsertionScorer` records the library once (the simulated teacher), and for each test fold
# fits the movement without the fold's depths, builds the skill with the estimator fitted on
# the training folds, executes it with the on-line adaptation of §III-C and returns minus the
# force-tracking RMSE (higher is better), so it plugs into `cross_validate` and `GridSearchCV`
# with `groups=depth`.

# %%
scorer = InsertionScorer(robot="lwr4", peg="round", metric="force_rmse", library_depths=LIBRARY)
X, y, depth = scorer.table()
cv = cross_validate(
    make_model("lwr", out_of_range="nearest"),
    X,
    y,
    groups=depth,
    cv=LeaveOneGroupOut(),
    scoring={"closed_loop": scorer, "offline": "neg_root_mean_squared_error"},
)
# LeaveOneGroupOut holds the depths out in ascending order
for d, c, o in zip(np.unique(depth), cv["test_closed_loop"], cv["test_offline"], strict=True):
    print(f"held out {100 * d:4.0f} cm: closed-loop RMSE {-c:.3f} N, offline RMSE {-o:.3f} N")

# %% [markdown]
# Leaving out an *end* depth of the library asks both the movement and the sensory model to
# extrapolate: offline that costs little (the nearest profile is close), in closed loop the
# extrapolated movement can meet the bottom of the hole early and hard, and the execution
# shows it. The paper's protocol evaluates only depths inside the library (section 2).
#
# ## 2. Do the offline and the closed-loop rankings agree?

# %%
report = closed_loop_model_selection(
    models=("lwr", "nearest", "interp-gmr"),
    seeds=(0,) if QUICK else (0, 1, 2),
    library_depths=LIBRARY,
    eval_depths=(0.13,) if QUICK else (0.15, 0.13, 0.11, 0.09, 0.07, 0.05),
    bandwidths=(0.03, 0.06) if QUICK else (0.015, 0.03, 0.045, 0.06, 0.09),
    n_jobs=2,
    out=OUT,
)
for row in report["models"]:
    print(row)
print("Spearman's rho per seed:", report["rho"], "mean:", report["rho_mean"])
print("best LWR bandwidth (cm) by each way of scoring:", report["best_bandwidth_cm"])

# %%
img = plt.imread(os.path.join(OUT, "closed_loop_model_selection.png"))
plt.figure(figsize=(10, 4))
plt.imshow(img)
plt.axis("off")
plt.show()

# %% [markdown]
# The same question for Girgin and Ugur's push: leave one final wrist angle out, score each
# force model offline (force RMSE against the held-out angle's demonstrations) and by the push
# executed at that angle with the model's `F_des` in the coupling term and the box misplaced
# by 5 cm (the final box error), and compare the two rankings. Over 10 seeds on the planar
# arm the agreement is weak (rho 0.34 ± 0.25): both ways put the angle-blind HMM-GMR last,
# the other three models end within 0.03 cm of each other
# (`sim/pushing/model_selection.py`).

# %%
push = pushing_model_selection(
    seeds=1 if QUICK else 3,
    wrists=(0.7, 0.95, 1.2) if QUICK else None,
    n_demos=2 if QUICK else 3,
    out=os.path.join(OUT, "pushing"),
)
for row in push["models"]:
    print(row)
print("Spearman's rho per seed:", push["rho"], "mean:", push["rho_mean"])
img = plt.imread(os.path.join(OUT, "pushing", "pushing_model_selection.png"))
plt.figure(figsize=(10, 4))
plt.imshow(img)
plt.axis("off")
plt.show()

# %% [markdown]
# ## 3. Gains that trust the model where it is sure
#
# `ForceCoupling(variance_scaling="inverse")` and `AdmittanceAdapter(variance_scaling=...)`
# scale each channel's gain by `1 / (1 + σ/σ_ref)`; `deadband_k=k` applies no correction while
# `|F − F_des| < k σ`. Both are off by default. The comparison runs the insertion (LWR-4, round
# peg) and the planar push with constant gains, inverse scaling and the dead-band.

# %%
variance = run_variance_comparison(
    seeds=1 if QUICK else 5,
    n_jobs=2,
    out=os.path.join(OUT, "variance"),
    insertion_depths=(0.13,) if QUICK else (0.13, 0.09),
)
for row in variance["summary"]:
    print(row)

# %% [markdown]
# ## 4. A library that grows with its executions
#
# Only successful executions without any stop, tracking their own reference within the
# documented threshold, become demonstrations (`sim.insertion.growth.accept_execution`).

# %%
growth = run_growth(
    seeds=1 if QUICK else 5,
    n_jobs=2,
    out=os.path.join(OUT, "growth"),
    **({"new_depths": (0.13,), "test_depths": (0.12,)} if QUICK else {}),
)
for row in growth["summary"]:
    print(row)
steps = [r["step"] for r in growth["summary"]]
pred = [r["prediction_rmse_N_mean"] for r in growth["summary"]]
track = [r["force_rmse_N_mean"] for r in growth["summary"]]
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(steps, pred, "o-", label="held-out prediction RMSE")
ax.plot(steps, track, "s-", label="execution force-tracking RMSE")
ax.set_xlabel("executions added to the library")
ax.set_ylabel("RMSE (N)")
ax.legend()
plt.show()
