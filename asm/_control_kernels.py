"""Compiled kernels of the 1 kHz control loop (optional, with numba).

One source per kernel: the functions below are plain Python (NumPy and :mod:`math`), and
the public classes always call them -- :meth:`asm.dmp.DMP.step` (:func:`joint_step`),
:meth:`asm.dmp.CartesianDMP.step`, :meth:`asm.admittance.AdmittanceAdapter.step`,
:func:`asm.admittance.apply_offsets` and the LWR-RBF profile of
:func:`asm.lwr_rbf.rbf_profile` at a scalar progress. With numba
installed (``pip install ".[fast]"``) they are compiled with ``numba.njit(cache=True)`` on
their first call, together with the scalar quaternion helpers of :mod:`asm.quaternion` they
call; without numba, or with ``ASM_NO_NUMBA=1`` in the environment, the very same functions
run as Python. numba is imported on the first kernel call, not with :mod:`asm`.

:func:`admittance_command` fuses one period of the Cartesian admittance scheme (Kramberger
et al. 2016, §III-C): the tool-frame error rotated by the tool orientation (eqs. 14-15), the
admittance law, the DMP step and the offsets added to the DMP's pose, in one call built from
the same component kernels (a compiled kernel calls the compiled components), so a tick
pays one dispatch instead of four.

Callers look the kernels up as attributes of this module (``_control_kernels.dmp_step``):
the first call replaces each name by its compiled dispatcher (or by the Python function).
Every kernel has a ``py_func`` attribute, the Python source, for tests comparing the paths.

Array arguments are float64 arrays (an array of another layout or dtype gets a compiled
version of its own); kernels do not validate (their callers do) and report a non-finite error
by a negative code, before any state is changed. Both paths compute the same operations in
the same order (NumPy's products in both); when they replaced the former pure-Python code
of the classes, a scripted DMP/admittance/offsets scenario and the seeded ``asm insertion``
experiment gave bit-identical results on both paths, and so did fixed joint-space DMP
scenarios (with and without coupling, phase stopping, slow-downs, offsets) for
:func:`joint_step` against the NumPy step it replaced (commit f39483f).

numba's on-disk cache (``cache=True``) is kept out of the package folders
(:func:`numba_cache_dir`): in ``NUMBA_CACHE_DIR`` when it is set, else in the user's cache
folder (``$XDG_CACHE_HOME/asm/numba``, by default ``~/.cache/asm/numba``). A cache file in
``site-packages/asm/__pycache__`` would survive ``pip uninstall`` and leave an ``asm``
folder without ``__init__.py`` that a later editable install cannot import past
(``ImportError: cannot import name '__version__' from 'asm' (unknown location)``, issue 23).
The cache is keyed on this file only
(numba does not track a kernel's dependencies in other files), so :func:`_load` keeps a
stamp of :mod:`asm.quaternion`'s source beside it and drops this module's cached kernels
when the helpers they compiled in have changed.

Parallel workers may load the kernels at once (``--jobs``, joblib, a process pool), so
that first use is safe when they do: the stamp is checked, the stale kernels dropped and
the new stamp written under an exclusive lock (``_control_kernels.lock``, ``fcntl.flock``
on POSIX) and the stamp written whole (:func:`asm.atomic.write_text`), while numba writes
its own cache files through temporary files and :func:`os.replace` and tolerates a data
file that vanished. The stamp lives wherever numba caches this module: the folder of
:func:`numba_cache_dir`, or, when that cannot be written, numba's own choice (the package's
``__pycache__`` or numba's user-wide cache). Where nothing is writable the kernels are
compiled in memory only
(``cache=False``), and a cache folder that cannot be written keeps what it holds.

References
----------
Kramberger et al. 2016, Appendix, eqs. 16-20 (the Cartesian DMP after Ude et al. 2014),
§III-B, eq. 4 (the RBF wrench profile) and §III-C, eqs. 14-15 (the admittance adaptation).
"""

from __future__ import annotations

