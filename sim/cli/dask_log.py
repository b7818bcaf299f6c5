"""MuJoCo's warnings log on the workers of a Dask cluster: where the command's process writes it.

MuJoCo appends its warnings to ``MUJOCO_LOG.TXT`` in the current folder of the process that
simulates. A command run with ``--dask-scheduler`` simulates on the cluster's workers, which
joblib's loky initializer (:func:`sim.cli.run.workers_log_like_this_process`) never reaches:
without this module they left ``MUJOCO_LOG.TXT`` in their own current folder (for a
``LocalCluster``, the folder the command was started in). :class:`MujocoLogPlugin` is a Dask
worker plugin that points each worker's MuJoCo log at the run's file; registered by
:func:`sim.cli.run.log_mujoco_into` while joblib's active backend is Dask, it reaches the
workers running then and those that join later, and unregistering it (at the end of the
command, :func:`sim.cli.run.mujoco_log_restored`) puts each worker's former settings back.

A worker on another machine, where the run's folder does not exist, logs to its console only
(the Dask worker's log), never into its current folder. This module imports
``dask.distributed``; it is imported only when the backend is Dask.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from distributed import Client, WorkerPlugin

__all__ = ["PLUGIN_NAME", "MujocoLogPlugin", "forget", "register"]

#: name of the worker plugin (one per cluster: a later command's replaces an earlier one's)
PLUGIN_NAME = "asm-mujoco-log"


def _set_log(logfile: str | None) -> tuple[str, bool]:
    """Point this process's MuJoCo log at ``logfile`` (None: the console only).

    Returns the settings before (``logfile``, ``logto_file``).
    """
    import mujoco

    cfg = mujoco.MjLogConfig.get()
    before = (cfg.logfile, bool(cfg.logto_file))
    if logfile is None:
        cfg.logto_file = False
    else:
        cfg.logfile, cfg.logto_file = logfile, True
    cfg.set()
    return before


class MujocoLogPlugin(WorkerPlugin):
    """Dask worker plugin: MuJoCo's log into ``logfile`` on each worker.

    Parameters
    ----------
    logfile : str or None
        Absolute path of the run's ``MUJOCO_LOG.TXT``; ``None`` for the console only (a
        command without an output folder, ``asm cv``). A worker where the file's folder does
        not exist (another machine) logs to the console only.
    """

    def __init__(self, logfile: str | None) -> None:
        self.logfile = logfile
        self._before: tuple[str, bool] | None = None

    def setup(self, worker: Any) -> None:
        """Point the worker's MuJoCo log at the run's file, keeping the former settings."""
        where = self.logfile
        if where is not None and not Path(where).parent.is_dir():
            where = None
        self._before = _set_log(where)

    def teardown(self, worker: Any) -> None:
        """Put the worker's former MuJoCo log settings back."""
        if self._before is None:
            return
        import mujoco

        cfg = mujoco.MjLogConfig.get()
        cfg.logfile, cfg.logto_file = self._before
        cfg.set()
        self._before = None


def register(client: Client, logfile: str | None) -> None:
    """Send every worker of ``client``'s cluster, now and later, MuJoCo's log to ``logfile``."""
    client.register_plugin(MujocoLogPlugin(logfile), name=PLUGIN_NAME)


def forget(client: Client, address: str) -> None:
    """Unregister the plugin: the workers' former MuJoCo log settings come back.

    The command line closes its client before the command's end is handled, so a closed
    ``client`` is replaced by a short-lived one to the same scheduler (``address``).
    """
    if client.status == "running":
        client.unregister_worker_plugin(PLUGIN_NAME)
        return
    with Client(address, timeout=10, set_as_default=False) as again:
        again.unregister_worker_plugin(PLUGIN_NAME)
