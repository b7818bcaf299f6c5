"""Input classes closed for ROS bags (asm.rosbag, ``asm import-bag``) and the Gymnasium envs.

ROS bags: every OSError on a bag, ``--params-csv`` or ``-o`` is one line ``asm import-bag:
error: OPTION: ...`` with exit code 2 (no traceback); the output is written whole or not at
all; a ``JointState`` naming a joint twice is refused; ``rate`` and the resampled grid are
bounded (``MAX_RATE``, ``MAX_RESAMPLED_SAMPLES``).

Gymnasium: ``action_period`` is bounded (``MAX_ACTION_PERIOD``, ``MAX_ACTION_TICKS``); the
``expected_wrench`` callable is checked at every evaluation; every constructor argument and
``reset``/``step`` input of the wrong type or out of range raises ``TypeError`` or
``ValueError`` naming it.
"""

from __future__ import annotations

import errno
import importlib.util
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from asm.data import DemonstrationLibrary
from sim.cli import main

HAVE_ROSBAGS = importlib.util.find_spec("rosbags") is not None
HAVE_GYM = importlib.util.find_spec("gymnasium") is not None
needs_rosbags = pytest.mark.skipif(not HAVE_ROSBAGS, reason="the 'ros' extra is not installed")
needs_gym = pytest.mark.skipif(not HAVE_GYM, reason="the 'gym' extra is not installed")

if HAVE_ROSBAGS:
    from test_rosbag import (
        JOINT_ORDER,
        joint_series,
        joints_at,
        pose_series,
        stamps,
        wrench_series,
        write_bag,
    )

    import asm._rosbag_bag as rb_bag
    import asm._rosbag_time as rb_time
    import asm.rosbag as rb
    from asm.rosbag import read_rosbag, read_rosbags

# ============================================================================ ROS bags


@pytest.fixture
def bag(tmp_path):
    return write_bag(tmp_path / "b", "sqlite3", {"/wrench": wrench_series()})


def _import(bag, output, *extra: str) -> list[str]:
    return ["import-bag", str(bag), "-o", str(output), "--wrench-topic", "/wrench", *extra]


def _one_line_error(capsys, *words: str) -> str:
    """The run's stderr: exactly one line ``asm import-bag: error: ...`` holding ``words``."""
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("asm import-bag: error: "), err
    assert "Traceback" not in err
    for w in words:
        assert w in err, (w, err)
    return err


def _leftovers(folder: Path) -> list[str]:
    """Temporary files or folders the writer left beside its target."""
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


ARGV_NOPE = ["import-bag", "nope.bag", "-o", "lib.npz", "--wrench-topic", "/w"]


@needs_rosbags
def test_a_missing_bag_is_one_line_exit_2_in_a_real_process(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "sim.cli", *ARGV_NOPE],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert r.returncode == 2
    assert r.stderr.startswith("asm import-bag: error: BAG: no ROS bag at 'nope.bag'")
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert not (tmp_path / "lib.npz").exists()


@needs_rosbags
def test_the_second_of_two_bags_missing_names_it(bag, tmp_path, capsys):
    argv = ["import-bag", str(bag), str(tmp_path / "gone.bag"), "-o", str(tmp_path / "l.npz")]
    assert main([*argv, "--wrench-topic", "/wrench"]) == 2
    _one_line_error(capsys, "BAG: no ROS bag at", "gone.bag")


