"""One recording: :class:`Demonstration` (time stamps, motion, wrench, task parameters).

The conventions (progress, quaternions, derived kinematics) are those of :mod:`asm.data`.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm import quaternion
from asm._recording_types import RecordingBase
from asm.data import _bags, _csv, _state
from asm.data._kinematics import derived_accelerations, derived_velocities
from asm.data._plotting import plot_demos
from asm.data._recording_files import (
    demonstration_from_csv,
    demonstration_from_mat,
    demonstration_to_csv,
)
from asm.data._validation import (
    KINDS,
    check_metadata,
    check_params,
    check_quaternions,
    check_rows,
    check_time,
    check_units,
    check_wrench,
    readonly,
)
from asm.table import stack_table

__all__ = ["Demonstration"]


class Demonstration(_state.Persistent, RecordingBase):
    """One recording: time stamps, motion, wrench and the task parameters of the run.

    Parameters
    ----------
    t : array-like of shape (T,)
        Time stamps in seconds, finite and strictly increasing, ``T >= 2``.
    motion : array-like of shape (T, n) or (T, 7), or None
        Joint angles in radians (``kind="joint"``; a 1-D array is one joint) or the pose
        ``[x, y, z, qw, qx, qy, qz]`` (``kind="cartesian"``; metres and a (w, x, y, z) unit
        quaternion, norm within :data:`QUATERNION_NORM_TOL`, renormalised). ``None`` means
        no motion was recorded (a force-only recording, e.g. rebuilt from an estimator
        table): it is stored as a ``(T, 0)`` joint-space array.
    wrench : array-like of shape (T, 6) or (T, c), optional
        ``[Fx, Fy, Fz, Mx, My, Mz]`` in N and N·m, or ``c`` channels named by
        ``channel_names``. ``None`` when no sensor was recorded.
    kind : {"joint", "cartesian"}, default="joint"
        How to read ``motion``.
    params : dict of str to float, optional
        Task parameters of the run, e.g. ``{"depth": 0.13}``.
    param_units : dict of str to str, optional
        Units of (some of) the task parameters, e.g. ``{"depth": "m"}``.
    velocities : array-like of shape (T, n) or (T, 6), optional
        Recorded velocities: rad/s for joints; ``[v (m/s), omega (rad/s, world frame)]`` for
        Cartesian. Derived from the motion when ``None`` (see the module notes).
    accelerations : array-like, optional
        Recorded accelerations, same shapes (rad/s^2; m/s^2 and rad/s^2). Derived when
        ``None``.
    channel_names : sequence of str, optional
        Names of the wrench columns; default ``("Fx", "Fy", "Fz", "Mx", "My", "Mz")``, which
        requires 6 columns.
    metadata : dict, optional
        Free JSON-serialisable information, stored as a deep JSON copy: tuples become lists,
        numpy scalars and arrays become numbers and lists; NaN and inf are refused.

    Raises
    ------
    ValueError
        If any argument has the wrong shape, holds NaN or inf, time does not strictly
        increase, or a quaternion is not of unit norm. The message names the argument.

    Notes
    -----
    Quaternion sign flips along the sequence are removed on construction (``q`` and ``-q`` are
    the same orientation); see the module notes.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.data import DEFAULT_CHANNELS, Demonstration
    >>> t = np.linspace(0.0, 2.0, 5)
    >>> demo = Demonstration(t, np.zeros((5, 1)), np.ones((5, 6)), params={"depth": 0.1})
    >>> print(demo.duration, demo.channel_names == DEFAULT_CHANNELS, demo.params)
    2.0 True {'depth': 0.1}
    >>> X, y = demo.to_table()
    >>> print(X[:, 1], y.shape)
    [0.   0.25 0.5  0.75 1.  ] (5, 6)
    """

    def __init__(
        self,
        t: ArrayLike,
        motion: ArrayLike | None,
        wrench: ArrayLike | None = None,
        *,
        kind: str = "joint",
        params: Mapping[str, float] | None = None,
        param_units: Mapping[str, str] | None = None,
        velocities: ArrayLike | None = None,
        accelerations: ArrayLike | None = None,
        channel_names: Sequence[str] | None = None,
        metadata: Mapping[str, Any] | None = None,
    ) -> None:
        if kind not in KINDS:
            raise ValueError(f"kind: expected 'joint' or 'cartesian', got {kind!r}")
        t = check_time(t)
        T = t.shape[0]
        if motion is None:
            if kind != "joint":
                raise ValueError("motion: a cartesian recording needs the pose (T, 7), got None")
            motion = np.zeros((T, 0))
        elif kind == "joint":
            motion = check_rows(motion, "motion", T, None, "of joint angles (T, n) in rad")
        else:
            motion = check_rows(motion, "motion", T, 7, "[x, y, z, qw, qx, qy, qz]")
            motion[:, 3:] = quaternion.make_continuous(check_quaternions(motion[:, 3:], "motion"))
        dof = 6 if kind == "cartesian" else motion.shape[1]
        if velocities is not None:
            velocities = readonly(
                check_rows(velocities, "velocities", T, dof, f"(T, {dof}) to match the motion")
            )
        if accelerations is not None:
            accelerations = readonly(
                check_rows(
                    accelerations, "accelerations", T, dof, f"(T, {dof}) to match the motion"
                )
            )
        wrench, names = check_wrench(wrench, channel_names, T)
        self._t = readonly(t)
        self._motion = readonly(motion)
        self._wrench = wrench
        self._kind = kind
        self._params = check_params(params)
        self._param_units = check_units(param_units, self._params)
        self._velocities = velocities
        self._accelerations = accelerations
        self._channel_names = names
        self._metadata = check_metadata(metadata)

    # ---------------------------------------------------------------- basic attributes
    @property
    def t(self) -> NDArray[np.float64]:
        """Time stamps, shape ``(T,)``, seconds (read-only)."""
        return self._t

    @property
    def motion(self) -> NDArray[np.float64]:
        """Joint angles ``(T, n)`` in rad, or pose ``(T, 7)`` ``[x, y, z, qw, qx, qy, qz]``."""
        return self._motion

    @property
    def wrench(self) -> NDArray[np.float64] | None:
        """Sensor channels ``(T, c)``, N and N·m, or ``None`` when none was recorded."""
        return self._wrench

    @property
    def kind(self) -> str:
        """``"joint"`` or ``"cartesian"``."""
        return self._kind

    @property
    def params(self) -> dict[str, float]:
        """Task parameters (a copy)."""
        return dict(self._params)

    @property
    def param_units(self) -> dict[str, str]:
        """Units of the task parameters (a copy)."""
        return dict(self._param_units)

    @property
    def metadata(self) -> dict[str, Any]:
        """Free metadata (a deep copy)."""
        return json.loads(json.dumps(self._metadata))

    @property
    def channel_names(self) -> tuple[str, ...]:
        """Names of the wrench columns (empty when there is no wrench)."""
        return self._channel_names

    @property
    def n_samples(self) -> int:
        """Number of samples ``T``."""
        return int(self._t.shape[0])

    @property
    def n_channels(self) -> int:
        """Number of wrench columns (0 without a wrench)."""
        return len(self._channel_names)

    @property
    def n_dof(self) -> int:
        """Degrees of freedom of the motion: joints, or 6 for a Cartesian pose."""
        return 6 if self._kind == "cartesian" else int(self._motion.shape[1])

    @property
    def duration(self) -> float:
        """Duration ``tau = t[-1] - t[0]`` in seconds."""
        return float(self._t[-1] - self._t[0])

    @cached_property
    def progress(self) -> NDArray[np.float64]:
        """Progress ``s = (t - t[0]) / tau`` in ``[0, 1]``, shape ``(T,)`` (read-only)."""
        s = (self._t - self._t[0]) / (self._t[-1] - self._t[0])
        s[-1] = 1.0
        return readonly(s)

    @property
    def positions(self) -> NDArray[np.float64]:
        """Cartesian positions ``(T, 3)`` in metres (``kind="cartesian"`` only)."""
        self._need_cartesian("positions")
        return self._motion[:, :3]

    @property
    def quaternions(self) -> NDArray[np.float64]:
        """Orientations ``(T, 4)``, (w, x, y, z), sign-continuous (``kind="cartesian"``)."""
        self._need_cartesian("quaternions")
        return self._motion[:, 3:]

    @property
    def has_velocities(self) -> bool:
        """Whether velocities were recorded (else they are derived)."""
        return self._velocities is not None

    @property
    def has_accelerations(self) -> bool:
        """Whether accelerations were recorded (else they are derived)."""
        return self._accelerations is not None

    @cached_property
    def velocities(self) -> NDArray[np.float64]:
        """Velocities ``(T, n)`` rad/s, or ``(T, 6)`` ``[v (m/s), omega (rad/s)]``.

        Recorded values when given, else derived (see the module notes).
        """
        if self._velocities is not None:
            return self._velocities
        return readonly(derived_velocities(self._kind, self._motion, self._t))

    @cached_property
    def accelerations(self) -> NDArray[np.float64]:
        """Accelerations, same shape as :attr:`velocities` (rad/s^2; m/s^2 and rad/s^2)."""
        if self._accelerations is not None:
            return self._accelerations
        return readonly(derived_accelerations(self._kind, self._motion, self._t, self._velocities))

    def _need_cartesian(self, what: str) -> None:
        if self._kind != "cartesian":
            raise AttributeError(f"{what}: only defined for kind='cartesian', this is 'joint'")

    def __repr__(self) -> str:
        p = ", ".join(f"{k}={v:g}" for k, v in sorted(self._params.items()))
        return (
            f"Demonstration(kind={self._kind!r}, n_samples={self.n_samples}, "
            f"duration={self.duration:.6g} s, n_dof={self.n_dof}, "
            f"channels={list(self._channel_names)}, params={{{p}}})"
        )

    def __len__(self) -> int:
        return self.n_samples

    # ---------------------------------------------------------------- copies
    def replace(self, **changes: Any) -> Demonstration:
        """Return a new, validated recording with some constructor arguments changed.

        Parameters
        ----------
        **changes
            Any of the constructor arguments (``t``, ``motion``, ``wrench``, ``kind``,
            ``params``, ``param_units``, ``velocities``, ``accelerations``,
            ``channel_names``, ``metadata``). Recorded velocities/accelerations are kept
            only when neither ``t`` nor ``motion`` changes (pass them explicitly otherwise).
        """
        return _replace(self, changes)

    # ---------------------------------------------------------------- table
    def param_vector(self, param_names: Sequence[str] | None = None) -> NDArray[np.float64]:
        """Task parameters in the order ``param_names`` (default: sorted names), shape ``(p,)``."""
        names = self._resolve_param_names(param_names)
        return np.array([self._params[n] for n in names], dtype=np.float64)

    def _resolve_param_names(self, param_names: Sequence[str] | None) -> list[str]:
        if param_names is None:
            return sorted(self._params)
        if isinstance(param_names, str):
            raise ValueError("param_names: expected a sequence of names, got one string")
        if not isinstance(param_names, Iterable):
            raise TypeError(
                f"param_names: expected a sequence of names, got {type(param_names).__name__}"
            )
        names = list(param_names)
        missing = [n for n in names if n not in self._params]
        if missing:
            raise ValueError(
                f"param_names: {missing} not among this recording's task parameters "
                f"{sorted(self._params)}"
            )
        if len(set(names)) != len(names):
            raise ValueError(f"param_names: names must be unique, got {names}")
        return names

    def to_table(
        self, param_names: Sequence[str] | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return the recording as estimator table rows (see :mod:`asm.table`).

        Parameters
        ----------
        param_names : sequence of str, optional
            Task parameters to put in the first columns, in this order. Default: all, sorted
            by name.

        Returns
        -------
        X : ndarray of shape (T, n_params + 1)
            Task parameters (constant over the rows), then progress ``s`` last.
        y : ndarray of shape (T, n_channels)
            The wrench.

        Raises
        ------
        ValueError
            If the recording has no wrench or lacks a named task parameter.
        """
        if self._wrench is None:
            raise ValueError("to_table: this recording has no wrench (sensor channels)")
        p = self.param_vector(param_names)
        X, y = stack_table([p], [self.progress], [self._wrench])
        return X, y

    # ---------------------------------------------------------------- persistence
    def _get_state(self) -> tuple[dict[str, NDArray], dict[str, Any]]:
        return _state.recording_state(self)

    @classmethod
    def _from_state(cls, arrays: dict[str, NDArray], meta: dict[str, Any]) -> Demonstration:
        return _state.recording_from_state(cls, arrays, meta)

    # ---------------------------------------------------------------- CSV
    def csv_columns(self) -> list[str]:
        """Column names :meth:`to_csv` writes (the format :meth:`from_csv` reads)."""
        return _csv.csv_columns(self)

    to_csv = demonstration_to_csv

    from_rosbag = classmethod(_bags.demonstration_from_rosbag)

    from_mat = classmethod(demonstration_from_mat)

    from_csv = classmethod(demonstration_from_csv)

    # ---------------------------------------------------------------- trials and frames
    # (asm.preprocessing, which knows this class as asm._recording_types.RecordingBase, is
    # imported when a step is first called: reading a recording loads no scipy.signal)
    def trim(
        self, start: float | None = None, stop: float | None = None, *, rezero: bool = True
    ) -> Demonstration:
        """Keep the samples with ``start <= t <= stop`` (s); see :func:`asm.preprocessing.trim`."""
        from asm.preprocessing._trials import trim

        return trim(self, start, stop, rezero=rezero)

    def split(self, **kwargs: Any) -> list[Demonstration]:
        """Cut this recording into trials; see :func:`asm.preprocessing.split_trials`."""
        from asm.preprocessing._trials import split_trials

        return split_trials(self, **kwargs)

    def to_frame(self, frame: str, **kwargs: Any) -> Demonstration:
        """Move the wrench into another frame; see :func:`asm.preprocessing.to_frame`."""
        from asm.preprocessing._frames import to_frame

        return to_frame(self, frame, **kwargs)

    # ---------------------------------------------------------------- plotting
    def plot(self, *, x: str = "t", fig: Any = None, label: str | None = None, **kw: Any) -> Any:
        """Figure of the motion (top) and the wrench (bottom) over time or progress.

        Parameters
        ----------
        x : {"t", "s"}, default="t"
            Horizontal axis: time in seconds or progress.
        fig : matplotlib.figure.Figure, optional
            Figure with two axes to draw into (as returned by a previous call); a new
            :class:`~matplotlib.figure.Figure` (no pyplot state, Agg-safe) otherwise.
        label : str, optional
            Prefix of the legend entries (e.g. ``"raw"`` gives ``"raw Fx"``), useful when
            drawing a processed recording over the original with ``fig=``.
        **kw
            Passed to :meth:`matplotlib.axes.Axes.plot`.

        Returns
        -------
        matplotlib.figure.Figure
        """
        return plot_demos([self], x=x, fig=fig, labels=[label], **kw)


