"""Compiled per-tick work of :class:`sim.insertion.env.InsertionEnv` (optional, with numba).

At 1 kHz the environment's own work between two physics steps -- checking the commanded
pose, one damped-least-squares IK step, the contact culling, the fault and safety screens,
the force/torque filter, the tool-frame wrench and the observation -- is some fifty small
array operations, about 50 µs per tick in Python, more than ``mj_step`` itself. With numba
installed (``pip install ".[fast]"``) :func:`pre_step` and :func:`post_step` do all of it in
two compiled calls; MuJoCo's own functions (``mj_step``, ``mj_kinematics``, ``mj_comPos``,
``mj_jacSite``) are still called from Python. Without numba, or with ``ASM_NO_NUMBA=1`` in
the environment, ``AVAILABLE`` is False and the environment runs its NumPy implementation.

Both implementations compute the same quantities in the same order; they differ only in
round-off (a few ulp per tick: BLAS and MuJoCo's own helpers sum in their own order), which
the contacts of a whole insertion amplify to about a micrometre and a few hundredths of a
newton; ``tests/test_insertion_kernels.py`` bounds both. Every error still comes from
the Python code: a kernel returns a code, and the environment re-runs the check that raises
the error or records the protective stop, with the same message. :func:`pre_step` screens the
simulation state before anything is stepped (as :meth:`sim.faults.PhysicsGuard.
check_before_step` does on the NumPy path), so a state poked into ``env.data`` that MuJoCo
cannot step is refused on this path too. The kernels are split into compiled helpers
(:func:`_pose_error`, :func:`_dls_step`, :func:`_cull`, :func:`_tool_wrench`), each the
counterpart of one NumPy routine (:class:`sim.ik.DLSInverseKinematics`,
:class:`sim.culling.ContactCuller`, :class:`sim.wrench.WrenchSensor`).

The kernels' constants come packed in one float vector each (:func:`pre_constants`,
:func:`post_constants`, :func:`substep_constants`): numba unboxes every argument of every
call (some 50 ns an array), and a tick passes 29 arguments instead of 49.

Below 1 kHz the environment's sub-steps stay in NumPy; :func:`substep_screen` does each
sub-step's fault screen, first-order filter update and force, torque, joint, speed and
workspace screens in one call, and only *flags*: the environment then runs the NumPy
pre-filter and the exact test (``SafetyLimits.violation``) itself. Its wrench bounds are a
relative 1e-9 below the NumPy pre-filter's, so it flags whatever that flags, and the
simulation and its stops are bit for bit those of the NumPy sub-steps.
"""

from __future__ import annotations

import math
import os

__all__ = [
    "AVAILABLE",
    "MAX_POSITION",
    "OUT_Q",
    "WORK_SIZE",
    "mat2quat",
    "out_size",
    "post_constants",
    "post_step",
    "pre_constants",
    "pre_step",
    "substep_constants",
    "substep_screen",
]

#: largest admissible |x|, |y| or |z| of a pose target (m, world frame): a target farther
#: than this from the robot's base is rejected as absurd (no arm of ``sim`` reaches 2 m)
MAX_POSITION = 10.0

#: result bits of :func:`post_step`
GUARD = 1  # a MuJoCo warning fired or the state failed the finiteness/speed screen
SCREEN = 2  # a wrench, joint or workspace limit may be violated

try:
    if os.environ.get("ASM_NO_NUMBA", "") not in ("", "0"):
        raise ImportError("disabled by ASM_NO_NUMBA")
    from numba import njit
except ImportError:  # the NumPy implementation of InsertionEnv is used
    AVAILABLE = False
else:
    AVAILABLE = True


