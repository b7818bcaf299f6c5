"""One run of an ``asm`` command: its output folder, its ``manifest.json``, its report.

Every command that writes an output folder (``demo``, ``dmp-demo``, ``insertion``, ``pushing``,
``reproduce``, ``sensitivity``) writes ``manifest.json`` into it when it succeeds::

    {"manifest_version": 1, "command": "demo", "argv": ["demo", "--out", "asm_output"],
     "command_line": "asm demo --out asm_output", "asm_version": "0.1.0", "seed": 0,
     "started_utc": "2026-12-17T04:00:00+00:00", "duration_s": 17.2,
     "files": ["demo_cv.csv", ...]}

``files`` are the files the run wrote, relative to the folder (the manifest itself not
included). A folder that already holds another run's ``manifest.json``, or that a running run
has claimed (``.asm_run.lock``), is never written over: the new run goes into a subfolder of
its own, ``run-YYYYmmdd-HHMMSS`` (UTC; a suffix ``-2``, ``-3``, ... if that exists too), and
says so on stderr. A folder without either (new, or with other files) is written into
directly.

Claiming is atomic, so two runs started at once into one ``--out`` never share a folder: a
run claims its folder by creating ``.asm_run.lock`` with ``O_CREAT | O_EXCL`` (one of the two
creations fails), and a subfolder by ``mkdir`` (likewise). The lock holds the run's process id;
it is removed when the run ends, however it ends, except when the process is killed outright
(SIGKILL): then the folder stays claimed, and later runs go into subfolders, until the lock is
deleted by hand. The manifest is written whole (:func:`asm.atomic.write_text`).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import shlex
import sys
import time
from collections.abc import Iterator
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from sim.cli.options import CLIError

__all__ = [
    "LOCK",
    "MANIFEST",
    "MANIFEST_VERSION",
    "MUJOCO_LOG",
    "Run",
    "log_mujoco_into",
    "mujoco_log_restored",
    "output_dir",
    "release",
    "release_all",
    "silenced_stdout",
    "workers_log_like_this_process",
]

#: file name of a run's manifest
MANIFEST = "manifest.json"
#: file name of the claim a running run holds on its folder
LOCK = ".asm_run.lock"
#: version of the manifest's layout (bumped when a field is renamed or removed)
MANIFEST_VERSION = 1


#: file name of MuJoCo's warnings log (written on a simulation warning, e.g. a NaN state)
MUJOCO_LOG = "MUJOCO_LOG.TXT"

_MUJOCO_LOG_BEFORE: list[tuple[str, bool]] = []  # MuJoCo's log settings before a command


def log_mujoco_into(folder: Path | None) -> None:
    """Send MuJoCo's warnings log into ``folder`` (the run's), never the current folder.

    MuJoCo appends its warnings (``Nan, Inf or huge value in QACC ...``) to
    ``MUJOCO_LOG.TXT`` in the current working directory by default; a command writes it
    into its own output folder instead, or, without one (``None``: ``asm cv``), only to
    the console. Worker processes (``--jobs``) started after this call do the same
    (:func:`workers_log_like_this_process`), and so do the workers of a Dask cluster while
    joblib's active backend is Dask (``--dask-scheduler``; :mod:`sim.cli.dask_log`). The
    settings before the first call are put back by :func:`mujoco_log_restored`, the Dask
    workers' too.
    """
    try:
        import mujoco

        cfg = mujoco.MjLogConfig.get()
    except (ImportError, AttributeError):  # no MuJoCo, or one without a log configuration
        return
    if not _MUJOCO_LOG_BEFORE:
        _MUJOCO_LOG_BEFORE.append((cfg.logfile, bool(cfg.logto_file)))
    if folder is None:
        cfg.logto_file = False
    else:
        cfg.logfile, cfg.logto_file = str(Path(folder).resolve() / MUJOCO_LOG), True
    cfg.set()
    os.environ[_LOG_ENV] = "" if folder is None else cfg.logfile  # for the workers to come
    _log_dask_workers(None if folder is None else cfg.logfile)


#: the Dask client (and its scheduler's address) whose workers log where this process does
_DASK_LOGGING: list[tuple[Any, str]] = []


def _log_dask_workers(logfile: str | None) -> None:
    """While joblib's backend is Dask, its workers log into ``logfile`` too (None: console)."""
    from joblib.parallel import get_active_backend

    backend = get_active_backend()[0]
    client = getattr(backend, "client", None)
    if type(backend).__name__ != "DaskDistributedBackend" or client is None:
        return
    import sim.cli.dask_log as cli_dask_log

    cli_dask_log.register(client, logfile)
    if not _DASK_LOGGING:
        _DASK_LOGGING.append((client, client.scheduler.address))


