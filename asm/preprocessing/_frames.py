"""Frames of the wrench: move a recording's wrench into the tool or the base frame.

Convention
----------
A wrench ``(F, M)`` is a force and the moment *about a point*, both written in the axes of a
frame. Moving it to another point and other axes:

- Let ``R`` rotate vectors written in frame ``A`` into frame ``B`` (``v_B = R v_A``) and let
  ``p`` be the position of ``A``'s origin written in ``B`` (``A``'s pose in ``B`` is
  ``(R, p)``).
- The force is a free vector: ``F_B = R F_A``.
- The moment about ``B``'s origin of the same force system is the moment about ``A``'s
  origin plus the moment of the force applied there, whose lever arm from ``B``'s origin is
  ``p``: ``M_B = R M_A + p x (R F_A)`` (the transport of a moment, ``M_Q = M_P + (P - Q) x F``,
  with ``P - Q = p``).
- The inverse is ``F_A = R^T F_B`` and ``M_A = R^T (M_B - p x F_B)``.

Frames a recording's wrench can be in (``metadata["wrench_frame"]``):

``"sensor"``
    As measured: the sensor's axes, moments about the sensor's origin. The frame of a
    recording without ``"wrench_frame"`` in its metadata (what a sensor reports).
``"tool"``
    The tool's axes, moments about the tool point (TCP). From the sensor with the fixed
    sensor-to-tool transform ``sensor_in_tool = (R_TS, p_TS)`` (the sensor's pose in the tool
    frame, e.g. from the tool's CAD or a ``/tf_static`` entry):
    ``F_T = R_TS F_S``, ``M_T = R_TS M_S + p_TS x (R_TS F_S)``.
``"base"``
    The base's axes. A Cartesian recording's pose ``[x, y, z, q]`` is the tool's pose in the
    base frame, ``(R_BT(t), p_BT(t))``. ``F_B = R_BT F_T``; the moment is about the tool point
    by default (``moments_about="tool"``: ``M_B = R_BT M_T``, the usual choice for control at
    the tool), or about the base origin (``moments_about="base"``:
    ``M_B = R_BT M_T + p_BT x F_B``, the lever arm of the tool's position).

:func:`to_frame` converts between them (through the tool frame) and records the frame in the
metadata; :func:`wrench_frame` tells which frame a recording or a library (its estimator
table) holds, and refuses a library that mixes frames.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from asm._recording_types import LibraryBase, RecordingBase
from asm.preprocessing._channels import _resolve_channels
from asm.preprocessing._common import _history, _need_wrench, _over_library

if TYPE_CHECKING:
    from asm.data import Demonstration
    from asm.preprocessing._common import Demo

__all__ = ["WRENCH_FRAMES", "to_frame", "transform_wrench", "wrench_frame"]

#: The frames a recording's wrench can be in (see the module notes).
WRENCH_FRAMES = ("sensor", "tool", "base")
_ABOUT = ("tool", "base")
_FORCE = ("Fx", "Fy", "Fz")
_MOMENT = ("Mx", "My", "Mz")


def _rotation(value: Any, name: str) -> NDArray[np.float64]:
    """Return the rotation matrix of a (3, 3) matrix or a (w, x, y, z) unit quaternion."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(
            f"{name}: expected a (3, 3) rotation matrix or a (w, x, y, z) quaternion"
        ) from exc
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: expected finite values, got {a.tolist()}")
    if a.shape == (4,):
        n = float(np.linalg.norm(a))
        if abs(n - 1.0) > 1e-4:
            raise ValueError(f"{name}: the quaternion (w, x, y, z) has norm {n:.6g}, expected 1")
        return Rotation.from_quat([a[1], a[2], a[3], a[0]]).as_matrix()
    if a.shape == (3, 3):
        err = float(np.max(np.abs(a @ a.T - np.eye(3))))
        if err > 1e-6 or np.linalg.det(a) < 0:
            raise ValueError(
                f"{name}: expected a proper rotation matrix (R R^T = I within 1e-6, det +1), "
                f"got max |R R^T - I| = {err:.3g}, det {np.linalg.det(a):.6g}"
            )
        return a
    raise ValueError(
        f"{name}: expected a (3, 3) rotation matrix or a (w, x, y, z) quaternion, got shape "
        f"{a.shape}"
    )