def _mat2quat(mat, quat):  # pragma: no cover - compiled
    """Write the unit quaternion ``(w, x, y, z)`` of a row-major 3x3 rotation (``mju_mat2Quat``)."""
    if mat[0] + mat[4] + mat[8] > 0:
        w = 0.5 * math.sqrt(1.0 + mat[0] + mat[4] + mat[8])
        x = 0.25 * (mat[7] - mat[5]) / w
        y = 0.25 * (mat[2] - mat[6]) / w
        z = 0.25 * (mat[3] - mat[1]) / w
    elif mat[0] > mat[4] and mat[0] > mat[8]:
        x = 0.5 * math.sqrt(1.0 + mat[0] - mat[4] - mat[8])
        w = 0.25 * (mat[7] - mat[5]) / x
        y = 0.25 * (mat[1] + mat[3]) / x
        z = 0.25 * (mat[2] + mat[6]) / x
    elif mat[4] > mat[8]:
        y = 0.5 * math.sqrt(1.0 - mat[0] + mat[4] - mat[8])
        w = 0.25 * (mat[2] - mat[6]) / y
        x = 0.25 * (mat[1] + mat[3]) / y
        z = 0.25 * (mat[5] + mat[7]) / y
    else:
        z = 0.5 * math.sqrt(1.0 - mat[0] - mat[4] + mat[8])
        w = 0.25 * (mat[3] - mat[1]) / z
        x = 0.25 * (mat[2] + mat[6]) / z
        y = 0.25 * (mat[5] + mat[7]) / z
    # mju_normalize4: rescale only when the norm is off 1 by more than mjMINVAL
    nrm = math.sqrt(w * w + x * x + y * y + z * z)
    if nrm < 1e-15:
        w, x, y, z = 1.0, 0.0, 0.0, 0.0
    elif abs(nrm - 1.0) > 1e-15:
        inv = 1.0 / nrm
        w, x, y, z = w * inv, x * inv, y * inv, z * inv
    quat[0] = w
    quat[1] = x
    quat[2] = y
    quat[3] = z


def _pose_error(p, ik_xpos, ik_xmat, e, qc):  # pragma: no cover - compiled
    """Write ``e`` (6,) = ``[p_t - p_c; rotation vector of q_t * conj(q_c)]`` (``qc`` scratch)."""
    e[0] = p[0] - ik_xpos[0]
    e[1] = p[1] - ik_xpos[1]
    e[2] = p[2] - ik_xpos[2]
    _mat2quat(ik_xmat, qc)
    a0, a1, a2, a3 = p[3], p[4], p[5], p[6]
    b0, b1, b2, b3 = qc[0], -qc[1], -qc[2], -qc[3]
    w = a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3
    x = a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2
    y = a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1
    z = a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    # mju_quat2Vel(e[3:], qe, 1): unit axis (mju_normalize3) times the angle
    sin_half = math.sqrt(x * x + y * y + z * z)
    if sin_half < 1e-15:
        x, y, z = 1.0, 0.0, 0.0
    elif abs(sin_half - 1.0) > 1e-15:
        inv = 1.0 / sin_half
        x, y, z = x * inv, y * inv, z * inv
    angle = 2.0 * math.atan2(sin_half, w)
    if angle > math.pi:
        angle -= 2.0 * math.pi
    e[3] = x * angle
    e[4] = y * angle
    e[5] = z * angle


def _dls_step(jac6, damp2, e, A, yv, q_cmd, max_step, lo, hi, q_new):  # pragma: no cover
    """Write ``q_new = q_cmd + dq`` (one capped DLS step); True if it leaves ``[lo, hi]``."""
    n = q_cmd.shape[0]
    for i in range(6):
        for j in range(i + 1):
            acc = 0.0
            for c in range(n):
                acc += jac6[i, c] * jac6[j, c]
            A[i, j] = acc
        A[i, i] += damp2
    for i in range(6):  # lower-triangular factor in place
        for j in range(i + 1):
            acc = A[i, j]
            for c in range(j):
                acc -= A[i, c] * A[j, c]
            if i == j:
                A[i, i] = math.sqrt(acc)
            else:
                A[i, j] = acc / A[j, j]
    for i in range(6):  # L u = e
        acc = e[i]
        for c in range(i):
            acc -= A[i, c] * yv[c]
        yv[i] = acc / A[i, i]
    for i in range(5, -1, -1):  # L^T y = u
        acc = yv[i]
        for c in range(i + 1, 6):
            acc -= A[c, i] * yv[c]
        yv[i] = acc / A[i, i]
    dd = 0.0
    big = 0.0
    for c in range(n):
        acc = 0.0
        for i in range(6):
            acc += jac6[i, c] * yv[i]
        q_new[c] = acc
        dd += acc * acc
        if abs(acc) > big:
            big = abs(acc)
    scale = max_step / big if (dd > max_step * max_step and big > max_step) else 1.0
    bad = False
    for c in range(n):
        v = q_new[c] * scale + q_cmd[c] if scale != 1.0 else q_new[c] + q_cmd[c]
        q_new[c] = v
        if v < lo[c] or v > hi[c]:
            bad = True
    return bad