def _dask_workers_restored() -> None:
    """Unregister the Dask workers' log plugin (their former settings come back)."""
    if not _DASK_LOGGING:
        return
    client, address = _DASK_LOGGING.pop()
    import sim.cli.dask_log as cli_dask_log

    try:
        cli_dask_log.forget(client, address)
    except Exception as exc:  # the cluster may be gone; the command is done anyway
        print(
            f"asm: note: MuJoCo's log settings of the Dask workers not put back: {exc}",
            file=sys.stderr,
        )


#: environment variable through which worker processes learn where MuJoCo's log goes
_LOG_ENV = "ASM_MUJOCO_LOG"


def _worker_log(token: int = 0) -> None:
    """Worker initializer: MuJoCo's log where the command's process sends it.

    ``token`` is unused: it differs per command, so that joblib does not reuse workers
    that a former command started (and that log into its folder).
    """
    where = os.environ.get(_LOG_ENV)
    if where is None:
        return
    log_mujoco_into(Path(where).parent if where else None)


@contextlib.contextmanager
def workers_log_like_this_process() -> Iterator[None]:
    """Start joblib's worker processes (loky) with :func:`_worker_log` as initializer.

    Only while joblib's active backend is loky, its default (the workers of a Dask cluster
    get the folder from :func:`log_mujoco_into` through :mod:`sim.cli.dask_log`; another
    backend the caller chose is left alone); the workers read the folder from the environment
    they inherit, so the run's folder may be chosen after this block is entered.
    """
    from joblib import parallel_config
    from joblib.parallel import get_active_backend

    backend = get_active_backend()[0]
    if type(backend).__name__ != "LokyBackend":
        yield
        return
    with parallel_config(backend="loky", initializer=_worker_log, initargs=(time.monotonic_ns(),)):
        yield


@contextlib.contextmanager
def mujoco_log_restored() -> Iterator[None]:
    """Put MuJoCo's log settings back after a command that changed them."""
    try:
        yield
    finally:
        os.environ.pop(_LOG_ENV, None)
        _dask_workers_restored()
        if _MUJOCO_LOG_BEFORE and "mujoco" in sys.modules:
            import mujoco

            cfg = mujoco.MjLogConfig.get()
            cfg.logfile, cfg.logto_file = _MUJOCO_LOG_BEFORE.pop()
            cfg.set()
        _MUJOCO_LOG_BEFORE.clear()


def _writable(out: Path) -> Path:
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".asm_write_test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise CLIError(f"--out: cannot write to {str(out)!r}: {exc.strerror or exc}") from exc
    return out


_CLAIMED: set[Path] = set()  # the folders this process holds