# --------------------------------------------------------------------------- save/load


def _replace(demo: Demonstration, changes: dict[str, Any]) -> Demonstration:
    """:meth:`Demonstration.replace`: validate ``changes``, share what they leave unchanged."""
    self = demo
    allowed = {
        "t",
        "motion",
        "wrench",
        "kind",
        "params",
        "param_units",
        "velocities",
        "accelerations",
        "channel_names",
        "metadata",
    }
    bad = set(changes) - allowed
    if bad:
        raise ValueError(f"changes: unknown argument(s) {sorted(bad)}")
    reset = "t" in changes or "motion" in changes or "kind" in changes
    args: dict[str, Any] = {
        "t": self._t,
        "motion": None if self._motion.shape[1] == 0 else self._motion,
        "wrench": self._wrench,
        "kind": self._kind,
        "params": self._params,
        "param_units": self._param_units,
        "velocities": None if reset else self._velocities,
        "accelerations": None if reset else self._accelerations,
        "channel_names": self._channel_names if self._wrench is not None else None,
        "metadata": self._metadata,
    }
    if "wrench" in changes and "channel_names" not in changes:
        w = changes["wrench"]
        if w is None:
            args["channel_names"] = None
        elif np.ndim(w) == 2 and np.shape(w)[1] != len(self._channel_names):
            args["channel_names"] = None
    if "params" in changes and "param_units" not in changes:
        new = changes["params"] or {}
        args["param_units"] = {k: u for k, u in self._param_units.items() if k in new}
    args.update(changes)
    if set(changes) <= {"wrench", "channel_names", "params", "param_units", "metadata"}:
        # motion and time unchanged: share the validated (read-only) arrays and the
        # kinematics derived from them; validate only what changes
        new = object.__new__(Demonstration)
        new.__dict__.update(self.__dict__)
        new._wrench, new._channel_names = check_wrench(
            args["wrench"], args["channel_names"], self.n_samples
        )
        new._params = check_params(args["params"])
        new._param_units = check_units(args["param_units"], new._params)
        new._metadata = check_metadata(args["metadata"])
        return new
    t = args.pop("t")
    motion = args.pop("motion")
    wrench = args.pop("wrench")
    return Demonstration(t, motion, wrench, **args)
