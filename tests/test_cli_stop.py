"""Runs that do not trample each other, stop cleanly, and write their files whole.

- two runs started at once into one ``--out`` claim different folders (``sim.cli.run``);
- SIGTERM unwinds like Ctrl-C: exit 143, joblib's worker processes gone, no manifest, no lock,
  the files already written named as incomplete (``sim.cli.stop``);
- Ctrl-C names the files written so far;
- a table or a figure whose writing fails leaves the file already there as it was
  (``asm.atomic``).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from datetime import UTC, datetime
from pathlib import Path

import pytest

from sim.cli import main
from sim.cli.run import LOCK, MANIFEST, output_dir, release
from sim.demos import pipeline

ROOT = Path(__file__).resolve().parents[1]

# a stand-in `asm demo` in a subprocess: writes a table, then waits (or starts joblib workers)
_FAKE_DEMO = textwrap.dedent(
    """
    import os, sys, time
    from pathlib import Path
    from sim.demos import pipeline
    from sim.cli import main

    def run(out, **kwargs):
        (out / "demo_cv.csv").write_text("model\\nlwr\\n")
        if os.environ.get("FAKE_WORKERS"):
            from joblib import Parallel, delayed
            from tests_fake import sleeper
            Parallel(n_jobs=2)(delayed(sleeper)(os.environ["FAKE_WORKERS"], k) for k in range(4))
        else:
            time.sleep(float(os.environ.get("FAKE_SLEEP", "0")))
        return [{"method": "lwr", "force_rmse_N": 0.5}]

    pipeline.run = run
    sys.exit(main(sys.argv[1:]))
    """
)
_SLEEPER = textwrap.dedent(
    """
    import os, time
    from pathlib import Path

    def sleeper(folder, k):
        Path(folder, f"{os.getpid()}.pid").write_text("")
        time.sleep(120)
    """
)


def _fake_demo(tmp_path: Path, args: list[str], **env: str) -> subprocess.Popen:
    (tmp_path / "tests_fake.py").write_text(_SLEEPER)
    script = tmp_path / "fake_demo.py"
    script.write_text(_FAKE_DEMO)
    path = os.pathsep.join([str(tmp_path), str(ROOT), os.environ.get("PYTHONPATH", "")])
    return subprocess.Popen(
        [sys.executable, str(script), "demo", "--quiet", *args],
        env={**os.environ, "PYTHONPATH": path, **env},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie (dead, not yet reaped by its parent) counts as gone
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


# ----------------------------------------------------------------- claiming a folder


@pytest.mark.slow
def test_runs_started_at_once_claim_different_folders(tmp_path):
    out = tmp_path / "same"
    procs = [_fake_demo(tmp_path, ["--out", str(out)], FAKE_SLEEP="1.5") for _ in range(4)]
    codes = [p.wait(timeout=120) for p in procs]
    assert codes == [0, 0, 0, 0], [p.stderr.read() for p in procs]
    manifests = sorted(out.rglob(MANIFEST))
    assert len(manifests) == 4  # every run kept its own manifest
    docs = [json.loads(m.read_text()) for m in manifests]
    assert all(d["files"] == ["demo_cv.csv"] for d in docs)  # none lists another run's files
    folders = {d["out"] for d in docs}
    assert len(folders) == 4 and str(out) in folders
    assert all(Path(f).parent == out for f in folders - {str(out)})  # the others: run-* subfolders
    assert not list(out.rglob(LOCK))  # every claim released


def test_a_claimed_folder_sends_the_next_run_to_a_subfolder(tmp_path):
    started = datetime.now(UTC)
    first = output_dir(str(tmp_path), started)
    assert first == tmp_path and (tmp_path / LOCK).read_text().strip() == str(os.getpid())
    second = output_dir(str(tmp_path), started)  # no manifest yet, but claimed
    assert second.parent == tmp_path and second.name.startswith("run-")
    third = output_dir(str(tmp_path), started)
    assert third.name == second.name + "-2"
    for folder in (first, second, third):
        release(folder)
        assert not (folder / LOCK).exists()
    assert output_dir(str(tmp_path), started) == tmp_path  # free again
    release(tmp_path)


def test_a_lock_of_another_process_is_not_removed(tmp_path):
    (tmp_path / LOCK).write_text("1\n")
    release(tmp_path)
    assert (tmp_path / LOCK).exists()


def test_a_failed_run_releases_its_folder(monkeypatch, tmp_path, capsys):
    def failing(out, **kwargs):
        (out / "demo_cv.csv").write_text("model\n")
        raise RuntimeError("simulated fault")

    monkeypatch.setattr(pipeline, "run", failing)
    assert main(["demo", "--out", str(tmp_path)]) == 2
    assert not (tmp_path / LOCK).exists() and not (tmp_path / MANIFEST).exists()
    assert "demo_cv.csv" in capsys.readouterr().err


# ----------------------------------------------------------------- stopping


def test_ctrl_c_names_the_files_written_so_far(monkeypatch, tmp_path, capsys):
    def interrupted(out, **kwargs):
        (out / "demo_cv.csv").write_text("model\n")
        raise KeyboardInterrupt

    monkeypatch.setattr(pipeline, "run", interrupted)
    assert main(["demo", "--out", str(tmp_path)]) == 130
    err = capsys.readouterr().err
    assert "asm demo: interrupted" in err
    assert f"{tmp_path / 'demo_cv.csv'}; these results are incomplete" in err
    assert not (tmp_path / MANIFEST).exists() and not (tmp_path / LOCK).exists()


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_sigterm_stops_the_workers_and_names_the_incomplete_files(tmp_path):
    pids = tmp_path / "pids"
    pids.mkdir()
    out = tmp_path / "out"
    proc = _fake_demo(tmp_path, ["--out", str(out)], FAKE_WORKERS=str(pids))
    deadline = time.monotonic() + 90
    while len(list(pids.glob("*.pid"))) < 2:  # both workers are sleeping in a task
        assert proc.poll() is None, proc.stderr.read()
        assert time.monotonic() < deadline, "the workers did not start"
        time.sleep(0.1)
    workers = [int(p.stem) for p in pids.glob("*.pid")]
    assert all(_alive(w) for w in workers)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 143
    err = proc.stderr.read()
    assert "asm demo: terminated (SIGTERM)" in err
    assert f"{out / 'demo_cv.csv'}; these results are incomplete" in err
    assert not (out / MANIFEST).exists() and not (out / LOCK).exists()
    deadline = time.monotonic() + 20
    while any(_alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not [w for w in workers if _alive(w)], "joblib workers still running after SIGTERM"


# ----------------------------------------------------------------- files written whole


def test_a_failed_table_write_leaves_the_former_table(tmp_path, monkeypatch):
    import csv

    from sim.insertion.summary import write_table

    stem = tmp_path / "insertion_results"
    write_table([{"depth_cm": 13, "rmse_N": 0.46}], stem)
    good = stem.with_suffix(".csv").read_text()

    class Full(csv.DictWriter):
        def writerow(self, row):
            super().writerow(row)
            raise OSError(28, "No space left on device")

    monkeypatch.setattr(csv, "DictWriter", Full)
    with pytest.raises(OSError, match="No space"):
        write_table([{"depth_cm": 13, "rmse_N": 9.99}, {"depth_cm": 15, "rmse_N": 1.0}], stem)
    assert stem.with_suffix(".csv").read_text() == good
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "insertion_results.csv",
        "insertion_results.md",
    ]  # no temporary file left


def test_a_failed_figure_write_leaves_the_former_figure(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sim.insertion.figures import save_figure

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    path = save_figure(fig, tmp_path / "fig.png")
    good = path.read_bytes()
    assert good[:8] == b"\x89PNG\r\n\x1a\n"

    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])

    def broken(*args, **kwargs):
        raise KeyboardInterrupt  # Ctrl-C while the image is being encoded

    ax.draw = broken
    with pytest.raises(KeyboardInterrupt):
        save_figure(fig, path)
    assert path.read_bytes() == good
    assert [p.name for p in tmp_path.iterdir()] == ["fig.png"]
