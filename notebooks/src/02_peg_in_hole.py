# %% [markdown]
# # Peg-in-hole: transferring a contact skill to a new hole depth
#
# Kramberger et al. (Humanoids 2016) record peg-in-hole demonstrations at several hole depths
# and generalize a *complete skill* — the Cartesian trajectory (a DMP) **and** the
# force/torque profile (RBF weights over the DMP phase) — to a depth that was never
# demonstrated, by locally weighted regression. The skill is then executed with an admittance
# law driven by the force error (eqs. 14–15) and DMP phase stopping.
#
# Here the robot is a simulated KUKA LWR-4 (MuJoCo, written from the published kinematics),
# the peg is round (30 mm, 0.3 mm clearance), and a scripted compliant teacher plays the
# human demonstrator.

# %%
import os

import matplotlib.pyplot as plt
import numpy as np

from asm import LWRRBFRegressor, MovementGeneralizer, NearestDemoRegressor, Skill
from asm.ilc import IterativeOffsetLearner
from asm.model_selection import PAPER_LIBRARY_DEPTHS
from sim.insertion.experiment import default_adapter
from sim.insertion.demonstrator import record_library
from sim.insertion.env import InsertionEnv
from sim.insertion.execution import execute

QUICK = bool(os.environ.get("ASM_QUICK"))
DEPTHS = (0.16, 0.12, 0.08) if QUICK else tuple(float(d) for d in PAPER_LIBRARY_DEPTHS)
QUERY = 0.13  # m, not in the library
print("library depths (m):", DEPTHS, " query:", QUERY)

# %% [markdown]
# ## 1. The library of demonstrations
#
# Each recording starts at the first contact (the approach is segmented away, as in the
# paper) and holds the peg-tip pose (position + unit quaternion), velocities, accelerations
# and the wrench in the tool frame (environment on the peg, weight removed).

# %%
library = record_library("lwr4", "round", list(DEPTHS), seed=0, n_jobs=2)
print(library)
fig = library.plot()
_ = fig.suptitle("library: forces and torques over progress")

# %% [markdown]
# ## 2. Generalize the movement and the forces to 13 cm
#
# `MovementGeneralizer` regresses the DMP parameter vector `[weights, tau, goal]` over depth
# (eq. 6, tricube kernel of eq. 13; quaternion goals renormalised). `LWRRBFRegressor` does
# the same for the force/torque profiles (eqs. 4–13). The baseline is the nearest
# demonstration's profile.

# %%
movement = MovementGeneralizer(out_of_range="nearest").fit(library)
dmp = movement.generalize([QUERY])
print("generalized duration tau = %.2f s, goal z = %.4f m" % (dmp.tau_, dmp.goal_[2]))

X, y, groups = library.to_table()
lwr = LWRRBFRegressor(out_of_range="nearest").fit(X, y)
nearest = NearestDemoRegressor().fit(X, y)

s = np.linspace(0, 1, 400)
fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
for d in library:
    axes[0].plot(d.progress, d.positions[:, 2], color="0.7", lw=0.8)
    axes[1].plot(d.progress, d.wrench[:, 2], color="0.7", lw=0.8)
axes[0].plot(s, dmp.rollout(np.linspace(0, dmp.tau_, 400))[:, 2], "r", label="generalized")
axes[1].plot(s, lwr.profile([QUERY])(s)[:, 2], "r", label="LWR-generalized Fz")
axes[1].plot(s, nearest.profile([QUERY])(s)[:, 2], "b:", label="nearest demonstration")
axes[0].set_ylabel("z (m)")
axes[1].set_ylabel("Fz (N)")
axes[1].set_xlabel("progress s")
axes[0].legend()
axes[1].legend()
fig.suptitle("library (grey) and the skill generalized to 13 cm")
fig.tight_layout()

# %% [markdown]
# ## 3. Execute with adaptation and phase stopping
#
# The admittance law turns the error between expected and measured wrench (rotated into the
# tool frame) into position and orientation offsets added to the DMP's output; phase
# stopping slows the DMP while the error is large. The generalized forces should be tracked
# better and need less phase stopping than the nearest demonstration's.

