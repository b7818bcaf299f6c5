"""Recordings and preprocessing: ours vs the plain numpy/scipy call doing the same work.

Run: ``python tests/benchmarks/bench_data.py`` (or via ``run_all.py``). Medians over repeated
runs, ours and the peer alternating in one process.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
from _common import median_time, print_rows
from scipy import ndimage, signal
from scipy.spatial.transform import Rotation, Slerp

from asm.data import Demonstration
from asm.preprocessing import lowpass, moving_average, resample


def _median_time(fn, repeat: int) -> float:
    return median_time(fn, 1, repeat, warm_up=True)


def _row(name, ours, peer, goal):
    return {
        "benchmark": name,
        "ours": ours * 1e3,
        "peer": peer * 1e3,
        "unit": "ms",
        "ratio": ours / peer,
        "goal": goal,
    }


def _cartesian(T: int, seed: int = 0) -> Demonstration:
    rng = np.random.default_rng(seed)
    t = np.arange(T) / 1000.0
    omega = np.array([0.3, -0.5, 0.8])
    half = 0.5 * np.linalg.norm(omega) * t
    quat = np.column_stack([np.cos(half), np.sin(half)[:, None] * omega / np.linalg.norm(omega)])
    pose = np.hstack([rng.normal(size=(T, 3)).cumsum(axis=0) * 1e-4, quat])
    return Demonstration(t, pose, rng.normal(size=(T, 6)), kind="cartesian")


def run(quick: bool = False) -> list[dict]:
    repeat = 2 if quick else 25  # quick: a smoke run (run_all.py --quick)
    rows = []
    T = 10_000  # 10 s at 1 kHz
    d = _cartesian(T)
    w = np.asarray(d.wrench)

    # 30 ms centred moving average of 6 channels (Girgin and Ugur §III-B)
    ours = _median_time(lambda: moving_average(w, 0.030, dt=1e-3), repeat)
    peer = _median_time(
        lambda: ndimage.uniform_filter1d(w, size=31, axis=0, mode="nearest"), repeat
    )
    rows.append(_row("moving_average 30 ms, 10k x 6", ours, peer, "<= 3x uniform_filter1d"))

    # zero-phase Butterworth on a recording vs the bare scipy call
    sos = signal.butter(2, 20.0, fs=1000.0, output="sos")
    ours = _median_time(lambda: lowpass(d, 20.0), repeat)
    peer = _median_time(lambda: signal.sosfiltfilt(sos, w, axis=0), repeat)
    rows.append(_row("lowpass 20 Hz on a recording, 10k x 6", ours, peer, "<= 1.5x sosfiltfilt"))

    # resampling a Cartesian recording: slerp for the quaternions, linear for the rest
    t_new = np.linspace(0.0, d.t[-1], 4000)
    q_xyzw = np.asarray(d.quaternions)[:, [1, 2, 3, 0]]

    def peer_resample():
        Slerp(d.t, Rotation.from_quat(q_xyzw))(t_new).as_quat()
        for block in (np.asarray(d.positions), w):
            np.column_stack([np.interp(t_new, d.t, c) for c in block.T])

    ours = _median_time(lambda: resample(d, t=t_new), repeat)
    peer = _median_time(peer_resample, repeat)
    rows.append(_row("resample cartesian 10k -> 4k", ours, peer, "<= 2x scipy Slerp + interp"))

    # reading a recording from CSV vs numpy's parser on the same file
    with tempfile.TemporaryDirectory() as tmp:
        path = d.to_csv(Path(tmp) / "rec.csv")
        few = max(1 if quick else 3, repeat // 5)
        ours = _median_time(lambda: Demonstration.from_csv(path), few)
        peer = _median_time(lambda: np.loadtxt(path, delimiter=",", skiprows=2), few)
    rows.append(_row("from_csv 10k rows x 14 columns", ours, peer, "<= 2x np.loadtxt"))
    return rows


if __name__ == "__main__":
    print_rows(run(quick="--quick" in sys.argv))