def _cull(
    peg_xpos, peg_xmat, hole_xpos, hole_xmat, peg_half, cull_min_reach, cull_normals,
    cull_reach, cull_ids, conaffinity,
):  # pragma: no cover - compiled  # fmt: skip
    """:meth:`sim.culling.ContactCuller.update`'s test; returns the segments switched off."""
    px, py, pz = peg_xpos[0], peg_xpos[1], peg_xpos[2]
    ax, ay, az = peg_xmat[2], peg_xmat[5], peg_xmat[8]
    wx, wy, wz = px - hole_xpos[0], py - hole_xpos[1], pz - hole_xpos[2]
    r0, r1, r3, r4, r6, r7 = (
        hole_xmat[0],
        hole_xmat[1],
        hole_xmat[3],
        hole_xmat[4],
        hole_xmat[6],
        hole_xmat[7],
    )
    cx = r0 * wx + r3 * wy + r6 * wz
    cy = r1 * wx + r4 * wy + r7 * wz
    dx = peg_half * (r0 * ax + r3 * ay + r6 * az)
    dy = peg_half * (r1 * ax + r4 * ay + r7 * az)
    ex0, ey0, ex1, ey1 = cx + dx, cy + dy, cx - dx, cy - dy
    inside = (
        cull_min_reach > 0.0
        and ex0 * ex0 + ey0 * ey0 < cull_min_reach * cull_min_reach
        and ex1 * ex1 + ey1 * ey1 < cull_min_reach * cull_min_reach
    )
    n_off = 0
    for j in range(cull_ids.shape[0]):
        on = 0
        if not inside:
            nx, ny = cull_normals[0, j], cull_normals[1, j]
            d0 = ex0 * nx + ey0 * ny
            d1 = ex1 * nx + ey1 * ny
            if max(d0, d1) >= cull_reach[j]:
                on = 1
        g = cull_ids[j]
        if conaffinity[g] != on:
            conaffinity[g] = on
        if on == 0:
            n_off += 1
    return n_off


def _guard_flags(warn, warn_ref, qvel, qpos, max_qvel2):  # pragma: no cover - compiled
    """Return :data:`GUARD` if the state fails :class:`sim.faults.PhysicsGuard`'s screen, else 0.

    The screen: a MuJoCo warning fired (``warn`` differs from ``warn_ref``), ``|qvel|^2 >
    max_qvel2``, or ``|qpos|^2`` is not finite.
    """
    flags = 0
    for i in range(warn.shape[0]):
        if warn[i] != warn_ref[i]:
            flags |= GUARD
    v2 = 0.0
    for i in range(qvel.shape[0]):
        v2 += qvel[i] * qvel[i]
    p2 = 0.0
    for i in range(qpos.shape[0]):
        p2 += qpos[i] * qpos[i]
    if not (v2 <= max_qvel2) or not math.isfinite(p2):
        flags |= GUARD
    return flags