def _claim(out: Path) -> bool:
    """Claim ``out`` for this run (create :data:`LOCK` exclusively); False if it is taken."""
    if (out / MANIFEST).exists():
        return False
    try:
        fd = os.open(out / LOCK, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
    except FileExistsError:
        return False
    except OSError as exc:
        raise CLIError(f"--out: cannot write to {str(out)!r}: {exc.strerror or exc}") from exc
    with os.fdopen(fd, "w") as fh:
        fh.write(f"{os.getpid()}\n")
    if (out / MANIFEST).exists():  # a run that had the folder finished in between
        (out / LOCK).unlink()
        return False
    _CLAIMED.add(out)
    return True


def output_dir(path: str, started: datetime) -> Path:
    """Claim the folder a run writes into: ``path``, or a new subfolder of it.

    Parameters
    ----------
    path : str
        The ``--out`` folder.
    started : datetime
        The run's start (UTC), which names the subfolder when ``path`` holds another run.

    Returns
    -------
    Path
        The folder, claimed by this process (its :data:`LOCK` created); release it with
        :func:`release`.

    Raises
    ------
    CLIError
        If the folder cannot be created or written (naming ``--out``).
    """
    out = _writable(Path(path))
    if _claim(out):
        return out
    stem = out / f"run-{started:%Y%m%d-%H%M%S}"
    sub, k = stem, 1
    while True:
        try:
            sub.mkdir()
        except FileExistsError:
            k += 1
            sub = stem.with_name(f"{stem.name}-{k}")
            continue
        except OSError as exc:
            raise CLIError(f"--out: cannot write to {str(sub)!r}: {exc.strerror or exc}") from exc
        if _claim(_writable(sub)):
            return sub


def release(out: Path) -> None:
    """Give up the claim on ``out`` (remove its :data:`LOCK` if this process holds it)."""
    _CLAIMED.discard(out)
    lock = out / LOCK
    with contextlib.suppress(OSError, ValueError):
        if int(lock.read_text().strip() or -1) == os.getpid():
            lock.unlink()


def release_all() -> None:
    """Give up every folder this process claimed (the command line calls it on any exit)."""
    for out in list(_CLAIMED):
        release(out)


@contextlib.contextmanager
def silenced_stdout() -> Iterator[None]:
    """Drop what an experiment prints itself (the command prints its own table instead)."""
    with contextlib.redirect_stdout(io.StringIO()):
        yield


def run_files(out: Path) -> dict[Path, int]:
    """Return this run's files under ``out`` with their modification times (ns).

    Left out: the claim (:data:`LOCK`), temporary files of writes in progress
    (``.<name>.<random>.tmp``, :mod:`asm.atomic`), files that vanish while the folder is read,
    and the subfolders that belong to other runs (holding their own :data:`MANIFEST` or
    :data:`LOCK`), so runs sharing an ``--out`` never list each other's files.
    """
    found: dict[Path, int] = {}
    for root, dirs, names in os.walk(out):
        here = Path(root)
        dirs[:] = [
            d for d in dirs if not ((here / d / MANIFEST).exists() or (here / d / LOCK).exists())
        ]
        for name in names:
            if name == LOCK or (name.startswith(".") and ".tmp" in name):
                continue
            p = here / name
            try:
                found[p] = p.stat().st_mtime_ns
            except OSError:  # renamed or removed meanwhile
                continue
    return found


class Run:
    """Time a command, find the files it wrote, write its manifest and list its files.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options (``command``, ``out``, ``seed``, ``quiet``, ``json``, ``argv``).
    """

    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        self.started = datetime.now(UTC)
        self._t0 = time.perf_counter()
        self.out = output_dir(args.out, self.started)
        if self.out != Path(args.out) and not args.quiet:
            print(
                f"asm {args.command}: note: {args.out} holds another run ({MANIFEST}); "
                f"writing into {self.out}",
                file=sys.stderr,
            )
        self._before = run_files(self.out)
        self.files: list[str] = []
        log_mujoco_into(self.out)

    def finish(self) -> list[str]:
        """Write ``manifest.json``; return the written files (relative, the manifest last)."""
        written = sorted(
            p.relative_to(self.out).as_posix()
            for p, mtime in run_files(self.out).items()
            if self._before.get(p) != mtime and p.name != MANIFEST
        )
        argv = list(getattr(self.args, "argv", []) or [])
        manifest: dict[str, Any] = {
            "manifest_version": MANIFEST_VERSION,
            "command": self.args.command,
            "argv": argv,
            "command_line": shlex.join(["asm", *argv]),
            "asm_version": _version(),
            "seed": getattr(self.args, "seed", None),
            "started_utc": self.started.isoformat(timespec="seconds"),
            "duration_s": round(time.perf_counter() - self._t0, 3),
            "out": str(self.out),
            "files": written,
        }
        robots = getattr(self.args, "manifest_robots", None)
        if robots:  # the robots' descriptions and derived gains (sim.cli.robot)
            manifest["robots"] = robots
        from asm.atomic import write_text

        write_text(self.out / MANIFEST, json.dumps(manifest, indent=1) + "\n")
        release(self.out)
        self.files = [*written, MANIFEST]
        return self.files

    def release(self) -> None:
        """Give up the claim on the folder (a failed or interrupted run; :func:`release`)."""
        release(self.out)

    def report(self) -> None:
        """Print the files the run wrote (nothing with ``--quiet`` or ``--json``)."""
        if self.args.quiet or self.args.json:
            return
        print(f"wrote {len(self.files)} files to {self.out}/:")
        for name in self.files:
            print(f"  {name}")


def _version() -> str:
    from asm import __version__

    return __version__
