"""The scripted compliant teacher: segmented, complete recordings whose forces change
qualitatively (not by a scale factor) with the hole depth."""

import numpy as np
import pytest

from asm.data import Demonstration, DemonstrationLibrary
from sim.insertion.demonstrator import demonstrate, record_library
from sim.robots.arms import get_robot

DEPTHS = (0.10, 0.04)


@pytest.fixture(scope="module")
def library():
    # the teacher's own recording (wrist sensor during the guiding): these tests are about
    # the teacher's press and segmentation; the LWR-4's default replays the motion
    # (tests/test_replayed_recording.py), where the bottom carries only the tool's weight
    return record_library("lwr4", "round", depths=DEPTHS, seed=0, recording="guided")


def _bottom_onset(demo):
    """Progress s = t / T and time t where the push on the bottom starts."""
    t = np.asarray(demo.t)
    fz = np.asarray(demo.wrench)[:, 2]
    press = demo.metadata["teacher"]["press_force"]
    k = int(np.flatnonzero(fz > 0.5 * press)[0])
    return t[k] / t[-1], t[k]


def test_library_holds_complete_segmented_recordings(library):
    assert isinstance(library, DemonstrationLibrary)
    assert len(library) == 2
    entry_z = get_robot("lwr4").hole_entry[2]
    for demo, depth in zip(library, DEPTHS, strict=True):
        assert isinstance(demo, Demonstration) and demo.kind == "cartesian"
        assert demo.params == {"depth": depth}
        pose = np.asarray(demo.motion)
        wrench = np.asarray(demo.wrench)
        T = len(demo.t)
        assert np.asarray(demo.velocities).shape == (T, 6)
        assert np.asarray(demo.accelerations).shape == (T, 6)
        np.testing.assert_allclose(np.linalg.norm(pose[:, 3:], axis=1), 1.0, atol=1e-9)
        # approach segmented away: starts where the peg engages the bore (the last sample
        # below the 2 N contact threshold, the next one above it), above the bottom
        assert demo.metadata["segmented_at"] > 0.1
        assert np.linalg.norm(wrench[0, :3]) < 2.0 < np.linalg.norm(wrench[2, :3])
        assert pose[0, 2] > entry_z - 0.02
        # ends pressed on the bottom with the teacher's force
        assert pose[-1, 2] == pytest.approx(entry_z - depth, abs=5e-4)
        press = demo.metadata["teacher"]["press_force"]
        assert wrench[-1, 2] == pytest.approx(press, rel=0.15)
        # it descended (velocity along -z) most of the time before the bottom
        vz = np.asarray(demo.velocities)[:, 2]
        assert np.median(vz[: T // 2]) < -0.01


def test_forces_differ_qualitatively_with_depth(library):
    deep, shallow = library[0], library[1]
    s_deep, t_deep = _bottom_onset(deep)
    s_shallow, t_shallow = _bottom_onset(shallow)
    # the bottom is reached later, absolutely and relative to the whole recording (the
    # press of 0.15-0.22 s takes a larger share of the shorter recording)
    assert t_deep > t_shallow + 1.0
    assert s_deep > s_shallow + 0.05
    # the axial force profiles over progress are not rescaled copies of each other
    s = np.linspace(0, 1, 400)
    a = np.interp(s, np.asarray(deep.t) / deep.t[-1], np.asarray(deep.wrench)[:, 2])
    b = np.interp(s, np.asarray(shallow.t) / shallow.t[-1], np.asarray(shallow.wrench)[:, 2])
    k = (a @ b) / (b @ b)
    assert np.linalg.norm(a - k * b) / np.linalg.norm(a) > 0.3
    # friction along the bore (axial force while sliding) grows with the insertion depth
    t = np.asarray(deep.t)
    z = np.asarray(deep.motion)[:, 2]
    fz = np.asarray(deep.wrench)[:, 2]
    entry_z = get_robot("lwr4").hole_entry[2]
    inserted = entry_z - z
    sliding = t < t_deep - 0.1
    early = sliding & (inserted > 0.02) & (inserted < 0.04)
    late = sliding & (inserted > 0.07) & (inserted < 0.09)
    assert np.mean(fz[early]) > 0.3
    assert np.mean(fz[late]) > 1.3 * np.mean(fz[early])


def test_demonstration_is_reproducible(library):
    again = demonstrate("lwr4", "round", DEPTHS[1], seed=1, habit_seed=0, recording="guided")
    np.testing.assert_array_equal(np.asarray(again.wrench), np.asarray(library[1].wrench))
    other = demonstrate("lwr4", "round", DEPTHS[1], seed=2, habit_seed=0, recording="guided")
    assert not np.array_equal(np.asarray(other.t), np.asarray(again.t)) or not np.array_equal(
        np.asarray(other.wrench), np.asarray(again.wrench)
    )


@pytest.mark.parametrize("robot,peg", [("lwr4", "square"), ("ur5", "round")])
def test_other_robot_and_peg(robot, peg):
    demo = demonstrate(robot, peg, 0.04, seed=3)
    entry_z = get_robot(robot).hole_entry[2]
    assert np.asarray(demo.motion)[-1, 2] == pytest.approx(entry_z - 0.04, abs=5e-4)
    assert demo.metadata["robot"] == robot and demo.metadata["peg"] == peg
    assert demo.metadata["stop_reason"] is None


def test_record_library_validates():
    with pytest.raises(ValueError, match="depths"):
        record_library(depths=())


def test_default_physics_options_change_nothing():
    """``physics=PhysicsOptions()`` (or a dict of defaults) is the plain default teacher."""
    from sim.insertion.plates import PhysicsOptions

    plain = demonstrate("lwr4", "round", 0.04, seed=5)
    for physics in (PhysicsOptions(), {"fixture": "bore", "teacher": "scripted"}):
        same = demonstrate("lwr4", "round", 0.04, seed=5, physics=physics)
        np.testing.assert_array_equal(np.asarray(same.wrench), np.asarray(plain.wrench))
        np.testing.assert_array_equal(np.asarray(same.motion), np.asarray(plain.motion))
    with pytest.raises(ValueError, match="teacher"):
        demonstrate("lwr4", "round", 0.04, physics={"teacher": "nobody"})


def test_the_recorder_segments_with_the_shared_contact_detector():
    """The recording starts where asm.preprocessing.contact_intervals finds the contact."""
    from asm.preprocessing import contact_intervals
    from sim.insertion.demonstrator import first_contact_tick

    forces = np.zeros((200, 3))
    forces[37:, 2] = -3.0  # the peg meets the bore at tick 37, 3 N > 2 N
    forces[120:, 0] = 1.0
    assert first_contact_tick(forces, 0.001, 2.0) == 37
    assert first_contact_tick(np.zeros((50, 3)), 0.001, 2.0) is None
    t = 0.001 * np.arange(200)
    assert contact_intervals(t, forces, on=2.0, cutoff_hz=None, min_contact_s=0.0)[0, 0] == 37
    with pytest.raises(ValueError, match="contact_threshold"):
        demonstrate("lwr4", "round", 0.08, seed=0, contact_threshold=0.0)