def _tool_wrench(filt, ft_xmat, grav, mass, com, rtip, out):  # pragma: no cover - compiled
    """:meth:`sim.wrench.WrenchSensor.compensate` into ``out[13:27]``; returns |F|^2, |M|^2."""
    r00, r01, r02 = ft_xmat[0], ft_xmat[1], ft_xmat[2]
    r10, r11, r12 = ft_xmat[3], ft_xmat[4], ft_xmat[5]
    r20, r21, r22 = ft_xmat[6], ft_xmat[7], ft_xmat[8]
    g0, g1, g2 = grav[0], grav[1], grav[2]
    gx = (r00 * g0 + r10 * g1 + r20 * g2) * mass
    gy = (r01 * g0 + r11 * g1 + r21 * g2) * mass
    gz = (r02 * g0 + r12 * g1 + r22 * g2) * mass
    cx, cy, cz = com[0], com[1], com[2]
    rx, ry, rz = rtip[0], rtip[1], rtip[2]
    fx = -filt[0] - gx
    fy = -filt[1] - gy
    fz = -filt[2] - gz
    mx = -filt[3] - (cy * gz - cz * gy) + (ry * fz - rz * fy)
    my = -filt[4] - (cz * gx - cx * gz) + (rz * fx - rx * fz)
    mz = -filt[5] - (cx * gy - cy * gx) + (rx * fy - ry * fx)
    out[13], out[14], out[15], out[16], out[17], out[18] = fx, fy, fz, mx, my, mz
    out[19] = r00 * fx + r01 * fy + r02 * fz
    out[20] = r10 * fx + r11 * fy + r12 * fz
    out[21] = r20 * fx + r21 * fy + r22 * fz
    out[22] = r00 * mx + r01 * my + r02 * mz
    out[23] = r10 * mx + r11 * my + r12 * mz
    out[24] = r20 * mx + r21 * my + r22 * mz
    f2 = fx * fx + fy * fy + fz * fz
    m2 = mx * mx + my * my + mz * mz
    out[25], out[26] = f2, m2
    return f2, m2


#: layout of the constant vector ``kc`` of :func:`pre_step` (see :func:`pre_constants`)
_PRE_DAMP2, _PRE_MAX_STEP, _PRE_CULL_ON, _PRE_PEG_HALF, _PRE_MIN_REACH = 0, 1, 2, 3, 4
_PRE_MAX_QPOS2, _PRE_MAX_QVEL2, _PRE_N = 5, 6, 7
_PRE_HEAD = 8
#: layout of the constant vector ``kc`` of :func:`post_step` (see :func:`post_constants`)
_POST_MAX_QVEL2, _POST_ALPHA, _POST_MASS, _POST_F2, _POST_M2, _POST_N = 0, 1, 2, 3, 4, 5
_POST_HEAD = 15  # then gravity (3), tool centre of mass (3), tip offset (3) at 6, 9, 12
#: size of :func:`pre_step`'s scratch vector ``work``
WORK_SIZE = 97
#: first index of the joint positions in :func:`post_step`'s ``out``
OUT_Q = 31


def out_size(n: int) -> int:
    """Length of :func:`post_step`'s ``out`` for ``n`` joints: 31, then q, qd, jacobian (6, n)."""
    return OUT_Q + 8 * n


def pre_constants(damp2, max_step, cull_on, peg_half, min_reach, max_qpos2, max_qvel2, lo, hi,
                  normals, reach):  # fmt: skip
    """Pack :func:`pre_step`'s constants into one float vector (one argument to unbox, not 11).

    ``[damp2, max_step, cull_on, peg_half, min_reach, max_qpos2, max_qvel2, n, lo (n),
    hi (n), normals[0] (k), normals[1] (k), reach (k)]``; ``lo``/``hi`` the joint limits
    (rad), ``normals`` (2, k) and ``reach`` (k,) the culling planes (m).
    """
    import numpy as np

    head = [damp2, max_step, float(cull_on), peg_half, min_reach, max_qpos2, max_qvel2, len(lo)]
    parts = [np.asarray(head, dtype=np.float64), lo, hi, normals[0], normals[1], reach]
    return np.ascontiguousarray(np.concatenate([np.asarray(x, np.float64) for x in parts]))


def post_constants(max_qvel2, alpha, mass, f2_pre, m2_pre, n, grav, com, rtip, state_lo,
                   state_hi):  # fmt: skip
    """Pack :func:`post_step`'s constants into one float vector.

    ``[max_qvel2, alpha, mass, f2_pre, m2_pre, n, gravity (3), com (3), tip offset (3),
    state_lo (2n+3), state_hi (2n+3)]``.
    """
    import numpy as np

    head = np.array([max_qvel2, alpha, mass, f2_pre, m2_pre, n], dtype=np.float64)
    parts = [head, grav, com, rtip, state_lo, state_hi]
    return np.ascontiguousarray(np.concatenate([np.asarray(x, np.float64) for x in parts]))


