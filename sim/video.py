"""MP4 videos of simulated executions (optional extra ``video``: mediapy + imageio-ffmpeg).

- :func:`insertion_video` / :func:`write_replay_video`: MuJoCo scenes, rendered offscreen
  (:func:`offscreen_renderer`). An execution is re-rendered from its logged joint positions
  (the rest of the state — fixtures, a held peg — follows from the kinematics).
- :func:`push_video` / :func:`push_frames`: pushing executions (planar or Baxter) seen from
  above, drawn with matplotlib (no OpenGL needed), several executions side by side — e.g.
  the misplaced box without and with force coupling; :class:`PushTopView` draws one such
  view at a time (the planar Gymnasium environment's ``render()``).

Only writing the MP4 needs the extra; the tests use :func:`push_frames` alone.

Offscreen OpenGL (:func:`offscreen_renderer`, used by the videos and by the MuJoCo
Gymnasium environments' ``render()``) runs on one backend per process, chosen before the
first render. MuJoCo picks its backend from ``MUJOCO_GL`` when it is first imported;
without a screen the default (GLFW) cannot create a context, the render raises, and a second
attempt in the same process aborts the interpreter (``libc++abi ... recursive
initialization``, exit code 134). So each candidate is first tried in a subprocess, where a
crash costs nothing: ``MUJOCO_GL`` when it is set (the user's choice, alone), else GLFW when
there is a display (``DISPLAY`` or ``WAYLAND_DISPLAY``), then EGL (Debian: ``libegl1
libegl-mesa0 libgl1-mesa-dri``), then OSMesa (``libosmesa6``). The first that renders is
used in this process; when none does, every render raises the same :class:`RuntimeError`,
naming what was tried and what to install, and no context is attempted in this process.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "GL_PROBE_TIMEOUT_S",
    "PushTopView",
    "gl_backend",
    "gl_candidates",
    "insertion_video",
    "offscreen_renderer",
    "push_frames",
    "push_video",
    "write_replay_video",
]


def _need_video_packages():
    try:
        import imageio_ffmpeg
        import mediapy
    except ImportError:
        raise ValueError(
            'video: needs the optional packages mediapy and imageio-ffmpeg; pip install ".[video]"'
        ) from None
    mediapy.set_ffmpeg(imageio_ffmpeg.get_ffmpeg_exe())
    return mediapy


def write_replay_video(
    model,
    t: ArrayLike,
    qpos: ArrayLike,
    qpos_index: Sequence[int],
    path: str | os.PathLike,
    *,
    fps: int = 30,
    width: int = 640,
    height: int = 480,
    lookat: ArrayLike = (0.0, 0.0, 0.5),
    distance: float = 1.2,
    azimuth: float = 135.0,
    elevation: float = -20.0,
) -> Path:
    """Render logged joint positions to an MP4 file.

    Parameters
    ----------
    model : mujoco.MjModel
        The simulated model (its offscreen buffer is enlarged if needed).
    t : array of shape (T,)
        Time stamps of the log (s), increasing.
    qpos : array of shape (T, k)
        Logged joint positions (rad or m) for the ``k`` entries ``qpos_index`` of ``qpos``.
    qpos_index : sequence of int
        Addresses in ``data.qpos`` of the logged joints.
    path : path-like
        Output ``.mp4`` file.
    fps : int, default=30
        Frames per second of the video (frames are the log samples nearest to each frame
        time).
    width, height : int
        Image size (pixels).
    lookat, distance, azimuth, elevation
        Free camera: target point (m, world), distance (m), angles (degrees).

    Returns
    -------
    pathlib.Path
        The written file.
    """
    import mujoco

    media = _need_video_packages()
    t = np.asarray(t, dtype=np.float64).ravel()
    qpos = np.asarray(qpos, dtype=np.float64)
    if t.size < 2 or qpos.shape[0] != t.size:
        raise ValueError(f"qpos: expected {t.size} rows matching t, got shape {qpos.shape}")
    if not np.all(np.diff(t) > 0):
        raise ValueError("t: expected strictly increasing time stamps (s)")
    idx = np.asarray(qpos_index, dtype=int)
    if qpos.shape[1] != idx.size:
        raise ValueError(f"qpos: expected {idx.size} columns for qpos_index, got {qpos.shape[1]}")
    model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), int(width))
    model.vis.global_.offheight = max(int(model.vis.global_.offheight), int(height))
    data = mujoco.MjData(model)
    cam = mujoco.MjvCamera()
    cam.lookat[:] = np.asarray(lookat, dtype=np.float64)
    cam.distance, cam.azimuth, cam.elevation = float(distance), float(azimuth), float(elevation)
    frame_times = np.arange(t[0], t[-1], 1.0 / fps)
    rows = np.clip(np.searchsorted(t, frame_times), 0, t.size - 1)
    opt = mujoco.MjvOption()
    opt.geomgroup[:] = 1  # also collision-only geoms (fixtures, pegs) kept in hidden groups
    frames = []
    renderer = offscreen_renderer(model, int(height), int(width))
    try:
        for r in rows:
            data.qpos[idx] = qpos[r]
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=cam, scene_option=opt)
            frames.append(renderer.render().copy())
    finally:
        renderer.close()
    return _write_whole(media, Path(path), frames, fps)


def _write_whole(media: Any, out: Path, frames: list, fps: int) -> Path:
    """Encode ``frames`` to a temporary MP4 beside ``out``, then rename it to ``out``.

    ffmpeg writes the file itself, by name, so :func:`asm.atomic.atomic_write` cannot hand it
    a file object; the same rule is applied here: a failed or interrupted encoding leaves the
    former video, and no partial one.
    """
    tmp = out.with_name(f".{out.stem}.{os.getpid()}.tmp{out.suffix}")
    try:
        media.write_video(str(tmp), frames, fps=fps)
        os.replace(tmp, out)
    finally:
        with contextlib.suppress(OSError):
            tmp.unlink()
    return out


def insertion_video(env, path: str | os.PathLike, **kwargs) -> Path:
    """MP4 of everything an :class:`sim.insertion.env.InsertionEnv` did since its reset.

    The camera looks at the hole entry; ``kwargs`` go to :func:`write_replay_video`.
    """
    obs = env.observations  # property: every observation since reset
    if len(obs) < 2:
        raise ValueError("env: nothing to render (fewer than two observations since reset)")
    t = np.array([o.t for o in obs])
    keep = np.concatenate([[True], np.diff(t) > 0])
    q = np.array([o.q for o in obs])[keep]
    idx = [int(env.model.joint(n).qposadr[0]) for n in env.joint_names]
    entry = np.asarray(env.hole_entry_pose[:3], dtype=np.float64)
    tcp0 = np.asarray(obs[0].tcp_pose[:3], dtype=np.float64)
    kwargs.setdefault("lookat", 0.5 * (entry + tcp0))
    kwargs.setdefault("distance", 0.6)
    kwargs.setdefault("elevation", -15.0)
    return write_replay_video(env.model, t[keep], q, idx, path, **kwargs)


def push_frames(
    executions: dict[str, Any],
    *,
    control_dt: float = 1e-3,
    target: ArrayLike | None = None,
    taught_box_path: ArrayLike | None = None,
    box_side: float = 0.08,
    fps: int = 25,
    width: int = 640,
    height: int = 360,
) -> list[NDArray[np.uint8]]:
    """Top-down frames of pushing executions, one panel per execution.

    Parameters
    ----------
    executions : dict of str to ExecutionResult
        Panel title -> a result of :func:`sim.pushing.demonstrator.execute_push` (its
        ``box_path`` (T, 3) = (x, y, yaw) and ``ee_path`` (T, >= 2), one row per control
        tick, the reset first).
    control_dt : float, default=1e-3
        Control period of the logs (s).
    target : array-like of shape (3,), optional
        Target box pose (x, y, yaw), drawn dashed.
    taught_box_path : array-like of shape (K, >= 2), optional
        The demonstrated box path, drawn dashed.
    box_side : float, default=0.08
        Side of the square box (m).
    fps : int, default=25
        Frames per second of simulated time.
    width, height : int
        Image size (pixels).

    Returns
    -------
    list of ndarray of shape (height, width, 3), dtype uint8
    """
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from sim.pushing.baxter_scene import box_outline as _box_outline

    if not executions:
        raise ValueError("executions: expected at least one execution to draw")
    if not (np.isfinite(control_dt) and control_dt > 0):
        raise ValueError(f"control_dt: expected a positive period in s, got {control_dt!r}")
    if int(fps) != fps or fps < 1:
        raise ValueError(f"fps: expected a positive integer, got {fps!r}")
    boxes, ees = _push_paths(executions)
    n_rows = max(b.shape[0] for b in boxes)
    step = max(1, round(1.0 / (fps * control_dt)))
    rows = list(range(0, n_rows, step))
    if rows[-1] != n_rows - 1:
        rows.append(n_rows - 1)
    lo, hi = _push_view(boxes, ees, target, box_side)
    fig = Figure(figsize=(width / 100, height / 100), dpi=100)
    canvas = FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(executions), squeeze=False)[0]
    artists = []
    for ax, name, b, e in zip(axes, executions, boxes, ees, strict=True):
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("x (m)", fontsize=8)
        ax.tick_params(labelsize=7)
        if taught_box_path is not None:
            tp = np.asarray(taught_box_path, dtype=np.float64)
            ax.plot(tp[:, 0], tp[:, 1], "r--", lw=0.8, label="taught box path")
        if target is not None:
            ax.plot(*_box_outline(np.asarray(target, dtype=np.float64), box_side).T, "r--", lw=1.0)
        (trail,) = ax.plot([], [], color="tab:blue", lw=0.8, label="box path")
        (outline,) = ax.plot([], [], color="tab:blue", lw=1.6)
        (grip_trail,) = ax.plot([], [], color="0.4", lw=0.6, label="gripper")
        (grip,) = ax.plot([], [], "o", color="0.2", ms=4)
        clock = ax.text(0.02, 0.95, "", transform=ax.transAxes, fontsize=8, va="top")
        artists.append((b, e, trail, outline, grip_trail, grip, clock))
    axes[0].set_ylabel("y (m)", fontsize=8)
    fig.tight_layout(rect=(0.0, 0.08, 1.0, 1.0))
    fig.legend(*axes[0].get_legend_handles_labels(), loc="lower center", ncol=4, fontsize=7)
    frames = []
    for r in rows:
        for b, e, trail, outline, grip_trail, grip, clock in artists:
            k = min(r, b.shape[0] - 1)
            trail.set_data(b[: k + 1, 0], b[: k + 1, 1])
            outline.set_data(*_box_outline(b[k], box_side).T)
            if len(e):
                j = min(r, len(e) - 1)
                grip_trail.set_data(e[: j + 1, 0], e[: j + 1, 1])
                grip.set_data([e[j, 0]], [e[j, 1]])
            clock.set_text(f"t = {r * control_dt:.2f} s")
        canvas.draw()
        frames.append(np.asarray(canvas.buffer_rgba())[..., :3].copy())
    return frames


def push_video(executions: dict[str, Any], path: str | os.PathLike, **kwargs: Any) -> Path:
    """Write :func:`push_frames` (same arguments) to an MP4 file; returns its path."""
    media = _need_video_packages()
    fps = int(kwargs.get("fps", 25))
    frames = push_frames(executions, **kwargs)
    return _write_whole(media, Path(path), frames, fps)


class PushTopView:
    """One pushing scene seen from above, drawn afresh for each frame (matplotlib, no OpenGL).

    The view of :func:`push_frames` for one execution as it runs: the target pose dashed,
    the box's path and outline, the gripper's path and position, the time. The limits are
    set when the view is made (the start, the target and a margin) and only grow, when the
    box or the gripper leaves them, so frames of one episode line up.

    Parameters
    ----------
    target : array-like of shape (3,)
        Target box pose (x, y, yaw; m, rad).
    box : array-like of shape (3,)
        The box's pose at the start (x, y, yaw).
    gripper : array-like of shape (2,)
        The gripper's position at the start (x, y; m).
    box_side : float, default=0.08
        Side of the square box (m).
    width, height : int, default=320, 240
        Image size (pixels).
    """

    def __init__(
        self,
        target: ArrayLike,
        box: ArrayLike,
        gripper: ArrayLike,
        box_side: float = 0.08,
        width: int = 320,
        height: int = 240,
    ) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        from sim.pushing.baxter_scene import box_outline

        self._outline = box_outline
        self.target = np.asarray(target, dtype=np.float64)
        self.box_side = float(box_side)
        b0 = np.asarray(box, dtype=np.float64).reshape(1, 3)
        g0 = np.asarray(gripper, dtype=np.float64).reshape(1, 2)
        lo, hi = _push_view([b0], [g0], self.target, box_side)
        self.fig = Figure(figsize=(width / 100, height / 100), dpi=100)
        self.canvas = FigureCanvasAgg(self.fig)
        ax = self.fig.subplots()
        self._ax, self._lo, self._hi = ax, lo, hi
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)", fontsize=7)
        ax.set_ylabel("y (m)", fontsize=7)
        ax.tick_params(labelsize=6)
        ax.plot(*box_outline(self.target, self.box_side).T, "r--", lw=1.0, label="target")
        (self._trail,) = ax.plot([], [], color="tab:blue", lw=0.8, label="box")
        (self._box,) = ax.plot([], [], color="tab:blue", lw=1.6)
        (self._grip_trail,) = ax.plot([], [], color="0.4", lw=0.6, label="gripper")
        (self._grip,) = ax.plot([], [], "o", color="0.2", ms=4)
        self._clock = ax.text(0.02, 0.95, "", transform=ax.transAxes, fontsize=7, va="top")
        ax.legend(loc="lower right", fontsize=6)
        self.fig.tight_layout()

    def draw(self, boxes: ArrayLike, grippers: ArrayLike, t: float) -> NDArray[np.uint8]:
        """Return the frame (height, width, 3) of the paths so far.

        Parameters
        ----------
        boxes : array-like of shape (K, 3)
            Box poses since the start (x, y, yaw), the current one last.
        grippers : array-like of shape (K, 2)
            Gripper positions since the start (m), the current one last.
        t : float
            Simulated time of the frame (s).
        """
        b = np.asarray(boxes, dtype=np.float64).reshape(-1, 3)
        g = np.asarray(grippers, dtype=np.float64).reshape(-1, 2)
        self._trail.set_data(b[:, 0], b[:, 1])
        self._box.set_data(*self._outline(b[-1], self.box_side).T)
        self._grip_trail.set_data(g[:, 0], g[:, 1])
        self._grip.set_data([g[-1, 0]], [g[-1, 1]])
        self._clock.set_text(f"t = {t:.2f} s")
        pts = np.vstack([b[-1:, :2], g[-1:]])
        if np.any(pts < self._lo + 0.5 * self.box_side) or np.any(
            pts > self._hi - 0.5 * self.box_side
        ):
            self._lo = np.minimum(self._lo, pts.min(axis=0) - 2.0 * self.box_side)
            self._hi = np.maximum(self._hi, pts.max(axis=0) + 2.0 * self.box_side)
            self._ax.set_xlim(self._lo[0], self._hi[0])
            self._ax.set_ylim(self._lo[1], self._hi[1])
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


def _push_paths(executions: dict[str, Any]) -> tuple[list[NDArray], list[NDArray]]:
    """Return the box paths (T, 3) and gripper positions (T, 2) of each execution, checked."""
    boxes, ees = [], []
    for name, res in executions.items():
        b = np.asarray(res.box_path, dtype=np.float64)
        e = np.asarray(res.ee_path, dtype=np.float64)
        if b.ndim != 2 or b.shape[1] < 3 or b.shape[0] < 2:
            raise ValueError(f"executions[{name!r}]: box_path must be (T >= 2, 3), got {b.shape}")
        boxes.append(b)
        ees.append(e[:, :2] if e.ndim == 2 and e.shape[0] > 0 else np.empty((0, 2)))
    return boxes, ees


def _push_view(
    boxes: list[NDArray], ees: list[NDArray], target: ArrayLike | None, box_side: float
) -> tuple[NDArray, NDArray]:
    """Return the common view (lower, upper corners, m): every path, the target, a margin."""
    pts = [b[:, :2] for b in boxes] + [e for e in ees if len(e)]
    if target is not None:
        pts.append(np.asarray(target, dtype=np.float64)[None, :2])
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0) - box_side, allp.max(axis=0) + box_side
    # panels no flatter than 5:3 (a straight push would otherwise give a sliver)
    span = hi - lo
    grow = np.maximum(0.0, 0.6 * span[::-1] - span)
    return lo - 0.5 * grow, hi + 0.5 * grow


# ------------------------------------------------------------------ offscreen OpenGL

#: how long one backend's probe may take (s) before it counts as failed
GL_PROBE_TIMEOUT_S = 60.0

#: the probe: a 16 x 16 render of an empty model in a fresh interpreter
_PROBE = (
    "import mujoco; r = mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 16, 16); "
    "r.render(); r.close()"
)

_gl_chosen: dict[str, Any] = {}  # "backend" -> the working one, or "error" -> why none works


def reset_gl_backend() -> None:
    """Forget the choice (tests; a process renders with one backend for its lifetime)."""
    _gl_chosen.clear()


def gl_candidates(environ: dict[str, str] | None = None) -> tuple[str, ...]:
    """Return the backends to try, in order, for this environment.

    Parameters
    ----------
    environ : mapping, optional
        The environment variables (default ``os.environ``).

    Returns
    -------
    tuple of str
        ``(MUJOCO_GL,)`` when it is set; else ``("glfw", "egl", "osmesa")`` with a display
        and ``("egl", "osmesa")`` without.

    Examples
    --------
    >>> from sim.video import gl_candidates
    >>> gl_candidates({"MUJOCO_GL": "egl"})
    ('egl',)
    """
    env = os.environ if environ is None else environ
    given = env.get("MUJOCO_GL", "").strip().lower()
    if given:
        return (given,)
    if env.get("DISPLAY") or env.get("WAYLAND_DISPLAY"):
        return ("glfw", "egl", "osmesa")
    return ("egl", "osmesa")


def _probe(name: str) -> str | None:
    """Render once with backend ``name`` in a subprocess: None if it works, else why not."""
    env = {**os.environ, "MUJOCO_GL": name}
    try:
        done = subprocess.run(
            [sys.executable, "-c", _PROBE],
            env=env,
            capture_output=True,
            text=True,
            timeout=GL_PROBE_TIMEOUT_S,
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"{type(exc).__name__}: {exc}"
    if done.returncode == 0:
        return None
    lines = [line for line in done.stderr.strip().splitlines() if line.strip()]
    return lines[-1].strip() if lines else f"exit code {done.returncode}"


def gl_backend() -> str:
    """Return the backend this process renders with, probing the candidates the first time.

    Returns
    -------
    str
        ``"glfw"``, ``"egl"``, ``"osmesa"`` (or another value of ``MUJOCO_GL`` given).

    Raises
    ------
    RuntimeError
        No candidate renders; raised again, without a new attempt, on every later call.
    """
    if "backend" in _gl_chosen:
        return _gl_chosen["backend"]
    if "error" in _gl_chosen:
        raise RuntimeError(_gl_chosen["error"])
    tried = []
    for name in gl_candidates():
        why = _probe(name)
        if why is None:
            _gl_chosen["backend"] = name
            return name
        tried.append(f"MUJOCO_GL={name}: {why}")
    _gl_chosen["error"] = (
        "render: no offscreen OpenGL backend works on this machine (tried "
        + "; ".join(tried)
        + "); install EGL (Debian: libegl1 libegl-mesa0 libgl1-mesa-dri) or OSMesa "
        "(libosmesa6), or make the environment without render_mode"
    )
    raise RuntimeError(_gl_chosen["error"])


def _context_class(name: str) -> Any:
    if name == "egl":
        from mujoco.egl import GLContext
    elif name == "osmesa":
        from mujoco.osmesa import GLContext
    else:
        from mujoco.glfw import GLContext
    return GLContext


def offscreen_renderer(model: Any, height: int, width: int) -> Any:
    """Return a ``mujoco.Renderer`` on the backend of :func:`gl_backend`.

    MuJoCo bound its backend when it was imported (before any render, since the scenes
    need it); when that is not the chosen one, ``mujoco.Renderer``'s context class is
    pointed at the chosen backend's.

    Raises
    ------
    RuntimeError
        No backend works (:func:`gl_backend`), or the chosen one failed here after all (then
        it is not tried again in this process).
    """
    name = gl_backend()
    import mujoco

    try:
        from mujoco.rendering.classic import gl_context
    except ImportError:  # an older layout: mujoco.gl_context holds the class itself
        from mujoco import gl_context
    if getattr(gl_context, "_MUJOCO_GL", name) != name:
        gl_context.GLContext = _context_class(name)
        gl_context._MUJOCO_GL = name
    try:
        return mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:  # mujoco.FatalError, ImportError of the GL library
        _gl_chosen.pop("backend", None)
        _gl_chosen["error"] = f"render: MUJOCO_GL={name} failed in this process ({exc})"
        raise RuntimeError(_gl_chosen["error"]) from exc