import contextlib
import importlib.util
import math
import os

import numpy as np

from asm.numba_cache import cache_dir, numba_cache_dir  # public there, re-exported
from asm.quaternion import qexp_rotvec, qmatrix9, qmul4, qrotate4, rotation_error4

__all__ = [
    "AVAILABLE",
    "admittance_command",
    "admittance_step",
    "apply_offsets",
    "cache_dir",
    "dmp_step",
    "joint_step",
    "numba_cache_dir",
    "rbf_profile_at",
]

#: True when the kernels are compiled (numba importable and ``ASM_NO_NUMBA`` unset or "0").
AVAILABLE = (
    os.environ.get("ASM_NO_NUMBA", "") in ("", "0")
    and importlib.util.find_spec("numba") is not None
)

#: length of the output of :func:`admittance_command`: command pose (7), DMP pose (7),
#: total offsets (6), admittance offsets (6)
COMMAND_SIZE = 26

# the scalar quaternion helpers, rebound to their compiled versions by _load
_qexp_rotvec = qexp_rotvec
_qmatrix9 = qmatrix9
_qmul4 = qmul4
_qrotate4 = qrotate4
_rotation_error4 = rotation_error4


def _dmp_step(W, Wext, Q, P, qs, x, k, m, inv, c, out):
    """Integrate ``m`` sub-steps of the Cartesian DMP; return the new phase ``x``.

    Parameters
    ----------
    W : ndarray of shape (5, 6)
        Rows ``[y, z, f(x_prev), f(x), alpha beta g + coupling]`` of the linear model,
        updated in place (columns ``[x, y, z, rx, ry, rz]``).
    Wext : ndarray of shape (n_basis, 7)
        Forcing-term weights with a column of ones (numerator and denominator at once).
    Q : ndarray of shape (3, n_basis)
        ``[x^2, x, 1] @ Q`` are the basis exponents ``-h (x - c)^2``.
    P : ndarray of shape (4, 5)
        One-step map of the transformation system.
    qs : ndarray of shape (11,)
        Orientation state ``[q (4), goal q (4), goal error e (3)]``, updated in place.
    x, k : float
        Phase and its decay factor per sub-step.
    m : int
        Number of sub-steps (>= 1).
    inv, c : float
        Velocity scaling (1 / slow-down, 1 without) and ``alpha beta / tau^2`` of the
        acceleration's exact orientation term.
    out : ndarray of shape (19,)
        Written: pose ``[x, y, z, qw, qx, qy, qz]`` (7), velocity (6), acceleration (6).

    Returns
    -------
    float
        The phase after the interval.
    """
    v = np.ones(3)
    res = np.empty((4, 6))
    for _ in range(m):
        x *= k
        v[0] = x * x
        v[1] = x
        num = np.dot(np.exp(np.dot(v, Q)), Wext)
        W[3, :] = num[:6] * (x / num[6])
        res = np.dot(P, W)
        # rotation over the interval: increment of the linear model's y_rot = -e (Python
        # floats in the scalar helpers: float() is free when compiled, fast in Python)
        qw, qx, qy, qz = _qrotate4(
            float(res[0, 3] + qs[8]),
            float(res[0, 4] + qs[9]),
            float(res[0, 5] + qs[10]),
            float(qs[0]),
            float(qs[1]),
            float(qs[2]),
            float(qs[3]),
        )
        # exact goal error 2 log(g * conj(q)), shortest path
        ex, ey, ez = _rotation_error4(
            float(qs[4]), float(qs[5]), float(qs[6]), float(qs[7]), qw, qx, qy, qz
        )
        qs[0], qs[1], qs[2], qs[3] = qw, qx, qy, qz
        qs[8], qs[9], qs[10] = ex, ey, ez
        W[:2] = res[:2]
        W[0, 3] = -ex
        W[0, 4] = -ey
        W[0, 5] = -ez
        W[2, :] = W[3, :]
    out[:3] = res[0, :3]
    out[3:7] = qs[:4]
    # acceleration with the exact orientation error instead of the linear prediction
    out[7:13] = res[2] * inv
    out[13:19] = res[3] * (inv * inv)
    out[16:19] += c * (res[0, 3:6] + qs[8:11])
    return x