def _pre_step(
    pose, qpos, qvel, q_cmd, q_new, ik_xpos, ik_xmat, jac6, work, kc,
    peg_xpos, peg_xmat, hole_xpos, hole_xmat, cull_ids, conaffinity,
):  # pragma: no cover - compiled  # fmt: skip
    """Check ``pose`` and the state, take one DLS step from ``q_cmd``, cull the hole's segments.

    ``qpos``/``qvel`` are the simulation's state, which must satisfy ``|qpos|^2 <=
    max_qpos2`` and ``|qvel|^2 <= max_qvel2`` to be stepped (else code 4, see
    :meth:`sim.faults.PhysicsGuard.check_before_step`); ``q_new`` receives the joint command.
    ``ik_xpos``/``ik_xmat`` are the site pose of the IK copy at ``q_cmd``; ``jac6`` is the
    (6, nv) site Jacobian of the last observation (its first ``n`` columns are used);
    ``work`` (:data:`WORK_SIZE`,) is scratch (the checked pose, quaternion normalised, in
    ``work[54:61]``); ``kc`` the constants of :func:`pre_constants`. Culling (``kc``'s
    ``cull_on``) writes ``conaffinity`` of the hole segments in ``cull_ids``: 1 for a
    segment the peg may reach, 0 for one it cannot (slack included in the reach).

    Returns ``(code, n_culled)``: code 0 ok, 1 non-finite pose or a position farther than
    :data:`MAX_POSITION` from the origin along an axis, 2 quaternion not of unit norm (within
    2e-3), 4 a state that cannot be stepped, 3 a joint command outside ``[lo, hi]`` (checked
    in this order); ``n_culled`` is -1 when culling is off or the code is not 0.
    """
    p = work[54:61]
    s = 0.0
    for i in range(7):
        p[i] = pose[i]
        s += pose[i]
    if not math.isfinite(s):  # NaN and +-inf propagate into the sum
        return 1, -1
    for i in range(3):
        if abs(p[i]) > MAX_POSITION:
            return 1, -1
    n2 = p[3] * p[3] + p[4] * p[4] + p[5] * p[5] + p[6] * p[6]
    if abs(n2 - 1.0) > 2e-3:
        return 2, -1
    p2 = 0.0
    for i in range(qpos.shape[0]):
        p2 += qpos[i] * qpos[i]
    v2 = 0.0
    for i in range(qvel.shape[0]):
        v2 += qvel[i] * qvel[i]
    if not (p2 <= kc[_PRE_MAX_QPOS2] and v2 <= kc[_PRE_MAX_QVEL2]):  # NaN fails both
        return 4, -1
    r = math.sqrt(n2)
    for i in range(3, 7):
        p[i] /= r
    n = int(kc[_PRE_N])
    lo = kc[_PRE_HEAD : _PRE_HEAD + n]
    hi = kc[_PRE_HEAD + n : _PRE_HEAD + 2 * n]
    # pose error at the command: [p_t - p_c; rotation vector of q_t * conj(q_c)]
    e = work[0:6]
    _pose_error(p, ik_xpos, ik_xmat, e, work[6:10])
    # dq = J^T (J J^T + lambda^2 I)^-1 e, by Cholesky
    A = work[61:97].reshape((6, 6))
    bad = _dls_step(
        jac6, kc[_PRE_DAMP2], e, A, work[46:52], q_cmd, kc[_PRE_MAX_STEP], lo, hi, q_new
    )
    if bad:
        return 3, -1
    if kc[_PRE_CULL_ON] == 0.0:
        return 0, -1
    # contact culling: the peg's axis end points in the fixture frame against each plane
    k = cull_ids.shape[0]
    o = _PRE_HEAD + 2 * n
    normals = kc[o : o + 2 * k].reshape((2, k))
    n_off = _cull(
        peg_xpos, peg_xmat, hole_xpos, hole_xmat, kc[_PRE_PEG_HALF], kc[_PRE_MIN_REACH],
        normals, kc[o + 2 * k : o + 3 * k], cull_ids, conaffinity,
    )  # fmt: skip
    return 0, n_off


