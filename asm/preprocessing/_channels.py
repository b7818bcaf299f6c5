"""Choosing wrench channels by name or index (``Tx, Ty, Tz`` and ``Mx, My, Mz`` alike)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from asm.preprocessing._common import _history, _need_wrench, _over_library

if TYPE_CHECKING:
    from asm.data import Demonstration
    from asm.preprocessing._common import Demo

# moment names of Girgin and Ugur (Tx, Ty, Tz) and of this package (Mx, My, Mz) are interchangeable
_ALIASES = {"Tx": "Mx", "Ty": "My", "Tz": "Mz", "Mx": "Tx", "My": "Ty", "Mz": "Tz"}


def _resolve_channels(d: Demonstration, names: Any, arg: str) -> list[int]:
    if isinstance(names, (str, int, np.integer)):
        names = [names]
    try:
        names = list(names)
    except TypeError as exc:
        raise TypeError(
            f"{arg}: expected a channel name or index, or a sequence of them, got {names!r}"
        ) from exc
    if not names:
        raise ValueError(f"{arg}: expected at least one channel")
    chans = list(d.channel_names)
    out = []
    for n in names:
        if isinstance(n, (bool, np.bool_)):
            raise ValueError(f"{arg}: expected channel names or indices, got {n!r}")
        if isinstance(n, (int, np.integer)):
            if not 0 <= int(n) < len(chans):
                raise ValueError(f"{arg}: channel index {n} outside 0..{len(chans) - 1}")
            out.append(int(n))
        elif isinstance(n, str):
            if n in chans:
                out.append(chans.index(n))
            elif _ALIASES.get(n) in chans:
                out.append(chans.index(_ALIASES[n]))
            else:
                raise ValueError(f"{arg}: no channel {n!r}; the recording has {chans}")
        else:
            raise ValueError(f"{arg}: expected channel names or indices, got {n!r}")
    if len(set(out)) != len(out):
        raise ValueError(f"{arg}: a channel is named twice in {names}")
    return out


def select_channels(demo: Demo, names: Sequence[str | int] | str | int) -> Demo:
    """Keep only the named wrench channels, in the order given.

    Parameters
    ----------
    demo : Demonstration or DemonstrationLibrary
    names : str, int or sequence of them
        Channel names (``Tx, Ty, Tz`` and ``Mx, My, Mz`` are accepted for each other) or
        column indices.

    Returns
    -------
    Demonstration or DemonstrationLibrary

    Examples
    --------
    >>> import numpy as np
    >>> from asm.data import Demonstration
    >>> t = np.linspace(0.0, 2.0, 201)  # 100 Hz
    >>> fz = np.where((t > 0.5) & (t < 1.5), 10.0, 0.0)  # one 1 s contact of 10 N
    >>> W = np.column_stack([np.zeros((201, 2)), fz, np.zeros((201, 3))])
    >>> demo = Demonstration(t, np.zeros((201, 1)), W)
    >>> from asm.preprocessing import select_channels
    >>> select_channels(demo, ["Fz", "Fx"]).channel_names
    ('Fz', 'Fx')
    """

    def one(d: Demonstration) -> Demonstration:
        w = _need_wrench(d, "select_channels")
        keep = _resolve_channels(d, names, "names")
        kept = [d.channel_names[i] for i in keep]
        return d.replace(
            wrench=w[:, keep],
            channel_names=kept,
            metadata=_history(d, {"op": "select_channels", "channels": kept}),
        )

    return _over_library(demo, one)


def drop_channels(demo: Demo, names: Sequence[str | int] | str | int) -> Demo:
    """Remove the named wrench channels (Girgin and Ugur, §III-C, drop Fz, Tx and Ty).

    Parameters
    ----------
    demo : Demonstration or DemonstrationLibrary
    names : str, int or sequence of them
        As in :func:`select_channels`. Dropping every channel is an error.

    Returns
    -------
    Demonstration or DemonstrationLibrary

    References
    ----------
    Girgin and Ugur, §III-C: F_z and the torques T_x, T_y are neglected for the pushing task.

    Examples
    --------
    >>> import numpy as np
    >>> from asm.data import Demonstration
    >>> t = np.linspace(0.0, 2.0, 201)  # 100 Hz
    >>> fz = np.where((t > 0.5) & (t < 1.5), 10.0, 0.0)  # one 1 s contact of 10 N
    >>> W = np.column_stack([np.zeros((201, 2)), fz, np.zeros((201, 3))])
    >>> demo = Demonstration(t, np.zeros((201, 1)), W)
    >>> from asm.preprocessing import drop_channels
    >>> drop_channels(demo, ["Fz", "Mx", "My"]).channel_names
    ('Fx', 'Fy', 'Mz')
    """

    def one(d: Demonstration) -> Demonstration:
        w = _need_wrench(d, "drop_channels")
        drop = set(_resolve_channels(d, names, "names"))
        keep = [i for i in range(d.n_channels) if i not in drop]
        if not keep:
            raise ValueError("names: dropping every channel would leave no wrench")
        kept = [d.channel_names[i] for i in keep]
        dropped = [d.channel_names[i] for i in sorted(drop)]
        return d.replace(
            wrench=w[:, keep],
            channel_names=kept,
            metadata=_history(d, {"op": "drop_channels", "dropped": dropped}),
        )

    return _over_library(demo, one)
