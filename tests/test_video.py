"""Videos: the top-down pushing frames (matplotlib only) and the ``--video`` option's errors.

Nothing here renders with OpenGL or writes an MP4 (the ``video`` extra is not a test
dependency); the frames are checked against the known box motion they draw.
"""

import sys
from types import SimpleNamespace

import numpy as np
import pytest

from sim.cli import main
from sim.video import push_frames


def _execution(x0: float, x1: float, n: int = 501) -> SimpleNamespace:
    """A box sliding along +x from x0 to x1 (m) in n ticks, the gripper 6 cm behind it."""
    x = np.linspace(x0, x1, n)
    box = np.column_stack([x, np.zeros(n), np.zeros(n)])
    ee = np.column_stack([x - 0.06, np.zeros(n), np.zeros(n)])
    return SimpleNamespace(box_path=box, ee_path=ee)


def _blue_columns(frame: np.ndarray) -> np.ndarray:
    """Column indices of the pixels drawn in matplotlib's tab:blue (the box and its path)."""
    tab_blue = np.array([31, 119, 180])
    mask = np.abs(frame.astype(int) - tab_blue).sum(axis=-1) < 40
    return np.nonzero(mask)[1]


def test_push_frames_count_size_and_motion():
    # 0.5 s at 1 ms per tick, 20 frames/s: a frame every 50 ticks, plus the last tick
    ex = {"moving": _execution(0.50, 0.70), "still": _execution(0.50, 0.50)}
    frames = push_frames(ex, control_dt=1e-3, fps=20, width=320, height=200)
    assert len(frames) == 11
    assert all(f.shape == (200, 320, 3) and f.dtype == np.uint8 for f in frames)
    # the panels (above the legend row): on the left the box (blue outline) moves right by
    # 0.2 m, on the right it stays put
    left = [f[:160, :160] for f in (frames[0], frames[-1])]
    right = [f[:160, 160:] for f in (frames[0], frames[-1])]
    first, last = (_blue_columns(p) for p in left)
    assert first.size and last.size
    assert np.median(last) > np.median(first) + 15
    still0, still1 = (_blue_columns(p) for p in right)
    assert abs(np.median(still1) - np.median(still0)) <= 2


def test_push_frames_rejects_bad_input():
    with pytest.raises(ValueError, match="executions: expected at least one"):
        push_frames({})
    bad = SimpleNamespace(box_path=np.zeros((5, 2)), ee_path=np.zeros((5, 3)))
    with pytest.raises(ValueError, match=r"executions\['bad'\]: box_path must be"):
        push_frames({"bad": bad})
    with pytest.raises(ValueError, match="control_dt"):
        push_frames({"ok": _execution(0.5, 0.6)}, control_dt=0.0)
    with pytest.raises(ValueError, match="fps"):
        push_frames({"ok": _execution(0.5, 0.6)}, fps=0)


@pytest.mark.parametrize("command", ["demo", "insertion", "pushing"])
def test_video_without_the_extra_is_a_one_line_error(command, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "mediapy", None)  # makes `import mediapy` fail
    assert main(_args(command, tmp_path)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "--video: needs the 'video' extra" in err
    assert not any(tmp_path.iterdir())  # failed before doing any work


def _args(command: str, out) -> list[str]:
    quick = [] if command == "demo" else ["--quick"]
    return [command, "--video", *quick, "--out", str(out)]