def _post_step(
    warn, warn_ref, qvel, qpos, ft, filt, tcp_xpos, tcp_xmat, ft_xmat, prev_quat, jac6, out, kc
):  # pragma: no cover - compiled
    """Fault screen, force/torque filter and the observation after a physics step.

    ``out`` (:func:`out_size`,) receives ``[tcp_pose (7), tcp_velocity (6), wrench (6),
    wrench_world (6), |F|^2, |M|^2, (4 scratch), q (n), qd (n), jacobian (6, n) row-major]``;
    ``prev_quat`` (4,) is the last observed orientation (updated: the new one is taken in
    its hemisphere). ``filt`` is the first-order low-pass state (``filt += alpha (ft -
    filt)``); ``kc`` the constants of :func:`post_constants`. Returns a bit set:
    :data:`GUARD` if MuJoCo's warning counters differ from ``warn_ref``, ``|qvel|^2 >
    max_qvel2`` or ``|qpos|^2`` is not finite; :data:`SCREEN` if ``[q, |qd|, tcp
    position]`` leaves ``[state_lo, state_hi]`` or ``|F|^2``/``|M|^2`` exceed their
    pre-filters.
    """
    n = int(kc[_POST_N])
    flags = _guard_flags(warn, warn_ref, qvel, qpos, kc[_POST_MAX_QVEL2])
    alpha = kc[_POST_ALPHA]
    for i in range(6):
        filt[i] = (ft[i] - filt[i]) * alpha + filt[i]
    # pose: position and the orientation in the previous one's hemisphere
    quat = out[27:31]
    _mat2quat(tcp_xmat, quat)
    qw, qx, qy, qz = quat[0], quat[1], quat[2], quat[3]
    if qw * prev_quat[0] + qx * prev_quat[1] + qy * prev_quat[2] + qz * prev_quat[3] < 0.0:
        qw, qx, qy, qz = -qw, -qx, -qy, -qz
    prev_quat[0], prev_quat[1], prev_quat[2], prev_quat[3] = qw, qx, qy, qz
    out[0], out[1], out[2] = tcp_xpos[0], tcp_xpos[1], tcp_xpos[2]
    out[3], out[4], out[5], out[6] = qw, qx, qy, qz
    oj = OUT_Q + 2 * n
    for r in range(6):
        acc = 0.0
        for c in range(n):
            acc += jac6[r, c] * qvel[c]
            out[oj + r * n + c] = jac6[r, c]
        out[7 + r] = acc
    # environment-on-peg wrench in the tool frame, about the tip, weight removed
    f2, m2 = _tool_wrench(filt, ft_xmat, kc[6:9], kc[_POST_MASS], kc[9:12], kc[12:_POST_HEAD], out)
    if f2 > kc[_POST_F2] or m2 > kc[_POST_M2]:
        flags |= SCREEN
    lo = kc[_POST_HEAD : _POST_HEAD + 2 * n + 3]
    hi = kc[_POST_HEAD + 2 * n + 3 : _POST_HEAD + 4 * n + 6]
    for c in range(n):
        q = qpos[c]
        out[OUT_Q + c] = q
        if q < lo[c] or q > hi[c]:
            flags |= SCREEN
        v = qvel[c]
        out[OUT_Q + n + c] = v
        a = abs(v)
        if a < lo[n + c] or a > hi[n + c]:
            flags |= SCREEN
    for k in range(3):
        if out[k] < lo[2 * n + k] or out[k] > hi[2 * n + k]:
            flags |= SCREEN
    return flags


#: result bits of :func:`substep_screen` (besides :data:`GUARD`)
WRENCH = 2  # the force or torque limit may be violated
STATE = 4  # a joint position, joint speed or workspace limit is violated
#: layout of the constant vector ``kc`` of :func:`substep_screen`
_SUB_MAX_QVEL2, _SUB_ALPHA, _SUB_F2, _SUB_TQ, _SUB_RTIP, _SUB_N = 0, 1, 2, 3, 4, 5
_SUB_HEAD = 6


