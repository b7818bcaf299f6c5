"""The teacher's landing and dwell, the bottom's stiffness and the wrench source: the options
the sensitivity study sweeps (known answers, and what a demonstration shows of them)."""

from types import SimpleNamespace

import mujoco
import numpy as np
import pytest

from sim.insertion.holes import SOLREF
from sim.insertion.plates import LAB, REACTIVE_PRESS_TIME, PhysicsOptions, make_env
from sim.insertion.replay import RECORDINGS, WRENCH_SOURCES, resolve_recording
from sim.insertion.teacher import (
    LANDING_ZONE,
    SPREADS,
    ReactiveHand,
    ReactiveStyle,
    landing_scale,
    sample_reactive_style,
)


def test_landing_scale_is_constant_deceleration_floored():
    z = LANDING_ZONE
    assert landing_scale(2 * z, 0.25) == 1.0  # above the zone: the full pace
    assert landing_scale(z, 0.25) == 1.0
    # inside: v / v0 = sqrt(gap / zone) (v^2 = 2 a gap: constant deceleration)
    assert landing_scale(0.25 * z, 0.1) == pytest.approx(0.5)
    assert landing_scale(0.04 * z, 0.1) == pytest.approx(0.2)
    assert landing_scale(0.001 * z, 0.1) == pytest.approx(0.1)  # the floor
    assert landing_scale(-1e-3, 0.3) == pytest.approx(0.3)  # past the known bottom
    assert landing_scale(0.0, 1.0) == 1.0  # landing_speed 1: no braking anywhere


def test_braking_hand_follows_the_law_above_the_known_bottom():
    """A hand descending freely (no force) 8 mm above the bottom it knows: its commanded
    pace is v0 down to the zone, then v0 sqrt(gap / zone), then the floor."""
    entry_z, dt, v, depth = 0.5, 0.001, 0.04, 0.1
    env = SimpleNamespace(control_dt=dt, hole_entry_pose=np.array([0, 0, entry_z, 1, 0, 0, 0]))
    st = ReactiveStyle(
        speed=v, speed_wobble=0.0, offset=(0.0, 0.0), press_force=10.0, landing_speed=0.2
    )
    bottom = entry_z - depth
    z = bottom + 0.008
    obs = SimpleNamespace(
        t=0.0,
        wrench_world=np.zeros(6),
        insertion_depth=depth - 0.008,
        tcp_pose=np.array([0.0, 0.0, z, 1.0, 0.0, 0.0, 0.0]),
    )
    hand = ReactiveHand(st, env, obs, depth=depth)
    hand.phase = "insert"
    gaps, paces = [], []
    for k in range(2000):
        obs.t, obs.tcp_pose[2] = k * dt, z
        before = float(hand.command()[2])
        hand.update(obs)
        z = float(hand.command()[2])  # the stiff robot follows the command
        gaps.append(before - bottom)
        paces.append((before - z) / dt)
        if z < bottom - 1e-3:
            break
    gaps, paces = np.array(gaps), np.array(paces)
    expected = v * np.array([landing_scale(g, 0.2) for g in gaps])
    np.testing.assert_allclose(paces, expected, rtol=1e-9)
    assert paces[gaps > LANDING_ZONE].min() == pytest.approx(v)
    assert paces[gaps < 0.04 * LANDING_ZONE].max() == pytest.approx(0.2 * v)


def test_options_are_checked_and_name_the_field():
    assert REACTIVE_PRESS_TIME == SPREADS["press_time"][0]
    assert PhysicsOptions().bottom_timeconst == SOLREF[0]
    with pytest.raises(ValueError, match="landing_speed"):
        LAB.with_(landing_speed=0.0)
    with pytest.raises(ValueError, match="landing_speed"):
        LAB.with_(landing_speed=1.5)
    with pytest.raises(ValueError, match="press_time"):
        LAB.with_(press_time=5.0)
    with pytest.raises(ValueError, match="bottom_timeconst"):
        LAB.with_(bottom_timeconst=0.0)
    # the scripted teacher has its own landing and dwell: nothing is silently ignored
    with pytest.raises(ValueError, match="reactive"):
        PhysicsOptions(landing_speed=0.5)
    with pytest.raises(ValueError, match="reactive"):
        PhysicsOptions(press_time=0.5)
    assert not PhysicsOptions(bottom_timeconst=0.01).is_default