# %%
results = {}
for name, model in (("generalized (LWR)", lwr), ("nearest demonstration", nearest)):
    env = InsertionEnv("lwr4", "round", depth=QUERY, seed=0)
    results[name] = execute(env, Skill(movement, model, [QUERY]), alpha_s=0.005,
                            adapter=default_adapter("lwr4"))
for name, res in results.items():
    print(f"{name:22s} force RMSE {res.force_rmse():5.2f} N  peak {res.peak_force:5.1f} N  "
          f"time/ideal {res.relative_duration:.3f}  depth {100 * res.depth_reached:.1f} cm  "
          f"success {res.success}")

fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
for (name, res), c in zip(results.items(), ("g", "r"), strict=True):
    axes[0].plot(res.t, res.measured_wrench[:, 2], c, lw=1, label=f"measured, {name}")
    axes[0].plot(res.t, res.expected_wrench[:, 2], c + ":", lw=2, label=f"expected, {name}")
    axes[1].plot(res.t, res.progress, c, label=name)
res = results["generalized (LWR)"]
axes[1].plot(res.t, res.ideal_progress, "b--", label="ideal (no phase stopping)")
axes[0].set_ylabel("Fz (N)")
axes[1].set_ylabel("progress s")
axes[1].set_xlabel("time (s)")
axes[0].legend(fontsize=7)
axes[1].legend(fontsize=7)
fig.suptitle("Kramberger et al. 2016, Figs. 7-8: forces and phase evolution at 13 cm")
fig.tight_layout()

# %% [markdown]
# ## 4. Learning the feed-forward term over repetitions
#
# Over repeated executions at the same query, the offsets the admittance law produced are
# learned over the phase and fed forward, so the force error and the phase stopping shrink.

# %%
ilc = IterativeOffsetLearner(n_basis=40, gain=0.8, forgetting=0.0)
rows = []
for k in range(2 if QUICK else 4):
    env = InsertionEnv("lwr4", "round", depth=QUERY, seed=0)
    res = execute(env, Skill(movement, lwr, [QUERY]), alpha_s=0.005,
                  adapter=default_adapter("lwr4"), feedforward=ilc)
    rows.append((k + 1, res.force_rmse(), res.relative_duration))
    ilc.update(res.progress, res.adapter_offsets)
for k, rmse, rel in rows:
    print(f"repetition {k}: force RMSE {rmse:.2f} N, time/ideal {rel:.3f}")

# %% [markdown]
# ## 5. The whole experiment
#
# `run_insertion_experiment` runs the paper's protocol for the LWR-4 (round and square pegs)
# and the UR5 (round wooden peg, 1.2 mm, 50 Hz control) and writes tables and the figures in
# the style of the paper's Figs. 3–10. From the shell: `asm insertion --out results`. Its
# default physics is the lab's (`physics="lab"`: a hole of stacked 2 cm plates with their
# machining tolerances and a teacher that slows where the force rises); this notebook stays on
# the plain bore and the scripted teacher of sections 1–4 (`physics="bore"`).

# %%
from pathlib import Path  # noqa: E402

from IPython.display import Image, display  # noqa: E402

from sim.insertion.experiment import run_insertion_experiment  # noqa: E402

out = Path(os.environ.get("ASM_NOTEBOOK_OUT", "insertion_output"))
rows = run_insertion_experiment(
    robots_pegs=(("lwr4", "round"),), quick=QUICK, out=out, n_jobs=2, quiet=True,
    eval_depths=(0.13, 0.09) if not QUICK else (0.13,), ilc_repetitions=0, physics="bore",
)
for r in rows:
    print(f"{r['method']:8s} {r['depth_cm']:5.1f} cm  RMSE {r['force_rmse_N']:5.2f} N  "
          f"time/ideal {r['relative_duration']:.3f}  success {r['success']}")
for name in ("fig5_forces_lwr4_round.png", "fig8_phase_lwr4_round.png"):
    if (out / name).is_file():
        display(Image(filename=str(out / name)))