def substep_constants(max_qvel2, alpha, f2_pre, tq_pre, r_tip, x_lo, x_hi):
    """Pack :func:`substep_screen`'s constants into one float vector.

    ``[max_qvel2, alpha, f2_pre, tq_pre, r_tip, n, x_lo (2n+3), x_hi (2n+3)]``: ``x_lo`` /
    ``x_hi`` the bounds of ``[q, qd, tcp position]`` (rad, rad/s, m).
    """
    import numpy as np

    n = (len(x_lo) - 3) // 2
    head = np.array([max_qvel2, alpha, f2_pre, tq_pre, r_tip, n], dtype=np.float64)
    return np.ascontiguousarray(np.concatenate([head, x_lo, x_hi]).astype(np.float64))


def _substep_screen(warn, warn_ref, qvel, qpos, ft, filt, tcp, kc):  # pragma: no cover
    """Fault screen, F/T filter and limit screen after one physics sub-step, in one call.

    The NumPy sub-step's :meth:`sim.faults.PhysicsGuard.check`, first-order
    :meth:`sim.wrench.WrenchSensor.update` and limit screens. Returns a bit set:
    :data:`GUARD` as :func:`post_step` (then nothing else was done: the filter is *not*
    updated, the caller runs the NumPy sub-step); :data:`WRENCH` if ``|f_s|^2 > f2_pre``
    or ``|tau_s| + r_tip |f_s| > tq_pre`` on the filtered raw reading ``[f_s, tau_s]`` (the
    caller passes bounds a relative 1e-9 below the NumPy pre-filter's, so this flags a
    superset of it whatever the round-off of the sums); :data:`STATE` if ``[qpos[:n],
    qvel[:n], tcp]`` leaves ``[x_lo, x_hi]`` (the same comparisons as the NumPy path).
    """
    flags = _guard_flags(warn, warn_ref, qvel, qpos, kc[_SUB_MAX_QVEL2])
    if flags:
        return flags
    alpha = kc[_SUB_ALPHA]
    for i in range(6):
        filt[i] = (ft[i] - filt[i]) * alpha + filt[i]
    f2 = filt[0] * filt[0] + filt[1] * filt[1] + filt[2] * filt[2]
    t2 = filt[3] * filt[3] + filt[4] * filt[4] + filt[5] * filt[5]
    if f2 > kc[_SUB_F2] or math.sqrt(t2) + kc[_SUB_RTIP] * math.sqrt(f2) > kc[_SUB_TQ]:
        flags |= WRENCH
    n = int(kc[_SUB_N])
    lo = kc[_SUB_HEAD : _SUB_HEAD + 2 * n + 3]
    hi = kc[_SUB_HEAD + 2 * n + 3 : _SUB_HEAD + 4 * n + 6]
    for c in range(n):
        if qpos[c] < lo[c] or qpos[c] > hi[c] or qvel[c] > hi[n + c] or qvel[c] < lo[n + c]:
            flags |= STATE
    for k in range(3):
        if tcp[k] < lo[2 * n + k] or tcp[k] > hi[2 * n + k]:
            flags |= STATE
    return flags


if AVAILABLE:
    from asm.numba_cache import numba_cache_dir

    with numba_cache_dir():  # cached outside the package folders: pip uninstall leaves none
        _jit = njit(cache=True, nogil=True)
        mat2quat = _jit(_mat2quat)
        _mat2quat = mat2quat  # the compiled kernels call the compiled helpers
        _pose_error = _jit(_pose_error)
        _dls_step = _jit(_dls_step)
        _cull = _jit(_cull)
        _tool_wrench = _jit(_tool_wrench)
        _guard_flags = _jit(_guard_flags)
        pre_step = _jit(_pre_step)
        post_step = _jit(_post_step)
        substep_screen = _jit(_substep_screen)
else:  # pragma: no cover - without numba
    mat2quat = pre_step = post_step = substep_screen = None