def test_press_time_moves_the_nominal_only():
    """The same random draws: only the nominal dwell scales."""
    a = sample_reactive_style(np.random.default_rng(3), 0.1)
    b = sample_reactive_style(np.random.default_rng(3), 0.1, press_time=0.8)
    assert b.press_time == pytest.approx(a.press_time * 0.8 / REACTIVE_PRESS_TIME)
    assert (a.speed, a.offset, a.tilt) == (b.speed, b.offset, b.tilt)
    assert a.landing_speed == 1.0
    assert (
        sample_reactive_style(np.random.default_rng(3), 0.1, landing_speed=0.3).landing_speed == 0.3
    )


def test_bottom_timeconst_reaches_the_bottom_geom_only():
    env = make_env("lwr4", "round", 0.08, 0, physics=LAB.with_(bottom_timeconst=0.01))
    m = env.model
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "hole_bottom")
    assert m.geom_solref[g, 0] == pytest.approx(0.01)
    wall = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "hole_p0_wall0")
    assert m.geom_solref[wall, 0] == pytest.approx(SOLREF[0])


def test_recording_modes_and_their_wrench_sources():
    assert RECORDINGS == ("replayed", "replayed_wrist", "guided")
    assert WRENCH_SOURCES == {
        "replayed": "joint_torques",
        "replayed_wrist": "wrist_sensor",
        "guided": "wrist_sensor",
    }
    assert resolve_recording("replayed_wrist", "ur5") == "replayed_wrist"
    with pytest.raises(ValueError, match="recording"):
        resolve_recording("replay", "lwr4")


def test_a_braking_teacher_lands_slower_and_dwells_as_told():
    """Two demonstrations at the same seed: with ``landing_speed=0.25`` the tool meets the
    bottom at about a quarter of the pace of the one that does not brake; with no spread
    (``variability=0``) the recording rests on the bottom for about the stated dwell."""
    from sim.insertion.demonstrator import demonstrate

    def landing(opts):
        d = demonstrate("lwr4", "round", 0.06, 0, physics=opts, recording="guided")
        z = np.asarray(d.motion)[:, 2]
        vz = np.asarray(d.velocities)[:, 2]
        t = np.asarray(d.t)
        # the first sample within 0.1 mm of where the peg comes to rest: the landing (the
        # braking law's floor is reached 0.3 mm above the bottom for landing_speed 0.25)
        i = int(np.argmax(z < z.min() + 1e-4))
        return -vz[i], t[-1] - t[i], d

    base = LAB.with_(variability=0.0)
    v_fast, _, d = landing(base)
    v_slow, _, _ = landing(base.with_(landing_speed=0.25))
    pace = d.metadata["teacher"]["speed"]
    assert v_fast == pytest.approx(pace, rel=0.15)  # measured 0.94 x the pace
    assert v_slow == pytest.approx(0.25 * pace, rel=0.15)  # measured 0.24 x
    _, dwell_short, _ = landing(base.with_(press_time=0.2))
    _, dwell_long, _ = landing(base.with_(press_time=0.8))
    # the dwell is the stated one plus the 50 ms the teacher needs to feel the stall
    assert dwell_short == pytest.approx(0.2 + ReactiveHand.STALL_WINDOW, abs=0.03)
    assert dwell_long - dwell_short == pytest.approx(0.6, abs=0.03)


def test_the_command_line_offers_every_recording():
    from sim.cli.parsers import RECORDING_CHOICES, recording_mode

    assert RECORDING_CHOICES == ("paper", *RECORDINGS)
    assert recording_mode("replayed_wrist") == "replayed_wrist"
    assert recording_mode("paper") is None