def _transform(value: Any, name: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(R, p)`` from a 4x4 homogeneous matrix or a pair (rotation, translation in m)."""
    if isinstance(value, np.ndarray) and value.shape == (4, 4):
        if not np.allclose(value[3], [0, 0, 0, 1]):
            raise ValueError(f"{name}: the last row of a 4x4 transform must be [0, 0, 0, 1]")
        return _rotation(value[:3, :3], name), np.asarray(value[:3, 3], dtype=np.float64)
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) != 2:
        raise ValueError(
            f"{name}: expected (rotation, translation): a (3, 3) matrix or (w, x, y, z) "
            "quaternion and a position (3,) in m, or a 4x4 homogeneous matrix"
        )
    R = _rotation(value[0], name)
    p = np.asarray(value[1], dtype=np.float64)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise ValueError(
            f"{name}: expected a finite translation of shape (3,) in m, got {value[1]!r}"
        )
    return R, p


def transform_wrench(
    wrench: ArrayLike, rotation: ArrayLike, translation: ArrayLike
) -> NDArray[np.float64]:
    """Move wrenches from frame A into frame B: ``F_B = R F_A``, ``M_B = R M_A + p x F_B``.

    Parameters
    ----------
    wrench : array-like of shape (6,) or (T, 6)
        ``[Fx, Fy, Fz, Mx, My, Mz]`` in frame A (N, N·m; moments about A's origin).
    rotation : array-like of shape (3, 3) or (T, 3, 3)
        ``R``: rotates A-coordinates into B-coordinates (A's orientation in B).
    translation : array-like of shape (3,) or (T, 3)
        ``p``: A's origin in B, metres.

    Returns
    -------
    ndarray of the shape of ``wrench``
        The wrench in B's axes, moments about B's origin.

    Examples
    --------
    >>> import numpy as np
    >>> transform_wrench([0, 0, -10, 0, 0, 0], np.eye(3), [0.1, 0, 0]).tolist()
    [0.0, 0.0, -10.0, 0.0, 1.0, 0.0]
    """
    w = np.asarray(wrench, dtype=np.float64)
    R = np.asarray(rotation, dtype=np.float64)
    p = np.asarray(translation, dtype=np.float64)
    if w.shape[-1:] != (6,) or w.ndim not in (1, 2):
        raise ValueError(f"wrench: expected shape (6,) or (T, 6), got {w.shape}")
    w2 = w.reshape(-1, 6)
    F = np.einsum("...ij,...j->...i", R, w2[:, :3])
    M = np.einsum("...ij,...j->...i", R, w2[:, 3:]) + np.cross(p, F)
    return np.hstack([F, M]).reshape(w.shape)


def _inverse(R: NDArray, p: NDArray) -> tuple[NDArray, NDArray]:
    """``(R^T, -R^T p)``: B's pose in A from A's pose in B (stacked or single)."""
    Rt = np.swapaxes(R, -1, -2)
    return Rt, -np.einsum("...ij,...j->...i", Rt, p)


def _frame_of(d: Demonstration) -> tuple[str, str | None]:
    meta = d.metadata
    frame = meta.get("wrench_frame", "sensor")
    about = meta.get("wrench_moments_about")
    return str(frame), (None if about is None else str(about))


def wrench_frame(demo: Demo) -> str:
    """Return the frame of a recording's or library's wrench: ``"sensor"``, ``"tool"``, ``"base"``.

    ``"base"`` with moments about the base origin is ``"base (moments about base)"``.

    Parameters
    ----------
    demo : Demonstration or DemonstrationLibrary

    Returns
    -------
    str

    Raises
    ------
    ValueError
        If a library's recordings hold their wrenches in different frames (the message lists
        them): its estimator table would mix frames.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.data import Demonstration
    >>> t = np.linspace(0.0, 2.0, 201)  # 100 Hz
    >>> fz = np.where((t > 0.5) & (t < 1.5), 10.0, 0.0)  # one 1 s contact of 10 N
    >>> W = np.column_stack([np.zeros((201, 2)), fz, np.zeros((201, 3))])
    >>> demo = Demonstration(t, np.zeros((201, 1)), W)
    >>> from asm.preprocessing import wrench_frame
    >>> wrench_frame(demo)
    'sensor'
    """
    if isinstance(demo, LibraryBase):
        frames = [wrench_frame(d) for d in demo]
        if len(set(frames)) > 1:
            listing = ", ".join(f"demos[{i}]: {f}" for i, f in enumerate(frames))
            raise ValueError(
                f"demo: the library's recordings hold their wrench in different frames "
                f"({listing}); convert them with to_frame first"
            )
        return frames[0]
    if not isinstance(demo, RecordingBase):
        raise ValueError(
            f"demo: expected a Demonstration or DemonstrationLibrary, got {type(demo).__name__}"
        )
    frame, about = _frame_of(demo)
    return f"{frame} (moments about base)" if frame == "base" and about == "base" else frame


def _pose(d: Demonstration, frame: str) -> tuple[NDArray, NDArray]:
    if d.kind != "cartesian":
        raise ValueError(
            f"frame: the {frame} frame needs the tool's pose in the base frame (a cartesian "
            "recording); this recording is joint-space"
        )
    q = np.asarray(d.quaternions)
    R = Rotation.from_quat(np.column_stack([q[:, 1:], q[:, :1]])).as_matrix()
    return R, np.asarray(d.positions)


def _tool_to_base(W: NDArray, R: NDArray, p: NDArray, about: str) -> NDArray:
    """Tool axes, moments about the tool point -> base axes (moments about ``about``)."""
    F = np.einsum("tij,tj->ti", R, W[:, :3])
    M = np.einsum("tij,tj->ti", R, W[:, 3:])
    return np.hstack([F, M + np.cross(p, F) if about == "base" else M])


def _base_to_tool(W: NDArray, R: NDArray, p: NDArray, about: str) -> NDArray:
    """Invert :func:`_tool_to_base`."""
    F, M = W[:, :3], W[:, 3:]
    if about == "base":
        M = M - np.cross(p, F)
    Rt = np.swapaxes(R, -1, -2)
    return np.hstack([np.einsum("tij,tj->ti", Rt, F), np.einsum("tij,tj->ti", Rt, M)])


def _convert(
    W: NDArray,
    d: Demonstration,
    source: tuple[str, str],
    target: tuple[str, str],
    fixed: tuple[NDArray, NDArray] | None,
) -> NDArray:
    """Move the wrench ``W`` from ``source`` to ``target`` (frame, moments about) via the tool."""
    src, about = source
    frame, moments_about = target
    if src != frame and "sensor" in (src, frame) and fixed is None:
        raise ValueError(
            f"sensor_in_tool: required to move the wrench from the {src} frame to the "
            f"{frame} frame (the sensor's pose in the tool frame; pass ((1, 0, 0, 0), "
            "(0, 0, 0)) if the sensor frame is the tool frame)"
        )
    if src == frame and (frame != "base" or about == moments_about):
        return W
    if src == "sensor":
        W = transform_wrench(W, fixed[0], fixed[1])  # type: ignore[index]
    elif src == "base":
        W = _base_to_tool(W, *_pose(d, "base"), about)
    if frame == "sensor":
        W = transform_wrench(W, *_inverse(*fixed))  # type: ignore[misc]
    elif frame == "base":
        W = _tool_to_base(W, *_pose(d, "base"), moments_about)
    return W


def to_frame(
    demo: Demo,
    frame: str,
    *,
    sensor_in_tool: Any = None,
    moments_about: str = "tool",
) -> Demo:
    """Move the wrench into the ``"tool"``, ``"base"`` or back into the ``"sensor"`` frame.

    The current frame is ``metadata["wrench_frame"]`` (``"sensor"`` when absent); the
    conversion goes through the tool frame, with the formulas of the module notes (the lever
    arm included in the moments).

    Parameters
    ----------
    demo : Demonstration or DemonstrationLibrary
        With the six channels ``Fx, Fy, Fz`` and ``Mx, My, Mz`` (or ``Tx, Ty, Tz``); other
        channels are kept unchanged.
    frame : {"sensor", "tool", "base"}
        The target frame.
    sensor_in_tool : (rotation, translation) or (4, 4) array, optional
        The sensor's pose in the tool frame: a (3, 3) rotation matrix or a (w, x, y, z)
        quaternion ``R_TS``, and the sensor's origin ``p_TS`` in the tool frame (m). Needed
        to leave or enter the sensor frame (pass ``((1, 0, 0, 0), (0, 0, 0))`` when the
        sensor frame is the tool frame). Stored in the metadata.
    moments_about : {"tool", "base"}, default="tool"
        In the base frame: moments about the tool point (default) or about the base origin.

    Returns
    -------
    Demonstration or DemonstrationLibrary
        ``metadata["wrench_frame"]`` is ``frame`` (and ``"wrench_moments_about"`` in the base
        frame); ``metadata["preprocessing"][-1]`` is ``{"op": "to_frame", "from", "to",
        "moments_about", "sensor_in_tool"}``.

    Raises
    ------
    ValueError
        Naming the argument: an unknown ``frame``; ``sensor_in_tool`` missing where the
        sensor frame is left or entered, or not a rotation and a translation; the base
        frame of a joint-space recording (no pose); the force or moment channels missing.

    Examples
    --------
    A sensor 5 cm behind the tool point along the tool's z, same axes, reads ``Fz = -10 N``:
    at the tool point the moment is unchanged (the lever arm is parallel to the force)

    >>> import numpy as np
    >>> from asm.data import Demonstration
    >>> d = Demonstration([0.0, 1.0], None, np.tile([1.0, 0, -10, 0, 0, 0], (2, 1)))
    >>> to_frame(d, "tool", sensor_in_tool=(np.eye(3), [0, 0, -0.05])).wrench[0].tolist()
    [1.0, 0.0, -10.0, 0.0, -0.05, 0.0]
    """
    if frame not in WRENCH_FRAMES:
        raise ValueError(f"frame: expected one of {list(WRENCH_FRAMES)}, got {frame!r}")
    if moments_about not in _ABOUT:
        raise ValueError(f"moments_about: expected 'tool' or 'base', got {moments_about!r}")
    fixed = None if sensor_in_tool is None else _transform(sensor_in_tool, "sensor_in_tool")

    def one(d: Demonstration) -> Demonstration:
        w = np.array(_need_wrench(d, "to_frame"))
        fcols = _resolve_channels(d, list(_FORCE), "demo (force channels)")
        mcols = _resolve_channels(d, list(_MOMENT), "demo (moment channels)")
        cols = fcols + mcols
        src, about = _frame_of(d)
        if src not in WRENCH_FRAMES:
            raise ValueError(
                f"demo: metadata['wrench_frame'] is {src!r}, expected one of {list(WRENCH_FRAMES)}"
            )
        about = about or "tool"
        W = w[:, cols]
        W = _convert(W, d, (src, about), (frame, moments_about), fixed)
        w[:, cols] = W
        record: dict[str, Any] = {
            "op": "to_frame",
            "from": wrench_frame(d),
            "to": frame,
            "moments_about": moments_about if frame == "base" else frame,
            "sensor_in_tool": None
            if fixed is None
            else {"rotation": fixed[0].tolist(), "translation_m": fixed[1].tolist()},
        }
        meta = _history(d, record)
        meta["wrench_frame"] = frame
        if frame == "base":
            meta["wrench_moments_about"] = moments_about
        else:
            meta.pop("wrench_moments_about", None)
        return d.replace(wrench=w, metadata=meta)

    return _over_library(demo, one)
