"""A render never crashes the interpreter, and the planar push renders too (issue 23)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium", reason="the 'gym' extra is not installed")

import sim.gym  # noqa: E402, F401
from sim import video  # noqa: E402


@pytest.mark.parametrize(
    ("environ", "expected"),
    [
        ({}, ("egl", "osmesa")),
        ({"DISPLAY": ":0"}, ("glfw", "egl", "osmesa")),
        ({"WAYLAND_DISPLAY": "wayland-0"}, ("glfw", "egl", "osmesa")),
        ({"MUJOCO_GL": "OSMesa ", "DISPLAY": ":0"}, ("osmesa",)),  # the user's choice alone
        ({"MUJOCO_GL": "", "DISPLAY": ""}, ("egl", "osmesa")),
    ],
)
def test_the_candidates_in_order(environ, expected):
    assert video.gl_candidates(environ) == expected


def test_no_working_backend_is_one_error_and_no_second_attempt(monkeypatch):
    probes = []

    def failing(name):
        probes.append(name)
        return f"{name} is missing"

    monkeypatch.setattr(video, "_probe", failing)
    monkeypatch.setenv("MUJOCO_GL", "")
    monkeypatch.setenv("DISPLAY", "")
    monkeypatch.setenv("WAYLAND_DISPLAY", "")
    video.reset_gl_backend()
    try:
        with pytest.raises(RuntimeError, match="no offscreen OpenGL backend") as first:
            video.gl_backend()
        assert "MUJOCO_GL=egl: egl is missing" in str(first.value)
        assert "libosmesa6" in str(first.value)  # what to install
        with pytest.raises(RuntimeError) as second:
            video.gl_backend()
        assert str(second.value) == str(first.value)
        assert probes == ["egl", "osmesa"]  # probed once, not again
    finally:
        video.reset_gl_backend()


def _run(code: str, env: dict) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "MPLBACKEND": "Agg", **env},
    )


_TWICE = """
    import gymnasium, sim.gym
    env = gymnasium.make("asm/PegInHole-v0", render_mode="rgb_array", width=32, height=32)
    env.reset(seed=0)
    for i in range(2):
        try:
            print(i, env.render().shape)
        except RuntimeError as exc:
            print(i, "RuntimeError", str(exc)[:60])
    """


@pytest.mark.parametrize("backend", ["", "osmesa", "egl", "glfw"])
def test_two_renders_never_kill_the_interpreter(backend):
    # before issue 23 a second render without a screen aborted the process (exit code 134)
    r = _run(_TWICE, {"MUJOCO_GL": backend, "DISPLAY": "", "WAYLAND_DISPLAY": ""})
    assert r.returncode == 0, r.stderr[-2000:]
    lines = r.stdout.strip().splitlines()
    assert [line.split()[0] for line in lines] == ["0", "1"]
    first, second = (line.split(maxsplit=1)[1] for line in lines)
    assert first == second  # the same image size twice, or the same error twice


def test_planar_push_renders_the_table_from_above():
    env = gymnasium.make("asm/PlanarPush-v0", render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (120, 160, 3) and first.dtype == np.uint8
    for _ in range(10):
        env.step(np.full(3, 0.02, dtype=np.float32))
    later = env.render()
    assert later.shape == first.shape
    assert first.std() > 5.0  # drawn, not blank
    assert np.any(later != first)  # the gripper moved and the clock advanced
    env.close()


def test_planar_push_without_render_mode_renders_nothing():
    env = gymnasium.make("asm/PlanarPush-v0")
    env.reset(seed=0)
    assert env.render() is None
    env.close()
