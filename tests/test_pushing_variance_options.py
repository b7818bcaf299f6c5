"""run_pushing_variance with a given gain, per-channel K2 and the damped pseudo-inverse."""

import numpy as np
import pytest

from asm.coupling import ForceCoupling


@pytest.mark.slow
def test_constant_variant_is_the_hand_built_coupling():
    from sim.pushing.demonstrator import build_pushing_skill, execute_push, make_env
    from sim.pushing.tables import run_metrics
    from sim.pushing.variance import run_pushing_variance

    kw = {"K1": 2.0, "K2": (1.0, 0.0, 0.0), "mapping": "damped_pinv"}
    rows = run_pushing_variance([0], variants=("constant",), n_jobs=1, **kw)
    assert [(r["condition"], r["mapping"], r["K1"]) for r in rows] == [
        ("default", "damped_pinv", 2.0),
        ("misplaced", "damped_pinv", 2.0),
    ]
    sk = build_pushing_skill("planar", seed=0)
    cp = ForceCoupling(K1=2.0, K2=[1.0, 0.0, 0.0], mapping="damped_pinv")
    env = make_env("planar", misplacement=0.05, seed=100)
    res = execute_push(env, sk.dmp, profile=sk.profile(), coupling=cp, self_motion=sk.self_motion())
    expected = 100 * run_metrics(res, sk)["final_pos_error_m"]
    assert rows[1]["final_pos_error_cm"] == pytest.approx(expected, rel=1e-12)
    assert np.isfinite(rows[0]["final_pos_error_cm"])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"mapping": "pinv"}, "mapping"), ({"K1": -1.0}, "K1"), ({"K2": (1.0, np.nan)}, "K2")],
)
def test_bad_coupling_options_are_named(kwargs, match):
    from sim.pushing.variance import run_pushing_variance

    with pytest.raises(ValueError, match=match):
        run_pushing_variance([0], n_jobs=1, **kwargs)
