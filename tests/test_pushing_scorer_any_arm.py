"""Model selection of the push on an arm of your own: ``PushingScorer(env="mujoco", robot=)``
and ``asm cv --task pushing --env mujoco --robot PATH.xml --tool NAME``."""

from __future__ import annotations

import json
import math

import jsonschema
import pytest

from sim.cli import main
from sim.cli.json_schema import SCHEMAS
from sim.pushing.scoring import PushingScorer
from sim.robots.arms import RobotDescription
from tests._foreign_arms import write_arm


@pytest.fixture(scope="module")
def arm(tmp_path_factory):
    return write_arm(tmp_path_factory.mktemp("arm"), 7, "position")


def test_the_scorer_needs_its_robot_exactly_with_the_mujoco_env(arm):
    desc = RobotDescription.from_mjcf(arm, tool="flange", home="ready")
    with pytest.raises(ValueError, match="robot: expected a RobotDescription with env='mujoco'"):
        PushingScorer("mujoco")
    with pytest.raises(ValueError, match="robot: expected"):
        PushingScorer("planar", robot=desc)
    scorer = PushingScorer("mujoco", robot=desc)
    assert scorer.robot is desc


def test_cv_holds_out_each_wrist_angle_of_the_arms_pushes(arm, capsys):
    argv = ["cv", "--task", "pushing", "--env", "mujoco", "--robot", str(arm), "--tool"]
    argv += ["flange", "--home", "ready", "--wrists", "0.2,0.45,0.7", "--demos", "1"]
    assert main([*argv, "--model", "lwr,hmm-gmr", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    jsonschema.validate(doc, SCHEMAS["cv"])
    rows = doc["tables"]["rows"]
    assert {r["model"] for r in rows} == {"lwr", "hmm-gmr"}
    held = sorted({r["held_out_wrist"] for r in rows})
    assert held == [0.2, 0.45, 0.7]
    assert all(math.isfinite(r["rmse_N"]) and r["rmse_N"] > 0 for r in rows if r["rmse_N"])
    assert main([*argv[:5], "--robot", "ur5", "--quiet"]) == 2
    assert "--env mujoco: give --robot PATH.xml" in capsys.readouterr().err
