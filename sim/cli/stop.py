"""Stopping a command cleanly: SIGTERM handled the way Ctrl-C is, worker processes shut down.

Python ends a process on SIGTERM at once, without unwinding: joblib's worker processes
(loky) and their resource trackers are left running, and the run's claim on its folder stays.
:func:`stop_on_signals` turns SIGTERM into :class:`Terminated`, a :class:`KeyboardInterrupt`,
raised in the main thread, so that a terminated run unwinds exactly like an interrupted one:
joblib aborts its pool, the incomplete result files are named, the folder is released, and
the command exits 143 (128 + 15; 130 for Ctrl-C). :func:`stop_workers` then shuts down
joblib's reusable process pool if one is still up.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Iterator

__all__ = ["Terminated", "exit_code", "stop_on_signals", "stop_workers"]


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like Ctrl-C's :class:`KeyboardInterrupt`."""


def exit_code(exc: KeyboardInterrupt) -> int:
    """Return the shell's exit code for a run stopped by ``exc``: 143 (SIGTERM) or 130."""
    return 128 + (signal.SIGTERM if isinstance(exc, Terminated) else signal.SIGINT)


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated(signal.Signals(signum).name)


@contextlib.contextmanager
def stop_on_signals() -> Iterator[None]:
    """Raise :class:`Terminated` on SIGTERM while the block runs (main thread only).

    Outside the main thread (where Python cannot install handlers) the block runs as it is.
    The previous handler is restored afterwards.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def stop_workers() -> None:
    """Shut down joblib's reusable process pool, killing its workers, if one was started."""
    loky = sys.modules.get("joblib.externals.loky")
    if loky is None:  # no process pool was ever asked for
        return
    with contextlib.suppress(Exception):
        # reuse=True returns the running pool; if none runs, this starts an idle one with no
        # worker yet (loky spawns workers on submission), which the shutdown then ends
        loky.get_reusable_executor(reuse=True).shutdown(wait=True, kill_workers=True)
