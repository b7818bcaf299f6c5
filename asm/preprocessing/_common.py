"""What every preprocessing step shares: the library loop, the history record, checks."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from asm._recording_types import LibraryBase, RecordingBase

if TYPE_CHECKING:
    from typing import TypeAlias

    from asm.data import Demonstration, DemonstrationLibrary

    Demo: TypeAlias = Demonstration | DemonstrationLibrary


def _over_library(demo: Any, func: Callable[[Demonstration], Demonstration]) -> Any:
    if isinstance(demo, LibraryBase):
        return demo.map(func)
    if not isinstance(demo, RecordingBase):
        raise ValueError(
            f"demo: expected a Demonstration or DemonstrationLibrary, got {type(demo).__name__}"
        )
    return func(demo)


def _history(demo: Demonstration, record: dict[str, Any]) -> dict[str, Any]:
    meta = demo.metadata
    steps = meta.get("preprocessing")
    steps = list(steps) if isinstance(steps, list) else []
    steps.append(record)
    meta["preprocessing"] = steps
    return meta


def _need_wrench(demo: Demonstration, what: str) -> NDArray[np.float64]:
    if demo.wrench is None:
        raise ValueError(f"demo: {what} needs a wrench, this recording has none")
    return np.asarray(demo.wrench)


def _interp_rows(t: NDArray, a: NDArray, t_new: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Interval index and fraction of each new time; linear interpolation of ``a``'s rows."""
    idx = np.clip(np.searchsorted(t, t_new, side="right") - 1, 0, t.shape[0] - 2)
    u = (t_new - t[idx]) / (t[idx + 1] - t[idx])
    u = np.clip(u, 0.0, 1.0)  # t_new is checked to lie in [t[0], t[-1]]; guards rounding only
    out = (1.0 - u)[:, None] * a[idx] + u[:, None] * a[idx + 1]
    return idx, u, out
