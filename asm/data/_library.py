"""A library of recordings: :class:`DemonstrationLibrary` (ordered, read-only, one kind).

The checks of a new library are the functions at the end of this module; the readers and
writers the class offers are documented in :mod:`asm.data._library_files` (other tools'
formats, CSV folders) and :mod:`asm.data._library_table` (from an estimator table).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from asm._recording_types import LibraryBase, register_library
from asm.data import _state
from asm.data._library_files import (
    library_from_csv,
    library_from_lerobot,
    library_from_mat,
    library_from_robomimic,
    library_from_rosbags,
    library_to_csv,
)
from asm.data._library_table import library_from_table
from asm.data._plotting import plot_demos
from asm.data._recording import Demonstration
from asm.table import stack_table

__all__ = ["DemonstrationLibrary"]


@register_library
class DemonstrationLibrary(_state.Persistent, LibraryBase):
    """An ordered, read-only collection of recordings of one kind and one set of channels.

    Behaves like a sequence: ``len(lib)``, ``iter(lib)``, ``lib[i]`` (a
    :class:`Demonstration`), ``lib[a:b]`` (a library).

    Parameters
    ----------
    demos : iterable of Demonstration
        At least one recording; all of the same ``kind``, motion width and channel names.
    param_names : sequence of str, optional
        Task parameters used for the table, in column order. Default: the names shared by all
        recordings, sorted. Every recording must have each named parameter.

    Raises
    ------
    ValueError
        If ``demos`` is empty, holds something other than recordings, or mixes kinds or
        channels; if a named parameter is missing; if units disagree between recordings.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.data import DATA_SCHEMA_VERSION, MAX_METADATA_DEPTH, QUATERNION_NORM_TOL
    >>> from asm.data import Demonstration, DemonstrationLibrary
    >>> t = np.linspace(0.0, 1.0, 4)
    >>> demos = [Demonstration(t, np.zeros((4, 1)), d * np.ones((4, 6)), params={"depth": d})
    ...          for d in (0.04, 0.08)]
    >>> library = DemonstrationLibrary(demos)
    >>> X, y, groups = library.to_table()
    >>> print(len(library), library.param_names, X.shape, np.unique(groups))
    2 ('depth',) (8, 2) [0.04 0.08]
    >>> print(DATA_SCHEMA_VERSION, MAX_METADATA_DEPTH, QUATERNION_NORM_TOL)
    1 56 0.0001
    """

    def __init__(
        self, demos: Iterable[Demonstration], param_names: Sequence[str] | None = None
    ) -> None:
        demos = _check_demos(demos)
        names = _param_names(demos, param_names)
        units = _merged_units(demos)
        self._demos = tuple(demos)
        self._param_names = tuple(names)
        self._units = units

    # ---------------------------------------------------------------- sequence protocol
    def __len__(self) -> int:
        return len(self._demos)

    def __iter__(self) -> Iterator[Demonstration]:
        return iter(self._demos)

    def __getitem__(self, index: Any) -> Any:
        """``lib[i]``: a recording; ``lib[a:b]``, ``lib[[i, j]]`` or ``lib[mask]``: a library."""
        if isinstance(index, slice):
            return DemonstrationLibrary(self._demos[index], self._param_names)
        if isinstance(index, (list, tuple, np.ndarray)):
            idx = np.asarray(index)
            if idx.dtype == bool:
                if idx.shape != (len(self),):
                    raise ValueError(
                        f"index: boolean mask must have shape ({len(self)},), got {idx.shape}"
                    )
                idx = np.flatnonzero(idx)
            elif idx.size and not np.issubdtype(idx.dtype, np.integer):
                raise ValueError(f"index: expected integers or a boolean mask, got {idx.dtype}")
            return DemonstrationLibrary([self._demos[int(i)] for i in idx], self._param_names)
        if isinstance(index, bool) or not isinstance(index, int | np.integer):
            raise TypeError(
                f"index: expected an integer, a slice, a list of integers or a boolean mask, "
                f"got {type(index).__name__}"
            )
        return self._demos[index]

    def __add__(self, other: Any) -> DemonstrationLibrary:
        """Return ``lib + other``: a library with the recordings of both.

        ``other`` is a library, a recording or a list of recordings; the result keeps this
        library's :attr:`param_names`.
        """
        if isinstance(other, Demonstration):
            extra = [other]
        elif isinstance(other, DemonstrationLibrary):
            extra = list(other.demos)
        elif isinstance(other, (list, tuple)):
            extra = list(other)
        else:
            return NotImplemented
        return DemonstrationLibrary([*self._demos, *extra], self._param_names)

    def add(self, demo: Demonstration) -> DemonstrationLibrary:
        """Return a new library with ``demo`` appended (this library is not changed).

        E.g. a successful execution recorded as a demonstration
        (``ExecutionResult.recording``), so that the library grows with its executions.

        Parameters
        ----------
        demo : Demonstration
            Must match the library: same ``kind``, motion width and channel names, every
            task parameter of :attr:`param_names` (finite), and the same parameter units.

        Returns
        -------
        DemonstrationLibrary
            ``len(self) + 1`` recordings, the same :attr:`param_names`.

        Raises
        ------
        ValueError
            Naming ``demo`` and what does not match.
        """
        if not isinstance(demo, Demonstration):
            raise ValueError(f"demo: expected a Demonstration, got {type(demo).__name__}")
        if demo.kind != self.kind:
            raise ValueError(f"demo: kind {demo.kind!r} differs from the library's {self.kind!r}")
        width = self._demos[0].motion.shape[1]
        if demo.motion.shape[1] != width:
            raise ValueError(
                f"demo: motion has {demo.motion.shape[1]} columns, the library's {width}"
            )
        if demo.channel_names != self.channel_names:
            raise ValueError(
                f"demo: channels {demo.channel_names} differ from the library's "
                f"{self.channel_names}"
            )
        missing = [n for n in self._param_names if n not in demo.params]
        if missing:
            raise ValueError(f"demo: lacks task parameter(s) {missing} of the library")
        if not all(np.isfinite(float(demo.params[n])) for n in self._param_names):
            raise ValueError("demo: expected finite task parameters")
        for k, u in demo.param_units.items():
            if k in self._units and self._units[k] != u:
                raise ValueError(
                    f"demo: unit {u!r} of {k!r} differs from the library's {self._units[k]!r}"
                )
        return DemonstrationLibrary([*self._demos, demo], self._param_names)

    def __repr__(self) -> str:
        return (
            f"DemonstrationLibrary(n_demos={len(self)}, kind={self.kind!r}, "
            f"param_names={list(self._param_names)}, channels={list(self.channel_names)})"
        )

    @property
    def demos(self) -> tuple[Demonstration, ...]:
        """The recordings, in order."""
        return self._demos

    @property
    def kind(self) -> str:
        """``"joint"`` or ``"cartesian"``."""
        return self._demos[0].kind

    @property
    def channel_names(self) -> tuple[str, ...]:
        """Names of the wrench columns shared by all recordings."""
        return self._demos[0].channel_names

    @property
    def param_names(self) -> tuple[str, ...]:
        """Task parameters of the table, in column order."""
        return self._param_names

    @property
    def param_units(self) -> dict[str, str]:
        """Units of the task parameters (those given by any recording)."""
        return {k: self._units[k] for k in self._param_names if k in self._units}

    @property
    def durations(self) -> NDArray[np.float64]:
        """Duration of each recording in seconds, shape ``(n_demos,)``."""
        return np.array([d.duration for d in self._demos])

    def params_array(self) -> NDArray[np.float64]:
        """Task parameters, shape ``(n_demos, n_params)``, columns in :attr:`param_names`."""
        return np.array(
            [d.param_vector(self._param_names) for d in self._demos], dtype=np.float64
        ).reshape(len(self._demos), len(self._param_names))

    def map(self, func: Callable[[Demonstration], Demonstration]) -> DemonstrationLibrary:
        """Return a new library with ``func`` applied to each recording (e.g. preprocessing)."""
        if not callable(func):
            raise TypeError(f"func: expected a callable, got {type(func).__name__}")
        return DemonstrationLibrary([func(d) for d in self._demos], self._param_names)

    # ---------------------------------------------------------------- table
    def to_table(
        self,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray]:
        """All recordings as one estimator table (see :mod:`asm.table`).

        Returns
        -------
        X : ndarray of shape (n_samples, n_params + 1)
            Task parameters (columns in :attr:`param_names`), then progress ``s``.
        y : ndarray of shape (n_samples, n_channels)
            The wrench.
        groups : ndarray of shape (n_samples,)
            The first task parameter of each row (e.g. the depth), for
            ``LeaveOneGroupOut``; the recording index (int) when there are no parameters.
        """
        for i, d in enumerate(self._demos):
            if d.wrench is None:
                raise ValueError(f"to_table: demos[{i}] has no wrench (sensor channels)")
        params = [d.param_vector(self._param_names) for d in self._demos]
        X, y = stack_table(params, [d.progress for d in self._demos], [d.wrench for d in self])
        if self._param_names:
            groups = X[:, 0].copy()
        else:
            groups = np.repeat(np.arange(len(self)), [d.n_samples for d in self._demos])
        return X, y, groups

    @classmethod
    def from_table(
        cls,
        X: ArrayLike,
        y: ArrayLike,
        param_names: Sequence[str],
        durations: float | ArrayLike | None = None,
        *,
        channel_names: Sequence[str] | None = None,
        param_units: Mapping[str, str] | None = None,
    ) -> DemonstrationLibrary:
        """Rebuild from a table; see :func:`asm.data._library_table.library_from_table`."""
        return library_from_table(
            cls, X, y, param_names, durations, channel_names=channel_names, param_units=param_units
        )

    # ---------------------------------------------------------------- persistence
    def _get_state(self) -> tuple[dict[str, NDArray], dict[str, Any]]:
        return _state.library_state(self)

    @classmethod
    def _from_state(cls, arrays: dict[str, NDArray], meta: dict[str, Any]) -> DemonstrationLibrary:
        return _state.library_from_state(cls, Demonstration, arrays, meta)

    from_rosbags = classmethod(library_from_rosbags)

    # ---------------------------------------------------------------- other tools' formats
    from_lerobot = classmethod(library_from_lerobot)

    from_robomimic = classmethod(library_from_robomimic)

    from_mat = classmethod(library_from_mat)

    # ---------------------------------------------------------------- CSV
    from_csv = classmethod(library_from_csv)

    to_csv = library_to_csv

    # ---------------------------------------------------------------- trials and frames
    # (asm.preprocessing, which builds this class through asm._recording_types, is imported
    # when a step is first called)
    @classmethod
    def from_log(
        cls, logs: Any, *, param_names: Sequence[str] | None = None, **kwargs: Any
    ) -> DemonstrationLibrary:
        """Cut long recordings into trials; see :func:`asm.preprocessing.library_from_log`."""
        from asm.preprocessing._trials import library_from_log

        return library_from_log(logs, param_names=param_names, **kwargs)

    @property
    def wrench_frame(self) -> str:
        """Frame of the wrench of every recording, the frame of :meth:`to_table`'s ``y``.

        ``"sensor"``, ``"tool"`` or ``"base"`` (:func:`asm.preprocessing.wrench_frame`);
        a library mixing frames raises ``ValueError``.
        """
        from asm.preprocessing._frames import wrench_frame

        return wrench_frame(self)

    # ---------------------------------------------------------------- plotting
    def plot(self, *, x: str = "s", fig: Any = None, **kw: Any) -> Any:
        """Figure of all recordings' motion and wrench, one colour per recording.

        Parameters
        ----------
        x : {"t", "s"}, default="s"
            Horizontal axis: time in seconds or progress.
        fig : matplotlib.figure.Figure, optional
            Figure to draw into; a new Agg-safe figure otherwise.
        **kw
            Passed to :meth:`matplotlib.axes.Axes.plot`.

        Returns
        -------
        matplotlib.figure.Figure
        """
        labels = []
        for i, d in enumerate(self._demos):
            if self._param_names:
                n = self._param_names[0]
                u = self._units.get(n, "")
                labels.append(f"{n}={d.params[n]:.4g}{(' ' + u) if u else ''}")
            else:
                labels.append(f"recording {i}")
        return plot_demos(list(self._demos), x=x, fig=fig, labels=labels, **kw)


# --------------------------------------------------------------------------- construction


def _check_demos(demos: Iterable[Demonstration]) -> list[Demonstration]:
    """Return the recordings of a new library as a list: at least one, of one kind and width."""
    if isinstance(demos, Demonstration):
        raise ValueError("demos: expected a sequence of Demonstration, got a single one")
    if isinstance(demos, str | bytes) or not isinstance(demos, Iterable):
        raise TypeError(f"demos: expected a sequence of Demonstration, got {type(demos).__name__}")
    demos = list(demos)
    if not demos:
        raise ValueError("demos: expected at least one Demonstration, got none")
    for i, d in enumerate(demos):
        if not isinstance(d, Demonstration):
            raise ValueError(f"demos[{i}]: expected a Demonstration, got {type(d).__name__}")
    first = demos[0]
    for i, d in enumerate(demos[1:], start=1):
        if d.kind != first.kind:
            raise ValueError(f"demos[{i}]: kind {d.kind!r} differs from {first.kind!r}")
        if d.motion.shape[1] != first.motion.shape[1]:
            raise ValueError(
                f"demos[{i}]: motion has {d.motion.shape[1]} columns, "
                f"demos[0] has {first.motion.shape[1]}"
            )
        if d.channel_names != first.channel_names:
            raise ValueError(
                f"demos[{i}]: channels {d.channel_names} differ from {first.channel_names}"
            )
    return demos


def _param_names(demos: Sequence[Demonstration], param_names: Sequence[str] | None) -> list[str]:
    """Return a library's task parameters: ``param_names`` checked, or those all share."""
    if param_names is None:
        shared = set(demos[0].params)
        for d in demos[1:]:
            shared &= set(d.params)
        names = sorted(shared)
    else:
        if isinstance(param_names, str):
            raise ValueError("param_names: expected a sequence of names, got one string")
        if not isinstance(param_names, Iterable):
            raise TypeError(
                f"param_names: expected a sequence of names, got {type(param_names).__name__}"
            )
        names = list(param_names)
        if not all(isinstance(n, str) for n in names):
            raise TypeError(f"param_names: expected names (strings), got {names!r}")
        if len(set(names)) != len(names):
            raise ValueError(f"param_names: names must be unique, got {names}")
        for i, d in enumerate(demos):
            missing = [n for n in names if n not in d.params]
            if missing:
                raise ValueError(f"param_names: demos[{i}] lacks task parameter(s) {missing}")
    return names


def _merged_units(demos: Sequence[Demonstration]) -> dict[str, str]:
    """Return the units of the task parameters of all recordings; a disagreement raises."""
    units: dict[str, str] = {}
    for i, d in enumerate(demos):
        for k, u in d.param_units.items():
            if k in units and units[k] != u:
                raise ValueError(
                    f"demos[{i}]: unit {u!r} of {k!r} differs from {units[k]!r} elsewhere"
                )
            units[k] = u
    return units
