"""The contract :mod:`sim.pushing.pymunk_adapter` relies on, checked against public pymunk.

The planar scene's fast tick calls chipmunk's C functions on pymunk's private C handles. The
contract: the names exist (in the capped pymunk 7), each C getter returns what the public
property returns, the C force/torque/step sequence moves a space exactly as the public
wrappers do, and ``idle`` tells when ``Space.step`` has deferred work to do.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import numpy as np
import pymunk
import pytest

from sim.faults import SafetyStop
from sim.pushing import pymunk_adapter as pa

ROOT = Path(__file__).resolve().parents[1]


def _space():
    """A box pushed by a dynamic gripper on a spring, one sub-step each."""
    space = pymunk.Space()
    space.gravity = (0.0, 0.0)
    box = pymunk.Body(5.0, pymunk.moment_for_box(5.0, (0.08, 0.08)))
    box.position = (0.1, 0.02)
    box.angle = 0.1
    box_shape = pymunk.Poly.create_box(box, (0.08, 0.08))
    box_shape.friction = 0.5
    grip = pymunk.Body(0.5, 1e-3)
    grip.position = (0.05, 0.0)
    grip.velocity = (0.3, 0.01)
    grip.angular_velocity = 0.2
    grip_shape = pymunk.Poly(grip, [(0.0, -0.02), (0.0, 0.02), (-0.01, 0.02), (-0.01, -0.02)])
    space.add(box, box_shape, grip, grip_shape)
    return space, box, grip


def test_pymunk_is_the_capped_major_version_and_has_every_name():
    major = int(pymunk.version.split(".")[0])
    cap = re.search(r'"pymunk>=[\d.]+,<(\d+)"', (ROOT / "pyproject.toml").read_text())
    assert cap is not None and major < int(cap.group(1))  # the cap this contract is for
    space, box, grip = _space()
    assert pa.supports(space, box, grip)
    lib = pa.functions()
    assert all(callable(getattr(lib, f)) for f in pa.FUNCTIONS)
    for name in pa.DEFERRED:
        assert hasattr(space, name), name


def test_the_ci_pin_is_within_the_cap():
    pin = re.search(r"^pymunk==(\S+)$", (ROOT / ".ci" / "constraints.txt").read_text(), re.M)
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    (spec,) = [d for d in cfg if d.startswith("pymunk")]
    assert pin is not None and int(pin.group(1).split(".")[0]) < int(spec.split("<")[1])


def test_the_c_getters_return_the_public_properties():
    space, box, grip = _space()
    space.step(1e-3)  # some motion and a contact
    lib = pa.functions()
    for body in (box, grip):
        h = pa.body_handle(body)
        p, v = lib.cpBodyGetPosition(h), lib.cpBodyGetVelocity(h)
        assert (p.x, p.y) == tuple(body.position)
        assert (v.x, v.y) == tuple(body.velocity)
        assert lib.cpBodyGetAngle(h) == body.angle
        assert lib.cpBodyGetAngularVelocity(h) == body.angular_velocity
        assert lib.cpBodyGetTorque(h) == body.torque


def test_the_c_step_equals_the_public_step():
    """The scene's sub-step (spring force, torque, step) both ways: the same bits."""
    public, direct = _space(), _space()
    lib = pa.functions()
    h = 1e-3
    for k in range(200):
        fx, fy, tz = 30.0 * np.cos(0.03 * k), 5.0, 0.01 * np.sin(0.05 * k)
        _, _, g = public
        g.apply_force_at_world_point((fx, fy), tuple(g.position))
        g.torque += tz
        public[0].step(h)
        space, _, g = direct
        assert k == 0 or pa.idle(space)
        gb = pa.body_handle(g)
        p = lib.cpBodyGetPosition(gb)
        lib.cpBodyApplyForceAtWorldPoint(gb, (fx, fy), (p.x, p.y))
        lib.cpBodySetTorque(gb, lib.cpBodyGetTorque(gb) + tz)
        if k == 0:
            space.step(h)  # the first step checks the bodies' masses (deferred work)
        else:
            lib.cpSpaceStep(pa.space_handle(space), h)
    for a, b in zip(public[1:], direct[1:], strict=True):
        assert tuple(a.position) == tuple(b.position)
        assert tuple(a.velocity) == tuple(b.velocity)
        assert (a.angle, a.angular_velocity) == (b.angle, b.angular_velocity)
    assert public[1].position != pymunk.Vec2d(0.1, 0.02)  # the box was pushed


def test_idle_sees_the_deferred_work_of_space_step():
    space, _, _ = _space()
    assert not pa.idle(space)  # new bodies: the first step checks their masses
    space.step(1e-3)
    assert pa.idle(space)
    space.add_post_step_callback(lambda s, key: None, "key")
    assert not pa.idle(space)
    space.step(1e-3)
    assert pa.idle(space)


def test_without_the_private_names_the_scene_uses_the_public_api(monkeypatch):
    space, box, grip = _space()

    class Plain:  # a body without the C handle
        pass

    assert not pa.supports(space, box, Plain())
    monkeypatch.setattr(pa, "_lib", None)
    assert not pa.supports(space, box, grip)


@pytest.mark.parametrize("compliant", [True, False])
def test_the_scene_ticks_the_same_with_and_without_the_c_calls(compliant, monkeypatch):
    """PlanarPushingEnv episodes, fast path vs the public API only: the same to the bit."""
    from sim.pushing.planar_env import PlanarPushingEnv

    def run():
        kw = {} if compliant else {"wrist_stiffness": None}
        env = PlanarPushingEnv(**kw)
        q = np.asarray(env.reset(seed=0).q, dtype=float)
        out = []
        for k in range(150):
            try:
                obs = env.step(q + np.array([0.0, 4e-4, -2e-4]) * min(k, 60))
            except SafetyStop as stop:  # the same stop, at the same tick, both ways
                return np.array(out), str(stop)
            out.append(np.concatenate([np.ravel(obs.wrench), np.ravel(obs.box_pose)]))
        return np.array(out), None

    calls = []
    handle = pa.body_handle
    monkeypatch.setattr(pa, "body_handle", lambda b: calls.append(1) or handle(b))
    fast, stop_fast = run()
    n_fast = len(calls)
    monkeypatch.setattr(pa, "_lib", None)
    slow, stop_slow = run()
    assert n_fast > 0 and len(calls) == n_fast  # the C calls ran in the first run only
    assert len(fast) > 20 and stop_fast == stop_slow
    assert np.abs(fast[:, :3]).max() > 0.1  # a wrench was measured (the gripper moved)
    np.testing.assert_array_equal(fast, slow)
