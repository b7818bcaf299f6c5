"""MP4 videos of simulated executions (optional extra ``video``: mediapy + imageio-ffmpeg).

Rendering is offscreen with MuJoCo's ``mujoco.Renderer``; on a machine without a screen set
``MUJOCO_GL=egl`` (Debian: ``libegl1 libegl-mesa0 libgl1-mesa-dri``) or ``MUJOCO_GL=osmesa``.
Nothing here is needed by the tests. An execution is re-rendered from its logged joint
positions (the rest of the state — fixtures, a held peg — follows from the kinematics).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["insertion_video", "write_replay_video"]


def _need_video_packages():
    try:
        import imageio_ffmpeg
        import mediapy
    except ImportError:
        raise ValueError(
            "video: needs the optional packages mediapy and imageio-ffmpeg; "
            "pip install 'asm[video]'"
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
    renderer = mujoco.Renderer(model, height=int(height), width=int(width))
    try:
        for r in rows:
            data.qpos[idx] = qpos[r]
            mujoco.mj_forward(model, data)
            renderer.update_scene(data, camera=cam, scene_option=opt)
            frames.append(renderer.render().copy())
    finally:
        renderer.close()
    out = Path(path)
    media.write_video(str(out), frames, fps=fps)
    return out


def insertion_video(env, path: str | os.PathLike, **kwargs) -> Path:
    """MP4 of everything an :class:`sim.insertion_env.InsertionEnv` did since its reset.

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