def _joint_step(W, Wext, Q, P, x, k, m, inv, out):
    """Integrate ``m`` sub-steps of the joint-space DMP; return the new phase ``x``.

    Parameters
    ----------
    W : ndarray of shape (5, n)
        Rows ``[y, z, f(x_prev), f(x), alpha beta g + coupling]`` of the linear model,
        updated in place (``n`` joints); the caller has loaded the coupling term (Girgin and
        Ugur, eq. 6) into the last row and checked it.
    Wext : ndarray of shape (n_basis, n + 1)
        Forcing-term weights with a column of ones (numerator and denominator at once).
    Q : ndarray of shape (3, n_basis)
        ``[x^2, x, 1] @ Q`` are the basis exponents ``-h (x - c)^2``.
    P : ndarray of shape (4, 5)
        One-step map of the transformation system.
    x, k : float
        Phase and its decay factor per sub-step.
    m : int
        Number of sub-steps (>= 1).
    inv : float
        Velocity scaling (1 / slow-down, 1 without); the acceleration is scaled by its square.
    out : ndarray of shape (3, n)
        Written: position, velocity and acceleration at the end of the interval.

    Returns
    -------
    float
        The phase after the interval.
    """
    n = W.shape[1]
    v = np.ones(3)
    res = np.empty((4, n))
    for _ in range(m):
        x *= k
        v[0] = x * x
        v[1] = x
        num = np.dot(np.exp(np.dot(v, Q)), Wext)
        W[3, :] = num[:n] * (x / num[n])
        res = np.dot(P, W)
        W[:2] = res[:2]
        W[2, :] = W[3, :]
    out[0] = res[0]
    out[1] = res[2] * inv
    out[2] = res[3] * (inv * inv)
    return x


def _admittance_step(st, coef, R, ef, et, sign, dt, max_offset):
    """One period of the admittance law; return the saturated segments (0-2) or -1.

    Parameters
    ----------
    st : ndarray of shape (4, 6)
        Rows: spring-damper offset, its velocity, integral part, total offset; updated in
        place (not at all when -1 is returned).
    coef : ndarray of shape (8, 6)
        Rows ``a00, a01, a10, a11, b0, b1, first-order flag, k_I dt`` of the exact
        zero-order-hold discretisation.
    R : ndarray of shape (3, 3)
        Tool orientation mapping the tool-frame errors into the offsets' frame.
    ef, et : ndarray of shape (3,)
        Force and torque errors (N, N·m), tool frame.
    sign : float
        The sensor convention's sign (+1 or -1).
    dt : float
        Control period (s).
    max_offset : float
        Bound on the translational offset norm (m); ten times it bounds the angle (rad).

    Returns
    -------
    int
        Number of saturated segments (translation, rotation), or -1 if a rotated error is
        not finite.
    """
    e = np.concatenate((np.dot(R, ef), np.dot(R, et)))
    for i in range(6):
        if not math.isfinite(e[i]):
            return -1
    for i in range(6):
        ej = sign * e[i]
        xj = st[0, i]
        vj = st[1, i]
        nx = coef[0, i] * xj + coef[1, i] * vj + coef[4, i] * ej
        if coef[6, i] != 0.0:  # first order: the velocity is the finite difference
            nv = (nx - xj) / dt
        else:
            nv = coef[2, i] * xj + coef[3, i] * vj + coef[5, i] * ej
        ni = st[2, i] + coef[7, i] * ej
        st[0, i] = nx
        st[1, i] = nv
        st[2, i] = ni
        st[3, i] = nx + ni
    # saturation (a physical command bound); both parts scaled, so no integral wind-up
    n_sat = 0
    for lo in (0, 3):
        bound = max_offset if lo == 0 else 10.0 * max_offset
        n2 = st[3, lo] * st[3, lo] + st[3, lo + 1] * st[3, lo + 1] + st[3, lo + 2] * st[3, lo + 2]
        if n2 <= bound * bound * (1.0 - 1e-9):
            continue  # clearly inside
        n = math.sqrt(n2)
        if n > bound:
            f = bound / n
            for j in range(lo, lo + 3):
                st[3, j] *= f
                st[0, j] *= f
                st[2, j] *= f
                st[1, j] = 0.0
            n_sat += 1
    return n_sat