@needs_rosbags
def test_an_unreadable_bag_is_one_line(bag, tmp_path, capsys, monkeypatch):
    def denied(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied", str(bag))

    monkeypatch.setattr(rb_bag, "_read", denied)  # an OSError from deep inside the reader
    assert main(_import(bag, tmp_path / "l.npz")) == 2
    _one_line_error(capsys, "BAG: cannot read", "Permission denied", str(bag))


@needs_rosbags
def test_output_naming_a_folder(bag, tmp_path, capsys):
    folder = tmp_path / "lib.npz"
    folder.mkdir()
    assert main(_import(bag, folder)) == 2
    _one_line_error(capsys, "-o/--output:", "is a folder")
    assert folder.is_dir() and not any(folder.iterdir())


@needs_rosbags
def test_output_in_a_missing_folder_or_under_a_file(bag, tmp_path, capsys):
    assert main(_import(bag, tmp_path / "no" / "lib.npz")) == 2
    _one_line_error(capsys, "-o/--output: no folder")
    (tmp_path / "file").write_text("x")
    assert main(_import(bag, tmp_path / "file" / "lib.npz")) == 2
    _one_line_error(capsys, "-o/--output:")


@needs_rosbags
def test_output_name_too_long(bag, tmp_path, capsys):
    output = tmp_path / ("x" * 300 + ".npz")  # over NAME_MAX (255 on Linux, macOS)
    assert main(_import(bag, output)) == 2
    _one_line_error(capsys, "-o/--output: cannot write", os.strerror(errno.ENAMETOOLONG))


@needs_rosbags
@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="needs a non-root POSIX user")
def test_output_in_a_read_only_folder(bag, tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        assert main(_import(bag, ro / "lib.npz")) == 2
    finally:
        ro.chmod(0o700)
    _one_line_error(capsys, "-o/--output: cannot write", "Permission denied")


@needs_rosbags
def test_output_unwritable_is_found_before_reading(bag, tmp_path, capsys, monkeypatch):
    import tempfile

    def denied(*args, **kwargs):
        raise PermissionError(errno.EACCES, "Permission denied")

    read = []
    monkeypatch.setattr(tempfile, "mkstemp", denied)  # as in a folder without write access
    monkeypatch.setattr(rb, "read_rosbag", lambda *a, **k: read.append(a))
    assert main(_import(bag, tmp_path / "lib.npz")) == 2
    _one_line_error(capsys, "-o/--output: cannot write", "Permission denied")
    assert read == []  # refused before any bag was read


class _HalfFull:
    """A file that takes half of what it is given, then raises ENOSPC (a full disk)."""

    def __init__(self, fh):
        self.fh = fh

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.fh.close()

    def write(self, data):
        self.fh.write(data[: len(data) // 2])
        self.fh.flush()
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def flush(self):
        self.fh.flush()

    def fileno(self):
        return self.fh.fileno()


def _full_disk(monkeypatch, stage: str) -> None:
    """Make the writer of asm.atomic fail with ENOSPC while writing or while syncing."""
    import asm.atomic

    if stage == "write":
        fdopen = os.fdopen
        monkeypatch.setattr(asm.atomic.os, "fdopen", lambda *a, **k: _HalfFull(fdopen(*a, **k)))
    else:

        def fsync(fd):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        monkeypatch.setattr(asm.atomic.os, "fsync", fsync)


@needs_rosbags
@pytest.mark.parametrize("stage", ["write", "fsync"])
def test_a_full_disk_leaves_the_good_file_and_no_temporary_file(
    bag, tmp_path, capsys, monkeypatch, stage
):
    output = tmp_path / "lib.npz"
    assert main(_import(bag, output, "--quiet")) == 0
    good = output.read_bytes()
    other = write_bag(tmp_path / "c", "sqlite3", {"/wrench": wrench_series(stamps(0, 50.0, 90))})
    _full_disk(monkeypatch, stage)
    assert main(_import(other, output)) == 2
    monkeypatch.undo()
    _one_line_error(capsys, "-o/--output: cannot write", "No space left on device", "unchanged")
    assert output.read_bytes() == good  # the earlier library, whole
    assert _leftovers(tmp_path) == []
    assert len(DemonstrationLibrary.load(output)[0].t) == 201


@needs_rosbags
@pytest.mark.parametrize("stage", ["write", "fsync"])
def test_a_full_disk_with_no_file_before_leaves_none(bag, tmp_path, capsys, monkeypatch, stage):
    _full_disk(monkeypatch, stage)
    assert main(_import(bag, tmp_path / "lib.npz")) == 2
    monkeypatch.undo()
    _one_line_error(capsys, "No space left on device")
    assert not (tmp_path / "lib.npz").exists() and _leftovers(tmp_path) == []


@needs_rosbags
def test_the_written_library_keeps_the_umask_mode(bag, tmp_path):
    output = tmp_path / "lib.npz"
    assert main(_import(bag, output, "--quiet")) == 0
    umask = os.umask(0)
    os.umask(umask)
    assert output.stat().st_mode & 0o777 == 0o666 & ~umask
    assert _leftovers(tmp_path) == []


@needs_rosbags
@pytest.mark.parametrize(
    ("content", "words"),
    [
        ("folder", ("--params-csv: cannot read",)),
        (b"\xff\xfe\x00bag,depth\x00\xff", ("--params-csv:", "not a UTF-8 CSV")),
        ("bag,depth\n{bag},nan\n", ("--params-csv: depth='nan'", "not a finite number")),
        ("bag,depth\n{bag},1e999\n", ("--params-csv: depth='1e999'",)),
        ("bag,depth\n{bag},0.1,0.2\n", ("--params-csv: None=", "more cells than the header")),
        ("bag,depth\n{bag},0.1\n{bag},0.2\n", ("--params-csv: two rows with bag=",)),
    ],
)
def test_params_csv_problems_are_one_line(bag, tmp_path, capsys, content, words):
    table = tmp_path / "params.csv"
    if content == "folder":
        table.mkdir()
    elif isinstance(content, bytes):
        table.write_bytes(content)
    else:
        table.write_text(content.format(bag=bag))
    assert main(_import(bag, tmp_path / "l.npz", "--params-csv", str(table))) == 2
    _one_line_error(capsys, *words)
    assert not (tmp_path / "l.npz").exists()


@needs_rosbags
@pytest.mark.parametrize(
    ("option", "value", "words"),
    [
        ("--rate", "abc", ("--rate: expected a rate in (0, 100000] Hz",)),
        ("--rate", "1e12", ("--rate: expected a rate in (0, 100000] Hz",)),
        ("--rate", "inf", ("--rate:",)),
        ("--max-gap", "0", ("--max-gap: expected a positive time",)),
        ("--max-gap", "x", ("--max-gap:",)),
        ("--wrench-topic", "", ("--wrench-topic: expected a topic name",)),
        ("--pose-topic", "/nope", ("--pose-topic: topic '/nope' is not in",)),
    ],
)
def test_import_bag_options_are_named(bag, tmp_path, capsys, option, value, words):
    assert main([*_import(bag, tmp_path / "l.npz"), option, value]) == 2
    _one_line_error(capsys, *words)


@needs_rosbags
def test_max_gap_option_accepts_a_gap(tmp_path, capsys):
    ns = stamps(0.0, 100.0, 201)
    gappy = write_bag(tmp_path / "g", "sqlite3", {"/wrench": wrench_series(ns[:50] + ns[80:])})
    out = tmp_path / "l.npz"
    assert main(_import(gappy, out)) == 2
    _one_line_error(capsys, "--max-gap: no message on '/wrench' for 0.31 s", "--max-gap none")
    assert main(_import(gappy, out, "--max-gap", "0.5", "--quiet")) == 0
    assert len(DemonstrationLibrary.load(out)[0].t) == 171
    assert main(_import(gappy, out, "--max-gap", "none", "--quiet")) == 0


# ----------------------------------------------------------------------------- API


@needs_rosbags
def test_a_bag_path_too_long_names_path(tmp_path):
    with pytest.raises(ValueError, match=r"path: cannot read .*: File name too long"):
        read_rosbag(tmp_path / ("y" * 300 + ".bag"), wrench_topic="/wrench")


@needs_rosbags
def test_read_rosbags_names_the_missing_bag(bag, tmp_path):
    with pytest.raises(FileNotFoundError, match=r"paths\[1\] = .*gone.bag.*: path: no ROS bag"):
        read_rosbags([bag, tmp_path / "gone.bag"], params=None, wrench_topic="/wrench")


def _dup_bag(tmp_path, at: int, names: list[str]) -> Path:
    """Joint messages in JOINT_ORDER, message ``at`` naming ``names`` instead."""
    samples = list(joint_series()[2])
    s, (_, row) = samples[at]
    samples[at] = (s, (names, row[: len(names)]))
    return write_bag(
        tmp_path / "dup", "mcap", {"/wrench": wrench_series(), "/js": ("joints", "", samples)}
    )


@needs_rosbags
@pytest.mark.parametrize("joint_names", [None, ["j1", "j2"]])
def test_a_joint_named_twice_is_refused_with_topic_index_stamp_and_name(tmp_path, joint_names):
    bag = _dup_bag(tmp_path, 5, ["j3", "j1", "j2", "j1"])  # all selected joints present
    stamp = stamps(0.007, 40.0, 81)[5]
    with pytest.raises(ValueError) as info:
        read_rosbag(bag, wrench_topic="/wrench", joint_topic="/js", joint_names=joint_names)
    msg = str(info.value)
    assert msg.startswith("joint_topic: message 5 on '/js'")
    assert f"header stamp {stamp // 10**9}.{stamp % 10**9:09d} s" in msg
    assert "names joint 'j1' 2 times" in msg


@needs_rosbags
def test_a_joint_named_twice_in_the_first_message(tmp_path):
    bag = _dup_bag(tmp_path, 0, ["j2", "j2", "j1"])
    with pytest.raises(ValueError, match=r"message 0 on '/js' .* names joint 'j2' 2 times"):
        read_rosbag(bag, wrench_topic="/wrench", joint_topic="/js")


@needs_rosbags
def test_unique_joint_names_still_read(tmp_path):
    bag = write_bag(tmp_path / "j", "mcap", {"/wrench": wrench_series(), "/js": joint_series()})
    demo = read_rosbag(bag, wrench_topic="/wrench", joint_topic="/js")
    assert demo.metadata["joint_names"] == JOINT_ORDER
    np.testing.assert_allclose(demo.motion, joints_at(0.01 + demo.t), atol=1e-9)


@pytest.fixture
def cart(tmp_path):
    return write_bag(
        tmp_path / "cart", "sqlite3", {"/wrench": wrench_series(), "/pose": pose_series()}
    )


@needs_rosbags
@pytest.mark.parametrize("rate", [1e12, 1e300, 1e5 * 1.0001])
def test_a_rate_above_the_bound_is_refused_before_allocating(cart, rate):
    with pytest.raises(ValueError, match=r"rate: expected at most MAX_RATE = 100000 Hz"):
        read_rosbag(cart, wrench_topic="/wrench", pose_topic="/pose", rate=rate)


@needs_rosbags
@pytest.mark.parametrize("rate", [True, [100.0], "100", float("inf"), -1.0, 0, complex(1, 0)])
def test_a_rate_of_the_wrong_type_or_sign_names_rate(cart, rate):
    with pytest.raises(ValueError, match=r"rate: expected a finite positive number"):
        read_rosbag(cart, wrench_topic="/wrench", rate=rate)


@needs_rosbags
def test_the_resampled_grid_is_bounded(cart, monkeypatch):
    monkeypatch.setattr(rb_time, "MAX_RESAMPLED_SAMPLES", 1000)
    # the overlap lasts 1.997 s: 999 samples at 500 Hz, 1998 at 1 kHz
    demo = read_rosbag(cart, wrench_topic="/wrench", pose_topic="/pose", rate=500.0)
    assert len(demo.t) == 999
    with pytest.raises(ValueError, match=r"rate: .* 1998 samples, more than .* = 1000") as info:
        read_rosbag(cart, wrench_topic="/wrench", pose_topic="/pose", rate=1000.0)
    assert "at most 500.25 Hz" in str(info.value)


@needs_rosbags
def test_max_rate_is_the_command_line_bound():
    from sim.cli.import_bag import _rate

    assert _rate(str(rb.MAX_RATE)) == rb.MAX_RATE
    with pytest.raises(Exception, match="expected a rate"):
        _rate(str(rb.MAX_RATE * 1.01))


@needs_rosbags
@pytest.mark.parametrize("paths", [None, 5, "run.bag", Path("run.bag"), b"run.bag"])
def test_from_rosbags_refuses_one_path_or_a_non_iterable(paths):
    # a str was split into one-character "bags" before
    with pytest.raises(ValueError, match=r"paths: expected an iterable of bag paths"):
        DemonstrationLibrary.from_rosbags(paths, params=None, wrench_topic="/wrench")


@needs_rosbags
@pytest.mark.parametrize("names", [5, "depth", ["depth", 3]])
def test_read_rosbags_checks_param_names_before_reading(names, monkeypatch):
    monkeypatch.setattr(rb, "read_rosbag", lambda *a, **k: pytest.fail("read a bag"))
    with pytest.raises(ValueError, match=r"param_names: expected a sequence of task parameter"):
        read_rosbags(["a.bag"], params=None, param_names=names, wrench_topic="/wrench")


@needs_rosbags
def test_joint_names_as_an_array_or_bytes(tmp_path):
    bag = write_bag(tmp_path / "j", "sqlite3", {"/wrench": wrench_series(), "/js": joint_series()})
    demo = read_rosbag(
        bag, wrench_topic="/wrench", joint_topic="/js", joint_names=np.array(["j2", "j1"])
    )
    assert demo.metadata["joint_names"] == ["j2", "j1"]
    with pytest.raises(ValueError, match=r"joint_names: expected a sequence of joint names"):
        read_rosbag(bag, wrench_topic="/wrench", joint_topic="/js", joint_names=b"j1")


@needs_rosbags
def test_values_too_large_to_interpolate_name_the_topic(tmp_path):
    ns = stamps(0.0, 100.0, 201)
    big = [(s, np.full(6, 1.7e308 * (-1) ** i)) for i, s in enumerate(ns)]
    bag = write_bag(tmp_path / "big", "sqlite3", {"/wrench": ("wrench", "ft", big)})
    assert np.all(np.isfinite(read_rosbag(bag, wrench_topic="/wrench").wrench))  # as recorded
    with pytest.raises(ValueError, match=r"wrench_topic: the values on '/wrench' \(up to 1.7e"):
        read_rosbag(bag, wrench_topic="/wrench", rate=333.0)


@needs_rosbags
@pytest.mark.parametrize("param", ["depth", "=1", "depth=", "depth=x", "depth=nan", "depth=1e999"])
def test_import_bag_param_option(bag, tmp_path, capsys, param):
    assert main([*_import(bag, tmp_path / "l.npz"), "--param", param]) == 2
    _one_line_error(capsys, "--param: expected NAME=VALUE with a finite number")


@needs_rosbags
def test_import_bag_names_rate_for_a_grid_too_long(cart, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(rb_time, "MAX_RESAMPLED_SAMPLES", 1000)
    argv = _import(cart, tmp_path / "l.npz", "--pose-topic", "/pose", "--rate", "1000")
    assert main(argv) == 2
    _one_line_error(capsys, "--rate: the overlap", "at most 500.25 Hz, or no --rate to keep")


@needs_rosbags
def test_import_bag_out_of_memory_is_one_line(bag, tmp_path, capsys, monkeypatch):
    def oom(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(rb, "read_rosbag", oom)
    assert main(_import(bag, tmp_path / "l.npz")) == 2
    _one_line_error(capsys, "BAG: out of memory reading", str(bag))
    assert not (tmp_path / "l.npz").exists()


# ============================================================================ Gymnasium


def _gym():
    import sim.gym  # noqa: F401 (registers the ids)
    from sim.gym import _base
    from sim.gym.insertion import PegInHoleEnv
    from sim.gym.pushing import BaxterPushEnv, PlanarPushEnv
    from sim.gym.reward import ForceProgressReward

    return _base, PegInHoleEnv, BaxterPushEnv, PlanarPushEnv, ForceProgressReward


@needs_gym
@pytest.mark.parametrize("cls", ["PegInHoleEnv", "PlanarPushEnv", "BaxterPushEnv"])
@pytest.mark.parametrize(
    ("period", "words"),
    [
        (2.02, "MAX_ACTION_PERIOD = 2] s"),
        (1e9, "MAX_ACTION_PERIOD = 2] s"),  # PlanarPush never returned, PegInHole asked 52 GiB
        (float("inf"), "action_period: expected a duration"),
        (0.0, "action_period: expected a duration"),
        (-0.02, "action_period: expected a duration"),
    ],
)
def test_action_period_above_the_bound_is_refused(cls, period, words):
    envs = dict(zip(["PegInHoleEnv", "BaxterPushEnv", "PlanarPushEnv"], _gym()[1:4], strict=True))
    with pytest.raises(ValueError, match=r"action_period: ") as info:
        envs[cls](action_period=period)
    assert words in str(info.value)


@needs_gym
@pytest.mark.parametrize("period", ["0.02", None, True, [0.02], np.array([0.02])])
def test_action_period_of_the_wrong_type(period):
    PlanarPushEnv = _gym()[3]
    with pytest.raises(TypeError, match=r"action_period: expected a duration in seconds, got"):
        PlanarPushEnv(action_period=period)


@needs_gym
def test_one_step_at_the_longest_period_returns_with_that_much_time():
    _base, _, _, PlanarPushEnv, _ = _gym()
    env = PlanarPushEnv(action_period=_base.MAX_ACTION_PERIOD)
    env.reset(seed=0)
    *_, info = env.step(np.zeros(3, np.float32))
    assert info["t"] == pytest.approx(_base.MAX_ACTION_PERIOD, abs=1e-9)
    assert env.metadata["render_fps"] == 0.5  # one frame per 2 s action, not round() = 0


@needs_gym
def test_the_control_ticks_of_one_action_are_bounded():
    _base, _, _, PlanarPushEnv, _ = _gym()
    assert _base.MAX_ACTION_TICKS == 10_000
    # a 10 kHz inner control loop: 1 s is 10 000 ticks (accepted), 1.5 s is 15 000 (refused)
    env = PlanarPushEnv(action_period=1.0, control_dt=1e-4)
    assert round(env.action_period / env.sim.control_dt) == 10_000
    with pytest.raises(ValueError, match=r"15000 control ticks .* MAX_ACTION_TICKS = 10000"):
        PlanarPushEnv(action_period=1.5, control_dt=1e-4)


def _nan_after_half(s):
    return [0.0, 0.0, 0.0] if s < 0.5 else [np.nan, 0.0, 0.0]


@needs_gym
@pytest.mark.parametrize(
    ("profile", "words"),
    [
        (_nan_after_half, "non-finite values [nan, 0.0, 0.0] at s = 0.6"),
        (lambda s: np.zeros(3 if s < 0.5 else 2), "returned shape (2,) at s = 0.6"),
        (lambda s: np.zeros(3) if s < 0.5 else "x", "returned str at s = 0.6"),
        (lambda s: np.zeros(3) if s < 0.5 else None, "returned shape () at s = 0.6"),
    ],
)
def test_expected_wrench_is_checked_at_every_phase(profile, words):
    PlanarPushEnv = _gym()[3]
    # the profile is valid at s = 0 and s = 1 except for the first case (checked at s = 1)
    guarded = lambda s: np.zeros(3) if s in (0.0, 1.0) else profile(s)  # noqa: E731
    env = PlanarPushEnv(expected_wrench=guarded, profile_duration=0.1)
    env.reset(seed=0)
    rewards = [env.step(np.zeros(3, np.float32))[1] for _ in range(2)]  # s = 0.2, 0.4
    assert all(np.isfinite(rewards))
    with pytest.raises(ValueError) as info:  # t = 0.06 s: s = 0.6
        env.step(np.zeros(3, np.float32))
    assert str(info.value).startswith("expected_wrench: the profile returned")
    assert words in str(info.value)


@needs_gym
def test_expected_wrench_is_checked_at_both_ends_on_construction():
    *_, PlanarPushEnv, ForceProgressReward = _gym()
    with pytest.raises(ValueError, match=r"expected_wrench: .* non-finite .* at s = 1,"):
        ForceProgressReward(3, _nan_after_half, 1.0)
    with pytest.raises(ValueError, match=r"expected_wrench: .* shape \(6,\) at s = 0,"):
        PlanarPushEnv(expected_wrench=lambda s: np.zeros(6), profile_duration=1.0)


@needs_gym
def test_a_non_finite_wrench_at_a_stop_costs_the_penalty_only():
    ForceProgressReward = _gym()[4]
    rew = ForceProgressReward(3, np.zeros((2, 3)), 1.0, stop_penalty=2.0)
    r, terms = rew(0.5, np.array([np.nan, 0.0, 0.0]), 0.0, False, True)
    assert r == -2.0 and terms == {"force": 0.0, "progress": 0.0, "success": 0.0, "stop": -2.0}
    with pytest.raises(ValueError, match=r"wrench: expected finite values"):
        rew(0.5, np.array([np.nan, 0.0, 0.0]), 0.0, False, False)
    with pytest.raises(ValueError, match=r"wrench: expected shape \(3,\)"):
        rew(0.5, np.zeros(6), 0.0, False, False)
    with pytest.raises(ValueError, match=r"progress_gain: expected a finite number"):
        rew(0.5, np.zeros(3), np.inf, False, False)


@needs_gym
@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"progress_weight": "1"}, TypeError, r"progress_weight: expected a finite non-neg"),
        ({"success_bonus": None}, TypeError, r"success_bonus: expected"),
        ({"stop_penalty": True}, TypeError, r"stop_penalty: expected"),
        ({"torque_weight": 1e7}, ValueError, r"torque_weight: .* at most 1e\+06, got 10000000.0"),
        ({"force_scale": 1e300}, ValueError, r"force_scale: .* at most 1e\+06"),
        ({"force_scale": [10.0]}, TypeError, r"force_scale: expected"),
        ({"profile_start": "0"}, TypeError, r"profile_start: expected"),
        ({"profile_start": np.nan}, ValueError, r"profile_start: expected"),
        ({"force_weight": "1"}, TypeError, r"force_weight: expected"),
        ({"force_weight": 1e9}, ValueError, r"force_weight: .* at most 1e\+06"),
        ({"expected_wrench": [["a"] * 3] * 2}, ValueError, r"expected_wrench: .* real numbers"),
        ({"expected_wrench": [[0, 0, 0], [0, 0]]}, ValueError, r"expected_wrench: expected a"),
        ({"expected_wrench": np.zeros((2, 3)), "profile_duration": "1"}, TypeError, "profile_d"),
        ({"expected_wrench": np.zeros((2, 3)), "profile_duration": 0.0}, ValueError, "profile_d"),
        ({"n_channels": True}, ValueError, r"n_channels: expected 3 or 6"),
    ],
)
def test_reward_arguments_are_typed_and_bounded(kwargs, exc, match):
    ForceProgressReward = _gym()[4]
    kwargs = {"n_channels": 3, **kwargs}
    if "expected_wrench" in kwargs:
        kwargs.setdefault("profile_duration", 1.0)
    with pytest.raises(exc, match=match):
        ForceProgressReward(**kwargs)


@needs_gym
def test_reward_weights_at_the_bound_still_work():
    ForceProgressReward = _gym()[4]
    rew = ForceProgressReward(3, np.zeros((2, 3)), 1.0, force_weight=1e6, force_scale=1e6)
    r, terms = rew(0.5, np.array([1e3, 0.0, 0.0]), 0.5, False, False)
    assert terms["force"] == pytest.approx(-1e6 * 1e6 / 1e12) and r == pytest.approx(-1.0 + 0.5)


@needs_gym
@pytest.mark.parametrize(
    ("cls", "kwargs", "exc", "match"),
    [
        ("peg", {"depth_range": 0.1}, TypeError, r"depth_range: expected a pair"),
        ("peg", {"depth_range": "ab"}, TypeError, r"depth_range: expected a pair"),
        ("peg", {"depth_range": (0.1, 0.2, 0.3)}, ValueError, r"depth_range: .* got 3 values"),
        ("peg", {"depth_range": ("0.1", 0.2)}, TypeError, r"depth_range: expected a pair"),
        ("peg", {"depth_range": (0.1, np.nan)}, ValueError, r"depth_range: expected a pair"),
        ("peg", {"depth_range": (0.0, 0.1)}, ValueError, r"depth_range: expected a pair"),
        ("peg", {"depth_range": (0.1, 0.6)}, ValueError, r"depth_range: .* <= 0.5 m"),
        ("peg", {"max_step": "0.002"}, TypeError, r"max_step: expected a value in \(0, 0.05\]"),
        ("peg", {"max_step": 0.06}, ValueError, r"max_step: expected a value in \(0, 0.05\] m"),
        ("peg", {"max_rotation_step": None}, TypeError, r"max_rotation_step: expected"),
        ("peg", {"success_tolerance": -1.0}, ValueError, r"success_tolerance: expected a dist"),
        ("peg", {"orientation": "no"}, TypeError, r"orientation: expected True or False"),
        ("peg", {"orientation": 1}, TypeError, r"orientation: expected True or False"),
        ("peg", {"width": "320"}, TypeError, r"width: expected an image size"),
        ("peg", {"height": 240.5}, ValueError, r"height: expected an image size"),
        ("peg", {"width": 8}, ValueError, r"width: expected an image size of 16 to 4096"),
        ("peg", {"render_mode": "human"}, ValueError, r"render_mode: expected one of"),
        ("planar", {"max_joint_step": "0.02"}, TypeError, r"max_joint_step: expected"),
        ("planar", {"max_joint_step": 0.3}, ValueError, r"max_joint_step: .* \(0, 0.2\] rad"),
        ("planar", {"success_tolerance": np.inf}, ValueError, r"success_tolerance: .* m, got"),
        ("planar", {"render_mode": "human"}, ValueError, r"render_mode: expected one of"),
        ("baxter", {"max_joint_step": [0.02]}, TypeError, r"max_joint_step: expected"),
        ("baxter", {"width": None}, TypeError, r"width: expected an image size"),
    ],
)
def test_env_arguments_name_themselves(cls, kwargs, exc, match):
    _, PegInHoleEnv, BaxterPushEnv, PlanarPushEnv, _ = _gym()
    env_cls = {"peg": PegInHoleEnv, "planar": PlanarPushEnv, "baxter": BaxterPushEnv}[cls]
    with pytest.raises(exc, match=match):
        env_cls(**kwargs)


@needs_gym
@pytest.mark.parametrize("cls", ["peg", "baxter", "planar"])
def test_whole_number_image_sizes_and_numpy_numbers_still_work(cls):
    _, PegInHoleEnv, BaxterPushEnv, PlanarPushEnv, _ = _gym()
    if cls == "planar":
        env = PlanarPushEnv(action_period=np.float64(0.04), max_joint_step=np.float32(0.01))
        assert round(env.action_period / env.sim.control_dt) == 40
        return
    env_cls = PegInHoleEnv if cls == "peg" else BaxterPushEnv
    env = env_cls(width=np.int64(64), height=48.0)
    assert (env.width, env.height) == (64, 48)


@needs_gym
@pytest.mark.parametrize(
    ("seed", "options", "exc", "match"),
    [
        (-1, None, ValueError, r"seed: expected a non-negative integer or None, got -1"),
        (1.5, None, TypeError, r"seed: expected a non-negative integer or None, got float"),
        ("1", None, TypeError, r"seed: .* got str"),
        (True, None, TypeError, r"seed: .* got bool"),
        (0, [1], TypeError, r"options: expected a dict or None, got list"),
        (0, {"depth": 0.1}, ValueError, r"options: this environment takes no reset options"),
    ],
)
def test_reset_inputs_are_checked(seed, options, exc, match):
    PlanarPushEnv = _gym()[3]
    env = PlanarPushEnv()
    with pytest.raises(exc, match=match):
        env.reset(seed=seed, options=options)
    with pytest.raises(RuntimeError, match="reset"):  # nothing was started
        env.step(np.zeros(3, np.float32))


@needs_gym
def test_numpy_integer_seeds_are_python_seeds():
    PlanarPushEnv = _gym()[3]
    a, b = PlanarPushEnv(), PlanarPushEnv()
    np.testing.assert_array_equal(a.reset(seed=np.int64(7))[0], b.reset(seed=7)[0])
    np.testing.assert_array_equal(a.reset(seed=0, options={})[0], b.reset(seed=0)[0])


@needs_gym
@pytest.mark.parametrize(
    ("action", "exc", "match"),
    [
        (["a", "b", "c"], TypeError, r"action: expected real numbers .* got dtype <U1"),
        ([True, False, True], TypeError, r"action: .* got dtype bool"),
        (np.zeros(3, complex), TypeError, r"action: .* got dtype complex128"),
        (np.zeros(3, object), TypeError, r"action: .* got dtype object"),
        (None, TypeError, r"action: .* got dtype object"),
        ({"dx": 0.0}, TypeError, r"action: .* got dtype object"),
        ([0.0, [1.0, 2.0], 0.0], ValueError, r"action: expected an array of shape \(3,\)"),
        (np.zeros(4), ValueError, r"action: expected shape \(3,\), got \(4,\)"),
        (np.zeros((1, 3)), ValueError, r"action: expected shape \(3,\), got \(1, 3\)"),
        (np.float32(0.0), ValueError, r"action: expected shape \(3,\), got \(\)"),
        ([0.0, np.inf, 0.0], ValueError, r"action: expected finite values"),
        ([0.0, 0.0, np.nan], ValueError, r"action: expected finite values"),
    ],
)
def test_malformed_actions_name_action_and_leave_the_episode_untouched(action, exc, match):
    PlanarPushEnv = _gym()[3]
    env, twin = PlanarPushEnv(), PlanarPushEnv()
    env.reset(seed=3)
    twin.reset(seed=3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # NumPy's ComplexWarning and the like
        with pytest.raises(exc, match=match):
            env.step(action)
    good = np.array([0.01, -0.01, 0.0], np.float32)
    np.testing.assert_array_equal(env.step(good)[0], twin.step(good)[0])


@needs_gym
def test_integer_and_huge_actions_are_real_and_clipped():
    PlanarPushEnv = _gym()[3]
    env = PlanarPushEnv()
    _, info = env.reset(seed=0)
    q0 = info["target"].copy()
    *_, info = env.step(np.array([1, 0, -1]))  # integers: clipped to +-0.02 rad
    np.testing.assert_allclose(info["target"] - q0, [0.02, 0.0, -0.02], atol=1e-7)
    *_, info = env.step(np.full(3, 1e300))
    np.testing.assert_allclose(info["target"] - q0, [0.04, 0.02, 0.0], atol=1e-7)


def _planar_after_one_step(**kwargs):
    PlanarPushEnv = _gym()[3]
    env = PlanarPushEnv(**kwargs)
    env.reset(seed=0)
    obs, *_ = env.step(np.zeros(3, np.float32))
    return env, obs


@needs_gym
def test_a_fault_with_a_non_finite_state_gives_finite_observation_and_reward():
    from sim.faults import SimulationFault

    env, before = _planar_after_one_step(expected_wrench=np.zeros((2, 3)), profile_duration=1.0)
    box = env.sim._scene.box

    def blow_up(q):
        box.position = (float("nan"), 0.0)
        env.sim.wrench_now = lambda: np.full(3, np.nan)
        raise SimulationFault("non-finite box, arm or wrench state", 0.04)

    env.sim.step = env.sim.step_fast = blow_up
    obs, reward, terminated, truncated, info = env.step(np.zeros(3, np.float32))
    assert terminated and not truncated
    assert info["stop_reason"] == "simulation fault: non-finite box, arm or wrench state"
    assert np.all(np.isfinite(obs))
    # the NaN wrench (6:9) and box x (9) keep their last values; the stop costs its penalty
    np.testing.assert_array_equal(obs[6:10], before[6:10])
    assert obs[10] != before[10]  # the box's y was set finite: it is reported
    assert reward == -1.0 and info["reward_terms"]["force"] == 0.0
    assert info["reward_terms"]["progress"] == 0.0


@needs_gym
def test_a_non_finite_state_without_a_raised_fault_ends_the_episode():
    env, before = _planar_after_one_step()
    env._progress = lambda: float("nan")  # as if a NaN slipped past the inner environment
    obs, reward, terminated, _, info = env.step(np.zeros(3, np.float32))
    assert terminated and info["stop_reason"] == "simulation fault: non-finite state"
    assert np.isfinite(reward) and reward == -1.0 and np.all(np.isfinite(obs))
    assert obs[12] == before[12]  # the progress entry keeps its last value
    with pytest.raises(RuntimeError, match="the episode has ended"):
        env.step(np.zeros(3, np.float32))


@needs_gym
def test_reward_phase_checks_its_time():
    ForceProgressReward = _gym()[4]
    rew = ForceProgressReward(3, np.zeros((2, 3)), 2.0)
    assert rew.phase(1.0) == 0.5 and rew.phase(np.float32(3.0)) == 1.0
    with pytest.raises(TypeError, match=r"t: expected a time in seconds, got str"):
        rew.phase("1.0")
    with pytest.raises(ValueError, match=r"t: expected a finite time"):
        rew(np.nan, np.zeros(3), 0.0, False, False)
