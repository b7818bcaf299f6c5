"""Suite-wide settings: MuJoCo's warnings log goes into a temporary folder, not the checkout.

The fault-injection tests poison simulations on purpose, and MuJoCo appends each warning
(``Nan, Inf or huge value in QPOS ...``) to ``MUJOCO_LOG.TXT`` in the current folder; every
test process writes it into its session's temporary folder instead (the ``asm`` command
writes it into the run's output folder, :func:`sim.cli.run.log_mujoco_into`).
"""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session", autouse=True)
def _mujoco_log_in_a_temporary_folder(tmp_path_factory):
    try:
        import mujoco

        cfg = mujoco.MjLogConfig.get()
    except (ImportError, AttributeError):
        yield
        return
    before = (cfg.logfile, cfg.logto_file)
    cfg.logfile = str(tmp_path_factory.mktemp("mujoco_log") / "MUJOCO_LOG.TXT")
    cfg.set()
    yield
    cfg = mujoco.MjLogConfig.get()
    cfg.logfile, cfg.logto_file = before
    cfg.set()
