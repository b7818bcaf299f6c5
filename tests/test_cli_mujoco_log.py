"""MuJoCo's warnings log lands in the run's folder, never the current one (issue 23)."""

from __future__ import annotations

import json

import mujoco
import pytest

from sim import cli

_XML = "<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>"


def _warn() -> None:
    """Make MuJoCo warn once (a NaN position), as a diverging simulation does."""
    m = mujoco.MjModel.from_xml_string(_XML)
    d = mujoco.MjData(m)
    d.qpos[0] = float("nan")
    mujoco.mj_step(m, d)


@pytest.fixture
def warning_run(monkeypatch):
    from sim.insertion import experiment as insertion

    def fake(**kwargs):
        _warn()
        return []

    monkeypatch.setattr(insertion, "run_insertion_experiment", fake)


def test_the_log_goes_into_the_run_folder(tmp_path, monkeypatch, warning_run):
    here, out = tmp_path / "cwd", tmp_path / "out"
    here.mkdir()
    monkeypatch.chdir(here)
    before = mujoco.MjLogConfig.get().logfile
    assert cli.main(["insertion", "--out", str(out), "--quiet"]) == 0
    assert not (here / "MUJOCO_LOG.TXT").exists()
    assert "Nan, Inf or huge value in QPOS" in (out / "MUJOCO_LOG.TXT").read_text()
    assert "MUJOCO_LOG.TXT" in json.loads((out / "manifest.json").read_text())["files"]
    assert mujoco.MjLogConfig.get().logfile == before  # put back after the command


def _warn_in_a_worker(k: int) -> int:
    _warn()
    return k


def test_worker_processes_log_into_the_run_folder_too(tmp_path, monkeypatch):
    from joblib import Parallel, delayed

    from sim.insertion import experiment as insertion

    def fake(**kwargs):
        done = Parallel(n_jobs=2)(delayed(_warn_in_a_worker)(k) for k in range(4))
        assert done == [0, 1, 2, 3]
        return []

    monkeypatch.setattr(insertion, "run_insertion_experiment", fake)
    here, out = tmp_path / "cwd", tmp_path / "out"
    here.mkdir()
    monkeypatch.chdir(here)
    assert cli.main(["insertion", "--out", str(out), "--jobs", "2", "--quiet"]) == 0
    assert not (here / "MUJOCO_LOG.TXT").exists()
    assert (out / "MUJOCO_LOG.TXT").read_text().count("Nan, Inf or huge value in QPOS") == 4


def test_the_log_is_ignored_by_git():
    from pathlib import Path

    lines = (Path(__file__).resolve().parents[1] / ".gitignore").read_text().splitlines()
    assert "MUJOCO_LOG.TXT" in lines


def _logging_of_this_worker() -> tuple[str, bool]:
    cfg = mujoco.MjLogConfig.get()
    return cfg.logfile, bool(cfg.logto_file)


def test_dask_workers_log_into_the_run_folder_and_are_put_back(tmp_path, monkeypatch):
    """``--dask-scheduler``: the cluster's workers log into the run's folder, not their own.

    A ``LocalCluster``'s worker processes run in the folder the command was started in, where
    MuJoCo's default put ``MUJOCO_LOG.TXT`` before ``sim.cli.dask_log``; after the command
    they log as before it (a second command's warnings do not reach the first's folder).
    """
    distributed = pytest.importorskip("distributed")
    from joblib import Parallel, delayed

    from sim.insertion import experiment as insertion

    def fake(**kwargs):
        assert Parallel(n_jobs=-1)(delayed(_warn_in_a_worker)(k) for k in range(4)) == [0, 1, 2, 3]
        return []

    monkeypatch.setattr(insertion, "run_insertion_experiment", fake)
    here = tmp_path / "cwd"
    here.mkdir()
    monkeypatch.chdir(here)
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    with cluster, distributed.Client(cluster, set_as_default=False) as probe:
        before = probe.run(_logging_of_this_worker)
        for out in (tmp_path / "out", tmp_path / "out2"):
            argv = ["insertion", "--out", str(out), "--jobs", "-1", "--quiet"]
            assert cli.main([*argv, "--dask-scheduler", cluster.scheduler_address]) == 0
            assert (out / "MUJOCO_LOG.TXT").read_text().count("in QPOS") == 4
            manifest = json.loads((out / "manifest.json").read_text())
            assert "MUJOCO_LOG.TXT" in manifest["files"]
            assert probe.run(_logging_of_this_worker) == before
    assert not (here / "MUJOCO_LOG.TXT").exists()