def _apply_offsets(pose, dp, drot, out):
    """Write ``[p + dp, exp(drot / 2) * q]`` (quaternion renormalised) into ``out`` (7,)."""
    aw, ax, ay, az = _qexp_rotvec(drot[0], drot[1], drot[2])
    qw, qx, qy, qz = _qmul4(aw, ax, ay, az, pose[3], pose[4], pose[5], pose[6])
    n = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    out[0] = pose[0] + dp[0]
    out[1] = pose[1] + dp[1]
    out[2] = pose[2] + dp[2]
    out[3] = qw / n
    out[4] = qx / n
    out[5] = qy / n
    out[6] = qz / n


def _rbf_profile_at(s, nalpha, c, nh, VA, r):
    """Eq. 4 at one progress ``s``: write ``sum_k v_k psi_k(x) / sum_k psi_k(x) * x`` to ``r``.

    ``x = exp(nalpha s)``; ``psi_k = exp(nh_k (x - c_k)^2)`` (``nh = -h``); ``VA`` (n_basis,
    n_channels + 1) holds the weights and a column of ones; ``r`` has shape (n_channels,).
    """
    x = math.exp(nalpha * s)
    d = c - x
    d *= d
    d *= nh
    out = np.dot(np.exp(d), VA)
    n = r.shape[0]
    f = x / out[n]
    for j in range(n):
        r[j] = out[j] * f


def _admittance_command(
    tcp, err, sign, dt, max_offset, st, coef, ff, W, Wext, Q, P, qs, x, k, m, inv, c, out
):
    """One period of the Cartesian admittance scheme; return (saturated segments or -1, x).

    The tool-frame error ``err`` (6,) is rotated by the tool orientation ``tcp[3:7]``
    (eqs. 14-15) and drives :func:`_admittance_step` (``st``, ``coef``, ``sign``, ``dt``,
    ``max_offset``); the offsets plus the feed-forward ``ff`` (6,) are added
    (:func:`_apply_offsets`) to the pose of one :func:`_dmp_step` (``W`` .. ``c``, over the
    DMP interval implied by ``P``, ``k`` and ``m``). ``out`` (26,) receives the command
    pose, the DMP pose, the total and the admittance offsets. On -1 nothing has changed.
    """
    w, xq, y, z = tcp[3], tcp[4], tcp[5], tcp[6]
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = _qmatrix9(w, xq, y, z)
    R = np.empty((3, 3))
    R[0, 0], R[0, 1], R[0, 2] = r00, r01, r02
    R[1, 0], R[1, 1], R[1, 2] = r10, r11, r12
    R[2, 0], R[2, 1], R[2, 2] = r20, r21, r22
    n_sat = _admittance_step(st, coef, R, err[:3], err[3:], sign, dt, max_offset)
    if n_sat < 0:
        return n_sat, x
    dmp = np.empty(19)
    x = _dmp_step(W, Wext, Q, P, qs, x, k, m, inv, c, dmp)
    for j in range(7):
        out[7 + j] = dmp[j]
    for j in range(6):
        out[20 + j] = st[3, j]
        out[14 + j] = st[3, j] + ff[j]
    _apply_offsets(dmp, out[14:17], out[17:20], out)
    return n_sat, x


