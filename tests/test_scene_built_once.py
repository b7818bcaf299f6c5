"""The lab's insertion scene (plates, grip) is built once, from its options, with the base
environment's checks (issue 20: the physics env built the default scene and then again)."""

from __future__ import annotations

import pytest

import sim.insertion.env as env_module
from sim.insertion.plates import LAB, PhysicsOptions, make_env


@pytest.mark.parametrize("physics", [LAB, PhysicsOptions(grip_stiffness=50.0)])
def test_the_scene_is_compiled_once(monkeypatch, physics):
    calls = []
    build = env_module.build_insertion_model

    def counting(*args, **kwargs):
        calls.append(kwargs)
        return build(*args, **kwargs)

    monkeypatch.setattr(env_module, "build_insertion_model", counting)
    env = make_env("lwr4", "round", depth=0.08, physics=physics)
    assert len(calls) == 1
    assert calls[0]["grip_stiffness"] == physics.grip_stiffness
    assert (calls[0]["plates"] is not None) == (physics.fixture == "plates")
    # the compliant grip's peg hangs on hinges: no culling of its contacts (as before)
    assert env.physics is physics


def test_an_unreachable_hole_is_refused_with_the_lab_physics_too():
    with pytest.raises(ValueError, match="hole_entry: pre-insertion pose unreachable"):
        make_env("lwr4", "round", depth=0.08, physics=LAB, hole_entry=(2.5, 0.0, 0.25))