_SOURCES = {
    "dmp_step": _dmp_step,
    "joint_step": _joint_step,
    "admittance_step": _admittance_step,
    "apply_offsets": _apply_offsets,
    "rbf_profile_at": _rbf_profile_at,
    "admittance_command": _admittance_command,
}
_HELPERS = ("_qexp_rotvec", "_qmatrix9", "_qmul4", "_qrotate4", "_rotation_error4")
_loaded = False


@contextlib.contextmanager
def _exclusive(path):
    """Hold an exclusive lock on the file ``path`` (created if missing) for the block.

    ``fcntl.flock`` on POSIX, released when the file is closed (also when the process dies);
    without :mod:`fcntl` (Windows) the block runs unlocked. Raises OSError if the file cannot
    be created.
    """
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - Windows: the stamp is still written whole
            fcntl = None
        if fcntl is not None:
            fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _drop_stale_cache(cache_dir=None, source=None) -> None:
    """Delete this module's numba cache if the quaternion helpers changed since it was built.

    The stamp ``_control_kernels.deps`` in ``cache_dir`` (default ``asm/__pycache__``) holds the
    SHA-1 of ``source`` (default the file of :mod:`asm.quaternion`). Checking the stamp,
    dropping the stale kernels and writing the new stamp happen under the exclusive lock
    ``_control_kernels.lock`` in ``cache_dir``, the stamp written whole
    (:func:`asm.atomic.write_text`), so workers starting at once drop the cache once and never
    read a half-written stamp. A folder that cannot be written keeps its cache as it is (an
    installed package changes both files together, which numba's own check of this file
    catches).
    """
    import hashlib
    from pathlib import Path

    from asm.atomic import write_text

    if source is None:
        from asm import quaternion

        source = quaternion.__file__
    here = Path(cache_dir) if cache_dir is not None else Path(__file__).parent / "__pycache__"
    stamp = here / "_control_kernels.deps"
    try:
        digest = hashlib.sha1(Path(source).read_bytes()).hexdigest()
        if stamp.is_file() and stamp.read_text() == digest:
            return  # the common case: no lock needed to read a stamp written whole
        here.mkdir(parents=True, exist_ok=True)
        with _exclusive(here / "_control_kernels.lock"):
            if stamp.is_file() and stamp.read_text() == digest:
                return  # another worker has just dropped the cache and written the stamp
            for f in here.glob("_control_kernels.*.nb[ic]"):
                f.unlink(missing_ok=True)
            write_text(stamp, digest)
    except OSError:
        return


def _cache_dir_of(dispatcher) -> str | None:
    """Return the folder numba caches a ``cache=True`` dispatcher in (None if unknown)."""
    return getattr(getattr(dispatcher, "_cache", None), "_cache_path", None)


def _load() -> None:
    """Bind every kernel name to its compiled dispatcher (or its Python function)."""
    global _loaded
    if _loaded:
        return
    g = globals()
    if AVAILABLE:
        from numba import njit

        with numba_cache_dir():
            jit = njit(cache=True, nogil=True)
            try:  # a dispatcher is not compiled until called: this only finds its cache folder
                where = _cache_dir_of(jit(_dmp_step))
            except RuntimeError:  # no writable cache folder anywhere: compile in memory only
                jit = njit(cache=False, nogil=True)
            else:
                _drop_stale_cache(where)
            # helpers first: numba resolves the globals of a kernel when it first compiles it
            for name in _HELPERS:
                g[name] = jit(g[name])
            for name, fn in _SOURCES.items():
                g["_" + name] = g[name] = jit(fn)
    else:
        for name, fn in _SOURCES.items():
            g[name] = fn
    _loaded = True


def _first_call(name: str):
    def call(*args):
        _load()
        return globals()[name](*args)

    call.__name__ = name
    call.__doc__ = _SOURCES[name].__doc__
    call.py_func = _SOURCES[name]
    return call


dmp_step = _first_call("dmp_step")
joint_step = _first_call("joint_step")
admittance_step = _first_call("admittance_step")
apply_offsets = _first_call("apply_offsets")
rbf_profile_at = _first_call("rbf_profile_at")
admittance_command = _first_call("admittance_command")
